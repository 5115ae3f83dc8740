#!/usr/bin/env bash
# Runs every test of sphflume on a fresh machine: builds the workspace once (dev profile, physics optimised),
# runs the Rust tests, packages the FMUs, then creates .venv with the pinned Python test requirements, builds the
# second FMI importer (tests/fmu/rust_fmi) and runs the Python tests against the real binary.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_INCREMENTAL="${CARGO_INCREMENTAL:-0}"

echo "== cargo build (dev profile, all targets)"
cargo build --workspace --all-targets --locked
echo "== cargo test"
# --nocapture so the validation tests' measured errors appear in the log.
cargo test --workspace --locked -- --nocapture

echo "== FMUs (dev profile: the library this build made)"
cargo run --locked -p sphflume-fmu --bin package-fmu

echo "== Python tests"
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
.venv/bin/pip install --quiet --disable-pip-version-check -r requirements-test.txt
# The Python client (python/), as a user installs it; the tests import it from .venv.
.venv/bin/pip install --quiet --disable-pip-version-check ./python

echo "== A second FMI importer (tests/fmu/rust_fmi: the fmi crate)"
# Its bindgen needs libclang: the libclang wheel from requirements-test.txt, with the C compiler's own headers
# (stddef.h) on the include path. About 2 minutes on 2 cores.
LIBCLANG_PATH="$(.venv/bin/python -c 'import clang, pathlib; print(pathlib.Path(clang.__file__).parent / "native")')" \
  BINDGEN_EXTRA_CLANG_ARGS="-I$(cc -print-file-name=include)" \
  cargo build --locked --manifest-path tests/fmu/rust_fmi/Cargo.toml --target-dir target
SPHFLUME_BIN="$PWD/target/debug/sphflume" SPHFLUME_FMU_DIR="$PWD/target/fmu" SPHFLUME_RUST_FMI="$PWD/target/debug/rust-fmi-drive" \
  .venv/bin/python -m pytest -q tests/python

echo "== A copy of the repository alone (scripts/clone_check.sh)"
bash scripts/clone_check.sh
