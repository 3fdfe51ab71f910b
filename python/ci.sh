#!/usr/bin/env bash
# The Python bindings: build the package into a fresh virtual environment, as a user would
# (`pip install ./python`: maturin from the Python package registry, the crates from crates.io), and run the pytest
# suite against the release binary of this checkout.
#
# Venv: $GRANCASIMIR_VENV, default target/py-venv (under the gitignored target/). The Rust build shares target/
# with the main crate (CARGO_TARGET_DIR), so dependencies compiled for it alike are not compiled again.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
venv=${GRANCASIMIR_VENV:-$root/target/py-venv}
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$root/target}

cargo fmt --check --manifest-path python/Cargo.toml
cargo clippy --release --quiet --all-targets --manifest-path python/Cargo.toml -- -D warnings
cargo build --release --quiet --bin grancasimir # the command line the tests compare with
if [ -e "$venv" ] && [ ! -f "$venv/pyvenv.cfg" ]; then
    echo "python/ci.sh: $venv exists and is not a virtual environment; not replacing it" >&2
    exit 1
fi
rm -rf "$venv"
python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check "maturin>=1.9,<2" "numpy>=1.21" "pytest>=7"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check ./python
# From the repository root (the tests read data/configs/), against the installed package, not python/grancasimir.
GRANCASIMIR_BIN="$CARGO_TARGET_DIR/release/grancasimir" "$venv/bin/python" -m pytest -q -p no:cacheprovider \
    --rootdir=python python/tests
