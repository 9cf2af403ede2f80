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
cargo clippy --all-targets -- -D warnings
cargo clippy --lib --target wasm32-unknown-unknown -- -D warnings

step "cargo doc (warnings denied)"
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --lib

step "native tests: build"
# The same optimised code without cross-crate LTO: the ~20 test binaries link in 21 s
# instead of 88 s (the page's wasm and `make build` keep the release profile's LTO). The
# tests themselves run beside the end-to-end suite (below).
native_test() { CARGO_PROFILE_RELEASE_LTO=false CARGO_PROFILE_RELEASE_CODEGEN_UNITS=16 cargo test --release "$@"; }
native_test --no-run

step "wasm build into www/ (after the set-up beside the native steps)"
finish system
finish bindgen
bash scripts/build-web.sh

step "wasm-bindgen-test in headless Chromium"
# Without debug info: its dependencies build in 42 s instead of 49 s on a fresh machine.
CARGO_PROFILE_DEV_DEBUG=false CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner \
  cargo test --target wasm32-unknown-unknown --test wasm_boundary

# The one e2e file with a clock check (no long task on the main thread while the map
# computes) runs first, alone: measured, the check failed in 2 of 3 runs with the native
# tests running beside it even at nice 19 (nice shares out CPU time, not the caches and
# memory bandwidth, nor the host's hardware threads behind this VM's two vCPUs).
CLOCK_CHECKED=(tests/e2e/map.test.mjs)
step "end-to-end tests with a clock check, alone: ${CLOCK_CHECKED[*]}"
e2e_status=0
node --test --test-concurrency=1 "${CLOCK_CHECKED[@]}" || e2e_status=$?

step "native tests (at low priority, beside the other end-to-end tests; output in target/native-tests.log)"
# Measured (/proc/stat over two e2e files): the end-to-end suite leaves about 30% of the two
# cores idle (pages waiting on frames, timers and the browser's IPC), more than the native
# tests' ~200 s of CPU, so they run there at nice 19 and the suite gets the cores whenever it
# wants them. No native test is timed. The native log is shown when both are done.
nice -n 19 bash -c "$(declare -f native_test); native_test" >target/native-tests.log 2>&1 &
native_tests=$!

step "the other end-to-end tests (playwright-core, headless Chromium)"
# One file at a time: the pages compute on both cores (measured: two files at a time made
# the suite slower here, 8.9 min against 8.1-8.7).
others=()
for f in tests/e2e/*.test.mjs; do
  [[ " ${CLOCK_CHECKED[*]} " == *" $f "* ]] || others+=("$f")
done
node --test --test-concurrency=1 "${others[@]}" || e2e_status=$?

step "native tests: their output"
native_status=0
wait "$native_tests" || native_status=$?
cat target/native-tests.log
if [ "$native_status" -ne 0 ]; then echo "check.sh: native tests failed" >&2; exit "$native_status"; fi
if [ "$e2e_status" -ne 0 ]; then echo "check.sh: end-to-end tests failed" >&2; exit "$e2e_status"; fi
echo "check.sh: all passed in $SECONDS s"
