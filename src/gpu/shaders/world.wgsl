// The frame's outputs for drawing, in the mesh's own vertex order and world space: positions
// as the rest position plus the rotated displacement (vertices outside the lattice keep their
// rest position bit for bit), unit normals rotated (and mirrored back for a left-handed frame).
// Packed as three f32 per vertex, so the buffers bind as `float32x3` vertex attributes.

struct World {
    // Columns of the lattice frame's local → world rotation.
    c0: vec4<f32>,
    c1: vec4<f32>,
    c2: vec4<f32>,
    // det(axes) = ±1.
    orientation: f32,
    _pad0: f32,
    _pad1: f32,
    _pad2: f32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<uniform> world: World;
@group(0) @binding(2) var<storage, read> order: array<u32>;
@group(0) @binding(3) var<storage, read> rest_world: array<f32>;
@group(0) @binding(4) var<storage, read> rest: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> x: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read> normals: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read_write> out_positions: array<f32>;
@group(0) @binding(8) var<storage, read_write> out_normals: array<f32>;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let v = linear_id(gid, nwg);
    if (v >= params.vertices) {
        return;
    }
    let r = mat3x3<f32>(world.c0.xyz, world.c1.xyz, world.c2.xyz);
    let o = order[v];
    var p = vec3<f32>(rest_world[3u * o], rest_world[3u * o + 1u], rest_world[3u * o + 2u]);
    if (v < params.inside) {
        p += r * (x[v].xyz - rest[v].xyz);
    }
    let n = r * (normals[v].xyz * world.orientation);
    out_positions[3u * o] = p.x;
    out_positions[3u * o + 1u] = p.y;
    out_positions[3u * o + 2u] = p.z;
    out_normals[3u * o] = n.x;
    out_normals[3u * o + 1u] = n.y;
    out_normals[3u * o + 2u] = n.z;
}
