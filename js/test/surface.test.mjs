// B-spline surfaces in the package (`Surface`), imported as a user imports it. Volumes are also
// measured here, independently of the Rust code: the signed volume of a dense tessellation,
// which converges to the surface's (second order), so it checks that an edit kept the volume to
// the tessellation's own error while a plain edit does not.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { Surface, IsovolError } from 'isovol';
import { dist, volumeOf } from './helpers.mjs';

const cli = fileURLToPath(new URL('../../target/release/isovol', import.meta.url));

/** Signed volume of a tessellation (f32 positions, so ~1e-7 relative). */
const meshVolume = ({ positions, indices }) => volumeOf(positions, indices);
const code = (c) => (e) => e instanceof IsovolError && e.code === c;

test("the paper's cube: 6 bicubic 15×15 patches, volume 1, levels 0..2", async () => {
  const s = await Surface.example('cube');
  assert.equal(s.patches.length, 6);
  assert.deepEqual(s.patches[0], { name: 'top', degree: [3, 3], size: [15, 15] });
  assert.equal(s.pointCount, 1178);
  assert.ok(Math.abs(s.volume - 1) <= 1e-15, s.volume);
  assert.deepEqual(s.levels, [0, 1, 2]);
  assert.ok(Math.abs(meshVolume(s.tessellate(2)) - 1) <= 1e-6, 'a flat-faced cube tessellates exactly');
  s.dispose();
});

test('a surface-point edit reaches its target and keeps the volume; without preservation it does not', async () => {
  const s = await Surface.example('sphere', { n: 15 });
  const before = meshVolume(s.tessellate(16));
  const goal = s.eval(0, 0.5, 0.5).map((x, k) => x + [0.05, 0.05, 0.15][k]);
  const r = s.edit({ target: { patch: 0, u: 0.5, v: 0.5 }, displacement: [0.05, 0.05, 0.15] });
  assert.ok(dist(s.eval(0, 0.5, 0.5), goal) <= 1e-9, 'the dragged point is where it was sent (evaluated here)');
  assert.ok(r.relativeError <= 1e-12, JSON.stringify(r));
  assert.ok(Math.abs(s.volume / r.volumeBefore - 1) <= 1e-12);
  const after = meshVolume(s.tessellate(16));
  assert.ok(Math.abs(after / before - 1) <= 1e-5, `tessellated volume ${before} → ${after}`);
  assert.equal(r.stageMs.map(([k]) => k).join(','), 'setup,prepare,gradient,solve,apply,measure');

  const plain = await Surface.example('sphere', { n: 15 });
  const p = plain.edit({ target: { patch: 0, u: 0.5, v: 0.5 }, displacement: [0.05, 0.05, 0.15], preserve: false });
  assert.ok(p.reachError <= 1e-9);
  const changed = meshVolume(plain.tessellate(16)) / before - 1;
  assert.ok(Math.abs(changed) > 1e-3, `a plain edit changes the tessellated volume (${changed})`);
  assert.ok(Math.abs(p.relativeError - Math.abs(changed)) <= 1e-4, 'and the report says by how much');
  s.dispose();
  plain.dispose();
});

// A missing CLI fails (with the build hint) unless skipping is asked for: ISOVOL_ALLOW_SKIP=1.
const skipCli = existsSync(cli) || process.env.ISOVOL_ALLOW_SKIP !== '1' ? false : 'no release CLI (ISOVOL_ALLOW_SKIP=1)';
test("the cube edit reproduces the CLI's numbers", { skip: skipCli }, async () => {
  assert.ok(existsSync(cli), `no release CLI at ${cli}: build it with \`cargo build --release\` (or ISOVOL_ALLOW_SKIP=1 to skip)`);
  const dir = mkdtempSync(join(tmpdir(), 'isovol-surface-'));
  try {
    execFileSync(cli, ['surface', 'example', 'cube', '-o', join(dir, 'cube.surface.json')]);
    const out = execFileSync(cli, ['surface', 'edit', join(dir, 'cube.surface.json'), '--patch', 'top', '--uv', '0.7,0.8',
      '--displace', '0.2,0.2,0.9', '-o', join(dir, 'out.surface.json'), '--report', 'json']).toString();
    const native = JSON.parse(out);
    const s = await Surface.load(readFileSync(join(dir, 'cube.surface.json')));
    const r = s.edit({ target: { patch: 'top', u: 0.7, v: 0.8 }, displacement: [0.2, 0.2, 0.9] });
    assert.ok(Math.abs(r.volumeAfter - native.volume_after) <= 1e-14, `${r.volumeAfter} vs ${native.volume_after}`);
    assert.ok(dist(r.reached, native.position_after) <= 1e-14);
    const theirs = (await Surface.load(readFileSync(join(dir, 'out.surface.json')))).points();
    const ours = s.points();
    let diff = 0;
    for (let i = 0; i < ours.length; i++) diff = Math.max(diff, Math.abs(ours[i] - theirs[i]));
    assert.ok(diff <= 1e-14, `control points differ by ${diff}`);
    console.log(`# cube edit: wasm ${r.stageMs.map(([k, v]) => `${k} ${v.toFixed(3)}`).join(', ')} ms; native edit ${native.edit.total_ms.toFixed(3)} ms`);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});

test('pins hold while another point is dragged, at every scale; the volume stays', async () => {
  for (const scale of ['fine', { level: 1 }, { coarseKnots: 'every:2' }]) {
    const s = await Surface.example('sphere', { n: 15 });
    const before = meshVolume(s.tessellate(16));
    const pins = [{ patch: 0, u: 0.2, v: 0.5 }, { patch: 0, u: 0.5, v: 0.8 }, { patch: 2, u: 0.5, v: 0.5 }];
    const held = pins.map((p) => s.eval(p.patch, p.u, p.v));
    const goal = s.eval(0, 0.5, 0.5).map((x, k) => x + [0, 0.04, 0.1][k]);
    const r = s.edit({ target: { patch: 0, u: 0.5, v: 0.5 }, displacement: [0, 0.04, 0.1], scale, pins });
    const label = JSON.stringify(scale);
    for (const [k, p] of pins.entries()) assert.ok(dist(s.eval(p.patch, p.u, p.v), held[k]) <= 1e-9, `${label}: pin ${k} moved`);
    assert.ok(dist(s.eval(0, 0.5, 0.5), goal) <= 1e-9, `${label}: the target is reached`);
    assert.ok(r.pinError <= 1e-9 && r.relativeError <= 1e-12, `${label}: ${JSON.stringify(r)}`);
    assert.ok(Math.abs(meshVolume(s.tessellate(16)) / before - 1) <= 1e-5, `${label}: tessellated volume kept`);
    s.dispose();
  }
  const s = await Surface.example('cube');
  assert.throws(() => s.edit({ target: { patch: 'top', u: 0.5, v: 0.5 }, displacement: [0, 0, 0.1], pins: [{ patch: 'top', u: 0.5, v: 0.5 }] }),
    (e) => code('degenerate')(e) && /pin 0/.test(e.message), 'a pin on the dragged point cannot hold');
  assert.throws(() => s.edit({ target: { patch: 'top', u: 0.5, v: 0.5 }, displacement: [0, 0, 0.1], pins: [{ patch: 'side', u: 0.5, v: 0.5 }] }),
    (e) => code('invalid_argument')(e) && /edit\.pins\[0\]\.patch/.test(e.message));
  s.dispose();
});

test('a level edit keeps every detail coefficient; rings move fewer points than all', async () => {
  const s = await Surface.example('cube');
  const level = s.edit({ target: { patch: 'top', u: 0.3, v: 0.4 }, displacement: [0, 0, 0.3], scale: { level: 1 } });
  assert.ok(level.maxDetailChange !== null && level.maxDetailChange <= 1e-12, JSON.stringify(level));
  assert.ok(level.reachError <= 1e-9 && level.relativeError <= 1e-12);
  const all = s.edit({ target: { patch: 'top', u: 0.6, v: 0.6 }, displacement: [0, 0, 0.1] });
  const rings = s.edit({ target: { patch: 'top', u: 0.6, v: 0.6 }, displacement: [0, 0, 0.1], extent: { rings: 2 } });
  assert.ok(rings.freePoints < all.freePoints && rings.movedPoints < all.movedPoints, `${rings.movedPoints} vs ${all.movedPoints}`);
  assert.ok(rings.relativeError <= 1e-12 && rings.reachError <= 1e-9);
  const coarse = s.edit({ target: { patch: 'top', u: 0.5, v: 0.5 }, displacement: [0.1, 0, 0], scale: { coarseKnots: 'every:3' } });
  assert.ok(coarse.relativeError <= 1e-12 && coarse.reachError <= 1e-9, JSON.stringify(coarse));
  const keep = s.edit({ target: { patch: 'top', u: 0.5, v: 0.5 }, displacement: [0, 0.1, 0], scale: { coarseKnots: [0.25, 0.5, 0.75] } });
  assert.ok(keep.relativeError <= 1e-12 && keep.reachError <= 1e-9, JSON.stringify(keep));
  s.dispose();
});

test('a control-point edit moves exactly that point; node (i, j) of a patch names it', async () => {
  const s = await Surface.example('cube');
  const before = s.points();
  const r = s.edit({ target: { controlPoint: { patch: 'top', i: 7, j: 7 } }, displacement: [0, 0, 0.2] });
  const after = s.points();
  assert.ok(r.reachError <= 1e-12 && r.relativeError <= 1e-12, JSON.stringify(r));
  const moved = [];
  for (let k = 0; k < before.length / 3; k++) if (dist(before.slice(3 * k, 3 * k + 3), after.slice(3 * k, 3 * k + 3)) > 0.199) moved.push(k);
  assert.equal(moved.length, 1, 'one control point moved by the whole displacement');
  s.dispose();
});

test('control nets per scale: the fine net, a coarse polyhedron, a two-scale net on the surface', async () => {
  const s = await Surface.example('cube');
  const fine = s.controlNet();
  assert.equal(fine.points.length / 3, 1178);
  assert.ok(fine.exact);
  const level0 = s.controlNet({ level: 0 });
  assert.ok(level0.exact && level0.points.length / 3 === 152 && level0.edges.length / 2 === 300, `${level0.points.length / 3} points`);
  const two = s.controlNet({ coarseKnots: 'every:2' });
  assert.equal(two.exact, false);
  for (let k = 0; k < two.edges.length; k++) assert.ok(Number.isFinite(two.points[3 * two.edges[k]]), 'edges join used points');
  s.dispose();
});

test('tessellate gives patch and corner (u, v) per triangle, for picking', async () => {
  const s = await Surface.example('cube');
  const t = s.tessellate(4);
  const triangles = t.indices.length / 3;
  assert.equal(t.triangles.patch.length, triangles);
  assert.equal(t.triangles.uv.length, 6 * triangles);
  // The centroid of a triangle's (u, v) evaluates near the triangle's centroid.
  for (const k of [0, 100, triangles - 1]) {
    const uv = t.triangles.uv.slice(6 * k, 6 * k + 6);
    const p = s.eval(t.triangles.patch[k], (uv[0] + uv[2] + uv[4]) / 3, (uv[1] + uv[3] + uv[5]) / 3);
    const c = [0, 1, 2].map((a) => (t.positions[3 * t.indices[3 * k] + a] + t.positions[3 * t.indices[3 * k + 1] + a] + t.positions[3 * t.indices[3 * k + 2] + a]) / 3);
    assert.ok(dist(p, c) <= 1e-6, `triangle ${k}: ${p} vs ${c}`);
  }
  assert.equal(t.normals.length, t.positions.length);
  s.dispose();
});

test('toJSON / surfaceJSON round-trip bit-exactly; export writes a closed mesh of the same volume', async () => {
  const s = await Surface.example('vase');
  s.edit({ target: { patch: 0, u: 0.4, v: 0.6 }, displacement: [0.02, 0, 0.03] });
  const again = await Surface.load(JSON.stringify(s));
  assert.deepEqual(again.points(), s.points());
  assert.equal(again.volume, s.volume);
  const { Deformer } = await import('isovol');
  const d = await Deformer.create(s.export('ply', 8), { name: 'vase.ply' });
  assert.ok(d.validation.closed, JSON.stringify(d.validation));
  assert.ok(Math.abs(d.validation.signedVolume / s.volume - 1) <= 1e-3, `${d.validation.signedVolume} vs ${s.volume}`);
  d.dispose();
  s.dispose();
  again.dispose();
});

test('errors name the field: parse, patch, scale, level, control point, extent, displacement, degenerate, disposed', async () => {
  await assert.rejects(Surface.load('{'), code('parse'));
  await assert.rejects(Surface.example('torus'), (e) => code('invalid_argument')(e) && /name/.test(e.message));
  await assert.rejects(Surface.example('cube', { n: 100000 }), (e) => code('invalid_argument')(e) && /options\.n/.test(e.message));
  const s = await Surface.example('cube');
  const t = { patch: 'top', u: 0.5, v: 0.5 };
  assert.throws(() => s.edit({ target: { patch: 'nope', u: 0, v: 0 }, displacement: [0, 0, 1] }),
    (e) => code('invalid_argument')(e) && /edit\.target\.patch/.test(e.message) && /top/.test(e.message));
  assert.throws(() => s.edit({ target: t, displacement: [0, 0, 1], scale: 'coarse' }), (e) => code('invalid_argument')(e) && /scale/.test(e.message));
  assert.throws(() => s.edit({ target: t, displacement: [0, 0, 1], scale: { level: 9 } }), (e) => code('invalid_argument')(e) && /level 9/.test(e.message));
  assert.throws(() => s.edit({ target: { controlPoint: 99999 }, displacement: [0, 0, 1] }), (e) => code('invalid_argument')(e) && /control/.test(e.message));
  assert.throws(() => s.edit({ target: t, displacement: [0, 0, 1], extent: 'some' }), (e) => code('invalid_argument')(e) && /extent/.test(e.message));
  assert.throws(() => s.edit({ target: t, displacement: [0, NaN, 1] }), (e) => code('invalid_argument')(e) && /displacement/.test(e.message));
  assert.throws(() => s.edit({ target: t, displacement: [0, 0, 1], speed: 2 }), (e) => code('invalid_argument')(e) && /options\.speed/.test(e.message));
  assert.throws(() => s.edit({ target: { controlPoint: 5 }, displacement: [0, 0, 1], extent: { rings: 0 } }),
    (e) => code('degenerate')(e) && /along z/.test(e.message));
  assert.ok(Math.abs(s.volume - 1) <= 1e-15, 'a refused edit leaves the surface as it was');
  s.dispose();
  assert.ok(s.disposed);
  assert.throws(() => s.volume, code('disposed'));
  s.dispose(); // idempotent
});

test('timing: an edit of the cube and of the sphere at n = 66 (printed)', async () => {
  for (const [name, options, target] of [['cube', {}, { patch: 'top', u: 0.7, v: 0.8 }], ['sphere', { n: 66 }, { patch: 0, u: 0.5, v: 0.5 }]]) {
    const s = await Surface.example(name, options);
    const runs = [];
    for (let k = 0; k < 5; k++) runs.push(s.edit({ target, displacement: [0, 0, k % 2 ? -0.01 : 0.01] }));
    const stage = (n) => runs.map((r) => r.stageMs.find(([k]) => k === n)[1]).sort((a, b) => a - b)[2];
    const edit = runs.map((r) => r.stageMs.filter(([k]) => k !== 'setup' && k !== 'measure').reduce((a, [, v]) => a + v, 0)).sort((a, b) => a - b)[2];
    console.log(`# ${name} (${s.pointCount} control points): median edit ${edit.toFixed(2)} ms (gradient ${stage('gradient').toFixed(2)}), measure ${stage('measure').toFixed(2)} ms, first set-up ${runs[0].stageMs[0][1].toFixed(1)} ms`);
    for (const r of runs) assert.ok(r.relativeError <= 1e-12 && r.reachError <= 1e-9);
    s.dispose();
  }
});
