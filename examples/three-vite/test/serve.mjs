// A tiny static server for the example's `dist/` (what `vite build` wrote), cross-origin
// isolated (COOP/COEP) so that isovol's init() takes the threaded build. Port 0 picks a free
// port. Run alone: node test/serve.mjs [port]   (prints the URL)
import { createServer } from 'node:http';
import { readFile, stat } from 'node:fs/promises';
import { extname, join, normalize, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

export const DIST = fileURLToPath(new URL('../dist/', import.meta.url));

const TYPES = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json',
  '.wasm': 'application/wasm',
  '.glb': 'model/gltf-binary',
  '.gltf': 'model/gltf+json',
  '.png': 'image/png',
  '.svg': 'image/svg+xml',
  '.ico': 'image/x-icon',
};

/** Serves `root` on 127.0.0.1:`port`; resolves to the listening http.Server. */
export function serve({ root = DIST, port = 0, isolated = true } = {}) {
  const server = createServer(async (req, res) => {
    const headers = { 'Cache-Control': 'no-store', 'Cross-Origin-Resource-Policy': 'same-origin' };
    if (isolated) {
      headers['Cross-Origin-Opener-Policy'] = 'same-origin';
      headers['Cross-Origin-Embedder-Policy'] = 'require-corp';
    }
    try {
      let path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
      if (path.endsWith('/')) path += 'index.html';
      const file = normalize(join(root, path));
      if (!file.startsWith(normalize(root + sep)) && file !== normalize(root)) throw new Error('outside');
      if (!(await stat(file)).isFile()) throw new Error('not a file');
      const body = await readFile(file);
      res.writeHead(200, { ...headers, 'Content-Type': TYPES[extname(file)] ?? 'application/octet-stream' });
      res.end(req.method === 'HEAD' ? undefined : body);
    } catch {
      res.writeHead(404, { ...headers, 'Content-Type': 'text/plain' });
      res.end('not found');
    }
  });
  return new Promise((resolve, reject) => {
    server.once('error', reject);
    server.listen(port, '127.0.0.1', () => resolve(server));
  });
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  const server = await serve({ port: Number(process.argv[2] ?? 0) });
  console.log(`serving ${DIST} at http://127.0.0.1:${server.address().port}/`);
}

/**
 * Starts the server the suite runs against and resolves to `{ url, close }`: `static` (this
 * file's server on dist/), `plain` (the same without COOP/COEP: one thread), `preview` (`vite preview` on dist/) or `dev` (the Vite dev server on
 * the sources), each on a free port; env `E2E_URL` instead names a server of your own.
 */
export async function startServer(kind) {
  if (process.env.E2E_URL) return { url: process.env.E2E_URL, close: async () => {} };
  if (kind === 'static' || kind === 'plain') {
    const server = await serve({ isolated: kind === 'static' });
    return { url: `http://127.0.0.1:${server.address().port}/`, close: () => new Promise((r) => server.close(r)) };
  }
  const vite = await import('vite');
  const root = fileURLToPath(new URL('..', import.meta.url));
  const common = { root, logLevel: 'warn', clearScreen: false };
  if (kind === 'preview') {
    const s = await vite.preview({ ...common, preview: { host: '127.0.0.1', port: 0, strictPort: false, open: false } });
    return { url: `http://127.0.0.1:${s.httpServer.address().port}/`, close: () => s.close() };
  }
  if (kind === 'dev') {
    const s = await vite.createServer({ ...common, server: { host: '127.0.0.1', port: 0, strictPort: false, open: false } });
    await s.listen();
    return { url: `http://127.0.0.1:${s.httpServer.address().port}/`, close: () => s.close() };
  }
  throw new Error(`E2E_SERVERS: unknown server ${kind} (static, plain, preview, dev)`);
}
