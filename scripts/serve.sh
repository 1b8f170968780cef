#!/usr/bin/env bash
# The main job: installs what the page needs (idempotent), builds it (the npm package with its
# three wasm builds, three.js, the page's TypeScript; each step says what it builds) and serves
# the demo on http://127.0.0.1:8080 (PORT=… to change) with the Stanford bunny loaded. Ctrl+C
# stops it.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh web
(cd www && bash scripts/build.sh)
exec node www/scripts/serve.mjs
