#!/usr/bin/env bash
# `npm test`: the end-to-end suite against dist/ (run `npm run build` first; scripts/e2e.sh does
# the whole chain). Firefox runs non-headless (headless Firefox has no WebGL here), so without
# a display the whole run goes under xvfb-run -a.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
[[ -f dist/index.html ]] || { echo "dist/ is missing: run npm run build (or scripts/e2e.sh)" >&2; exit 1; }
cmd=(node --test --test-reporter=spec test/e2e.test.mjs)
if [[ -z ${DISPLAY:-} ]]; then
  command -v xvfb-run >/dev/null || { echo "xvfb-run is missing (apt install xvfb xauth)" >&2; exit 1; }
  exec xvfb-run -a -s "-screen 0 1920x1080x24" "${cmd[@]}"
fi
exec "${cmd[@]}"
