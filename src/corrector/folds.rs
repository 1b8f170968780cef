//! The fold check of a deformed mesh: which vertices the deformation turns inside out
//! (Jacobian determinant ≤ 0), decided per lattice cell by the bound of [`Lattice::cell_folds`]
//! and per vertex only in the cells it cannot decide.

use super::Deformer;
use crate::Result;
use glam::DVec3;

use crate::ffd::lattice::JacobianScratch;
use crate::ffd::{CellFolds, Lattice, classify_cubic_cell};
use crate::par;

/// The outcome of [`Deformer::fold_check`].
#[derive(Debug, Clone, Default, PartialEq, Eq)]
#[non_exhaustive]
pub struct FoldCheck {
    /// The folded vertices (indices into the rest mesh, ascending).
    pub folded: Vec<u32>,
    /// Lattice cells that hold vertices.
    pub cells: usize,
    /// Of those, the cells the bound decided everywhere (no per-vertex work).
    pub cells_decided: usize,
    /// Vertices whose Jacobian was evaluated one by one (those of undecided cells).
    pub vertices_evaluated: usize,
}

impl Deformer {
    /// Which vertices `lattice` (of this deformer's frame, dims and basis; typically a
    /// solution's corrected lattice) folds. Vertices outside the box are never folded.
    pub fn fold_check(&self, lattice: &Lattice) -> Result<FoldCheck> {
        self.check_lattice(lattice)?;
        // Working order sorts the inside vertices by cell: a run of equal `base` is one cell.
        let base = self.embedding.base();
        let parts = par::map_chunks(base.len(), |range| {
            let mut part = FoldCheck::default();
            let mut scratch = JacobianScratch::new(lattice);
            let mut p = range.start;
            while p < range.end {
                let cell = base[p];
                let end = p + base[p..range.end]
                    .iter()
                    .take_while(|&&b| b == cell)
                    .count();
                let vertices = &self.order[p..end];
                let first = lattice.ijk(cell as usize);
                // The cell's verdict: its folded vertices, and those left for a Jacobian each.
                let mut undecided = Vec::new();
                if lattice.is_cubic() {
                    // Cubic on every axis: the cell's Bézier form, subdivided where undecided.
                    // The uniform cubic embedding stores the parameters; others recompute them.
                    let mut params: Vec<(DVec3, u32)> = (p..end)
                        .map(|w| {
                            let v = self.order[w];
                            let t = self.embedding.local_params(w).unwrap_or_else(|| {
                                lattice.cell_params(first, self.mesh.positions[v as usize])
                            });
                            (t, v)
                        })
                        .collect();
                    classify_cubic_cell(
                        lattice,
                        first,
                        &mut params,
                        &mut part.folded,
                        &mut undecided,
                    );
                } else {
                    match lattice.cell_folds(first) {
                        CellFolds::None => {}
                        CellFolds::All => part.folded.extend_from_slice(vertices),
                        CellFolds::Unknown => undecided.extend_from_slice(vertices),
                    }
                }
                part.cells += 1;
                part.cells_decided += undecided.is_empty() as usize;
                part.vertices_evaluated += undecided.len();
                part.folded.extend(undecided.into_iter().filter(|&v| {
                    lattice.folds_at_with(self.mesh.positions[v as usize], &mut scratch)
                }));
                p = end;
            }
            part
        });
        let mut check = FoldCheck::default();
        for part in parts {
            check.folded.extend(part.folded);
            // A cell cut by a chunk boundary is counted once per piece.
            check.cells += part.cells;
            check.cells_decided += part.cells_decided;
            check.vertices_evaluated += part.vertices_evaluated;
        }
        check.folded.sort_unstable();
        Ok(check)
    }
}
