// The three.js adapter (`isovol/three`) on minimal BufferGeometries, indexed and not.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import * as THREE from 'three';
import { createDeformer, IsovolGeometry } from 'isovol/three';
import { Deformer } from 'isovol';
import { icosphere, vertex, dist, throwsCode, rejectsCode, measuredError } from './helpers.mjs';

function indexedSphere() {
  const { positions, indices } = icosphere(3);
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(Float32Array.from(positions), 3));
  g.setIndex(new THREE.BufferAttribute(indices, 1));
  return g;
}

function checkWritten(ig, positionVersion) {
  const g = ig.geometry;
  const pos = g.getAttribute('position');
  const nrm = g.getAttribute('normal');
  assert.ok(pos.version > positionVersion, 'position.needsUpdate was set');
  const p = ig.deformer.positions();
  const n = ig.deformer.normals();
  for (let v = 0; v < pos.count; v++) {
    const w = ig.vertexMap[v];
    assert.deepEqual([pos.getX(v), pos.getY(v), pos.getZ(v)], vertex(p, w));
    assert.ok(dist([nrm.getX(v), nrm.getY(v), nrm.getZ(v)], vertex(n, w)) < 1e-6);
  }
}

test('indexed geometry: preset + update writes position/normal in place and keeps the volume', async () => {
  const g = indexedSphere();
  const attr = g.getAttribute('position');
  const rest = Float32Array.from(attr.array);
  g.computeBoundingSphere();
  const r0 = g.boundingSphere.radius;
  const ig = await createDeformer(g, { dims: 5 });
  assert.ok(ig instanceof IsovolGeometry);
  assert.ok(ig.deformer instanceof Deformer);
  assert.equal(ig.deformer.vertexCount, 642);
  assert.equal(ig.deformer.validation.closed, true);
  ig.lattice.preset('squash', 'z', 0.6);
  const version = attr.version;
  await ig.update();
  assert.equal(g.getAttribute('position'), attr, 'same attribute object (in place)');
  assert.ok(measuredError(ig.deformer) <= 1e-12);
  assert.ok(Math.abs(ig.deformer.volume.plainFfd - ig.deformer.volume.reference) / ig.deformer.volume.reference > 0.01);
  checkWritten(ig, version);
  // A renderer that cannot take the GPU path (here: no WebGPU at all) falls back to the read-back.
  const before = attr.version;
  await ig.update({ renderer: { backend: {} } });
  assert.ok(attr.version > before, 'written through the read-back path');
  let moved = 0;
  for (let i = 0; i < rest.length; i++) moved = Math.max(moved, Math.abs(rest[i] - attr.array[i]));
  assert.ok(moved > 0.05);
  assert.notEqual(g.boundingSphere.radius, r0, 'bounding sphere recomputed');
  ig.dispose();
  assert.equal(ig.deformer.disposed, true);
  throwsCode(() => ig.apply(), 'disposed');
});

test('non-indexed and split-vertex geometry (BoxGeometry) is welded into a closed mesh', async () => {
  for (const g of [new THREE.BoxGeometry(1, 2, 1, 3, 3, 3), new THREE.BoxGeometry(1, 2, 1, 3, 3, 3).toNonIndexed()]) {
    const count = g.getAttribute('position').count;
    const ig = await createDeformer(g, { dims: 4 });
    assert.equal(ig.vertexMap.length, count);
    assert.equal(ig.deformer.vertexCount, 4 ** 3 - 2 ** 3, "the 4×4×4 grid points on the surface");
    assert.equal(ig.deformer.validation.closed, true, `closed after welding (${g.index ? 'indexed' : 'non-indexed'})`);
    assert.ok(Math.abs(ig.deformer.validation.signedVolume - 2) < 1e-6);
    ig.lattice.preset('twist', 'y', 60);
    const version = g.getAttribute('position').version;
    await ig.update();
    assert.ok(measuredError(ig.deformer) <= 1e-12);
    checkWritten(ig, version);
    // Welded copies of a vertex move together.
    const pos = g.getAttribute('position');
    const first = new Map();
    for (let v = 0; v < count; v++) {
      const w = ig.vertexMap[v];
      if (!first.has(w)) first.set(w, v);
      else assert.equal(pos.getX(v), pos.getX(first.get(w)));
    }
    ig.dispose();
  }
});

test("normals: 'compute' keeps hard edges, 'none' leaves them; a missing normal attribute is created", async () => {
  const box = new THREE.BoxGeometry(1, 1, 1, 2, 2, 2);
  const ig = await createDeformer(box, { dims: 4, normals: 'compute' });
  ig.lattice.preset('taper', 'z', 0.7);
  await ig.update();
  const n = box.getAttribute('normal');
  // Face-split vertices at a corner keep different normals.
  const corner = [];
  for (let v = 0; v < n.count; v++) if (ig.vertexMap[v] === ig.vertexMap[0]) corner.push([n.getX(v), n.getY(v), n.getZ(v)]);
  assert.equal(corner.length, 3);
  assert.ok(dist(corner[0], corner[1]) > 0.5);
  ig.dispose();

  const g = indexedSphere();
  g.deleteAttribute('normal');
  const ig2 = await createDeformer(g, { dims: 4 });
  await ig2.update();
  assert.equal(g.getAttribute('normal').count, 642);
  ig2.dispose();

  const g3 = indexedSphere();
  const ig3 = await createDeformer(g3, { dims: 4, normals: 'none' });
  await ig3.update();
  assert.equal(g3.getAttribute('normal'), undefined);
  ig3.dispose();
});

test('interleaved position attributes are written through setXYZ', async () => {
  const { positions, indices } = icosphere(2);
  const n = positions.length / 3;
  const data = new Float32Array(n * 6);
  for (let v = 0; v < n; v++) data.set(positions.subarray(3 * v, 3 * v + 3), 6 * v);
  const buffer = new THREE.InterleavedBuffer(data, 6);
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.InterleavedBufferAttribute(buffer, 3, 0));
  g.setIndex(Array.from(indices));
  const ig = await createDeformer(g, { dims: 4 });
  ig.lattice.preset('bend', 'x', 30);
  const version = buffer.version;
  await ig.update();
  assert.ok(buffer.version > version);
  const p = ig.deformer.positions();
  const a = g.getAttribute('position');
  for (let v = 0; v < n; v++) assert.deepEqual([a.getX(v), a.getY(v), a.getZ(v)], vertex(p, ig.vertexMap[v]));
  ig.dispose();
});

test("three's parametric geometries (trigonometric seams) weld closed; weldTolerance: 0 welds exact positions only", async () => {
  for (const [g, unique] of [
    [new THREE.SphereGeometry(1, 32, 16), 32 * 15 + 2],
    [new THREE.TorusGeometry(1, 0.4, 16, 48), 16 * 48],
    [new THREE.CylinderGeometry(1, 1, 2, 16, 2), 16 * 3 + 2],
    [new THREE.CapsuleGeometry(0.5, 1, 4, 8), null],
  ]) {
    const ig = await createDeformer(g, { dims: 4 });
    if (unique !== null) assert.equal(ig.deformer.vertexCount, unique, g.type);
    assert.equal(ig.deformer.validation.closed, true, g.type);
    assert.equal(ig.deformer.preserve, 'xyz');
    ig.lattice.preset('squash', 'y', 0.8);
    await ig.update();
    assert.ok(measuredError(ig.deformer) <= 1e-12, g.type);
    ig.dispose();
  }
  const sphere = new THREE.SphereGeometry(1, 32, 16);
  const exact = await createDeformer(sphere, { dims: 4, weldTolerance: 0 });
  assert.equal(exact.deformer.validation.closed, false, 'the seam differs by rounding');
  assert.equal(exact.deformer.preserve, 'none');
  exact.dispose();
  await rejectsCode(createDeformer(sphere, { weldTolerance: 0, preserve: 'xyz' }), 'not_closed');
});

test('bad geometry → invalid_argument', async () => {
  await rejectsCode(createDeformer(indexedSphere(), { weldTolerance: -1 }), 'invalid_argument', /weldTolerance/);
  await rejectsCode(createDeformer(new THREE.BufferGeometry()), 'invalid_argument', /position/);
  await rejectsCode(createDeformer({}), 'invalid_argument', /geometry/);
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(12), 3));
  await rejectsCode(createDeformer(g), 'invalid_argument', /triangles/);
  await rejectsCode(createDeformer(indexedSphere(), { normals: 'flat' }), 'invalid_argument', /normals/);
  await rejectsCode(createDeformer(indexedSphere(), { nope: 1 }), 'invalid_argument', /options\.nope/);
});
