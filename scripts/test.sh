#!/usr/bin/env bash
# The test command of README.md. Stages, each timed on stderr, every one run even when an
# earlier one failed (the exit status is 1 if any failed):
#   rust    cargo test --release --workspace: the one integration-test binary tests/it (the
#           fast suite, the library's own unit tests and its documentation's example in
#           tests/it/units; the slow end-to-end cases are #[ignore]d and .ci/run runs
#           them) and the binary's unit tests; it also builds target/release/corral and the
#           Python binding's crate that the python stage reuses (with `--tests` and the
#           doctests apart, a fresh clone's python stage took 80 s longer and the doctests
#           built the library again, 100 s)
#   slurm   scripts/slurm/test.sh: a single-node SLURM cluster when slurm-wlm and munge
#           are installed (.ci/run installs them), else the array script's commands by hand
#   python  the binding's wheel built by maturin against the same target directory (the
#           crate is not built again), installed into target/py-venv with pytest, numpy
#           and matplotlib from PyPI, and python/tests run from outside the repository
set -uo pipefail
cd "$(dirname "$0")/.."
failed=()
start=$SECONDS
stage() {
  local name=$1 t0=$SECONDS
  shift
  echo "== $name" >&2
  if "$@"; then
    echo "== $name: passed in $((SECONDS - t0)) s" >&2
  else
    echo "== $name: FAILED in $((SECONDS - t0)) s" >&2
    failed+=("$name")
  fi
}

rust() {
  cargo test --release --workspace
}

slurm() {
  [ -x target/release/corral ] || cargo build --release --bin corral
  scripts/slurm/test.sh target/release/corral
}

python() {
  local venv=target/py-venv
  if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv" || return 1
  fi
  "$venv/bin/pip" install -q --upgrade pip > /dev/null &&
    "$venv/bin/pip" install -q maturin pytest numpy matplotlib || return 1
  rm -rf target/wheels
  # the workspace's target directory and the rust stage's features: corral is reused
  "$venv/bin/maturin" build --release --quiet -m python/Cargo.toml -o target/wheels || return 1
  "$venv/bin/pip" install -q --force-reinstall --no-deps target/wheels/*.whl || return 1
  # from outside the repository, so that `import corral` is the installed package
  (cd target && CORRAL_BIN="$PWD/release/corral" "py-venv/bin/python" -m pytest -q -p no:cacheprovider ../python/tests)
}

stage rust rust
stage slurm slurm
stage python python
echo "== all stages: $((SECONDS - start)) s${failed:+; failed: ${failed[*]}}" >&2
[ ${#failed[@]} -eq 0 ]
