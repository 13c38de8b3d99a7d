#!/usr/bin/env bash
# Build SPECFEM3D_Cartesian and SPECFEM2D from source trees you have, and check each
# build on one of SPECFEM's own examples.
#
#   bash specfem/build_specfem.sh [--mpi] SPECFEM3D_SRC SPECFEM2D_SRC
#
# SPECFEM3D_SRC / SPECFEM2D_SRC: source trees (tags v4.1.1 / v8.1.0 were used for
# specfem/reference/); give "-" to skip one. Without --mpi the builds are serial
# (./configure --without-mpi: the run scripts then start them without mpirun, one
# process); with --mpi they are linked against MPI (needs mpif90 and mpirun, e.g.
# apt-get install openmpi-bin libopenmpi-dev).
#
# Needs gfortran and make (apt-get install gfortran make). Each build goes to
# SRC/bin/; set SPECFEM3D_BIN=SRC/bin and SPECFEM2D_BIN=SRC/bin for the run scripts.
# A tree extracted from a public snapshot may lack some large example files: the
# builds do not need them, and the checks below use examples that are small.
#
# Checks (SPECFEM's own examples with reference seismograms in the tree):
#   SPECFEM2D: EXAMPLES/Tape2007 (checkerboard model, source 005, 132 receivers, one
#   process), compared with its REF_SEIS (correlation above 0.99).
#   SPECFEM3D (--mpi only): EXAMPLES/benchmarks/check_absolute_amplitude_of_force_source_
#   seismograms (8 processes), compared with its REF_SEIS (correlation above 0.99). A
#   serial build is checked by specfem/reference/make_reference.sh instead.
# Exit status: 0 built (and checked where a reference was found); 1 a build or a check
# failed; 2 bad arguments or missing compiler.
set -euo pipefail
mpi=no
if [ "${1:-}" = "--mpi" ]; then mpi=yes; shift; fi
if [ $# -ne 2 ]; then sed -n 2,28p "$0" >&2; exit 2; fi
src3d="$1"; src2d="$2"
command -v gfortran >/dev/null || { echo "build_specfem.sh: gfortran not found (apt-get install gfortran)" >&2; exit 2; }
jobs="$(nproc 2>/dev/null || echo 2)"
if [ "$mpi" = yes ]; then conf=(FC=gfortran CC=gcc MPIFC=mpif90 --with-mpi); else conf=(FC=gfortran CC=gcc --without-mpi); fi
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

check() {  # check NAME OUTPUT_DIR REF_DIR: every reference trace found correlates above 0.99
  "$here/../.venv/bin/python" - "$@" <<'PY'
import glob, os, sys
import numpy as np
name, out, ref = sys.argv[1:4]
n, bad = 0, []
for r in sorted(glob.glob(os.path.join(ref, "*.sem?"))):
    o = os.path.join(out, os.path.basename(r))
    if not os.path.exists(o):
        continue
    a, b = np.loadtxt(o), np.loadtxt(r)
    m = min(len(a), len(b))
    x, y = a[:m, 1], b[:m, 1]
    if not np.any(y):
        continue
    cc = float(np.dot(x, y) / np.sqrt(np.dot(x, x) * np.dot(y, y)))
    n += 1
    if cc < 0.99:
        bad.append(f"{os.path.basename(r)} cc {cc:.4f}")
if n == 0:
    print(f"{name}: no reference seismogram matched the output; not checked")
elif bad:
    print(f"{name}: {len(bad)} of {n} traces differ from SPECFEM's references: {', '.join(bad[:5])}")
    sys.exit(1)
else:
    print(f"{name}: {n} traces correlate with SPECFEM's references above 0.99")
PY
}

if [ "$src2d" != "-" ]; then
  echo "== SPECFEM2D in $src2d ($mpi MPI)"
  (cd "$src2d" && ./configure "${conf[@]}" >build_configure.log 2>&1 && make -j"$jobs" xmeshfem2D xspecfem2D >build_make.log 2>&1) \
    || { echo "build_specfem.sh: SPECFEM2D build failed: see $src2d/build_configure.log, build_make.log" >&2; exit 1; }
  ex="$src2d/EXAMPLES/Tape2007"
  if [ -d "$ex/REF_SEIS" ] && [ -f "$ex/DATA/Par_file_Tape2007_132rec_checker" ]; then
    # the example's own set-up (its run_this_example.sh): checkerboard model, source 005
    w="$(mktemp -d)"; cp -r "$ex/DATA" "$w/"; mkdir -p "$w/OUTPUT_FILES"
    (cd "$w/DATA" && cp Par_file_Tape2007_132rec_checker Par_file && cp SOURCE_005 SOURCE \
       && cp model_velocity.dat_checker proc000000_model_velocity.dat_input && cp STATIONS_checker STATIONS)
    launch=(); [ "$mpi" = yes ] && launch=(mpirun -np 1)
    (cd "$w" && "${launch[@]}" "$src2d/bin/xmeshfem2D" >mesh.log 2>&1 \
      && "${launch[@]}" "$src2d/bin/xspecfem2D" >solver.log 2>&1) || { echo "SPECFEM2D check run failed in $w" >&2; exit 1; }
    check SPECFEM2D "$w/OUTPUT_FILES" "$ex/REF_SEIS"
  else
    echo "SPECFEM2D: no EXAMPLES/Tape2007 with REF_SEIS in the tree; built, not checked"
  fi
fi
if [ "$src3d" != "-" ]; then
  echo "== SPECFEM3D in $src3d ($mpi MPI)"
  (cd "$src3d" && ./configure "${conf[@]}" >build_configure.log 2>&1 \
     && make -j"$jobs" xmeshfem3D xgenerate_databases xspecfem3D >build_make.log 2>&1) \
    || { echo "build_specfem.sh: SPECFEM3D build failed: see $src3d/build_configure.log, build_make.log" >&2; exit 1; }
  ex="$src3d/EXAMPLES/benchmarks/check_absolute_amplitude_of_force_source_seismograms"
  if [ "$mpi" = no ]; then
    echo "SPECFEM3D: SPECFEM's small reference examples are decomposed for 4-8 processes (the force"
    echo "  benchmark is 512k elements, about an hour serial); a serial build is checked by"
    echo "  specfem/reference/make_reference.sh instead (the quick example against Lamb and pyfk)"
  elif [ -d "$ex/REF_SEIS" ] && [ -f "$ex/DATA/meshfem3D_files/Mesh_Par_file" ]; then
    # the example's own set-up (its run_this_example.sh): force at a corner of elements, 8 processes
    w="$(mktemp -d)"; cp -r "$ex/DATA" "$w/"; mkdir -p "$w/OUTPUT_FILES/DATABASES_MPI"
    (cd "$w/DATA" && cp FORCESOLUTION_at_the_corner_between_several_spectral_elements FORCESOLUTION \
       && cp STATIONS_at_the_corner_between_several_spectral_elements STATIONS)
    launch=(mpirun -np 8)
    [ "$(id -u)" = 0 ] && launch+=(--allow-run-as-root --oversubscribe)
    (cd "$w" && for x in xmeshfem3D xgenerate_databases xspecfem3D; do "${launch[@]}" "$src3d/bin/$x" >"$x.log" 2>&1; done) \
      || { echo "SPECFEM3D check run failed in $w" >&2; exit 1; }
    check SPECFEM3D "$w/OUTPUT_FILES" "$ex/REF_SEIS"
  else
    echo "SPECFEM3D: no force benchmark with REF_SEIS in the tree; built, not checked"
  fi
fi
echo "done: SPECFEM3D_BIN=$src3d/bin SPECFEM2D_BIN=$src2d/bin"
