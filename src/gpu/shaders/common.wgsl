// Shared by every kernel (prepended to each file at load time, after the constants generated
// from `gpu::layout`: MAX_DRAGS, MAX_ROWS, WG, MAX_STRIDE): the per-dispatch parameters and index
// helpers. Mirrors `gpu::layout::Params` field for field.

struct Params {
    axis: u32,          // pass axis (0, 1, 2)
    volume: u32,        // 1 when the pass carries the volume constraint
    passes_left: u32,   // volume passes left including this one
    drags: u32,         // number of drag constraints (<= MAX_DRAGS)
    inside: u32,        // vertices inside the lattice box (they come first)
    vertices: u32,
    faces: u32,
    nodes: u32,
    chunks: u32,
    ou: u32,
    ov: u32,
    ow: u32,
    nu: u32,
    nv: u32,
    slots: u32,         // ou * ov * ow
    mode: u32,          // 0: correction pass; 1: measure the final volume; 2: the plain one
    first_volume: u32,  // 1 on the first volume pass (records the plain-FFD volume)
    pass_index: u32,
    alpha_chunks: u32,  // chunks of inside vertices (they come first); the rest are outside
    vol_base: u32,      // index of the first volume partial in the partials buffer
    fault_vertex: u32,  // testing hook: update adds fault_offset to this vertex (u32 max: none)
    fault_offset: f32,
    _pad0: u32,
    _pad1: u32,
}


// Linear invocation index of a 1-D grid dispatched as 2-D when it exceeds the per-dimension
// workgroup limit.
fn linear_id(gid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return gid.x + gid.y * nwg.x * WG;
}

fn weight_stride(p: Params) -> u32 {
    return p.ou + p.ov + p.ow;
}
