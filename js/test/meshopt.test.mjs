// A seam-split textured glb packed by gltfpack (the npm build of the real C++ tool: a producer
// independent of isovol) with `-cc` (EXT_meshopt_compression + KHR_mesh_quantization: u16
// positions under a dequantizing node scale, octahedral i8 normals, u16 UVs) and with
// `-cc -ce khr` (KHR_meshopt_compression, vertex codec version 1), through
// Deformer.create(bytes) and d.export('glb'). Both files are read by three's GLTFLoader (with
// its MeshoptDecoder for the packed input); volume and UVs are measured from what it loads,
// and the Khronos glTF-Validator checks the export.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { MeshoptDecoder } from 'three/examples/jsm/libs/meshopt_decoder.module.js';
import validator from 'gltf-validator';
import { pack } from 'gltfpack';
import { Deformer } from '../dist/index.js';
import { readGlb, seamSplitScene } from './glb.mjs';

// Node has no image decoder: the loader's texture loads fail (and say so); the geometry is what matters here.
const quiet = console.error;
globalThis.self ??= globalThis;

/** gltfpack `args` on a GLB, in memory. */
async function gltfpack(input, args) {
  const files = { 'in.glb': input };
  await pack(['-i', 'in.glb', '-o', 'out.glb', ...args], {
    read: (path) => files[path],
    write: (path, data) => {
      files[path] = data;
    },
  });
  return new Uint8Array(files['out.glb']);
}

async function load(bytes) {
  await MeshoptDecoder.ready;
  const loader = new GLTFLoader().setMeshoptDecoder(MeshoptDecoder);
  console.error = () => {};
  try {
    const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
    return await loader.parseAsync(buffer, '');
  } finally {
    console.error = quiet;
  }
}

/** The drawn meshes of a loaded glTF, in traversal order, world matrices updated. */
function meshes(gltf) {
  gltf.scene.updateWorldMatrix(true, true);
  const out = [];
  gltf.scene.traverse((o) => o.isMesh && out.push(o));
  return out;
}

/** The signed volume of the drawn triangles in world space (a mirroring matrix flips it back). */
function loadedVolume(gltf) {
  let v = 0;
  const p = [new THREE.Vector3(), new THREE.Vector3(), new THREE.Vector3()];
  for (const mesh of meshes(gltf)) {
    const pos = mesh.geometry.getAttribute('position');
    const index = mesh.geometry.index;
    const sign = mesh.matrixWorld.determinant() < 0 ? -1 : 1;
    const n = index === null ? pos.count : index.count;
    for (let t = 0; t < n; t += 3) {
      for (let k = 0; k < 3; k++) p[k].fromBufferAttribute(pos, index === null ? t + k : index.getX(t + k)).applyMatrix4(mesh.matrixWorld);
      v += (sign * p[0].dot(new THREE.Vector3().crossVectors(p[1], p[2]))) / 6;
    }
  }
  return v;
}

/** An attribute's stored components (not normalized), and its array type. */
function stored(attribute) {
  const values = [];
  for (let i = 0; i < attribute.count; i++) {
    for (let k = 0; k < attribute.itemSize; k++) {
      values.push(
        attribute.isInterleavedBufferAttribute
          ? attribute.data.array[i * attribute.data.stride + attribute.offset + k]
          : attribute.array[i * attribute.itemSize + k],
      );
    }
  }
  const array = attribute.isInterleavedBufferAttribute ? attribute.data.array : attribute.array;
  return { type: array.constructor.name, normalized: attribute.normalized, values };
}

for (const [name, args, extension] of [
  ['-cc', ['-cc'], 'EXT_meshopt_compression'],
  ['-cc -ce khr', ['-cc', '-ce', 'khr'], 'KHR_meshopt_compression'],
]) {
  test(`a glb packed by gltfpack ${name} (meshopt + quantization) deforms keeping its volume and UVs, and exports valid uncompressed glTF`, async (t) => {
    const input = await gltfpack(seamSplitScene(), args);
    const packed = readGlb(input).json;
    assert.ok(packed.extensionsRequired.includes(extension), JSON.stringify(packed.extensionsRequired));
    assert.ok(packed.extensionsRequired.includes('KHR_mesh_quantization'));
    assert.notEqual(packed.accessors[packed.meshes[0].primitives[0].attributes.POSITION].componentType, 5126, 'quantized positions');

    const d = await Deformer.create(input, { dims: 6, name: 'packed.glb', backend: 'cpu' });
    try {
      assert.equal(d.validation.closed, true, 'welded into a closed surface');
      d.lattice.preset('twist', 'z', 60);
      await d.update();
      const output = d.export('glb');

      const report = await validator.validateBytes(output);
      assert.equal(report.issues.numErrors, 0, JSON.stringify(report.issues.messages.filter((m) => m.severity === 0)));
      const json = readGlb(output).json;
      assert.ok(!JSON.stringify(json).includes('meshopt'), 'no meshopt extension left');

      const [a, b] = [await load(input), await load(output)];
      const before = loadedVolume(a);
      const after = loadedVolume(b);
      const relative = Math.abs(after - before) / Math.abs(before);
      assert.ok(relative <= 1e-6, `volume ${before} -> ${after} (${relative.toExponential(2)})`);
      const [ma, mb] = [meshes(a), meshes(b)];
      assert.equal(mb.length, ma.length);
      let moved = 0;
      for (const [x, y] of ma.map((m, i) => [m, mb[i]])) {
        const [pa, pb] = [x.geometry.getAttribute('position'), y.geometry.getAttribute('position')];
        assert.equal(pb.count, pa.count, 'vertex count kept');
        assert.deepEqual(stored(y.geometry.getAttribute('uv')), stored(x.geometry.getAttribute('uv')), 'UVs bit-equal, same type');
        for (let v = 0; v < pa.count; v++) {
          const [u, w] = [new THREE.Vector3().fromBufferAttribute(pa, v).applyMatrix4(x.matrixWorld), new THREE.Vector3().fromBufferAttribute(pb, v).applyMatrix4(y.matrixWorld)];
          moved = Math.max(moved, u.distanceTo(w));
        }
      }
      assert.ok(moved > 1e-2, `positions moved (${moved})`);
      t.diagnostic(`${input.length} bytes packed -> ${output.length} exported; volume ${before} -> ${after} (relative ${relative.toExponential(2)}); validator: ${report.issues.numErrors} errors, ${report.issues.numWarnings} warnings; moved up to ${moved.toFixed(3)}`);
    } finally {
      d.dispose();
    }
  });
}
