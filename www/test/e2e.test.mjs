// End-to-end tests of the demo page in Debian's Chromium (playwright-core), once with WebGPU
// (SwiftShader: WebGPU compute + WebGPU drawing) and once with WebGPU disabled (CPU volume
// pipeline + WebGL2 drawing). Screenshots and frame times go to www/test-artifacts/.
//
//   node --test test/e2e.test.mjs            # both modes
//   E2E_MODES=cpu node --test test/e2e.test.mjs
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { deflateSync } from 'node:zlib';
import { Deformer, init } from 'isovol';
import { launch, openDemo, startServer } from './browser.mjs';
import { serve } from '../scripts/serve.mjs';
import { decodePng } from './png.mjs';
import { uvSphere } from '../build/app/samples.js';
import { readGlb, sceneVolume, seamSplitScene } from '../../js/test/glb.mjs';
import { icosphere } from '../../js/test/helpers.mjs';
import { LATTICE_GESTURES } from 'isovol/three';
import { playAnimation } from './playback.mjs';

/** Two spheres of different sizes as one OBJ, and the face count of the first. */
function twoSpheresObj() {
  const a = icosphere(3);
  const b = icosphere(2);
  let s = '# two objects\n';
  for (let i = 0; i < a.positions.length; i += 3) s += `v ${a.positions[i] - 1.3} ${a.positions[i + 1]} ${a.positions[i + 2]}\n`;
  for (let i = 0; i < b.positions.length; i += 3) s += `v ${0.5 * b.positions[i] + 1.1} ${0.5 * b.positions[i + 1]} ${0.5 * b.positions[i + 2]}\n`;
  const offset = a.positions.length / 3 + 1;
  for (let f = 0; f < a.indices.length; f += 3) s += `f ${a.indices[f] + 1} ${a.indices[f + 1] + 1} ${a.indices[f + 2] + 1}\n`;
  for (let f = 0; f < b.indices.length; f += 3) s += `f ${b.indices[f] + offset} ${b.indices[f + 1] + offset} ${b.indices[f + 2] + offset}\n`;
  return { buffer: Buffer.from(s), split: a.indices.length / 3 };
}

/** Each object's volume in OBJ text (faces before `split` are the first object's). */
function objVolumes(text, split) {
  const v = [];
  const out = [0, 0];
  let f = 0;
  for (const line of text.split('\n')) {
    const t = line.trim().split(/\s+/);
    if (t[0] === 'v') v.push(t.slice(1, 4).map(Number));
    if (t[0] !== 'f') continue;
    const [a, b, c] = t.slice(1, 4).map((x) => v[Number(x.split('/')[0]) - 1]);
    out[f++ < split ? 0 : 1] += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])) / 6;
  }
  return out;
}

const here = (p) => fileURLToPath(new URL(p, import.meta.url));
const artifacts = here('../test-artifacts/');
mkdirSync(artifacts, { recursive: true });
const modes = (process.env.E2E_MODES ?? 'webgpu,cpu').split(',');
const bunny = readFileSync(here('../../assets/bunny.off'));

// ---- fixtures, made with the npm package itself (Node, CPU path) ----------------------------
await init();
const fixture = await Deformer.create(bunny, { backend: 'cpu' });
const bunnyGlb = Buffer.from(fixture.export('glb'));
const bunnyStl = Buffer.from(fixture.export('stl'));
const bunnyPositions = fixture.positions64();
const bunnyIndices = fixture.indices();
fixture.dispose();

/** The bunny with its first 40 faces removed: open (boundary edges), as OBJ text. */
function openBunnyObj() {
  let s = '# bunny with a hole\n';
  for (let i = 0; i < bunnyPositions.length; i += 3) s += `v ${bunnyPositions[i]} ${bunnyPositions[i + 1]} ${bunnyPositions[i + 2]}\n`;
  for (let f = 40; f < bunnyIndices.length / 3; f++) {
    s += `f ${bunnyIndices[3 * f] + 1} ${bunnyIndices[3 * f + 1] + 1} ${bunnyIndices[3 * f + 2] + 1}\n`;
  }
  return Buffer.from(s);
}

/** The page's own UV-sphere sample (`rings × segments + 2` vertices), as OFF text to upload. */
function sphereOff(rings, segments) {
  const { positions, indices } = uvSphere(rings, segments);
  const lines = [`OFF\n${positions.length / 3} ${indices.length / 3} 0`];
  for (let i = 0; i < positions.length; i += 3) lines.push(`${positions[i]} ${positions[i + 1]} ${positions[i + 2]}`);
  for (let f = 0; f < indices.length; f += 3) lines.push(`3 ${indices[f]} ${indices[f + 1]} ${indices[f + 2]}`);
  return Buffer.from(`${lines.join('\n')}\n`);
}

// ---- helpers ---------------------------------------------------------------------------------

/** A 1×1 PNG of one colour (zlib from Node, CRC-32 here). */
function solidPng(r, g, b) {
  const crcTable = Array.from({ length: 256 }, (_, n) => {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    return c >>> 0;
  });
  const crc = (bytes) => {
    let c = 0xffffffff;
    for (const x of bytes) c = crcTable[(c ^ x) & 0xff] ^ (c >>> 8);
    return (c ^ 0xffffffff) >>> 0;
  };
  const chunk = (type, data) => {
    const out = Buffer.alloc(12 + data.length);
    out.writeUInt32BE(data.length, 0);
    out.write(type, 4, 'latin1');
    data.copy(out, 8);
    out.writeUInt32BE(crc(out.subarray(4, 8 + data.length)), 8 + data.length);
    return out;
  };
  const ihdr = Buffer.from([0, 0, 0, 1, 0, 0, 0, 1, 8, 2, 0, 0, 0]);
  const idat = deflateSync(Buffer.from([0, r, g, b]));
  return new Uint8Array(Buffer.concat([Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]), chunk('IHDR', ihdr), chunk('IDAT', idat), chunk('IEND', Buffer.alloc(0))]));
}

const BACKGROUND = [27, 29, 34]; // renderer BACKGROUND (0.105, 0.115, 0.135) in 8 bits

async function canvasPixels(page, name) {
  const png = await page.locator('canvas').screenshot({ path: `${artifacts}${name}.png` });
  const img = decodePng(png);
  let drawn = 0;
  let grey = 0;
  let red = 0;
  let blue = 0;
  for (let i = 0; i < img.data.length; i += 4) {
    const [r, g, b] = [img.data[i], img.data[i + 1], img.data[i + 2]];
    if (Math.abs(r - BACKGROUND[0]) + Math.abs(g - BACKGROUND[1]) + Math.abs(b - BACKGROUND[2]) > 24) drawn++;
    if (r > 110 && g > 110 && b > 110 && Math.abs(r - b) < 45) grey++;
    if (r > 60 && r > 2 * g && r > 2 * b) red++;
    if (b > 60 && b > 1.6 * g && b > 2 * r) blue++;
  }
  const n = img.width * img.height;
  return { drawn: drawn / n, grey: grey / n, red: red / n, blue: blue / n, width: img.width, height: img.height };
}

const idle = (page) => page.evaluate(() => window.isovolDemo.whenIdle());
const report = (page) => page.evaluate(() => window.isovolDemo.report());
const lattice = (page) => page.evaluate(() => window.isovolDemo.latticePoints());

/** A lattice node whose handle is inside the canvas and at least 16 px from every other handle. */
async function isolatedNode(page, exclude = []) {
  return page.evaluate((skip) => {
    const d = window.isovolDemo;
    const c = document.querySelector('canvas').getBoundingClientRect();
    const cx = c.left + c.width / 2, cy = c.top + c.height / 2;
    const pos = Array.from({ length: d.nodeCount() }, (_, n) => d.nodeOnPage(n));
    let best = -1, bestScore = Infinity;
    pos.forEach(([x, y], n) => {
      if (skip.includes(n)) return;
      if (x < c.left + 60 || x > c.right - 60 || y < c.top + 60 || y > c.bottom - 60) return;
      const gap = Math.min(...pos.map(([u, v], m) => (m === n ? Infinity : Math.hypot(u - x, v - y))));
      if (gap < 16) return;
      const score = Math.hypot(x - cx, y - cy);
      if (score < bestScore) { best = n; bestScore = score; }
    });
    return best;
  }, exclude);
}

async function dragFrom(page, [x, y], dx, dy, steps = 12) {
  await page.mouse.move(x, y);
  await page.mouse.down();
  for (let i = 1; i <= steps; i++) {
    await page.mouse.move(x + (dx * i) / steps, y + (dy * i) / steps);
    await new Promise((r) => setTimeout(r, 15));
  }
  await page.mouse.up();
  await idle(page);
}

async function dragNode(page, n, dx, dy) {
  const p = await page.evaluate((k) => window.isovolDemo.nodeOnPage(k), n);
  await dragFrom(page, p, dx, dy);
}

async function upload(page, name, buffer) {
  const before = await page.evaluate(() => window.isovolDemo.loadsDone());
  await page.setInputFiles('#file', { name, mimeType: 'application/octet-stream', buffer });
  await page.waitForFunction((n) => window.isovolDemo.loadsDone() > n, before, { timeout: 60_000 });
  await idle(page);
}

async function download(page, button) {
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click(button)]);
  const path = `${artifacts}${dl.suggestedFilename()}`;
  await dl.saveAs(path);
  return { name: dl.suggestedFilename(), buffer: readFileSync(path) };
}

const median = (a) => {
  const s = [...a].sort((x, y) => x - y);
  return s[Math.floor(s.length / 2)];
};

// ---- the suite, per mode ---------------------------------------------------------------------

const timings = {};

// The gizmo's gesture table (isovol/three's LATTICE_GESTURES): each row is run by a test below,
// which marks it here once its effect was asserted; the suite's last test fails on a row none ran.
const covered = new Set();
const covers = (...ids) => ids.forEach((id) => covered.add(id));

for (const mode of modes) {
  // The corrected volume's bound: f32 rounding on WebGPU, the f64 corrector's on the CPU.
  const bound = mode === 'webgpu' ? 1e-5 : 1e-12;
  describe(`demo page (${mode === 'webgpu' ? 'WebGPU' : 'WebGPU disabled: CPU + WebGL2'})`, () => {
    let browser, server, url, page, logs;
    const shot = (name) => page.screenshot({ path: `${artifacts}${mode}-${name}.png` });

    before(async () => {
      ({ server, url } = await startServer());
      browser = await launch(mode);
      // Capture the GPU devices the page creates (to lose one on purpose later).
      const initScript = () => {
        window.__devices = [];
        if (globalThis.GPUAdapter) {
          const request = GPUAdapter.prototype.requestDevice;
          GPUAdapter.prototype.requestDevice = async function (...args) {
            const device = await request.apply(this, args);
            window.__devices.push(device);
            return device;
          };
        }
      };
      ({ page, logs } = await openDemo(browser, url, { initScript }));
      assert.equal(await page.evaluate(() => document.getElementById('status').dataset.ready), '1', logs.join('\n'));
      await idle(page);
    });

    after(async () => {
      if (logs.some((l) => l.startsWith('pageerror'))) console.log(logs.join('\n'));
      await browser?.close();
      server?.close();
    });

    test('the default mesh renders on the expected backends', async () => {
      const backends = await page.evaluate(() => [window.isovolDemo.backend(), window.isovolDemo.renderer()]);
      assert.deepEqual(backends, mode === 'webgpu' ? ['webgpu', 'webgpu'] : ['cpu', 'webgl2']);
      const text = await page.textContent('#backend');
      assert.match(text, mode === 'webgpu' ? /WebGPU compute · draws on WebGPU/ : /CPU \(wasm, f64, \d+ threads?\) · draws on WebGL2/);
      // The demo server sends COOP/COEP, so the CPU corrector runs the threaded build on every core.
      const [isolated, cores, threads] = await page.evaluate(() => [crossOriginIsolated, navigator.hardwareConcurrency, window.isovolDemo.threads()]);
      assert.equal(isolated, true, 'the demo page is cross-origin isolated');
      assert.equal(threads, Math.min(cores, 64), `threads ${threads} on ${cores} cores`);
      if (mode === 'cpu') assert.match(text, new RegExp(`f64, ${threads} thread`));
      assert.match(await page.textContent('#counts'), /1,839 vertices · 3,674 faces/);
      const px = await canvasPixels(page, `${mode}-01-default-canvas`);
      assert.ok(px.drawn > 0.05, `only ${(px.drawn * 100).toFixed(1)} % of the canvas is drawn`);
      assert.ok(px.grey > 0.03, `the mesh's grey covers only ${(px.grey * 100).toFixed(1)} %`);
      const r = await report(page);
      assert.ok(r.relativeError <= bound, JSON.stringify(r));
      await shot('01-default');
    });

    test('dragging a control handle keeps the volume; with preservation off it changes', async () => {
      const n = await isolatedNode(page);
      assert.ok(n >= 0, 'no isolated handle on screen');
      const before = await lattice(page);
      await dragNode(page, n, 70, -50);
      assert.deepEqual(await page.evaluate(() => window.isovolDemo.selection()), [n]);
      covers('click-node');
      const after = await lattice(page);
      const moved = Math.hypot(after[3 * n] - before[3 * n], after[3 * n + 1] - before[3 * n + 1], after[3 * n + 2] - before[3 * n + 2]);
      assert.ok(moved > 0.01, `node ${n} moved only ${moved}`);
      const others = after.filter((v, i) => Math.floor(i / 3) !== n && v !== before[i]).length;
      assert.equal(others, 0, 'only the dragged node moves');
      covers('drag-node');
      const r = await report(page);
      const plainChange = Math.abs(r.plainFfd - r.reference) / r.reference;
      assert.ok(plainChange > 1e-4, `the drag barely changes the plain FFD volume (${plainChange})`);
      assert.ok(r.relativeError <= bound, `corrected relative error ${r.relativeError}`);
      const shown = Number(await page.getAttribute('#vol-err', 'data-value'));
      assert.equal(shown, r.relativeError, 'the read-out shows the report');
      assert.equal(await page.isDisabled('#undo'), false, 'the drag is one undo step');
      await shot('02-drag');

      await page.uncheck('#preserve');
      await idle(page);
      const off = await report(page);
      const change = Math.abs(off.corrected - off.reference) / off.reference;
      assert.ok(change > 1e-4, `with preservation off the volume should change visibly, changed ${change}`);
      assert.equal(await page.textContent('#preserve-state'), 'off');
      // Switching preservation is an undo step too.
      await page.click('h1');
      await page.keyboard.press('Control+z');
      await idle(page);
      assert.equal(await page.isChecked('#preserve'), true, 'undo turns preservation back on');
      assert.ok((await report(page)).relativeError <= bound);
      await page.keyboard.press('Control+Shift+z');
      await idle(page);
      assert.equal(await page.isChecked('#preserve'), false, 'redo turns it off again');
      await page.check('#preserve');
      await idle(page);
      assert.ok((await report(page)).relativeError <= bound);
    });

    test('axis lock: X then a drag moves the handle along x only', async () => {
      const n = await isolatedNode(page);
      const before = await lattice(page);
      await page.keyboard.press('x');
      assert.equal(await page.textContent('#axis-lock'), 'locked to X');
      await dragNode(page, n, 60, 40);
      await page.keyboard.press('x');
      const after = await lattice(page);
      assert.ok(Math.abs(after[3 * n] - before[3 * n]) > 0.01, 'x moved');
      assert.equal(after[3 * n + 1], before[3 * n + 1]);
      assert.equal(after[3 * n + 2], before[3 * n + 2]);
      assert.ok((await report(page)).relativeError <= bound);
      covers('axis-key');
    });

    test('shift-click adds to the selection; ctrl-drag box-selects', async () => {
      const [a, b] = await page.evaluate(() => {
        const d = window.isovolDemo;
        return [0, d.nodeCount() - 1];
      });
      const pa = await page.evaluate((k) => window.isovolDemo.nodeOnPage(k), a);
      const pb = await page.evaluate((k) => window.isovolDemo.nodeOnPage(k), b);
      await page.mouse.click(pa[0], pa[1]);
      await page.keyboard.down('Shift');
      await page.mouse.click(pb[0], pb[1]);
      await page.keyboard.up('Shift');
      const sel = await page.evaluate(() => window.isovolDemo.selection());
      assert.ok(sel.includes(a) && sel.includes(b), `selection ${JSON.stringify(sel)}`);
      covers('shift-click-node');
      const box = await page.locator('canvas').boundingBox();
      await page.keyboard.down('Control');
      await dragFrom(page, [box.x + 5, box.y + 5], box.width - 10, box.height - 10, 5);
      await page.keyboard.up('Control');
      const all = await page.evaluate(() => window.isovolDemo.selection().length);
      const count = await page.evaluate(() => window.isovolDemo.nodeCount());
      assert.ok(all > count / 4, `box selected ${all} of ${count}`);
      assert.match(await page.textContent('#selection'), new RegExp(`${all} control points selected`));
      covers('ctrl-drag-empty');
      await page.keyboard.press('Escape');
    });

    test('a preset keeps the volume; undo and redo restore the lattice exactly', async () => {
      const before = await lattice(page);
      await page.selectOption('#preset', 'twist');
      await page.fill('#preset-amount', '120');
      await idle(page);
      const twisted = await lattice(page);
      assert.notDeepEqual(twisted, before);
      const r = await report(page);
      assert.ok(r.relativeError <= bound, `twist relative error ${r.relativeError}`);
      await shot('03-twist');
      await page.locator('canvas').click({ position: { x: 5, y: 5 } }); // focus the view, clear selection
      await page.keyboard.press('Control+z');
      await idle(page);
      assert.deepEqual(await lattice(page), before, 'undo restores the lattice before the preset');
      await page.keyboard.press('Control+Shift+z');
      await idle(page);
      assert.deepEqual(await lattice(page), twisted, 'redo restores the twisted lattice');
      await page.keyboard.press('Control+z');
      await idle(page);
    });

    test('bounce animation keeps the volume every frame', async () => {
      const errors = [];
      await page.click('#bounce');
      for (let i = 0; i < 6; i++) {
        await page.waitForTimeout(120);
        await idle(page);
        errors.push((await report(page)).relativeError);
      }
      await shot('04-bounce');
      await page.click('#bounce');
      await idle(page);
      assert.ok(Math.max(...errors) <= bound, JSON.stringify(errors));
    });

    if (mode === 'webgpu') {
      test('frames during the bounce and a handle drag stay on the GPU: ≤ 1 KB mapped per frame, f32 read-outs, exact after', async () => {
        assert.ok(await page.evaluate(() => window.isovolDemo.sharedDevice()), 'the deformer computes on the viewer\'s device');
        await page.evaluate(() => {
          window.__mapped = 0;
          const map = GPUBuffer.prototype.mapAsync;
          GPUBuffer.prototype.mapAsync = function (mode, offset = 0, size) {
            window.__mapped += size ?? this.size - offset;
            return map.call(this, mode, offset, size);
          };
        });
        const counters = () => page.evaluate(() => [window.__mapped, window.isovolDemo.updates()]);
        // The bounce.
        await page.click('#bounce');
        await page.waitForTimeout(300);
        const [m0, u0] = await counters();
        const errors = [];
        for (let i = 0; i < 8; i++) {
          await page.waitForTimeout(100);
          const r = await report(page);
          errors.push(r.relativeError);
          assert.equal(r.exact, false, JSON.stringify(r));
        }
        const [m1, u1] = await counters();
        assert.ok(await page.evaluate(() => window.isovolDemo.resident()), 'bounce frames are copied on the GPU');
        await page.click('#bounce');
        await idle(page);
        const settled = await report(page);
        assert.ok(settled.exact && settled.relativeError <= bound, `after the bounce: ${JSON.stringify(settled)}`);
        const bouncePerFrame = (m1 - m0) / (u1 - u0);
        assert.ok(u1 - u0 >= 3, `${u1 - u0} updates during the bounce`);
        assert.ok(bouncePerFrame <= 1024, `${bouncePerFrame} bytes mapped per bounce frame`);
        assert.ok(Math.max(...errors) <= bound, JSON.stringify(errors));
        // A handle drag, measured between the press and the release.
        const n = await isolatedNode(page);
        const [x, y] = await page.evaluate((k) => window.isovolDemo.nodeOnPage(k), n);
        await page.mouse.move(x, y);
        await page.mouse.down();
        await page.mouse.move(x + 2, y + 2);
        await page.waitForTimeout(100);
        const [m2, u2] = await counters();
        for (let i = 1; i <= 12; i++) {
          await page.mouse.move(x + 2 + 3 * i, y + 2 - 2 * i);
          await page.waitForTimeout(40);
        }
        await page.waitForTimeout(100);
        const [m3, u3] = await counters();
        const during = await report(page);
        await page.mouse.up();
        await idle(page);
        const after = await report(page);
        const dragPerFrame = (m3 - m2) / Math.max(1, u3 - u2);
        console.log(`# webgpu: bytes mapped per frame ${bouncePerFrame.toFixed(0)} (bounce, ${u1 - u0} frames), ${dragPerFrame.toFixed(0)} (handle drag, ${u3 - u2} frames)`);
        assert.ok(u3 - u2 >= 2, `${u3 - u2} updates during the drag`);
        assert.ok(dragPerFrame <= 1024, `${dragPerFrame} bytes mapped per drag frame`);
        assert.ok(during.exact === false && during.relativeError <= bound, JSON.stringify(during));
        assert.ok(after.exact && after.relativeError <= bound, `after the drag: ${JSON.stringify(after)}`);
        await page.keyboard.press('Control+z');
        await idle(page);
      });
    }

    test('surface drag (direct manipulation) meets the target and keeps the volume', async () => {
      await page.selectOption('#mode', 'surface');
      const box = await page.locator('canvas').boundingBox();
      const before = await lattice(page);
      // The bunny's body is at the view's centre.
      await dragFrom(page, [box.x + box.width / 2, box.y + box.height / 2 + 40], 40, -30);
      const r = await report(page);
      assert.ok(r.relativeError <= bound, JSON.stringify(r));
      const text = await page.textContent('#vol-out');
      assert.ok(Number(text) > 0, text);
      assert.notDeepEqual(await lattice(page), before, 'the drag became a lattice edit');
      covers('drag-surface');
      await shot('05-surface-drag');
      await page.selectOption('#mode', 'lattice');
    });

    test('the move widget: dragging its y arrow moves the selection along y only', async () => {
      const n = await isolatedNode(page);
      const p = await page.evaluate((k) => window.isovolDemo.nodeOnPage(k), n);
      await page.mouse.click(p[0], p[1]);
      const tip = await page.evaluate(() => window.isovolDemo.widgetTipOnPage(1));
      assert.ok(tip !== null, 'a selection shows the widget');
      const before = await lattice(page);
      // Grab the arrow a little below its tip (on the shaft) and pull it up and sideways.
      const c = await page.evaluate((k) => window.isovolDemo.nodeOnPage(k), n);
      const grab = [c[0] + 0.8 * (tip[0] - c[0]), c[1] + 0.8 * (tip[1] - c[1])];
      await dragFrom(page, grab, 35, -45);
      const after = await lattice(page);
      assert.ok(Math.abs(after[3 * n + 1] - before[3 * n + 1]) > 0.01, 'y moved');
      assert.equal(after[3 * n], before[3 * n]);
      assert.equal(after[3 * n + 2], before[3 * n + 2]);
      assert.ok((await report(page)).relativeError <= bound);
      covers('drag-arrow');
      await page.keyboard.press('Escape');
    });

    test('camera and selection gestures: drags from empty space orbit (Shift: pan) and leave the lattice; a click there clears the selection, a Shift-click keeps it; Escape cancels a drag, else clears the selection and the axis lock', async () => {
      const box = await page.locator('canvas').boundingBox();
      const corner = [box.x + 6, box.y + box.height - 6];
      const pose = () => page.evaluate(() => window.isovolDemo.cameraPose());
      const n = await isolatedNode(page);
      const p = await page.evaluate((k) => window.isovolDemo.nodeOnPage(k), n);
      await page.mouse.click(p[0], p[1]);
      const points = await lattice(page);
      const [yaw0, , t0] = await pose();
      await dragFrom(page, corner, 60, -30);
      const [yaw1, , t1] = await pose();
      assert.notEqual(yaw1, yaw0, 'a drag from empty space orbits');
      assert.deepEqual(t1, t0, 'orbiting keeps the target');
      covers('drag-empty');
      await page.keyboard.down('Shift');
      await dragFrom(page, corner, 60, -30);
      await page.mouse.click(corner[0], corner[1]);
      await page.keyboard.up('Shift');
      const [yaw2, , t2] = await pose();
      assert.equal(yaw2, yaw1, 'a Shift-drag does not orbit');
      assert.notDeepEqual(t2, t1, 'a Shift-drag pans (the target moves)');
      assert.deepEqual(await lattice(page), points, 'camera gestures leave the lattice');
      assert.deepEqual(await page.evaluate(() => window.isovolDemo.selection()), [n], 'no box select, and a Shift-click on empty space keeps the selection');
      covers('shift-drag-empty');
      await page.mouse.click(corner[0], corner[1]);
      assert.deepEqual(await page.evaluate(() => window.isovolDemo.selection()), [], 'a click on empty space clears the selection');
      covers('click-empty');
      // Escape mid-drag puts the lattice back; without a drag it clears the selection and the lock.
      const q = await page.evaluate((k) => window.isovolDemo.nodeOnPage(k), n);
      await page.mouse.move(q[0], q[1]);
      await page.mouse.down();
      for (let i = 1; i <= 6; i++) await page.mouse.move(q[0] + 8 * i, q[1] - 5 * i);
      await idle(page);
      assert.notDeepEqual(await lattice(page), points, 'the drag moved the node');
      await page.keyboard.press('Escape');
      await page.mouse.up();
      await idle(page);
      assert.deepEqual(await lattice(page), points, 'Escape cancelled the drag');
      await page.keyboard.press('y');
      assert.equal(await page.textContent('#axis-lock'), 'locked to Y');
      await page.keyboard.press('Escape');
      assert.equal(await page.textContent('#axis-lock'), 'free (view plane)');
      assert.deepEqual(await page.evaluate(() => window.isovolDemo.selection()), []);
      covers('escape');
      assert.ok((await report(page)).relativeError <= bound);
    });

    test('pins hold while another surface point is dragged', async () => {
      await page.selectOption('#mode', 'surface');
      const box = await page.locator('canvas').boundingBox();
      const [cx, cy] = [box.x + box.width / 2, box.y + box.height / 2];
      await page.keyboard.down('Shift');
      await page.mouse.click(cx - 60, cy + 40);
      await page.keyboard.up('Shift');
      await idle(page);
      assert.equal(await page.evaluate(() => window.isovolDemo.pinCount()), 1, 'shift-click on the surface pins');
      covers('shift-click-surface');
      await dragFrom(page, [cx + 40, cy + 50], 30, -40);
      await page.waitForTimeout(100);
      await idle(page);
      const r = await report(page);
      const diag = await page.evaluate(() => window.isovolDemo.diagonal());
      const bound = mode === 'webgpu' ? 1e-4 : 1e-9;
      assert.ok(r.constraintResidual <= bound * diag, `pin residual ${r.constraintResidual / diag} × diagonal`);
      assert.ok(r.relativeError <= bound, JSON.stringify(r));
      await shot('06-pin');
      await page.keyboard.press('Control+z');
      await idle(page);
      await page.keyboard.press('Control+z');
      await idle(page);
      assert.equal(await page.evaluate(() => window.isovolDemo.pinCount()), 0, 'undo removes the pin');
      await page.selectOption('#mode', 'lattice');
    });

    test('lattice settings: 4×6×5 Bernstein, then clamped degree 2, each keeps the volume', async () => {
      for (const [dims, basis, knots] of [[[4, 6, 5], 'bernstein', 'uniform'], [[6, 6, 6], 'bspline2', 'clamped']]) {
        await page.fill('#dim-u', String(dims[0]));
        await page.fill('#dim-v', String(dims[1]));
        await page.fill('#dim-w', String(dims[2]));
        await page.selectOption('#basis', basis);
        await page.selectOption('#knots', knots);
        await page.click('#apply-lattice');
        await idle(page);
        assert.equal(await page.evaluate(() => window.isovolDemo.nodeCount()), dims[0] * dims[1] * dims[2]);
        const n = await isolatedNode(page);
        assert.ok(n >= 0);
        await dragNode(page, n, 50, -40);
        const r = await report(page);
        assert.ok(Math.abs(r.plainFfd - r.reference) / r.reference > 1e-5, `${basis}: the drag changes the plain volume`);
        assert.ok(r.relativeError <= bound, `${basis}: ${r.relativeError}`);
      }
      await page.click('h1');
      await page.keyboard.press('Control+z'); // the drag
      await page.keyboard.press('Control+z'); // the lattice change
      await idle(page);
      assert.equal(await page.evaluate(() => window.isovolDemo.nodeCount()), 4 * 6 * 5, 'undo restores the previous lattice structure');
      await page.click('#reset');
      await page.fill('#dim-u', '5');
      await page.fill('#dim-v', '5');
      await page.fill('#dim-w', '5');
      await page.selectOption('#basis', 'bspline3');
      await page.selectOption('#knots', 'clamped');
      await page.click('#apply-lattice');
      await idle(page);
    });

    test('uploads: a .glb and an .stl of the bunny', async () => {
      await upload(page, 'bunny.glb', bunnyGlb);
      assert.match(await page.textContent('#counts'), /1,839 vertices · 3,674 faces/);
      const g = await report(page);
      assert.ok(Math.abs(g.reference - 194.288372) < 1e-3, `glb volume ${g.reference}`);
      await upload(page, 'bunny.stl', bunnyStl);
      assert.equal(await page.textContent('#mesh-name'), 'bunny.stl');
      assert.match(await page.textContent('#counts'), /1,839 vertices · 3,674 faces/, 'STL welded back to the same mesh');
      const s = await report(page);
      assert.ok(Math.abs(s.reference - g.reference) < 1e-6 * g.reference);
      const px = await canvasPixels(page, `${mode}-06-stl-canvas`);
      assert.ok(px.grey > 0.03);
    });

    test('samples: the generated torus is closed and keeps its volume under a drag', async () => {
      const before = await page.evaluate(() => window.isovolDemo.loadsDone());
      await page.selectOption('#sample', 'torus-40k');
      await page.waitForFunction((n) => window.isovolDemo.loadsDone() > n, before, { timeout: 60_000 });
      await idle(page);
      assert.match(await page.textContent('#counts'), /40,000 vertices · 80,000 faces · 1 shell/);
      assert.equal(await page.isDisabled('#preserve'), false, `closed: preservation available (${await page.textContent('#notice')})`);
      const r0 = await report(page);
      // 2π²Rr² = 2.41805 for the smooth torus; the 400 × 100 polyhedron is inscribed (a bit less).
      assert.ok(r0.reference > 2.41 && r0.reference < 2.4181, `torus volume ${r0.reference}`);
      // Not the centre node (2, 2, 2) = 62: the volume is trilinear in the positions, so moving
      // one node changes it by α·δ only, and the torus's symmetry makes that node's α zero.
      const n = await isolatedNode(page, [62]);
      await dragNode(page, n, 40, -50);
      const r = await report(page);
      assert.ok(Math.abs(r.plainFfd - r.reference) / r.reference > 1e-5, `node ${n}: ${JSON.stringify(r)}`);
      assert.ok(r.relativeError <= bound, JSON.stringify(r));
      await shot('07b-torus');
      await upload(page, 'bunny.stl', bunnyStl);
    });

    test('a seam-split textured glb: drawn with its two textures, welded, closed, its volume kept, exported with its materials, textures, UVs and nodes', async () => {
      const input = seamSplitScene(2, [solidPng(230, 40, 40), solidPng(40, 70, 230)]);
      await upload(page, 'textured.glb', Buffer.from(input));
      // three's GLTFLoader draws the materials' textures: both colours are on screen, and (with
      // the lattice hidden) no grey.
      await page.click('#show-lattice');
      await idle(page);
      await page.waitForTimeout(300); // the next animation frame draws it
      const px = await canvasPixels(page, `${mode}-06a-textured-glb-canvas`);
      await page.click('#show-lattice');
      assert.ok(px.red > 0.01 && px.blue > 0.01, `red ${px.red}, blue ${px.blue} of the canvas`);
      // (The read-outs over the canvas are a few grey pixels; the plain material would be ~20 %.)
      assert.ok(px.grey < 0.02, `grey ${px.grey}: drawn with its own materials, not the plain one`);
      assert.match(await page.textContent('#counts'), /162 vertices \(960 stored, welded at seams\) · 320 faces · 1 shell/);
      assert.equal(await page.isDisabled('#preserve'), false, `closed: preservation available (${await page.textContent('#notice')})`);
      await page.fill('#preset-amount', '60');
      await idle(page);
      const r = await report(page);
      assert.ok(r.relativeError <= bound, JSON.stringify(r));
      const glb = await download(page, '#export-glb');
      const [a, b] = [readGlb(input), readGlb(new Uint8Array(glb.buffer))];
      const [before, after] = [sceneVolume(a), sceneVolume(b)];
      assert.ok(Math.abs(after - before) / Math.abs(before) < 1e-5, `exported volume ${before} -> ${after}`);
      assert.deepEqual(b.json.materials, a.json.materials);
      assert.deepEqual(b.json.nodes, a.json.nodes);
      assert.equal(b.json.images.length, 2);
      assert.deepEqual(
        b.json.meshes[0].primitives.map((p) => b.json.accessors[p.attributes.TEXCOORD_0].count),
        a.json.meshes[0].primitives.map((p) => a.json.accessors[p.attributes.TEXCOORD_0].count),
      );
      await shot('06b-textured-glb');
      await upload(page, 'bunny.stl', bunnyStl);
    });

    test('two objects: "each object keeps its own volume" keeps both, measured from the exported OBJ', async () => {
      const { buffer, split } = twoSpheresObj();
      const rest = objVolumes(buffer.toString(), split);
      await upload(page, 'two-spheres.obj', buffer);
      assert.match(await page.textContent('#counts'), / · 2 shells/);
      assert.equal(await page.isDisabled('#volume-each'), false);
      await page.check('#volume-each');
      await page.selectOption('#preset', 'taper');
      await page.selectOption('#preset-axis', 'x');
      await page.fill('#preset-amount', '1.8');
      await idle(page);
      const r = await report(page);
      assert.equal(r.backend, 'cpu', 'each object on the CPU corrector');
      const obj = await download(page, '#export-obj');
      const each = objVolumes(obj.buffer.toString(), split);
      for (const k of [0, 1]) assert.ok(Math.abs(each[k] - rest[k]) <= 1e-9 * rest[k], `object ${k}: ${each[k]} vs ${rest[k]}`);
      await page.selectOption('#preset', 'twist');
      await page.selectOption('#preset-axis', 'y');
      await upload(page, 'bunny.stl', bunnyStl);
      assert.equal(await page.isDisabled('#volume-each'), true, 'one object: no choice to make');
    });

    test('a broken file is refused by name and the mesh stays', async () => {
      await upload(page, 'broken.stl', Buffer.from('solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n'));
      const msg = await page.textContent('#notice');
      assert.match(msg, /Could not load broken\.stl: \w+: .+The current mesh is unchanged/);
      assert.equal(await page.textContent('#mesh-name'), 'bunny.stl');
    });

    test('an open mesh: explained, preservation off, plain FFD still works', async () => {
      await upload(page, 'open-bunny.obj', openBunnyObj());
      assert.match(await page.textContent('#notice'), /not a closed.*boundary edges.*preservation is off/);
      assert.equal(await page.isDisabled('#preserve'), true);
      const n = await isolatedNode(page);
      const before = await lattice(page);
      await dragNode(page, n, 50, 30);
      assert.notDeepEqual(await lattice(page), before);
      assert.equal(await page.textContent('#preserve-state'), 'off');
      await shot('07-open-mesh');
    });

    test('export (obj, glb, stl, ply, lattice) and re-import', async () => {
      await upload(page, 'bunny.off', bunny);
      await page.fill('#preset-amount', '60');
      await idle(page);
      const exported = await report(page);
      const obj = await download(page, '#export-obj');
      assert.equal(obj.name, 'bunny-deformed.obj');
      for (const b of ['#export-glb', '#export-stl', '#export-ply']) {
        const f = await download(page, b);
        assert.ok(f.buffer.length > 10_000, `${f.name}: ${f.buffer.length} bytes`);
      }
      const lat = await download(page, '#export-lattice');
      assert.equal(lat.name, 'bunny.lattice.json');
      const saved = await lattice(page);
      // The lattice file restores the edit on the same mesh.
      await page.click('#reset');
      await idle(page);
      assert.notDeepEqual(await lattice(page), saved);
      await page.setInputFiles('#lattice-file', { name: lat.name, mimeType: 'application/json', buffer: lat.buffer });
      await page.waitForFunction(() => /Loaded lattice/.test(document.getElementById('notice').textContent));
      await idle(page);
      assert.deepEqual(await lattice(page), saved);
      // The exported OBJ (f64) comes back with the corrected volume as its rest volume.
      await upload(page, obj.name, obj.buffer);
      assert.match(await page.textContent('#counts'), /1,839 vertices · 3,674 faces/);
      const back = await report(page);
      assert.ok(Math.abs(back.rest - exported.corrected) <= 1e-9 * exported.corrected, `${back.rest} vs ${exported.corrected}`);
    });

    test('records a take of edits, plays it on the page and exports an animation three.js plays with the volume kept at every key', async () => {
      await upload(page, 'bunny.off', bunny);
      assert.equal(await page.isDisabled('#export-animation'), true);
      await page.click('#record');
      await page.check('#record-even');
      await page.selectOption('#preset', 'twist');
      await page.fill('#preset-amount', '40');
      await idle(page);
      await page.selectOption('#preset', 'squash');
      await page.fill('#preset-amount', '0.7');
      await idle(page);
      await page.click('#record');
      assert.match(await page.textContent('#take-keys'), /^3 keys over 2\.00 s$/);
      // Played on the page: the lattice moves, and stopping puts it back.
      const before = await lattice(page);
      await page.click('#play-take');
      await page.waitForTimeout(400);
      await idle(page).catch(() => undefined);
      await page.click('#play-take');
      await idle(page);
      assert.deepEqual(await lattice(page), before);
      const take = JSON.parse((await download(page, '#save-take')).buffer.toString());
      assert.deepEqual(take.keys.map((k) => k.time), [0, 1, 2]);
      // Every status line the bake shows, and whether the progress bar was up while it ran.
      await page.evaluate(() => {
        const seen = (window.bakeSeen = []);
        const status = document.getElementById('take-status');
        const bar = document.getElementById('bake-progress');
        new MutationObserver(() => seen.push({ text: status.textContent, bar: !bar.hidden, max: bar.max, value: bar.value }))
          .observe(status, { childList: true, characterData: true, subtree: true });
      });
      const anim = await download(page, '#export-animation');
      assert.equal(anim.name, 'bunny-take.glb');
      const seen = await page.evaluate(() => window.bakeSeen);
      const solving = seen.filter((s) => /^solving sample \d+ of \d+…$/.test(s.text));
      assert.ok(solving.length > 0 && solving.every((s) => s.bar && s.value <= s.max), JSON.stringify(seen.slice(0, 5)));
      assert.equal(await page.isHidden('#bake-progress'), true, 'the progress bar goes once the bake is done');
      assert.equal(await page.isHidden('#cancel-bake'), true);
      assert.match(await page.textContent('#take-status'), /^baked \d+ samples/);
      await page.locator('#take-status').scrollIntoViewIfNeeded();
      await shot('11-take-exported');
      const { times, volumeAt } = await playAnimation(anim.buffer);
      const rest = volumeAt(null);
      assert.ok(times.length >= 61, `${times.length} samples for 2 s at 30 per second`);
      for (const t of [0, 1, 2]) {
        const v = volumeAt(t);
        assert.ok(Math.abs(v - rest) / Math.abs(rest) < 1e-6, `key at ${t} s: ${v} vs ${rest}`);
      }
      // The lattice at the last key is the recorded one, so the shape there is not the rest.
      let worst = 0;
      for (let i = 1; i < times.length; i++) worst = Math.max(worst, Math.abs(volumeAt(0.5 * (times[i - 1] + times[i])) - rest) / Math.abs(rest));
      assert.ok(worst > 0 && worst < 1.5e-4, `worst blend between samples ${worst}`);
    });

    test('a lattice box covering 60 % of the mesh (top layer sheared), loaded from a file, keeps the volume', async () => {
      await upload(page, 'bunny.off', bunny);
      const lat = JSON.parse((await download(page, '#export-lattice')).buffer.toString());
      const [nu, nv] = lat.dims;
      const origin = lat.frame.origin;
      lat.frame.size[1] *= 0.6;
      lat.points = lat.points.map(([x, y, z], n) => {
        const j = Math.floor(n / nu) % nv;
        return [x + (j === nv - 1 ? 0.15 * lat.frame.size[0] : 0), origin[1] + (y - origin[1]) * 0.6, z];
      });
      await page.setInputFiles('#lattice-file', { name: 'partial.lattice.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(lat)) });
      await page.waitForFunction(() => /Loaded lattice/.test(document.getElementById('notice').textContent));
      await idle(page);
      const r = await report(page);
      // Still on the backend it started on: a refused WebGPU frame would have fallen back.
      assert.equal(r.backend, mode === 'webgpu' ? 'webgpu' : 'cpu', JSON.stringify(r));
      assert.ok(Math.abs(r.plainFfd - r.reference) / r.reference > 5e-5, `the partial lattice changes the plain volume: ${JSON.stringify(r)}`);
      assert.ok(r.relativeError <= bound, JSON.stringify(r));
      await shot('08b-partial-lattice');
    });

    test('folding lattice: the Jacobian warning appears and names the vertices', async () => {
      await upload(page, 'bunny.off', bunny);
      // Numeric entry: throw a node far through the lattice, past the far side on every axis.
      // Not every node folds the mesh so (a clamped lattice's inner nodes spread the move over
      // several cells), so try the handles nearest the view's centre until one does.
      const pts = await lattice(page);
      const tried = [];
      let folds = 0;
      while (folds === 0 && tried.length < 8) {
        const n = await isolatedNode(page, tried);
        assert.ok(n >= 0, `no isolated handle left after ${tried.join(', ')}`);
        tried.push(n);
        await dragNode(page, n, 0, 0);
        for (const [a, axis] of ['x', 'y', 'z'].entries()) {
          const v = Number(await page.inputValue(`#num-${axis}`));
          const vs = pts.filter((_, i) => i % 3 === a);
          const [lo, hi] = [Math.min(...vs), Math.max(...vs)];
          await page.fill(`#num-${axis}`, String(v + (v > (lo + hi) / 2 ? -1.5 : 1.5) * (hi - lo)));
          await page.press(`#num-${axis}`, 'Enter');
        }
        await idle(page);
        folds = await page.evaluate(() => window.isovolDemo.folds());
        if (folds === 0) {
          await page.click('h1');
          for (let k = 0; k < 3; k++) await page.keyboard.press('Control+z');
          await idle(page);
        }
      }
      assert.ok(folds > 0, `a node thrown 1.5 lattice widths folds the map (handles tried: ${tried.join(', ')})`);
      assert.equal(folds, await page.evaluate(() => window.isovolDemo.jacobianFolds()), 'the per-cell check finds what a Jacobian per vertex finds');
      assert.match(await page.textContent('#fold'), /Jacobian is ≤ 0 at [\d,]+ vertices/);
      assert.ok((await report(page)).relativeError <= bound);
      await shot('08-fold');
      await page.click('h1'); // leave the number field: its own undo is the browser's
      for (let k = 0; k < 3; k++) await page.keyboard.press('Control+z'); // one step per axis entered
      await idle(page);
      assert.equal(await page.evaluate(() => window.isovolDemo.folds()), 0);
    });

    if (mode === 'webgpu') {
      test('losing the WebGPU compute device mid-session: notice, CPU takes over, same lattice', async () => {
        // A fresh deformer on WebGPU: an earlier test's extreme lattice may have had a frame
        // refused by its f32 check, after which a deformer stays on the CPU (by design).
        await upload(page, 'bunny.off', bunny);
        const n = await isolatedNode(page);
        const count = await page.evaluate(() => window.__devices.length);
        assert.ok(count >= 1, `devices seen: ${count}`);
        // One device: the deformer computes on the viewer's (the last one requested), so losing
        // it loses both; the viewer reopens, the volume pipeline goes on on the CPU.
        assert.ok(await page.evaluate(() => window.isovolDemo.sharedDevice()), 'the deformer computes on the viewer\'s device');
        await page.evaluate(() => window.__devices.at(-1).destroy());
        const before = await lattice(page);
        await dragNode(page, n, 40, 40);
        assert.equal(await page.evaluate(() => window.isovolDemo.backend()), 'cpu');
        assert.match(await page.textContent('#notice'), /WebGPU device was lost.*continues on the CPU/);
        const after = await lattice(page);
        assert.notDeepEqual(after, before, 'the drag went through');
        const r = await report(page);
        assert.ok(r.backend === 'cpu' && r.relativeError <= 1e-12, JSON.stringify(r));
        await shot('09-device-lost');
      });
    }

    // ---- the surface mode: a closed B-spline surface edited directly ------------------------
    // Its edits are exact (f64 in wasm) in both modes: the bounds are the package's own.
    const sIdle = () => page.evaluate(() => window.isovolDemo.surfaceIdle());
    const sEval = (p) => page.evaluate((q) => window.isovolDemo.surfaceEval(q), p);
    const sVolume = () => page.evaluate(() => window.isovolDemo.surfaceVolume());
    const sReport = () => page.evaluate(() => window.isovolDemo.surfaceReport());
    const sJson = () => page.evaluate(() => window.isovolDemo.surfaceJSON());
    const sPick = (x, y) => page.evaluate(([a, b]) => window.isovolDemo.surfacePick(a, b), [x, y]);
    const netPoints = () => page.evaluate(() => window.isovolDemo.surfaceNetPoints());
    const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    const centre = async () => {
      const box = await page.locator('canvas').boundingBox();
      return [box.x + box.width / 2, box.y + box.height / 2];
    };

    /** Drags the surface with the mouse from page point (x, y) by (dx, dy) px; returns the grabbed point. */
    async function surfaceDrag([x, y], dx, dy, steps = 8) {
      const at = await sPick(x, y);
      assert.ok(at !== null, `no surface under (${x}, ${y})`);
      await page.mouse.move(x, y);
      await page.mouse.down();
      for (let i = 1; i <= steps; i++) await page.mouse.move(x + (dx * i) / steps, y + (dy * i) / steps);
      await page.mouse.up();
      await sIdle();
      assert.deepEqual(await page.evaluate(() => window.isovolDemo.surfaceDragged()), at, 'the drag grabbed the picked point');
      return at;
    }

    test('surface mode: the cube opens; a mouse drag follows the cursor and keeps the volume; undo restores it exactly', async () => {
      await page.click('#mode-surface');
      await page.waitForFunction(() => window.isovolDemo.surfaceLoads() > 0);
      await sIdle();
      assert.equal(await page.evaluate(() => window.isovolDemo.surfaceMode()), true);
      assert.match(await page.textContent('#surface-counts'), /6 patches · 1,178 control points/);
      const v0 = await sVolume();
      assert.ok(Math.abs(v0 - 1) <= 1e-15, `the cube's volume ${v0}`);
      const json0 = await sJson();
      const [cx, cy] = await centre();
      const at = await sPick(cx, cy);
      const p0 = await sEval(at);
      await shot('surface-00-cube');
      await surfaceDrag([cx, cy], 40, -30);
      const r = await sReport();
      const p1 = await sEval(at);
      assert.ok(dist(p1, r.target) <= 1e-9, `the dragged point is at the report's target (${dist(p1, r.target)})`);
      assert.ok(dist(p1, p0) > 0.05, `the point moved only ${dist(p1, p0)}`);
      const v1 = await sVolume();
      assert.ok(Math.abs(v1 / v0 - 1) <= 1e-12, `volume ${v0} → ${v1}`);
      assert.ok(r.relativeError <= 1e-12 && r.reachError <= 1e-9, JSON.stringify(r));
      // It follows the cursor: the point is drawn where the mouse let go.
      const [px, py] = await page.evaluate((q) => window.isovolDemo.surfacePointOnPage(q), at);
      assert.ok(Math.hypot(px - (cx + 40), py - (cy - 30)) < 0.5, `the point is at (${px}, ${py}), the cursor at (${cx + 40}, ${cy - 30})`);
      assert.ok(Number(await page.getAttribute('#surf-err', 'data-value')) <= 1e-12);
      await shot('surface-01-drag');
      await page.keyboard.press('Control+z');
      await sIdle();
      assert.equal(await sJson(), json0, 'undo restores the surface exactly');
      assert.equal(await sVolume(), v0);
      await page.keyboard.press('Control+Shift+z');
      await sIdle();
      assert.ok(dist(await sEval(at), r.target) <= 1e-9, 'redo brings the drag back');
      await page.click('#surface-undo');
      await sIdle();
      assert.equal(await sJson(), json0);
    });

    test('surface mode: a shift-clicked pin stays put while another point is dragged', async () => {
      const [cx, cy] = await centre();
      const pinAt = [cx - 45, cy + 35];
      const pick = await sPick(...pinAt);
      assert.ok(pick !== null, 'the pin point is on the surface');
      await page.keyboard.down('Shift');
      await page.mouse.click(...pinAt);
      await page.keyboard.up('Shift');
      await sIdle();
      const pins = await page.evaluate(() => window.isovolDemo.surfacePins());
      assert.deepEqual(pins, [pick], 'shift-click pins the point under the cursor');
      const before = await sEval(pins[0]);
      const v0 = await sVolume();
      const at = await surfaceDrag([cx + 35, cy - 20], 30, -40);
      const r = await sReport();
      const after = await sEval(pins[0]);
      assert.ok(dist(after, before) <= 1e-9, `the pin moved ${dist(after, before)}`);
      assert.ok(r.pinError <= 1e-9, JSON.stringify(r));
      assert.ok(dist(await sEval(at), r.target) <= 1e-9, 'the dragged point still reaches its target');
      assert.ok(Math.abs((await sVolume()) / v0 - 1) <= 1e-12);
      assert.match(await page.textContent('#surf-pins'), /^1/);
      await shot('surface-02-pin');
      await page.click('#surface-clear-pins');
      assert.equal((await page.evaluate(() => window.isovolDemo.surfacePins())).length, 0);
    });

    test('surface mode: the scale picks the control net drawn; fewer rings move fewer points', async () => {
      const fine = await netPoints();
      assert.equal(fine, 1178, 'the fine net is the control points');
      await page.selectOption('#surface-scale', 'level:0');
      await sIdle();
      const coarse = await netPoints();
      assert.ok(coarse > 0 && coarse < fine, `level 0 draws ${coarse} points, fine ${fine}`);
      await shot('surface-03-level0');
      const [cx, cy] = await centre();
      // A coarse edit keeps the volume and the finer details.
      const v0 = await sVolume();
      await surfaceDrag([cx + 10, cy + 10], 30, -20);
      const lv = await sReport();
      assert.ok(lv.relativeError <= 1e-12 && lv.reachError <= 1e-9, JSON.stringify(lv));
      assert.ok(Math.abs((await sVolume()) / v0 - 1) <= 1e-12);
      assert.ok(lv.maxDetailChange !== null && lv.maxDetailChange <= 1e-9, `details changed by ${lv.maxDetailChange}`);
      await page.click('#surface-undo');
      await sIdle();
      await page.selectOption('#surface-scale', 'fine');
      const moved = {};
      for (const extent of ['1', 'all']) {
        await page.selectOption('#surface-extent', extent);
        await surfaceDrag([cx + 20, cy + 10], 25, -25);
        const r = await sReport();
        assert.ok(r.relativeError <= 1e-12 && r.reachError <= 1e-9, JSON.stringify(r));
        moved[extent] = r.movedPoints;
        await page.click('#surface-undo');
        await sIdle();
      }
      assert.ok(moved['1'] > 0 && moved['1'] < moved.all, `1 ring moved ${moved['1']} points, all ${moved.all}`);
    });

    test('surface mode: export .surface.json and open it again (file input, then dropped): the same surface; .obj export', async () => {
      const [cx, cy] = await centre();
      await surfaceDrag([cx, cy + 20], -30, -30);
      const v = await sVolume();
      const json = await sJson();
      const file = await download(page, '#surface-export-json');
      assert.equal(file.name, 'cube.surface.json');
      let loads = await page.evaluate(() => window.isovolDemo.surfaceLoads());
      await page.setInputFiles('#surface-file', { name: file.name, mimeType: 'application/json', buffer: file.buffer });
      await page.waitForFunction((n) => window.isovolDemo.surfaceLoads() > n, loads);
      await sIdle();
      // The same control points; the volume's sum may round differently by an ulp or two.
      const reopened = await sVolume();
      assert.ok(Math.abs(reopened / v - 1) <= 1e-15, `the re-opened surface's volume ${reopened}, exported at ${v}`);
      assert.equal(await sJson(), json);
      assert.equal(await page.textContent('#surf-vol-ref'), reopened.toPrecision(12), 'its reference is its volume when opened');
      const obj = (await download(page, '#surface-export-obj')).buffer.toString();
      assert.match(obj, /^v /m);
      assert.match(obj, /^f /m);
      await shot('surface-04-reopened');

      // Back to the mesh, as it was; a dropped .surface.json opens in the surface mode.
      await page.click('#mode-mesh');
      await idle(page);
      assert.equal(await page.evaluate(() => window.isovolDemo.surfaceMode()), false);
      assert.ok((await report(page)).relativeError <= bound);
      assert.match(await page.textContent('#counts'), /vertices/);
      loads = await page.evaluate(() => window.isovolDemo.surfaceLoads());
      await page.evaluate((text) => {
        const dt = new DataTransfer();
        dt.items.add(new File([text], 'dropped.surface.json', { type: 'application/json' }));
        document.getElementById('viewport').dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
      }, file.buffer.toString());
      await page.waitForFunction((n) => window.isovolDemo.surfaceLoads() > n, loads);
      await sIdle();
      assert.equal(await page.evaluate(() => window.isovolDemo.surfaceMode()), true);
      assert.equal(await sVolume(), reopened);
      assert.match(await page.textContent('#surface-name'), /^dropped$/);
      await page.click('#mode-mesh');
      await idle(page);
      await shot('surface-05-back-to-mesh');
    });

    test('frame times: the bunny and a 100K-vertex sphere (measured, printed, saved)', async () => {
      await upload(page, 'bunny.off', bunny);
      const small = await page.evaluate((n) => window.isovolDemo.bounceTimes(n), 12);
      const smallMedian = median(small.map((f) => f.total));
      console.log(`# ${mode}: bunny (1,839 vertices), median frame ${smallMedian.toFixed(1)} ms (update ${median(small.map((f) => f.update)).toFixed(1)} ms)`);
      // WebGPU frames kept on the GPU (copied to the viewer) against the read-back ones above.
      const smallOnGpu = mode === 'webgpu' ? await page.evaluate((n) => window.isovolDemo.bounceTimes(n, true), 12) : [];
      if (mode === 'webgpu') console.log(`# ${mode}: bunny kept on the GPU, median frame ${median(smallOnGpu.map((f) => f.total)).toFixed(1)} ms`);
      await upload(page, 'sphere-100k.off', sphereOff(250, 400));
      assert.match(await page.textContent('#counts'), /100,002 vertices/);
      const frames = await page.evaluate((n) => window.isovolDemo.bounceTimes(n), mode === 'webgpu' ? 4 : 12);
      const r = await report(page);
      const framesOnGpu = mode === 'webgpu' ? await page.evaluate((n) => window.isovolDemo.bounceTimes(n, true), 4) : [];
      if (mode === 'webgpu') console.log(`# ${mode}: 100K vertices kept on the GPU, median frame ${median(framesOnGpu.map((f) => f.total)).toFixed(1)} ms`);
      const t = {
        vertices: 100002,
        compute: await page.evaluate(() => window.isovolDemo.backend()),
        renderer: await page.evaluate(() => window.isovolDemo.renderer()),
        frameMedianMs: median(frames.map((f) => f.total)),
        medians: Object.fromEntries(['update', 'upload', 'jacobian', 'render'].map((k) => [k, median(frames.map((f) => f[k]))])),
        updateMs: r.frameMs,
        stageMs: r.stageMs ?? null,
        relativeError: r.relativeError,
        frames,
        bunny: { vertices: 1839, frameMedianMs: smallMedian, updateMedianMs: median(small.map((f) => f.update)), frames: small },
        keptOnGpu: mode === 'webgpu'
          ? { bunnyFrameMedianMs: median(smallOnGpu.map((f) => f.total)), frameMedianMs: median(framesOnGpu.map((f) => f.total)) }
          : null,
      };
      timings[mode] = t;
      writeFileSync(`${artifacts}frame-times-${mode}.json`, JSON.stringify(t, null, 2));
      console.log(`# ${mode}: 100K vertices, median frame ${t.frameMedianMs.toFixed(1)} ms (${Object.entries(t.medians).map(([k, v]) => `${k} ${v.toFixed(1)}`).join(', ')} ms), rel. error ${t.relativeError.toExponential(1)}`);
      assert.ok(r.relativeError <= bound);
      const stageSum = (r.stageMs ?? []).reduce((a, [, v]) => a + v, 0);
      assert.ok(stageSum > 0 && stageSum <= r.frameMs * 1.05 + 1, `stage times ${JSON.stringify(r.stageMs)} vs frame ${r.frameMs} ms`);
      assert.match(await page.textContent('#stage-ms'), mode === 'webgpu' ? /^GPU stages \(ms\): ffd/ : /^CPU stages \(ms\): ffd/);
      await shot('10-sphere-100k');
    });

    if (mode === 'cpu') {
      test('served without COOP/COEP the page runs one thread; the 100K frame there, beside the threaded one', async () => {
        const plain = await serve(0, '127.0.0.1', { isolated: false });
        const other = await openDemo(browser, `http://127.0.0.1:${plain.address().port}/`);
        try {
          const p = other.page;
          assert.deepEqual(await p.evaluate(() => [crossOriginIsolated, window.isovolDemo.threads()]), [false, 1]);
          assert.match(await p.textContent('#backend'), /CPU \(wasm, f64, 1 thread\)/);
          assert.match(await p.getAttribute('#backend', 'title'), /not cross-origin isolated/);
          await upload(p, 'sphere-100k.off', sphereOff(250, 400));
          const frames = await p.evaluate((n) => window.isovolDemo.bounceTimes(n), 12);
          const r = await report(p);
          assert.ok(r.relativeError <= bound, JSON.stringify(r));
          const one = median(frames.map((f) => f.update));
          const many = timings.cpu.medians.update;
          console.log(`# cpu: 100K vertices, median update ${one.toFixed(1)} ms on 1 thread, ${many.toFixed(1)} ms on ${await page.evaluate(() => window.isovolDemo.threads())} threads (${(one / many).toFixed(2)}×)`);
          timings.cpu.oneThread = { updateMedianMs: one, frameMedianMs: median(frames.map((f) => f.total)), frames };
          writeFileSync(`${artifacts}frame-times-cpu.json`, JSON.stringify(timings.cpu, null, 2));
        } finally {
          await other.page.close();
          plain.close();
        }
      });
    }

    if (mode === 'cpu') {
      test('CPU frames over 33 ms: the page says once what would help (fewer nodes, WebGPU); a light mesh never', async () => {
        const budget = /^Frames take \d+ ms on the CPU, over the 33 ms of 30 frames a second\. What would help: /;
        // Three edits, each one frame: the times of their updates.
        const edits = async () => {
          const ms = [];
          for (const amount of ['20', '35', '50']) {
            await page.fill('#preset-amount', amount);
            await idle(page);
            ms.push((await report(page)).frameMs);
          }
          return ms;
        };
        await upload(page, 'bunny.off', bunny);
        await page.selectOption('#preset', 'twist');
        const light = await edits();
        assert.ok(light.every((ms) => ms < 33), `bunny frames ${light}`);
        assert.doesNotMatch(await page.textContent('#notice'), budget);
        // 163,842 vertices: ~60 ms a frame on the CPU path here (2 threads).
        const big = icosphere(7);
        let obj = '';
        for (let i = 0; i < big.positions.length; i += 3) obj += `v ${big.positions[i]} ${big.positions[i + 1]} ${big.positions[i + 2]}\n`;
        for (let f = 0; f < big.indices.length; f += 3) obj += `f ${big.indices[f] + 1} ${big.indices[f + 1] + 1} ${big.indices[f + 2] + 1}\n`;
        await upload(page, 'big.obj', Buffer.from(obj));
        await page.selectOption('#preset', 'twist');
        const heavy = await edits();
        const text = await page.textContent('#notice');
        // Three frames in a row over the budget: the page must have said so (here they take
        // ~60 ms); all under it, it must not have (a faster machine).
        if (heavy.every((ms) => ms > 33)) {
          assert.match(text, budget);
          assert.match(text, /fewer lattice nodes \(5×5×5 now\)/);
          assert.match(text, /WebGPU/);
        } else if (heavy.every((ms) => ms < 33)) {
          assert.doesNotMatch(text, budget, `frames ${heavy}`);
        }
        await shot('13-frame-budget');
        await upload(page, 'bunny.off', bunny);
      });
    }

    test("every gesture of the gizmo's table (LATTICE_GESTURES) was run and asserted above", () => {
      const missing = LATTICE_GESTURES.map((g) => g.id).filter((id) => !covered.has(id));
      covered.clear();
      assert.deepEqual(missing, [], 'gestures no test ran on the page');
    });
  });
}
