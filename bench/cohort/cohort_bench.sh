#!/usr/bin/env bash
# The cohort benchmark (issue 12): 8 subjects through graphs/mr_denoise.yaml, each colin27 resampled to
# 2.5 mm (73x87x73) with its own Rician noise (sigma 10..24, seed = subject), locally with --jobs 1 and
# --jobs 2 on a cold cache each, then a rerun after changing one late-stage param (median.threshold), and
# through a single-node Slurm on localhost when it starts (tests/cohort/slurm/local_slurm.sh).
#   bench/cohort/cohort_bench.sh [BUILD_DIR] [WORK_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
work=${2:-$(mktemp -d /tmp/morphflow-cohort-bench-XXXXXX)}
M="$build/tools/morphflow"
data="${MORPHFLOW_SHARED_DATA:-$root/../shared/data}/mr/colin27_t1.nii.gz"  # or set MORPHFLOW_SHARED_DATA
[ -f "$data" ] || { echo "needs $data" >&2; exit 1; }
mkdir -p "$work/subjects"
cd "$work"
cat > make_subject.yaml <<YAML
morphflow: 1
inputs:
  t1: {type: image, default: $data}
nodes:
  small: {type: image.resample, in: {image: t1}, params: {spacing_mm: [2.5]}}
  noisy: {type: denoise.synthetic_model, in: {image: small.resampled}, params: {sigma: 10, seed: 1}}
outputs:
  noisy: {from: noisy.noisy, path: subjects/noisy.nii.gz}
YAML
printf 'id,noisy,set:median.threshold\n' > manifest.csv
printf 'id,noisy,set:median.threshold\n' > manifest_late.csv
for i in 1 2 3 4 5 6 7 8; do
  "$M" run make_subject.yaml --cache gen-cache --quiet --set noisy.seed=$i --set noisy.sigma=$((8 + 2 * i)) \
       --output noisy=subjects/s$i.nii.gz
  printf 's%d,subjects/s%d.nii.gz,5\n' $i $i >> manifest.csv
  printf 's%d,subjects/s%d.nii.gz,3\n' $i $i >> manifest_late.csv
done
graph="$root/graphs/mr_denoise.yaml"
seconds() { python3 -c 'import json,sys; print(round(json.load(open(sys.argv[1]))["seconds"], 2))' "$1"; }
report_line() {  # DIR: per-subject seconds, cached/ran node counts and the cached share of node seconds
  python3 - "$1" <<'PY'
import json, os, sys
d = sys.argv[1]
secs, cached, ran = [], 0, 0
for s in sorted(x for x in os.listdir(d) if os.path.isfile(os.path.join(d, x, "status.json"))):
    st = json.load(open(os.path.join(d, s, "status.json")))
    secs.append(st["seconds"]); cached += st.get("cached_nodes", 0); ran += st.get("ran_nodes", 0)
print(f"per subject {min(secs):.2f}-{max(secs):.2f} s (mean {sum(secs)/len(secs):.2f}), nodes cached {cached}, ran {ran}")
PY
}
for jobs in 1 2; do
  rm -rf "out$jobs" "cache$jobs"
  t0=$(date +%s.%N)
  "$M" cohort run "$graph" manifest.csv --out "out$jobs" --cache "cache$jobs" --jobs $jobs --threads 2 --quiet >/dev/null
  t1=$(date +%s.%N)
  echo "local --jobs $jobs: wall $(python3 -c "print(round($t1 - $t0, 2))") s; $(report_line out$jobs)"
done
t0=$(date +%s.%N)
"$M" cohort run "$graph" manifest_late.csv --out out2 --cache cache2 --jobs 2 --threads 2 --quiet > late.txt
t1=$(date +%s.%N)
echo "rerun after set:median.threshold 5 -> 3 (--jobs 2): wall $(python3 -c "print(round($t1 - $t0, 2))") s; $(report_line out2)"
head -1 late.txt
# The cached share of the work: node seconds of the first run that the rerun did not repeat.
python3 - out1 out2 <<'PY'
import json, os, sys
first, rerun = sys.argv[1], sys.argv[2]
total = saved = 0.0
for s in sorted(os.listdir(rerun)):
    r = os.path.join(rerun, s, "report.json")
    if not os.path.isfile(r): continue
    before = {n["id"]: n["seconds"] for n in json.load(open(os.path.join(first, s, "report.json")))["nodes"]}
    for n in json.load(open(r))["nodes"]:
        total += before.get(n["id"], 0.0)
        if n["status"] == "cached": saved += before.get(n["id"], 0.0)
print(f"cached share of the first run's node seconds on the rerun: {100 * saved / total:.1f}%")
PY
# Slurm, when a single-node one starts here.
if bash "$root/tests/cohort/slurm/local_slurm.sh" start "$work/slurm" > slurm.env 2> slurm.err; then
  export "$(cat slurm.env)"
  rm -rf outS cacheS
  t0=$(date +%s.%N)
  "$M" cohort run "$graph" manifest.csv --out outS --cache cacheS --slurm --cpus-per-task 1 --max-parallel 2 > submit.txt
  jobs=$(sed -n 's/^submitted array job \([0-9]*\) .* collect job \([0-9]*\) .*/\1,\2/p' submit.txt)
  while [ -n "$(squeue -h -j "$jobs" -o %i 2>/dev/null)" ]; do sleep 0.5; done
  t1=$(date +%s.%N)
  echo "slurm (--cpus-per-task 1, %2, submit to collect done): wall $(python3 -c "print(round($t1 - $t0, 2))") s; $(report_line outS)"
  bash "$root/tests/cohort/slurm/local_slurm.sh" stop "$work/slurm"
else
  echo "slurm: skipped ($(cat slurm.err))"
fi
echo "work folder: $work"
