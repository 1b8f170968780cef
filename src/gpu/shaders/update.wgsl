// x_a += Σ δ_ijk B_i B_j B_k for the inside vertices.

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> vbase: array<u32>;
@group(0) @binding(2) var<storage, read> vweights: array<f32>;
@group(0) @binding(3) var<storage, read> delta: array<f32>;
@group(0) @binding(4) var<storage, read_write> x: array<vec4<f32>>;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let v = linear_id(gid, nwg);
    if (v >= params.inside) {
        return;
    }
    let stride = weight_stride(params);
    let w0 = v * stride;
    let b = vbase[v];
    var sum = 0.0;
    for (var k = 0u; k < params.ow; k++) {
        let wk = vweights[w0 + params.ou + params.ov + k];
        for (var j = 0u; j < params.ov; j++) {
            let row = b + j * params.nu + k * params.nu * params.nv;
            var r = 0.0;
            for (var i = 0u; i < params.ou; i++) {
                r += delta[row + i] * vweights[w0 + i];
            }
            sum += r * wk * vweights[w0 + params.ou + j];
        }
    }
    var p = x[v];
    p[params.axis] += sum;
    if (v == params.fault_vertex) {
        p[params.axis] += params.fault_offset;
    }
    x[v] = p;
}
