// three's GLTFLoader in Node, for the tests that read a file back with it.
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

// Node has no image decoder: the loader's texture loads fail (and say so); the geometry is what matters here.
const quiet = console.error;
globalThis.self ??= globalThis;

/** The glTF/GLB `bytes` as GLTFLoader parses them (texture errors silenced). */
export async function loadGltf(bytes) {
  console.error = () => {};
  try {
    const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
    return await new GLTFLoader().parseAsync(buffer, '');
  } finally {
    console.error = quiet;
  }
}
