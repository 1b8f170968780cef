// What crosses between Rust and JS as JSON (the frame report and the mesh validation Rust sends,
// the options it reads) against the TypeScript declarations of the package (dist/types.d.ts): a
// field or value one side has and the other lacks fails here. The options' fields and values
// Rust accepts are read from its own refusals (serde names what it expected).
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

test('the bake report Rust sends has exactly the fields BakeReport declares', async () => {
  const d = await Deformer.create(icosphere(1), { dims: 4, backend: 'cpu' });
  try {
    d.bake({ format: 'isovol.take', version: 1, rate: 2, keys: [{ time: 0 }, { time: 1, presets: [{ preset: 'twist', axis: 'y', amount: 20 }] }] });
    sameFields('BakeReport', d.bakeReport);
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

/** The names serde lists in a refusal: "expected one of `a`, `b`" or "expected `a` or `b`". */
async function rustExpects(options) {
  try {
    (await Deformer.create(icosphere(1), { backend: 'cpu', ...options })).dispose();
  } catch (e) {
    assert.equal(e.code, 'invalid_argument', e.message);
    const list = e.message.match(/expected (?:one of )?(.*?)(?: at line|$)/);
    assert.ok(list !== null, e.message);
    return [...list[1].matchAll(/`([^`]+)`/g)].map((m) => m[1]).sort();
  }
  assert.fail(`Rust accepted ${JSON.stringify(options)}`);
}

/** The string literals a declared type allows, following `export type` aliases. */
function literals(typeText) {
  const out = new Set();
  for (const part of typeText.split('|').map((t) => t.trim())) {
    const lit = part.match(/^'([^']*)'$/);
    if (lit !== null) out.add(lit[1]);
    else {
      const alias = dts.match(new RegExp(`export type ${part} =([^;]*);`));
      assert.ok(alias !== null, `type ${part} in dist/types.d.ts`);
      for (const v of literals(alias[1])) out.add(v);
    }
  }
  return [...out].sort();
}

/** The declared type of `field` in interface `name` (or the one it extends). */
function fieldType(name, field) {
  const start = dts.search(new RegExp(`export interface ${name}\\b`));
  const body = dts.slice(start, dts.indexOf('\n}', start)).replace(/\/\*[\s\S]*?\*\//g, '');
  const m = body.match(new RegExp(`\\b${field}\\??:\\s*([^;]+);`));
  if (m !== null) return m[1];
  const parent = dts.slice(start, dts.indexOf('{', start)).match(/extends\s+(\w+)/);
  assert.ok(parent !== null, `${name}.${field} declared`);
  return fieldType(parent[1], field);
}

test('the options Rust reads are the options DeformerOptions declares (bar the JS-only name and device), with the same values', async () => {
  const jsOnly = ['name', 'device'];
  const ts = [...declared('DeformerOptions').all].filter((k) => !jsOnly.includes(k)).sort();
  assert.deepEqual(await rustExpects({ notAnOption: 1 }), ts, 'option fields: Rust (left) against TypeScript (right)');
  for (const field of ['backend', 'basis', 'knots', 'volume']) {
    assert.deepEqual(await rustExpects({ [field]: 'not-a-value' }), literals(fieldType('DeformerOptions', field)), `options.${field}: Rust (left) against TypeScript (right)`);
  }
});
