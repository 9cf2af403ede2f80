#!/usr/bin/env bash
# Install whatever is missing for building (`setup.sh build`) or also testing
# (`setup.sh test`) the explorer. Idempotent: each step checks first and skips when done.
# The parts can also be run alone (scripts/check.sh runs the slow ones side by side):
#   setup.sh rust      the wasm32 target (and for tests clippy and rustfmt: `rust-test`)
#   setup.sh bindgen   wasm-bindgen-cli at the version in Cargo.lock (a few minutes, once)
#   setup.sh npm       the pinned npm tools (npm ci)
#   setup.sh browser   Debian's chromium, chromium-driver, firefox-esr, webkit2gtk-driver, xvfb
set -euo pipefail
cd "$(dirname "$0")/.."

want=${1:-build}
say() { printf '\033[1msetup:\033[0m %s\n' "$*"; }
# apt-get needs root; use sudo when not root (CI and the dev machines run as root).
SUDO=""
[ "$(id -u)" = 0 ] || SUDO="sudo"

setup_rust() {
  if ! command -v cargo >/dev/null 2>&1; then
    echo "setup: cargo is not installed; install Rust with rustup first" >&2
    exit 1
  fi
  if ! rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown; then
    say "adding the wasm32-unknown-unknown target"
    rustup target add wasm32-unknown-unknown
  fi
}

setup_rust_test() {
  setup_rust
  if ! rustup component list --installed 2>/dev/null | grep -q '^clippy'; then
    rustup component add clippy
  fi
  if ! rustup component list --installed 2>/dev/null | grep -q '^rustfmt'; then
    rustup component add rustfmt
  fi
}

# The wasm-bindgen CLI must match the library version pinned in Cargo.toml/Cargo.lock.
# Without default features: no TLS stack (ring, rustls), which the CLI and its test runner
# (talking to chromedriver on loopback) do not need; a third less to compile.
setup_bindgen() {
  local version
  version=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
  if [ "$(wasm-bindgen --version 2>/dev/null | awk '{print $2}')" != "$version" ]; then
    say "installing wasm-bindgen-cli $version (about a minute, once)"
    # With a cargo home of its own (its crates downloaded again, into target/): `cargo
    # install` holds the package-cache lock until it is done, and would stall every other
    # cargo command of scripts/check.sh, which runs this beside them. The binaries go where
    # a plain `cargo install` puts them.
    # Unoptimised (opt-level 0): measured on a fresh target dir, 115 s of CPU to compile
    # instead of 273 s at the release profile's opt-level 3, and on CI it compiles beside
    # clippy and the native tests; the CLI then takes 0.6 s instead of 0.2 s per module.
    local root=${CARGO_HOME:-$HOME/.cargo}
    mkdir -p target/bindgen-cargo-home
    CARGO_HOME="$PWD/target/bindgen-cargo-home" CARGO_PROFILE_RELEASE_OPT_LEVEL=0 \
      cargo install wasm-bindgen-cli --version "$version" --no-default-features --root "$root"
  fi
}

setup_npm() {
  if [ ! -x node_modules/.bin/wasm-opt ] || [ ! -d node_modules/playwright-core ] || [ ! -d node_modules/axe-core ] ||
    [ ! -d node_modules/typescript ] || [ ! -d node_modules/puppeteer-core ] || [ ! -d node_modules/selenium-webdriver ]; then
    if ! command -v npm >/dev/null 2>&1; then
      say "installing Node.js and npm"
      $SUDO apt-get update -qq && $SUDO apt-get install -y -qq nodejs npm
    fi
    say "installing the pinned npm tools (npm ci)"
    npm ci --no-audit --no-fund
  fi
}

# The three engines of the smoke suite (tests/smoke): Chromium with ChromeDriver (also the
# end-to-end suite's and wasm-bindgen-test's), Firefox ESR, and WebKitGTK's WebDriver with
# its MiniBrowser (from libwebkit2gtk) under Xvfb. One apt-get for whatever is missing.
setup_browser() {
  local missing=()
  command -v chromium >/dev/null 2>&1 || missing+=(chromium)
  command -v chromedriver >/dev/null 2>&1 || missing+=(chromium-driver)
  command -v firefox-esr >/dev/null 2>&1 || missing+=(firefox-esr)
  command -v WebKitWebDriver >/dev/null 2>&1 || missing+=(webkit2gtk-driver)
  command -v xvfb-run >/dev/null 2>&1 || missing+=(xvfb xauth)
  if [ "${#missing[@]}" -gt 0 ]; then
    say "installing the browsers for the tests: ${missing[*]}"
    $SUDO apt-get update -qq
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"
  fi
}

case "$want" in
  build) setup_rust; setup_bindgen; setup_npm ;;
  test) setup_rust_test; setup_bindgen; setup_npm; setup_browser ;;
  rust) setup_rust ;;
  rust-test) setup_rust_test ;;
  bindgen) setup_bindgen ;;
  npm) setup_npm ;;
  browser) setup_browser ;;
  *) echo "setup.sh: unknown part '$want' (build, test, rust, rust-test, bindgen, npm, browser)" >&2; exit 2 ;;
esac
