#!/usr/bin/env bash
# Baked takes played back by Blender (its glTF importer, shape keys and f-curves): a seam-split
# textured glb (js/test/glb.mjs's seamSplitScene: every face its own vertices, two textured
# materials, a scaled and mirrored node tree) baked by the CLI with a twist and the page's
# bounce, then checked by scripts/blender-playback.py at every sample and halfway between:
# the volume Blender evaluates against the report's reference and blend bound, and its positions
# against the file's own base + weights·targets. Exits 0 with "skipped" when Blender is missing
# (CI does not install it: too heavy); otherwise non-zero on a failed check.
#
#   bash scripts/blender-check.sh
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

if ! command -v blender >/dev/null; then
  echo "skipped: blender not installed"
  exit 0
fi

# Blender's glTF importer (and the check) run on numpy from Blender's Python.
if ! blender -b --factory-startup --python-exit-code 1 --python-expr 'import numpy' >/dev/null 2>&1; then
  echo "Blender's Python has no numpy, which its glTF importer needs (Debian: apt-get install python3-numpy)" >&2
  exit 1
fi

cargo build --release -p isovol-cli --quiet
isovol=${CARGO_TARGET_DIR:-$PWD/target}/release/isovol
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

node --input-type=module -e "
  import { writeFileSync } from 'node:fs';
  import { seamSplitScene } from './js/test/glb.mjs';
  writeFileSync(process.argv[1], seamSplitScene());
" "$tmp/scene.glb"

rate=30 # the bake's default; Blender's scene fps is set to it so samples land on frames
check() {
  local name=$1
  shift
  echo "== $name: isovol bake scene.glb $*"
  "$isovol" bake "$tmp/scene.glb" -o "$tmp/$name.glb" --rate "$rate" --report json "$@" >"$tmp/$name.json"
  # Blender's own chatter (import timings, the version banner) goes to a log shown on failure.
  if ! blender -b --factory-startup --python-exit-code 1 --python scripts/blender-playback.py -- \
    "$tmp/$name.glb" "$tmp/$name.json" "$rate" >"$tmp/$name.log" 2>&1; then
    cat "$tmp/$name.log" >&2
    echo "blender playback check failed: $name" >&2
    exit 1
  fi
  # The table and the verdict, without Blender's banner and importer chatter.
  sed -n '/samples, reference volume/,/^ok$/p' "$tmp/$name.log"
}

check twist --twist 0:60 --duration 1
check bounce --bounce
