#!/usr/bin/env bash
# Builds the npm package: the wasm bindings (cargo + wasm-bindgen --target web), wasm-opt -Oz
# (npm binaryen; never Debian's binaryen 108, which corrupts wasm-bindgen output), then tsc.
# Output: js/dist/ (what `npm pack` ships). Idempotent; needs the wasm32 target and
# wasm-bindgen-cli 0.2.130 (see .ci/run).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root=$(cd .. && pwd)
target=${CARGO_TARGET_DIR:-$root/target}

[[ -d node_modules ]] || npm install --no-audit --no-fund --silent

cargo build --manifest-path "$root/Cargo.toml" -p isovol-wasm --target wasm32-unknown-unknown \
  --profile wasm-release --quiet
rm -rf dist && mkdir -p dist/wasm
wasm-bindgen --target web --out-dir dist/wasm --out-name isovol \
  "$target/wasm32-unknown-unknown/wasm-release/isovol_wasm.wasm"
node node_modules/binaryen/bin/wasm-opt -Oz --enable-bulk-memory --enable-nontrapping-float-to-int \
  --enable-sign-ext --enable-mutable-globals dist/wasm/isovol_bg.wasm -o dist/wasm/isovol_bg.wasm
# tsc resolves `./wasm/isovol.js` through rootDirs [src, dist] (the glue's .d.ts is generated).
node node_modules/typescript/bin/tsc -p tsconfig.json

size() { # label, files...: raw and gzip -9 bytes of the files concatenated
  local label=$1; shift
  echo "$label: $(cat "$@" | wc -c) bytes, $(cat "$@" | gzip -9 | wc -c) bytes gzip -9"
}
size "isovol_bg.wasm" dist/wasm/isovol_bg.wasm
size "JS glue (wasm/isovol.js)" dist/wasm/isovol.js
size "JS API (index.js + errors.js + device.js)" dist/index.js dist/errors.js dist/device.js
size "three adapter (three.js)" dist/three.js
echo "download (wasm + glue + API, each gzip -9): $(( $(gzip -9 -c dist/wasm/isovol_bg.wasm | wc -c) \
  + $(gzip -9 -c dist/wasm/isovol.js | wc -c) + $(cat dist/index.js dist/errors.js dist/device.js | gzip -9 | wc -c) )) bytes"
