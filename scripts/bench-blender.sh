#!/usr/bin/env bash
# Blender's Lattice modifier against isovol on the same job, one core each, in the same run.
#
# The job is `isovol bench`'s: MESH after N midpoint (1-to-4) subdivisions (armadillo ×2 = 416K
# vertices), a 10x10x10 uniform cubic B-spline lattice fitted around it, squash 0.7 + twist 60°
# about z. Blender (the bpy module from PyPI) gets the very same control net, taken from isovol's
# lattice files (see scripts/blender_lattice.py), and the script checks that Blender's output
# matches isovol's plain FFD. Rows of the table:
#   - Blender Lattice modifier (KEY_BSPLINE, 10³): the modifier's own execution time per frame;
#   - isovol plain FFD: the same deformation, no volume care (`ffd_ms` of `isovol bench`);
#   - isovol exact frame: plain FFD + the three (x, y, z) volume-correcting passes (`frame_ms`).
#
# Usage: scripts/bench-blender.sh [--mesh PATH] [--subdivide N] [--frames F]
#   --mesh       OFF mesh (default data/meshes/armadillo.off, see scripts/fetch-meshes.sh)
#   --subdivide  midpoint subdivisions (default 2)
#   --frames     timed frames per case, after one warm-up (default 7)
# Environment: ISOVOL, the isovol binary (default target/release/isovol: `cargo build --release`).
#
# Needs python3.11 and taskset. The first run creates .venv-blender/ (bpy 5.0.1 and numpy<2 from
# PyPI, ~400 MB; the only network access); later runs reuse it.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
mesh=$root/data/meshes/armadillo.off
subdivide=2
frames=7
while [[ $# -gt 0 ]]; do
  case $1 in
    --mesh) mesh=$2; shift 2 ;;
    --subdivide) subdivide=$2; shift 2 ;;
    --frames) frames=$2; shift 2 ;;
    -h | --help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "unknown option $1 (try --help)" >&2; exit 2 ;;
  esac
done
[[ $subdivide =~ ^[0-9]+$ && $frames =~ ^[1-9][0-9]*$ ]] ||
  { echo "--subdivide takes a count >= 0, --frames a count >= 1" >&2; exit 2; }
isovol=${ISOVOL:-$root/target/release/isovol}

die() { echo "bench-blender: $*" >&2; exit 1; }
command -v python3.11 >/dev/null || die "python3.11 is not on PATH (bpy 5.0.1 needs CPython 3.11)"
command -v taskset >/dev/null || die "taskset is missing (util-linux)"
[[ -f $mesh ]] || die "no mesh at $mesh (scripts/fetch-meshes.sh puts armadillo.off there)"
[[ -x $isovol ]] || die "no isovol binary at $isovol (run cargo build --release, or set ISOVOL)"

# The venv, made once: kept when it already has the pinned versions (checked without importing
# bpy, which takes a second).
venv=$root/.venv-blender
py=$venv/bin/python
if ! "$py" -c 'import importlib.metadata as m, sys
sys.exit(not (m.version("bpy") == "5.0.1" and m.version("numpy").startswith("1.")))' 2>/dev/null; then
  echo "==> creating $venv (Python 3.11) and installing bpy==5.0.1, numpy<2 from PyPI;" \
    "the bpy wheel is ~370 MB" >&2
  python3.11 -m venv "$venv"
  "$py" -m pip install --progress-bar on "bpy==5.0.1" "numpy<2" >&2
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# isovol's lattices as files: the fitted rest lattice and the bench deformation (the same fit
# `isovol bench` makes: 10³, 5% margin, uniform knots; subdividing keeps the bounding box). The
# plain-FFD output of the unsubdivided mesh is the reference Blender's result is checked against.
"$isovol" deform "$mesh" --dims 10 --preserve none \
  --save-lattice "$tmp/rest.lattice.json" -o "$tmp/rest.obj" >/dev/null
"$isovol" deform "$mesh" --dims 10 --twist 60 --squash 0.7 --preserve none \
  --save-lattice "$tmp/plain.lattice.json" -o "$tmp/plain.obj" >/dev/null

echo "==> Blender: taskset -c 0 python scripts/blender_lattice.py (subdivide $subdivide, $frames frames)" >&2
taskset -c 0 "$py" "$root/scripts/blender_lattice.py" --mesh "$mesh" --subdivide "$subdivide" \
  --rest "$tmp/rest.lattice.json" --lattice "$tmp/plain.lattice.json" --check "$tmp/plain.obj" \
  --frames "$frames" --json "$tmp/blender.json" >"$tmp/blender.log" 2>&1 ||
  { cat "$tmp/blender.log" >&2; die "the Blender script failed"; }

# isovol: `isovol bench` writes medians only, so for a median *and* a minimum over frames it runs
# F times with one timed frame each (after its own warm-up frame); the tiny icosphere it always
# benches is ignored. isovol is single-threaded; --threads is passed if a build offers it.
threads=()
if "$isovol" bench --help | grep -q -- '--threads'; then threads=(--threads 1); fi
echo "==> isovol: $frames x taskset -c 0 isovol bench --mesh ... --subdivide $subdivide --frames 1" >&2
for ((r = 0; r < frames; r++)); do
  taskset -c 0 "$isovol" bench --vertices 2562 --mesh "$mesh" --subdivide "$subdivide" \
    --frames 1 --no-baseline "${threads[@]}" --json "$tmp/isovol-$r.json" >/dev/null
done

machine=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
"$py" - "$tmp" "$frames" "$machine" "$("$isovol" --version)" <<'EOF'
import json, statistics, sys
tmp, frames, machine, version = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
b = json.load(open(f"{tmp}/blender.json"))
# The last row is the real mesh (subdivided when N > 0).
runs = [json.load(open(f"{tmp}/isovol-{r}.json"))[-1] for r in range(frames)]
n = runs[0]["vertices"]
if n != b["vertices"]:
    sys.exit(f"vertex counts differ: isovol {n}, Blender {b['vertices']}")
base = b["modifier_median_ms"]
rows = [
    ("Blender Lattice modifier (KEY_BSPLINE, 10³)", b["modifier_ms"]),
    ("isovol plain FFD", [r["ffd_ms"] for r in runs]),
    ("isovol exact frame (plain FFD + xyz volume correction)", [r["frame_ms"] for r in runs]),
]
print(f"Blender {b['blender']} (bpy) vs {version}, one core each (taskset -c 0), {machine}; "
      f"{runs[0]['name']}, 10x10x10 cubic B-spline lattice, squash 0.7 + twist 60°, "
      f"{frames} frames after a warm-up\n")
print("| | vertices | median ms | min ms | ratio to Blender |")
print("|---|---:|---:|---:|---:|")
for name, t in rows:
    med = statistics.median(t)
    print(f"| {name} | {n:,} | {med:.1f} | {min(t):.1f} | {med / base:.2f} |")
print(f"\nBlender's depsgraph.update() per frame (the modifier plus evaluation overhead): median "
      f"{b['update_median_ms']:.1f} ms. isovol's one-time setup (precomputed per-vertex weights, "
      f"not in its per-frame times): {statistics.median(r['setup_ms'] for r in runs):.0f} ms.")
print(f"Same deformation: Blender's output vs isovol's plain FFD differ by at most "
      f"{b['max_diff_vs_isovol_over_diag']:.1e} of the bounding-box diagonal (Blender is float32; "
      f"the vertices move by up to {b['max_rest_displacement_over_diag']:.1e}).")
EOF
