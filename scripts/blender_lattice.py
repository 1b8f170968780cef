"""Times Blender's Lattice modifier on the job `isovol bench` times; run by scripts/bench-blender.sh.

Run with the bpy module (pip's `bpy`, Blender as a Python module), pinned to one core:

    taskset -c 0 .venv-blender/bin/python scripts/blender_lattice.py --mesh M.off --subdivide 2 \
        --rest R.lattice.json --lattice L.lattice.json --check plain.obj --frames 7 --json out.json

The job: the OFF mesh after N midpoint (1-to-4) subdivisions, exactly as isovol's
`subdivide_midpoint` builds it (same vertex numbering), deformed by a 10x10x10 cubic B-spline
lattice carrying isovol's bench deformation (squash 0.7 + twist 60 deg about z). Both lattices come
from isovol as `.lattice.json` files (world-space control points, node (i,j,k) at index
i + nu*(j + nv*k)): `--rest` the fitted rest lattice, `--lattice` the deformed one.

How the two lattices line up. isovol's lattice uses uniform knots on its box: the rest control
points sit at the Greville abscissae, a uniform grid that reaches one knot spacing *outside* the
box (for 10 points, at (i-1)/7 of the box size), and a vertex at box parameter t uses the four
points around it with uniform cubic B-spline weights. Blender's B-spline lattice (KEY_BSPLINE) has
its rest points on a uniform grid spanning the lattice object, and a vertex at grid coordinate
u uses points floor(u)-1 .. floor(u)+2 with the same uniform cubic weights, displacing the vertex
by the weighted sum of (deformed - rest). So rather than fitting Blender's lattice to isovol's box,
we place the Blender lattice object so that its rest grid *is* isovol's rest grid; then every
control point, every weight and the resulting positions agree (Blender in float32), and `--check`
measures the difference against isovol's own plain-FFD output. (Blender's usual setup, a lattice
fitted to the mesh's box with its outer points on the box faces, would give a different field for
the same points.) The two could differ only outside isovol's box, where Blender clamps the point
indices; the fitted box (5% margin) holds the whole mesh.

What is timed: per frame, one control point moves a little (so nothing can be reused), then
`depsgraph.update()` re-evaluates the mesh object, i.e. runs its modifier stack (only the Lattice
modifier). We record the wall time of that update and the modifier's own `execution_time` (the
number Blender's modifier timing shows), and check after every frame that the evaluated positions
changed. Frame 0 is a warm-up and is dropped. Blender recomputes the per-vertex weights every
evaluation; isovol precomputes them once (its setup time, not part of its per-frame ms).
"""

import argparse
import json
import statistics
import sys
import time

import bpy
import mathutils
import numpy as np


def read_off(path):
    """Vertices (n, 3) float64 and triangles (m, 3) int64 of an OFF file; polygons are
    fan-triangulated as isovol does; comments run from '#' to the end of the line."""
    with open(path) as f:
        tokens = [t for line in f for t in line.split("#", 1)[0].split()]
    if not tokens or not tokens[0].endswith("OFF"):
        sys.exit(f"{path}: not an OFF file")
    # Keywords like COFF/NOFF add per-vertex data we do not parse; refuse rather than misread.
    if tokens[0] != "OFF":
        sys.exit(f"{path}: only plain OFF is supported, not {tokens[0]}")
    nv, nf = int(tokens[1]), int(tokens[2])
    pos = 4
    verts = np.array(tokens[pos : pos + 3 * nv], dtype=np.float64).reshape(nv, 3)
    pos += 3 * nv
    tris = []
    for _ in range(nf):
        k = int(tokens[pos])
        poly = [int(t) for t in tokens[pos + 1 : pos + 1 + k]]
        pos += 1 + k
        tris.extend((poly[0], poly[i], poly[i + 1]) for i in range(1, k - 1))
    return verts, np.array(tris, dtype=np.int64).reshape(-1, 3)


def subdivide_midpoint(verts, tris):
    """One 1-to-4 midpoint subdivision with isovol's numbering: each edge's midpoint is one new
    vertex shared by both faces, numbered in order of first use (faces in order, edges ab, bc, ca);
    triangle (a,b,c) becomes (a,ab,ca), (ab,b,bc), (ca,bc,c), (ab,bc,ca)."""
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    edges = np.stack([np.stack([a, b], 1), np.stack([b, c], 1), np.stack([c, a], 1)], 1)
    edges = np.sort(edges.reshape(-1, 2), axis=1)  # row 3f+e: face f, edge e
    keys = edges[:, 0] * len(verts) + edges[:, 1]
    uniq, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    rank = np.empty(len(uniq), dtype=np.int64)
    rank[np.argsort(first)] = np.arange(len(uniq))  # unique edge -> order of first use
    mid_ids = len(verts) + rank[inverse].reshape(-1, 3)
    ends = edges[np.sort(first)]
    new_verts = np.concatenate([verts, 0.5 * (verts[ends[:, 0]] + verts[ends[:, 1]])])
    ab, bc, ca = mid_ids[:, 0], mid_ids[:, 1], mid_ids[:, 2]
    new_tris = np.stack(
        [np.stack(t, 1) for t in ([a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca])], 1
    ).reshape(-1, 3)
    return new_verts, new_tris


def read_obj_vertices(path):
    rows = [l.split()[1:4] for l in open(path) if l.startswith("v ")]
    return np.array(rows, dtype=np.float64)


def load_lattice(path):
    with open(path) as f:
        lat = json.load(f)
    if lat["basis"] != "bspline" or lat["degree"] != [3, 3, 3] or lat.get("knots", "uniform") != "uniform":
        sys.exit(f"{path}: need a uniform cubic B-spline lattice (Blender's KEY_BSPLINE)")
    return lat


def make_mesh(verts, tris):
    me = bpy.data.meshes.new("mesh")
    me.vertices.add(len(verts))
    me.vertices.foreach_set("co", verts.astype(np.float32).ravel())
    me.loops.add(tris.size)
    me.loops.foreach_set("vertex_index", tris.astype(np.int32).ravel())
    me.polygons.add(len(tris))
    me.polygons.foreach_set("loop_start", np.arange(0, tris.size, 3, dtype=np.int32))
    me.update()
    return me


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mesh", required=True)
    ap.add_argument("--subdivide", type=int, default=2)
    ap.add_argument("--rest", required=True, help="isovol's fitted rest lattice (.lattice.json)")
    ap.add_argument("--lattice", required=True, help="isovol's deformed lattice (.lattice.json)")
    ap.add_argument("--check", help="isovol's plain-FFD output (.obj) of the unsubdivided mesh")
    ap.add_argument("--frames", type=int, default=7)
    ap.add_argument("--json", required=True, help="write the results here")
    args = ap.parse_args()

    verts, tris = read_off(args.mesh)
    for _ in range(args.subdivide):
        verts, tris = subdivide_midpoint(verts, tris)
    rest, deformed = load_lattice(args.rest), load_lattice(args.lattice)
    dims = rest["dims"]
    if deformed["dims"] != dims or deformed["frame"] != rest["frame"]:
        sys.exit("--rest and --lattice are not the same lattice")
    nu, nv, nw = dims

    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.threads_mode = "FIXED"
    scene.render.threads = 1  # render setting; the one core itself comes from taskset

    obj = bpy.data.objects.new("mesh", make_mesh(verts, tris))  # world matrix = identity
    scene.collection.objects.link(obj)
    lat = bpy.data.lattices.new("lattice")
    lat.points_u, lat.points_v, lat.points_w = nu, nv, nw
    for axis in "uvw":
        setattr(lat, f"interpolation_type_{axis}", "KEY_BSPLINE")
    lat.use_outside = False
    lat_obj = bpy.data.objects.new("lattice", lat)
    scene.collection.objects.link(lat_obj)

    # Blender's rest grid in the lattice object's local space (point.co is the undeformed grid,
    # u fastest: index u + nu*(v + nv*w), the same order as isovol's nodes).
    blender_rest = np.array([p.co for p in lat.points], dtype=np.float64)
    # isovol's rest points in its box coordinates q = axes . (p - origin).
    frame = rest["frame"]
    origin, axes = np.array(frame["origin"]), np.array(frame["axes"])  # axes: rows
    q = (np.array(rest["points"]) - origin) @ axes.T
    idx = np.stack(np.unravel_index(np.arange(nu * nv * nw), (nw, nv, nu))[::-1])  # (i, j, k) per index
    # Both grids are uniform in each axis: q_a = q0_a + i_a * h_a, b_a = f_a + i_a * d_a.
    q0, b0 = q[0], blender_rest[0]
    h = np.array([(q[-1, a] - q0[a]) / (dims[a] - 1) for a in range(3)])
    d = np.array([(blender_rest[-1, a] - b0[a]) / (dims[a] - 1) for a in range(3)])
    span = h * (np.array(dims) - 1)
    for name, grid, g0, step in (("isovol", q, q0, h), ("Blender", blender_rest, b0, d)):
        err = np.abs(grid - (g0 + idx.T * step)).max()
        if err > 1e-6 * span.max():
            sys.exit(f"{name}'s rest lattice is not a uniform grid in u-fastest order ({err:g})")
    # Lattice object matrix: Blender local b -> world, mapping Blender's rest grid onto isovol's.
    scale = h / d
    m = np.eye(4)
    m[:3, :3] = axes.T * scale  # column a = axes[a] * scale[a]
    m[:3, 3] = origin + axes.T @ (q0 - b0 * scale)
    # Through mathutils.Matrix, which reads rows (a bare nested list would be read as columns).
    lat_obj.matrix_world = mathutils.Matrix(m.tolist())
    # Deformed points, from world into the lattice object's local space.
    inv = np.linalg.inv(m)
    world = np.array(deformed["points"])
    local = world @ inv[:3, :3].T + inv[:3, 3]
    for p, co in zip(lat.points, local):
        p.co_deform = co.tolist()

    mod = obj.modifiers.new("Lattice", "LATTICE")
    mod.object = lat_obj
    depsgraph = bpy.context.evaluated_depsgraph_get()

    def evaluated_positions():
        # The evaluated object's mesh is the modifier's output (the same as to_mesh(), without
        # the copy).
        me = obj.evaluated_get(depsgraph).data
        out = np.empty(len(me.vertices) * 3, dtype=np.float32)
        me.vertices.foreach_get("co", out)
        return out.reshape(-1, 3)

    # The job itself, before any timing: the evaluated mesh against isovol's plain FFD.
    pos = evaluated_positions()
    diag = float(np.linalg.norm(verts.max(0) - verts.min(0)))
    result = {
        "blender": bpy.app.version_string,
        "vertices": len(verts),
        "faces": len(tris),
        "max_rest_displacement_over_diag": float(np.abs(pos - verts).max()) / diag,
    }
    if args.check:
        ref = read_obj_vertices(args.check)
        result["max_diff_vs_isovol_over_diag"] = float(np.abs(pos[: len(ref)] - ref).max()) / diag

    # Timed frames: nudge the centre control point by 1e-3 of a cell, alternating sign.
    centre = lat.points[nu // 2 + nu * (nv // 2 + nv * (nw // 2))]
    base = centre.co_deform.copy()
    update_ms, modifier_ms = [], []
    for f in range(args.frames + 1):
        c = base.copy()
        c.x += (1e-3 if f % 2 == 0 else -1e-3) * d[0]
        centre.co_deform = c
        t = time.perf_counter()
        depsgraph.update()
        update_ms.append((time.perf_counter() - t) * 1e3)
        modifier_ms.append(obj.evaluated_get(depsgraph).modifiers["Lattice"].execution_time * 1e3)
        new = evaluated_positions()
        if np.array_equal(new, pos):
            sys.exit(f"frame {f}: the evaluated positions did not change; the modifier did not run")
        pos = new
    del update_ms[0], modifier_ms[0]  # warm-up
    for name, v in (("update", update_ms), ("modifier", modifier_ms)):
        result[f"{name}_median_ms"] = statistics.median(v)
        result[f"{name}_min_ms"] = min(v)
        result[f"{name}_ms"] = v
    with open(args.json, "w") as f:
        json.dump(result, f, indent=1)


main()
