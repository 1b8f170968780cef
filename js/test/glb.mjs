// A textured glTF as modelling tools export it, built here, and a minimal GLB reader for the
// tests (independent of isovol's reader): every face with its own three vertices (UV seams and
// hard normals), two primitives with two textured materials, a node hierarchy with a
// non-uniform scale and a mirror.
import { icosphere } from './helpers.mjs';

/** A 1×1 PNG. */
export const PNG = Uint8Array.from([
  137, 80, 78, 71, 13, 10, 26, 10, 0, 0, 0, 13, 73, 72, 68, 82, 0, 0, 0, 1, 0, 0, 0, 1, 8, 2, 0, 0, 0, 144, 119, 83, 222, 0, 0, 0,
  12, 73, 68, 65, 84, 120, 156, 99, 56, 161, 161, 1, 0, 2, 212, 1, 25, 5, 80, 143, 164, 0, 0, 0, 0, 73, 69, 78, 68, 174, 66, 96, 130,
]);

/**
 * The scene as GLB bytes: a face-split icosphere in two primitives under a scaled, mirrored
 * node; `pngs` are the two materials' images.
 */
export function seamSplitScene(subdivisions = 2, pngs = [PNG, PNG]) {
  const { positions, indices } = icosphere(subdivisions);
  const chunks = [];
  let length = 0;
  const views = [];
  const accessors = [];
  const view = (bytes, target) => {
    const pad = (4 - (length % 4)) % 4;
    if (pad) chunks.push(new Uint8Array(pad));
    length += pad;
    views.push({ buffer: 0, byteOffset: length, byteLength: bytes.byteLength, ...(target ? { target } : {}) });
    chunks.push(new Uint8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength));
    length += bytes.byteLength;
    return views.length - 1;
  };
  const accessor = (array, type, componentType, bounds) => {
    const n = { SCALAR: 1, VEC2: 2, VEC3: 3 }[type];
    const a = { bufferView: view(array, componentType === 5125 ? 34963 : 34962), componentType, count: array.length / n, type };
    if (bounds) {
      a.min = [0, 1, 2].map((k) => Math.min(...array.filter((_, i) => i % 3 === k)));
      a.max = [0, 1, 2].map((k) => Math.max(...array.filter((_, i) => i % 3 === k)));
    }
    accessors.push(a);
    return accessors.length - 1;
  };
  const faces = indices.length / 3;
  const primitives = [];
  for (const [material, range] of [[0, [0, faces / 2]], [1, [faces / 2, faces]]]) {
    const pos = [];
    const nor = [];
    const uv = [];
    for (let f = range[0]; f < range[1]; f++) {
      const c = [0, 1, 2].map((k) => [0, 1, 2].map((a) => positions[3 * indices[3 * f + k] + a] * 0.8 + [0.1, -0.2, 0.3][a]));
      const e1 = c[1].map((x, a) => x - c[0][a]);
      const e2 = c[2].map((x, a) => x - c[0][a]);
      const n = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]];
      const l = Math.hypot(...n);
      for (let k = 0; k < 3; k++) {
        pos.push(...c[k]);
        nor.push(...n.map((x) => x / l));
        uv.push((f % 17) / 17 + (k === 1 ? 0.02 : 0), Math.floor(f / 17) / 20 + (k === 2 ? 0.02 : 0));
      }
    }
    primitives.push({
      attributes: {
        POSITION: accessor(Float32Array.from(pos), 'VEC3', 5126, true),
        NORMAL: accessor(Float32Array.from(nor), 'VEC3', 5126),
        TEXCOORD_0: accessor(Float32Array.from(uv), 'VEC2', 5126),
      },
      indices: accessor(Uint32Array.from({ length: pos.length / 3 }, (_, i) => i), 'SCALAR', 5125),
      material,
    });
  }
  const images = pngs.map((png, i) => ({ bufferView: view(png), mimeType: 'image/png', name: `image${i}` }));
  const json = {
    asset: { version: '2.0', generator: 'isovol test' },
    scene: 0,
    scenes: [{ nodes: [0] }],
    nodes: [
      { name: 'Parent', scale: [1, 2, 0.5], translation: [1, 0, 0], children: [1] },
      { name: 'Ball', mesh: 0, scale: [-1, 1, 1], rotation: [0, 0, 0.38268343, 0.92387953] },
    ],
    meshes: [{ name: 'Ball', primitives }],
    materials: [
      { name: 'Red', pbrMetallicRoughness: { baseColorTexture: { index: 0 } } },
      { name: 'Blue', pbrMetallicRoughness: { baseColorTexture: { index: 1 } } },
    ],
    textures: [{ source: 0, sampler: 0 }, { source: 1, sampler: 0 }],
    samplers: [{ magFilter: 9729, minFilter: 9987 }],
    images,
    accessors,
    bufferViews: views,
    buffers: [{ byteLength: length }],
  };
  const bin = new Uint8Array(length);
  let o = 0;
  for (const c of chunks) {
    bin.set(c, o);
    o += c.byteLength;
  }
  return writeGlb(json, bin);
}

function writeGlb(json, bin) {
  let text = new TextEncoder().encode(JSON.stringify(json));
  const jsonLength = Math.ceil(text.length / 4) * 4;
  const binLength = Math.ceil(bin.length / 4) * 4;
  const out = new Uint8Array(12 + 8 + jsonLength + 8 + binLength);
  const dv = new DataView(out.buffer);
  dv.setUint32(0, 0x46546c67, true);
  dv.setUint32(4, 2, true);
  dv.setUint32(8, out.length, true);
  dv.setUint32(12, jsonLength, true);
  dv.setUint32(16, 0x4e4f534a, true);
  out.fill(0x20, 20, 20 + jsonLength);
  out.set(text, 20);
  dv.setUint32(20 + jsonLength, binLength, true);
  dv.setUint32(24 + jsonLength, 0x004e4942, true);
  out.set(bin, 28 + jsonLength);
  return out;
}

/** Parses a GLB: its JSON and binary chunk. */
export function readGlb(bytes) {
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (dv.getUint32(0, true) !== 0x46546c67) throw new Error('not a GLB');
  const jsonLength = dv.getUint32(12, true);
  const json = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonLength)));
  const binLength = dv.getUint32(20 + jsonLength, true);
  const bin = bytes.subarray(28 + jsonLength, 28 + jsonLength + binLength);
  return { json, bin };
}

/** The raw bytes of accessor `a` (tightly packed f32/u32 data, as written by isovol and the builder). */
export function accessorBytes({ json, bin }, a) {
  const acc = json.accessors[a];
  const v = json.bufferViews[acc.bufferView];
  const size = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4 }[acc.type] * 4;
  const stride = v.byteStride ?? size;
  const out = new Uint8Array(acc.count * size);
  for (let i = 0; i < acc.count; i++) {
    const o = (v.byteOffset ?? 0) + (acc.byteOffset ?? 0) + i * stride;
    out.set(bin.subarray(o, o + size), i * size);
  }
  return out;
}

/** Accessor `a` as numbers. */
export function accessorValues(glb, a) {
  const b = accessorBytes(glb, a);
  const type = glb.json.accessors[a].componentType;
  return type === 5125 ? new Uint32Array(b.buffer) : new Float32Array(b.buffer);
}

/** Column-major 4×4 matrix of a node's TRS (or matrix). */
function localMatrix(node) {
  if (node.matrix) return node.matrix;
  const [x, y, z, w] = node.rotation ?? [0, 0, 0, 1];
  const [sx, sy, sz] = node.scale ?? [1, 1, 1];
  const [tx, ty, tz] = node.translation ?? [0, 0, 0];
  return [
    (1 - 2 * (y * y + z * z)) * sx, 2 * (x * y + z * w) * sx, 2 * (x * z - y * w) * sx, 0,
    2 * (x * y - z * w) * sy, (1 - 2 * (x * x + z * z)) * sy, 2 * (y * z + x * w) * sy, 0,
    2 * (x * z + y * w) * sz, 2 * (y * z - x * w) * sz, (1 - 2 * (x * x + y * y)) * sz, 0,
    tx, ty, tz, 1,
  ];
}

function multiply(a, b) {
  const out = new Array(16).fill(0);
  for (let c = 0; c < 4; c++) for (let r = 0; r < 4; r++) for (let k = 0; k < 4; k++) out[4 * c + r] += a[4 * k + r] * b[4 * c + k];
  return out;
}

/** The enclosed volume of every drawn mesh in world space, from the file's triangles. */
export function sceneVolume(glb) {
  const { json } = glb;
  let volume = 0;
  const visit = (n, parent) => {
    const node = json.nodes[n];
    const world = multiply(parent, localMatrix(node));
    for (const c of node.children ?? []) visit(c, world);
    if (node.mesh === undefined) return;
    const det =
      world[0] * (world[5] * world[10] - world[9] * world[6]) -
      world[4] * (world[1] * world[10] - world[9] * world[2]) +
      world[8] * (world[1] * world[6] - world[5] * world[2]);
    for (const p of json.meshes[node.mesh].primitives) {
      const pos = accessorValues(glb, p.attributes.POSITION);
      const idx = accessorValues(glb, p.indices);
      const w = (v) => [0, 1, 2].map((r) => world[r] * pos[3 * v] + world[4 + r] * pos[3 * v + 1] + world[8 + r] * pos[3 * v + 2] + world[12 + r]);
      for (let t = 0; t < idx.length; t += 3) {
        const [a, b, c] = [w(idx[t]), w(idx[t + 1]), w(idx[t + 2])];
        const v = (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])) / 6;
        volume += det < 0 ? -v : v;
      }
    }
  };
  const identity = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
  for (const n of json.scenes[json.scene ?? 0].nodes) visit(n, identity);
  return volume;
}
