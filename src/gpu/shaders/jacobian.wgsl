// The fold check: the Jacobian determinant of the (corrected) deformation at each vertex,
// J = I + Σ D_ijk ⊗ ∇(B_i B_j B_k) in local coordinates (a rotation does not change det J),
// written per mesh vertex (1 outside the lattice, where nothing moves), and the number of
// vertices where det J ≤ 0 (or is not finite): there the lattice folds.

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> order: array<u32>;
@group(0) @binding(2) var<storage, read> vbase: array<u32>;
@group(0) @binding(3) var<storage, read> vweights: array<f32>;
@group(0) @binding(4) var<storage, read> vderivs: array<f32>;
@group(0) @binding(5) var<storage, read> disp: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> jacobian: array<f32>;
@group(0) @binding(7) var<storage, read_write> folds: array<atomic<u32>>;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let v = linear_id(gid, nwg);
    if (v >= params.vertices) {
        return;
    }
    if (v >= params.inside) {
        jacobian[order[v]] = 1.0;
        return;
    }
    let stride = weight_stride(params);
    let w0 = v * stride;
    let b = vbase[v];
    // Columns ∂x/∂x_a of the local Jacobian, minus the identity.
    var cu = vec3<f32>(0.0);
    var cv = vec3<f32>(0.0);
    var cw = vec3<f32>(0.0);
    for (var k = 0u; k < params.ow; k++) {
        let wk = vweights[w0 + params.ou + params.ov + k];
        let dk = vderivs[w0 + params.ou + params.ov + k];
        for (var j = 0u; j < params.ov; j++) {
            let wj = vweights[w0 + params.ou + j];
            let dj = vderivs[w0 + params.ou + j];
            let row = b + j * params.nu + k * params.nu * params.nv;
            for (var i = 0u; i < params.ou; i++) {
                let d = disp[row + i].xyz;
                let wi = vweights[w0 + i];
                cu += d * (vderivs[w0 + i] * wj * wk);
                cv += d * (wi * dj * wk);
                cw += d * (wi * wj * dk);
            }
        }
    }
    let det = determinant(mat3x3<f32>(
        cu + vec3<f32>(1.0, 0.0, 0.0),
        cv + vec3<f32>(0.0, 1.0, 0.0),
        cw + vec3<f32>(0.0, 0.0, 1.0),
    ));
    jacobian[order[v]] = det;
    // `!(det > 0)` also counts NaN.
    if (!(det > 0.0)) {
        atomicAdd(&folds[0], 1u);
    }
}
