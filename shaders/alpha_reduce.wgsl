// One level of a segmented pairwise reduction: each workgroup sums one segment of at most 64
// consecutive inputs by a tree in workgroup memory and writes one output. On the first level
// the inputs are the chunk partials read through the node → partials list (`source`); the
// levels after it sum the previous level's outputs, until each node (α_n, and the volume after
// the last node) has one value. Depth ⌈log₆₄ n⌉ levels for n partials per node, and the f32
// rounding error grows like log₂ n, not like n as a serial sum's does.

struct ReduceParams {
    segments: u32,
    gather: u32,      // 1: inputs are input[source[e]]; 0: input[e]
    out_offset: u32,
    scale: f32,       // 1/6 on the last level (α = Bᵀg / 6, V = Σ x g / 6), 1 before it
}

@group(0) @binding(0) var<uniform> rp: ReduceParams;
@group(0) @binding(1) var<storage, read> segments: array<vec2<u32>>;   // (first input, count)
@group(0) @binding(2) var<storage, read> source: array<u32>;
@group(0) @binding(3) var<storage, read> input: array<f32>;
@group(0) @binding(4) var<storage, read_write> output: array<f32>;

var<workgroup> wg_sum: array<f32, 64>;

@compute @workgroup_size(64)
fn main(@builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>,
        @builtin(num_workgroups) nwg: vec3<u32>) {
    let segment = wid.x + wid.y * nwg.x;
    let t = lid.x;
    var value = 0.0;
    if (segment < rp.segments) {
        let s = segments[segment];
        if (t < s.y) {
            let e = s.x + t;
            if (rp.gather == 1u) {
                value = input[source[e]];
            } else {
                value = input[e];
            }
        }
    }
    wg_sum[t] = value;
    workgroupBarrier();
    for (var h = 32u; h > 0u; h = h >> 1u) {
        if (t < h) {
            wg_sum[t] += wg_sum[t + h];
        }
        workgroupBarrier();
    }
    if (t == 0u && segment < rp.segments) {
        output[rp.out_offset + segment] = wg_sum[0] * rp.scale;
    }
}
