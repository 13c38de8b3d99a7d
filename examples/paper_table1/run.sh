#!/usr/bin/env bash
# Table 1 of the paper: eight runs, measured and compared, into reference/
# (about 9 minutes on 2 cores; `--quick` for a cut-down).
#
# With FINE=1, also the resolved mesh (fine.toml: 1.2 cm out to 45 cm,
# 178,463 elements, 21-28 minutes a run on 2 cores): runs 1, 4 and 8 into
# reference_fine/ (the calibrated strength), run 1 into
# reference_fine_relaxed/ (target.crush_shear = "relaxed").
set -euo pipefail
cd "$(dirname "$0")"
cosim() { cargo run --release --quiet --manifest-path ../../Cargo.toml -- "$@"; }
cosim study table1 --config cosim.toml --out "${OUT:-reference}" "$@"
if [[ "${FINE:-0}" == 1 ]]; then
  cosim study table1 --config fine.toml --runs 1,4,8 --out reference_fine
  cosim study table1 --config fine.toml --runs 1 \
    --set target.crush_shear=relaxed --out reference_fine_relaxed
fi
