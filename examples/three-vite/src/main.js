// isovol + three.js example: a glTF mesh bound to a volume-preserving lattice deformer.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { init, threads, threadsReason } from 'isovol';
import { createDeformer } from 'isovol/three';

// `window.example` is the page's handle for the end-to-end tests (and the console):
// `ready` resolves once the first frame with the model has been drawn.
let resolveReady, rejectReady;
const example = {
  THREE,
  state: 'loading',
  error: undefined,
  ready: new Promise((res, rej) => { resolveReady = res; rejectReady = rej; }),
};
example.ready.catch(() => {}); // a failure is reported in #volume and example.error
window.example = example;

const readout = document.getElementById('volume');

// --- renderer, camera, lights, orbit ---------------------------------------------------------
const container = document.getElementById('app');
const renderer = new THREE.WebGLRenderer({ antialias: true });
renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
renderer.setSize(window.innerWidth, window.innerHeight);
container.appendChild(renderer.domElement);

const scene = new THREE.Scene();
scene.background = new THREE.Color(0x20232a);
const camera = new THREE.PerspectiveCamera(45, window.innerWidth / window.innerHeight, 0.01, 1000);
camera.position.set(0, 0, 5);

scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 1.2));
const sun = new THREE.DirectionalLight(0xffffff, 2.0);
sun.position.set(3, 5, 4);
scene.add(sun);

const orbit = new OrbitControls(camera, renderer.domElement);
orbit.enableDamping = false; // render on demand: every change is one frame

let frames = 0;
function render() {
  renderer.render(scene, camera);
  frames += 1;
}
orbit.addEventListener('change', render);
window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
  render();
});

Object.assign(example, { scene, camera, renderer, orbit, render, frames: () => frames });

// --- the isovol build: threaded where the page is cross-origin isolated ----------------------
await init({ threads: 'auto' });

// --- model + deformer --------------------------------------------------------------------------
let mesh;
let target;
/** Things created per model (the lattice controls) that go when another model is loaded. */
let perModel = [];

function showVolume() {
  const d = target.deformer;
  const v = d.volume;
  readout.textContent = [
    `backend    ${d.backend}`,
    `threads    ${d.threads} (${threads()})`,
    `rest       ${v.reference.toPrecision(10)}`,
    `corrected  ${v.corrected.toPrecision(10)}`,
    `plain FFD  ${v.plainFfd.toPrecision(10)}`,
    `rel. error ${v.relativeError.toExponential(2)}`,
  ].join('\n');
  Object.assign(readout.dataset, {
    backend: d.backend,
    threads: String(d.threads),
    rest: String(v.reference),
    corrected: String(v.corrected),
    relativeError: String(v.relativeError),
  });
  readout.title = threadsReason();
}

/** Runs one deformer frame, writes it into the geometry, updates the read-out and draws. */
async function update() {
  await target.update();
  showVolume();
  render();
}

function frameCamera(object) {
  const box = new THREE.Box3().setFromObject(object);
  const sphere = box.getBoundingSphere(new THREE.Sphere());
  const r = sphere.radius || 1;
  const dist = r / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2)) * 1.15;
  orbit.target.copy(sphere.center);
  camera.position.copy(sphere.center).add(new THREE.Vector3(0.35, 0.25, 1).normalize().multiplyScalar(dist));
  camera.near = dist / 100;
  camera.far = dist * 100;
  camera.updateProjectionMatrix();
  orbit.update();
}

async function loadModel(source) {
  const loader = new GLTFLoader();
  const gltf = typeof source === 'string'
    ? await loader.loadAsync(source)
    : await loader.parseAsync(source, '');
  let found;
  gltf.scene.traverse((o) => { if (found === undefined && o.isMesh) found = o; });
  if (found === undefined) throw new Error('the glTF file has no mesh');

  // Drop the previous model, its deformer and its controls.
  for (const dispose of perModel) dispose();
  perModel = [];
  if (mesh !== undefined) {
    scene.remove(mesh);
    mesh.geometry.dispose();
  }
  target?.dispose();

  mesh = found;
  mesh.removeFromParent();
  mesh.updateMatrixWorld(true);
  if (!mesh.material?.map) {
    mesh.material = new THREE.MeshStandardMaterial({ color: 0xd9b38c, roughness: 0.6, metalness: 0.0 });
  }
  if (mesh.geometry.getAttribute('normal') === undefined) mesh.geometry.computeVertexNormals();
  scene.add(mesh);

  target = await createDeformer(mesh.geometry, { dims: 5 });

  // --- lattice controls (LatticeHelper + LatticeControls) go here ---
  // Create them for `target` (with `mesh`, `camera`, `renderer.domElement`), draw on their
  // changes, let `orbit` pause while a node is dragged, and push a disposer into `perModel`.
  // Per the API in main's js/README (not in this branch's package yet), roughly:
  //   const controls = new LatticeControls(target, camera, renderer.domElement);
  //   mesh.add(controls.helper);                       // the cage lives in the mesh's coordinates
  //   controls.addEventListener('change', () => { showVolume(); render(); });
  //   controls.addEventListener('dragging-changed', (e) => { orbit.enabled = !e.value; });
  //   perModel.push(() => { controls.helper.removeFromParent(); controls.dispose(); });
  // and expose it to the e2e: Object.assign(example, { controls });
  // --- end of lattice controls ---

  Object.assign(example, { mesh, target });
  frameCamera(mesh);
  await update(); // the first frame: the rest volume (d.volume is null before it)
  example.restVolume = target.deformer.volume.reference;
}

Object.assign(example, { loadModel, update, showVolume, threads, threadsReason });

document.getElementById('file').addEventListener('change', async (ev) => {
  const file = ev.target.files?.[0];
  if (file === undefined) return;
  readout.textContent = `loading ${file.name}…`;
  try {
    await loadModel(await file.arrayBuffer());
  } catch (e) {
    readout.textContent = `could not load ${file.name}: ${e?.message ?? e}`;
    console.error(e);
  }
});

try {
  await loadModel(`${import.meta.env.BASE_URL}bunny.glb`);
  // The first frame is drawn (render() ran in update()); wait for the browser to present it.
  await new Promise((res) => requestAnimationFrame(() => requestAnimationFrame(res)));
  example.state = 'ready';
  resolveReady(true);
} catch (e) {
  example.state = 'error';
  example.error = `${e}\n${e?.stack ?? ''}`;
  readout.textContent = `error: ${e?.message ?? e}`;
  rejectReady(e);
  throw e;
}
