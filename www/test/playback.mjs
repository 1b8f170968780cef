// An exported animation played back in Node by three.js (GLTFLoader + AnimationMixer), the
// volume recomputed from what it draws. Shared by the page's end-to-end tests.
import * as THREE from '../../js/node_modules/three/build/three.module.js';
// The package's GLTFLoader-in-Node helper: textured files load too (their images are skipped).
import { loadGltf } from '../../js/test/gltfLoad.mjs';
import { drawnVolume } from '../../js/test/drawn.mjs';

/** An exported animation read by three.js (Node) and its played volume: `volumeAt(t)` drives an AnimationMixer to `t` seconds and sums the drawn triangles, morph targets applied as three's shader does. */
export async function playAnimation(buffer) {
  const gltf = await loadGltf(new Uint8Array(buffer));
  const mixer = new THREE.AnimationMixer(gltf.scene);
  const clip = gltf.animations[gltf.animations.length - 1];
  mixer.clipAction(clip).play();
  const volumeAt = (t) => {
    if (t !== null) mixer.setTime(t);
    return drawnVolume(gltf.scene, t !== null);
  };
  return { clip, volumeAt, times: [...clip.tracks[0].times] };
}
