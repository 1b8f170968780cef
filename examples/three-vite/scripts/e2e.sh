#!/usr/bin/env bash
# The example app as a user of the published package would build it, then its end-to-end suite:
#   1. npm pack js/ (built: js/dist; built here first if missing) into .pack/
#   2. npm ci (skipped when node_modules was installed from this same package-lock.json)
#   3. npm install --no-save .pack/isovol-*.tgz (package.json and package-lock.json stay as
#      committed: checked below)
#   4. vite build → dist/
#   5. npm test: selenium e2e in Chromium and Firefox ESR (E2E_BROWSERS=chromium,firefox)
# Run from anywhere: bash examples/three-vite/scripts/e2e.sh
set -euo pipefail
app=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
root=$(cd "$app/../.." && pwd)
say() { printf '[three-vite] %s\n' "$*"; }
t0=$SECONDS

say "package: js/dist"
node "$root/js/scripts/ensure-built.mjs"

say "npm pack js/ → examples/three-vite/.pack/"
rm -rf "$app/.pack" && mkdir -p "$app/.pack"
tgz=$(cd "$root/js" && npm pack --silent --pack-destination "$app/.pack" | tail -1)
tgz="$app/.pack/$tgz"
say "packed $(basename "$tgz") ($(stat -c %s "$tgz") bytes)"

cd "$app"
sum() { sha256sum package.json package-lock.json; }
before=$(sum)
lock_sha=$(sha256sum package-lock.json | cut -d' ' -f1)
stamp=node_modules/.three-vite-lock.sha256
if [[ -f $stamp && $(cat "$stamp") == "$lock_sha" ]]; then
  say "npm ci: skipped (node_modules matches package-lock.json)"
else
  say "npm ci"
  npm ci --no-audit --no-fund --loglevel=error
  echo "$lock_sha" > "$stamp"
fi

say "npm install --no-save $(basename "$tgz")"
rm -rf node_modules/isovol
npm install --no-save --no-audit --no-fund --loglevel=error "$tgz"
[[ $(sum) == "$before" ]] || { echo "FAIL: installing the tarball changed package.json or package-lock.json" >&2; exit 1; }
grep -q '"node_modules/isovol"' package-lock.json && { echo "FAIL: package-lock.json lists isovol" >&2; exit 1; }
v=$(node -p "require('./node_modules/isovol/package.json').version")
say "isovol $v installed from the tarball; package.json and package-lock.json unchanged"

# The committed model is what the installed package makes from assets/bunny.off (a note only:
# a package change may legitimately change the bytes; rerun scripts/make-model.mjs then).
if node scripts/make-model.mjs "$app/.pack/bunny.glb" >/dev/null && cmp -s "$app/.pack/bunny.glb" public/bunny.glb; then
  say "public/bunny.glb: what the package makes from assets/bunny.off"
else
  say "note: public/bunny.glb differs from what this package makes (node scripts/make-model.mjs to refresh)"
fi

say "vite build"
npx --no-install vite build --logLevel warn
say "built dist/ ($(du -sh dist | cut -f1))"

say "end-to-end: ${E2E_BROWSERS:-chromium,firefox}"
t1=$SECONDS
bash scripts/test.sh
say "e2e passed in $((SECONDS - t1)) s (whole script $((SECONDS - t0)) s); screenshots in examples/three-vite/test-artifacts/"
