#!/usr/bin/env bash
# The source case (the main job's default config) and, with SENSITIVITY=1,
# the runs that show how its source depends on where the elastic outer continuum
# begins (0.2 to 0.5 m, and 0.3 / 0.4 m without gravity); then
# summarize.py writes reference/ (summary.json with provenance,
# sensitivity.md, source.png).
#
#   bash examples/source/run.sh                 # about 3 min on 2 cores (+26 s for the preload once)
#   SENSITIVITY=1 bash examples/source/run.sh   # six more runs, two at a time (about 15 min)
#   CUT=2e-3 bash examples/source/run.sh        # a cut record: runs, but no valid band
set -euo pipefail
cd "$(dirname "$0")/../.."
bash scripts/setup.sh >/dev/null
export IOX2_LOG_LEVEL=${IOX2_LOG_LEVEL:-Error}
cargo build --release --bin cosim >/dev/null 2>&1 || cargo build --release --bin cosim
out=${OUT:-runs/source_case}
mkdir -p "$out"
base=examples/source/cosim.toml
variant() { # name R_e radii domain gravity
  local cfg="$out/$1.toml"
  sed -e "s/^continuum_beyond = 0.4 .*/continuum_beyond = $2/" \
      -e "s/^radii = .*/radii = $3/" \
      -e "s/^radius = 1.0 .*/radius = $4/" -e "s/^depth = 1.0 .*/depth = $4/" \
      -e "s/^enabled = true/enabled = $5/" "$base" > "$cfg"
  if [ -n "${CUT:-}" ]; then sed -i "s/^end = .*/end = $CUT/" "$cfg"; fi
  echo "$cfg"
}
run() { # name config
  ./target/release/cosim run --config "$2" --out "$out/$1" > "$out/$1.log" 2>&1
  echo "$1: $(grep '^far field' "$out/$1.log" | cut -c1-200)"
}
run main "$(variant main 0.4 '[0.50, 0.60, 0.70]' 1.0 true)"
dirs=("$out/main")
if [ -n "${SENSITIVITY:-}" ]; then
  specs=(
    "re020 0.2 [0.40,0.50,0.60] 1.0 true"
    "re030 0.3 [0.40,0.50,0.60] 1.0 true"
    "re050 0.5 [0.60,0.70,0.80] 1.2 true"
    "re030_nograv 0.3 [0.40,0.50,0.60] 1.0 false"
    "re040_nograv 0.4 [0.50,0.60,0.70] 1.0 false"
  )
  pids=()
  for s in "${specs[@]}"; do
    set -- $s
    cfg=$(variant "$1" "$2" "$3" "$4" "$5")
    run "$1" "$cfg" &
    pids+=($!)
    dirs+=("$out/$1")
    if [ ${#pids[@]} -ge 2 ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
  done
  wait
fi
.venv/bin/python examples/source/summarize.py --out "${REFERENCE:-examples/source/reference}" "${dirs[@]}"
