#!/usr/bin/env bash
# Install whatever is missing for building (`setup.sh build`) or also testing
# (`setup.sh test`) the explorer. Idempotent: each step checks first and skips when done.
set -euo pipefail
cd "$(dirname "$0")/.."

want=${1:-build}
say() { printf '\033[1msetup:\033[0m %s\n' "$*"; }
# apt-get needs root; use sudo when not root (CI and the dev machines run as root).
SUDO=""
[ "$(id -u)" = 0 ] || SUDO="sudo"

# The wasm-bindgen CLI must match the library version pinned in Cargo.toml/Cargo.lock.
wasm_bindgen_version=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)

if ! command -v cargo >/dev/null 2>&1; then
  echo "setup: cargo is not installed; install Rust with rustup first" >&2
  exit 1
fi

if ! rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown; then
  say "adding the wasm32-unknown-unknown target"
  rustup target add wasm32-unknown-unknown
fi

if [ "$(wasm-bindgen --version 2>/dev/null | awk '{print $2}')" != "$wasm_bindgen_version" ]; then
  say "installing wasm-bindgen-cli $wasm_bindgen_version (about 3 minutes, once)"
  cargo install wasm-bindgen-cli --version "$wasm_bindgen_version"
fi

if [ ! -x node_modules/.bin/wasm-opt ] || { [ "$want" = test ] && { [ ! -d node_modules/playwright-core ] || [ ! -d node_modules/axe-core ]; }; }; then
  if ! command -v npm >/dev/null 2>&1; then
    say "installing Node.js and npm"
    $SUDO apt-get update -qq && $SUDO apt-get install -y -qq nodejs npm
  fi
  say "installing the pinned npm tools (npm ci)"
  npm ci --no-audit --no-fund
fi

if [ "$want" = test ]; then
  if ! command -v chromium >/dev/null 2>&1 || ! command -v chromedriver >/dev/null 2>&1; then
    say "installing Chromium and ChromeDriver for the browser tests"
    $SUDO apt-get update -qq
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver
  fi
  if ! rustup component list --installed 2>/dev/null | grep -q '^clippy'; then
    rustup component add clippy
  fi
  if ! rustup component list --installed 2>/dev/null | grep -q '^rustfmt'; then
    rustup component add rustfmt
  fi
fi
