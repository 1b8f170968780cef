#!/usr/bin/env bash
# Puts real test meshes into data/meshes/ (gitignored; never commit them) for
# tests/real_meshes.rs. Idempotent: files already there are kept and not fetched again.
#
# Sources (package registries only, no other network access needed):
#   - Debian's libcgal-demo package, whose data.tar.gz holds CGAL's test meshes. They are
#     redistributed under CGAL's licence terms (several are classic scans, e.g. the Stanford
#     armadillo and bunny); used here only as local test data.
#   - npm's bunny@1.0.1 (Mikola Lysenko, public domain): the Stanford bunny as JS arrays,
#     converted to OFF with node.
#
# Requires apt-get and dpkg-deb (Debian/Ubuntu), tar, and npm + node for the bunny.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
dest=data/meshes
mkdir -p "$dest"

# Closed, consistently oriented meshes, plus a few that are deliberately not (holes, several
# shells, flipped faces, a point cloud) so validation is exercised on real defects too.
cgal_meshes=(
  armadillo.off bunny00.off elephant.off refined_elephant.off bear.off man.off knot1.off
  knot2.off rotor.off fandisk.off bones.off mpi.off
  elephant-with-holes.off blobby_3cc.off blobby-shuffled.off ChineseDragon-10kv.off
  sphere.ply sphere.stl pig.stl b9.ply
)

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

missing=()
for f in "${cgal_meshes[@]}"; do
  [[ -f "$dest/$f" ]] || missing+=("$f")
done

if ((${#missing[@]})); then
  echo "fetching libcgal-demo for: ${missing[*]}"
  # `apt-get download` installs nothing; the package lists are refreshed only if it fails
  # (e.g. a fresh container without lists).
  if ! (cd "$tmp" && apt-get download libcgal-demo >/dev/null 2>&1); then
    apt-get update >/dev/null
    (cd "$tmp" && apt-get download libcgal-demo >/dev/null)
  fi
  deb=$(ls "$tmp"/libcgal-demo_*.deb)
  dpkg-deb --fsys-tarfile "$deb" | tar -xO ./usr/share/doc/libcgal-dev/data.tar.gz >"$tmp/data.tar.gz"
  members=()
  for f in "${missing[@]}"; do members+=("data/meshes/$f"); done
  tar -xzf "$tmp/data.tar.gz" -C "$tmp" "${members[@]}"
  for f in "${missing[@]}"; do
    mv "$tmp/data/meshes/$f" "$dest/$f"
    echo "fetched $dest/$f ($(basename "$deb"))"
  done
fi

if [[ ! -f "$dest/stanford-bunny.off" ]]; then
  (cd "$tmp" && npm pack --silent bunny@1.0.1 >/dev/null)
  tar -xzf "$tmp/bunny-1.0.1.tgz" -C "$tmp"
  # The package exports `positions` ([x, y, z] arrays) and `cells` ([a, b, c] triangles).
  # Numbers are written back exactly as JavaScript prints them (shortest round-trip form).
  node -e '
    const { positions, cells } = require(process.argv[1]);
    const lines = ["OFF", `${positions.length} ${cells.length} 0`];
    for (const p of positions) lines.push(p.join(" "));
    for (const c of cells) lines.push(`${c.length} ${c.join(" ")}`);
    require("fs").writeFileSync(process.argv[2], lines.join("\n") + "\n");
  ' "$tmp/package/index.js" "$dest/stanford-bunny.off.tmp"
  mv "$dest/stanford-bunny.off.tmp" "$dest/stanford-bunny.off"
  echo "fetched $dest/stanford-bunny.off (npm bunny@1.0.1)"
fi

echo "data/meshes has $(ls "$dest" | wc -l) meshes"
