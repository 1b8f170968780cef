// Vite config for the isovol three.js example.
import { readFile } from 'node:fs/promises';
import { join, normalize, sep } from 'node:path';
import { defineConfig } from 'vite';

// Cross-origin isolation: with these two headers on the document the page gets
// SharedArrayBuffer, and isovol's init({ threads: 'auto' }) takes the threaded build
// (a shared wasm memory and a pool of Web Workers). Without them it runs one thread.
const headers = {
  'Cross-Origin-Opener-Policy': 'same-origin',
  'Cross-Origin-Embedder-Policy': 'require-corp',
};

/**
 * Dev server only: serve the threaded build's worker script (wasm-bindgen-rayon's
 * workerHelpers.no-bundler.js) as it is on disk. The script fetches itself and starts as a
 * module Worker from a blob: URL; Vite's dev transform would add
 * `import … from "/@vite/client"` (for the dynamic import() it rewrites), and a root-relative
 * import cannot resolve from a blob: URL, so the worker would never start and init() would
 * wait for it forever. `vite build` output needs nothing: the script is bundled into the
 * threaded glue's chunk, which has no imports.
 */
function isovolWorkerAsIs() {
  const worker = /\/snippets\/wasm-bindgen-rayon-[^/]+\/src\/workerHelpers\.no-bundler\.js$/;
  return {
    name: 'isovol-worker-as-is',
    apply: 'serve',
    configureServer(server) {
      server.middlewares.use(async (req, res, next) => {
        const path = decodeURIComponent((req.url ?? '').split('?')[0]);
        if (!worker.test(path)) return next();
        const root = normalize(server.config.root + sep);
        const file = normalize(path.startsWith('/@fs/') ? path.slice('/@fs'.length) : join(root, path));
        if (!path.startsWith('/@fs/') && !file.startsWith(root)) return next();
        try {
          const body = await readFile(file);
          res.writeHead(200, { ...headers, 'Content-Type': 'text/javascript', 'Cache-Control': 'no-cache' });
          res.end(body);
        } catch {
          next();
        }
      });
    },
  };
}

export default defineConfig({
  plugins: [isovolWorkerAsIs()],
  server: { headers },
  preview: { headers },
  // Keep the dependency pre-bundler away from isovol: it would move the package's modules
  // into node_modules/.vite/deps, away from the .wasm files they load via import.meta.url.
  optimizeDeps: { exclude: ['isovol'] },
  build: {
    // Top-level await (src/main.js awaits init() and the model).
    target: 'es2022',
    // three.js alone is ~700 kB minified; an example does not need to split it.
    chunkSizeWarningLimit: 1500,
  },
});
