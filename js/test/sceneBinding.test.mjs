// `IsovolScene` (isovol/three): a deformer read from a file, drawn on three's GLTFLoader copy of
// the same file. Volumes are recomputed here from the drawn triangles; the drawn positions are
// compared with the deformer's own export, read back by GLTFLoader.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import * as THREE from 'three';
import { loadGltf as load } from './gltfLoad.mjs';
import { IsovolScene } from 'isovol/three';
import { Deformer } from 'isovol';
import { seamSplitScene } from './glb.mjs';
import { icosphere, throwsCode } from './helpers.mjs';

/** The signed volume of the drawn triangles (world space: the copies have identity transforms). */
function drawnVolume(view) {
  let v = 0;
  const p = [new THREE.Vector3(), new THREE.Vector3(), new THREE.Vector3()];
  for (const mesh of view.meshes) {
    assert.ok(mesh.matrixWorld.equals(new THREE.Matrix4()), 'the copies are in world space');
    const pos = mesh.geometry.getAttribute('position');
    const index = mesh.geometry.index;
    const n = index === null ? pos.count : index.count;
    for (let t = 0; t < n; t += 3) {
      for (let k = 0; k < 3; k++) p[k].fromBufferAttribute(pos, index === null ? t + k : index.getX(t + k));
      v += p[0].dot(new THREE.Vector3().crossVectors(p[1], p[2])) / 6;
    }
  }
  return v;
}

/** World-space positions of every mesh vertex of a loaded glTF, in traversal order. */
function worldPositions(root) {
  root.updateWorldMatrix(true, true);
  const out = [];
  root.traverse((o) => {
    if (!o.isMesh) return;
    const pos = o.geometry.getAttribute('position');
    for (let v = 0; v < pos.count; v++) out.push(new THREE.Vector3().fromBufferAttribute(pos, v).applyMatrix4(o.matrixWorld));
  });
  return out;
}

test('a seam-split scene under a mirror and a non-uniform scale: drawn where the export puts it, its volume kept', async () => {
  const input = seamSplitScene();
  const d = await Deformer.create(input, { dims: 6, name: 'scene.glb', backend: 'cpu' });
  try {
    const gltf = await load(input);
    const view = IsovolScene.bind(d, gltf.scene);
    assert.equal(view.meshes.length, 2, 'one mesh per primitive');
    const drawnCount = view.meshes.reduce((s, m) => s + m.geometry.getAttribute('position').count, 0);
    assert.equal(drawnCount, d.storedVertexCount, 'every stored vertex is drawn');
    assert.deepEqual(view.meshes.map((m) => m.material.name), ['Red', 'Blue'], 'the loaded materials');
    const rest = drawnVolume(view);
    assert.ok(rest > 0, `the mirror keeps the winding outward (volume ${rest})`);

    d.lattice.preset('twist', 'z', 60);
    await d.update();
    view.apply();
    const after = drawnVolume(view);
    assert.ok(Math.abs(after - rest) / rest < 1e-6, `drawn volume ${rest} -> ${after}`);

    // The deformer's own export, read by three and placed by its own node transforms.
    const exported = worldPositions((await load(d.export('glb'))).scene);
    const drawn = view.meshes.flatMap((m) => {
      const pos = m.geometry.getAttribute('position');
      return Array.from({ length: pos.count }, (_, v) => new THREE.Vector3().fromBufferAttribute(pos, v));
    });
    assert.equal(drawn.length, exported.length);
    let worst = 0;
    for (let i = 0; i < drawn.length; i++) worst = Math.max(worst, drawn[i].distanceTo(exported[i]));
    assert.ok(worst < 1e-5, `drawn vs exported positions differ by ${worst}`);
    for (const m of view.meshes) {
      const n = m.geometry.getAttribute('normal');
      for (let v = 0; v < n.count; v++) assert.ok(Math.abs(Math.hypot(n.getX(v), n.getY(v), n.getZ(v)) - 1) < 1e-5, 'unit normals');
    }
    view.dispose();
  } finally {
    d.dispose();
  }
});

test('binding an object that is not the file the deformer read names the mesh and vertex', async () => {
  const { positions, indices } = icosphere(2);
  const d = await Deformer.create({ positions, indices }, { backend: 'cpu' });
  try {
    const other = new THREE.Mesh(new THREE.BoxGeometry(3, 3, 3));
    other.name = 'Box';
    throwsCode(() => IsovolScene.bind(d, other), 'invalid_argument', /object: mesh 0 \(`Box`\).*vertex 0/);
    throwsCode(() => IsovolScene.bind(d, new THREE.Group()), 'invalid_argument', /object.*no mesh/);
    throwsCode(() => IsovolScene.bind(d, other, { tolerance: -1 }), 'invalid_argument', /options\.tolerance/);
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(Float32Array.from(positions), 3));
    const same = new THREE.Mesh(g);
    const view = IsovolScene.bind(d, same);
    assert.equal(view.bindings[0].vertexMap.length, positions.length / 3);
    await d.update();
    throwsCode(() => IsovolScene.bind(d, same), 'invalid_argument', /deformer.*rest/);
  } finally {
    d.dispose();
  }
});
