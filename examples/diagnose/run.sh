#!/usr/bin/env bash
# The discrepancy workflow on the default example (examples/avgr_pumice,
# the embedded default): observed data are made with an effect hidden in
# them (`cosim synth`), then `cosim diagnose` compares the default model
# with them, names the effect, fits it and shows the gap shrink.
#
#   bash run.sh                 # writes observed/ and reference/
#   OUT=/tmp/d bash run.sh      # elsewhere
#   HIDDEN="gravity=3.71" bash run.sh
#
# The hidden effect is known here only to this script; the diagnosis sees
# MiniSEED files and a station file. Timings of the last run are in
# reference/timing.txt.
set -euo pipefail
cd "$(dirname "$0")"
OUT="${OUT:-reference}"
HIDDEN="${HIDDEN:-attenuation=0.05}"
COSIM=(cargo run --release --quiet --manifest-path ../../Cargo.toml --)
"${COSIM[@]}" --version >/dev/null
start=$(date +%s)
"${COSIM[@]}" synth --effect "$HIDDEN" --noise-snr 40 --seed 1 --out observed
t1=$(date +%s)
"${COSIM[@]}" diagnose --observed observed --out "$OUT" --cache runs "$@"
t2=$(date +%s)
{
  echo "synth: $((t1 - start)) s"
  echo "diagnose: $((t2 - t1)) s"
  echo "hidden: $HIDDEN (seed 1, 40 dB)"
  echo "machine: $(nproc) cores, $(date -u +%Y-%m-%dT%H:%M:%SZ)"
} > "$OUT/timing.txt"
cat "$OUT/timing.txt"
