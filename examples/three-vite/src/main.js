// isovol + three.js example: a glTF mesh bound to a volume-preserving lattice deformer.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { init, threads, threadsReason } from 'isovol';
import { createDeformer, LatticeControls } from 'isovol/three';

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
/** The lattice gizmo of the current model, and its undo/redo stacks of `edit-end` events. */
let controls;
const history = { undo: [], redo: [] };
const modeButton = document.getElementById('mode');
const axisButtons = [...document.querySelectorAll('button[data-axis]')];
const undoButton = document.getElementById('undo');
const redoButton = document.getElementById('redo');
const selectionOut = document.getElementById('selection');

function syncButtons() {
  undoButton.disabled = history.undo.length === 0;
  redoButton.disabled = history.redo.length === 0;
  for (const b of axisButtons) b.classList.toggle('on', controls?.axis === b.dataset.axis);
}

/** Undo (or redo): the lattice goes back to before (or forward to after) the edit. */
async function step(from, to, points) {
  const e = from.pop();
  if (e === undefined || controls === undefined) return;
  to.push(e);
  target.lattice.setPoints(points(e));
  syncButtons();
  await controls.update();
}
const undo = () => step(history.undo, history.redo, (e) => e.before);
const redo = () => step(history.redo, history.undo, (e) => e.after);
undoButton.addEventListener('click', undo);
redoButton.addEventListener('click', redo);
modeButton.addEventListener('click', () => {
  const mode = modeButton.dataset.mode === 'nodes' ? 'surface' : 'nodes';
  modeButton.dataset.mode = mode;
  modeButton.textContent = mode === 'nodes' ? 'Mode: lattice nodes' : 'Mode: drag the surface';
  if (controls !== undefined) controls.mode = mode;
});
for (const b of axisButtons) {
  b.addEventListener('click', () => {
    if (controls === undefined) return;
    controls.axis = controls.axis === b.dataset.axis ? null : b.dataset.axis;
    syncButtons();
  });
}
window.addEventListener('keydown', (e) => {
  if (e.target instanceof HTMLInputElement) return;
  if ((e.ctrlKey || e.metaKey) && e.key.toLowerCase() === 'z') {
    e.preventDefault();
    void (e.shiftKey ? redo() : undo());
  } else if (['x', 'y', 'z'].includes(e.key.toLowerCase())) {
    // The controls toggle their axis on these keys; show it.
    queueMicrotask(syncButtons);
  }
});

function showVolume() {
  const d = target.deformer;
  const v = d.volume;
  if (v === null) return; // before the first update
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

/** Runs one deformer frame (through the controls: one update in flight), writes it into the geometry, updates the read-out and draws. */
async function update() {
  if (controls !== undefined) await controls.update();
  else await target.update();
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

  target = await createDeformer(mesh.geometry, { dims: 5, knots: 'clamped' });

  // --- the lattice gizmo: LatticeControls (gestures) + its LatticeHelper (the cage) ---------
  // The helper is a child of the mesh: the lattice lives in the geometry's coordinates.
  // Folded vertices (Jacobian <= 0) are tinted through the geometry's color attribute.
  mesh.material.vertexColors = true;
  mesh.material.needsUpdate = true;
  controls = new LatticeControls(target, camera, renderer.domElement, { helperOptions: { showFolds: true } });
  mesh.add(controls.getHelper());
  controls.mode = modeButton.dataset.mode;
  controls.addEventListener('change', () => {
    showVolume();
    render();
  });
  // While a node, the surface or a selection box is dragged, the camera stays put.
  controls.addEventListener('dragging-changed', (e) => {
    orbit.enabled = !e.value;
  });
  controls.addEventListener('select', (e) => {
    selectionOut.textContent = `${e.selection.length} selected`;
  });
  // Undo/redo: each finished edit carries the lattice before and after it.
  history.undo = [];
  history.redo = [];
  controls.addEventListener('edit-end', (e) => {
    if (e.kind === 'pin') return;
    history.undo.push(e);
    history.redo = [];
    syncButtons();
  });
  controls.addEventListener('error', (e) => {
    readout.textContent = `update failed: ${e.error?.message ?? e.error}`;
  });
  syncButtons();
  perModel.push(() => {
    controls.dispose();
    controls = undefined;
  });
  // --- end of the lattice gizmo --------------------------------------------------------------

  Object.assign(example, { mesh, target, controls, history });
  frameCamera(mesh);
  await update(); // the first frame: the rest volume (d.volume is null before it)
  example.restVolume = target.deformer.volume.reference;
  example.restPositions = mesh.geometry.getAttribute('position').array.slice();
}

Object.assign(example, { loadModel, update, showVolume, threads, threadsReason, undo, redo });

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
