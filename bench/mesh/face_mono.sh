#!/usr/bin/env bash
# Mesh chain benchmark (issue 11): the face atlas on colin27 (graphs/atlas/face_atlas.yaml), then for each MR
# patient graphs/face_mr_mono.yaml on a fresh cache; then the incremental rerun: the atlas recalibrated with
# another refinement setting (smoothness 10) and face_mr_mono rerun on the first patient's cache, which must
# reuse every registration and image node. Prints one markdown table per part (bench/RESULTS.md keeps them).
# usage: bench/mesh/face_mono.sh WORKDIR   (needs ../shared/data beside the repo)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
data="$root/../shared/data"
mf="$root/build/tools/morphflow"
work=$1
mkdir -p "$work"

atlas() {  # output folder, extra args
  local out=$1
  shift
  "$mf" run "$root/graphs/atlas/face_atlas.yaml" --cache "$work/cache_atlas" --quiet --report "$out/report.json" \
    --output atlas_mesh="$out/face_atlas.vtu" --output skin="$out/skin.vtp" \
    --output surface_errors="$out/surface_errors.csv" --output jr_table="$out/jr.csv" "$@" > /dev/null
}
mono() {  # patient image, output folder, cache, atlas mesh, extra args
  local patient=$1 out=$2 cache=$3 mesh=$4
  shift 4
  /usr/bin/time -f "%e" -o "$out/wall.txt" "$mf" run "$root/graphs/face_mr_mono.yaml" --cache "$cache" --quiet \
    --report "$out/report.json" --input atlas_mesh="$mesh" --input patient_image="$patient" \
    --output patient_mesh="$out/face_patient.vtu" --output patient_mesh_inp="$out/face_patient.inp" \
    --output patient_mesh_feb="$out/face_patient.feb" --output jr_before_repair="$out/jr_before.csv" \
    --output jr_after_repair="$out/jr_after.csv" "$@" > /dev/null 2>&1
}
summary() {  # label, output folder
  /usr/bin/python3 - "$1" "$2" <<'PY'
import csv, json, sys
label, out = sys.argv[1:]
nodes = {n["id"]: n for n in json.load(open(out + "/report.json"))["nodes"]}
s = lambda node, key: nodes[node]["scalars"]["stats." + key]["value"]
bins = lambda f: " / ".join(f"{float(r['percent']):.2f}" for r in csv.DictReader(open(out + "/" + f)))
mesh_s = sum(nodes[n]["seconds"] for n in ("warp", "quality", "repair", "final_quality"))
wall = open(out + "/wall.txt").read().split()[-1]
print(f"| {label} | {wall} | {mesh_s:.3f} | {s('skin_error', 'mean'):.3f} / {s('skin_error', 'p95'):.2f} / {s('skin_error', 'max'):.2f} "
      f"({int(s('skin_error', 'count'))}) | {int(s('quality', 'invalid'))} / {int(s('quality', 'poor'))} | "
      f"{int(s('final_quality', 'invalid'))} / {int(s('final_quality', 'poor'))} | {bins('jr_before.csv')} | {bins('jr_after.csv')} |")
PY
}

mkdir -p "$work/atlas" "$work/atlas_b"
atlas "$work/atlas"
echo "| patient | wall s | mesh stage s | skin error mean / p95 / max mm (nodes) | invalid / JR<0.03 before repair | after | JR bins before (%) | JR bins after (%) |"
echo "|---|---|---|---|---|---|---|---|"
for p in seg3d_t1:45 icbm152ext_t1_1p6mm:10.5; do
  name=${p%%:*} threshold=${p##*:}
  mkdir -p "$work/$name"
  rm -rf "$work/cache_$name"
  mono "$data/mr/$name.nii.gz" "$work/$name" "$work/cache_$name" "$work/atlas/face_atlas.vtu" --set patient_skin.threshold="$threshold"
  summary "$name" "$work/$name"
done
echo
echo "Atlas JR bins (%): $(/usr/bin/python3 -c "import csv,sys; print(' / '.join(f\"{float(r['percent']):.2f}\" for r in csv.DictReader(open('$work/atlas/jr.csv'))))")"

# Incremental rerun: another atlas calibration, the first patient's cache.
atlas "$work/atlas_b" --set refine.smoothness=10
mkdir -p "$work/rerun"
mono "$data/mr/seg3d_t1.nii.gz" "$work/rerun" "$work/cache_seg3d_t1" "$work/atlas_b/face_atlas.vtu" --set patient_skin.threshold=45
/usr/bin/python3 - "$work/seg3d_t1" "$work/rerun" <<'PY'
import json, sys
full, rerun = sys.argv[1:]
wall = lambda d: float(open(d + "/wall.txt").read().split()[-1])
nodes = json.load(open(rerun + "/report.json"))["nodes"]
ran = [n["id"] for n in nodes if n["status"] == "ran"]
cached = [n["id"] for n in nodes if n["status"] == "cached"]
print()
print("| run | wall s | share of the full run | nodes ran | nodes cached |")
print("|---|---|---|---|---|")
print(f"| full (fresh cache) | {wall(full):.2f} | 100% | | |")
print(f"| after the atlas mesh changed | {wall(rerun):.2f} | {100 * wall(rerun) / wall(full):.1f}% | {', '.join(ran)} | {len(cached)} |")
PY
