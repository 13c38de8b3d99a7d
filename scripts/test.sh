#!/usr/bin/env bash
# The test command: set-up, formatting, references, lints, Rust tests, Python tests.
#
#   bash scripts/test.sh          the normal tier (what CI runs)
#   bash scripts/test.sh --slow   the normal tier, then the slow tier: the slow
#                                 verifications, in release, and their wall time
#
# A slow verification is a Rust integration test (a file in tests/ or
# <crate>/tests/) marked #[ignore = "slow tier ..."]; the slow tier runs the
# ignored tests of those files, and only of those (other ignored tests are
# generators or visual checks: seismic_io/src/mseed_tests.rs,
# src/study/figures.rs).
set -euo pipefail
cd "$(dirname "$0")/.."

slow=0
for arg in "$@"; do
  case "$arg" in
    --slow) slow=1 ;;
    -h | --help)
      sed -n '2,12s/^# \{0,1\}//p' "$0"
      exit 0
      ;;
    *)
      echo "test.sh: unknown argument '$arg' (valid: --slow, --help)" >&2
      exit 2
      ;;
  esac
done

bash scripts/setup.sh
export IOX2_LOG_LEVEL=${IOX2_LOG_LEVEL:-Error}
cargo fmt --all -- --check
# Every file reference in the code and docs resolves (docs/ is the
# documentation a clone carries).
.venv/bin/python scripts/check_references.py
.venv/bin/python -m doctest scripts/check_references.py
cargo clippy --workspace --all-targets -- -D warnings
cargo test --workspace
if [ -d python/tests ]; then
  .venv/bin/python -m pytest -q python
fi

[ "$slow" = 1 ] || exit 0

# The slow tier: "<package> <test file>" for each file with a slow-tier test.
slow_targets=()
while IFS= read -r f; do
  case "$f" in
    tests/*.rs) pkg=cosim ;;
    */tests/*.rs) pkg=${f%%/*} ;;
    *)
      echo "test.sh: $f: a slow-tier test must be an integration test (in tests/ or <crate>/tests/)" >&2
      exit 1
      ;;
  esac
  slow_targets+=("$pkg $(basename "$f" .rs)")
done < <(grep -rl --include='*.rs' '#\[ignore = "slow tier' \
  src tests near_field far_field coupler seismic_io 2>/dev/null | grep -v '/target/' | sort)
if [ ${#slow_targets[@]} -eq 0 ]; then
  echo "test.sh: no slow-tier tests found (#[ignore = \"slow tier ...\"])" >&2
  exit 1
fi
start=$SECONDS
for t in "${slow_targets[@]}"; do
  read -r pkg name <<<"$t"
  cargo test --release -p "$pkg" --test "$name" --no-run
done
built=$SECONDS
rc=0
for t in "${slow_targets[@]}"; do
  read -r pkg name <<<"$t"
  echo "slow tier: cargo test --release -p $pkg --test $name -- --ignored"
  cargo test --release -p "$pkg" --test "$name" -- --ignored || rc=$?
done
end=$SECONDS
echo "slow tier: $((end - start)) s wall ($((built - start)) s release build, $((end - built)) s tests):" \
  "$([ $rc -eq 0 ] && echo passed || echo "FAILED (exit $rc)")"
exit $rc
