// What three.js draws, recomputed in f64 for the tests: a vertex with its relative morph targets
// applied as three's shader applies them (base + Σ influence · delta), in world space, and the
// volume of the drawn triangles.
import assert from 'node:assert/strict';
import * as THREE from 'three';

/** Vertex `i` of `mesh` as three draws it now (`morphed`: with its morph targets), world space. */
export function drawnPosition(mesh, i, out = new THREE.Vector3(), morphed = true) {
  const g = mesh.geometry;
  out.fromBufferAttribute(g.getAttribute('position'), i);
  const morphs = morphed ? (g.morphAttributes.position ?? []) : [];
  if (morphs.length > 0) assert.ok(g.morphTargetsRelative, 'glTF morph targets are deltas');
  const d = new THREE.Vector3();
  morphs.forEach((m, k) => {
    const w = mesh.morphTargetInfluences[k];
    if (w !== 0) out.add(d.fromBufferAttribute(m, i).multiplyScalar(w));
  });
  return out.applyMatrix4(mesh.matrixWorld);
}

/** The volume three draws under `root` now (`morphed: false`: the base, no morph targets). */
export function drawnVolume(root, morphed = true) {
  root.updateMatrixWorld(true);
  let v = 0;
  const p = [new THREE.Vector3(), new THREE.Vector3(), new THREE.Vector3()];
  const c = new THREE.Vector3();
  root.traverse((mesh) => {
    if (!mesh.isMesh) return;
    const index = mesh.geometry.index;
    const n = index === null ? mesh.geometry.getAttribute('position').count : index.count;
    for (let t = 0; t < n; t += 3) {
      for (let k = 0; k < 3; k++) drawnPosition(mesh, index === null ? t + k : index.getX(t + k), p[k], morphed);
      v += p[0].dot(c.crossVectors(p[1], p[2])) / 6;
    }
  });
  return v;
}
