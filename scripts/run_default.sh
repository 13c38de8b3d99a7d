#!/usr/bin/env bash
# The main job: set-up, release build, and the co-simulation on the embedded
# default config. Output goes to runs/default (or the folder given as $1).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export IOX2_LOG_LEVEL=${IOX2_LOG_LEVEL:-Error}
cargo build --release --bin cosim
out=${1:-runs/default}
./target/release/cosim run --out "$out"
.venv/bin/cosim-py report "$out"
