#!/usr/bin/env bash
# The strength study: P_Smax from 1e6 to 1e3 Pa, into reference/ (about 2.5
# minutes on 2 cores). The base config is ../paper_table1/cosim.toml.
set -euo pipefail
cd "$(dirname "$0")"
cargo run --release --quiet --manifest-path ../../Cargo.toml -- \
  study yield --config ../paper_table1/cosim.toml --out "${OUT:-reference}" "$@"
