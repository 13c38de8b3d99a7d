#!/usr/bin/env bash
# Figure 2 of the paper: peak pressure against distance for P_el = 1e3, 1e4,
# 1e5 Pa, into reference/ (about 5 minutes on 2 cores). The base config is
# the parametric study's, ../paper_table1/cosim.toml.
#
# With DISSIPATIVE_SLOPE3=1, only the variant with shear-free crushing, a
# stiff unloading of crushed material and the strength slope 3 (S_max 3 MPa,
# so that the elastic wave does not yield), run to 6.5 ms (at 4.5 ms the
# axis traces beyond ~30 cm are still near their peak), into
# reference_dissipative_slope3/ (about 8 minutes; see the README).
set -euo pipefail
cd "$(dirname "$0")"
if [[ "${DISSIPATIVE_SLOPE3:-0}" == 1 ]]; then
  cargo run --release --quiet --manifest-path ../../Cargo.toml -- \
    study transition --config ../paper_table1/cosim.toml \
    --set target.crush_shear=relaxed --set target.k_unload=5e7 --set target.s_max=3e6 \
    --set time.end=6.5e-3 --out "${OUT:-reference_dissipative_slope3}" "$@"
  exit 0
fi
cargo run --release --quiet --manifest-path ../../Cargo.toml -- \
  study transition --config ../paper_table1/cosim.toml --out "${OUT:-reference}" "$@"
if [[ "${FINE:-0}" == 1 ]]; then
  # The resolved mesh (../paper_table1/fine.toml, 178,463 elements, 15-30
  # minutes a run on 2 cores), P_el 1e3 and 1e4 Pa, into reference_fine/.
  cargo run --release --quiet --manifest-path ../../Cargo.toml -- \
    study transition --config ../paper_table1/fine.toml --p-el 1000 --p-el 10000 --out reference_fine
fi
