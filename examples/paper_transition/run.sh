#!/usr/bin/env bash
# Figure 2 of the paper: peak pressure against distance for P_el = 1e3, 1e4,
# 1e5 Pa, into reference/ (about 2 minutes on 2 cores). The base config is
# the parametric study's, ../paper_table1/cosim.toml.
set -euo pipefail
cd "$(dirname "$0")"
cargo run --release --quiet --manifest-path ../../Cargo.toml -- \
  study transition --config ../paper_table1/cosim.toml --out "${OUT:-reference}" "$@"
if [[ "${FINE:-0}" == 1 ]]; then
  # The resolved mesh (../paper_table1/fine.toml, 178,463 elements, 15-30
  # minutes a run on 2 cores), P_el 1e3 and 1e4 Pa, into reference_fine/.
  cargo run --release --quiet --manifest-path ../../Cargo.toml -- \
    study transition --config ../paper_table1/fine.toml --p-el 1000 --p-el 10000 --out reference_fine
fi
