//! What the GPU needs from the CPU set-up, computed on the host once per mesh and lattice
//! structure: the chunks of the α reduction, each node's list of partials and the levels that
//! sum them, the vertex → faces lists, and the f32 rest coordinates and basis weights. Pure
//! data, no device.

use super::layout::{CHUNK, World};
use crate::corrector::WorkingMesh;
use crate::ffd::Lattice;

/// The host-side plan of a [`super::GpuDeformer`], in working vertex order.
pub(crate) struct Plan {
    /// Basis weights per axis per vertex (`degree + 1`).
    pub orders: [usize; 3],
    /// Nodes of one cell: `ou * ov * ow`.
    pub slots: usize,
    /// `(first vertex, count)`: runs of ≤ [`CHUNK`] same-cell inside vertices, then the outside
    /// vertices [`CHUNK`] at a time.
    pub chunks: Vec<[u32; 2]>,
    /// How many of `chunks` hold inside vertices (they come first).
    pub alpha_chunks: usize,
    /// Index of the first volume partial: the α partials take `alpha_chunks * slots`.
    pub vol_base: usize,
    /// Per node, the indices of its partials; then the volume's list (every volume partial).
    pub node_source: Vec<u32>,
    /// Segments of the reduction of every node's list and the volume's ([`reduction_levels`]).
    pub levels_all: Vec<Vec<[u32; 2]>>,
    /// Segments of the reduction of the volume's list alone.
    pub levels_volume: Vec<Vec<[u32; 2]>>,
    /// Vertex → incident faces: CSR offsets and face ids.
    pub inc_offset: Vec<u32>,
    pub inc_face: Vec<u32>,
    /// f32 rest coordinates (`w` = 0).
    pub rest32: Vec<[f32; 4]>,
    /// Per inside vertex, its `ou + ov + ow` basis weights.
    pub weights: Vec<f32>,
    /// Per inside vertex, the first node of its cell.
    pub bases: Vec<u32>,
    /// Triangles, flat.
    pub triangles: Vec<u32>,
    /// Working vertex → mesh vertex.
    pub order: Vec<u32>,
    /// f32 rest positions, world space, mesh order, three per vertex.
    pub rest_world: Vec<f32>,
    /// The mesh's triangles in its own vertex order, flat (the output index buffer).
    pub indices: Vec<u32>,
    /// The rest mesh's unit normals, world space, mesh order, three per vertex.
    pub rest_normals: Vec<f32>,
    /// The lattice frame's rotation and orientation.
    pub world: World,
}

/// Per inside vertex (working order), the derivatives of its basis weights per axis, divided by
/// the box size (so they are derivatives in local coordinates), laid out as [`Plan::weights`]:
/// what the fold-check kernel needs besides the weights.
pub(crate) fn derivative_weights(w: &WorkingMesh, lattice: &Lattice) -> Vec<f32> {
    let inside = w.embedding.inside().len();
    let orders = w.embedding.orders();
    let frame = lattice.frame();
    let mut out = Vec::with_capacity(inside * orders.iter().sum::<usize>());
    let (mut values, mut derivs) = ([0.0f64; 64], [0.0f64; 64]);
    for v in 0..inside {
        let u = frame.param(w.mesh.positions[w.order[v] as usize]);
        for (a, &order) in orders.iter().enumerate() {
            lattice.basis(a).eval_with_derivatives(
                u[a],
                &mut values[..order],
                &mut derivs[..order],
            );
            out.extend(derivs[..order].iter().map(|&d| (d / frame.size[a]) as f32));
        }
    }
    out
}

impl Plan {
    pub(crate) fn new(w: &WorkingMesh, dims: [usize; 3]) -> Plan {
        let orders = w.embedding.orders();
        let slots = orders.iter().product();
        let inside = w.embedding.inside().len();
        let vertices = w.order.len();
        let nodes = dims.iter().product();
        let bases = &w.embedding.base()[..inside];
        let (chunks, chunk_base) = chunks(bases, vertices);
        let alpha_chunks = chunk_base.len();
        let vol_base = alpha_chunks * slots;
        let (node_source, mut lengths) = node_lists(&chunk_base, orders, dims, nodes);
        let mut node_source = node_source;
        // The volume is one more list, after the nodes': every chunk's volume partial.
        node_source.extend((0..chunks.len()).map(|c| (vol_base + c) as u32));
        lengths.push(chunks.len());
        let (inc_offset, inc_face) = crate::mesh::faces_around(w.triangles, vertices);
        let rest32 = (0..vertices)
            .map(|v| {
                [
                    w.rest[0][v] as f32,
                    w.rest[1][v] as f32,
                    w.rest[2][v] as f32,
                    0.0,
                ]
            })
            .collect();
        let mut weights = Vec::with_capacity(inside * orders.iter().sum::<usize>());
        let mut scratch = [0.0f64; 64];
        for p in 0..inside {
            for (a, &order) in orders.iter().enumerate() {
                w.embedding.point_weights(a, p, &mut scratch);
                weights.extend(scratch[..order].iter().map(|&x| x as f32));
            }
        }
        Plan {
            orders,
            slots,
            levels_all: reduction_levels(&lengths, 0),
            levels_volume: reduction_levels(&[chunks.len()], vol_base),
            chunks,
            alpha_chunks,
            vol_base,
            node_source,
            inc_offset,
            inc_face,
            rest32,
            weights,
            bases: bases.to_vec(),
            triangles: w.triangles.iter().flatten().copied().collect(),
            order: w.order.to_vec(),
            rest_world: w
                .mesh
                .positions
                .iter()
                .flat_map(|p| [p.x as f32, p.y as f32, p.z as f32])
                .collect(),
            indices: w.mesh.triangles.iter().flatten().copied().collect(),
            rest_normals: crate::mesh::vertex_normals(&w.mesh.positions, &w.mesh.triangles)
                .iter()
                .flat_map(|n| [n.x as f32, n.y as f32, n.z as f32])
                .collect(),
            world: World {
                rotation: [w.rotation.x_axis, w.rotation.y_axis, w.rotation.z_axis]
                    .map(|c| [c.x as f32, c.y as f32, c.z as f32, 0.0]),
                orientation: w.orientation as f32,
                _pad: [0.0; 3],
            },
        }
    }

    /// The longest level of either reduction (the scratch buffers' length).
    pub(crate) fn scratch_len(&self) -> usize {
        self.levels_all
            .iter()
            .chain(&self.levels_volume)
            .map(Vec::len)
            .max()
            .unwrap_or(1)
    }
}

/// Chunks of the inside vertices (`bases`: each one's cell, sorted) — runs of one cell, at
/// most [`CHUNK`] long — then of the outside ones up to `vertices`. Returns the chunks and the
/// cell of each inside chunk.
fn chunks(bases: &[u32], vertices: usize) -> (Vec<[u32; 2]>, Vec<u32>) {
    let inside = bases.len();
    let mut chunks = Vec::new();
    let mut chunk_base = Vec::new();
    let mut p = 0;
    while p < inside {
        let mut q = p + 1;
        while q < inside && bases[q] == bases[p] && q - p < CHUNK {
            q += 1;
        }
        chunks.push([p as u32, (q - p) as u32]);
        chunk_base.push(bases[p]);
        p = q;
    }
    while p < vertices {
        let q = (p + CHUNK).min(vertices);
        chunks.push([p as u32, (q - p) as u32]);
        p = q;
    }
    (chunks, chunk_base)
}

/// Node → partials lists (a counting sort by node): partial `c * slots + s` is chunk `c`'s
/// share of the `s`-th node of its cell. Returns the lists one after another and each list's
/// length.
fn node_lists(
    chunk_base: &[u32],
    orders: [usize; 3],
    dims: [usize; 3],
    nodes: usize,
) -> (Vec<u32>, Vec<usize>) {
    let slots = orders[0] * orders[1] * orders[2];
    let (nu, nv) = (dims[0], dims[1]);
    let slot_node = |b: u32, s: usize| {
        let (i, j, k) = (
            s % orders[0],
            (s / orders[0]) % orders[1],
            s / (orders[0] * orders[1]),
        );
        b as usize + i + j * nu + k * nu * nv
    };
    let mut offset = vec![0usize; nodes + 1];
    for &b in chunk_base {
        for s in 0..slots {
            offset[slot_node(b, s) + 1] += 1;
        }
    }
    for n in 0..nodes {
        offset[n + 1] += offset[n];
    }
    let lengths = offset.windows(2).map(|w| w[1] - w[0]).collect();
    let mut fill = offset;
    let mut source = vec![0u32; chunk_base.len() * slots];
    for (c, &b) in chunk_base.iter().enumerate() {
        for s in 0..slots {
            let n = slot_node(b, s);
            source[fill[n]] = (c * slots + s) as u32;
            fill[n] += 1;
        }
    }
    (source, lengths)
}

/// The segments of a multi-level reduction of lists of `lengths` inputs stored one after
/// another from `start`, level by level: each segment sums ≤ [`CHUNK`] consecutive inputs into
/// one output; a level's outputs (a list per input list, in order) are the next level's
/// inputs, from 0. The last level has exactly one segment per list (an empty list sums to 0).
pub(crate) fn reduction_levels(lengths: &[usize], start: usize) -> Vec<Vec<[u32; 2]>> {
    let mut levels = Vec::new();
    let mut lengths = lengths.to_vec();
    let mut first = start;
    loop {
        let mut segments = Vec::new();
        let mut next = Vec::with_capacity(lengths.len());
        let mut e = first;
        for &len in &lengths {
            let count = len.div_ceil(CHUNK).max(1);
            for s in 0..count {
                let n = len.saturating_sub(s * CHUNK).min(CHUNK);
                segments.push([(e + s * CHUNK) as u32, n as u32]);
            }
            e += len;
            next.push(count);
        }
        levels.push(segments);
        if next.iter().all(|&c| c == 1) {
            return levels;
        }
        lengths = next;
        first = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::{CHUNK, chunks, node_lists, reduction_levels};

    /// Replays the levels on the CPU (exact integer sums) and checks each list's total, the
    /// depth (⌈log₆₄ n⌉ levels, at least one) and the segment sizes.
    #[test]
    fn reduction_levels_sum_every_list_once_with_logarithmic_depth() {
        let lengths = [0usize, 1, 63, 64, 65, 4096, 4097, 300_000, 7];
        let start = 11;
        let inputs: Vec<u64> = (0..start + lengths.iter().sum::<usize>())
            .map(|i| i as u64 * 7 + 3)
            .collect();
        let levels = reduction_levels(&lengths, start);
        assert_eq!(
            levels.len(),
            4,
            "300,000 entries need ⌈log₆₄ 300000⌉ = 4 levels"
        );
        let mut values = inputs.clone();
        for level in &levels {
            assert!(level.iter().all(|s| s[1] as usize <= CHUNK));
            values = level
                .iter()
                .map(|&[first, count]| values[first as usize..][..count as usize].iter().sum())
                .collect();
        }
        let mut first = start;
        for (list, &len) in lengths.iter().enumerate() {
            let want: u64 = inputs[first..first + len].iter().sum();
            assert_eq!(values[list], want, "list {list}");
            first += len;
        }
        assert_eq!(values.len(), lengths.len());
        // Short lists take one level.
        assert_eq!(reduction_levels(&[5, 64], 0).len(), 1);
        assert_eq!(reduction_levels(&[0], 3), vec![vec![[3, 0]]]);
    }

    #[test]
    fn chunks_split_cells_and_long_runs_and_cover_the_outside_vertices() {
        // 70 vertices of cell 0, 3 of cell 5, then 100 outside vertices.
        let bases: Vec<u32> = [vec![0; 70], vec![5; 3]].concat();
        let (c, base) = chunks(&bases, 173);
        assert_eq!(c, vec![[0, 64], [64, 6], [70, 3], [73, 64], [137, 36]]);
        assert_eq!(base, vec![0, 0, 5]);
    }

    #[test]
    fn every_partial_is_in_exactly_one_node_list() {
        let (source, lengths) = node_lists(&[0, 0, 1], [2, 2, 2], [3, 3, 3], 27);
        assert_eq!(lengths.iter().sum::<usize>(), 3 * 8);
        let mut seen = source.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..24).collect::<Vec<u32>>());
        // Node 0 is only in cell 0's slot 0: chunks 0 and 1.
        assert_eq!(&source[..lengths[0]], &[0, 8]);
    }
}
