// What crosses from Rust to JS as JSON (the frame report, the mesh validation) against the
// TypeScript declarations of the package (dist/types.d.ts): a field Rust sends that TypeScript
// does not declare, or a declared field Rust no longer sends, fails here.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { Deformer, init } from 'isovol';
import { icosphere } from './helpers.mjs';

const dts = readFileSync(new URL('../dist/types.d.ts', import.meta.url), 'utf8');

/** The members of `export interface name` in the declarations: `{ all, required }`, own and inherited. */
function declared(name) {
  const start = dts.search(new RegExp(`export interface ${name}\\b[^{]*\\{`));
  assert.ok(start >= 0, `interface ${name} in dist/types.d.ts`);
  const head = dts.slice(start, dts.indexOf('{', start));
  let depth = 0;
  let i = dts.indexOf('{', start);
  const bodyStart = i + 1;
  for (; i < dts.length; i++) {
    if (dts[i] === '{') depth++;
    else if (dts[i] === '}' && --depth === 0) break;
  }
  const body = dts.slice(bodyStart, i).replace(/\/\*[\s\S]*?\*\//g, '');
  const all = new Set();
  const required = new Set();
  for (const m of body.matchAll(/^\s*(?:readonly\s+)?([A-Za-z_]\w*)(\??):/gm)) {
    all.add(m[1]);
    if (m[2] !== '?') required.add(m[1]);
  }
  const parent = head.match(/extends\s+(\w+)/);
  if (parent !== null) {
    const p = declared(parent[1]);
    for (const k of p.all) all.add(k);
    for (const k of p.required) required.add(k);
  }
  return { all, required };
}

function sameFields(name, value) {
  const { all, required } = declared(name);
  const sent = Object.keys(value);
  assert.deepEqual(sent.filter((k) => !all.has(k)), [], `${name}: fields Rust sends that TypeScript does not declare`);
  assert.deepEqual([...required].filter((k) => !sent.includes(k)), [], `${name}: declared fields Rust does not send`);
}

await init();

test('the frame report Rust sends has exactly the fields Report declares', async () => {
  const d = await Deformer.create(icosphere(2), { dims: 4, backend: 'cpu' });
  try {
    d.lattice.preset('twist', 'y', 30);
    d.drag([0, 1, 0], [0.1, 1.1, 0]);
    await d.update();
    sameFields('Report', d.report);
    sameFields('VolumeSummary', d.volume);
  } finally {
    d.dispose();
  }
});

test('the validation Rust sends has exactly the fields Validation declares', async () => {
  const d = await Deformer.create(icosphere(1), { backend: 'cpu' });
  try {
    sameFields('Validation', d.validation);
  } finally {
    d.dispose();
  }
});
