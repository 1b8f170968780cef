// The CPU corrector in headless Chromium against native code, in one run: prints a table of
// the bench job (`isovol bench`'s: the armadillo subdivided twice, 416K vertices, 10³ lattice,
// squash 0.7 + twist 60°, xyz correction) with
//   - native, 1 thread (`isovol bench --threads 1`: AVX2/AVX-512 kernels where the CPU has them),
//   - the npm package's wasm (SIMD128 kernels) and the same wasm built without SIMD128,
//   - the package's threaded build on every core (`init({ threads })`, a cross-origin-isolated page).
// Usage: node bench/cpu.mjs [--mesh data/meshes/armadillo.off] [--subdivide 2] [--frames 7] [--threads N]
// Needs the release CLI (cargo build --release), js/dist (scripts/build.sh) and Chromium.
import { createServer } from 'node:http';
import { spawn, spawnSync, execFileSync } from 'node:child_process';
import { readFile, mkdtemp, rm, mkdir } from 'node:fs/promises';
import { existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, normalize, extname } from 'node:path';
import { fileURLToPath } from 'node:url';

const js = fileURLToPath(new URL('..', import.meta.url));
const repo = fileURLToPath(new URL('../..', import.meta.url));
const arg = (name, fallback) => {
  const i = process.argv.indexOf(`--${name}`);
  return i > 0 ? process.argv[i + 1] : fallback;
};
const mesh = arg('mesh', 'data/meshes/armadillo.off');
const subdivide = Number(arg('subdivide', '2'));
const frames = Number(arg('frames', '7'));
const threads = Number(arg('threads', String(Math.max(2, (await import('node:os')).availableParallelism()))));
const chromium = process.env.ISOVOL_CHROMIUM ?? ['chromium', 'chromium-browser', 'google-chrome']
  .find((c) => spawnSync('sh', ['-c', `command -v ${c}`]).status === 0);
if (!chromium) throw new Error('no Chromium found (set ISOVOL_CHROMIUM)');
if (!existsSync(join(repo, mesh))) throw new Error(`${mesh} is missing: run scripts/fetch-meshes.sh`);
if (!existsSync(join(js, 'dist/wasm/isovol_bg.wasm'))) throw new Error('js/dist is missing: run js/scripts/build.sh');
const median = (v) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)];

// The same wasm without its SIMD128 kernels (`--cfg isovol_no_simd128`), own target dir.
const portableDir = join(js, 'bench/build');
const portable = join(portableDir, 'isovol_portable.wasm');
console.error('building the wasm without SIMD128 (first run: a few minutes) ...');
const portableTarget = join(repo, 'target/wasm-portable');
execFileSync('cargo', ['build', '-p', 'isovol-wasm', '--target', 'wasm32-unknown-unknown', '--profile', 'wasm-release',
  '--target-dir', portableTarget], { cwd: repo, stdio: 'inherit', env: { ...process.env, RUSTFLAGS: '--cfg isovol_no_simd128' } });
await mkdir(portableDir, { recursive: true });
execFileSync('wasm-bindgen', ['--target', 'web', '--out-dir', portableDir, '--out-name', 'isovol',
  join(portableTarget, 'wasm32-unknown-unknown/wasm-release/isovol_wasm.wasm')], { stdio: 'inherit' });
execFileSync('node', [join(js, 'node_modules/binaryen/bin/wasm-opt'), '-Oz', '--enable-bulk-memory', '--enable-nontrapping-float-to-int',
  '--enable-sign-ext', '--enable-mutable-globals', join(portableDir, 'isovol_bg.wasm'), '-o', portable], { stdio: 'inherit' });

// Native, one thread, the same job (run between the browser runs too; the fastest median counts).
async function nativeRun() {
  console.error('native bench (1 thread) ...');
  const jsonPath = join(await mkdtemp(join(tmpdir(), 'isovol-bench-')), 'native.json');
  execFileSync(join(repo, 'target/release/isovol'), ['bench', '--vertices', '2562', '--mesh', mesh, '--subdivide', String(subdivide),
    '--frames', String(frames), '--no-baseline', '--threads', '1', '--json', jsonPath], { cwd: repo, stdio: ['ignore', 'ignore', 'inherit'] });
  return JSON.parse(await readFile(jsonPath, 'utf8')).at(-1);
}

/** One page load in Chromium; resolves with what the page posts. */
async function inChromium(query, isolated = false) {
  let resolve;
  const posted = new Promise((r) => (resolve = r));
  const types = { '.html': 'text/html', '.mjs': 'text/javascript', '.js': 'text/javascript', '.wasm': 'application/wasm' };
  const server = createServer(async (req, res) => {
    const path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    if (req.method === 'POST' && path === '/result') {
      let body = '';
      for await (const chunk of req) body += chunk;
      res.end('ok');
      return resolve(JSON.parse(body));
    }
    const file = path.startsWith('/data/') ? join(repo, normalize(path)) : join(js, normalize(path));
    let data;
    try {
      data = await readFile(file);
    } catch {
      return void res.writeHead(404).end();
    }
    const isolation = { 'cross-origin-opener-policy': 'same-origin', 'cross-origin-embedder-policy': 'require-corp' };
    res.writeHead(200, { 'content-type': types[extname(file)] ?? 'application/octet-stream', ...(isolated ? isolation : {}) }).end(data);
  });
  await new Promise((r) => server.listen(0, '127.0.0.1', r));
  const profile = await mkdtemp(join(tmpdir(), 'isovol-chromium-'));
  const url = `http://127.0.0.1:${server.address().port}/bench/cpu.html?${query}`;
  const browser = spawn(chromium, ['--headless=new', '--no-sandbox', '--disable-gpu', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync', `--user-data-dir=${profile}`, url],
  { stdio: 'ignore' });
  try {
    const r = await Promise.race([posted, new Promise((_, reject) => setTimeout(() => reject(new Error('no result in 300 s')), 300_000))]);
    if (r.error) throw new Error(r.error);
    return r;
  } finally {
    const exited = new Promise((r) => browser.once('exit', r));
    browser.kill();
    await exited;
    server.close();
    await rm(profile, { recursive: true, force: true, maxRetries: 10, retryDelay: 100 });
  }
}

const query = (wasm, n = 1) => new URLSearchParams({ mesh: `/${mesh}`, subdivide, frames, threads: n, ...(wasm ? { wasm } : {}) }).toString();
// Interleaved, twice each: this kind of machine's speed drifts; each build's fastest run counts.
const updateMedian = (r) => median(r.frames.map((f) => f.updateMs));
const runs = { native: [], simd: [], plain: [], threaded: [] };
for (let round = 0; round < 2; round++) {
  runs.native.push(await nativeRun());
  console.error('Chromium: SIMD128 build ...');
  runs.simd.push(await inChromium(query()));
  console.error('Chromium: build without SIMD128 ...');
  runs.plain.push(await inChromium(query('/bench/build/isovol_portable.wasm')));
  console.error(`Chromium: threaded build, ${threads} threads ...`);
  runs.threaded.push(await inChromium(query(undefined, threads), true));
}
runs.native.push(await nativeRun());
const native = runs.native.reduce((a, b) => (b.total_ms < a.total_ms ? b : a));
const simd = runs.simd.reduce((a, b) => (updateMedian(b) < updateMedian(a) ? b : a));
const plain = runs.plain.reduce((a, b) => (updateMedian(b) < updateMedian(a) ? b : a));
const threaded = runs.threaded.reduce((a, b) => (updateMedian(b) < updateMedian(a) ? b : a));

const stage = (r, name) => median(r.frames.map((f) => (f.stageMs ?? []).find(([n]) => n === name)?.[1] ?? 0));
const row = (label, r) => {
  const update = median(r.frames.map((f) => f.updateMs));
  const solve = median(r.frames.map((f) => (f.stageMs ?? []).filter(([n]) => n !== 'folds').reduce((a, [, v]) => a + v, 0)));
  const folds = stage(r, 'folds');
  return `| ${label} | ${r.threads} | ${solve.toFixed(1)} | ${folds.toFixed(1)} | ${update.toFixed(1)} | ${(solve / native.total_ms).toFixed(2)}× | ${(update / native.total_ms).toFixed(2)}× |`;
};
const cpu = execFileSync('sh', ['-c', "grep -m1 'model name' /proc/cpuinfo | cut -d: -f2"]).toString().trim();
console.log(`\nCPU corrector, ${mesh} subdivided ×${subdivide} (${native.vertices} vertices), 10³ uniform cubic lattice, squash 0.7 + twist 60°, xyz; medians of ${frames} frames, the fastest of interleaved runs; ${cpu}; Chromium headless\n`);
console.log('| build | threads | solve ms (stages) | fold check ms | update() ms | solve / native | update() / native |');
console.log('|---|---:|---:|---:|---:|---:|---:|');
console.log(`| native (AVX2/AVX-512), \`isovol bench --threads 1\` | 1 | ${native.total_ms.toFixed(1)} | – | – | 1.00× | – |`);
console.log(row('wasm, SIMD128 (the npm package)', simd));
console.log(row('wasm, no SIMD128', plain));
console.log(row('wasm, SIMD128, threaded build', threaded));
console.log(`\nfold check: per cell ${stage(simd, 'folds').toFixed(1)} ms (SIMD128 build) against one Jacobian per vertex (\`jacobian()\`) ${simd.perVertexMs.toFixed(1)} ms; both find ${simd.frames[0].folds} / ${simd.jacobianFolds} folded vertices`);
console.log(`native runs (total ms): ${runs.native.map((r) => r.total_ms.toFixed(1)).join(', ')}; wasm update() medians: SIMD128 ${runs.simd.map((r) => updateMedian(r).toFixed(1)).join(', ')}, no SIMD128 ${runs.plain.map((r) => updateMedian(r).toFixed(1)).join(', ')}, threaded ${runs.threaded.map((r) => updateMedian(r).toFixed(1)).join(', ')}`);
console.log(`\nnative stages: ffd ${native.ffd_ms.toFixed(1)}, gradient ${native.gradient_ms.toFixed(1)}, alpha ${native.alpha_ms.toFixed(1)}, update ${native.update_ms.toFixed(1)}, measure ${native.measure_ms.toFixed(1)} ms`);
for (const [label, r] of [['SIMD128', simd], ['no SIMD128', plain], [`threaded (${threaded.threads})`, threaded]]) {
  const names = (r.frames[0].stageMs ?? []).map(([n]) => n);
  console.log(`wasm ${label} stages: ${names.map((n) => `${n} ${stage(r, n).toFixed(1)}`).join(', ')} ms; folds ${r.frames[0].folds}, rel. error ${r.frames.at(-1).relativeError.toExponential(1)}`);
}
