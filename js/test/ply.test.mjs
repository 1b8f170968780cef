// A PLY with colours, UVs and normals through Deformer.create(bytes) and d.export('ply'),
// read back with three.js's PLYLoader (an independent reader): its colours and UVs bit-equal
// to the input's, its normals unit, its positions moved, and the volume measured here from the
// exported file equal to the input's.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { PLYLoader } from 'three/addons/loaders/PLYLoader.js';
import { Deformer } from '../dist/index.js';
import { icosphere, volumeOf } from './helpers.mjs';

/** An icosphere as a binary little-endian PLY: float x y z, float nx ny nz, uchar colours, float u v, a confidence. */
function colouredSpherePly() {
  const { positions, indices } = icosphere(3);
  const n = positions.length / 3;
  const header =
    'ply\nformat binary_little_endian 1.0\ncomment a scan\n' +
    `element vertex ${n}\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\n` +
    'property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float s\nproperty float t\nproperty float confidence\n' +
    `element face ${indices.length / 3}\nproperty list uchar uint vertex_indices\nend_header\n`;
  const vertexBytes = 4 * 6 + 3 + 4 * 3;
  const body = new DataView(new ArrayBuffer(n * vertexBytes + (indices.length / 3) * 13));
  let o = 0;
  for (let v = 0; v < n; v++) {
    const [x, y, z] = [positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]];
    for (const c of [x, y, z, x, y, z]) body.setFloat32((o += 4) - 4, c, true);
    for (const c of [(v * 37) % 256, (v * 11) % 256, 255 - (v % 256)]) body.setUint8(o++, c);
    for (const c of [(x + 1) / 2, (y + 1) / 2, v / n]) body.setFloat32((o += 4) - 4, c, true);
  }
  for (let f = 0; f < indices.length; f += 3) {
    body.setUint8(o++, 3);
    for (let k = 0; k < 3; k++) body.setUint32((o += 4) - 4, indices[f + k], true);
  }
  const head = new TextEncoder().encode(header);
  const out = new Uint8Array(head.length + body.byteLength);
  out.set(head);
  out.set(new Uint8Array(body.buffer), head.length);
  return out;
}

const parse = (bytes) => new PLYLoader().parse(bytes.slice().buffer);

test("a PLY's colours, UVs and faces come back bit-equal, its normals recomputed and its volume kept, read with three's PLYLoader", async () => {
  const input = colouredSpherePly();
  const d = await Deformer.create(input, { dims: 5, name: 'scan.ply', backend: 'cpu' });
  try {
    d.lattice.preset('twist', 'y', 70);
    await d.update();
    const output = d.export('ply');
    const a = parse(input);
    const b = parse(output);
    for (const name of ['color', 'uv']) {
      assert.ok(a.getAttribute(name) !== undefined, `PLYLoader reads the input's ${name}`);
      assert.deepEqual([...b.getAttribute(name).array], [...a.getAttribute(name).array], `${name} bit-equal`);
    }
    assert.deepEqual([...b.index.array], [...a.index.array], 'faces as they were');
    const pa = a.getAttribute('position').array;
    const pb = b.getAttribute('position').array;
    assert.equal(pb.length, pa.length);
    assert.ok(pb.some((x, i) => Math.abs(x - pa[i]) > 1e-3), 'positions moved');
    const normals = b.getAttribute('normal').array;
    let worst = 0;
    for (let i = 0; i < normals.length; i += 3) worst = Math.max(worst, Math.abs(Math.hypot(normals[i], normals[i + 1], normals[i + 2]) - 1));
    assert.ok(worst < 1e-6, `normals unit (worst ${worst})`);
    assert.notDeepEqual([...normals], [...a.getAttribute('normal').array], 'normals recomputed');
    // PLYLoader reads f32; the volume of what it read, against the input's as it read it.
    const before = volumeOf(pa, a.index.array);
    const after = volumeOf(pb, b.index.array);
    assert.ok(Math.abs(after - before) / before < 1e-6, `volume ${before} -> ${after}`);
    // And from the f64 positions the file holds (Deformer reads it back): exact.
    const back = await Deformer.create(output, { name: 'back.ply', backend: 'cpu' });
    try {
      const exact = volumeOf(back.positions64(), back.indices());
      assert.ok(Math.abs(exact - d.volume.reference) / d.volume.reference < 1e-12, `f64 volume ${exact} vs ${d.volume.reference}`);
    } finally {
      back.dispose();
    }
  } finally {
    d.dispose();
  }
});
