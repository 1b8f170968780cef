// δ_n = ω⁻¹_n Σ_i λ_i r_i,n (the closed form), and the lattice update D_n[a] += δ_n.
// Nothing moves once a pass has reported a degenerate system.

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> alpha: array<f32>;
@group(0) @binding(2) var<storage, read> drag_rows: array<f32>;
@group(0) @binding(3) var<storage, read> winv: array<f32>;
@group(0) @binding(4) var<storage, read> state: State;
@group(0) @binding(5) var<storage, read_write> delta: array<f32>;
@group(0) @binding(6) var<storage, read_write> disp: array<vec4<f32>>;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let n = linear_id(gid, nwg);
    if (n >= params.nodes) {
        return;
    }
    var s = 0.0;
    if (state.status == 0u) {
        if (params.volume == 1u) {
            s += state.lambda[0] * alpha[n];
        }
        for (var k = 0u; k < params.drags; k++) {
            s += state.lambda[params.volume + k] * drag_rows[k * params.nodes + n];
        }
        s *= winv[n];
    }
    delta[n] = s;
    var d = disp[n];
    d[params.axis] += s;
    disp[n] = d;
}
