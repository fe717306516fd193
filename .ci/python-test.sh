#!/usr/bin/env bash
# CI: the Python package built from source (`pip install ./python`) into a fresh virtual
# environment, then its pytest suite, which compares against target/release/spanfe.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"

# the CLI the tests compare against (already built by `cargo test --release`)
cargo build --release --bin spanfe

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
python3 -m venv "$work/venv"
py="$work/venv/bin/python"
"$py" -m pip install --quiet --upgrade pip
"$py" -m pip install --quiet maturin pytest numpy pandas

# the bindings' Cargo.lock pins the same dependency versions as the root crate's, so the
# release artifacts `cargo test --release` left in target/ are reused by the wheel build
start=$(date +%s)
CARGO_TARGET_DIR="$root/target" "$py" -m pip install --quiet ./python
echo "python: wheel built and installed in $(( $(date +%s) - start )) s"

# run from outside the source tree, so `import spanfe` is the installed package
cd "$work"
status=0
SPANFE_BIN="$root/target/release/spanfe" "$py" -m pytest -q -p no:cacheprovider \
    "$root/python/tests" || status=$?
if [ "$status" -eq 5 ]; then
    echo "python: pytest collected no tests" >&2
    exit 1
fi
exit "$status"
