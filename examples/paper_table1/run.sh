#!/usr/bin/env bash
# Table 1 of the paper: eight runs, measured and compared, into reference/
# (about 2 minutes on 2 cores; `--quick` for a cut-down).
set -euo pipefail
cd "$(dirname "$0")"
cargo run --release --quiet --manifest-path ../../Cargo.toml -- \
  study table1 --config cosim.toml --out "${OUT:-reference}" "$@"
