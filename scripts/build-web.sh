#!/usr/bin/env bash
# Build the explorer into www/ as a self-contained static site: the Rust solver compiled to
# wasm32 twice, each with its wasm-bindgen JS glue and shrunk by wasm-opt:
#   www/pkg/       scalar (every browser with WebAssembly)
#   www/pkg-simd/  with 128-bit wasm SIMD (RUSTFLAGS=-C target-feature=+simd128, own target
#                  dir), the module only: its glue is the same file as pkg/'s (checked)
# The page (www/js/solver.js) picks one at load by feature detection and hands the compiled
# module to its workers. Copy www/ to any host.
set -euo pipefail
cd "$(dirname "$0")/.."

TARGET_DIR="${CARGO_TARGET_DIR:-target}"
SIMD_TARGET_DIR="$TARGET_DIR/wasm-simd"
OPT_FLAGS=(-O3 --enable-bulk-memory --enable-nontrapping-float-to-int
  --enable-sign-ext --enable-mutable-globals)

# build_one OUT_DIR TARGET_DIR [extra wasm-opt flags...]
build_one() {
  local out="$1" target="$2"
  shift 2
  rm -rf "$out"
  wasm-bindgen --target web --no-typescript --out-dir "$out" \
    "$target/wasm32-unknown-unknown/release/bristlebot.wasm"
  if [ -x node_modules/.bin/wasm-opt ]; then
    node_modules/.bin/wasm-opt "${OPT_FLAGS[@]}" "$@" \
      "$out/bristlebot_bg.wasm" -o "$out/bristlebot_bg.wasm"
  fi
}

# The two builds side by side: each ends in one long single-threaded step (the crate at one
# codegen unit, then the whole-program LTO), so together they keep two cores busy. The SIMD
# build's output goes to its log (shown if it fails).
mkdir -p "$SIMD_TARGET_DIR"
simd_log="$SIMD_TARGET_DIR/build.log"
RUSTFLAGS="${RUSTFLAGS:-} -C target-feature=+simd128" \
  cargo build --release --lib --target wasm32-unknown-unknown --target-dir "$SIMD_TARGET_DIR" \
  >"$simd_log" 2>&1 &
simd_build=$!
cargo build --release --lib --target wasm32-unknown-unknown --target-dir "$TARGET_DIR"
if ! wait "$simd_build"; then
  cat "$simd_log" >&2
  echo "build-web.sh: the SIMD build failed" >&2
  exit 1
fi
# wasm-bindgen and wasm-opt of the two side by side as well (wasm-opt keeps about one core).
build_one www/pkg-simd "$SIMD_TARGET_DIR" --enable-simd >"$simd_log" 2>&1 &
simd_opt=$!
build_one www/pkg "$TARGET_DIR"
if ! wait "$simd_opt"; then
  cat "$simd_log" >&2
  echo "build-web.sh: wasm-bindgen or wasm-opt of the SIMD build failed" >&2
  exit 1
fi

# The page imports the one glue in pkg/ for either module: the two must be the same file.
cmp -s www/pkg/bristlebot.js www/pkg-simd/bristlebot.js ||
  { echo "build-web.sh: the scalar and SIMD glue differ" >&2; exit 1; }
rm www/pkg-simd/bristlebot.js
ls -l www/pkg www/pkg-simd
