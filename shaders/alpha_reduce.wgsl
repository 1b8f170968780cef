// α_n = (Σ of the chunk partials that touch node n) / 6, over a precomputed node → partials list.

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> node_offset: array<u32>;
@group(0) @binding(2) var<storage, read> node_source: array<u32>;
@group(0) @binding(3) var<storage, read> partial: array<f32>;
@group(0) @binding(4) var<storage, read_write> alpha: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let n = linear_id(gid, nwg);
    if (n >= params.nodes) {
        return;
    }
    var sum = 0.0;
    for (var e = node_offset[n]; e < node_offset[n + 1u]; e++) {
        sum += partial[node_source[e]];
    }
    alpha[n] = sum / 6.0;
}
