// The demo page in Firefox ESR (selenium-webdriver + geckodriver; Playwright cannot drive
// Debian's Firefox): a seam-split textured glb uploaded, a take of two presets recorded and
// exported as an animation through a real download, then played back in Node by three.js with
// the volume recomputed from what it draws. WebGPU is off (ESR here has none), so the page runs
// its CPU volume pipeline and draws with WebGL2, which Firefox has only when not headless: run
// under Xvfb (`npm run test:firefox` does).
//
//   npm run test:firefox
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, readdirSync, rmSync, writeFileSync } from 'node:fs';
import { homedir, tmpdir } from 'node:os';
import { join } from 'node:path';
import { Builder, Browser, By } from 'selenium-webdriver';
import firefox from 'selenium-webdriver/firefox.js';
import { serve } from '../scripts/serve.mjs';
import { readGlb, seamSplitScene } from '../../js/test/glb.mjs';
import { playAnimation } from './playback.mjs';

// Selenium Manager must not look for (or download) a browser or driver: both paths are given.
process.env.SE_OFFLINE = 'true';
const FIREFOX = process.env.FIREFOX ?? '/usr/bin/firefox-esr';
const GECKODRIVER = process.env.GECKODRIVER ?? `${homedir()}/.cargo/bin/geckodriver`;

let server;
let url;
let driver;
const dir = mkdtempSync(join(tmpdir(), 'isovol-firefox-'));
const downloads = join(dir, 'downloads');
mkdirSync(downloads);

before(async () => {
  if (!process.env.DISPLAY) throw new Error('Firefox needs an X display (headless Firefox has no WebGL here): run under xvfb-run -a, as npm run test:firefox does');
  for (const [what, path] of [['Firefox', FIREFOX], ['geckodriver', GECKODRIVER]]) {
    if (!existsSync(path)) throw new Error(`${what} not found at ${path} (scripts/setup.sh all installs it)`);
  }
  server = await serve(0);
  url = `http://127.0.0.1:${server.address().port}/`;
  const options = new firefox.Options()
    .setBinary(FIREFOX)
    .setPreference('dom.webgpu.enabled', false)
    .setPreference('webgl.force-enabled', true)
    // Downloads land in `downloads` without a dialog: the exported file is read from there.
    .setPreference('browser.download.folderList', 2)
    .setPreference('browser.download.dir', downloads)
    .setPreference('browser.download.useDownloadDir', true)
    .setPreference('browser.download.always_ask_before_handling_new_types', false)
    .setPreference('browser.helperApps.neverAsk.saveToDisk', 'model/gltf-binary,application/json,application/octet-stream')
    .setPreference('browser.shell.checkDefaultBrowser', false)
    .setPreference('datareporting.policy.dataSubmissionEnabled', false)
    .windowSize({ width: 1280, height: 800 });
  driver = await new Builder()
    .forBrowser(Browser.FIREFOX)
    .setFirefoxOptions(options)
    .setFirefoxService(new firefox.ServiceBuilder(GECKODRIVER))
    .build();
  await driver.manage().setTimeouts({ script: 120_000 });
});

after(async () => {
  await driver?.quit();
  server?.close();
  rmSync(dir, { recursive: true, force: true });
});

/** The page's pending update done and drawn (a returned promise is awaited by WebDriver). */
const idle = () => driver.executeScript('return window.isovolDemo.whenIdle()');
const hook = (name) => driver.executeScript(`return window.isovolDemo.${name}()`);
const text = async (id) => (await driver.findElement(By.id(id)).getText()).trim();

/** Sets the preset slider as a user's drag ends: an input event, then change (which applies it). */
async function setPreset(kind, amount) {
  await driver.findElement(By.css(`#preset option[value="${kind}"]`)).click();
  await driver.executeScript(
    `const el = document.getElementById('preset-amount');
     el.value = arguments[0];
     el.dispatchEvent(new Event('input', { bubbles: true }));
     el.dispatchEvent(new Event('change', { bubbles: true }));`,
    String(amount),
  );
  await idle();
}

/** Waits for `name` to be complete in the download folder (Firefox writes `.part` first). */
async function downloaded(name) {
  const path = join(downloads, name);
  await driver.wait(
    () => existsSync(path) && !readdirSync(downloads).some((f) => f.endsWith('.part')),
    60_000,
    `no ${name} in the download folder (found: ${existsSync(downloads) ? readdirSync(downloads).join(', ') : 'nothing'})`,
    100,
  );
  return readFileSync(path);
}

test('Firefox (CPU + WebGL2): a take of two presets on a seam-split textured glb exports an animation three.js plays with the volume kept at every sample', async () => {
  // `?test` exposes the page's hooks (window.isovolDemo).
  await driver.get(`${url}?test`);
  await driver.wait(async () => ['1', 'error'].includes(await driver.executeScript("return document.getElementById('status')?.dataset.ready ?? ''")), 120_000, 'the page did not load');
  assert.equal(await driver.executeScript("return document.getElementById('status').dataset.ready"), '1', `the page failed: ${await hook('notice')}`);

  const scene = join(dir, 'scene.glb');
  writeFileSync(scene, seamSplitScene());
  const loads = await hook('loadsDone');
  await driver.findElement(By.id('file')).sendKeys(scene);
  await driver.wait(async () => (await hook('loadsDone')) > loads, 60_000, `scene.glb did not load: ${await hook('notice')}`);
  await idle();
  // No WebGPU: the CPU volume pipeline, drawn with WebGL2.
  assert.equal(await hook('backend'), 'cpu');
  assert.equal(await hook('renderer'), 'webgl2');

  await driver.findElement(By.id('record')).click();
  const even = driver.findElement(By.id('record-even'));
  if (!(await even.isSelected())) await even.click();
  await setPreset('twist', 40);
  await setPreset('squash', 0.7);
  await driver.findElement(By.id('record')).click();
  assert.match(await text('take-keys'), /^3 keys over 2\.00 s$/);

  await driver.findElement(By.id('export-animation')).click();
  const bytes = await downloaded('scene-take.glb');
  await driver.wait(async () => /^baked \d+ samples/.test(await text('take-status')), 30_000, 'no "baked" status');
  assert.doesNotMatch(await hook('notice'), /failed/i);

  // The asset is kept around its animation: both textured materials, their images, the nodes.
  const { json } = readGlb(new Uint8Array(bytes));
  assert.deepEqual([json.materials?.length, json.images?.length, json.nodes?.length, json.animations?.length], [2, 2, 2, 1]);

  // Played back by three.js in Node: every sample exact to f32, the blends between them within
  // what the page's bake bounds (1e-4 plus the samples' f32 rounding).
  const { times, volumeAt } = await playAnimation(bytes);
  const rest = volumeAt(null);
  assert.ok(times.length >= 61, `${times.length} samples for 2 s at 30 per second`);
  for (const key of [0, 1, 2]) assert.ok(times.some((t) => Math.abs(t - key) < 1e-6), `a sample at the key at ${key} s: ${times.join(', ')}`);
  let worstSample = 0;
  for (const t of times) worstSample = Math.max(worstSample, Math.abs(volumeAt(t) - rest) / Math.abs(rest));
  assert.ok(worstSample < 1e-6, `worst of ${times.length} samples: ${worstSample}`);
  let worstBlend = 0;
  for (let i = 1; i < times.length; i++) worstBlend = Math.max(worstBlend, Math.abs(volumeAt(0.5 * (times[i - 1] + times[i])) - rest) / Math.abs(rest));
  assert.ok(worstBlend > 0 && worstBlend < 1.5e-4, `worst blend halfway between samples: ${worstBlend}`);
  console.log(`firefox: ${times.length} samples, worst sample error ${worstSample.toExponential(2)}, worst halfway blend ${worstBlend.toExponential(2)} (${await text('take-status')})`);
});
