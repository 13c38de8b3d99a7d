#!/usr/bin/env bash
# Idempotent set-up for a fresh Debian machine with Rust and Python 3.11:
# system packages (HDF5; Open MPI and libclang for the MPI bindings), the Python virtual environment (.venv) with the
# project's Python package and its test tools. Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

need_apt=()
dpkg -s libhdf5-dev >/dev/null 2>&1 || need_apt+=(libhdf5-dev)
dpkg -s pkg-config >/dev/null 2>&1 || need_apt+=(pkg-config)
# The near field's ranks (`ranks` crate, feature mpi): Open MPI's library and
# launcher, and libclang, with which the `mpi` crate generates its bindings.
for p in libopenmpi-dev openmpi-bin libclang-dev; do
  dpkg -s "$p" >/dev/null 2>&1 || need_apt+=("$p")
done
if [ ${#need_apt[@]} -gt 0 ]; then
  echo "setup: installing system packages: ${need_apt[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq "${need_apt[@]}" >/dev/null
fi

PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv"
  "$PY" -m venv .venv
fi
stamp=.venv/.cosim-setup-stamp
want=$(cat python/pyproject.toml scripts/setup.sh 2>/dev/null | sha256sum | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "setup: installing Python packages into .venv"
  .venv/bin/pip install -q --upgrade pip
  if [ -f python/pyproject.toml ]; then
    .venv/bin/pip install -q "cython<3" cysignals setuptools wheel numpy scipy
    # pyfk (layered half-space synthetics) needs the build tools above and no isolation.
    # It is required: the propagator tests need it and fail without it.
    if ! .venv/bin/pip install -q --no-build-isolation pyfk==0.2.0; then
      echo "setup: error: pyfk 0.2.0 did not install (pip's message above says why); it is required" \
           "(cosim.fk and its tests fail without it). It builds against the cython<3, cysignals and" \
           "numpy installed just before, without build isolation." >&2
      exit 1
    fi
    .venv/bin/pip install -q -e "python[test]"
  else
    .venv/bin/pip install -q h5py numpy
  fi
  echo "$want" > "$stamp"
fi
# pyfk is part of the set-up, also in a .venv set up earlier (the stamp says
# nothing of what was removed since).
if [ -f python/pyproject.toml ] && ! .venv/bin/python -c "import pyfk" 2>/dev/null; then
  echo "setup: error: pyfk is not importable in .venv ($(.venv/bin/python -c 'import pyfk' 2>&1 | tail -1));" \
       "remove $stamp and run scripts/setup.sh again to reinstall it" >&2
  exit 1
fi
