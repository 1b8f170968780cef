// Launching Debian's Chromium and Firefox ESR through selenium-webdriver (never a downloaded
// browser or driver), and the pointer/screenshot helpers the e2e cases use.
import { mkdirSync, writeFileSync } from 'node:fs';
import { homedir } from 'node:os';
import { fileURLToPath } from 'node:url';
import { Builder, Browser, Button, Key, Origin, logging } from 'selenium-webdriver';
import chrome from 'selenium-webdriver/chrome.js';
import firefox from 'selenium-webdriver/firefox.js';
import LogInspector from 'selenium-webdriver/bidi/logInspector.js';

// Selenium Manager must not look for (or download) anything: every path is given below.
process.env.SE_OFFLINE = 'true';

export const ARTIFACTS = fileURLToPath(new URL('../test-artifacts/', import.meta.url));
export const WIDTH = 1280;
export const HEIGHT = 800;

const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
const CHROMEDRIVER = process.env.CHROMEDRIVER ?? '/usr/bin/chromedriver';
const FIREFOX = process.env.FIREFOX ?? '/usr/bin/firefox-esr';
const GECKODRIVER = process.env.GECKODRIVER ?? `${homedir()}/.cargo/bin/geckodriver`;

/**
 * The browsers the suite runs in (env `E2E_BROWSERS=chromium,firefox`, default both), each with
 * what the page should find there: Chromium has WebGPU (SwiftShader), Firefox runs with WebGPU
 * off, so the package takes its CPU path: the two cover both backends.
 */
export const BROWSERS = {
  chromium: { backend: 'webgpu', launch: launchChromium },
  firefox: { backend: 'cpu', launch: launchFirefox },
};

export function selectedBrowsers() {
  const names = (process.env.E2E_BROWSERS ?? 'chromium,firefox').split(',').map((s) => s.trim()).filter(Boolean);
  for (const n of names) if (!(n in BROWSERS)) throw new Error(`E2E_BROWSERS: unknown browser ${n} (chromium, firefox)`);
  return names;
}

async function launchChromium() {
  const options = new chrome.Options()
    .setChromeBinaryPath(CHROMIUM)
    .addArguments(
      '--headless=new', `--window-size=${WIDTH},${HEIGHT}`, '--no-sandbox', '--disable-dev-shm-usage',
      '--enable-unsafe-webgpu', '--enable-unsafe-swiftshader', '--use-angle=swiftshader',
      '--ignore-gpu-blocklist', '--enable-gpu', '--enable-features=Vulkan', '--use-vulkan=swiftshader',
    );
  const prefs = new logging.Preferences();
  prefs.setLevel(logging.Type.BROWSER, logging.Level.ALL);
  const driver = await new Builder()
    .forBrowser(Browser.CHROME)
    .setChromeOptions(options)
    .setChromeService(new chrome.ServiceBuilder(CHROMEDRIVER))
    .setLoggingPrefs(prefs)
    .build();
  return driver;
}

async function launchFirefox() {
  // Not headless: headless Firefox has no WebGL here; under Xvfb it has WebGL2 (llvmpipe).
  if (!process.env.DISPLAY) throw new Error('Firefox needs an X display: run under xvfb-run -a (npm test does)');
  const options = new firefox.Options()
    .setBinary(FIREFOX)
    .setPreference('dom.webgpu.enabled', false)
    .setPreference('webgl.force-enabled', true)
    .setPreference('browser.shell.checkDefaultBrowser', false)
    .setPreference('datareporting.policy.dataSubmissionEnabled', false)
    .windowSize({ width: WIDTH, height: HEIGHT })
    .enableBidi(); // geckodriver has no classic log endpoint: console errors come over WebDriver BiDi
  const driver = await new Builder()
    .forBrowser(Browser.FIREFOX)
    .setFirefoxOptions(options)
    .setFirefoxService(new firefox.ServiceBuilder(GECKODRIVER))
    .build();
  await driver.manage().window().setRect({ x: 0, y: 0, width: WIDTH, height: HEIGHT });
  // Page errors from the first script on: console.error calls and uncaught exceptions.
  driver.bidiErrors = [];
  const inspector = await LogInspector(driver);
  await inspector.onConsoleEntry((e) => {
    if (e.level === 'error') driver.bidiErrors.push(`console.error: ${e.text}`);
  });
  await inspector.onJavascriptException((e) => driver.bidiErrors.push(`exception: ${e.text}`));
  return driver;
}

/** Installs a collector of page errors (window.onerror, unhandled rejections, console.error). */
export const INSTALL_ERROR_COLLECTOR = `
  if (!window.__e2eErrors) {
    const errors = (window.__e2eErrors = []);
    window.addEventListener('error', (e) => errors.push('error: ' + (e.message || e.type)));
    window.addEventListener('unhandledrejection', (e) => errors.push('unhandledrejection: ' + (e.reason?.stack || e.reason)));
    const ce = console.error.bind(console);
    console.error = (...a) => { errors.push('console.error: ' + a.map(String).join(' ')); ce(...a); };
  }`;

/**
 * The page's new errors since the last call: Chromium's browser log (console errors, uncaught
 * exceptions, failed loads), Firefox's over BiDi (console errors, uncaught exceptions), both
 * from the start of the page; and what the in-page collector saw since it was installed (a
 * backstop: it only sees errors after the page has loaded).
 */
export async function pageErrors(driver, browser) {
  const errors = [];
  if (browser === 'chromium') {
    for (const e of await driver.manage().logs().get(logging.Type.BROWSER)) {
      if (e.level.value >= logging.Level.SEVERE.value) errors.push(`${e.level.name}: ${e.message}`);
    }
  }
  if (driver.bidiErrors !== undefined) errors.push(...driver.bidiErrors.splice(0));
  errors.push(...(await driver.executeScript('return (window.__e2eErrors ?? []).splice(0)')));
  return errors;
}

/**
 * Drags a mouse button (default the primary, `Button.LEFT`; `Button.RIGHT`, `Button.MIDDLE`)
 * from `from` to `to` (CSS pixels of the viewport) in `steps` moves, optionally holding a
 * modifier (`Key.SHIFT`, `Key.CONTROL`, ...), as real input events.
 */
export async function drag(driver, from, to, { steps = 10, key, button = Button.LEFT } = {}) {
  // driver.actions() (not { async: true }): the devices are synchronized, so the key is down
  // before the press and up after the release.
  let a = driver.actions();
  if (key !== undefined) a = a.keyDown(key);
  a = a.move({ x: Math.round(from.x), y: Math.round(from.y), origin: Origin.VIEWPORT }).press(button);
  for (let i = 1; i <= steps; i++) {
    const t = i / steps;
    a = a.move({
      x: Math.round(from.x + (to.x - from.x) * t),
      y: Math.round(from.y + (to.y - from.y) * t),
      origin: Origin.VIEWPORT,
      duration: 16,
    });
  }
  a = a.release(button);
  if (key !== undefined) a = a.keyUp(key);
  await a.perform();
}

/** A click at `at` (viewport CSS pixels), optionally with a modifier held. */
export async function click(driver, at, { key } = {}) {
  let a = driver.actions();
  if (key !== undefined) a = a.keyDown(key);
  a = a.move({ x: Math.round(at.x), y: Math.round(at.y), origin: Origin.VIEWPORT }).press(Button.LEFT).release(Button.LEFT);
  if (key !== undefined) a = a.keyUp(key);
  await a.perform();
}

/** Saves a PNG of the viewport to test-artifacts/<name>.png; returns its path. */
export async function screenshot(driver, name) {
  mkdirSync(ARTIFACTS, { recursive: true });
  const path = `${ARTIFACTS}${name}.png`;
  writeFileSync(path, Buffer.from(await driver.takeScreenshot(), 'base64'));
  return path;
}

export { Button, Key };
