// One workgroup: the current volume (reduced by `alpha_reduce` into the slot after the last
// node's α), the Gram matrix of the constraint rows (α and the drag rows b_k) under the inverse
// weights, their right-hand sides, and the Lagrange multipliers by a Cholesky solve that reports
// the first dependent row.

@group(0) @binding(0) var<uniform> params: Params;
// α per node, then the volume at index `nodes`.
@group(0) @binding(1) var<storage, read> alpha: array<f32>;
@group(0) @binding(2) var<storage, read> winv: array<f32>;
@group(0) @binding(3) var<storage, read> drag_rows: array<f32>;
// Per drag, two entries: (target.xyz, 0), (w0, w1, w2, 0).
@group(0) @binding(4) var<storage, read> drag_info: array<vec4<f32>>;
// Per drag: (v0, v1, v2, count) — the source's working vertex ids.
@group(0) @binding(5) var<storage, read> drag_ids: array<vec4<u32>>;
@group(0) @binding(6) var<storage, read> x: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read_write> state: State;

const SOLVE_WG: u32 = 256u;
// A row whose remaining pivot is below this fraction of its squared norm depends on the rows
// before it (f32: sin² of its angle to their span below 1e-6).
const DEPENDENCE: f32 = 1e-6;

var<workgroup> red: array<f32, 256>;
var<workgroup> gram: array<f32, MAX_ROWS * MAX_ROWS>;

fn reduce(t: u32, value: f32) -> f32 {
    red[t] = value;
    workgroupBarrier();
    for (var h = SOLVE_WG / 2u; h > 0u; h = h >> 1u) {
        if (t < h) {
            red[t] += red[t + h];
        }
        workgroupBarrier();
    }
    let r = red[0];
    workgroupBarrier();
    return r;
}

fn row(i: u32, n: u32) -> f32 {
    if (params.volume == 1u && i == 0u) {
        return alpha[n];
    }
    return drag_rows[(i - params.volume) * params.nodes + n];
}

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_id) lid: vec3<u32>) {
    let t = lid.x;
    let v = alpha[params.nodes];
    if (params.mode != 0u) {
        if (t == 0u) {
            if (params.mode == 1u) {
                state.v_final = v;
            } else {
                state.v_plain = v;
            }
        }
        return;
    }
    if (t == 0u && params.volume == 1u) {
        state.v_now = v;
        state.pass_volume[params.pass_index] = v;
        if (params.first_volume == 1u) {
            state.v_plain = v;
        }
    }
    let rows = params.volume + params.drags;
    for (var i = 0u; i < rows; i++) {
        for (var j = 0u; j <= i; j++) {
            var acc = 0.0;
            for (var n = t; n < params.nodes; n += SOLVE_WG) {
                acc += winv[n] * row(i, n) * row(j, n);
            }
            let r = reduce(t, acc);
            if (t == 0u) {
                gram[i * MAX_ROWS + j] = r;
                gram[j * MAX_ROWS + i] = r;
            }
        }
    }
    workgroupBarrier();
    if (t != 0u || state.status != 0u) {
        return;
    }
    var rhs: array<f32, MAX_ROWS>;
    if (params.volume == 1u) {
        rhs[0] = (state.v_ref - v) / f32(params.passes_left);
        state.sum_alpha2[params.pass_index] = gram[0];
    }
    for (var k = 0u; k < params.drags; k++) {
        let tgt = drag_info[2u * k];
        let w = drag_info[2u * k + 1u];
        let ids = drag_ids[k];
        var current = 0.0;
        for (var q = 0u; q < ids.w; q++) {
            current += w[q] * x[ids[q]][params.axis];
        }
        rhs[params.volume + k] = tgt[params.axis] - current;
    }
    // Cholesky G = L Lᵀ in the given row order.
    var l: array<f32, MAX_ROWS * MAX_ROWS>;
    for (var i = 0u; i < rows; i++) {
        let gii = gram[i * MAX_ROWS + i];
        if (!(gii > 0.0)) {
            state.status = select(2u, 1u, params.volume == 1u && i == 0u);
            state.status_row = i;
            state.status_pass = params.pass_index;
            return;
        }
        for (var j = 0u; j <= i; j++) {
            var sum = gram[i * MAX_ROWS + j];
            for (var p = 0u; p < j; p++) {
                sum -= l[i * MAX_ROWS + p] * l[j * MAX_ROWS + p];
            }
            if (i == j) {
                if (sum <= DEPENDENCE * gii) {
                    state.status = 3u;
                    state.status_row = i;
                    state.status_pass = params.pass_index;
                    return;
                }
                l[i * MAX_ROWS + i] = sqrt(sum);
            } else {
                l[i * MAX_ROWS + j] = sum / l[j * MAX_ROWS + j];
            }
        }
    }
    var y: array<f32, MAX_ROWS>;
    for (var i = 0u; i < rows; i++) {
        var sum = rhs[i];
        for (var p = 0u; p < i; p++) {
            sum -= l[i * MAX_ROWS + p] * y[p];
        }
        y[i] = sum / l[i * MAX_ROWS + i];
    }
    for (var ii = 0u; ii < rows; ii++) {
        let i = rows - 1u - ii;
        var sum = y[i];
        for (var p = i + 1u; p < rows; p++) {
            sum -= l[p * MAX_ROWS + i] * state.lambda[p];
        }
        state.lambda[i] = sum / l[i * MAX_ROWS + i];
    }
}
