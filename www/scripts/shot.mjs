// Screenshot of the page as a user sees it: node scripts/shot.mjs [webgpu|cpu] [out.png] [query]
import { launch, openDemo, startServer } from '../test/browser.mjs';

const mode = process.argv[2] ?? 'webgpu';
const out = process.argv[3] ?? `shot-${mode}.png`;
const { server, url } = await startServer();
const browser = await launch(mode);
try {
  const { page, logs } = await openDemo(browser, url + (process.argv[4] ?? ''));
  await page.evaluate(() => window.isovolDemo.whenIdle());
  await page.waitForTimeout(500);
  await page.screenshot({ path: out });
  console.log(logs.join('\n'));
  console.log(await page.evaluate(() => [window.isovolDemo.backend(), window.isovolDemo.renderer(), document.getElementById('notice').textContent]));
} finally {
  await browser.close();
  server.close();
}
