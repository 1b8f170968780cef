// The package in headless Chromium with WebGPU on SwiftShader (test/browser/page.mjs): the
// browser loading path, backend 'auto' → webgpu, and the CPU fall-back on device loss.
// Skipped where no Chromium is installed (set ISOVOL_CHROMIUM to a binary to choose one).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { createServer } from 'node:http';
import { spawn, spawnSync } from 'node:child_process';
import { readFile, mkdtemp, rm } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import { join, normalize, extname } from 'node:path';
import { fileURLToPath } from 'node:url';

const js = fileURLToPath(new URL('..', import.meta.url));
const repo = fileURLToPath(new URL('../..', import.meta.url));
const chromium = process.env.ISOVOL_CHROMIUM ?? ['chromium', 'chromium-browser', 'google-chrome']
  .find((c) => spawnSync('sh', ['-c', `command -v ${c}`]).status === 0);
const types = { '.html': 'text/html', '.mjs': 'text/javascript', '.js': 'text/javascript', '.wasm': 'application/wasm' };

test('in headless Chromium (WebGPU on SwiftShader)', { skip: chromium ? false : 'no Chromium installed', timeout: 120_000 }, async () => {
  let resolve;
  const posted = new Promise((r) => (resolve = r));
  const server = createServer(async (req, res) => {
    const path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    if (req.method === 'POST' && path === '/result') {
      let body = '';
      for await (const chunk of req) body += chunk;
      res.end('ok');
      resolve(JSON.parse(body));
      return;
    }
    const file = path === '/assets/bunny.off' ? join(repo, 'assets/bunny.off') : join(js, normalize(path));
    if (!file.startsWith(js) && path !== '/assets/bunny.off') return void res.writeHead(403).end();
    try {
      const data = await readFile(file);
      res.writeHead(200, { 'content-type': types[extname(file)] ?? 'application/octet-stream' }).end(data);
    } catch {
      res.writeHead(404).end();
    }
  });
  await new Promise((r) => server.listen(0, '127.0.0.1', r));
  const profile = await mkdtemp(join(tmpdir(), 'isovol-chromium-'));
  const url = `http://127.0.0.1:${server.address().port}/test/browser/index.html`;
  const browser = spawn(chromium, [
    '--headless=new', '--no-sandbox', '--enable-unsafe-webgpu', '--enable-unsafe-swiftshader',
    '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync',
    `--user-data-dir=${profile}`, url,
  ], { stdio: ['ignore', 'ignore', 'pipe'] });
  let stderr = '';
  browser.stderr.on('data', (d) => (stderr += d));
  let timer;
  try {
    const results = await Promise.race([
      posted,
      new Promise((_, reject) => {
        timer = setTimeout(() => reject(new Error(`no result from Chromium in 90 s\n${stderr.slice(-3000)}`)), 90_000);
      }),
    ]);
    for (const r of results) console.log(`${r.ok ? 'ok  ' : 'FAIL'} ${r.name}${r.detail ? ` — ${r.detail}` : ''}`);
    assert.ok(results.length >= 10, `only ${results.length} checks ran`);
    assert.deepEqual(results.filter((r) => !r.ok).map((r) => `${r.name}: ${r.detail}`), []);
  } finally {
    clearTimeout(timer);
    if (browser.exitCode === null && browser.signalCode === null) {
      const exited = new Promise((r) => browser.once('exit', r));
      browser.kill();
      await exited;
    }
    server.close();
    await rm(profile, { recursive: true, force: true });
  }
});
