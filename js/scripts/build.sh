#!/usr/bin/env bash
# Builds the npm package: the wasm bindings (cargo + wasm-bindgen --target web), wasm-opt -Oz
# (npm binaryen; never Debian's binaryen 108, which corrupts wasm-bindgen output), then tsc.
# Output: js/dist/ (what `npm pack` ships). Idempotent; needs the wasm32 target and
# wasm-bindgen-cli 0.2.130 (see .ci/run).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root=$(cd .. && pwd)
target=${CARGO_TARGET_DIR:-$root/target}

# A devDependency added since the last install (gltfpack, the tests' packer) triggers one more.
[[ -d node_modules/gltfpack && -d node_modules/gltf-validator ]] || npm install --no-audit --no-fund --silent

opt() { # in.wasm out.wasm: npm binaryen (the features are read from the module's own section)
  node node_modules/binaryen/bin/wasm-opt -Oz --enable-bulk-memory --enable-nontrapping-float-to-int \
    --enable-sign-ext --enable-mutable-globals "$@"
}
rm -rf dist && mkdir -p dist/wasm dist/wasm-threads dist/surface-wasm

# The single-threaded build (stable Rust; SIMD128 kernels): what Node and non-isolated pages run.
echo "building the single-threaded wasm (cargo, wasm-release)"
cargo build --manifest-path "$root/Cargo.toml" -p isovol-wasm --target wasm32-unknown-unknown \
  --profile wasm-release --quiet
wasm-bindgen --target web --out-dir dist/wasm --out-name isovol \
  "$target/wasm32-unknown-unknown/wasm-release/isovol_wasm.wasm"
opt dist/wasm/isovol_bg.wasm -o dist/wasm/isovol_bg.wasm

# The surface editor (feature `surface`, no WebGPU): its own module, loaded only by `Surface`.
echo "building the surface editor's wasm (cargo, wasm-release)"
cargo build --manifest-path "$root/Cargo.toml" -p isovol-wasm --no-default-features --features surface \
  --target wasm32-unknown-unknown --profile wasm-release --quiet
wasm-bindgen --target web --out-dir dist/surface-wasm --out-name isovol_surface \
  "$target/wasm32-unknown-unknown/wasm-release/isovol_wasm.wasm"
opt dist/surface-wasm/isovol_surface_bg.wasm -o dist/surface-wasm/isovol_surface_bg.wasm

# The threaded build (feature `threads`): std rebuilt with atomics on nightly, a shared memory
# imported from JS (up to 4 GiB, what the single build may grow to; the TLS exports let each
# worker set up its thread-local storage), rayon on Web Workers (wasm-bindgen-rayon, its
# bundler-free worker script). Its own target directory, so the two builds do not evict each
# other's artifacts.
echo "building the threaded wasm (cargo +nightly -Z build-std, +atomics,+bulk-memory)"
link="--shared-memory --import-memory --max-memory=4294967296 --export=__wasm_init_tls --export=__tls_size --export=__tls_align --export=__tls_base"
RUSTFLAGS="-C target-feature=+atomics,+bulk-memory,+mutable-globals $(printf -- '-C link-arg=%s ' $link)" \
  CARGO_TARGET_DIR="$target/wasm-threads" \
  cargo +nightly build --manifest-path "$root/Cargo.toml" -p isovol-wasm --features threads \
  --target wasm32-unknown-unknown --profile wasm-release -Z build-std=panic_abort,std --quiet
wasm-bindgen --target web --out-dir dist/wasm-threads --out-name isovol \
  "$target/wasm-threads/wasm32-unknown-unknown/wasm-release/isovol_wasm.wasm"
opt --enable-threads dist/wasm-threads/isovol_bg.wasm -o dist/wasm-threads/isovol_bg.wasm

# tsc resolves `./wasm/isovol.js` through rootDirs [src, dist] (the glue's .d.ts is generated).
node node_modules/typescript/bin/tsc -p tsconfig.json

size() { # label, files...: raw and gzip -9 bytes of the files concatenated
  local label=$1; shift
  echo "$label: $(cat "$@" | wc -c) bytes, $(cat "$@" | gzip -9 | wc -c) bytes gzip -9"
}
size "isovol_bg.wasm" dist/wasm/isovol_bg.wasm
size "JS glue (wasm/isovol.js)" dist/wasm/isovol.js
size "threaded isovol_bg.wasm (wasm-threads/)" dist/wasm-threads/isovol_bg.wasm
size "threaded JS glue + worker script" dist/wasm-threads/isovol.js dist/wasm-threads/snippets/*/src/*.js
size "JS API (index, types, arguments, deformer, lattice, wasm, surface, errors, device .js)" dist/index.js dist/types.js dist/arguments.js dist/deformer.js dist/lattice.js dist/wasm.js dist/surface.js dist/errors.js dist/device.js
size "three adapter (three.js + geometryBinding.js + sceneBinding.js + bakeAnimation.js)" dist/three.js dist/geometryBinding.js dist/sceneBinding.js dist/bakeAnimation.js
size "three.js lattice gizmo (helper, controls, their screen, update queue, picking, gestures)" dist/latticeHelper.js dist/latticeControls.js dist/latticeControlsTypes.js dist/gizmoScreen.js dist/updateQueue.js dist/latticeTarget.js dist/picking.js dist/gestures.js
size "surface editor (surface-wasm/: wasm + glue, fetched by Surface only)" dist/surface-wasm/isovol_surface_bg.wasm dist/surface-wasm/isovol_surface.js
gz() { gzip -9 -c "$@" | wc -c; }
api=$(cat dist/index.js dist/types.js dist/arguments.js dist/deformer.js dist/lattice.js dist/wasm.js dist/surface.js dist/errors.js dist/device.js | gzip -9 | wc -c)
echo "download, single-threaded (wasm + glue + API, each gzip -9): $(( $(gz dist/wasm/isovol_bg.wasm) \
  + $(gz dist/wasm/isovol.js) + api )) bytes"
echo "download, threaded (wasm + glue + worker script + API, each gzip -9): $(( $(gz dist/wasm-threads/isovol_bg.wasm) \
  + $(gz dist/wasm-threads/isovol.js) + $(cat dist/wasm-threads/snippets/*/src/*.js | gzip -9 | wc -c) + api )) bytes"
