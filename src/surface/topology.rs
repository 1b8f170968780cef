//! How the patches of a surface fit together: which sides are shared (seams), collapsed to a
//! point (poles) or open, and a way to give the nodes of per-patch grids (tessellation
//! vertices, coarse control points) one global number across seams.
//!
//! Sides are matched through the global control-point indices: two sides are one seam when they
//! list the same indices (in the same or the opposite order). A side whose indices are all equal
//! is *collapsed* (a pole, as at the tip of a surface of revolution). A closed surface has every
//! other side on exactly one seam, traversed in opposite directions by the two boundary loops
//! (consistent orientation), with the same degree and knots along it.

use std::collections::HashMap;

use super::{Edge, Surface};
use crate::spline::knot_vector::{knots_close, mirrored};
use crate::{Error, Result};

/// What a patch side is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SideKind {
    /// All its control points are one point (global index).
    Collapsed(u32),
    /// On seam `seam`; `forward` when the side's parameter runs along the seam's canonical
    /// direction.
    Seam {
        /// Index into [`Topology::seams`].
        seam: usize,
        /// Parameter direction agrees with the seam's canonical direction.
        forward: bool,
    },
    /// Not shared with any other side.
    Open,
}

/// Two patch sides that are one curve of the surface.
#[derive(Debug, Clone, PartialEq)]
pub struct Seam {
    /// The two sides, `(patch, side)`.
    pub sides: [(usize, Edge); 2],
    /// True when the two sides run their parameters in opposite directions.
    pub reversed: bool,
}

/// The seam structure of a surface.
#[derive(Debug, Clone, PartialEq)]
pub struct Topology {
    /// Per patch, its four sides in [`Edge::ALL`] order.
    pub sides: Vec<[SideKind; 4]>,
    /// All seams.
    pub seams: Vec<Seam>,
    /// Sides on no seam.
    pub open_sides: Vec<(usize, Edge)>,
    /// Sides whose indices are shared by more than two sides.
    pub non_manifold_sides: Vec<(usize, Edge)>,
    /// Seams whose two boundary loops run the same way (one patch is flipped).
    pub inconsistent_seams: Vec<usize>,
}

/// Where a node of a per-patch grid lives, for numbering nodes across seams.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum NodeKey {
    /// A control point of the surface (patch corners and poles).
    Point(u32),
    /// Position `k` along seam `seam`, counted in its canonical direction.
    Seam(usize, usize),
    /// A node of one patch only.
    Local(usize, usize),
}

impl Topology {
    /// Matches the sides of `surface`'s patches and checks degrees and knots along seams.
    pub fn new(surface: &Surface) -> Result<Topology> {
        let patches = surface.patches();
        let mut sides = vec![[SideKind::Open; 4]; patches.len()];
        let mut groups: HashMap<Vec<u32>, Vec<(usize, Edge, bool)>> = HashMap::new();
        for (q, patch) in patches.iter().enumerate() {
            for (e, &edge) in Edge::ALL.iter().enumerate() {
                let list = patch.edge_indices(edge);
                if list.iter().all(|&g| g == list[0]) {
                    sides[q][e] = SideKind::Collapsed(list[0]);
                    continue;
                }
                let reversed: Vec<u32> = list.iter().rev().copied().collect();
                let (key, forward) = if list <= reversed {
                    (list, true)
                } else {
                    (reversed, false)
                };
                groups.entry(key).or_default().push((q, edge, forward));
            }
        }
        let mut groups: Vec<_> = groups.into_iter().collect();
        // Deterministic seam numbering: by first side.
        groups.sort_by_key(|(_, g)| (g[0].0, g[0].1));
        let mut seams = Vec::new();
        let mut open_sides = Vec::new();
        let mut non_manifold_sides = Vec::new();
        let mut inconsistent_seams = Vec::new();
        for (_, group) in groups {
            match group.as_slice() {
                [(q, e, _)] => open_sides.push((*q, *e)),
                [(qa, ea, fa), (qb, eb, fb)] => {
                    let s = seams.len();
                    let reversed = fa != fb;
                    // Opposite loop directions ⇔ (same parameter direction) xor (same loop sense).
                    let same_loop = (ea.loop_forward() == eb.loop_forward()) != reversed;
                    if same_loop {
                        inconsistent_seams.push(s);
                    }
                    check_seam_knots(surface, (*qa, *ea), (*qb, *eb), reversed)?;
                    sides[*qa][*ea as usize] = SideKind::Seam {
                        seam: s,
                        forward: *fa,
                    };
                    sides[*qb][*eb as usize] = SideKind::Seam {
                        seam: s,
                        forward: *fb,
                    };
                    seams.push(Seam {
                        sides: [(*qa, *ea), (*qb, *eb)],
                        reversed,
                    });
                }
                more => non_manifold_sides.extend(more.iter().map(|(q, e, _)| (*q, *e))),
            }
        }
        open_sides.sort();
        non_manifold_sides.sort();
        Ok(Topology {
            sides,
            seams,
            open_sides,
            non_manifold_sides,
            inconsistent_seams,
        })
    }

    /// True when every side is collapsed or on a consistently oriented seam.
    pub fn is_closed(&self) -> bool {
        self.open_sides.is_empty()
            && self.non_manifold_sides.is_empty()
            && self.inconsistent_seams.is_empty()
    }

    /// [`Error::NotClosed`] (with patch-side counts) unless [`Topology::is_closed`].
    pub fn check_closed(&self, surface: &Surface) -> Result<()> {
        if self.is_closed() {
            return Ok(());
        }
        let side = |(q, e): (usize, Edge)| {
            let patch = &surface.patches()[q];
            match patch.name() {
                Some(n) => format!("patch {q} ({n}) side {}", e.name()),
                None => format!("patch {q} side {}", e.name()),
            }
        };
        let hint = if let Some(&s) = self.open_sides.first() {
            format!("{} is shared with no other patch", side(s))
        } else if let Some(&s) = self.non_manifold_sides.first() {
            format!("{} is shared by more than two patches", side(s))
        } else if let Some(&s) = self.inconsistent_seams.first() {
            let [a, b] = self.seams[s].sides;
            format!(
                "{} and {} run the same way round (flip one patch)",
                side(a),
                side(b)
            )
        } else {
            String::new()
        };
        Err(Error::NotClosed {
            boundary_edges: self.open_sides.len(),
            non_manifold_edges: self.non_manifold_sides.len(),
            inconsistent_edges: self.inconsistent_seams.len(),
            hint: if hint.is_empty() {
                "counting patch sides".into()
            } else {
                format!("counting patch sides: {hint}")
            },
        })
    }

    /// Numbers the nodes of one `n[0] × n[1]` grid per patch (`grids[q]`) so that nodes on a
    /// seam, a pole or a shared corner get the same number in every patch. `corner(q, i, j)`
    /// gives the control point at a grid corner. Returns per patch the node numbers (`i + n_u·j`)
    /// and the total count; numbers are assigned in order of first appearance.
    pub fn number_grid_nodes(
        &self,
        surface: &Surface,
        grids: &[[usize; 2]],
    ) -> Result<(Vec<Vec<u32>>, usize)> {
        let mut ids: HashMap<NodeKey, u32> = HashMap::new();
        let mut local = 0usize;
        let mut out = Vec::with_capacity(grids.len());
        for (q, &n) in grids.iter().enumerate() {
            let patch = &surface.patches()[q];
            for (e, &edge) in Edge::ALL.iter().enumerate() {
                if let SideKind::Seam { seam, .. } = self.sides[q][e] {
                    let [(qa, ea), (qb, eb)] = self.seams[seam].sides;
                    let (other_q, other_e) = if (qa, ea) == (q, edge) {
                        (qb, eb)
                    } else {
                        (qa, ea)
                    };
                    let len = n[edge.direction()];
                    let other_len = grids[other_q][other_e.direction()];
                    if len != other_len {
                        return Err(Error::arg(
                            format!("patches[{q}]"),
                            format!(
                                "side {} has {len} nodes but the side {} of patch {other_q} it \
                                 is joined to has {other_len} (the grids along a seam must match)",
                                edge.name(),
                                other_e.name()
                            ),
                        ));
                    }
                }
            }
            let mut nodes = Vec::with_capacity(n[0] * n[1]);
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let key = self.node_key(patch, q, n, i, j, &mut local);
                    let next = ids.len() as u32;
                    nodes.push(*ids.entry(key).or_insert(next));
                }
            }
            out.push(nodes);
        }
        Ok((out, ids.len()))
    }

    fn node_key(
        &self,
        patch: &super::Patch,
        q: usize,
        n: [usize; 2],
        i: usize,
        j: usize,
        local: &mut usize,
    ) -> NodeKey {
        let (last_i, last_j) = (n[0] - 1, n[1] - 1);
        let [mu, mv] = patch.size();
        // Corners are control points.
        if (i == 0 || i == last_i) && (j == 0 || j == last_j) {
            let ci = if i == 0 { 0 } else { mu - 1 };
            let cj = if j == 0 { 0 } else { mv - 1 };
            return NodeKey::Point(patch.index(ci, cj));
        }
        let side = if j == 0 {
            Some((Edge::V0, i))
        } else if j == last_j {
            Some((Edge::V1, i))
        } else if i == 0 {
            Some((Edge::U0, j))
        } else if i == last_i {
            Some((Edge::U1, j))
        } else {
            None
        };
        if let Some((edge, k)) = side {
            let len = n[edge.direction()];
            match self.sides[q][edge as usize] {
                SideKind::Collapsed(g) => return NodeKey::Point(g),
                SideKind::Seam { seam, forward } => {
                    let pos = if forward { k } else { len - 1 - k };
                    return NodeKey::Seam(seam, pos);
                }
                SideKind::Open => {}
            }
        }
        *local += 1;
        NodeKey::Local(q, *local)
    }
}

/// Degrees and knots along a seam must agree (mirrored when the sides run opposite ways).
fn check_seam_knots(
    surface: &Surface,
    (qa, ea): (usize, Edge),
    (qb, eb): (usize, Edge),
    reversed: bool,
) -> Result<()> {
    let (pa, pb) = (&surface.patches()[qa], &surface.patches()[qb]);
    let (da, db) = (ea.direction(), eb.direction());
    let field = format!("patches[{qb}].knots[{db}]");
    if pa.degree()[da] != pb.degree()[db] {
        return Err(Error::arg(
            format!("patches[{qb}].degree[{db}]"),
            format!(
                "degree {} along side {} differs from degree {} of patch {qa} side {} it is \
                 joined to",
                pb.degree()[db],
                eb.name(),
                pa.degree()[da],
                ea.name()
            ),
        ));
    }
    let kb = pb.knots(db);
    let kb = if reversed { mirrored(kb) } else { kb.to_vec() };
    if !knots_close(pa.knots(da), &kb, 1e-12) {
        return Err(Error::arg(
            field,
            format!(
                "knots along side {} do not match those of patch {qa} side {} it is joined to{}",
                eb.name(),
                ea.name(),
                if reversed { " (mirrored)" } else { "" }
            ),
        ));
    }
    Ok(())
}
