// An exported animation played back in Node by three.js (GLTFLoader + AnimationMixer), the
// volume recomputed from what it draws. Shared by the page's end-to-end tests.
import * as THREE from '../../js/node_modules/three/build/three.module.js';
// The package's GLTFLoader-in-Node helper: textured files load too (their images are skipped).
import { loadGltf } from '../../js/test/gltfLoad.mjs';

/** An exported animation read by three.js (Node) and its played volume: `volumeAt(t)` drives an AnimationMixer to `t` seconds and sums the drawn triangles, morph targets applied as three's shader does. */
export async function playAnimation(buffer) {
  const gltf = await loadGltf(new Uint8Array(buffer));
  const mixer = new THREE.AnimationMixer(gltf.scene);
  const clip = gltf.animations[gltf.animations.length - 1];
  mixer.clipAction(clip).play();
  const volumeAt = (t) => {
    if (t !== null) mixer.setTime(t);
    gltf.scene.updateMatrixWorld(true);
    let v = 0;
    const p = [new THREE.Vector3(), new THREE.Vector3(), new THREE.Vector3()];
    const d = new THREE.Vector3();
    gltf.scene.traverse((mesh) => {
      if (!mesh.isMesh) return;
      const g = mesh.geometry;
      const pos = g.getAttribute('position');
      const morphs = t === null ? [] : (g.morphAttributes.position ?? []);
      const at = (i, out) => {
        out.fromBufferAttribute(pos, i);
        morphs.forEach((m, k) => out.add(d.fromBufferAttribute(m, i).multiplyScalar(mesh.morphTargetInfluences[k])));
        return out.applyMatrix4(mesh.matrixWorld);
      };
      for (let f = 0; f < g.index.count; f += 3) {
        for (let k = 0; k < 3; k++) at(g.index.getX(f + k), p[k]);
        v += p[0].dot(new THREE.Vector3().crossVectors(p[1], p[2])) / 6;
      }
    });
    return v;
  };
  return { clip, volumeAt, times: [...clip.tracks[0].times] };
}
