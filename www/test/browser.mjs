// Shared by the e2e tests and scripts/shot.mjs: Debian's Chromium through playwright-core
// (never a downloaded browser), and the demo server on a free 127.0.0.1 port.
import { chromium } from 'playwright-core';
import { serve } from '../scripts/serve.mjs';

export const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';

/** `webgpu`: SwiftShader WebGPU enabled; `cpu`: WebGPU disabled (CPU volume + WebGL2 drawing). */
export async function launch(mode) {
  // WebGPU canvases only reach headless screenshots when Dawn and the compositor share Vulkan
  // (SwiftShader): without the second line they render but capture blank (luma.gl#2874).
  const args = mode === 'webgpu'
    ? ['--enable-unsafe-webgpu', '--enable-unsafe-swiftshader',
      '--use-angle=swiftshader', '--ignore-gpu-blocklist', '--enable-gpu', '--enable-features=Vulkan', '--use-vulkan=swiftshader']
    : ['--disable-features=WebGPU', '--enable-unsafe-swiftshader'];
  return chromium.launch({ executablePath: CHROMIUM, args, headless: true });
}

export async function startServer() {
  const server = await serve(0);
  const { port } = server.address();
  return { server, url: `http://127.0.0.1:${port}/` };
}

/** Opens the page and waits for the first corrected frame of the default mesh. */
export async function openDemo(browser, url, { width = 1280, height = 800, initScript } = {}) {
  const page = await browser.newPage({ viewport: { width, height }, acceptDownloads: true });
  if (initScript !== undefined) await page.addInitScript(initScript);
  const logs = [];
  page.on('console', (m) => logs.push(`${m.type()}: ${m.text()}`));
  page.on('pageerror', (e) => logs.push(`pageerror: ${e.message}`));
  // `?test` exposes the page's test hooks (window.isovolDemo).
  await page.goto(`${url}${url.includes('?') ? '&' : '?'}test`);
  await page.waitForFunction(() => {
    const s = document.getElementById('status')?.dataset.ready;
    return s === '1' || s === 'error';
  }, null, { timeout: 120_000 });
  return { page, logs };
}
