#!/usr/bin/env bash
# Every test, in the order CI runs them: format, lints, docs, native tests, wasm build, browser
# tests (wasm-bindgen-test in headless Chromium, then the end-to-end suite). Installs what
# is missing first. `make test` and `.ci/run` both run exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n\033[1m== %s\033[0m\n' "$*"; }

step "setup"
bash scripts/setup.sh test

step "cargo fmt --check"
cargo fmt --all -- --check

step "clippy (native and wasm32, warnings denied)"
cargo clippy --all-targets -- -D warnings
cargo clippy --lib --target wasm32-unknown-unknown -- -D warnings

step "cargo doc (warnings denied)"
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --lib

step "native tests"
# The same optimised code without cross-crate LTO: the ~15 test binaries link in 21 s
# instead of 88 s (the page's wasm and `make build` keep the release profile's LTO).
CARGO_PROFILE_RELEASE_LTO=false CARGO_PROFILE_RELEASE_CODEGEN_UNITS=16 cargo test --release

step "wasm build into www/"
bash scripts/build-web.sh

step "wasm-bindgen-test in headless Chromium"
CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner \
  cargo test --target wasm32-unknown-unknown --test wasm_boundary

step "end-to-end tests (playwright-core, headless Chromium)"
node --test --test-concurrency=1 tests/e2e/
