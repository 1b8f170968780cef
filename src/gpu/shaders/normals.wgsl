// Unit vertex normals for rendering: the normalised sum of the incident faces' area-weighted
// normals.

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> x: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> tri: array<u32>;
@group(0) @binding(3) var<storage, read> inc_offset: array<u32>;
@group(0) @binding(4) var<storage, read> inc_face: array<u32>;
@group(0) @binding(5) var<storage, read_write> normals: array<vec4<f32>>;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let v = linear_id(gid, nwg);
    if (v >= params.vertices) {
        return;
    }
    var n = vec3<f32>(0.0);
    for (var e = inc_offset[v]; e < inc_offset[v + 1u]; e++) {
        let f = inc_face[e];
        let a = x[tri[3u * f]].xyz;
        n += cross(x[tri[3u * f + 1u]].xyz - a, x[tri[3u * f + 2u]].xyz - a);
    }
    let len = length(n);
    normals[v] = vec4<f32>(select(vec3<f32>(0.0, 0.0, 1.0), n / len, len > 0.0), 0.0);
}
