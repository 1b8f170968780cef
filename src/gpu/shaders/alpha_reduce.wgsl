// One level of a segmented reduction: each invocation sums one segment of at most 64
// consecutive inputs (in blocks of 8, then the block sums) and writes one output. On the first
// level the inputs are the chunk partials read through the node → partials list (`source`);
// the levels after it sum the previous level's outputs, until each node (α_n, and the volume
// after the last node) has one value. ⌈log₆₄ n⌉ levels for n partials per node; each level adds
// at most ~16 roundings, so the f32 error grows like log n, not like n as a serial sum's does.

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

const BLOCK: u32 = 8u;

fn value(e: u32) -> f32 {
    if (rp.gather == 1u) {
        return input[source[e]];
    }
    return input[e];
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let segment = linear_id(gid, nwg);
    if (segment >= rp.segments) {
        return;
    }
    let s = segments[segment];
    var total = 0.0;
    for (var b = 0u; b < s.y; b += BLOCK) {
        var block = 0.0;
        for (var t = b; t < min(b + BLOCK, s.y); t++) {
            block += value(s.x + t);
        }
        total += block;
    }
    output[rp.out_offset + segment] = total * rp.scale;
}
