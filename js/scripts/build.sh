#!/usr/bin/env bash
# Builds the npm package: the wasm bindings (cargo + wasm-bindgen --target web), wasm-opt -Oz
# (npm binaryen; never Debian's binaryen 108, which corrupts wasm-bindgen output), then tsc.
# Output: js/dist/ (what `npm pack` ships). Idempotent; needs the wasm32 target and
# wasm-bindgen-cli 0.2.130 (see .ci/run).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root=$(cd .. && pwd)

[[ -d node_modules ]] || npm install --no-audit --no-fund --silent

cargo build --manifest-path "$root/Cargo.toml" -p isovol-wasm --target wasm32-unknown-unknown \
  --profile wasm-release --quiet
rm -rf dist && mkdir -p dist/wasm
wasm-bindgen --target web --out-dir dist/wasm --out-name isovol \
  "$root/target/wasm32-unknown-unknown/wasm-release/isovol_wasm.wasm"
node node_modules/binaryen/bin/wasm-opt -Oz --enable-bulk-memory --enable-nontrapping-float-to-int \
  --enable-sign-ext --enable-mutable-globals dist/wasm/isovol_bg.wasm -o dist/wasm/isovol_bg.wasm
npx tsc -p tsconfig.json
raw=$(stat -c %s dist/wasm/isovol_bg.wasm)
gz=$(gzip -9 -c dist/wasm/isovol_bg.wasm | wc -c)
echo "isovol_bg.wasm: $raw bytes, $gz bytes gzip -9"
