#!/usr/bin/env bash
# Table 1 of the paper: eight runs, measured and compared, into reference/
# (about 9 minutes on 2 cores; `--quick` for a cut-down).
#
# With PEL1E4=1, only the eight runs with P_el = 1e4 Pa (the paper does not
# state P_el for Table 1; the default is 1e3 Pa) into reference_pel1e4/.
#
# With FINE=1, also the resolved mesh (fine.toml: 1.2 cm out to 45 cm,
# 178,463 elements, 12-28 minutes a run on 2 cores): the eight runs into
# reference_fine/ (the calibrated strength, about 2 hours), run 1 into
# reference_fine_relaxed/ (target.crush_shear = "relaxed") and into
# reference_fine_slope05/ (strength slope 0.5: S_max = 0.5 MPa).
#
# With DISSIPATIVE=1, only the variant with shear-free crushing and a stiff
# unloading of crushed material (target.crush_shear = "relaxed",
# target.k_unload = 5e7): the eight runs on cosim.toml into
# reference_dissipative/ (about 4 minutes), and with FINE=1 too runs 1, 4, 6
# and 8 on fine.toml into reference_fine_dissipative/ (about 75 minutes).
set -euo pipefail
cd "$(dirname "$0")"
cosim() { cargo run --release --quiet --manifest-path ../../Cargo.toml -- "$@"; }
if [[ "${DISSIPATIVE:-0}" == 1 ]]; then
  variant=(--set target.crush_shear=relaxed --set target.k_unload=5e7)
  cosim study table1 --config cosim.toml "${variant[@]}" --out reference_dissipative
  if [[ "${FINE:-0}" == 1 ]]; then
    cosim study table1 --config fine.toml --runs 1,4,6,8 "${variant[@]}" \
      --out reference_fine_dissipative
  fi
  exit 0
fi
if [[ "${PEL1E4:-0}" == 1 ]]; then
  cosim study table1 --config cosim.toml --p-el 1e4 --out reference_pel1e4
  exit 0
fi
cosim study table1 --config cosim.toml --out "${OUT:-reference}" "$@"
if [[ "${FINE:-0}" == 1 ]]; then
  cosim study table1 --config fine.toml --out reference_fine
  cosim study table1 --config fine.toml --runs 1 \
    --set target.crush_shear=relaxed --out reference_fine_relaxed
  cosim study table1 --config fine.toml --runs 1 \
    --set target.s_max=5e5 --out reference_fine_slope05
fi
