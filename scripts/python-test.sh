#!/usr/bin/env bash
# The Python package's tests (python/tests, pytest) in a fresh virtual environment: builds the
# command-line binary (the tests compare against it) and the abi3 wheel from this checkout,
# installs the wheel, runs pytest. Needs python3 (>= 3.9) with venv and pip, and PyPI.
# Usage: scripts/python-test.sh [pytest arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
start=$(date +%s)

work=$(mktemp -d "${TMPDIR:-/tmp}/rotorsweep-pytest.XXXXXX")
trap 'rm -rf "$work"' EXIT

python3 -m venv "$work/venv"
py="$work/venv/bin/python"
"$py" -m pip install --quiet --upgrade pip
"$py" -m pip install --quiet maturin pytest pandas pyarrow numpy

cargo build --release --locked --bin rotorsweep
# the wheel into $work/wheels; Cargo builds into the workspace's target/ as everything else
"$work/venv/bin/maturin" build --release --locked --quiet \
  --manifest-path python/Cargo.toml --interpreter "$py" --out "$work/wheels"
"$py" -m pip install --quiet "$work"/wheels/rotorsweep-*.whl

# from outside the checkout, so that `import rotorsweep` is the installed wheel
cd "$work"
ROTORSWEEP_BIN="$root/target/release/rotorsweep" "$py" -m pytest -v -s "$root/python/tests" "$@"
echo "python-test: $(( $(date +%s) - start )) s"
