#!/usr/bin/env bash
# `npm run test:pack`: packs the package, checks the tarball holds only dist/, package.json and
# README.md (LICENSE if any), installs it into an empty folder as a user would, and runs a tiny
# ESM script there: `import { init, Deformer } from 'isovol'`, twist the bunny, relative volume
# error <= 1e-12 (without three installed: the core never imports it); then, with three installed,
# `isovol/three` loads and has the adapter and the lattice gizmo.
set -euo pipefail
js=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bunny=$(cd "$js/.." && pwd)/assets/bunny.off
cd "$js"
node scripts/ensure-built.mjs

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
tgz=$(npm pack --silent --pack-destination "$tmp" | tail -1)
echo "packed $tgz ($(stat -c %s "$tmp/$tgz") bytes)"

list=$(tar tzf "$tmp/$tgz")
bad=$(grep -Ev '^package/(dist/.+|package\.json|README\.md|LICENSE.*)$' <<<"$list" || true)
if [[ -n $bad ]]; then
  echo "FAIL: unexpected files in the tarball:"; echo "$bad"; exit 1
fi
for f in package.json README.md dist/index.js dist/index.d.ts dist/three.js dist/three.d.ts \
  dist/errors.js dist/device.js dist/wasm/isovol.js dist/wasm/isovol_bg.wasm \
  dist/wasm-threads/isovol.js dist/wasm-threads/isovol_bg.wasm dist/surface.js dist/wasm.js \
  dist/surface-wasm/isovol_surface.js dist/surface-wasm/isovol_surface_bg.wasm; do
  grep -qx "package/$f" <<<"$list" || { echo "FAIL: package/$f missing from the tarball"; exit 1; }
done
echo "tarball contents: ok ($(wc -l <<<"$list") files)"

mkdir "$tmp/app"
cd "$tmp/app"
echo '{"name": "app", "private": true, "type": "module"}' > package.json
npm install --no-audit --no-fund --silent "$tmp/$tgz"
cat > smoke.mjs <<'JS'
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { init, Deformer, IsovolError } from 'isovol';

await init();
const d = await Deformer.create(readFileSync(process.env.BUNNY), { dims: 6, name: 'bunny.off' });
d.lattice.preset('twist', 'z', 90);
await d.update();
const { reference, plainFfd, corrected, relativeError } = d.volume;
assert.ok(relativeError <= 1e-12, `relative error ${relativeError}`);
assert.ok(Math.abs(plainFfd - reference) / reference > 0.01);
console.log(`bunny twist 90°: rest ${reference}, plain FFD ${plainFfd}, corrected ${corrected}, ` +
  `relative error ${relativeError.toExponential(2)} (${d.backend}: ${d.backendReason})`);
d.dispose();
assert.throws(() => d.positions(), (e) => e instanceof IsovolError && e.code === 'disposed');

await assert.rejects(import('isovol/dist/errors.js'), /ERR_PACKAGE_PATH_NOT_EXPORTED|not exported/);
// three is an optional peer: only isovol/three needs it.
await assert.rejects(import('isovol/three'), /'three'/);
console.log('the core works without three; isovol/three asks for it; deep imports are closed by the exports map');
JS
BUNNY=$bunny node smoke.mjs
three=$(node -p "require('$js/node_modules/three/package.json').version")
npm install --no-audit --no-fund --silent "three@$three"
cat > three.mjs <<'JS'
import assert from 'node:assert/strict';
const three = await import('isovol/three');
for (const name of ['createDeformer', 'IsovolGeometry', 'LatticeHelper', 'LatticeControls']) {
  assert.equal(typeof three[name], 'function', name);
}
console.log('isovol/three loads with three installed (createDeformer, IsovolGeometry, LatticeHelper, LatticeControls)');
JS
node three.mjs
echo "pack smoke test: ok"
