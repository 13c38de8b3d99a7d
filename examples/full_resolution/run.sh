#!/usr/bin/env bash
# The full-resolution case of the performance issue: the paper's 1 mm -> 1 cm
# mesh in a 0.6 m sector, with the bead-contact options (cosim.toml). A window
# of it with each time stepping scheme (gravity off unless GRAVITY=1: the
# preload of this mesh takes 38 minutes with FAR=0.25, hours without), timed;
# see README.md for what was measured. Each stability line of runs/*/near.log
# ends with the wall time since the time loop began.
#   bash examples/full_resolution/run.sh [END_LOCAL_S] [END_GLOBAL_S]
# FAR=R (m) adds the fast outer continuum beyond R (target.continuum_beyond) to both
# runs, e.g. FAR=0.25 bash run.sh 5e-3 0 runs the 5 ms case with it (an end of
# 0 skips that scheme). GRAVITY=1 keeps the gravity preload on (the relaxed
# state is written to runs/.preload and reused by later runs of the same target).
set -euo pipefail
cd "$(dirname "$0")"
root=../..
bin=$root/target/release/cosim
[ -x "$bin" ] || (cd "$root" && cargo build --release)
end_local=${1:-2.0e-4}
end_global=${2:-2.0e-5}
mkdir -p runs
far=${FAR:-}
gravity_off=(-e 's/^enabled = true/enabled = false/')
[ -n "${GRAVITY:-}" ] && gravity_off=()
for scheme in local global; do
  end=$end_local
  [ "$scheme" = global ] && end=$end_global
  [ "$end" = 0 ] && continue
  far_key=""
  [ -n "$far" ] && far_key="s/^mode = \"discrete\".*/mode = \"discrete\"\ncontinuum_beyond = $far/"
  sed -e "s/^end = .*/end = $end/" "${gravity_off[@]}" \
      -e 's/^snapshots = .*/snapshots = []/' -e "s/^stepping = .*/stepping = \"$scheme\"/" \
      ${far_key:+-e "$far_key"} cosim.toml > runs/$scheme.toml
  /usr/bin/time -v "$bin" run --stage near --config runs/$scheme.toml --out runs/$scheme 2> runs/$scheme.time
  grep -E "Maximum resident|Elapsed" runs/$scheme.time
done
