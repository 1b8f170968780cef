#!/usr/bin/env bash
# Builds the demo page into www/build/: the npm package (js/dist, copied to build/lib), the
# viewer's wasm (wgpu with WebGPU + WebGL2; wasm-bindgen --target web, npm binaryen wasm-opt),
# the page's TypeScript (tsc --strict), the HTML/CSS and the default mesh. Idempotent; needs the
# wasm32 target and wasm-bindgen-cli 0.2.130 (scripts/setup.sh installs them).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root=$(cd .. && pwd)
target=${CARGO_TARGET_DIR:-$root/target}

bash "$root/js/scripts/build.sh" >/dev/null
[[ -d node_modules/playwright-core && -e node_modules/isovol ]] || npm install --no-audit --no-fund --silent

cargo build --manifest-path "$root/Cargo.toml" -p isovol-viewer --target wasm32-unknown-unknown \
  --profile wasm-release --quiet
rm -rf build && mkdir -p build/viewer build/lib build/assets
wasm-bindgen --target web --out-dir build/viewer --out-name isovol_viewer \
  "$target/wasm32-unknown-unknown/wasm-release/isovol_viewer.wasm"
node "$root/js/node_modules/binaryen/bin/wasm-opt" -Oz --enable-bulk-memory \
  --enable-nontrapping-float-to-int --enable-sign-ext --enable-mutable-globals \
  build/viewer/isovol_viewer_bg.wasm -o build/viewer/isovol_viewer_bg.wasm
node node_modules/typescript/bin/tsc -p tsconfig.json
cp -r "$root/js/dist/." build/lib/
cp index.html style.css build/
cp "$root/assets/bunny.off" build/assets/
echo "demo built: www/build ($(du -sh build | cut -f1); viewer wasm $(gzip -9 -c build/viewer/isovol_viewer_bg.wasm | wc -c) bytes gzip -9)"
