// g.bakeAnimation(take) (`isovol/three`): a take baked into a three.js geometry's morph targets and
// an AnimationClip, played by three's AnimationMixer, written by three's own GLTFExporter (checked
// by the Khronos glTF-Validator, read back by GLTFLoader) and compared with the package's own glb
// writer (d.bake). Every volume is measured here from what three draws: base + Σ influence · morph.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import * as THREE from 'three';
import { GLTFExporter } from 'three/examples/jsm/exporters/GLTFExporter.js';
import validator from 'gltf-validator';
import { createDeformer } from 'isovol/three';
import { loadGltf } from './gltfLoad.mjs';
import { rejectsCode } from './helpers.mjs';
import { drawnPosition, drawnVolume } from './drawn.mjs';

// GLTFExporter reads its Blob back with FileReader, which Node (20, 22) lacks; Blob it has.
globalThis.FileReader ??= class FileReader {
  readAsArrayBuffer(blob) {
    blob.arrayBuffer().then((b) => {
      this.result = b;
      this.onloadend?.();
    });
  }
  readAsDataURL(blob) {
    blob.arrayBuffer().then((b) => {
      this.result = `data:${blob.type || 'application/octet-stream'};base64,${Buffer.from(b).toString('base64')}`;
      this.onloadend?.();
    });
  }
};

const twist = (time, amount) => ({ time, presets: [{ preset: 'twist', axis: 'z', amount }, { preset: 'squash', axis: 'x', amount: 1 - amount / 300 }] });
const take = { format: 'isovol.take', version: 1, name: 'Twist', rate: 10, tolerance: 0, keys: [twist(0, 0), twist(1, 90)] };

/** Every drawn vertex position of the meshes under `root` (flat, f64), in traversal order, and their base (unmorphed) positions. */
function drawnPositions(root) {
  root.updateMatrixWorld(true);
  const out = [];
  const base = [];
  const p = new THREE.Vector3();
  root.traverse((o) => {
    if (!o.isMesh) return;
    const pos = o.geometry.getAttribute('position');
    for (let i = 0; i < pos.count; i++) {
      out.push(...drawnPosition(o, i, p).toArray());
      base.push(...p.fromBufferAttribute(pos, i).applyMatrix4(o.matrixWorld).toArray());
    }
  });
  out.base = base;
  return out;
}

/**
 * An AnimationMixer on `root` playing `clip` once, held at its end (under LoopRepeat, the
 * default, time = duration wraps back to 0); `seek(t)` shows time `t` (restarting the action,
 * which a clamped end pauses).
 */
function player(root, clip) {
  const mixer = new THREE.AnimationMixer(root);
  const action = mixer.clipAction(clip).setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;
  action.play();
  return {
    seek(t) {
      action.reset();
      mixer.setTime(t);
    },
  };
}

/** Plays `clip` on `root` at every sample time and halfway between: the worst relative volume errors. */
function play(root, clip, times, rest) {
  const mixer = player(root, clip);
  let sample = 0;
  let half = 0;
  for (let i = 0; i < times.length; i++) {
    mixer.seek(times[i]);
    sample = Math.max(sample, Math.abs(drawnVolume(root) - rest) / Math.abs(rest));
    if (i === 0) continue;
    mixer.seek(0.5 * (times[i - 1] + times[i]));
    half = Math.max(half, Math.abs(drawnVolume(root) - rest) / Math.abs(rest));
  }
  return { mixer, sample, half };
}

const f32ulp = (x) => 2 ** (Math.floor(Math.log2(Math.max(Math.abs(x), 2 ** -126))) - 23);

/**
 * The worst distance between what `root` draws at sample `k` and the bake's frame `k` through
 * `map`, in f32 ulps of the larger of the coordinate and its base: a player's `base + delta` (f32
 * delta, f32 sum) is within one of the frame. Played at the keyframe times as the track holds
 * them (f32, as glTF stores them too): there the weights are exactly 0 and 1.
 */
function ulpsFromFrames(root, mixer, frames, map, welded) {
  let worst = 0;
  for (let k = 0; k < frames.times.length; k++) {
    mixer.seek(Math.fround(frames.times[k]));
    const p = drawnPositions(root);
    for (let v = 0; v < map.length; v++) {
      for (let c = 0; c < 3; c++) {
        const f = frames.positions[3 * welded * k + 3 * map[v] + c];
        const scale = Math.max(Math.abs(f), Math.abs(p.base[3 * v + c]));
        worst = Math.max(worst, Math.abs(p[3 * v + c] - f) / f32ulp(scale));
      }
    }
  }
  return worst;
}

async function exportGlb(object, clip) {
  const bytes = await new GLTFExporter().parseAsync(object, { binary: true, animations: [clip] });
  return new Uint8Array(bytes);
}

const geometries = [
  ['an indexed SphereGeometry (UV seam), normals: deformer', () => new THREE.SphereGeometry(1, 32, 16), 'deformer'],
  ['a non-indexed TorusKnotGeometry, normals: compute', () => new THREE.TorusKnotGeometry(1, 0.35, 64, 12).toNonIndexed(), 'compute'],
  ['an indexed TorusKnotGeometry, normals: none', () => new THREE.TorusKnotGeometry(1, 0.35, 64, 12), 'none'],
];

for (const [label, make, normals] of geometries) {
  test(`bakeAnimation on ${label}: AnimationMixer plays every sample volume-exact and the blends within the report; GLTFExporter writes it; d.bake agrees`, async () => {
    const geometry = make();
    geometry.computeBoundingBox();
    geometry.computeBoundingSphere();
    const mesh = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial());
    const scene = new THREE.Scene();
    scene.add(mesh);
    const rest = drawnVolume(mesh);
    const g = await createDeformer(geometry, { dims: 5, backend: 'cpu', normals });
    try {
      const welded = g.deformer.vertexCount;
      const frames = await g.deformer.bakeFrames(take); // the reference: the same solves
      const seen = [];
      const clip = await g.bakeAnimation(take, { mesh, sliceMs: 0, onProgress: (p) => seen.push(p) });
      const report = g.deformer.bakeReport;
      assert.ok(seen.length > 0 && seen.at(-1).solved === report.samples);
      assert.equal(report.samples, 11);
      assert.ok(clip instanceof THREE.AnimationClip);
      assert.equal(clip.name, 'Twist');
      assert.ok(Math.abs(clip.duration - 1) < 1e-12);
      assert.equal(clip.tracks.length, 1);
      assert.equal(clip.tracks[0].name, `${mesh.uuid}.morphTargetInfluences`);
      assert.equal(clip.tracks[0].getInterpolation(), THREE.InterpolateLinear);
      assert.equal(g.baked, true);

      // What the geometry holds: the rest pose as base, one named relative target per sample.
      const morphs = geometry.morphAttributes.position;
      assert.equal(morphs.length, 11);
      assert.equal(geometry.morphTargetsRelative, true);
      assert.deepEqual(morphs.map((m) => m.name), frames.names);
      assert.equal(mesh.morphTargetInfluences.length, 11);
      assert.ok(mesh.morphTargetInfluences.every((w) => w === 0), 'rest pose when nothing plays');
      assert.equal(mesh.morphTargetDictionary['key 1 @ 1.000 s'], 10);
      assert.equal(Math.abs(drawnVolume(mesh) - rest) / Math.abs(rest) < 1e-12, true, 'the base is the rest pose');
      assert.equal(geometry.morphAttributes.normal?.length ?? 0, normals === 'none' ? 0 : 11);

      // 1. Played by AnimationMixer on the Mesh.
      const own = play(mesh, clip, frames.times, rest);
      assert.ok(own.sample < 1e-6, `worst sample volume error ${own.sample}`);
      assert.ok(own.half <= report.worstBlendError * 1.05 + 1e-7, `worst halfway ${own.half} vs reported ${report.worstBlendError}`);
      assert.ok(own.half > 0.1 * report.worstBlendError, `worst halfway ${own.half} vs reported ${report.worstBlendError}`);
      const ulps = ulpsFromFrames(mesh, own.mixer, frames, g.vertexMap, welded);
      assert.ok(ulps <= 1, `positions at samples within ${ulps} f32 ulps of bakeFrames' frames`);

      // The bounding volumes cover every sample.
      const box = geometry.boundingBox;
      const sphere = geometry.boundingSphere;
      for (let k = 0; k < frames.times.length; k++) {
        own.mixer.seek(frames.times[k]);
        const p = drawnPositions(mesh);
        for (let i = 0; i < p.length; i += 3) {
          const v = new THREE.Vector3(p[i], p[i + 1], p[i + 2]);
          assert.ok(box.containsPoint(v), `sample ${k}: vertex ${i / 3} outside the box`);
          assert.ok(v.distanceTo(sphere.center) <= sphere.radius * (1 + 1e-7), `sample ${k}: vertex ${i / 3} outside the sphere`);
        }
      }

      // Normals: at a sample, base + delta is that mode's normal of the sample's shape.
      if (normals !== 'none') {
        const k = 10;
        own.mixer.seek(frames.times[k]);
        const check = new THREE.BufferGeometry();
        const p = drawnPositions(mesh);
        check.setAttribute('position', new THREE.Float32BufferAttribute(p, 3));
        if (geometry.index !== null) check.setIndex(geometry.index);
        check.computeVertexNormals(); // hard edges kept (compute); smooth over the index (deformer: compared on a welded sphere)
        const base = geometry.getAttribute('normal');
        const delta = geometry.morphAttributes.normal[k];
        let worst = 0;
        for (let v = 0; v < base.count; v++) {
          const n = new THREE.Vector3().fromBufferAttribute(base, v).add(new THREE.Vector3().fromBufferAttribute(delta, v)).normalize();
          if (normals === 'compute') worst = Math.max(worst, n.distanceTo(new THREE.Vector3().fromBufferAttribute(check.getAttribute('normal'), v)));
          else worst = Math.max(worst, n.distanceTo(weldedNormal(g, p, v)));
        }
        assert.ok(worst < 1e-5, `normals at sample ${k}: ${worst}`);
      }

      // 2. Three's own GLTFExporter, the scene holding the mesh (the track finds it by uuid).
      const bytes = await exportGlb(scene, clip);
      const report2 = await validator.validateBytes(bytes);
      assert.equal(report2.issues.numErrors, 0, JSON.stringify(report2.issues.messages.filter((m) => m.severity === 0)));
      const exported = await loadGltf(bytes);
      assert.equal(exported.animations.length, 1);
      assert.equal(exported.animations[0].name, 'Twist');
      const back = [];
      exported.scene.traverse((o) => o.isMesh && back.push(o));
      assert.equal(back.length, 1);
      assert.deepEqual(Object.keys(back[0].morphTargetDictionary), frames.names, 'extras.targetNames → morphTargetDictionary');
      const json = glbJson(bytes);
      assert.deepEqual(json.meshes[0].extras.targetNames, frames.names);
      assert.equal(json.animations[0].samplers[0].interpolation, 'LINEAR');
      assert.equal(Boolean(json.meshes[0].primitives[0].targets[0].NORMAL), normals !== 'none');
      const theirs = play(exported.scene, exported.animations[0], frames.times, rest);
      assert.ok(theirs.sample < 1e-6, `exported: worst sample volume error ${theirs.sample}`);
      assert.ok(theirs.half <= report.worstBlendError * 1.05 + 1e-7, `exported: worst halfway ${theirs.half} vs ${report.worstBlendError}`);
      // The exporter writes the geometry as it is (vertex order kept, non-indexed included).
      assert.ok(ulpsFromFrames(exported.scene, theirs.mixer, frames, g.vertexMap, welded) <= 1);

      // The mesh alone exports too (input = the mesh: the track's uuid is the root's).
      const alone = glbJson(await exportGlb(mesh, clip));
      assert.equal(alone.animations[0].channels[0].target.path, 'weights');

      // 3. The package's own writer, same deformer, same take: the same positions at every sample.
      const glb = g.deformer.bake(take);
      const file = await loadGltf(glb);
      const fileMix = player(file.scene, file.animations[0]);
      let worstUlps = 0;
      for (const t of frames.times) {
        own.mixer.seek(Math.fround(t));
        fileMix.seek(Math.fround(t));
        const a = drawnPositions(mesh);
        const b = drawnPositions(file.scene); // the deformer's welded vertices
        for (let v = 0; v < g.vertexMap.length; v++) {
          for (let c = 0; c < 3; c++) {
            const f = b[3 * g.vertexMap[v] + c];
            const scale = Math.max(Math.abs(f), Math.abs(a.base[3 * v + c]));
            worstUlps = Math.max(worstUlps, Math.abs(a[3 * v + c] - f) / f32ulp(scale));
          }
        }
      }
      assert.ok(worstUlps <= 2, `bakeAnimation vs d.bake: ${worstUlps} f32 ulps`);
      console.log(`# ${label}: ${welded} welded of ${g.vertexMap.length} vertices; samples ${own.sample.toExponential(2)}, halfway ${own.half.toExponential(3)} (report ${report.worstBlendError.toExponential(3)}); exported ${theirs.sample.toExponential(2)} / ${theirs.half.toExponential(3)}; vs d.bake ${worstUlps} ulps; three glb ${bytes.length} B, d.bake glb ${glb.length} B`);

      // clearBake: the morph targets go, the rest pose stays; apply() draws the current frame.
      // Replacing or removing them disposes the geometry (WebGLRenderer caches morph data per
      // geometry and target count).
      let disposed = 0;
      geometry.addEventListener('dispose', () => disposed++);
      g.clearBake();
      assert.equal(disposed, 1);
      assert.equal(g.baked, false);
      assert.equal(geometry.morphAttributes.position, undefined);
      assert.equal(geometry.morphAttributes.normal, undefined);
      assert.equal(geometry.morphTargetsRelative, false);
      assert.equal(mesh.morphTargetInfluences, undefined);
      await g.bakeAnimation(take, { name: 'again' });
      assert.equal(disposed, 1, 'nothing to drop');
      assert.equal(geometry.morphAttributes.position.length, 11);
      await g.bakeAnimation(take, { mesh });
      assert.equal(disposed, 2, 'the last bake dropped');
      assert.equal(mesh.morphTargetInfluences.length, 11);
      g.lattice.preset('bend', 'y', 30);
      await g.update();
      assert.equal(g.baked, false, 'update() removes the bake');
      assert.equal(disposed, 3);
      assert.equal(geometry.morphTargetsRelative, false, 'restored to what it was before the first bake');
      assert.equal(geometry.morphAttributes.position, undefined);
    } finally {
      g.dispose();
    }
  });
}

/** The deformer-mode normal of geometry vertex `v`: smooth, area-weighted over the welded mesh at positions `p` (per geometry vertex). */
function weldedNormal(g, p, v) {
  const idx = g.deformer.indices();
  const w = g.vertexMap[v];
  // A welded vertex's position: that of any geometry vertex mapped to it.
  const at = new Map();
  for (let u = 0; u < g.vertexMap.length; u++) if (!at.has(g.vertexMap[u])) at.set(g.vertexMap[u], u);
  const P = (i) => new THREE.Vector3(p[3 * at.get(i)], p[3 * at.get(i) + 1], p[3 * at.get(i) + 2]);
  const n = new THREE.Vector3();
  for (let t = 0; t < idx.length; t += 3) {
    if (idx[t] !== w && idx[t + 1] !== w && idx[t + 2] !== w) continue;
    const [a, b, c] = [P(idx[t]), P(idx[t + 1]), P(idx[t + 2])];
    n.add(b.sub(a).cross(c.sub(a)));
  }
  return n.normalize();
}

/** The JSON chunk of a GLB. */
function glbJson(bytes) {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const length = view.getUint32(12, true);
  return JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + length)));
}

test('bakeAnimation without a mesh: the track is relative to the mixer root; bad input throws invalid_argument naming the field', async () => {
  const geometry = new THREE.SphereGeometry(1, 16, 8);
  const mesh = new THREE.Mesh(geometry);
  const g = await createDeformer(geometry, { dims: 4, backend: 'cpu' });
  try {
    const clip = await g.bakeAnimation(JSON.stringify({ ...take, name: undefined, rate: 4 }));
    assert.equal(clip.name, 'isovol take');
    assert.equal(clip.tracks[0].name, '.morphTargetInfluences');
    mesh.updateMorphTargets();
    const rest = g.deformer.validation.signedVolume;
    const { sample } = play(mesh, clip, g.deformer.bakeReport.times, rest);
    assert.ok(sample < 1e-6, `${sample}`);

    const other = new THREE.Mesh(new THREE.SphereGeometry(1, 16, 8));
    await rejectsCode(g.bakeAnimation(take, { mesh: other }), 'invalid_argument', /options\.mesh.*does not draw this geometry/);
    await rejectsCode(g.bakeAnimation(take, { mesh: {} }), 'invalid_argument', /options\.mesh/);
    await rejectsCode(g.bakeAnimation(take, { mesh: geometry }), 'invalid_argument', /options\.mesh/);
    await rejectsCode(g.bakeAnimation(take, { name: 3 }), 'invalid_argument', /options\.name/);
    await rejectsCode(g.bakeAnimation(take, null), 'invalid_argument', /options/);
    await rejectsCode(g.bakeAnimation(take, { sliceMs: -1 }), 'invalid_argument', /options\.sliceMs/);
    await rejectsCode(g.bakeAnimation({ ...take, keys: [twist(1, 0), twist(0.5, 10)] }), 'invalid_argument', /keys\[1\]\.time/);
    await rejectsCode(g.bakeAnimation(undefined), 'invalid_argument', /take/);
    assert.equal(geometry.morphAttributes.position.length, 5, 'a refused bake leaves the last one');

    // Morph targets that are not a bake's are refused, not replaced.
    g.clearBake();
    geometry.morphAttributes.position = [new THREE.Float32BufferAttribute(new Float32Array(3 * geometry.getAttribute('position').count), 3)];
    await rejectsCode(g.bakeAnimation(take), 'invalid_argument', /geometry\.morphAttributes.*position/);
    assert.equal(geometry.morphAttributes.position.length, 1);
    g.clearBake(); // nothing of ours to clear: theirs stay
    assert.equal(geometry.morphAttributes.position.length, 1);
  } finally {
    g.dispose();
  }
  await rejectsCode(g.bakeAnimation(take), 'disposed');
});
