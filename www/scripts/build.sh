#!/usr/bin/env bash
# Builds the demo page into www/build/: the npm package (js/dist, copied to build/lib), three.js
# (its ES modules and the loaders the page uses, copied from the package's devDependency), the
# page's TypeScript (tsc --strict), the HTML/CSS and the default mesh. Idempotent; needs the
# wasm32 target and wasm-bindgen-cli 0.2.130 (scripts/setup.sh installs them).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root=$(cd .. && pwd)

# ISOVOL_JS_BUILT=1: js/dist is already built (CI builds and tests it just before).
if [[ "${ISOVOL_JS_BUILT:-}" != 1 || ! -f "$root/js/dist/index.js" ]]; then
  echo "building the npm package (js/scripts/build.sh: three wasm builds, 2-7 min cold)"
  bash "$root/js/scripts/build.sh"
fi
[[ -d node_modules/playwright-core && -e node_modules/isovol && -x node_modules/.bin/esbuild ]] || npm install --no-audit --no-fund --silent

echo "building the page (tsc --strict) into www/build"
rm -rf build && mkdir -p build/lib build/assets build/three/addons
node node_modules/typescript/bin/tsc -p tsconfig.json
cp -r "$root/js/dist/." build/lib/
# three's modules, minified (three ships none): each stays an ES module of its own, so the
# import map resolves them as before and a page on WebGL2 never fetches the WebGPU renderer.
three="$root/js/node_modules/three"
minify() { node_modules/.bin/esbuild "$1" --minify --format=esm --log-level=warning --outfile="$2"; }
for f in three.core three.module three.webgpu three.tsl; do minify "$three/build/$f.js" "build/three/$f.js"; done
for f in loaders/{GLTFLoader,OBJLoader,MTLLoader,PLYLoader} utils/{BufferGeometryUtils,SkeletonUtils} environments/RoomEnvironment; do
  minify "$three/examples/jsm/$f.js" "build/three/addons/$f.js"
done
cp index.html style.css build/
cp "$root/assets/bunny.off" build/assets/
gz() { cat "$@" | gzip -9 | wc -c; }
lib=$(( $(gz build/lib/index.js build/lib/types.js build/lib/arguments.js build/lib/deformer.js build/lib/lattice.js build/lib/wasm.js build/lib/errors.js build/lib/device.js build/lib/surface.js build/lib/three.js build/lib/geometryBinding.js build/lib/sceneBinding.js \
  build/lib/latticeHelper.js build/lib/latticeControls.js build/lib/latticeControlsTypes.js build/lib/gizmoScreen.js build/lib/updateQueue.js \
  build/lib/latticeTarget.js build/lib/picking.js build/lib/gestures.js) ))
page=$(gz build/app/*.js build/index.html build/style.css)
core=$(gz build/three/three.core.js)
loaders=$(gz build/three/addons/*/*.js)
echo "demo built: www/build ($(du -sh build | cut -f1)); gzip -9 bytes: page $page, isovol JS $lib," \
  "wasm $(gz build/lib/wasm/isovol_bg.wasm) (threaded $(gz build/lib/wasm-threads/isovol_bg.wasm)), three core $core," \
  "WebGPU renderer $(gz build/three/three.webgpu.js build/three/three.tsl.js), WebGL renderer $(gz build/three/three.module.js), loaders $loaders"
