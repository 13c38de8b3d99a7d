#!/usr/bin/env bash
# Momentum scaling of the seismic moment, measured: the source case
# (examples/source/cosim.toml, the main job's default) at three impact speeds
# with the paper's bead and at two with a bead of half its mass, then a fit of
# M0 against the impactor's mass and speed (fit.py).
#
#   bash examples/momentum_scaling/run.sh [OUT]      # default runs/momentum_scaling
#   CUT=2e-3 bash examples/momentum_scaling/run.sh   # a cut record (CI: runs, not physics)
#
# Two runs at a time (about 8 minutes for the five on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/../.."
bash scripts/setup.sh >/dev/null
export IOX2_LOG_LEVEL=${IOX2_LOG_LEVEL:-Error}
cargo build --release --bin cosim >/dev/null 2>&1 || cargo build --release --bin cosim
out=${1:-runs/momentum_scaling}
ref=${REFERENCE:-examples/momentum_scaling/reference}
mkdir -p "$out"
base=examples/source/cosim.toml
cases=(
  "r315_v600 3.15e-3 600"
  "r315_v980 3.15e-3 980"
  "r315_v1400 3.15e-3 1400"
  "r250_v600 2.5e-3 600"
  "r250_v1400 2.5e-3 1400"
)
run_case() {
  local name=$1 radius=$2 speed=$3
  local cfg="$out/$name.toml"
  sed -e "s/^radius = 3.15e-3 .*/radius = $radius           # m (this study's bead)/" \
      -e "s/^velocity = 980.0 .*/velocity = $speed           # m\/s, downward (this study's)/" \
      -e "s/^snapshots = .*/snapshots = []/" "$base" > "$cfg"
  if [ -n "${CUT:-}" ]; then
    sed -i "s/^end = .*/end = $CUT/" "$cfg"
  fi
  ./target/release/cosim run --config "$cfg" --out "$out/$name" > "$out/$name.log" 2>&1
  tail -1 "$out/$name.log" | cut -c1-160
}
# The first run relaxes the shared preload (the impactor is not part of it);
# the others reuse it.
run_case ${cases[1]}
pids=()
for c in "${cases[0]}" "${cases[2]}" "${cases[3]}" "${cases[4]}"; do
  run_case $c &
  pids+=($!)
  if [ ${#pids[@]} -ge 2 ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
done
wait
.venv/bin/python examples/momentum_scaling/fit.py "$out" ${CUT:+--allow-invalid}
if [ -z "${CUT:-}" ]; then
  mkdir -p "$ref"
  cp "$out/fit.json" "$out/fit.md" "$out/scaling.png" "$ref/"
fi
