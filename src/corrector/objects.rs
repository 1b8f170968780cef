//! The objects of a mesh for [`VolumeScope::Each`](super::VolumeScope::Each): its
//! vertex-connected components, each of which keeps its own volume.
//!
//! With one volume row per object and axis pass, `α_k = Bᵀ g⁽ᵏ⁾ / 6`, where `g⁽ᵏ⁾` is the
//! gradient `g` restricted to object `k`'s vertices (eq. 10 summed over that object's faces
//! only: objects share no vertex, so a vertex's faces all belong to its object). The rows
//! join the drag rows in the same Gram system, solved exactly as drags are (eq. 21 with
//! several volume rows).

use crate::mesh::NeumaierSum;
use glam::DVec3;

/// Vertex-connected components of the faces, labelled in order of their first face.
#[derive(Debug, Clone)]
pub(crate) struct Objects {
    /// Each vertex's object (`u32::MAX` for a vertex no face uses).
    pub vertex: Vec<u32>,
    /// Each face's object.
    pub face: Vec<u32>,
    /// Number of objects.
    pub count: usize,
}

impl Objects {
    /// The objects of `triangles` over `vertices` vertices.
    pub fn new(triangles: &[[u32; 3]], vertices: usize) -> Objects {
        let mut parent: Vec<u32> = (0..vertices as u32).collect();
        fn root(parent: &mut [u32], mut v: u32) -> u32 {
            while parent[v as usize] != v {
                let up = parent[parent[v as usize] as usize];
                parent[v as usize] = up;
                v = up;
            }
            v
        }
        for t in triangles {
            let a = root(&mut parent, t[0]);
            for &v in &t[1..] {
                let b = root(&mut parent, v);
                if a != b {
                    let (lo, hi) = (a.min(b), a.max(b));
                    parent[hi as usize] = lo;
                }
            }
        }
        let mut label = vec![u32::MAX; vertices];
        let mut vertex = vec![u32::MAX; vertices];
        let mut face = Vec::with_capacity(triangles.len());
        let mut count = 0u32;
        for t in triangles {
            let r = root(&mut parent, t[0]) as usize;
            if label[r] == u32::MAX {
                label[r] = count;
                count += 1;
            }
            face.push(label[r]);
            for &v in t {
                vertex[v as usize] = label[r];
            }
        }
        Objects {
            vertex,
            face,
            count: count as usize,
        }
    }

    /// Each object's volume over centred coordinate arrays (compensated, in face order).
    pub fn volumes(&self, triangles: &[[u32; 3]], x: &[Vec<f64>; 3]) -> Vec<f64> {
        let p = |i: u32| DVec3::new(x[0][i as usize], x[1][i as usize], x[2][i as usize]);
        let mut sums = vec![NeumaierSum::default(); self.count];
        for (t, &k) in triangles.iter().zip(&self.face) {
            sums[k as usize].add(p(t[0]).dot(p(t[1]).cross(p(t[2]))));
        }
        sums.into_iter().map(|s| s.value() / 6.0).collect()
    }

    /// Each object's volume `Σ x_{v,a} g_v / 6` from a pass's gradient (eq. 5 by vertex).
    pub fn pass_volumes(&self, x: &[f64], g: &[f64]) -> Vec<f64> {
        let mut sums = vec![NeumaierSum::default(); self.count];
        for ((&k, x), g) in self.vertex.iter().zip(x).zip(g) {
            if k != u32::MAX {
                sums[k as usize].add(x * g);
            }
        }
        sums.into_iter().map(|s| s.value() / 6.0).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn components_join_through_shared_vertices_only() {
        // Two triangles sharing vertex 2, a third apart, an unused vertex 7.
        let o = Objects::new(&[[0, 1, 2], [2, 3, 4], [5, 6, 8]], 9);
        assert_eq!(o.count, 2);
        assert_eq!(o.face, vec![0, 0, 1]);
        assert_eq!(o.vertex[7], u32::MAX);
        assert_eq!(o.vertex[4], 0);
        assert_eq!(o.vertex[8], 1);
    }
}
