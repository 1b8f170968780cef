// The drawn copy of an uploaded file: three.js's own loaders read it (GLTFLoader, OBJLoader with
// MTLLoader when a .mtl was dropped with it, PLYLoader), so materials, textures, UVs and vertex
// colours draw as in any three.js app; files dropped beside it (.bin, .mtl, images) are what
// its relative URIs find. `isovol/three`'s IsovolScene then binds it to the deformer, which read
// the same bytes. Formats without materials (OFF, STL, the generated samples) draw the
// deformer's own mesh.

import { type BufferGeometry, DoubleSide, LoadingManager, Mesh, MeshStandardMaterial, type Object3D } from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { MTLLoader } from 'three/addons/loaders/MTLLoader.js';
import { OBJLoader } from 'three/addons/loaders/OBJLoader.js';
import { PLYLoader } from 'three/addons/loaders/PLYLoader.js';
import { PLAIN } from './viewer.js';

/** Files dropped beside the mesh, by name (what a .gltf, .obj or .mtl refers to). */
export type Companions = Map<string, Uint8Array>;

/** Whether three's loaders draw this file (else the deformer's own mesh is drawn). */
export function drawnByLoaders(name: string): boolean {
  return /\.(glb|gltf|obj|ply)$/i.test(name);
}

/** Reads `bytes` (named `name`) with three's loader for its format. */
export async function loadAsset(bytes: Uint8Array, name: string, companions: Companions = new Map()): Promise<Object3D> {
  const urls: string[] = [];
  const manager = new LoadingManager();
  // A relative URI of the file is looked up among the dropped files; anything else is not fetched.
  manager.setURLModifier((url) => {
    if (/^(blob|data):/.test(url)) return url;
    const file = companions.get(decodeURIComponent(url.split(/[?#]/)[0]!.split('/').pop() ?? ''));
    if (file === undefined) return 'data:,';
    const u = URL.createObjectURL(new Blob([file as BlobPart]));
    urls.push(u);
    return u;
  });
  try {
    const ext = name.toLowerCase().split('.').pop();
    const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer;
    if (ext === 'glb' || ext === 'gltf') return (await new GLTFLoader(manager).parseAsync(buffer, '')).scene;
    const text = (): string => new TextDecoder().decode(bytes);
    if (ext === 'obj') {
      const loader = new OBJLoader(manager);
      const mtl = [...companions.entries()].find(([n]) => /\.mtl$/i.test(n));
      if (mtl !== undefined) {
        const materials = new MTLLoader(manager).parse(new TextDecoder().decode(mtl[1]), '');
        materials.preload();
        loader.setMaterials(materials);
      }
      const root = loader.parse(text());
      // OBJLoader's default material is flat white: draw untextured groups as the plain mesh.
      if (mtl === undefined) root.traverse((o) => void ((o as Mesh).isMesh === true && ((o as Mesh).material = PLAIN)));
      return root;
    }
    if (ext === 'ply') {
      const geometry: BufferGeometry = new PLYLoader(manager).parse(buffer);
      const colors = geometry.getAttribute('color') !== undefined;
      const material = colors ? new MeshStandardMaterial({ vertexColors: true, roughness: 0.6, side: DoubleSide }) : PLAIN;
      return new Mesh(geometry, material);
    }
    throw new Error(`three.js has no loader here for ${name}`);
  } finally {
    // Textures decode asynchronously from these URLs; free them once that had time to happen.
    setTimeout(() => urls.forEach((u) => URL.revokeObjectURL(u)), 30_000);
  }
}
