//! The *extent* of an edit (paper section 4.2): the set `F` of free control points, the only
//! ones moved to keep the volume.

use std::collections::VecDeque;

/// Which coarse control points may move.
#[derive(Debug, Clone, PartialEq, Default)]
#[non_exhaustive]
pub enum Extent {
    /// Every control point of the surface.
    #[default]
    All,
    /// A neighbourhood of the displaced point: the control points whose basis functions are
    /// non-zero at the point (or the displaced control point itself), grown by this many rings
    /// of neighbours in the coarse control nets (8-neighbourhoods, crossing seams through the
    /// shared points).
    Rings(usize),
    /// An explicit set of coarse control-point indices (e.g. painted by a user).
    Points(Vec<u32>),
}

/// Breadth-first growth of `seeds` by `rings` rings over the graph `(offsets, neighbours)`
/// (CSR); returns the visited nodes in visiting order.
pub(crate) fn grow(seeds: &[u32], rings: usize, offsets: &[usize], neighbours: &[u32]) -> Vec<u32> {
    let n = offsets.len() - 1;
    let mut depth = vec![u32::MAX; n];
    let mut order = Vec::new();
    let mut queue = VecDeque::new();
    for &s in seeds {
        if depth[s as usize] == u32::MAX {
            depth[s as usize] = 0;
            order.push(s);
            queue.push_back(s);
        }
    }
    while let Some(v) = queue.pop_front() {
        let dv = depth[v as usize];
        if dv as usize >= rings {
            continue;
        }
        for &w in &neighbours[offsets[v as usize]..offsets[v as usize + 1]] {
            if depth[w as usize] == u32::MAX {
                depth[w as usize] = dv + 1;
                order.push(w);
                queue.push_back(w);
            }
        }
    }
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rings_on_a_path() {
        // 0 - 1 - 2 - 3 - 4
        let offsets = [0, 1, 3, 5, 7, 8];
        let nb = [1, 0, 2, 1, 3, 2, 4, 3];
        assert_eq!(grow(&[2], 0, &offsets, &nb), vec![2]);
        let mut r1 = grow(&[2], 1, &offsets, &nb);
        r1.sort();
        assert_eq!(r1, vec![1, 2, 3]);
        assert_eq!(grow(&[0], 10, &offsets, &nb).len(), 5);
    }
}
