// One workgroup per chunk. The first `alpha_chunks` chunks hold at most WG inside vertices of
// one lattice cell: each writes its share of α = Bᵀ g / 6 for the cell's `slots` nodes. Every
// chunk (the rest hold up to WG vertices outside the lattice, which do not move) writes its share
// of the volume Σ x_a g / 6 over all vertices, by a tree reduction in workgroup memory. No
// atomics; the order is fixed. Partials stay unscaled; `alpha_reduce` sums them and divides by 6.

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> chunks: array<vec2<u32>>;   // (first vertex, count)
@group(0) @binding(2) var<storage, read> vweights: array<f32>;
@group(0) @binding(3) var<storage, read> g: array<f32>;
@group(0) @binding(4) var<storage, read> x: array<vec4<f32>>;
// α partials (chunk * slots + slot) for the inside chunks, then one volume partial per chunk
// from `vol_base` on.
@group(0) @binding(5) var<storage, read_write> partial: array<f32>;

var<workgroup> wg_g: array<f32, WG>;
var<workgroup> wg_w: array<f32, WG * MAX_STRIDE>;
var<workgroup> wg_sum: array<f32, WG>;

@compute @workgroup_size(WG)
fn main(@builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>,
        @builtin(num_workgroups) nwg: vec3<u32>) {
    let chunk = wid.x + wid.y * nwg.x;
    let t = lid.x;
    var first = 0u;
    var count = 0u;
    if (chunk < params.chunks) {
        first = chunks[chunk].x;
        count = chunks[chunk].y;
    }
    let weighted = chunk < params.alpha_chunks && params.mode == 0u;
    let stride = weight_stride(params);
    var gv = 0.0;
    if (t < count) {
        let v = first + t;
        gv = g[v];
        if (weighted) {
            for (var s = 0u; s < stride; s++) {
                wg_w[t * MAX_STRIDE + s] = vweights[v * stride + s];
            }
        }
        wg_sum[t] = x[v][params.axis] * gv;
    } else {
        wg_sum[t] = 0.0;
    }
    wg_g[t] = gv;
    workgroupBarrier();
    for (var h = WG / 2u; h > 0u; h = h >> 1u) {
        if (t < h) {
            wg_sum[t] += wg_sum[t + h];
        }
        workgroupBarrier();
    }
    if (chunk >= params.chunks) {
        return;
    }
    if (t == 0u) {
        partial[params.vol_base + chunk] = wg_sum[0];
    }
    if (!weighted) {
        return;
    }
    for (var s = t; s < params.slots; s += WG) {
        let i = s % params.ou;
        let j = (s / params.ou) % params.ov;
        let k = s / (params.ou * params.ov);
        var acc = 0.0;
        for (var q = 0u; q < count; q++) {
            let w = &wg_w;
            acc += wg_g[q] * (*w)[q * MAX_STRIDE + i] * (*w)[q * MAX_STRIDE + params.ou + j]
                * (*w)[q * MAX_STRIDE + params.ou + params.ov + k];
        }
        partial[chunk * params.slots + s] = acc;
    }
}
