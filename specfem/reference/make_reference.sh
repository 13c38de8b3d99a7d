#!/usr/bin/env bash
# Record the SPECFEM reference seismograms of specfem/reference/CASE/ with real
# SPECFEM binaries (needs them; CI does not run this, it reads what it wrote).
#
#   SPECFEM3D_BIN=/path/specfem3d/bin SPECFEM2D_BIN=/path/specfem2d/bin \
#   [SPECFEM3D_SRC=/path/specfem3d SPECFEM2D_SRC=/path/specfem2d] \
#   bash specfem/reference/make_reference.sh [quick|default] [WORK_DIR]
#
# Steps: the case is run (quick: examples/avgr_pumice/quick.toml, whose source fails
# its own checks and is taken with --allow-invalid-source; default: the main job,
# scripts/run_default.sh, or the run folder named by SOURCE_RUN); its source is
# written with `cosim-py specfem3d` (on the surface, and for quick one element deep)
# and `cosim-py specfem2d` for the model and receivers of CASE/; SPECFEM runs them
# through the folders' own run scripts; `cosim-py collect --quantity disp` turns the
# output into MiniSEED; CASE/source.json keeps the source they were given and
# CASE/provenance.json how they were made. Then the comparison with the project's
# own prediction is written (CASE/comparison.md, by cosim.specfem_reference, in the
# band of CASE/reference.json). About 7 minutes (quick) or 5 minutes plus the main job
# (default) on 2 cores with serial builds (specfem/build_specfem.sh).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
case="${1:-quick}"
case "$case" in quick|default) ;; *) echo "make_reference.sh: case $case: use quick or default" >&2; exit 2;; esac
ref="$root/specfem/reference/$case"
work="${2:-$(mktemp -d)}"
mkdir -p "$work"
py="$root/.venv/bin/python"
cosim_py="$root/.venv/bin/cosim-py"
[ -x "$cosim_py" ] || { echo "make_reference.sh: run bash scripts/setup.sh first (no .venv)" >&2; exit 2; }
: "${SPECFEM3D_BIN:?set SPECFEM3D_BIN to the folder with xmeshfem3D, xgenerate_databases, xspecfem3D}"
: "${SPECFEM2D_BIN:?set SPECFEM2D_BIN to the folder with xmeshfem2D, xspecfem2D}"
export SPECFEM3D_BIN SPECFEM2D_BIN

(cd "$root" && cargo build --release --bin cosim >/dev/null)
common=(--model "$ref/model.toml" --stations "$ref/stations.txt")
if [ "$case" = quick ]; then
  "$root/target/release/cosim" run --config "$root/examples/avgr_pumice/quick.toml" --out "$work/run" >"$work/run.log" 2>&1
  common+=(--allow-invalid-source)
elif [ -n "${SOURCE_RUN:-}" ]; then
  mkdir -p "$work/run" && cp "$SOURCE_RUN/run.h5" "$work/run/"
else
  bash "$root/scripts/run_default.sh" "$work/run" >"$work/run.log" 2>&1
fi
"$cosim_py" specfem3d "$work/run" --out "$work/s3d" "${common[@]}"
if [ "$case" = quick ]; then
  # one element (4.744 cm, the model's element size) below the surface: the check of
  # the exporter that does not depend on how a source on the free surface is modelled
  "$cosim_py" specfem3d "$work/run" --out "$work/s3d_deep" --position 0,0,-0.04744 "${common[@]}"
fi
"$cosim_py" specfem2d "$work/run" --out "$work/s2d" "${common[@]}"

declare -A wall
t=$(date +%s); bash "$work/s3d/run_specfem3d.sh"; wall[s3d]=$(( $(date +%s) - t ))
wall[s3d_deep]=0
if [ -d "$work/s3d_deep" ]; then
  t=$(date +%s); bash "$work/s3d_deep/run_specfem3d.sh" "$work/s3d_deep/cmt"; wall[s3d_deep]=$(( $(date +%s) - t ))
fi
t=$(date +%s); bash "$work/s2d/run_specfem2d.sh"; wall[s2d]=$(( $(date +%s) - t ))

"$cosim_py" collect "$work/s3d/force/OUTPUT_FILES" --quantity disp --out "$ref/specfem3d_force.mseed" >/dev/null
"$cosim_py" collect "$work/s3d/cmt/OUTPUT_FILES" --quantity disp --out "$ref/specfem3d_cmt.mseed" >/dev/null
[ -d "$work/s3d_deep" ] && "$cosim_py" collect "$work/s3d_deep/cmt/OUTPUT_FILES" --quantity disp --out "$ref/specfem3d_cmt_deep.mseed" >/dev/null
"$cosim_py" collect "$work/s2d/OUTPUT_FILES" --quantity disp --out "$ref/specfem2d.mseed" >/dev/null
rm -f "$ref"/*.mseed.xml

# the inputs SPECFEM read, as written
rm -rf "$ref/inputs"
for d in s3d/force s3d/cmt s3d_deep/cmt s2d; do
  [ -d "$work/$d" ] || continue
  mkdir -p "$ref/inputs/$d"
  (cd "$work/$d/DATA" && find . -maxdepth 2 -type f ! -name 'stf_*' -exec cp --parents {} "$ref/inputs/$d/" \;)
done
cp "$work/s3d/cosim_processing.json" "$ref/inputs/s3d/"
[ -d "$work/s3d_deep" ] && cp "$work/s3d_deep/cosim_processing.json" "$ref/inputs/s3d_deep/"
cp "$work/s2d/cosim_processing.json" "$ref/inputs/s2d/"

"$py" -m cosim.specfem_reference record "$work/run" "$ref" --case "$case" \
  --wall "s3d=${wall[s3d]}" --wall "s3d_deep=${wall[s3d_deep]}" --wall "s2d=${wall[s2d]}" \
  --specfem3d-bin "$SPECFEM3D_BIN" --specfem2d-bin "$SPECFEM2D_BIN" \
  --specfem3d-src "${SPECFEM3D_SRC:-}" --specfem2d-src "${SPECFEM2D_SRC:-}"
"$py" -m cosim.specfem_reference compare "$ref" --out "$ref/comparison.md"
echo "written: $ref"
