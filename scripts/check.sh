#!/usr/bin/env bash
# Every test, in the order CI runs them: format, lints, docs, native tests, wasm build, browser
# tests (wasm-bindgen-test in headless Chromium, the end-to-end suite, then the smoke suite
# in Chromium, Firefox and WebKit). Installs what
# is missing first. `make test` and `.ci/run` both run exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."

# Each step's heading says how long the run has taken so far (CI's log shows where time goes).
step() { printf '\n\033[1m== %s\033[0m (at %d s)\n' "$*" "$SECONDS"; }

# finish NAME PID: wait for a background set-up, show the end of its log, stop if it failed.
finish() {
  if wait "$2"; then sed 's/^/  /' "target/setup-$1.log" | tail -n 5; return; fi
  cat "target/setup-$1.log" >&2
  echo "check.sh: set-up '$1' failed" >&2
  exit 1
}

# The native tests' build: the same optimised code without cross-crate LTO, so that the
# test binaries link several times faster (the page's wasm and `make build` keep the
# release profile's LTO).
native_cargo() { CARGO_PROFILE_RELEASE_LTO=false CARGO_PROFILE_RELEASE_CODEGEN_UNITS=16 cargo "$@"; }

# run_each EXE...: run every executable, as `cargo test` runs them; fails if any failed.
run_each() {
  local exe status=0
  for exe in "$@"; do
    echo "     Running $exe"
    "$exe" || status=1
  done
  return "$status"
}

step "setup"
trap 'kill $(jobs -p) 2>/dev/null || true' EXIT
mkdir -p target
bash scripts/setup.sh rust-test
# On a fresh machine the slow installs run beside the native steps: the system packages
# (the three browsers and Xvfb, and Node.js if missing) then the npm tools, which wait on the network, and
# wasm-bindgen-cli, which compiles; the wasm build waits for both. Logs: target/setup-*.log.
(bash scripts/setup.sh browser && bash scripts/setup.sh npm) >target/setup-system.log 2>&1 &
system_setup=$!
bash scripts/setup.sh bindgen >target/setup-bindgen.log 2>&1 &
bindgen_setup=$!

step "cargo fmt --check"
cargo fmt --all -- --check

step "clippy (native and wasm32, warnings denied)"
cargo clippy --workspace --all-targets -- -D warnings
cargo clippy --lib --target wasm32-unknown-unknown -- -D warnings

step "cargo doc (warnings denied)"
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --lib

step "native tests: build"
native_cargo test --release --no-run --message-format=json-render-diagnostics >target/native-tests.json
node scripts/test-executables.mjs target/native-tests.json >target/native-tests.list
mapfile -t test_binaries <target/native-tests.list
[ "${#test_binaries[@]}" -gt 10 ] || { echo "check.sh: found only ${#test_binaries[@]} test binaries" >&2; exit 1; }

step "native tests: run, beside the wasm build and wasm-bindgen-test (log: target/native-tests.log)"
# The native tests keep most of two cores busy and the wasm builds end in single-threaded
# steps, so side by side they fill each other's idle core. The binaries run
# directly (cargo would hold the target directory's lock and stall the wasm build); the
# doc-tests follow with cargo when they end. Their output is shown before the end-to-end
# tests, which time the main thread and run alone.
run_each "${test_binaries[@]}" >target/native-tests.log 2>&1 &
native_tests=$!

step "wasm build into www/ (after the set-up beside the native steps)"
finish system "$system_setup"
finish bindgen "$bindgen_setup"
bash scripts/build-web.sh

step "wasm-bindgen-test in headless Chromium"
# Without debug info: its dependencies build faster on a fresh machine.
CARGO_PROFILE_DEV_DEBUG=false CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner \
  cargo test --target wasm32-unknown-unknown --test wasm_boundary

step "native tests: their results, then the doc-tests"
wait "$native_tests" || { cat target/native-tests.log >&2; echo "check.sh: the native tests failed (above; also in target/native-tests.log)" >&2; exit 1; }
grep -E '^(     Running|test result:)' target/native-tests.log | paste - - | sed -E 's/ +/ /g; s/^ //'
native_cargo test --release --doc

step "type check of the page's JavaScript (tsc)"
npx tsc --noEmit -p tsconfig.json

step "end-to-end tests (playwright-core, headless Chromium)"
# One file at a time: the pages compute on both cores (two files at a time made the suite
# slower), and the map and retry files time the main thread. Nor do the native tests run
# beside it: they took the cores' idle share but the suite then took as much longer as
# they took, and the main-thread timing checks failed beside them.
node --test --test-concurrency=1 tests/e2e/

step "smoke tests in Chromium, Firefox and WebKit (tests/smoke)"
# One engine at a time, each through its own driver (tests/smoke/engines.mjs); WebKit's
# MiniBrowser runs on its own Xvfb display.
node --test --test-concurrency=1 tests/smoke/
echo "check.sh: all passed in $SECONDS s"
