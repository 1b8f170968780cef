// g_v = Σ_{f∋v} N_{f,a}: the pass axis' component of the area-weighted vertex normal, gathered
// over each vertex's incident faces (no atomics: each vertex sums its own faces in a fixed order).
// Every vertex, not only those inside the lattice: a vertex outside does not move, but its term
// x_a g_v of the volume changes when a neighbour inside moves (its g does).

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> x: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> tri: array<u32>;
@group(0) @binding(3) var<storage, read> inc_offset: array<u32>;
@group(0) @binding(4) var<storage, read> inc_face: array<u32>;
@group(0) @binding(5) var<storage, read_write> g: array<f32>;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let v = linear_id(gid, nwg);
    if (v >= params.vertices) {
        return;
    }
    let b = (params.axis + 1u) % 3u;
    let c = (params.axis + 2u) % 3u;
    var sum = 0.0;
    for (var e = inc_offset[v]; e < inc_offset[v + 1u]; e++) {
        let f = inc_face[e];
        let pl = x[tri[3u * f]];
        let pm = x[tri[3u * f + 1u]];
        let pn = x[tri[3u * f + 2u]];
        let e1b = pm[b] - pl[b];
        let e1c = pm[c] - pl[c];
        let e2b = pn[b] - pl[b];
        let e2c = pn[c] - pl[c];
        sum += e1b * e2c - e1c * e2b;
    }
    g[v] = sum;
}
