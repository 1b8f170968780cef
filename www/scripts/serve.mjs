// Serves www/build on http://127.0.0.1 (WebGPU needs a secure context; 127.0.0.1 is one).
// Static files only, no directory listing, nothing outside build/. Port: $PORT or 8080.
// The page is cross-origin isolated (COOP + COEP headers), so SharedArrayBuffer exists and the
// package runs its threaded build; `{ isolated: false }` (ISOVOL_ISOLATED=0) serves without them.
import { createServer } from 'node:http';
import { readFile, stat } from 'node:fs/promises';
import { extname, join, normalize, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(fileURLToPath(new URL('../build', import.meta.url)));
const types = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.wasm': 'application/wasm',
  '.json': 'application/json',
  '.ts': 'text/plain; charset=utf-8',
  '.off': 'application/octet-stream',
};

const isolation = {
  'cross-origin-opener-policy': 'same-origin',
  'cross-origin-embedder-policy': 'require-corp',
};

export function serve(port = Number(process.env.PORT ?? 8080), host = '127.0.0.1', { isolated = process.env.ISOVOL_ISOLATED !== '0' } = {}) {
  const server = createServer(async (req, res) => {
    try {
      const path = decodeURIComponent(new URL(req.url ?? '/', 'http://x').pathname);
      let file = normalize(join(root, path));
      if (!file.startsWith(root)) throw new Error('outside');
      if ((await stat(file)).isDirectory()) file = join(file, 'index.html');
      const body = await readFile(file);
      res.writeHead(200, {
        'content-type': types[extname(file)] ?? 'application/octet-stream',
        'cache-control': 'no-cache',
        ...(isolated ? isolation : {}),
      });
      res.end(body);
    } catch {
      res.writeHead(404, { 'content-type': 'text/plain' });
      res.end('not found');
    }
  });
  return new Promise((ok, fail) => {
    server.once('error', fail);
    server.listen(port, host, () => ok(server));
  });
}

if (import.meta.url === `file://${process.argv[1]}`) {
  const server = await serve();
  const { port } = server.address();
  console.log(`isovol demo: http://127.0.0.1:${port}/  (Ctrl+C to stop)`);
}
