// The package in headless Chromium: with WebGPU on SwiftShader (test/browser/page.mjs: the
// browser loading path, backend 'auto' → webgpu, the CPU fall-back on device loss), and the
// threaded build against the single-threaded one (test/browser/threads.mjs).
// Fails where no Chromium is installed, unless ISOVOL_ALLOW_SKIP=1 (ISOVOL_CHROMIUM picks a binary).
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

/**
 * Serves js/ (and the bunny) on 127.0.0.1, opens `page` in headless Chromium and returns what
 * the page POSTs to /result. `isolated` adds the COOP/COEP headers (SharedArrayBuffer, threads).
 */
async function runPage(page, { isolated = false, flags = [] } = {}) {
  let resolve;
  const posted = new Promise((r) => (resolve = r));
  const headers = isolated
    ? { 'cross-origin-opener-policy': 'same-origin', 'cross-origin-embedder-policy': 'require-corp' }
    : {};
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
      res.writeHead(200, { 'content-type': types[extname(file)] ?? 'application/octet-stream', ...headers }).end(data);
    } catch {
      res.writeHead(404).end();
    }
  });
  await new Promise((r) => server.listen(0, '127.0.0.1', r));
  const profile = await mkdtemp(join(tmpdir(), 'isovol-chromium-'));
  const url = `http://127.0.0.1:${server.address().port}${page}`;
  const browser = spawn(chromium, [
    '--headless=new', '--no-sandbox', '--no-first-run', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', `--user-data-dir=${profile}`, ...flags, url,
  ], { stdio: ['ignore', 'ignore', 'pipe'] });
  let stderr = '';
  browser.stderr.on('data', (d) => (stderr += d));
  let timer;
  try {
    return await Promise.race([
      posted,
      new Promise((_, reject) => {
        timer = setTimeout(() => reject(new Error(`no result from Chromium in 150 s\n${stderr.slice(-3000)}`)), 150_000);
      }),
    ]);
  } finally {
    clearTimeout(timer);
    if (browser.exitCode === null && browser.signalCode === null) {
      const exited = new Promise((r) => browser.once('exit', r));
      browser.kill();
      await exited;
    }
    server.close();
    await rm(profile, { recursive: true, force: true, maxRetries: 10, retryDelay: 100 });
  }
}

function assertChecks(results, atLeast) {
  for (const r of results) console.log(`${r.ok ? 'ok  ' : 'FAIL'} ${r.name}${r.detail ? ` — ${r.detail}` : ''}`);
  assert.ok(results.length >= atLeast, `only ${results.length} checks ran`);
  assert.deepEqual(results.filter((r) => !r.ok).map((r) => `${r.name}: ${r.detail}`), []);
}

// A missing browser fails (with the install hint) unless skipping is asked for: ISOVOL_ALLOW_SKIP=1.
const allowSkip = process.env.ISOVOL_ALLOW_SKIP === '1';
const skip = chromium || !allowSkip ? false : 'no Chromium installed (ISOVOL_ALLOW_SKIP=1)';
const needChromium = () => {
  if (!chromium) assert.fail('no Chromium found (install it: bash scripts/setup.sh web; set ISOVOL_CHROMIUM to a binary; or ISOVOL_ALLOW_SKIP=1 to skip)');
};

test('in headless Chromium (WebGPU on SwiftShader)', { skip, timeout: 180_000 }, async () => {
  needChromium();
  const results = await runPage('/test/browser/index.html', {
    flags: ['--enable-unsafe-webgpu', '--enable-unsafe-swiftshader'],
  });
  assertChecks(results, 10);
});

test('the threaded build (isolated page, 3 threads) and the single-threaded build give the same bits', { skip, timeout: 400_000 }, async () => {
  needChromium();
  const threaded = await runPage('/test/browser/threads.html?threads=3', { isolated: true });
  const single = await runPage('/test/browser/threads.html', { isolated: false });
  assert.equal(threaded.isolated, true, 'the COOP/COEP page is cross-origin isolated');
  assert.equal(single.isolated, false);
  assertChecks(threaded.results, 11);
  assertChecks(single.results, 12);
  assert.equal(threaded.outputs.length, single.outputs.length);
  console.log('case                                   | 1 thread ms | 3 threads ms | same bits');
  for (const [i, t] of threaded.outputs.entries()) {
    const s = single.outputs[i];
    console.log(`${t.name.padEnd(38)} | ${s.ms.toFixed(1).padStart(11)} | ${t.ms.toFixed(1).padStart(12)} | ${t.digest === s.digest}`);
  }
  assert.deepEqual(threaded.outputs.map((o) => [o.name, o.digest]), single.outputs.map((o) => [o.name, o.digest]));
});
