//! Welding for topology: vertices that a file stores apart only because their attributes differ
//! (a UV seam, a hard normal, a colour border, a material split) are one vertex of the surface.
//!
//! Modelling tools split a vertex wherever any of its attributes differ, so a textured asset
//! arrives as many open patches, often one per face. The volume (eq. 5), the closedness check
//! and the correction all need the surface those patches make, so readers weld the stored
//! vertices into it ([`weld`]) and every writer maps the deformed surface back to the stored
//! layout ([`Weld::expand`]), so a file keeps its own vertices, UVs and hard edges.
//!
//! Welding happens inside *groups* (one glTF mesh instance, or the whole file for the other
//! formats): two objects that merely touch are not fused. By default only bitwise-equal
//! positions weld (`-0` equals `0`); a tolerance, relative to the bounding-box diagonal of all
//! positions, also welds positions whose coordinates differ by at most that much (the
//! Chebyshev distance to the first vertex of the cluster), for files whose seams differ in the
//! last bits.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::ops::Range;

use glam::DVec3;

use super::TriMesh;
use crate::{Error, Result};

/// Largest weld tolerance (relative to the bounding-box diagonal) accepted: beyond a tenth of
/// the diagonal welding would merge distinct parts of any mesh.
pub const MAX_WELD_TOLERANCE: f64 = 0.1;

/// Which stored vertex is which surface vertex.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Weld {
    /// For each stored vertex, the index of its surface (welded) vertex.
    pub map: Vec<u32>,
    /// Number of surface vertices.
    pub welded: usize,
}

impl Weld {
    /// The identity: every stored vertex is its own surface vertex.
    pub fn identity(vertices: usize) -> Weld {
        Weld {
            map: (0..vertices as u32).collect(),
            welded: vertices,
        }
    }

    /// Number of stored vertices.
    pub fn stored(&self) -> usize {
        self.map.len()
    }

    /// Whether welding merged nothing.
    pub fn is_identity(&self) -> bool {
        self.welded == self.map.len()
    }

    /// Per-surface-vertex values spread to every stored vertex: `out[s] = values[map[s]]`.
    pub fn expand<T: Copy>(&self, values: &[T]) -> Result<Vec<T>> {
        if values.len() != self.welded {
            return Err(Error::InvalidArgument {
                name: "positions".into(),
                message: format!(
                    "{} values for a surface of {} welded vertices",
                    values.len(),
                    self.welded
                ),
            });
        }
        Ok(self.map.iter().map(|&w| values[w as usize]).collect())
    }
}

/// Welds `mesh`'s vertices inside each of `groups` (vertex ranges that together cover every
/// vertex, in order; an empty slice means one group of all vertices). `tolerance` is relative
/// to the bounding-box diagonal: `0` welds bitwise-equal positions only.
///
/// Returns the surface (each welded vertex at the position of the first stored vertex of its
/// cluster, in first-occurrence order, so a mesh without duplicates comes back unchanged; the
/// triangles mapped, those that collapse to an edge or a point dropped: they enclose nothing)
/// and the map. Linear in the vertex count (a hash of positions, or of grid cells at least
/// `tolerance` wide with their 26 neighbours).
pub fn weld(mesh: &TriMesh, groups: &[Range<usize>], tolerance: f64) -> Result<(TriMesh, Weld)> {
    if !(tolerance.is_finite() && (0.0..=MAX_WELD_TOLERANCE).contains(&tolerance)) {
        return Err(Error::InvalidArgument {
            name: "weld".into(),
            message: format!(
                "tolerance {tolerance} is not in [0, {MAX_WELD_TOLERANCE}] (a fraction of the \
                 bounding-box diagonal)"
            ),
        });
    }
    let n = mesh.positions.len();
    let everything = 0..n;
    let groups = if groups.is_empty() {
        std::slice::from_ref(&everything)
    } else {
        groups
    };
    let mut expected = 0;
    for g in groups {
        if g.start != expected || g.end < g.start || g.end > n {
            return Err(Error::Internal(format!(
                "weld groups {groups:?} do not cover the {n} vertices in order"
            )));
        }
        expected = g.end;
    }
    if expected != n {
        return Err(Error::Internal(format!(
            "weld groups end at vertex {expected} of {n}"
        )));
    }

    // The bounds are a pass over the vertices: only a tolerance needs them.
    let bounds = if tolerance > 0.0 { mesh.bounds() } else { None };
    let (tol, cell, lo) = match bounds {
        Some((lo, hi)) => {
            let diagonal = (hi - lo).length();
            let tol = tolerance * diagonal;
            // Cells at least `tol` wide, and coarse enough that cell coordinates stay small.
            (tol, tol.max(diagonal * 2f64.powi(-20)), lo)
        }
        _ => (0.0, 0.0, DVec3::ZERO),
    };

    if cell == 0.0 {
        // Exact: each group on its own, keyed by coordinate bits (`+ 0.0` turns -0 into 0);
        // ids continue from group to group, so they stay in first-occurrence order.
        let mut map = vec![0u32; n];
        let mut welded = 0;
        for g in groups {
            let positions = &mesh.positions[g.clone()];
            let key = |v: usize| (positions[v] + DVec3::ZERO).to_array().map(f64::to_bits);
            welded += dedup(g.len(), key, &mut map[g.clone()], welded as u32);
        }
        let mut out = vec![DVec3::ZERO; welded];
        for (v, &w) in map.iter().enumerate().rev() {
            out[w as usize] = mesh.positions[v];
        }
        return Ok(finish(mesh, out, map));
    }
    let mut map = vec![0u32; n];
    let mut out: Vec<DVec3> = Vec::new();
    // Key: (group, cell or exact bits) → surface vertices in that cell (a chain through `next`).
    let mut head: HashMap<(u32, [u64; 3]), u32, BuildHasherDefault<Fx>> =
        HashMap::with_capacity_and_hasher(n, Default::default());
    let mut next: Vec<u32> = Vec::new();
    const NONE: u32 = u32::MAX;
    for (g, range) in groups.iter().enumerate() {
        let g = g as u32;
        for v in range.clone() {
            // `+ 0.0` turns -0 into 0, so both signs of zero weld.
            let p = mesh.positions[v] + DVec3::ZERO;
            let key = |c: [i64; 3]| c.map(|x| x as u64);
            let found = {
                let c = ((p - lo) / cell).floor();
                let c = [c.x as i64, c.y as i64, c.z as i64];
                let mut found = NONE;
                'cells: for o in NEIGHBOURS {
                    let k = key([c[0] + o[0], c[1] + o[1], c[2] + o[2]]);
                    let mut s = head.get(&(g, k)).copied().unwrap_or(NONE);
                    while s != NONE {
                        let q = out[s as usize];
                        if (q - p).abs().max_element() <= tol {
                            found = s;
                            break 'cells;
                        }
                        s = next[s as usize];
                    }
                }
                if found == NONE {
                    let slot = head.entry((g, key(c))).or_insert(NONE);
                    next.push(*slot);
                    found = out.len() as u32;
                    *slot = found;
                    out.push(mesh.positions[v]);
                }
                found
            };
            map[v] = found;
        }
    }
    Ok(finish(mesh, out, map))
}

/// The surface from its vertices and the map: triangles mapped, collapsed ones dropped.
fn finish(mesh: &TriMesh, out: Vec<DVec3>, map: Vec<u32>) -> (TriMesh, Weld) {
    let triangles = mesh
        .triangles
        .iter()
        .map(|t| t.map(|i| map[i as usize]))
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .collect();
    let welded = out.len();
    (
        TriMesh {
            positions: out,
            triangles,
        },
        Weld { map, welded },
    )
}

/// Numbers `n` items by their keys into `ids` (`first`, `first + 1`, …): items with equal keys
/// get one id, ids in order of first occurrence; returns how many ids. An open-addressing table
/// of (first item, 32 bits of its key's hash), so that most probes compare no key and the table
/// grows without recomputing any; sized for a quarter of the items distinct at first (a
/// seam-split mesh has about a sixth), so it stays small and in cache.
pub(crate) fn dedup<K: Eq + std::hash::Hash>(
    n: usize,
    key: impl Fn(usize) -> K,
    ids: &mut [u32],
    first: u32,
) -> usize {
    const EMPTY: u32 = u32::MAX;
    let mut capacity = (n / 2).next_power_of_two().max(16);
    let mut slots = vec![(EMPTY, 0u32); capacity];
    let mut count = 0usize;
    for i in 0..n {
        let k = key(i);
        let hash = {
            let mut hasher = Fx::default();
            k.hash(&mut hasher);
            // Fold the high bits down: the multiply leaves the low ones poorly mixed.
            let x = hasher.finish();
            (x ^ (x >> 29) ^ (x >> 47)) as u32
        };
        let mask = capacity - 1;
        let mut h = hash as usize & mask;
        loop {
            let (item, tag) = slots[h];
            if item == EMPTY {
                slots[h] = (i as u32, hash);
                ids[i] = first + count as u32;
                count += 1;
                break;
            }
            if tag == hash && key(item as usize) == k {
                ids[i] = ids[item as usize];
                break;
            }
            h = (h + 1) & mask;
        }
        if 2 * count > capacity {
            capacity *= 2;
            let mask = capacity - 1;
            let mut grown = vec![(EMPTY, 0u32); capacity];
            for &(item, tag) in slots.iter().filter(|s| s.0 != EMPTY) {
                let mut h = tag as usize & mask;
                while grown[h].0 != EMPTY {
                    h = (h + 1) & mask;
                }
                grown[h] = (item, tag);
            }
            slots = grown;
        }
    }
    count
}

/// Cell offsets: the vertex's own cell first (where duplicates are), then its 26 neighbours.
const NEIGHBOURS: [[i64; 3]; 27] = {
    let mut out = [[0i64; 3]; 27];
    let mut k = 1;
    let mut i = 0;
    while i < 27 {
        let o = [
            (i / 9) as i64 - 1,
            ((i / 3) % 3) as i64 - 1,
            (i % 3) as i64 - 1,
        ];
        if !(o[0] == 0 && o[1] == 0 && o[2] == 0) {
            out[k] = o;
            k += 1;
        }
        i += 1;
    }
    out
};

/// A multiply–rotate hasher for the weld table (SipHash costs more than the weld itself).
#[derive(Default)]
struct Fx(u64);

impl Hasher for Fx {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut b = [0u8; 8];
            b[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(b));
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_u32(&mut self, x: u32) {
        self.write_u64(u64::from(x));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives::{split_faces as split, unit_cube};
    use crate::mesh::validate;

    #[test]
    fn a_face_split_cube_welds_back_into_a_closed_surface() {
        let cube = unit_cube();
        let soup = split(&cube);
        assert!(!validate(&soup).closed);
        let (surface, weld) = weld(&soup, &[], 0.0).unwrap();
        assert_eq!(surface.positions.len(), 8);
        assert_eq!(weld.stored(), 36);
        assert!(validate(&surface).closed);
        assert_eq!(surface.signed_volume(), cube.signed_volume());
        // Every stored vertex maps to a surface vertex at its own position.
        for (s, &w) in weld.map.iter().enumerate() {
            assert_eq!(surface.positions[w as usize], soup.positions[s]);
        }
        let expanded = weld.expand(&surface.positions).unwrap();
        assert_eq!(expanded, soup.positions);
    }

    #[test]
    fn a_mesh_without_duplicates_comes_back_unchanged() {
        let cube = unit_cube();
        let (surface, weld) = weld(&cube, &[], 0.0).unwrap();
        assert_eq!(surface, cube);
        assert!(weld.is_identity());
    }

    #[test]
    fn exact_welding_keeps_apart_what_differs_in_the_last_bit_and_a_tolerance_joins_it() {
        let mut soup = split(&unit_cube());
        for p in soup.positions.iter_mut().step_by(2) {
            p.x = f64::from_bits(p.x.to_bits() + 1).max(p.x);
            if p.y == 0.0 {
                p.y = -0.0;
            }
        }
        let (exact, _) = weld(&soup, &[], 0.0).unwrap();
        assert!(exact.positions.len() > 8);
        let (tolerant, weld) = weld(&soup, &[], 1e-9).unwrap();
        assert_eq!(tolerant.positions.len(), 8);
        assert!(validate(&tolerant).closed);
        assert_eq!(weld.welded, 8);
    }

    #[test]
    fn groups_are_welded_apart() {
        let soup = split(&unit_cube());
        let (surface, weld) = weld(&soup, &[0..18, 18..36], 0.0).unwrap();
        assert!(surface.positions.len() > 8);
        assert!(
            weld.map[..18]
                .iter()
                .all(|&w| weld.map[18..].iter().all(|&v| v != w))
        );
    }

    #[test]
    fn collapsed_triangles_are_dropped_from_the_surface() {
        let mesh = TriMesh {
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::X, DVec3::Y],
            triangles: vec![[0, 1, 2], [0, 1, 3]],
        };
        let (surface, _) = weld(&mesh, &[], 0.0).unwrap();
        assert_eq!(surface.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn a_bad_tolerance_names_the_weld_field() {
        for t in [-1e-9, 0.5, f64::NAN] {
            match weld(&unit_cube(), &[], t) {
                Err(Error::InvalidArgument { name, .. }) => assert_eq!(name, "weld"),
                other => panic!("{other:?}"),
            }
        }
    }
}
