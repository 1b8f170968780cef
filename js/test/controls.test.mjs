// The lattice gizmo of `isovol/three` (LatticeHelper + LatticeControls) in Node, on a fake DOM
// element that counts its listeners: gestures are dispatched as plain pointer-like events.
// The browser e2e of examples/three-vite drives the same classes with real pointers.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import * as THREE from 'three';
import { createDeformer, LatticeControls, LatticeHelper } from 'isovol/three';
import { icosphere, throwsCode, volumeOf } from './helpers.mjs';

const W = 800;
const H = 600;

/** An EventTarget that looks enough like an element (and its document) and counts listeners. */
function fakeElement() {
  const counts = { added: 0, removed: 0 };
  const count = (t) => {
    const add = t.addEventListener.bind(t);
    const remove = t.removeEventListener.bind(t);
    t.addEventListener = (...a) => {
      counts.added++;
      add(...a);
    };
    t.removeEventListener = (...a) => {
      counts.removed++;
      remove(...a);
    };
    return t;
  };
  const body = { children: [], appendChild(c) { this.children.push(c); c.parent = this; } };
  const doc = count(Object.assign(new EventTarget(), {
    body,
    createElement: () => ({ style: {}, remove() { body.children.splice(body.children.indexOf(this), 1); } }),
  }));
  const el = count(Object.assign(new EventTarget(), {
    nodeType: 1,
    style: { touchAction: '' },
    ownerDocument: doc,
    captured: new Set(),
    getBoundingClientRect: () => ({ left: 10, top: 20, width: W, height: H, right: 10 + W, bottom: 20 + H }),
    setPointerCapture(id) { this.captured.add(id); },
    releasePointerCapture(id) { this.captured.delete(id); },
  }));
  return { el, doc, counts };
}

function pointer(el, type, x, y, o = {}) {
  const e = new Event(type);
  Object.assign(e, { clientX: x, clientY: y, button: 0, buttons: type === 'pointerup' ? 0 : 1, pointerId: 1, shiftKey: false, ctrlKey: false, metaKey: false, ...o });
  el.dispatchEvent(e);
}

/** Drags from `a` to `b` (client pixels) in `steps` moves. */
function drag(el, a, b, o = {}, steps = 4) {
  pointer(el, 'pointerdown', a.x, a.y, o);
  for (let s = 1; s <= steps; s++) pointer(el, 'pointermove', a.x + ((b.x - a.x) * s) / steps, a.y + ((b.y - a.y) * s) / steps, o);
  pointer(el, 'pointerup', b.x, b.y, { ...o, buttons: 0 });
}

async function scene({ dims = 4 } = {}) {
  const { positions, indices } = icosphere(3);
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(Float32Array.from(positions), 3));
  g.setIndex(new THREE.BufferAttribute(indices, 1));
  const mesh = new THREE.Mesh(g);
  mesh.position.set(0.5, 0, 0); // a world transform, so that local and world differ
  mesh.scale.setScalar(1.5);
  const camera = new THREE.PerspectiveCamera(45, W / H, 0.05, 100);
  camera.position.set(3, 2.5, 6);
  camera.lookAt(0.5, 0, 0);
  const target = await createDeformer(g, { dims, backend: 'cpu' });
  const { el, doc, counts } = fakeElement();
  const controls = new LatticeControls(target, camera, el);
  mesh.add(controls.helper);
  mesh.updateMatrixWorld(true);
  const rest = geometryVolume(g);
  return { g, mesh, camera, target, el, doc, counts, controls, rest };
}

/** The volume of the geometry as three holds it (position attribute + index), measured here. */
function geometryVolume(g) {
  return volumeOf(g.getAttribute('position').array, g.index.array);
}

/** The node nearest the screen centre whose handle no other node's handle is within 24 px of. */
function isolatedNode(controls) {
  const n = controls.target.lattice.nodeCount;
  const pos = Array.from({ length: n }, (_, i) => controls.nodeClientPosition(i));
  let best = -1;
  let score = Infinity;
  for (let i = 0; i < n; i++) {
    const p = pos[i];
    if (p === null) continue;
    if (pos.some((q, j) => j !== i && q !== null && Math.hypot(q.x - p.x, q.y - p.y) < 24)) continue;
    const s = Math.hypot(p.x - 10 - W / 2, p.y - 20 - H / 2);
    if (s < score) [best, score] = [i, s];
  }
  assert.ok(best >= 0, 'an isolated node');
  return best;
}

const node = (pts, n) => [pts[3 * n], pts[3 * n + 1], pts[3 * n + 2]];

test('a node drag moves the node in the view plane, reports edit-end, and the volume measured from the geometry stays', async () => {
  const s = await scene();
  const events = [];
  for (const type of ['dragging-changed', 'select', 'edit-end', 'change']) s.controls.addEventListener(type, (e) => events.push(e));
  const n = isolatedNode(s.controls);
  const a = s.controls.nodeClientPosition(n);
  assert.equal(s.controls.pickNode(a.x, a.y), n);
  const before = s.target.lattice.points();
  drag(s.el, a, { x: a.x + 60, y: a.y - 40 });
  await s.controls.update();
  assert.deepEqual([...s.controls.selection], [n]);
  const after = s.target.lattice.points();
  // The node moved in the plane facing the camera, everything else stayed.
  const m = s.mesh.matrixWorld;
  const d = new THREE.Vector3(...node(after, n)).applyMatrix4(m).sub(new THREE.Vector3(...node(before, n)).applyMatrix4(m));
  const view = s.camera.getWorldDirection(new THREE.Vector3());
  assert.ok(d.length() > 0.1, `moved ${d.length()}`);
  assert.ok(Math.abs(d.dot(view)) < 1e-9 * d.length() + 1e-12, `in the view plane (${d.dot(view)})`);
  for (let i = 0; i < before.length / 3; i++) if (i !== n) assert.deepEqual(node(after, i), node(before, i));
  // It ends under the pointer.
  const b = s.controls.nodeClientPosition(n);
  assert.ok(Math.hypot(b.x - a.x - 60, b.y - a.y + 40) < 1e-6, `under the pointer (${b.x - a.x}, ${b.y - a.y})`);
  const kinds = events.map((e) => e.type + (e.type === 'dragging-changed' ? `:${e.value}` : ''));
  assert.equal(kinds.filter((k) => k === 'select').length, 1);
  assert.ok(kinds.indexOf('dragging-changed:true') < kinds.indexOf('dragging-changed:false'));
  const end = events.filter((e) => e.type === 'edit-end');
  assert.equal(end.length, 1);
  assert.equal(end[0].kind, 'nodes');
  assert.deepEqual([...end[0].before], [...before]);
  assert.deepEqual([...end[0].after], [...after]);
  // The geometry was rewritten, and keeps its volume (measured from the attribute, f32).
  const moved = s.g.getAttribute('position').array;
  assert.ok(moved.some((v, i) => v !== icosphere(3).positions[i]), 'geometry changed');
  const rel = Math.abs(geometryVolume(s.g) - s.rest) / s.rest;
  assert.ok(rel < 1e-5, `volume error ${rel}`);
  // The helper follows the lattice.
  const hp = s.controls.helper.edges.geometry.getAttribute('position');
  assert.ok(Math.abs(hp.getX(n) - after[3 * n]) < 1e-6);
  // Undo through edit-end's lattice.
  s.target.lattice.setPoints(end[0].before);
  await s.controls.update();
  const restored = Float32Array.from(icosphere(3).positions);
  const p = s.g.getAttribute('position').array;
  assert.ok(p.every((v, i) => Math.abs(v - restored[i]) < 1e-6), 'undo gives the rest shape back');
  s.controls.dispose();
});

test('an axis lock (key X) keeps a node drag on the lattice x axis; Escape cancels a drag', async () => {
  const s = await scene();
  const n = isolatedNode(s.controls);
  const a = s.controls.nodeClientPosition(n);
  const before = s.target.lattice.points();
  s.doc.dispatchEvent(Object.assign(new Event('keydown'), { key: 'x' }));
  assert.equal(s.controls.axis, 'x');
  drag(s.el, a, { x: a.x + 50, y: a.y + 10 });
  const after = s.target.lattice.points();
  assert.ok(Math.abs(after[3 * n] - before[3 * n]) > 0.05, 'moved along x');
  assert.equal(after[3 * n + 1], before[3 * n + 1]);
  assert.equal(after[3 * n + 2], before[3 * n + 2]);
  s.doc.dispatchEvent(Object.assign(new Event('keydown'), { key: 'X' }));
  assert.equal(s.controls.axis, null);
  // Escape mid-drag puts the lattice back.
  const mid = s.target.lattice.points();
  pointer(s.el, 'pointerdown', a.x + 50, a.y + 10);
  pointer(s.el, 'pointermove', a.x + 90, a.y + 60);
  assert.ok(s.controls.dragging);
  assert.notDeepEqual([...s.target.lattice.points()], [...mid]);
  s.doc.dispatchEvent(Object.assign(new Event('keydown'), { key: 'Escape' }));
  assert.equal(s.controls.dragging, false);
  assert.deepEqual([...s.target.lattice.points()], [...mid]);
  pointer(s.el, 'pointerup', a.x + 90, a.y + 60);
  await s.controls.update();
  s.controls.dispose();
});

test('Ctrl-drag selects the nodes inside the box (projected here), Shift adds, Shift-click toggles, a click clears', async () => {
  const s = await scene();
  const selects = [];
  s.controls.addEventListener('select', (e) => selects.push([...e.selection]));
  const box = { l: 10 + 150, t: 20 + 100, r: 10 + 520, b: 20 + 380 };
  // Start on empty space: move the start until no node is under it.
  assert.equal(s.controls.pickNode(box.l, box.t), -1);
  drag(s.el, { x: box.l, y: box.t }, { x: box.r, y: box.b }, { ctrlKey: true });
  const expected = [];
  const pts = s.target.lattice.points();
  for (let n = 0; n < pts.length / 3; n++) {
    const p = new THREE.Vector3(...node(pts, n)).applyMatrix4(s.mesh.matrixWorld).project(s.camera);
    const x = 10 + ((p.x + 1) / 2) * W;
    const y = 20 + ((1 - p.y) / 2) * H;
    if (x >= box.l && x <= box.r && y >= box.t && y <= box.b && p.z < 1) expected.push(n);
  }
  assert.ok(expected.length >= 4, `${expected.length} nodes in the box`);
  assert.deepEqual([...s.controls.selection], expected);
  assert.equal(s.doc.body.children.length, 0, 'the box element is removed');
  // Shift-click a node outside the box adds it; again removes it.
  const outside = Array.from({ length: pts.length / 3 }, (_, i) => i).find((i) => !expected.includes(i) && s.controls.pickNode(s.controls.nodeClientPosition(i).x, s.controls.nodeClientPosition(i).y) === i);
  const o = s.controls.nodeClientPosition(outside);
  pointer(s.el, 'pointerdown', o.x, o.y, { shiftKey: true });
  pointer(s.el, 'pointerup', o.x, o.y, { shiftKey: true });
  assert.deepEqual([...s.controls.selection], [...expected, outside].sort((a, b) => a - b));
  pointer(s.el, 'pointerdown', o.x, o.y, { shiftKey: true });
  pointer(s.el, 'pointerup', o.x, o.y, { shiftKey: true });
  assert.deepEqual([...s.controls.selection], expected);
  // A click on empty space clears it; a camera drag there does not.
  drag(s.el, { x: 12, y: 22 }, { x: 80, y: 60 });
  assert.deepEqual([...s.controls.selection], expected);
  pointer(s.el, 'pointerdown', 12, 22);
  pointer(s.el, 'pointerup', 12, 22);
  assert.deepEqual([...s.controls.selection], []);
  assert.equal(selects.length, 4);
  // The helper draws the selection in its colour.
  s.controls.select([3]);
  const [c3, c4] = [3, 4].map((i) => s.controls.helper.nodes.getColorAt(i, new THREE.Color()).toArray());
  assert.notDeepEqual(c3, c4);
  s.controls.dispose();
});

test('a surface drag puts the grabbed surface point under the pointer, keeps the volume, and bakes the corrected lattice', async () => {
  const s = await scene({ dims: 5 });
  s.controls.mode = 'surface';
  const ends = [];
  s.controls.addEventListener('edit-end', (e) => ends.push(e));
  const c = { x: 10 + W / 2 + 20, y: 20 + H / 2 + 10 };
  const hit = s.controls.pickSurface(c.x, c.y);
  assert.ok(hit !== null, 'the sphere is under the pointer');
  pointer(s.el, 'pointerdown', c.x, c.y);
  pointer(s.el, 'pointermove', c.x + 25, c.y - 15);
  pointer(s.el, 'pointermove', c.x + 50, c.y - 30);
  await s.controls.update();
  // The output surface passes through the drag target: the grabbed rest point, deformed, is
  // within the local triangle size of the point on the drag plane under the pointer.
  const ray = new THREE.Raycaster();
  const r = s.el.getBoundingClientRect();
  ray.setFromCamera(new THREE.Vector2(((c.x + 50 - r.left) / W) * 2 - 1, -((c.y - 30 - r.top) / H) * 2 + 1), s.camera);
  const hitWorld = new THREE.Vector3(...hit.point).applyMatrix4(s.mesh.matrixWorld);
  const plane = new THREE.Plane().setFromNormalAndCoplanarPoint(s.camera.getWorldDirection(new THREE.Vector3()), hitWorld);
  const want = ray.ray.intersectPlane(plane, new THREE.Vector3()).applyMatrix4(s.mesh.matrixWorld.clone().invert());
  const p = s.g.getAttribute('position').array;
  let nearest = Infinity;
  for (let v = 0; v < p.length / 3; v++) nearest = Math.min(nearest, Math.hypot(p[3 * v] - want.x, p[3 * v + 1] - want.y, p[3 * v + 2] - want.z));
  assert.ok(nearest < 0.08, `the surface reaches the pointer (nearest vertex ${nearest})`);
  assert.ok(want.distanceTo(new THREE.Vector3(...hit.point)) > 0.1, 'and it moved');
  pointer(s.el, 'pointerup', c.x + 50, c.y - 30);
  await s.controls.update();
  while (ends.length === 0) await new Promise((f) => setTimeout(f, 5));
  assert.equal(ends[0].kind, 'surface');
  // The user lattice is now the corrected one; with the drag dropped, the shape stays.
  assert.deepEqual([...ends[0].after], [...s.target.lattice.points()]);
  const p2 = s.g.getAttribute('position').array;
  assert.ok(p2.every((v, i) => Math.abs(v - p[i]) < 1e-5), 'baking keeps the shape');
  const rel = Math.abs(geometryVolume(s.g) - s.rest) / s.rest;
  assert.ok(rel < 1e-5, `volume error ${rel}`);
  // Shift-click pins a point.
  pointer(s.el, 'pointerdown', c.x - 60, c.y + 40, { shiftKey: true });
  pointer(s.el, 'pointerup', c.x - 60, c.y + 40, { shiftKey: true });
  assert.equal(s.controls.pins.length, 1);
  assert.equal(ends.at(-1).kind, 'pin');
  await s.controls.update();
  s.controls.dispose();
});

test('updates are throttled: one in flight at a time, and the last lattice is the one shown', async () => {
  const s = await scene();
  let inFlight = 0;
  let most = 0;
  let calls = 0;
  const update = s.target.update.bind(s.target);
  s.target.update = async (...a) => {
    calls++;
    most = Math.max(most, ++inFlight);
    try {
      await update(...a);
    } finally {
      inFlight--;
    }
  };
  const pts = s.target.lattice.points();
  const asks = [];
  for (let k = 1; k <= 20; k++) {
    const q = pts.slice();
    q[0] += 0.01 * k;
    s.target.lattice.setPoints(q);
    asks.push(s.controls.update());
  }
  await Promise.all(asks);
  assert.equal(most, 1);
  assert.ok(calls <= 3, `${calls} updates for 20 requests`);
  const q = pts.slice();
  q[0] += 0.2;
  assert.deepEqual([...s.target.lattice.points()], [...q]);
  // What is shown is the last lattice's deformation (an independent deformer of the same rest mesh).
  const { positions, indices } = icosphere(3);
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(Float32Array.from(positions), 3));
  g.setIndex(new THREE.BufferAttribute(indices, 1));
  const check = await createDeformer(g, { dims: 4, backend: 'cpu' });
  check.lattice.setPoints(q);
  await check.update();
  assert.deepEqual([...s.g.getAttribute('position').array], [...g.getAttribute('position').array]);
  check.dispose();
  s.controls.dispose();
});

test('bad input: camera, element, disposed deformer and disposed controls are typed errors; dispose removes every listener', async () => {
  const s = await scene();
  assert.ok(s.counts.added >= 5);
  assert.equal(s.counts.removed, 0);
  s.controls.dispose();
  assert.equal(s.counts.removed, s.counts.added, `removed ${s.counts.removed} of ${s.counts.added} listeners`);
  s.controls.dispose(); // idempotent
  throwsCode(() => s.controls.update(), 'disposed');
  throwsCode(() => s.controls.select([0]), 'disposed');
  const { el } = fakeElement();
  throwsCode(() => new LatticeControls(s.target, new THREE.Camera(), el), 'invalid_argument', /`camera`.*PerspectiveCamera/);
  throwsCode(() => new LatticeControls(s.target, {}, el), 'invalid_argument', /`camera`/);
  throwsCode(() => new LatticeControls(s.target, s.camera, {}), 'invalid_argument', /`domElement`/);
  throwsCode(() => new LatticeControls(s.target, s.camera, null), 'invalid_argument', /`domElement`/);
  throwsCode(() => new LatticeControls({}, s.camera, el), 'invalid_argument', /`target`/);
  throwsCode(() => new LatticeControls(s.target, s.camera, el, { pickRadius: -1 }), 'invalid_argument', /`options.pickRadius`/);
  throwsCode(() => new LatticeHelper(s.target, { nodeSize: 0 }), 'invalid_argument', /`nodeSize`/);
  throwsCode(() => new LatticeHelper(s.target, { edgeOpacity: 2 }), 'invalid_argument', /`options.edgeOpacity`/);
  const live = new LatticeControls(s.target, new THREE.OrthographicCamera(-2, 2, 2, -2, 0.1, 50), el);
  s.target.dispose();
  throwsCode(() => live.update(), 'disposed');
  throwsCode(() => live.pickNode(0, 0), 'disposed');
  throwsCode(() => new LatticeControls(s.target, s.camera, el), 'disposed');
  throwsCode(() => new LatticeHelper(s.target), 'disposed');
  // Events on a disposed deformer are ignored, not thrown.
  pointer(el, 'pointerdown', 100, 100);
  pointer(el, 'pointermove', 120, 100);
  pointer(el, 'pointerup', 120, 100);
  live.dispose();
});

test('the helper draws one point per node and one segment per neighbouring pair, and tints folded vertices', async () => {
  const s = await scene({ dims: 4 });
  const h = s.controls.helper;
  assert.equal(h.nodes.count, 64);
  assert.equal(h.edges.geometry.index.count / 2, 3 * 4 * 4 * 3);
  const folds = new LatticeHelper(s.target, { showFolds: true });
  // Swap the two inner x slabs of nodes: the plain FFD turns inside out between them.
  s.target.deformer.preserve = 'none';
  const pts = s.target.lattice.points();
  for (let j = 0; j < 4; j++) {
    for (let k = 0; k < 4; k++) {
      const a = 3 * s.target.lattice.index(1, j, k);
      const b = 3 * s.target.lattice.index(2, j, k);
      [pts[a], pts[b]] = [pts[b], pts[a]];
    }
  }
  s.target.lattice.setPoints(pts);
  await s.controls.update();
  folds.update();
  const jac = s.target.deformer.jacobian();
  const color = s.g.getAttribute('color');
  assert.ok(color !== undefined, 'a color attribute');
  let folded = 0;
  for (let v = 0; v < color.count; v++) {
    const w = s.target.vertexMap[v];
    const red = color.getX(v) > 0.9 && color.getY(v) < 0.2;
    if (jac[w] <= 0) folded++;
    assert.equal(red, jac[w] <= 0, `vertex ${v}: jacobian ${jac[w]}`);
  }
  assert.ok(folded > 0, 'the lattice folds somewhere');
  folds.dispose();
  assert.equal(s.g.getAttribute('color'), undefined, 'dispose removes the tint it added');
  s.controls.dispose();
});

test('node discs face the camera and are nodeSize CSS pixels wide at every depth, perspective and orthographic', async () => {
  const s = await scene({ dims: 4 });
  const h = s.controls.helper;
  for (const camera of [s.camera, new THREE.OrthographicCamera(-3, 3, 2.25, -2.25, 0.1, 50)]) {
    if (camera.isOrthographicCamera) {
      camera.position.set(-2, 3, 5);
      camera.lookAt(0.5, 0, 0);
      camera.zoom = 0.5;
      camera.updateProjectionMatrix();
      s.controls.camera = camera;
    }
    s.mesh.updateMatrixWorld(true);
    h.layout(H);
    const m = new THREE.Matrix4();
    const widths = [];
    for (let n = 0; n < 64; n++) {
      const at = s.controls.nodeClientPosition(n);
      // Nodes on screen only (behind the camera there is nothing to size; far off screen, f32
      // positions are magnified).
      if (at === null || at.x - 10 < 0 || at.x - 10 > W || at.y - 20 < 0 || at.y - 20 > H) continue;
      h.nodes.getMatrixAt(n, m);
      m.premultiply(h.matrixWorld);
      // The disc's centre and the ends of its radii along its local x and y, on screen.
      const px = (v) => {
        const p = v.applyMatrix4(m).project(camera);
        return [((p.x + 1) / 2) * W, ((1 - p.y) / 2) * H];
      };
      const c = px(new THREE.Vector3(0, 0, 0));
      for (const d of [[0.5, 0, 0], [0, 0.5, 0]]) {
        const e = px(new THREE.Vector3(...d));
        widths.push(2 * Math.hypot(e[0] - c[0], e[1] - c[1]));
      }
      // It faces the camera: its normal is the view direction.
      const normal = new THREE.Vector3(0, 0, 1).transformDirection(m);
      const view = camera.getWorldDirection(new THREE.Vector3());
      assert.ok(Math.abs(normal.dot(view) + 1) < 1e-9, `node ${n} faces the camera (${normal.dot(view)})`);
      // Drawn where the controls pick it.
      assert.ok(Math.hypot(at.x - 10 - c[0], at.y - 20 - c[1]) < 1e-3, `node ${n} drawn where it is picked`);
    }
    assert.ok(widths.length >= 16, `${camera.type}: ${widths.length / 2} nodes on screen`);
    const lo = Math.min(...widths), hi = Math.max(...widths);
    // Perspective makes a disc's far edge a little smaller than its near one: within 2 %.
    assert.ok(lo > h.nodeSize * 0.98 && hi < h.nodeSize * 1.02, `${camera.type}: widths ${lo}..${hi} px for nodeSize ${h.nodeSize}`);
  }
  s.controls.dispose();
});

test("three's Controls conventions: object is the camera, getHelper(), disconnect() and connect(), touch-action restored", async () => {
  const s = await scene();
  assert.ok(s.controls instanceof THREE.Controls, 'extends THREE.Controls');
  assert.equal(s.controls.object, s.camera);
  assert.equal(s.controls.domElement, s.el);
  assert.equal(s.controls.getHelper(), s.controls.helper);
  assert.equal(s.el.style.touchAction, 'none', 'touch drags reach the gizmo');
  const added = s.counts.added;
  s.controls.disconnect();
  assert.equal(s.counts.removed, added, 'disconnect removes every listener');
  assert.equal(s.el.style.touchAction, '', 'and restores touch-action');
  // A disconnected gizmo hears nothing.
  const before = s.target.lattice.points();
  const n = isolatedNode(s.controls);
  const p = s.controls.nodeClientPosition(n);
  drag(s.el, p, { x: p.x + 40, y: p.y });
  assert.deepEqual(s.target.lattice.points(), before);
  // Connected to another element, it listens there.
  const other = fakeElement();
  s.controls.connect(other.el);
  assert.equal(s.controls.domElement, other.el);
  assert.equal(other.counts.added, added);
  assert.equal(s.counts.added, added, 'nothing added to the old element');
  s.controls.dispose();
  assert.equal(other.counts.removed, other.counts.added);
  assert.equal(other.el.style.touchAction, '');
  s.target.dispose();
});

test("dragging the selection's y arrow moves it along the lattice y axis only; the arrows follow the selection", async () => {
  const s = await scene();
  assert.equal(s.controls.axisHandleClientPosition('y'), null, 'no arrows without a selection');
  const n = isolatedNode(s.controls);
  s.controls.select([n]);
  const c = s.controls.nodeClientPosition(n);
  const tip = s.controls.axisHandleClientPosition('y');
  assert.ok(tip !== null, 'a selection shows the arrows');
  // The arrow is ~90 CSS px long on screen, measured here from the node's projection.
  const length = Math.hypot(tip.x - c.x, tip.y - c.y);
  assert.ok(length > 20 && length <= 91, `y arrow ${length} px on screen`);
  const grab = { x: c.x + 0.8 * (tip.x - c.x), y: c.y + 0.8 * (tip.y - c.y) };
  assert.equal(s.controls.pickAxis(grab.x, grab.y), 'y');
  const before = s.target.lattice.points();
  const kinds = [];
  s.controls.addEventListener('dragging-changed', (e) => kinds.push([e.value, s.controls.dragKind]));
  drag(s.el, grab, { x: grab.x + 35, y: grab.y - 45 });
  await s.controls.idle();
  const after = s.target.lattice.points();
  assert.ok(Math.abs(after[3 * n + 1] - before[3 * n + 1]) > 0.01, 'y moved');
  assert.equal(after[3 * n], before[3 * n]);
  assert.equal(after[3 * n + 2], before[3 * n + 2]);
  assert.deepEqual(kinds, [[true, 'nodes'], [false, null]]);
  assert.equal(s.controls.axis, null, 'an arrow drag does not lock the axis for later drags');
  // The arrows start at the moved node now.
  const moved = s.controls.nodeClientPosition(n);
  const tip2 = s.controls.axisHandleClientPosition('x');
  assert.ok(Math.hypot(tip2.x - moved.x, tip2.y - moved.y) > 20);
  s.controls.helper.showAxes = false;
  assert.equal(s.controls.pickAxis(grab.x, grab.y), null, 'showAxes off: no arrows to grab');
  s.controls.dispose();
});

test('Shift-drag from empty space is left to the camera; Shift-click there keeps the selection; Escape clears the selection and the axis lock', async () => {
  const s = await scene();
  s.controls.select([0, 5]);
  assert.equal(s.controls.pickNode(12, 22), -1);
  const drags = [];
  s.controls.addEventListener('dragging-changed', (e) => drags.push(e.value));
  pointer(s.el, 'pointerdown', 12, 22, { shiftKey: true });
  assert.equal(s.controls.dragging, false, 'no gizmo drag: OrbitControls pans');
  pointer(s.el, 'pointermove', 200, 200, { shiftKey: true });
  pointer(s.el, 'pointerup', 200, 200, { shiftKey: true, buttons: 0 });
  pointer(s.el, 'pointerdown', 12, 22, { shiftKey: true });
  pointer(s.el, 'pointerup', 12, 22, { shiftKey: true, buttons: 0 });
  assert.deepEqual(drags, []);
  assert.deepEqual([...s.controls.selection], [0, 5]);
  s.doc.dispatchEvent(Object.assign(new Event('keydown'), { key: 'z' }));
  assert.equal(s.controls.axis, 'z');
  s.doc.dispatchEvent(Object.assign(new Event('keydown'), { key: 'Escape' }));
  assert.deepEqual([...s.controls.selection], []);
  assert.equal(s.controls.axis, null);
  // A hidden helper picks nothing.
  const n = isolatedNode(s.controls);
  const p = s.controls.nodeClientPosition(n);
  s.controls.helper.visible = false;
  assert.equal(s.controls.pickNode(p.x, p.y), -1);
  pointer(s.el, 'pointerdown', p.x, p.y);
  pointer(s.el, 'pointerup', p.x, p.y, { buttons: 0 });
  assert.deepEqual([...s.controls.selection], []);
  s.controls.dispose();
});

test('any LatticeTarget: an object of its own (deformer, lattice, restPositions, update) is driven one update at a time; setPins replaces the pins', async () => {
  const { positions, indices } = icosphere(2);
  const { Deformer } = await import('isovol');
  const deformer = await Deformer.create({ positions: Float64Array.from(positions), indices }, { dims: 4, backend: 'cpu' });
  let inFlight = 0;
  let most = 0;
  const target = {
    deformer,
    lattice: deformer.lattice,
    restPositions: Float64Array.from(positions),
    async update() {
      most = Math.max(most, ++inFlight);
      try {
        await deformer.update();
      } finally {
        inFlight--;
      }
    },
  };
  const camera = new THREE.PerspectiveCamera(45, W / H, 0.05, 100);
  camera.position.set(2, 1.5, 4);
  camera.lookAt(0, 0, 0);
  const { el } = fakeElement();
  const controls = new LatticeControls(target, camera, el);
  throwsCode(() => new LatticeHelper(target, { showFolds: true }), 'invalid_argument', /options\.showFolds/);
  throwsCode(() => new LatticeControls({ deformer }, camera, el), 'invalid_argument', /target/);
  const pts = deformer.lattice.points();
  for (let k = 1; k <= 10; k++) {
    const q = pts.slice();
    q[1] += 0.01 * k;
    deformer.lattice.setPoints(q);
    void controls.update();
  }
  assert.equal(controls.updating, true);
  await controls.idle();
  assert.equal(controls.updating, false);
  assert.equal(most, 1);
  // Pins: two rest points held, measured on the output surface (barycentric at a vertex = the vertex).
  const v0 = [positions[0], positions[1], positions[2]];
  const v1 = [positions[30], positions[31], positions[32]];
  await controls.setPins([v0, v1]);
  assert.deepEqual(controls.pins, [v0, v1]);
  // A pin holds its point where the frame showed it when pinned.
  const held = deformer.positions();
  const q = deformer.lattice.points();
  for (let i = 0; i < q.length; i += 3) q[i] *= 1.2;
  deformer.lattice.setPoints(q);
  await controls.update();
  const out = deformer.positions();
  for (const v of [0, 10]) {
    const d = Math.hypot(out[3 * v] - held[3 * v], out[3 * v + 1] - held[3 * v + 1], out[3 * v + 2] - held[3 * v + 2]);
    assert.ok(d < 1e-6, `pinned vertex ${v} moved ${d}`);
  }
  const free = Math.hypot(out[3] - held[3], out[4] - held[4], out[5] - held[5]);
  assert.ok(free > 1e-3, `an unpinned vertex moves (${free})`);
  throwsCode(() => controls.setPins([[0, 0]]), 'invalid_argument', /points\[0\]/);
  await controls.setPins([]);
  assert.deepEqual(controls.pins, []);
  controls.dispose();
  deformer.dispose();
});
