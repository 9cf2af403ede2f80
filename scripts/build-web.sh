#!/usr/bin/env bash
# Build the explorer into www/ as a self-contained static site: the Rust solver compiled to
# wasm32, its wasm-bindgen JS glue in www/pkg, shrunk by wasm-opt. Copy www/ to any host.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo build --release --lib --target wasm32-unknown-unknown
rm -rf www/pkg
wasm-bindgen --target web --no-typescript --out-dir www/pkg \
  target/wasm32-unknown-unknown/release/bristlebot.wasm
if [ -x node_modules/.bin/wasm-opt ]; then
  node_modules/.bin/wasm-opt -O3 --enable-bulk-memory --enable-nontrapping-float-to-int \
    --enable-sign-ext --enable-mutable-globals \
    www/pkg/bristlebot_bg.wasm -o www/pkg/bristlebot_bg.wasm
fi
ls -l www/pkg
