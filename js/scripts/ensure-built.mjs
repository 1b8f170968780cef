// `npm test` runs this first: builds the package (scripts/build.sh) when dist/ is missing or
// incomplete, so the tests always import what a user would.
import { existsSync } from 'node:fs';
import { spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';

const root = fileURLToPath(new URL('..', import.meta.url));
const needed = ['dist/index.js', 'dist/index.d.ts', 'dist/three.js', 'dist/latticeControls.js', 'dist/wasm/isovol.js', 'dist/wasm/isovol_bg.wasm',
  'dist/wasm-threads/isovol.js', 'dist/wasm-threads/isovol_bg.wasm'];
if (needed.every((f) => existsSync(root + f))) process.exit(0);
console.log('dist/ is missing or incomplete: building (scripts/build.sh)');
const r = spawnSync('bash', ['scripts/build.sh'], { cwd: root, stdio: 'inherit' });
process.exit(r.status ?? 1);
