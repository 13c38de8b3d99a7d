#!/usr/bin/env bash
# Figures 3 and 4 of the paper: the calibrated model with and without
# gravity, into reference/ (about 1 minute on 2 cores, plus the gravity
# preload on a first run). The base config is the default example's,
# ../avgr_pumice/cosim.toml (its preload cache is ../avgr_pumice/runs/.preload).
set -euo pipefail
cd "$(dirname "$0")"
cargo run --release --quiet --manifest-path ../../Cargo.toml -- \
  study gravity --config ../avgr_pumice/cosim.toml --out "${OUT:-reference}" "$@"
