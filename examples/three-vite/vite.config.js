// Vite config for the isovol three.js example.
import { defineConfig } from 'vite';

// Cross-origin isolation: with these two headers on the document the page gets
// SharedArrayBuffer, and isovol's init({ threads: 'auto' }) takes the threaded build
// (a shared wasm memory and a pool of Web Workers). Without them it runs one thread.
const headers = {
  'Cross-Origin-Opener-Policy': 'same-origin',
  'Cross-Origin-Embedder-Policy': 'require-corp',
};

export default defineConfig({
  server: { headers },
  preview: { headers },
  // Keep the dependency pre-bundler away from isovol: it would move the package's modules
  // into node_modules/.vite/deps, away from the .wasm files they load via import.meta.url.
  optimizeDeps: { exclude: ['isovol'] },
  build: {
    // Top-level await (src/main.js awaits init() and the model).
    target: 'es2022',
  },
  worker: { format: 'es' },
});
