#!/usr/bin/env bash
# Figures 3 and 4 of the paper: the calibrated model with and without
# gravity, into reference/ (about 6 minutes on 2 cores with a new gravity
# preload, 2.5 without). The base is cosim.toml here: the default example's
# calibrated model with the parametric studies' bead-contact options (its
# preload cache is runs/.preload). With DEFAULT_CONTACT=1, the default
# example itself (../avgr_pumice/cosim.toml, whose bead drills down the
# axis) into reference_default_contact/.
set -euo pipefail
cd "$(dirname "$0")"
cosim() { cargo run --release --quiet --manifest-path ../../Cargo.toml -- "$@"; }
if [[ "${DEFAULT_CONTACT:-0}" == 1 ]]; then
  cosim study gravity --config ../avgr_pumice/cosim.toml \
    --out "${OUT:-reference_default_contact}" "$@"
  exit 0
fi
cosim study gravity --config cosim.toml --out "${OUT:-reference}" "$@"
