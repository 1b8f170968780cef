// d.bake(take): a seam-split textured glb baked into a glTF animation, played back by three.js
// (GLTFLoader + AnimationMixer) and measured here: the volume of what the player draws
// (base + Σ influence · morph delta, world space) at every sample and between samples, and
// the Khronos glTF-Validator's verdict on the file.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import * as THREE from 'three';
import { loadGltf as load } from './gltfLoad.mjs';
import validator from 'gltf-validator';
import { Deformer } from '../dist/index.js';
import { seamSplitScene } from './glb.mjs';
import { icosphere, throwsCode } from './helpers.mjs';
import { drawnVolume as playedVolume } from './drawn.mjs';

const twist = (time, amount) => ({ time, presets: [{ preset: 'twist', axis: 'z', amount }, { preset: 'squash', axis: 'x', amount: 1 - amount / 300 }] });

test('a baked take of a seam-split textured glb plays in three.js with every sample volume-exact and the blends within the report', async () => {
  const input = seamSplitScene();
  const d = await Deformer.create(input, { dims: 6, name: 'scene.glb' });
  try {
    const rest = playedVolume((await load(input)).scene);
    assert.ok(Math.abs(rest) > 0.1, `rest volume ${rest}`);
    const bytes = d.bake({ format: 'isovol.take', version: 1, name: 'Twist', rate: 10, tolerance: 0, keys: [twist(0, 0), twist(1, 60)] });
    const report = d.bakeReport;
    assert.equal(report.samples, 11);
    assert.equal(report.keys, 2);

    const v = await validator.validateBytes(bytes);
    assert.equal(v.issues.numErrors, 0, JSON.stringify(v.issues.messages.filter((m) => m.severity === 0)));

    const gltf = await load(bytes);
    const clip = gltf.animations.find((a) => a.name === 'Twist');
    assert.ok(clip, `animations: ${gltf.animations.map((a) => a.name)}`);
    assert.ok(Math.abs(clip.duration - 1) < 1e-6);
    let meshes = 0;
    gltf.scene.traverse((o) => {
      if (o.isMesh) {
        meshes++;
        assert.equal(o.geometry.morphAttributes.position.length, 11);
        assert.equal(Object.keys(o.morphTargetDictionary)[10], 'key 1 @ 1.000 s', 'target names from extras.targetNames');
        assert.ok(o.material.map !== undefined, 'the material is kept');
      }
    });
    assert.ok(meshes > 0);
    const mixer = new THREE.AnimationMixer(gltf.scene);
    mixer.clipAction(clip).play();
    for (const t of report.times) {
      mixer.setTime(t);
      const played = playedVolume(gltf.scene);
      assert.ok(Math.abs(played - rest) / Math.abs(rest) < 1e-6, `t = ${t}: ${played} vs ${rest}`);
    }
    let worstMid = 0;
    for (let i = 1; i < report.times.length; i++) {
      mixer.setTime(0.5 * (report.times[i - 1] + report.times[i]));
      worstMid = Math.max(worstMid, Math.abs(playedVolume(gltf.scene) - rest) / Math.abs(rest));
    }
    assert.ok(worstMid <= report.worstBlendError + 1e-6, `${worstMid} vs reported ${report.worstBlendError}`);
    assert.ok(worstMid > 0.1 * report.worstBlendError, `${worstMid} vs reported ${report.worstBlendError}`);
  } finally {
    d.dispose();
  }
});

test('a bake refines to the tolerance, and a deformer made from arrays bakes one mesh', async () => {
  const d = await Deformer.create(icosphere(3), { dims: 5, backend: 'cpu' });
  try {
    const bytes = d.bake({ format: 'isovol.take', version: 1, rate: 5, tolerance: 2e-5, keys: [twist(0, 0), twist(1, 90)] });
    const r = d.bakeReport;
    assert.ok(r.samples > 6, `${r.samples} samples`);
    assert.ok(r.worstBlendError <= 2e-5, `${r.worstBlendError}`);
    const gltf = await load(bytes);
    const rest = d.validation.signedVolume;
    const mixer = new THREE.AnimationMixer(gltf.scene);
    mixer.clipAction(gltf.animations[0]).play();
    let worst = 0;
    for (let i = 1; i < r.times.length; i++) {
      for (const s of [0.25, 0.5, 0.75]) {
        mixer.setTime(r.times[i - 1] + s * (r.times[i] - r.times[i - 1]));
        worst = Math.max(worst, Math.abs(playedVolume(gltf.scene) - rest) / Math.abs(rest));
      }
    }
    assert.ok(worst <= 2.1e-5 && worst > 0, `${worst}`);
  } finally {
    d.dispose();
  }
});

/** Signed volume of flat positions over flat triangle indices (f64 sums of the f32 values). */
function volumeOf(positions, indices, offset = 0) {
  let v = 0;
  const at = (i) => [positions[offset + 3 * i], positions[offset + 3 * i + 1], positions[offset + 3 * i + 2]];
  for (let t = 0; t < indices.length; t += 3) {
    const [a, b, c] = [at(indices[t]), at(indices[t + 1]), at(indices[t + 2])];
    v += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])) / 6;
  }
  return v;
}

test('bakeAsync reports growing progress and writes the same file as bake; bakeFrames hands over every sample volume-exact; an abort rejects with its reason', async () => {
  const mesh = icosphere(3);
  const d = await Deformer.create(mesh, { dims: 5, backend: 'cpu' });
  try {
    const take = { format: 'isovol.take', version: 1, rate: 10, keys: [twist(0, 0), twist(1, 90)] };
    const sync = d.bake(take);
    const seen = [];
    const bytes = await d.bakeAsync(take, { sliceMs: 0, onProgress: (p) => seen.push(p) });
    const r = d.bakeReport;
    assert.deepEqual(bytes, sync, 'the same file either way');
    assert.ok(seen.length >= r.samples - 1, `${seen.length} progress calls for ${r.samples} samples`);
    for (let i = 1; i < seen.length; i++) assert.ok(seen[i].solved >= seen[i - 1].solved && seen[i].solved <= seen[i].planned, JSON.stringify(seen[i]));
    assert.deepEqual(seen.at(-1), { solved: r.samples, planned: r.samples });

    const frames = await d.bakeFrames(take);
    const n = d.vertexCount;
    assert.equal(frames.times.length, r.samples);
    assert.equal(frames.names.length, r.samples);
    assert.equal(frames.positions.length, r.samples * n * 3);
    assert.deepEqual([...frames.times], r.times);
    const rest = volumeOf(mesh.positions, mesh.indices);
    for (let k = 0; k < r.samples; k++) {
      const v = volumeOf(frames.positions, mesh.indices, 3 * n * k);
      assert.ok(Math.abs(v - rest) / Math.abs(rest) < 1e-6, `sample ${k} (${frames.names[k]}): ${v} vs ${rest}`);
    }
    // The last key is a 90° twist: its frame is not the rest shape.
    assert.ok(Math.abs(frames.positions[3 * n * (r.samples - 1)] - mesh.positions[0]) > 1e-3);

    const before = d.bakeReport;
    const abort = new AbortController();
    const reason = new Error('stop');
    const p = d.bakeAsync(take, { sliceMs: 0, signal: abort.signal, onProgress: () => abort.abort(reason) });
    await assert.rejects(p, (e) => e === reason);
    assert.deepEqual(d.bakeReport, before, 'an aborted bake reports nothing');
    await assert.rejects(d.bakeAsync(take, { format: 'obj' }), (e) => e.code === 'unsupported_format');
  } finally {
    d.dispose();
  }
});

test('bad takes throw IsovolError naming the key and field', async () => {
  const d = await Deformer.create(icosphere(1), { dims: 4, backend: 'cpu' });
  try {
    const take = (keys, extra = {}) => ({ format: 'isovol.take', version: 1, ...extra, keys });
    throwsCode(() => d.bake(take([twist(1, 0), twist(0.5, 10)])), 'invalid_argument', /keys\[1\]\.time/);
    throwsCode(() => d.bake(take([{ time: 0, points: [[0, 0, 0]] }])), 'invalid_argument', /keys\[0\]\.points/);
    throwsCode(() => d.bake(take([twist(0, 0)], { rate: 2000 })), 'invalid_argument', /rate/);
    throwsCode(() => d.bake(take([{ time: 0, spin: 1 }])), 'parse', /spin/);
    throwsCode(() => d.bake(take([twist(0, 0)]), 'obj'), 'unsupported_format', /glb or gltf/);
    throwsCode(() => d.bake(undefined), 'invalid_argument', /take/);
    assert.equal(d.bakeReport, null, 'nothing was baked');
  } finally {
    d.dispose();
  }
});
