#!/usr/bin/env bash
# Known-field phantom benchmark (issue 10, benchmark 1): for each size, in one invocation, morphflow's
# register_mono graph as shipped, register_mono_fine (a finer level at 3.125 mm), and the peer (elastix
# 5.0.1 AdvancedMeanSquares, the kit's run_elastix.sh), all on the same generated pair; every field scored
# by the kit's own evalfield.py; wall time and peak memory by /usr/bin/time. Prints one table
# (bench/RESULTS.md keeps the figures).
# usage: bench/register/regbench.sh WORKDIR SEED NXxNYxNZ [NXxNYxNZ ...]   e.g. DIR 1 128x128x128 256x256x160
# (needs elastix and python3-numpy; ../shared beside the repo)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
kit="$root/../shared/bench/regbench"
mf="$root/build/tools/morphflow"
work=$1 seed=$2
shift 2
table="$work/table.md"
mkdir -p "$work"
echo "| size | run | wall s | peak MiB | mean / p95 / max error (vox) | min det J | fold fraction |" > "$table"
echo "|---|---|---|---|---|---|---|" >> "$table"

row() {  # size label time_file eval_line
  local wall rss line=$4
  wall=$(grep "Elapsed (wall" "$3" | awk '{print $NF}')
  rss=$(grep "Maximum resident" "$3" | awk '{printf "%.0f", $NF/1024}')
  get() { echo "$line" | tr '\t' '\n' | grep "^$1=" | cut -d= -f2; }
  echo "| $1 | $2 | $wall | $rss | $(get meanErr) / $(get p95Err) / $(get maxErr) | $(get jacMin) | $(get foldFracMask) |" >> "$table"
}

for size in "$@"; do
  IFS=x read -r nx ny nz <<< "$size"
  dir="$work/$size"
  mkdir -p "$dir"
  /usr/bin/python3 "$kit/gen_phantom.py" "$nx" "$ny" "$nz" "$dir/data" "$seed"
  export REGBENCH_RESULTS="$dir/results.tsv"
  for config in shipped fine; do
    graph=register_mono
    [ "$config" = fine ] && graph=register_mono_fine
    echo "== $size morphflow $graph ($config)"
    rm -rf "$dir/$config"
    /usr/bin/time -v -o "$dir/time_$config.txt" "$mf" run "$root/graphs/$graph.yaml" --cache "$dir/cache_$config" --quiet \
      --input fixed="$dir/data/fixed.mha" --input moving="$dir/data/moving.mha" --report "$dir/$config.json" \
      --output field="$dir/$config/field.mha" --output warped="$dir/$config/warped.mha" \
      --output transform="$dir/$config/transform.txt" > /dev/null
    line=$(/usr/bin/python3 "$kit/evalfield.py" "$dir/data" "$dir/$config/field.mha" "morphflow_${config}_$size")
    echo "$line"
    row "$size" "morphflow ($config)" "$dir/time_$config.txt" "$line"
    rm -rf "$dir/cache_$config"
  done
  echo "== $size elastix mean squares"
  bash "$kit/run_elastix.sh" "$dir/data" "$dir/elastix" ms
  line=$(/usr/bin/python3 "$kit/evalfield.py" "$dir/data" "$dir/elastix/deformationField.mha" "elastix_ms_$size" \
    "$dir/elastix/spatialJacobian.mha")
  echo "$line"
  row "$size" "elastix mean squares" "$dir/elastix/time_elastix.txt" "$line"
done
echo
cat "$table"
