#!/usr/bin/env bash
# The discrepancy workflow on the quick example (examples/avgr_pumice/
# quick.toml: the default model at 12 mm, no gravity, 2.5 ms): observed
# data are made with an effect hidden in them (`cosim synth`), then `cosim
# diagnose` compares the model with them, names the effect, fits it and
# shows the gap shrink.
#
#   bash run.sh                              # writes observed/ and reference/
#   OUT=/tmp/d bash run.sh                   # elsewhere
#   HIDDEN="depth_stiffness=0.3" bash run.sh # another effect
#   MODEL=../avgr_pumice/cosim.toml bash run.sh  # the default model (about an hour: README)
#   COSIM_BIN=../../target/release/cosim bash run.sh  # a binary built already
#
# The hidden effect is known here only to this script; the diagnosis sees
# MiniSEED files and a station file. Timings of the last run are in
# reference/timing.txt.
set -euo pipefail
cd "$(dirname "$0")"
OUT="${OUT:-reference}"
HIDDEN="${HIDDEN:-attenuation=0.07}"
MODEL="${MODEL:-../avgr_pumice/quick.toml}"
# COSIM_BIN=/path/to/cosim runs a binary built already (a checkout being
# edited meanwhile does not change the run half-way).
if [ -n "${COSIM_BIN:-}" ]; then
  COSIM=("$COSIM_BIN")
else
  COSIM=(cargo run --release --quiet --manifest-path ../../Cargo.toml --)
fi
"${COSIM[@]}" --version >/dev/null
start=$(date +%s)
rm -rf observed
"${COSIM[@]}" synth --config "$MODEL" --effect "$HIDDEN" --noise-snr 40 --seed 1 --out observed
t1=$(date +%s)
# The observed data come from the model's own mesh, so they carry none of
# its resolution error: the check that estimates it is off here
# (--resolution-check 0). On real data keep it on (the default); on these
# data it says that the quick model's mesh error is as large as the records
# and names nothing (README, "The resolution check").
"${COSIM[@]}" diagnose --observed observed --config "$MODEL" --out "$OUT" --cache runs --resolution-check 0 "$@"
t2=$(date +%s)
{
  echo "synth: $((t1 - start)) s"
  echo "diagnose: $((t2 - t1)) s"
  echo "model: $MODEL; hidden: $HIDDEN (seed 1, 40 dB)"
  echo "machine: $(nproc) cores, $(date -u +%Y-%m-%dT%H:%M:%SZ)"
} > "$OUT/timing.txt"
cat "$OUT/timing.txt"
