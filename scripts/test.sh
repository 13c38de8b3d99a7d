#!/usr/bin/env bash
# The test command: set-up, formatting, references, lints, Rust tests, Python tests.
set -euo pipefail
cd "$(dirname "$0")/.."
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
