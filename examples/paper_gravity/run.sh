#!/usr/bin/env bash
# Figures 3 and 4 of the paper: the calibrated model with and without
# gravity, into reference/ (about 2 minutes on 2 cores with a new gravity
# preload, under one without). The base is cosim.toml here: the embedded
# default without snapshots (its preload cache is runs/.preload).
set -euo pipefail
cd "$(dirname "$0")"
cosim() { cargo run --release --quiet --manifest-path ../../Cargo.toml -- "$@"; }
cosim study gravity --config cosim.toml --out "${OUT:-reference}" "$@"
