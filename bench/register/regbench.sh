#!/usr/bin/env bash
# Known-field phantom benchmark: morphflow's register_mono graph and elastix (the peer, mean squares) on the
# same generated pair, in one run; both fields scored by the kit's own evalfield.py.
# usage: bench/register/regbench.sh NX NY NZ SEED WORKDIR [MORPHFLOW ARGS, e.g. --set ffd1.lambda=50]
# (needs elastix and python3-numpy; ../shared beside the repo)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
kit="$root/../shared/bench/regbench"
nx=$1 ny=$2 nz=$3 seed=$4 work=$5
shift 5
mf="$root/build/tools/morphflow"
mkdir -p "$work"
/usr/bin/python3 "$kit/gen_phantom.py" "$nx" "$ny" "$nz" "$work/data" "$seed" > /dev/null
export REGBENCH_RESULTS="$work/results.tsv"
echo "== morphflow register_mono ($nx x $ny x $nz, seed $seed)"
/usr/bin/time -v -o "$work/time_morphflow.txt" "$mf" run "$root/graphs/register_mono.yaml" --cache "$work/cache" --quiet \
  --input fixed="$work/data/fixed.mha" --input moving="$work/data/moving.mha" --report "$work/morphflow.json" \
  --output field="$work/mf/field.mha" --output warped="$work/mf/warped.mha" --output transform="$work/mf/transform.txt" \
  "$@"
grep -E "Elapsed|Maximum resident" "$work/time_morphflow.txt"
/usr/bin/python3 "$kit/evalfield.py" "$work/data" "$work/mf/field.mha" "morphflow_${nx}x${ny}x${nz}"
echo "== elastix mean squares"
bash "$kit/run_elastix.sh" "$work/data" "$work/elastix" ms
/usr/bin/python3 "$kit/evalfield.py" "$work/data" "$work/elastix/deformationField.mha" "elastix_ms_${nx}x${ny}x${nz}" \
  "$work/elastix/spatialJacobian.mha"
echo "results: $work/results.tsv"
