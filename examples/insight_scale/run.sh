#!/usr/bin/env bash
# The lab source scaled to published Mars impacts (compare.py): from the main
# job's run (runs/default, made by scripts/run_default.sh when missing) and, when
# examples/momentum_scaling has been run, also with its measured exponent.
#
#   bash examples/insight_scale/run.sh [RUN] [OUT]   # defaults runs/default, examples/insight_scale/reference
set -euo pipefail
cd "$(dirname "$0")/../.."
run=${1:-runs/default}
out=${2:-examples/insight_scale/reference}
if [ ! -f "$run/run.h5" ]; then bash scripts/run_default.sh "$run"; fi
bash scripts/setup.sh >/dev/null
cargo build --release --bin cosim >/dev/null 2>&1 || cargo build --release --bin cosim
fit=examples/momentum_scaling/reference/fit.json
extra=()
if [ -f "$fit" ]; then
  read -r g se < <(.venv/bin/python -c "import json; f = json.load(open('$fit'))['fit']['momentum']; print(f['exponent'], f['se'])")
  extra=(--gamma "$g" --gamma-se "$se")
fi
.venv/bin/python examples/insight_scale/compare.py "$run" --out "$out" "${extra[@]}"
