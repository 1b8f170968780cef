// The frame state kept on the GPU between kernels (prepended after common.wgsl where used).
// Mirrors `gpu::layout::State`.

struct State {
    v_ref: f32,         // reference volume, in the lattice frame's orientation
    v_now: f32,         // volume measured at the start of the current pass
    v_plain: f32,       // volume after the plain FFD
    v_final: f32,       // volume after the last pass
    status: u32,        // 0 ok; 1 zero volume gradient; 2 unreachable drag; 3 dependent rows
    status_row: u32,
    status_pass: u32,
    _pad: u32,
    lambda: array<f32, 12>,
    pass_volume: array<f32, 8>,
    sum_alpha2: array<f32, 8>,
}
