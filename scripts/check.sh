#!/usr/bin/env bash
# Every test, in the order CI runs them: format, lints, docs, native tests, wasm build, browser
# tests (wasm-bindgen-test in headless Chromium, then the end-to-end suite). Installs what
# is missing first. `make test` and `.ci/run` both run exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."

# Each step's heading says how long the run has taken so far (CI's log shows where time goes).
step() { printf '\n\033[1m== %s\033[0m (at %d s)\n' "$*" "$SECONDS"; }

step "setup"
trap 'kill $(jobs -p) 2>/dev/null || true' EXIT
# On a fresh machine the slow installs run beside the native steps: the system packages
# (Chromium, and Node.js if missing) then the npm tools, which wait on the network, and
# wasm-bindgen-cli, which compiles; the wasm build waits for both. Logs in target/setup-*.log.
mkdir -p target
bash scripts/setup.sh rust-test
background() { # background NAME COMMAND...: run COMMAND with its output in target/setup-NAME.log
  local name=$1
  shift
  "$@" >"target/setup-$name.log" 2>&1 &
  eval "pid_$name=$!"
}
finish() { # finish NAME: wait for a background set-up, show its log, stop if it failed
  local pid
  eval "pid=\$pid_$1"
  if wait "$pid"; then sed 's/^/  /' "target/setup-$1.log" | tail -n 5; else
    cat "target/setup-$1.log" >&2
    echo "check.sh: set-up '$1' failed" >&2
    exit 1
  fi
}
background system bash -c 'bash scripts/setup.sh browser && bash scripts/setup.sh npm'
background bindgen bash scripts/setup.sh bindgen

step "cargo fmt --check"
cargo fmt --all -- --check

step "clippy (native and wasm32, warnings denied)"
cargo clippy --workspace --all-targets -- -D warnings
cargo clippy --lib --target wasm32-unknown-unknown -- -D warnings

step "cargo doc (warnings denied)"
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --lib

step "native tests: build"
# The same optimised code without cross-crate LTO: the ~15 test binaries link in 21 s
# instead of 88 s (the page's wasm and `make build` keep the release profile's LTO).
native_cargo() { CARGO_PROFILE_RELEASE_LTO=false CARGO_PROFILE_RELEASE_CODEGEN_UNITS=16 cargo "$@"; }
native_cargo test --release --no-run --message-format=json-render-diagnostics >target/native-tests.json
# The test executables cargo built (JSON lines; Python 3 is a prerequisite of the project).
mapfile -t test_binaries < <(python3 -c '
import json, sys
for line in open(sys.argv[1]):
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m["profile"]["test"] and m.get("executable"):
        print(m["executable"])' target/native-tests.json)
[ "${#test_binaries[@]}" -gt 10 ] || { echo "check.sh: found only ${#test_binaries[@]} test binaries" >&2; exit 1; }

step "native tests: run, beside the wasm build and wasm-bindgen-test (log: target/native-tests.log)"
# The native tests keep about 1.6 of the two cores busy and the wasm builds end in
# single-threaded steps, so side by side they fill each other's idle core. The binaries run
# directly, one after another as `cargo test` runs them (cargo itself would hold the target
# directory's lock and stall the wasm build); the doc-tests follow with cargo when they end.
# Their output is shown before the end-to-end tests, which time the main thread and run alone.
run_native_tests() {
  local exe status=0
  for exe in "${test_binaries[@]}"; do
    echo "     Running $exe"
    "$exe" || status=1
  done
  return $status
}
run_native_tests >target/native-tests.log 2>&1 &
native_tests=$!

step "wasm build into www/ (after the set-up beside the native steps)"
finish system
finish bindgen
bash scripts/build-web.sh

step "wasm-bindgen-test in headless Chromium"
# Without debug info: its dependencies build in 42 s instead of 49 s on a fresh machine.
CARGO_PROFILE_DEV_DEBUG=false CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner \
  cargo test --target wasm32-unknown-unknown --test wasm_boundary

step "native tests: their results, then the doc-tests"
if wait "$native_tests"; then
  grep -E '^(     Running|test result:)' target/native-tests.log | paste - - | sed -E 's/ +/ /g; s/^ //'
else
  cat target/native-tests.log >&2
  echo "check.sh: the native tests failed (above; also in target/native-tests.log)" >&2
  exit 1
fi
native_cargo test --release --doc

step "end-to-end tests (playwright-core, headless Chromium)"
# One file at a time: the pages compute on both cores (measured: two files at a time made
# the suite slower here, 8.9 min against 8.1-8.7), and the map and retry files time the
# main thread. Nor do the native tests run beside it: at nice 19 they filled the ~30% of
# the cores that /proc/stat shows idle during the suite, but the suite then took as much
# longer as they took (576 s for the e2e files but the map's, against about 455 s), and the
# main-thread timing checks failed beside them.
node --test --test-concurrency=1 tests/e2e/
echo "check.sh: all passed in $SECONDS s"
