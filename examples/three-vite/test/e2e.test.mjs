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
    // OrbitControls pans on Shift/Ctrl + primary drag. Once LatticeControls is wired in, a
    // Shift-drag from empty space is its box select instead: turn this case into that one.
    name: 'a Shift-drag on the background pans the camera (modifier keys reach the page)',
    async run({ driver }) {
      const { w, h } = await driver.executeScript('return { w: innerWidth, h: innerHeight }');
      const from = { x: w * 0.90, y: h * 0.70 }, to = { x: w * 0.78, y: h * 0.62 };
      assert.equal(await inPage(driver, 'return hitsMesh(arguments[0], arguments[1]);', from.x, from.y), false);
      const p0 = await driver.executeScript(POSE);
      await drag(driver, from, to, { steps: 8, key: Key.SHIFT });
      assertPanned(p0, await driver.executeScript(POSE), 'Shift-drag');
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
        for (const c of CASES) test(c.name, { timeout: c.timeout ?? 90_000 }, () => c.run(ctx));
      });
    }
  });
}
