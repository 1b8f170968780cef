# A baked take (`isovol bake ... --report json`) played back by Blender's glTF importer: the
# volume of what Blender evaluates at every sample and halfway between, and its positions against
# the file's own base + weights·targets (decoded here from the GLB, independently of Blender and
# of isovol). Run by scripts/blender-check.sh:
#
#   blender -b --factory-startup --python scripts/blender-playback.py -- baked.glb report.json RATE
#
# Exits non-zero (after printing the table) when a check fails.
import json
import math
import struct
import sys

import bpy
import numpy as np

# Blender 3.4's glTF importer still says np.bool, which numpy 1.24 removed (Debian 12 ships 1.24):
# the alias it meant, so the import runs.
if 'bool' not in np.__dict__:
    np.bool = bool

# ---- the GLB, decoded here (JSON chunk + BIN, accessors incl. sparse) ------------------------

COMPONENT = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
WIDTH = {'SCALAR': 1, 'VEC2': 2, 'VEC3': 3, 'VEC4': 4, 'MAT4': 16}


def read_glb(path):
    data = open(path, 'rb').read()
    magic, version, length = struct.unpack_from('<4sII', data, 0)
    assert magic == b'glTF' and version == 2, f'{path}: not a GLB 2'
    gltf, bin_chunk, offset = None, b'', 12
    while offset < length:
        size, kind = struct.unpack_from('<II', data, offset)
        chunk = data[offset + 8:offset + 8 + size]
        if kind == 0x4E4F534A:
            gltf = json.loads(chunk)
        elif kind == 0x004E4942:
            bin_chunk = chunk
        offset += 8 + size
    return gltf, bin_chunk


def view_array(gltf, bin_chunk, view, byte_offset, dtype, count, width):
    """`count` elements of `width` components from a buffer view (strided or packed)."""
    v = gltf['bufferViews'][view]
    assert v.get('buffer', 0) == 0, 'one buffer (the BIN chunk)'
    item = np.dtype(dtype).itemsize * width
    stride = v.get('byteStride', item)
    start = v.get('byteOffset', 0) + byte_offset
    if stride == item:
        return np.frombuffer(bin_chunk, dtype=dtype, count=count * width, offset=start).reshape(count, width)
    return np.stack([np.frombuffer(bin_chunk, dtype=dtype, count=width, offset=start + i * stride) for i in range(count)])


def accessor(gltf, bin_chunk, index):
    """Accessor `index` as float64 rows (sparse substitutions applied; no view: zeros)."""
    a = gltf['accessors'][index]
    dtype, width, count = COMPONENT[a['componentType']], WIDTH[a['type']], a['count']
    assert not a.get('normalized', False), 'normalized accessors are not expected in a bake'
    if 'bufferView' in a:
        out = view_array(gltf, bin_chunk, a['bufferView'], a.get('byteOffset', 0), dtype, count, width).astype(np.float64)
    else:
        out = np.zeros((count, width))
    sparse = a.get('sparse')
    if sparse:
        n = sparse['count']
        ix = sparse['indices']
        rows = view_array(gltf, bin_chunk, ix['bufferView'], ix.get('byteOffset', 0), COMPONENT[ix['componentType']], n, 1)[:, 0]
        vals = sparse['values']
        out[rows.astype(np.int64)] = view_array(gltf, bin_chunk, vals['bufferView'], vals.get('byteOffset', 0), dtype, n, width)
    return out


def local_matrix(node):
    if 'matrix' in node:
        return np.array(node['matrix'], dtype=np.float64).reshape(4, 4).T
    x, y, z, w = node.get('rotation', [0, 0, 0, 1])
    sx, sy, sz = node.get('scale', [1, 1, 1])
    r = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
    m = np.eye(4)
    m[:3, :3] = r * np.array([sx, sy, sz])
    m[:3, 3] = node.get('translation', [0, 0, 0])
    return m


def drawn_nodes(gltf):
    """(node index, world matrix) of every node of the default scene that draws a mesh."""
    out = []

    def visit(n, parent):
        world = parent @ local_matrix(gltf['nodes'][n])
        if 'mesh' in gltf['nodes'][n]:
            out.append((n, world))
        for c in gltf['nodes'][n].get('children', []):
            visit(c, world)

    for n in gltf['scenes'][gltf.get('scene', 0)]['nodes']:
        visit(n, np.eye(4))
    return out


class Played:
    """What the file says a player draws: per drawn node, world positions at time t."""

    def __init__(self, path):
        self.gltf, self.bin = read_glb(path)
        g = self.gltf
        self.animation = g['animations'][-1]  # the bake appends its animation
        self.weights = {}
        for ch in self.animation['channels']:
            if ch['target']['path'] != 'weights':
                continue
            s = self.animation['samplers'][ch['sampler']]
            assert s.get('interpolation', 'LINEAR') == 'LINEAR', 'a LINEAR weights sampler'
            times = accessor(g, self.bin, s['input'])[:, 0]
            values = accessor(g, self.bin, s['output'])[:, 0].reshape(len(times), -1)
            self.weights[ch['target']['node']] = (times, values)
        self.nodes = {}
        for n, world in drawn_nodes(g):
            prims = []
            for p in g['meshes'][g['nodes'][n]['mesh']]['primitives']:
                base = accessor(g, self.bin, p['attributes']['POSITION'])
                targets = [accessor(g, self.bin, t['POSITION']) for t in p.get('targets', [])]
                used = np.unique(accessor(g, self.bin, p['indices'])[:, 0].astype(np.int64))
                prims.append((base, np.stack(targets) if targets else np.zeros((0,) + base.shape), used))
            self.nodes[n] = (world, prims)

    def weights_at(self, node, t):
        times, values = self.weights[node]
        return np.array([np.interp(t, times, values[:, k]) for k in range(values.shape[1])])

    def world_positions(self, node, t):
        """Base + Σ w·Δ, in the order Blender's importer lays the vertices out (each primitive's
        referenced vertices, ascending, primitives in order), in glTF world space."""
        world, prims = self.nodes[node]
        w = self.weights_at(node, t)
        local = np.concatenate([(base + np.tensordot(w, targets, axes=1))[used] for base, targets, used in prims])
        return local @ world[:3, :3].T + world[:3, 3]


# ---- Blender's side -------------------------------------------------------------------------

# Blender's importer turns glTF's Y-up into Z-up, (x, y, z) -> (x, -z, y): a rotation, so volumes
# are unchanged; its inverse takes Blender's world positions back to glTF space.
TO_GLTF = np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]])


def blender_mesh(obj, depsgraph):
    """Evaluated world positions (glTF axes) and triangles of `obj`, float64."""
    ev = obj.evaluated_get(depsgraph)
    me = ev.to_mesh()
    co = np.empty(len(me.vertices) * 3, dtype=np.float32)
    me.vertices.foreach_get('co', co)
    me.calc_loop_triangles()
    tris = np.empty(len(me.loop_triangles) * 3, dtype=np.int64)
    me.loop_triangles.foreach_get('vertices', tris)
    world = np.array([list(r) for r in ev.matrix_world], dtype=np.float64)
    ev.to_mesh_clear()
    p = co.astype(np.float64).reshape(-1, 3) @ world[:3, :3].T + world[:3, 3]
    return p @ TO_GLTF.T, tris.reshape(-1, 3), np.linalg.det(world[:3, :3])


def volume(p, tris, det):
    a, b, c = p[tris[:, 0]], p[tris[:, 1]], p[tris[:, 2]]
    v = float(np.sum(np.einsum('ij,ij->i', a, np.cross(b, c)))) / 6.0
    return -v if det < 0 else v  # a mirroring node turns the winding inside out


def main():
    args = sys.argv[sys.argv.index('--') + 1:]
    glb, report_path, rate = args[0], args[1], float(args[2])
    report = json.load(open(report_path))
    reference, blend_bound = report['referenceVolume'], report['worstBlendError']
    times = report['times']

    played = Played(glb)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    # Key times land on frames: the importer writes keyframes at time × the scene's fps.
    scene.render.fps, scene.render.fps_base = int(round(rate)), 1.0
    assert scene.render.fps == rate, f'integer rates only ({rate})'
    bpy.ops.import_scene.gltf(filepath=glb, merge_vertices=False)

    # Blender objects by node name; the baked animation made the active action on each.
    name = played.animation.get('name')
    objects = {}
    for n in played.nodes:
        node_name = played.gltf['nodes'][n]['name']
        obj = bpy.data.objects[node_name]
        keys = obj.data.shape_keys
        assert keys is not None and len(keys.key_blocks) == 1 + len(times), \
            f'{node_name}: {0 if keys is None else len(keys.key_blocks)} shape keys for {len(times)} samples (+ Basis)'
        for track in keys.animation_data.nla_tracks:
            if track.name == name:
                keys.animation_data.action = track.strips[0].action
        assert keys.animation_data.action is not None, f'{node_name}: no action for {name!r}'
        objects[n] = obj

    failures = []
    rows = []
    worst = {'sample': 0.0, 'blend': 0.0, 'position': 0.0}

    def check(t, kind):
        frame = t * rate
        whole = math.floor(frame)
        scene.frame_set(whole, subframe=frame - whole)  # refined samples fall between frames
        depsgraph = bpy.context.evaluated_depsgraph_get()
        total, diff, extent = 0.0, 0.0, 0.0
        for n, obj in objects.items():
            p, tris, det = blender_mesh(obj, depsgraph)
            expect = played.world_positions(n, np.float32(t))
            if p.shape != expect.shape:
                failures.append(f't = {t:.4f}: {obj.name} has {len(p)} vertices in Blender, {len(expect)} in the file')
                return
            total += volume(p, tris, det)
            diff = max(diff, float(np.max(np.abs(p - expect))))
            extent = max(extent, float(np.max(np.abs(expect))))
        error = abs(total - reference) / abs(reference)
        rows.append((t, kind, error, diff))
        worst[kind] = max(worst[kind], error)
        worst['position'] = max(worst['position'], diff)
        # f32 positions through a world matrix and f32 shape-key mixing: a few ulps of the extent.
        if diff > 16 * 2.0 ** -24 * max(extent, 1.0):
            failures.append(f't = {t:.4f}: Blender positions differ from base + weights·targets by {diff:.3e}')
        bound = 1e-6 if kind == 'sample' else blend_bound * 1.05 + 1e-7
        if not error <= bound:
            failures.append(f't = {t:.4f} ({kind}): Blender volume error {error:.3e} > {bound:.3e}')

    for i, t in enumerate(times):
        check(t, 'sample')
        if i + 1 < len(times):
            check(0.5 * (t + times[i + 1]), 'blend')

    print(f'{glb}: {len(times)} samples, reference volume {reference:.9e}, report worstBlendError {blend_bound:.3e}')
    # A short table: every stride-th row and the worst of each kind (every row was checked).
    stride = max(1, math.ceil(len(rows) / 8))
    shown = set(range(0, len(rows), stride)) | {len(rows) - 1}
    for kind in ('sample', 'blend'):
        shown.add(max((i for i, r in enumerate(rows) if r[1] == kind), key=lambda i: rows[i][2], default=0))
    shown |= {max(range(len(rows)), key=lambda i: rows[i][3])}
    print(f'{"time s":>9} {"kind":<7} {"volume error":>12} {"max |Δp|":>10}   ({len(shown)} of {len(rows)} rows)')
    for i in sorted(shown):
        t, kind, error, diff = rows[i]
        print(f'{t:9.4f} {kind:<7} {error:12.3e} {diff:10.3e}')
    print(f'worst: samples {worst["sample"]:.3e} (bound 1e-6), halfway {worst["blend"]:.3e} '
          f'(bound {blend_bound * 1.05 + 1e-7:.3e}), positions {worst["position"]:.3e}')
    if failures:
        print('FAILED:\n  ' + '\n  '.join(failures[:20]), file=sys.stderr)
        sys.exit(1)
    print('ok')


try:
    main()
except SystemExit:
    raise
except BaseException:
    import traceback

    traceback.print_exc()
    sys.exit(1)
