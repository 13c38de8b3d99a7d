#!/usr/bin/env bash
# Run SPECFEM3D_Cartesian 4.1.1 on the folders written by `cosim-py specfem3d`.
#
#   bash run_specfem3d.sh [PART ...]     (default: the cmt/ and force/ folders next to this script)
#
# Each PART holds DATA/ (Par_file, meshfem3D_files/, CMTSOLUTION or FORCESOLUTION, STF
# files, STATIONS). For each part this runs, from inside it:
#   [mpirun -np NPROC] xmeshfem3D; xgenerate_databases; xspecfem3D
# (mpirun only for a build linked against MPI; a serial build is run directly)
# The seismograms land in PART/OUTPUT_FILES/; sum the parts with
#   cosim-py collect cmt/OUTPUT_FILES force/OUTPUT_FILES --out traces.mseed
#
# Environment: SPECFEM3D_BIN (folder with the x* executables, prepended to PATH),
# MPIRUN (launcher for an MPI build, default mpirun).
# Exit status: 0 ok; 2 executables missing, or mpirun missing for an MPI build,
# or NPROC > 1 with a serial build; 1 SPECFEM reported an error (SPECFEM
# exits 0 even after fatal input errors, so its output is scanned for "Error" and for
# OUTPUT_FILES/error_message*.txt).
set -u
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ -n "${SPECFEM3D_BIN:-}" ]; then PATH="$SPECFEM3D_BIN:$PATH"; fi
MPIRUN="${MPIRUN:-mpirun}"

missing=()
for exe in xmeshfem3D xgenerate_databases xspecfem3D; do
  command -v "$exe" >/dev/null 2>&1 || missing+=("$exe")
done
if [ ${#missing[@]} -gt 0 ]; then
  {
    echo "run_specfem3d.sh: not found on PATH: ${missing[*]}"
    echo "  Install SPECFEM3D_Cartesian 4.1.1 (https://github.com/SPECFEM/specfem3d, tag v4.1.1):"
    echo "    ./configure FC=gfortran CC=gcc MPIFC=mpif90 --with-mpi && make all"
    echo "  then put its bin/ folder on PATH or set SPECFEM3D_BIN=/path/to/specfem3d/bin."
    echo "  A serial build (./configure --without-mpi) runs without mpirun; an MPI build"
    echo "  needs mpirun (e.g. apt-get install openmpi-bin libopenmpi-dev) or MPIRUN=srun."
    echo "  specfem/build_specfem.sh in the cosim repository builds both from a source tree."
  } >&2
  exit 2
fi

parts=("$@")
if [ ${#parts[@]} -eq 0 ]; then
  for p in "$here"/cmt "$here"/force; do [ -d "$p/DATA" ] && parts+=("$p"); done
  [ -d "$here/DATA" ] && parts+=("$here")
fi
if [ ${#parts[@]} -eq 0 ]; then
  echo "run_specfem3d.sh: no run folder with DATA/ given or found next to $0" >&2
  exit 2
fi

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
      echo "run_specfem3d.sh: $path is a serial build (no MPI library linked) but NPROC = $2 in the Par_file:" >&2
      echo "  write the folder again with --nproc 1, or build SPECFEM with --with-mpi" >&2
      return 2
    fi
    LAUNCH=()
  else
    if ! command -v "$MPIRUN" >/dev/null 2>&1; then
      echo "run_specfem3d.sh: $path is an MPI build but $MPIRUN is not on PATH:" >&2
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

scan() {  # scan LOG PART: fail on SPECFEM's error markers
  local log="$1" part="$2"
  if grep -q "Error" "$log" 2>/dev/null; then
    echo "run_specfem3d.sh: SPECFEM reported an error in $log:" >&2
    grep -m 5 -n "Error" "$log" >&2
    return 1
  fi
  local f
  for f in "$part"/OUTPUT_FILES/error_message*.txt; do
    if [ -e "$f" ]; then
      echo "run_specfem3d.sh: SPECFEM wrote $f:" >&2
      head -n 20 "$f" >&2
      return 1
    fi
  done
  return 0
}

for part in "${parts[@]}"; do
  part="$(cd "$part" && pwd)"
  par="$part/DATA/Par_file"
  if [ ! -f "$par" ]; then echo "run_specfem3d.sh: $par: no such file" >&2; exit 2; fi
  nproc="$(sed -n 's/^[[:space:]]*NPROC[[:space:]]*=[[:space:]]*\([0-9][0-9]*\).*/\1/p' "$par" | head -n 1)"
  nproc="${nproc:-1}"
  mkdir -p "$part/OUTPUT_FILES/DATABASES_MPI"
  rm -f "$part"/OUTPUT_FILES/error_message*.txt
  echo "== $part (NPROC = $nproc)"
  for step in xmeshfem3D xgenerate_databases xspecfem3D; do
    log="$part/OUTPUT_FILES/run_$step.log"
    launcher "$step" "$nproc" || exit 2
    echo "   ${LAUNCH[*]:-} $step  > $log"
    ( cd "$part" && "${LAUNCH[@]}" "$step" ) >"$log" 2>&1
    rc=$?
    scan "$log" "$part" || exit 1
    for out in output_mesher.txt output_generate_databases.txt output_solver.txt; do
      [ -f "$part/OUTPUT_FILES/$out" ] && { scan "$part/OUTPUT_FILES/$out" "$part" || exit 1; }
    done
    if [ $rc -ne 0 ]; then
      echo "run_specfem3d.sh: $step exited with status $rc (see $log)" >&2
      exit 1
    fi
  done
  n=$(ls "$part"/OUTPUT_FILES/*.sem? 2>/dev/null | wc -l)
  echo "   ok: $n seismograms in $part/OUTPUT_FILES"
done
echo "Collect them with: cosim-py collect $(for p in "${parts[@]}"; do printf '%s/OUTPUT_FILES ' "$p"; done)--out traces.mseed"
