// A seam-split textured glTF through Deformer.create(bytes) and d.export(): welded into a
// closed surface, its volume kept (measured here from the exported file), its materials,
// textures, UVs and node tree written back, and the Khronos glTF-Validator finds no error.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import validator from 'gltf-validator';
import { Deformer } from '../dist/index.js';
import { accessorBytes, readGlb, sceneVolume, seamSplitScene } from './glb.mjs';
import { rejectsCode } from './helpers.mjs';

test('a seam-split textured glb keeps its volume, materials, textures, UVs and nodes through export', async () => {
  const input = seamSplitScene();
  const d = await Deformer.create(input, { dims: 6, name: 'scene.glb' });
  try {
    assert.equal(d.validation.closed, true, 'welded into a closed surface');
    assert.equal(d.storedVertexCount, 3 * d.faceCount, 'every face stores its own vertices');
    assert.ok(d.vertexCount < d.storedVertexCount / 4, `${d.vertexCount} welded vertices`);
    d.lattice.preset('twist', 'z', 60);
    await d.update();
    const output = d.export('glb');

    const report = await validator.validateBytes(output);
    assert.equal(report.issues.numErrors, 0, JSON.stringify(report.issues.messages.filter((m) => m.severity === 0)));

    const a = readGlb(input);
    const b = readGlb(output);
    const before = sceneVolume(a);
    const after = sceneVolume(b);
    assert.ok(Math.abs(after - before) / Math.abs(before) < 1e-6, `volume ${before} -> ${after}`);
    assert.deepEqual(b.json.nodes, a.json.nodes, 'node tree, names and transforms kept');
    assert.deepEqual(b.json.materials, a.json.materials);
    assert.deepEqual(b.json.textures, a.json.textures);
    assert.deepEqual(b.json.samplers, a.json.samplers);
    assert.equal(b.json.images.length, 2);
    for (const [pa, pb] of a.json.meshes[0].primitives.map((p, i) => [p, b.json.meshes[0].primitives[i]])) {
      assert.equal(pb.material, pa.material);
      assert.deepEqual(accessorBytes(b, pb.attributes.TEXCOORD_0), accessorBytes(a, pa.attributes.TEXCOORD_0), 'UVs bit-equal');
      assert.equal(b.json.accessors[pb.attributes.POSITION].count, a.json.accessors[pa.attributes.POSITION].count);
      assert.notDeepEqual(accessorBytes(b, pb.attributes.POSITION), accessorBytes(a, pa.attributes.POSITION), 'positions moved');
    }
    for (const i of [0, 1]) {
      const image = (g) => {
        const v = g.json.bufferViews[g.json.images[i].bufferView];
        return g.bin.subarray(v.byteOffset ?? 0, (v.byteOffset ?? 0) + v.byteLength);
      };
      assert.deepEqual(image(b), image(a), 'image bytes kept');
    }
  } finally {
    d.dispose();
  }
});

test('a bad weld tolerance names options.weld', async () => {
  await rejectsCode(Deformer.create(seamSplitScene(), { weld: 0.5 }), 'invalid_argument', /options\.weld/);
});

test("volume: 'each' keeps every object's own volume (measured here per object); 'total' lets them trade", async () => {
  const { icosphere } = await import('./helpers.mjs');
  const a = icosphere(3);
  const b = icosphere(2);
  const positions = Float64Array.from([...Array.from(a.positions, (x, i) => x + (i % 3 === 0 ? -1.3 : 0)), ...Array.from(b.positions, (x, i) => 0.5 * x + (i % 3 === 0 ? 1.1 : 0))]);
  const offset = a.positions.length / 3;
  const indices = Uint32Array.from([...a.indices, ...Array.from(b.indices, (i) => i + offset)]);
  const split = a.indices.length;
  const volumes = (p) => {
    const v = [0, 0];
    for (let t = 0; t < indices.length; t += 3) {
      const [i, j, k] = [indices[t], indices[t + 1], indices[t + 2]].map((n) => [p[3 * n], p[3 * n + 1], p[3 * n + 2]]);
      v[t < split ? 0 : 1] += (i[0] * (j[1] * k[2] - j[2] * k[1]) - i[1] * (j[0] * k[2] - j[2] * k[0]) + i[2] * (j[0] * k[1] - j[1] * k[0])) / 6;
    }
    return v;
  };
  const rest = volumes(positions);
  const d = await Deformer.create({ positions, indices }, { dims: 6, volume: 'each', backend: 'cpu' });
  try {
    assert.equal(d.objectCount, 2);
    assert.equal(d.volumeScope, 'each');
    d.lattice.preset('taper', 'x', 1.8);
    await d.update();
    const each = volumes(d.positions64());
    for (const k of [0, 1]) assert.ok(Math.abs(each[k] - rest[k]) <= 1e-12 * rest[k], `object ${k}: ${each[k]} vs ${rest[k]}`);
    d.volumeScope = 'total';
    await d.update();
    const total = volumes(d.positions64());
    assert.ok(Math.abs(total[0] + total[1] - rest[0] - rest[1]) <= 1e-12 * (rest[0] + rest[1]));
    assert.ok(Math.abs(total[0] - rest[0]) > 1e-4 * rest[0], `total lets them trade: ${total} vs ${rest}`);
    assert.throws(() => {
      d.volumeScope = 'every';
    }, /volumeScope/);
  } finally {
    d.dispose();
  }
});
