// End-to-end tests of the example app (`vite build` output, served cross-origin isolated) in
// Debian's Chromium (headless, WebGPU on SwiftShader) and Firefox ESR (under Xvfb, WebGL2 on
// llvmpipe, WebGPU off: the package's CPU path), both through selenium-webdriver. One table of
// cases runs in each browser: adding a case is one entry in CASES.
//   npm test                              (builds nothing: run scripts/e2e.sh for the whole chain)
//   E2E_BROWSERS=firefox npm test         (one browser)
//   E2E_SERVERS=static npm test           (static, preview, dev: default all)
//   E2E_URL=http://127.0.0.1:5173/ npm test  (against a running `npm run dev` / `npm run preview`)
import assert from 'node:assert/strict';
import { fileURLToPath } from 'node:url';
import { after, afterEach, before, describe, test } from 'node:test';
import { By } from 'selenium-webdriver';
import { BROWSERS, Button, INSTALL_ERROR_COLLECTOR, Key, click, drag, pageErrors, screenshot, selectedBrowsers } from './browsers.mjs';
import { startServer } from './serve.mjs';
import { LATTICE_GESTURES } from 'isovol/three';

// The servers (env E2E_SERVERS, default all four): `static` serves dist/ with a plain Node
// server (what any static host with the two headers does), `plain` the same without the
// headers (not cross-origin isolated: the single-threaded build), `preview` is `vite preview`
// on dist/, `dev` the Vite dev server on the sources. E2E_URL: a server of your own instead.
const BUNNY_GLB = fileURLToPath(new URL('../public/bunny.glb', import.meta.url));

const SERVERS = process.env.E2E_URL
  ? ['url']
  : (process.env.E2E_SERVERS ?? 'static,plain,preview,dev').split(',').map((s) => s.trim()).filter(Boolean);

/** Polls the page until `window.example` has left 'loading'; returns its state. */
async function waitReady(driver, timeoutMs = 120_000) {
  const state = await driver.wait(
    async () => {
      const s = await driver.executeScript('return window.example?.state ?? null');
      return s === 'ready' || s === 'error' ? s : false;
    },
    timeoutMs,
    'the example page did not finish loading',
    250,
  );
  if (state === 'error') assert.fail(`the page failed: ${await driver.executeScript('return window.example.error')}`);
  return state;
}

// In-page helpers, as source prepended to the scripts below.
const IN_PAGE = `
  const signedVolume = (g) => {
    const p = g.getAttribute('position').array;
    const idx = g.index ? g.index.array : null;
    const n = idx ? idx.length : p.length / 3;
    let v = 0;
    for (let t = 0; t < n; t += 3) {
      const a = 3 * (idx ? idx[t] : t), b = 3 * (idx ? idx[t + 1] : t + 1), c = 3 * (idx ? idx[t + 2] : t + 2);
      const ax = p[a], ay = p[a + 1], az = p[a + 2], bx = p[b], by = p[b + 1], bz = p[b + 2];
      const cx = p[c], cy = p[c + 1], cz = p[c + 2];
      v += ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx);
    }
    return v / 6;
  };
  /** Fraction of pixels of a 96x96 offscreen render that differ from the background. */
  const coverage = () => {
    const { THREE, renderer, scene, camera } = window.example;
    const s = 96, rt = new THREE.WebGLRenderTarget(s, s);
    renderer.setRenderTarget(rt);
    renderer.render(scene, camera);
    const px = new Uint8Array(s * s * 4);
    renderer.readRenderTargetPixels(rt, 0, 0, s, s, px);
    renderer.setRenderTarget(null);
    rt.dispose();
    let bg = 0;
    for (let i = 0; i < s * s; i++) {
      const d = Math.abs(px[4 * i] - px[0]) + Math.abs(px[4 * i + 1] - px[1]) + Math.abs(px[4 * i + 2] - px[2]);
      if (d <= 6) bg += 1;
    }
    return 1 - bg / (s * s);
  };
  /** The inner node nearest the view centre that is picked at its own centre, 12 px from other handles (client px), or null. */
  const isolatedNode = (controls) => {
    const n = controls.target.lattice.nodeCount, r = controls.domElement.getBoundingClientRect();
    const pos = [...Array(n).keys()].map((i) => controls.nodeClientPosition(i));
    let best = null, score = Infinity;
    for (let i = 0; i < n; i++) {
      const p = pos[i];
      const [a, b, c] = controls.target.lattice.ijk(i), [nu, nv, nw] = controls.target.lattice.dims;
      // An inner node (outer ones barely move the mesh), drawn on the canvas, picked at its own centre.
      if (a === 0 || b === 0 || c === 0 || a === nu - 1 || b === nv - 1 || c === nw - 1) continue;
      if (!p || !onCanvas(p.x, p.y) || !onCanvas(p.x + 70, p.y - 45) || controls.pickNode(p.x, p.y) !== i) continue;
      if (pos.some((q, j) => j !== i && q && Math.hypot(q.x - p.x, q.y - p.y) < 12)) continue;
      const s = Math.hypot(p.x - r.left - r.width / 2, p.y - r.top - r.height / 2);
      if (s < score) { score = s; best = p; }
    }
    return best;
  };
  const maxDisplacement = (g, before) => {
    const p = g.getAttribute('position').array;
    let m = 0;
    for (let i = 0; i < p.length; i += 3) m = Math.max(m, Math.hypot(p[i] - before[i], p[i + 1] - before[i + 1], p[i + 2] - before[i + 2]));
    return m;
  };
  const diagonal = (g) => { g.computeBoundingBox(); return g.boundingBox.max.distanceTo(g.boundingBox.min); };
  const meanEdge = (g) => {
    const p = g.getAttribute('position').array, idx = g.index.array;
    let s = 0;
    for (let t = 0; t < idx.length; t += 3) {
      const a = 3 * idx[t], b = 3 * idx[t + 1];
      s += Math.hypot(p[a] - p[b], p[a + 1] - p[b + 1], p[a + 2] - p[b + 2]);
    }
    return s / (idx.length / 3);
  };
  /** Whether the viewport point (CSS px) is on the canvas, not on the panel over it. */
  const onCanvas = (x, y) => document.elementFromPoint(x, y) === window.example.renderer.domElement;
  /** Whether the viewport point (CSS px) hits the mesh. */
  const hitsMesh = (x, y) => {
    const { THREE, camera, mesh, renderer } = window.example;
    const r = renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((x - r.left) / r.width) * 2 - 1, -((y - r.top) / r.height) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.setFromCamera(ndc, camera);
    return ray.intersectObject(mesh, false).length > 0;
  };
`;
// The body runs in an async arrow function (it may await; `arguments` are the script's).
const inPage = (driver, body, ...args) =>
  driver.executeScript(`${IN_PAGE}\nreturn (async () => {\n${body}\n})();`, ...args);

/** Runs \`body\` once the controls have applied every pending edit (one update in flight, then idle). */
const settled = (driver, body, ...args) =>
  inPage(driver, `await new Promise((r) => setTimeout(r, 50)); await window.example.controls.update(); await new Promise((r) => setTimeout(r, 50)); await window.example.controls.update();\n${body}`, ...args);

const POSE = 'const { camera, orbit } = window.example; return { cam: camera.position.toArray(), target: orbit.target.toArray() };';

/** Asserts that the camera moved from pose `a` to `b` by a pan (camera and target together). */
function assertPanned(a, b, what) {
  const dist = Math.hypot(...a.cam.map((c, i) => c - a.target[i]));
  const panned = Math.hypot(...b.target.map((c, i) => c - a.target[i]));
  const camMoved = Math.hypot(...b.cam.map((c, i) => c - a.cam[i]));
  assert.ok(panned > 0.02 * dist, `${what} moved the orbit target by ${panned} (distance ${dist})`);
  assert.ok(Math.abs(camMoved - panned) < 1e-6 * dist, `${what}: a pan moves camera and target together`);
}

/**
 * The cases, run in order in each browser on one page load. `ctx`: { driver, browser, expect,
 * server } (`expect.backend`: what the browser should run on; `server`: see SERVERS).
 */
const CASES = [
  {
    name: 'the page loads without errors and shows the rest volume, backend and threads',
    async run({ driver, browser, expect, server }) {
      const info = await inPage(driver, `
        const d = window.example.target.deformer, el = document.getElementById('volume');
        return { text: el.textContent, data: { ...el.dataset }, backend: d.backend, threads: window.example.threads(),
          deformerThreads: d.threads, threadsReason: window.example.threadsReason(),
          isolated: window.crossOriginIsolated, cores: navigator.hardwareConcurrency,
          webgl2: window.example.renderer.capabilities.isWebGL2 !== false, coverage: coverage() };`);
      console.log(`# ${browser} (${server}): ${JSON.stringify({ ...info, text: undefined })}`);
      assert.match(info.text, /rest\s+\d/);
      assert.ok(Number(info.data.rest) > 0, `rest volume in #volume: ${info.data.rest}`);
      assert.ok(Math.abs(Number(info.data.relativeError)) < 1e-6, `relative error ${info.data.relativeError}`);
      assert.equal(info.backend, expect.backend);
      assert.equal(info.data.backend, expect.backend);
      if (server === 'plain') {
        assert.equal(info.isolated, false, 'served without COOP/COEP');
        assert.equal(info.threads, 1, 'the single-threaded build');
        assert.equal(info.deformerThreads, 1);
      } else {
        assert.equal(info.isolated, true, 'the page is cross-origin isolated');
        if (info.cores >= 2) {
          assert.ok(info.threads > 1, `threaded build expected on ${info.cores} cores: ${info.threadsReason}`);
          assert.equal(info.deformerThreads, info.threads);
        }
      }
      assert.ok(info.coverage > 0.05, `the bunny covers ${(info.coverage * 100).toFixed(1)}% of an offscreen render`);
      if (server === 'static') await screenshot(driver, `${browser}-loaded`);
    },
  },
  {
    name: 'a mouse drag across the empty background orbits the camera',
    gestures: ['drag-empty'],
    async run({ driver }) {
      const { w, h } = await driver.executeScript('return { w: innerWidth, h: innerHeight }');
      const from = { x: w * 0.92, y: h * 0.88 }, to = { x: w * 0.62, y: h * 0.80 };
      const before = await inPage(driver, `
        const { camera, orbit } = window.example;
        return { cam: camera.position.toArray(), target: orbit.target.toArray(), hit: hitsMesh(arguments[0], arguments[1]) };`,
        from.x, from.y);
      assert.equal(before.hit, false, 'the drag starts on the background');
      await drag(driver, from, to, { steps: 12 });
      const afterDrag = await driver.executeScript(
        'const { camera, orbit } = window.example; return { cam: camera.position.toArray(), target: orbit.target.toArray() };');
      const moved = Math.hypot(...afterDrag.cam.map((c, i) => c - before.cam[i]));
      const dist = Math.hypot(...before.cam.map((c, i) => c - before.target[i]));
      assert.ok(moved > 0.05 * dist, `camera moved ${moved} (distance to target ${dist})`);
      const shift = Math.hypot(...afterDrag.target.map((c, i) => c - before.target[i]));
      assert.ok(shift < 1e-9 * dist, `orbiting keeps the target (it moved ${shift})`);
    },
  },
  {
    name: 'a click on the background leaves the camera, a right-button drag pans it',
    async run({ driver }) {
      const { w, h } = await driver.executeScript('return { w: innerWidth, h: innerHeight }');
      const from = { x: w * 0.90, y: h * 0.30 }, to = { x: w * 0.75, y: h * 0.40 };
      assert.equal(await inPage(driver, 'return hitsMesh(arguments[0], arguments[1]);', from.x, from.y), false);
      const p0 = await driver.executeScript(POSE);
      await click(driver, from);
      const p1 = await driver.executeScript(POSE);
      assert.deepEqual(p1, p0, 'a click does not move the camera');
      await drag(driver, from, to, { steps: 8, button: Button.RIGHT });
      assertPanned(p1, await driver.executeScript(POSE), 'right-drag');
    },
  },
  {
    name: 'mouse-dragging a lattice node deforms the mesh and keeps the volume measured from the geometry',
    gestures: ['click-node', 'drag-node'],
    async run({ driver, browser, server }) {
      const a = await inPage(driver, `
        const { controls, mesh } = window.example;
        window.__e2eRest = signedVolume(mesh.geometry);
        window.__e2eBefore = mesh.geometry.getAttribute('position').array.slice();
        return isolatedNode(controls);`);
      assert.ok(a !== null, 'a node drawn apart from the others');
      const to = { x: a.x + 70, y: a.y - 45 };
      const edits = await driver.executeScript('return window.example.history.undo.length');
      await drag(driver, a, to, { steps: 10 });
      const r = await settled(driver, `
        const { controls, mesh, history, orbit } = window.example;
        const n = controls.selection[0];
        return { selection: [...controls.selection], at: controls.nodeClientPosition(n), rest: window.__e2eRest,
          volume: signedVolume(mesh.geometry), maxDisp: maxDisplacement(mesh.geometry, window.__e2eBefore),
          diag: diagonal(mesh.geometry), edits: history.undo.length, last: history.undo.at(-1)?.kind, orbit: orbit.enabled };`);
      const rel = Math.abs(r.volume - r.rest) / Math.abs(r.rest);
      console.log(`# ${browser} (${server}): node ${r.selection[0]} dragged (${a.x.toFixed(0)}, ${a.y.toFixed(0)}) -> ` +
        `(${to.x.toFixed(0)}, ${to.y.toFixed(0)}); max vertex displacement ${r.maxDisp.toPrecision(3)} (diag ${r.diag.toPrecision(3)}); ` +
        `volume from the geometry ${r.rest} -> ${r.volume} (rel ${rel.toExponential(2)})`);
      assert.equal(r.selection.length, 1, 'the pressed node is selected');
      assert.ok(Math.hypot(r.at.x - to.x, r.at.y - to.y) < 2, `the node ends under the pointer (${JSON.stringify(r.at)})`);
      assert.ok(r.maxDisp > 1e-3 * r.diag, `the mesh changed (max displacement ${r.maxDisp})`);
      assert.ok(rel <= 1e-5, `volume relative change ${rel}`);
      assert.equal(r.edits, edits + 1, 'one edit-end, one undo step');
      assert.equal(r.last, 'nodes');
      assert.equal(r.orbit, true, 'orbit enabled again after the drag');
      if (server === 'static') await screenshot(driver, `${browser}-node-drag`);
    },
  },
  {
    name: 'a Ctrl-drag box-selects the nodes inside it; with key Y a drag moves them all along y only',
    gestures: ['ctrl-drag-empty', 'axis-key'],
    async run({ driver, browser, server }) {
      const box = await inPage(driver, `
        const { controls } = window.example;
        // A box around the centre of the drawn cage, starting off every node.
        const pts = [...Array(controls.target.lattice.nodeCount).keys()].map((n) => controls.nodeClientPosition(n)).filter((p) => p);
        const xs = pts.map((p) => p.x).sort((a, b) => a - b), ys = pts.map((p) => p.y).sort((a, b) => a - b);
        const q = (v, f) => v[Math.floor(f * (v.length - 1))];
        const b = { l: q(xs, 0.3), r: q(xs, 0.8), t: q(ys, 0.3), bottom: q(ys, 0.75) };
        // Start on the canvas (not the panel over it), off every node.
        for (let k = 0; k < 30 && (controls.pickNode(b.l, b.t) >= 0 || !onCanvas(b.l, b.t)); k++) { b.l += 3; b.t += 3; }
        // Whole pixels, as the pointer events will have them.
        for (const k of Object.keys(b)) b[k] = Math.round(b[k]);
        return b;`);
      const p0 = await driver.executeScript(POSE);
      await drag(driver, { x: box.l, y: box.t }, { x: box.r, y: box.bottom }, { steps: 8, key: Key.CONTROL });
      const sel = await inPage(driver, `
        const { controls } = window.example;
        const b = arguments[0], inside = [];
        for (let n = 0; n < controls.target.lattice.nodeCount; n++) {
          const p = controls.nodeClientPosition(n);
          if (p && p.x >= b.l && p.x <= b.r && p.y >= b.t && p.y <= b.bottom) inside.push(n);
        }
        return { selected: [...controls.selection], inside, boxes: document.querySelectorAll('.isovol-selection-box').length };`, box);
      assert.deepEqual(await driver.executeScript(POSE), p0, 'the box select did not move the camera');
      assert.ok(sel.inside.length >= 2, `${sel.inside.length} nodes inside the box`);
      assert.deepEqual(sel.selected, sel.inside, 'the selection is the nodes drawn inside the box');
      assert.equal(sel.boxes, 0, 'the box element is gone');
      // Key Y locks drags to the lattice's y axis; drag one of the selected nodes.
      await driver.actions().sendKeys('y').perform();
      const start = await inPage(driver, `
        const { controls } = window.example;
        window.__e2ePoints = controls.target.lattice.points();
        window.__e2eRest = signedVolume(window.example.mesh.geometry);
        const n = [...controls.selection].find((i) => { const p = controls.nodeClientPosition(i); return p && controls.pickNode(p.x, p.y) === i; });
        return { n, at: controls.nodeClientPosition(n), axis: controls.axis, button: document.querySelector('button[data-axis="y"]').classList.contains('on') };`);
      assert.equal(start.axis, 'y');
      assert.equal(start.button, true, 'the Y button shows the lock');
      await drag(driver, start.at, { x: start.at.x + 40, y: start.at.y - 60 }, { steps: 10 });
      const r = await settled(driver, `
        const { controls, mesh } = window.example;
        const a = window.__e2ePoints, b = controls.target.lattice.points(), sel = new Set(controls.selection);
        let dy = null, off = 0, spread = 0, others = 0;
        for (let n = 0; n < a.length / 3; n++) {
          const d = [b[3 * n] - a[3 * n], b[3 * n + 1] - a[3 * n + 1], b[3 * n + 2] - a[3 * n + 2]];
          if (sel.has(n)) { dy ??= d[1]; off = Math.max(off, Math.abs(d[0]), Math.abs(d[2])); spread = Math.max(spread, Math.abs(d[1] - dy)); }
          else others = Math.max(others, Math.abs(d[0]), Math.abs(d[1]), Math.abs(d[2]));
        }
        const v = signedVolume(mesh.geometry);
        return { dy, off, spread, others, rel: Math.abs(v - window.__e2eRest) / Math.abs(window.__e2eRest), count: sel.size };`);
      await driver.actions().sendKeys('y').perform(); // unlock again
      console.log(`# ${browser} (${server}): box selected ${r.count} nodes; y-locked drag moved them by dy = ${r.dy.toPrecision(3)} ` +
        `(x, z changed by ${r.off}); volume rel change ${r.rel.toExponential(2)}`);
      assert.ok(Math.abs(r.dy) > 1e-3, `the selection moved along y (${r.dy})`);
      assert.equal(r.off, 0, 'x and z of the selected nodes stayed exactly');
      assert.ok(r.spread <= 1e-12 * Math.abs(r.dy), `all moved by the same dy (spread ${r.spread}, rounding only)`);
      assert.equal(r.others, 0, 'unselected nodes stayed');
      assert.ok(r.rel <= 1e-5, `volume relative change ${r.rel}`);
      if (server === 'static') await screenshot(driver, `${browser}-box-axis`);
    },
  },
  {
    name: 'the rest of the gesture table: Shift-click toggles a node, its arrow moves it along one axis, Shift-drag on empty space pans and selects nothing, a click there clears, Escape cancels a drag or clears, Shift-click on the mesh pins',
    gestures: ['shift-click-node', 'drag-arrow', 'shift-drag-empty', 'click-empty', 'escape', 'shift-click-surface'],
    // The gestures are the page's, whatever serves it: one server is enough.
    servers: ['static'],
    async run({ driver }) {
      const state = `const { controls } = window.example; return { selection: [...controls.selection], points: [...controls.target.lattice.points()], axis: controls.axis, pins: controls.pins.length };`;
      const a = await inPage(driver, `const p = isolatedNode(window.example.controls); return p && { ...p, n: window.example.controls.pickNode(p.x, p.y) };`);
      assert.ok(a !== null, 'a node drawn apart from the others');
      await click(driver, a);
      await click(driver, a, { key: Key.SHIFT });
      assert.deepEqual((await driver.executeScript(state)).selection, [], 'Shift-click removes a selected node');
      await click(driver, a, { key: Key.SHIFT });
      assert.deepEqual((await driver.executeScript(state)).selection, [a.n], 'Shift-click adds it again');
      // Its y arrow: grab the shaft at 80 % and pull up and sideways.
      const tip = await driver.executeScript(`return window.example.controls.axisHandleClientPosition('y');`);
      assert.ok(tip !== null, 'a selection shows its arrows');
      const grab = { x: a.x + 0.8 * (tip.x - a.x), y: a.y + 0.8 * (tip.y - a.y) };
      const before = await driver.executeScript(state);
      await drag(driver, grab, { x: grab.x + 35, y: grab.y - 45 }, { steps: 8 });
      const after = await settled(driver, state);
      const k = 3 * a.n;
      assert.ok(Math.abs(after.points[k + 1] - before.points[k + 1]) > 1e-3, 'the arrow moved the node along y');
      assert.deepEqual([after.points[k], after.points[k + 2]], [before.points[k], before.points[k + 2]], 'x and z stayed exactly');
      assert.equal(after.axis, null, 'an arrow drag locks nothing for later drags');
      // Shift-drag from empty space pans (OrbitControls) and box-selects nothing.
      const { w, h } = await driver.executeScript('return { w: innerWidth, h: innerHeight }');
      const from = { x: w * 0.90, y: h * 0.30 };
      assert.equal(await inPage(driver, 'return hitsMesh(arguments[0], arguments[1]) || window.example.controls.pickNode(arguments[0], arguments[1]) >= 0;', from.x, from.y), false);
      const p0 = await driver.executeScript(POSE);
      await drag(driver, from, { x: from.x - 120, y: from.y + 60 }, { steps: 8, key: Key.SHIFT });
      assertPanned(p0, await driver.executeScript(POSE), 'Shift-drag');
      assert.deepEqual((await driver.executeScript(state)).selection, [a.n], 'a Shift-drag on empty space selects nothing');
      await click(driver, from);
      assert.deepEqual((await driver.executeScript(state)).selection, [], 'a click on empty space clears the selection');
      // Escape mid-drag puts the lattice back; Escape otherwise clears the selection and the lock.
      const at = await driver.executeScript(`return window.example.controls.nodeClientPosition(arguments[0]);`, a.n);
      const rest = await settled(driver, state);
      await driver.actions().move({ x: Math.round(at.x), y: Math.round(at.y), origin: 'viewport' }).press().move({ x: Math.round(at.x + 40), y: Math.round(at.y - 30), origin: 'viewport', duration: 50 }).perform();
      assert.notDeepEqual((await driver.executeScript(state)).points, rest.points, 'the drag moved the node');
      await driver.actions().sendKeys(Key.ESCAPE).perform();
      await driver.actions().release().perform();
      assert.deepEqual((await settled(driver, state)).points, rest.points, 'Escape cancelled the drag');
      await driver.actions().sendKeys('z').perform();
      assert.equal((await driver.executeScript(state)).axis, 'z');
      await driver.actions().sendKeys(Key.ESCAPE).perform();
      const cleared = await driver.executeScript(state);
      assert.equal(cleared.axis, null, 'Escape clears the axis lock');
      assert.deepEqual(cleared.selection, [], 'and the selection');
      // Surface mode: Shift-click on the mesh pins a point.
      await driver.findElement(By.css('button#mode')).click();
      const on = await inPage(driver, `
        const { controls } = window.example;
        const r = controls.domElement.getBoundingClientRect();
        for (let k = 0; k < 40; k++) {
          const x = r.left + r.width / 2 + 6 * k * Math.cos(k), y = r.top + r.height / 2 + 6 * k * Math.sin(k);
          if (controls.pickSurface(x, y) !== null && onCanvas(x, y)) return { x, y };
        }
        return null;`);
      assert.ok(on !== null, 'the mesh is under the view centre');
      await click(driver, on, { key: Key.SHIFT });
      assert.equal((await settled(driver, state)).pins, 1, 'Shift-click on the mesh pins it');
      await driver.executeScript('return window.example.controls.clearPins();');
      await driver.findElement(By.css('button#mode')).click();
    },
  },
  {
    name: 'in surface mode a drag on the mesh pulls the grabbed point along and keeps the volume',
    gestures: ['drag-surface'],
    async run({ driver, browser, server }) {
      await driver.findElement(By.css('button#mode')).click();
      const start = await inPage(driver, `
        const { controls, mesh } = window.example;
        const r = controls.domElement.getBoundingClientRect();
        // The mesh point nearest the view's centre that a ray hits.
        let at = null;
        for (let k = 0; k < 40 && at === null; k++) {
          const x = r.left + r.width / 2 + 6 * k * Math.cos(k), y = r.top + r.height / 2 + 6 * k * Math.sin(k);
          if (controls.pickSurface(x, y) !== null) at = { x, y };
        }
        window.__e2eRest = signedVolume(mesh.geometry);
        window.__e2eBefore = mesh.geometry.getAttribute('position').array.slice();
        return { mode: controls.mode, at, hit: at && controls.pickSurface(at.x, at.y) };`);
      assert.equal(start.mode, 'surface');
      assert.ok(start.at !== null, 'the mesh is under the view centre');
      const to = { x: start.at.x + 70, y: start.at.y - 50 };
      const p0 = await driver.executeScript(POSE);
      await drag(driver, start.at, to, { steps: 10 });
      const r = await settled(driver, `
        const { controls, mesh, THREE, camera } = window.example;
        // Where the grabbed point should be: under the pointer, on the plane facing the camera
        // through the hit; measured against the nearest vertex of the output geometry.
        const hit = new THREE.Vector3(...arguments[0].point).applyMatrix4(mesh.matrixWorld);
        const rect = controls.domElement.getBoundingClientRect();
        const ray = new THREE.Raycaster();
        ray.setFromCamera(new THREE.Vector2(((arguments[1].x - rect.left) / rect.width) * 2 - 1, -((arguments[1].y - rect.top) / rect.height) * 2 + 1), camera);
        const plane = new THREE.Plane().setFromNormalAndCoplanarPoint(camera.getWorldDirection(new THREE.Vector3()), hit);
        const want = ray.ray.intersectPlane(plane, new THREE.Vector3()).applyMatrix4(mesh.matrixWorld.clone().invert());
        const p = mesh.geometry.getAttribute('position').array;
        let nearest = Infinity;
        for (let i = 0; i < p.length; i += 3) nearest = Math.min(nearest, Math.hypot(p[i] - want.x, p[i + 1] - want.y, p[i + 2] - want.z));
        const moved = want.distanceTo(new THREE.Vector3(...arguments[0].point));
        return { nearest, moved, edge: meanEdge(mesh.geometry), rel: Math.abs(signedVolume(mesh.geometry) - window.__e2eRest) / Math.abs(window.__e2eRest),
          maxDisp: maxDisplacement(mesh.geometry, window.__e2eBefore), last: window.example.history.undo.at(-1)?.kind };`,
        start.hit, to);
      console.log(`# ${browser} (${server}): surface drag of ${r.moved.toPrecision(3)}: the output passes ${r.nearest.toPrecision(3)} ` +
        `from the target (mean edge ${r.edge.toPrecision(3)}); volume rel change ${r.rel.toExponential(2)}`);
      assert.deepEqual(await driver.executeScript(POSE), p0, 'the camera stayed');
      assert.ok(r.moved > 5 * r.edge, `the target is away from the grab point (${r.moved})`);
      assert.ok(r.nearest < 2 * r.edge, `the surface reaches the pointer (nearest vertex ${r.nearest}, mean edge ${r.edge})`);
      assert.ok(r.rel <= 1e-5, `volume relative change ${r.rel}`);
      assert.equal(r.last, 'surface', 'the drag is an undo step');
      if (server === 'static') await screenshot(driver, `${browser}-surface-drag`);
      await driver.findElement(By.css('button#mode')).click();
    },
  },
  {
    name: 'undo through edit-end restores the mesh before each edit, redo reapplies it',
    async run({ driver }) {
      const r = await inPage(driver, `
        const { history, mesh, undo, redo, controls } = window.example;
        const snap = () => mesh.geometry.getAttribute('position').array.slice();
        const diff = (a, b) => a.reduce((m, v, i) => Math.max(m, Math.abs(v - b[i])), 0);
        const steps = history.undo.length;
        const now = snap();
        const before = history.undo.at(-1).before;
        await undo();
        const undone = snap();
        const lattice = controls.target.lattice.points();
        await redo();
        const redone = snap();
        while (history.undo.length > 0) await undo();
        return { steps, undoMoved: diff(undone, now), latticeBack: diff(lattice, before), redo: diff(redone, now),
          restDiff: diff(snap(), window.example.restPositions), canUndo: !document.getElementById('undo').disabled };`);
      assert.ok(r.steps >= 3, `${r.steps} undo steps (node drag, box+axis drag, surface drag)`);
      assert.ok(r.undoMoved > 1e-3, 'undo changed the mesh');
      assert.equal(r.latticeBack, 0, 'undo sets the lattice to edit-end.before');
      assert.ok(r.redo < 1e-6, `redo gives the same mesh back (${r.redo})`);
      assert.ok(r.restDiff < 1e-5, `undoing every step gives the loaded mesh back (${r.restDiff})`);
      assert.equal(r.canUndo, false);
    },
  },
  {
    name: 'moving a lattice node deforms the geometry and keeps its measured volume',
    async run({ driver, browser, server }) {
      const r = await inPage(driver, `
        const { target, mesh, update } = window.example;
        const g = mesh.geometry;
        const rest = signedVolume(g);
        const before = g.getAttribute('position').array.slice();
        const L = target.deformer.lattice;
        const p = L.points();
        g.computeBoundingBox();
        const box = g.boundingBox, c = box.getCenter(new window.example.THREE.Vector3());
        const diag = box.max.distanceTo(box.min);
        let best = 0, bestD = Infinity;
        for (let i = 0; i < L.nodeCount; i++) {
          const d = Math.hypot(p[3 * i] - c.x, p[3 * i + 1] - c.y, p[3 * i + 2] - c.z);
          if (d < bestD) { bestD = d; best = i; }
        }
        p[3 * best] += 0.15 * diag;
        p[3 * best + 1] += 0.10 * diag;
        L.setPoints(p);
        await update();
        const now = g.getAttribute('position').array;
        let maxDisp = 0;
        for (let i = 0; i < now.length; i += 3) {
          maxDisp = Math.max(maxDisp, Math.hypot(now[i] - before[i], now[i + 1] - before[i + 1], now[i + 2] - before[i + 2]));
        }
        return { rest, deformed: signedVolume(g), maxDisp, diag, node: best, reported: { ...target.deformer.volume } };`);
      const rel = Math.abs(r.deformed - r.rest) / Math.abs(r.rest);
      console.log(`# ${browser} (${server}): node ${r.node} moved; max vertex displacement ${r.maxDisp.toPrecision(3)} ` +
        `(diag ${r.diag.toPrecision(3)}); geometry volume ${r.rest} -> ${r.deformed} (rel ${rel.toExponential(2)}); ` +
        `deformer: ${JSON.stringify(r.reported)}`);
      assert.ok(r.maxDisp > 1e-3 * r.diag, `the geometry changed (max displacement ${r.maxDisp})`);
      assert.ok(rel <= 1e-5, `geometry volume relative change ${rel}`);
      if (server === 'static') await screenshot(driver, `${browser}-deformed`);
    },
  },
  {
    name: 'a .glb chosen in the file input replaces the model and its deformer',
    async run({ driver }) {
      await driver.executeScript('window.__e2eOldTarget = window.example.target;');
      const input = await driver.findElement(By.css('input#file'));
      await input.sendKeys(BUNNY_GLB);
      const r = await driver.wait(async () => driver.executeScript(`
        const e = window.example;
        if (e.target === window.__e2eOldTarget || e.target.deformer.volume == null) return false;
        const el = document.getElementById('volume');
        return { rest: Number(el.dataset.rest), rel: Number(el.dataset.relativeError),
          meshInScene: e.scene.children.includes(e.mesh), meshes: e.scene.children.filter((o) => o.isMesh).length };`),
        60_000, 'the file input did not load the model', 100);
      assert.ok(r.rest > 0, `rest volume ${r.rest}`);
      assert.ok(Math.abs(r.rel) < 1e-6, `a fresh model is undeformed (relative error ${r.rel})`);
      assert.equal(r.meshInScene, true);
      assert.equal(r.meshes, 1, 'the previous mesh left the scene');
    },
  },
];

for (const kind of SERVERS) {
  describe(`served by ${kind}`, () => {
    const site = {};
    before(async () => { Object.assign(site, await startServer(kind)); });
    after(async () => { await site.close?.(); });
    for (const browser of selectedBrowsers()) {
      describe(browser, () => {
        const ctx = { browser, expect: BROWSERS[browser], server: kind };
        before(async () => {
          const t0 = Date.now();
          ctx.driver = await BROWSERS[browser].launch();
          await ctx.driver.get(site.url);
          await ctx.driver.executeScript(INSTALL_ERROR_COLLECTOR);
          await waitReady(ctx.driver);
          console.log(`# ${browser} (${kind}): launched and loaded ${site.url} in ${((Date.now() - t0) / 1000).toFixed(1)} s`);
        }, { timeout: 180_000 });
        after(async () => { await ctx.driver?.quit(); });
        afterEach(async () => {
          if (ctx.driver === undefined) return;
          const errors = await pageErrors(ctx.driver, browser);
          assert.deepEqual(errors, [], `page errors in ${browser}`);
        });
        for (const c of CASES) {
          if (c.servers !== undefined && !c.servers.includes(kind)) continue;
          test(c.name, { timeout: c.timeout ?? 90_000 }, () => c.run(ctx));
        }
      });
    }
  });
}

test("every gesture of LatticeControls' table (LATTICE_GESTURES) is run by a case above", () => {
  const run = new Set(CASES.flatMap((c) => c.gestures ?? []));
  assert.deepEqual(LATTICE_GESTURES.map((g) => g.id).filter((id) => !run.has(id)), [], 'gestures no case runs');
});
