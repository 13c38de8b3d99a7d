#!/usr/bin/env bash
# Table 1 of the paper: eight runs, measured and compared, into reference/
# (about 9 minutes on 2 cores; `--quick` for a cut-down).
#
# With FINE=1, also the resolved mesh (fine.toml: 1.2 cm out to 45 cm,
# 178,463 elements, 12-28 minutes a run on 2 cores): the eight runs into
# reference_fine/ (the calibrated strength, about 2 hours), run 1 into
# reference_fine_relaxed/ (target.crush_shear = "relaxed") and into
# reference_fine_slope05/ (strength slope 0.5: S_max = 0.5 MPa).
set -euo pipefail
cd "$(dirname "$0")"
cosim() { cargo run --release --quiet --manifest-path ../../Cargo.toml -- "$@"; }
cosim study table1 --config cosim.toml --out "${OUT:-reference}" "$@"
if [[ "${FINE:-0}" == 1 ]]; then
  cosim study table1 --config fine.toml --out reference_fine
  cosim study table1 --config fine.toml --runs 1 \
    --set target.crush_shear=relaxed --out reference_fine_relaxed
  cosim study table1 --config fine.toml --runs 1 \
    --set target.s_max=5e5 --out reference_fine_slope05
fi
