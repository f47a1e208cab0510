#!/usr/bin/env bash
# Registration ablations on one known-field phantom (issue 10, benchmark 4): metric (sad, ssd, ncc, nmi, mi) x
# lambda (0, 10, 50, 100, 200, 400, 800) on every FFD level of graphs/register_mono.yaml (the thesis's
# Fig. 6.4 study), scored by the regbench kit's evalfield.py; then solver trws vs tree (energy of the
# last cycle of each level, and node seconds). One cache for all runs, so the shared prefix (intensity
# matching, affine) is computed once; the solver runs get fresh caches so they are timed. Prints markdown tables.
# usage: bench/register/ablation.sh WORKDIR [SIZE (default 96)] [SEED (default 1)]
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
kit="$root/../shared/bench/regbench"
mf="$root/build/tools/morphflow"
work=$1 n=${2:-96} seed=${3:-1}
mkdir -p "$work"
/usr/bin/python3 "$kit/gen_phantom.py" "$n" "$n" "$n" "$work/data" "$seed" > /dev/null
export REGBENCH_RESULTS=/dev/null

run() {  # name, then --set arguments for all three levels
  local name=$1
  shift
  local sets=()
  for kv in "$@"; do for l in ffd1 ffd2 ffd3; do sets+=(--set "$l.$kv"); done; done
  "$mf" run "$root/graphs/register_mono.yaml" --cache "${cache:-$work/cache}" --quiet --report "$work/$name.json" \
    --input fixed="$work/data/fixed.mha" --input moving="$work/data/moving.mha" \
    --output field="$work/$name/field.mha" --output warped="$work/$name/warped.mha" \
    --output transform="$work/$name/transform.mfv" "${sets[@]}" > /dev/null
  /usr/bin/python3 "$kit/evalfield.py" "$work/data" "$work/$name/field.mha" "$name"
}
field() { echo "$1" | tr '\t' '\n' | grep "^$2=" | cut -d= -f2; }

echo "| metric | lambda | mean / p95 / max error (vox) | min det J |"
echo "|---|---|---|---|"
for metric in sad ssd ncc nmi mi; do
  for lambda in 0 10 50 100 200 400 800; do
    line=$(run "${metric}_$lambda" "metric=$metric" "lambda=$lambda")
    echo "| $metric | $lambda | $(field "$line" meanErr) / $(field "$line" p95Err) / $(field "$line" maxErr) | $(field "$line" jacMin) |"
  done
done

echo
echo "| solver | mean error (vox) | last-cycle energy ffd1 / ffd2 / ffd3 | seconds ffd1 / ffd2 / ffd3 |"
echo "|---|---|---|---|"
for solver in trws tree; do
  cache="$work/cache_$solver"  # fresh, so every level runs and is timed
  line=$(run "solver_$solver" "solver=$solver")
  summary=$(/usr/bin/python3 - "$work/solver_$solver.json" <<'EOF'
import json, sys
nodes = {n["id"]: n for n in json.load(open(sys.argv[1]))["nodes"]}
energy, secs = [], []
for l in ("ffd1", "ffd2", "ffd3"):
    s = nodes[l].get("scalars", {})
    last = max(int(k.split("_")[0][len("stats.cycle"):]) for k in s if k.startswith("stats.cycle") and k.endswith("_energy"))
    energy.append(f'{s[f"stats.cycle{last}_energy"]["value"]:.1f}')
    secs.append(f'{nodes[l]["seconds"]:.2f}')
print(" / ".join(energy) + " | " + " / ".join(secs))
EOF
)
  echo "| $solver | $(field "$line" meanErr) | $summary |"
done
