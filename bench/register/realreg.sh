#!/usr/bin/env bash
# Real-head benchmark (issue 10, benchmarks 2 and 3): for each case of the realreg kit, in one invocation,
# morphflow's shipped graphs (A, B, C: graphs/register_mono.yaml, register_mono_fine.yaml,
# register_multimodal.yaml and register_multimodal_fine.yaml; D: the last two) and the peer (elastix 5.0.1, the kit's run_elastix.sh: Mattes MI,
# and mean squares on the normalised pair for the mono-modal cases), on the same inputs; every field scored
# by the kit's eval_field.py; wall time and peak memory by /usr/bin/time. Prints one markdown table
# (bench/RESULTS.md keeps the figures).
# usage: bench/register/realreg.sh WORKDIR CASE [CASE ...]   e.g. DIR A D
# WORKDIR must hold the kit's cases (REALREG_WORK=WORKDIR python3 ../shared/bench/realreg/prep.py A D).
# Extra morphflow arguments (e.g. --set ffd3.lambda=10) go in MF_ARGS.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
kit="$root/../shared/bench/realreg"
mf="$root/build/tools/morphflow"
work=$1
shift
read -r -a extra <<< "${MF_ARGS:-}"

table="$work/table.md"
echo "| case | run | wall s | peak MiB | head Dice | ASSD mm | HD95 mm | min det J (head) | folded voxels | mean / max abs u in the brain mm |" > "$table"
echo "|---|---|---|---|---|---|---|---|---|---|" >> "$table"

row() {  # case label time_file json_line
  local wall rss
  wall=$(grep "Elapsed (wall" "$3" | awk '{print $NF}')
  rss=$(grep "Maximum resident" "$3" | awk '{printf "%.0f", $NF/1024}')
  /usr/bin/python3 - "$1" "$2" "$wall" "$rss" "$4" >> "$table" <<'EOF'
import json, sys
case, label, wall, rss, line = sys.argv[1:]
r = json.loads(line)
g = lambda k: str(r.get(k, "-"))
print(f"| {case} | {label} | {wall} | {rss} | {g('dice_head')} | {g('assd_head_mm')} | {g('hd95_head_mm')} "
      f"| {g('detj_min_head')} | {g('fold_voxels_all')} | {g('u_mean_brain_mm')} / {g('u_max_brain_mm')} |")
EOF
}

for c in "$@"; do
  case_dir="$work/cases/$c"
  [ -d "$case_dir" ] || { echo "realreg: $case_dir is missing (run the kit's prep.py $c with REALREG_WORK=$work)" >&2; exit 2; }
  graphs=(register_mono register_mono_fine register_multimodal register_multimodal_fine)
  peers=(mi ms)
  if [ "$c" = D ]; then graphs=(register_multimodal register_multimodal_fine); peers=(mi); fi
  for graph in "${graphs[@]}"; do
    out="$work/$c/morphflow_$graph"
    rm -rf "$out" "$work/$c/cache"
    mkdir -p "$out"
    echo "== $c morphflow $graph"
    # The .mha copies of the raw pair, as the peer reads; outputs uncompressed, as the peer writes.
    /usr/bin/time -v -o "$work/$c/time_$graph.txt" "$mf" run "$root/graphs/$graph.yaml" --cache "$work/$c/cache" --quiet \
      --input fixed="$case_dir/fixed.mha" --input moving="$case_dir/moving.mha" --report "$out/report.json" \
      --output field="$out/field.mha" --output warped="$out/warped.mha" --output transform="$out/transform.txt" \
      "${extra[@]}" > /dev/null
    line=$(/usr/bin/python3 "$kit/eval_field.py" "$case_dir" "$out/field.mha" "morphflow_${graph}_$c")
    echo "$line"
    row "$c" "morphflow $graph" "$work/$c/time_$graph.txt" "$line"
    rm -rf "$work/$c/cache"
  done
  for m in "${peers[@]}"; do
    echo "== $c elastix $m"
    /usr/bin/time -v -o "$work/$c/time_elastix_$m.txt" bash "$kit/run_elastix.sh" "$case_dir" "$work/$c/elastix_$m" "$m"
    line=$(/usr/bin/python3 "$kit/eval_field.py" "$case_dir" "$work/$c/elastix_$m/deformationField.mha" "elastix_${m}_$c")
    echo "$line"
    row "$c" "elastix $m (+ transformix)" "$work/$c/time_elastix_$m.txt" "$line"
  done
done
cat "$table"
