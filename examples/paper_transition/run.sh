#!/usr/bin/env bash
# Figure 2 of the paper: peak pressure against distance for P_el = 1e3, 1e4,
# 1e5 Pa, into reference/ (about 1.5 minutes on 2 cores). The base config is
# the parametric study's, ../paper_table1/cosim.toml.
set -euo pipefail
cd "$(dirname "$0")"
cargo run --release --quiet --manifest-path ../../Cargo.toml -- \
  study transition --config ../paper_table1/cosim.toml --out "${OUT:-reference}" "$@"
