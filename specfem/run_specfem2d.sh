#!/usr/bin/env bash
# Run SPECFEM2D 8.1.0 on the folder written by `cosim-py specfem2d` (axisymmetric run).
#
#   bash run_specfem2d.sh [RUN_FOLDER]      (default: the folder of this script)
#
# Runs, from inside RUN_FOLDER (which holds DATA/):
#   [mpirun -np NPROC] xmeshfem2D; [mpirun -np NPROC] xspecfem2D
# (mpirun only for a build linked against MPI; a serial build is run directly)
# The seismograms land in RUN_FOLDER/OUTPUT_FILES/; read them with
#   cosim-py collect OUTPUT_FILES --out traces.mseed
#
# Environment: SPECFEM2D_BIN (folder with xmeshfem2D/xspecfem2D, prepended to PATH),
# MPIRUN (launcher for an MPI build, default mpirun).
# Exit status: 0 ok; 2 executables missing, or mpirun missing for an MPI build,
# or NPROC > 1 with a serial build; 1 SPECFEM reported an error
# (SPECFEM2D exits 0 after fatal input errors: the output is scanned for "Error" and for
# OUTPUT_FILES/error_message000000.txt).
set -u
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ -n "${SPECFEM2D_BIN:-}" ]; then PATH="$SPECFEM2D_BIN:$PATH"; fi
MPIRUN="${MPIRUN:-mpirun}"

missing=()
for exe in xmeshfem2D xspecfem2D; do
  command -v "$exe" >/dev/null 2>&1 || missing+=("$exe")
done
if [ ${#missing[@]} -gt 0 ]; then
  {
    echo "run_specfem2d.sh: not found on PATH: ${missing[*]}"
    echo "  Install SPECFEM2D 8.1.0 (https://github.com/SPECFEM/specfem2d, tag v8.1.0):"
    echo "    ./configure FC=gfortran CC=gcc MPIFC=mpif90 --with-mpi && make all"
    echo "  then put its bin/ folder on PATH or set SPECFEM2D_BIN=/path/to/specfem2d/bin."
    echo "  A serial build (./configure --without-mpi) runs without mpirun; an MPI build"
    echo "  needs mpirun (e.g. apt-get install openmpi-bin libopenmpi-dev) or MPIRUN=srun."
    echo "  specfem/build_specfem.sh in the cosim repository builds both from a source tree."
  } >&2
  exit 2
fi

part="${1:-$here}"
part="$(cd "$part" && pwd)"
par="$part/DATA/Par_file"
if [ ! -f "$par" ]; then echo "run_specfem2d.sh: $par: no such file" >&2; exit 2; fi
nproc="$(sed -n 's/^[[:space:]]*NPROC[[:space:]]*=[[:space:]]*\([0-9][0-9]*\).*/\1/p' "$par" | head -n 1)"
nproc="${nproc:-1}"
mkdir -p "$part/OUTPUT_FILES"
rm -f "$part"/OUTPUT_FILES/error_message*.txt

# launcher EXE NPROC: the command prefix that starts EXE with NPROC processes.
# A build linked against an MPI library (ldd lists libmpi) is started with
# $MPIRUN -np NPROC; a serial build (./configure --without-mpi) is run directly
# and needs NPROC = 1. Where ldd is missing, mpirun is used when found.
launcher() {
  local exe path
  exe="$1"; path="$(command -v "$exe")"
  local mpi=unknown
  if command -v ldd >/dev/null 2>&1; then
    if ldd "$path" 2>/dev/null | grep -q "libmpi"; then mpi=yes; else mpi=no; fi
  fi
  if [ "$mpi" = unknown ]; then
    if command -v "$MPIRUN" >/dev/null 2>&1; then mpi=yes; else mpi=no; fi
  fi
  if [ "$mpi" = no ]; then
    if [ "$2" -ne 1 ]; then
      echo "run_specfem2d.sh: $path is a serial build (no MPI library linked) but NPROC = $2 in the Par_file:" >&2
      echo "  write the folder again with --nproc 1, or build SPECFEM with --with-mpi" >&2
      return 2
    fi
    LAUNCH=()
  else
    if ! command -v "$MPIRUN" >/dev/null 2>&1; then
      echo "run_specfem2d.sh: $path is an MPI build but $MPIRUN is not on PATH:" >&2
      echo "  install an MPI launcher (e.g. apt-get install openmpi-bin) or set MPIRUN" >&2
      return 2
    fi
    LAUNCH=("$MPIRUN" -np "$2")
    # Open MPI refuses to start as root without these two switches.
    if [ "$(id -u)" = 0 ] && "$MPIRUN" --version 2>/dev/null | grep -q "Open MPI"; then
      LAUNCH+=(--allow-run-as-root --oversubscribe)
    fi
  fi
  return 0
}

scan() {
  local log="$1"
  if grep -q "Error" "$log" 2>/dev/null; then
    echo "run_specfem2d.sh: SPECFEM2D reported an error in $log:" >&2
    grep -m 5 -n "Error" "$log" >&2
    return 1
  fi
  local f
  for f in "$part"/OUTPUT_FILES/error_message*.txt; do
    if [ -e "$f" ]; then
      echo "run_specfem2d.sh: SPECFEM2D wrote $f:" >&2
      head -n 20 "$f" >&2
      return 1
    fi
  done
  return 0
}

echo "== $part (NPROC = $nproc)"
for step in xmeshfem2D xspecfem2D; do
  log="$part/OUTPUT_FILES/run_$step.log"
  launcher "$step" "$nproc" || exit 2
  echo "   ${LAUNCH[*]:-} $step  > $log"
  ( cd "$part" && "${LAUNCH[@]}" "$step" ) >"$log" 2>&1
  rc=$?
  scan "$log" || exit 1
  if [ $rc -ne 0 ]; then
    echo "run_specfem2d.sh: $step exited with status $rc (see $log)" >&2
    exit 1
  fi
done
n=$(ls "$part"/OUTPUT_FILES/*.sem? 2>/dev/null | wc -l)
echo "   ok: $n seismograms in $part/OUTPUT_FILES"
echo "Collect them with: cosim-py collect $part/OUTPUT_FILES --out traces.mseed"
