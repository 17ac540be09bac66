#!/usr/bin/env bash
# The test command of README.md: the Rust tests, the SLURM pattern (scripts/slurm/test.sh:
# a single-node cluster when slurm-wlm and munge are installed, else the array script's
# commands by hand), then the Python binding's tests in a virtual environment of its own
# (target/py-venv; maturin, pytest, numpy and matplotlib from PyPI), built from python/
# with pip as a user installs it.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --release
# the command line the SLURM and Python tests run
cargo build --release --bin corral
scripts/slurm/test.sh target/release/corral
VENV=target/py-venv
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV"
fi
"$VENV/bin/pip" install -q --upgrade pip >/dev/null
"$VENV/bin/pip" install -q maturin pytest numpy matplotlib
"$VENV/bin/pip" install -q ./python
# run from outside the repository so that `import corral` is the installed package
(cd target && CORRAL_BIN="$PWD/release/corral" "py-venv/bin/python" -m pytest -q -p no:cacheprovider ../python/tests)
