//! Per-vertex set-up data: where each vertex sits in the lattice, stored compactly (one base node
//! index and `d+1` univariate weights per axis), and the two hot kernels built on it:
//! [`Embedding::scatter`] (`Bᵀ g`: vertex values summed into nodes) and [`Embedding::gather`]
//! (`B δ`: node values interpolated at vertices). The tensor products `B_i B_j B_k` are formed
//! on the fly, so nothing of size vertices × nodes is ever stored.

use glam::DVec3;

use super::Lattice;

/// Compact embedding of a point set in a lattice.
#[derive(Debug, Clone)]
pub struct Embedding {
    dims: [usize; 3],
    orders: [usize; 3],
    /// Indices (into the embedded point set) of the points inside the box, ascending.
    inside: Vec<u32>,
    /// Per inside point: index of its first influencing node `(i0, j0, k0)`.
    base: Vec<u32>,
    /// Per inside point and axis: `orders[a]` weights, point-major.
    weights: [Vec<f64>; 3],
    point_count: usize,
}

impl Embedding {
    /// Embeds `points` (world space) in `lattice`'s rest box.
    pub fn new(lattice: &Lattice, points: &[DVec3]) -> Embedding {
        let dims = lattice.dims();
        let orders = std::array::from_fn(|a| lattice.basis(a).order());
        let frame = lattice.frame();
        let mut inside = Vec::new();
        let mut base = Vec::new();
        let mut weights: [Vec<f64>; 3] = Default::default();
        let mut scratch = [0.0; 64];
        for (v, &p) in points.iter().enumerate() {
            let u = frame.param(p);
            if !Lattice::contains_param(u) {
                continue;
            }
            let mut first = [0usize; 3];
            for a in 0..3 {
                let o = orders[a];
                first[a] = lattice.basis(a).eval(u[a], &mut scratch[..o]);
                weights[a].extend_from_slice(&scratch[..o]);
            }
            inside.push(v as u32);
            base.push(lattice.index(first[0], first[1], first[2]) as u32);
        }
        Embedding {
            dims,
            orders,
            inside,
            base,
            weights,
            point_count: points.len(),
        }
    }

    /// Indices of the embedded points that lie inside the box (the only ones deformed).
    pub fn inside(&self) -> &[u32] {
        &self.inside
    }

    /// True when every point is inside the box (then `inside()[p] == p`).
    pub fn all_inside(&self) -> bool {
        self.inside.len() == self.point_count
    }

    /// Number of points embedded (inside or not).
    pub fn point_count(&self) -> usize {
        self.point_count
    }

    /// Bytes of set-up data per inside point (4 for the base index, 8 per weight).
    pub fn bytes_per_point(&self) -> usize {
        4 + 4 + 8 * (self.orders[0] + self.orders[1] + self.orders[2])
    }

    /// `out[n] += Σ_p value(p) · B_n(u_p)` over the inside points, `p` indexing `inside()`.
    pub fn scatter(&self, value: impl Fn(usize) -> f64, out: &mut [f64]) {
        let [ou, ov, ow] = self.orders;
        match self.orders {
            [4, 4, 4] => self.scatter_impl::<4, 4, 4>(value, out),
            [3, 3, 3] => self.scatter_impl::<3, 3, 3>(value, out),
            [2, 2, 2] => self.scatter_impl::<2, 2, 2>(value, out),
            [5, 5, 5] => self.scatter_impl::<5, 5, 5>(value, out),
            [6, 6, 6] => self.scatter_impl::<6, 6, 6>(value, out),
            _ => self.scatter_dyn(ou, ov, ow, value, out),
        }
    }

    /// `apply(p, Σ_n node[n] · B_n(u_p))` for every inside point `p` (indexing `inside()`).
    pub fn gather(&self, node: &[f64], apply: impl FnMut(usize, f64)) {
        let [ou, ov, ow] = self.orders;
        match self.orders {
            [4, 4, 4] => self.gather_impl::<4, 4, 4>(node, apply),
            [3, 3, 3] => self.gather_impl::<3, 3, 3>(node, apply),
            [2, 2, 2] => self.gather_impl::<2, 2, 2>(node, apply),
            [5, 5, 5] => self.gather_impl::<5, 5, 5>(node, apply),
            [6, 6, 6] => self.gather_impl::<6, 6, 6>(node, apply),
            _ => self.gather_dyn(ou, ov, ow, node, apply),
        }
    }

    /// `apply(p, Σ_n node[n] · B_n(u_p))` for vectors (one pass, shared weight products).
    pub fn gather3(&self, node: &[DVec3], apply: impl FnMut(usize, DVec3)) {
        let [ou, ov, ow] = self.orders;
        match self.orders {
            [4, 4, 4] => self.gather3_impl::<4, 4, 4>(node, apply),
            [3, 3, 3] => self.gather3_impl::<3, 3, 3>(node, apply),
            [2, 2, 2] => self.gather3_impl::<2, 2, 2>(node, apply),
            _ => self.gather3_dyn(ou, ov, ow, node, apply),
        }
    }

    fn scatter_impl<const OU: usize, const OV: usize, const OW: usize>(
        &self,
        value: impl Fn(usize) -> f64,
        out: &mut [f64],
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        let [wu, wv, ww] = &self.weights;
        for (p, &b) in self.base.iter().enumerate() {
            let g = value(p);
            let wu: &[f64; OU] = wu[p * OU..p * OU + OU].try_into().unwrap();
            let wv = &wv[p * OV..p * OV + OV];
            let ww = &ww[p * OW..p * OW + OW];
            for (k, &wk) in ww.iter().enumerate() {
                let gk = g * wk;
                for (j, &wj) in wv.iter().enumerate() {
                    let c = gk * wj;
                    let row = b as usize + j * nu + k * nuv;
                    let dst: &mut [f64; OU] = (&mut out[row..row + OU]).try_into().unwrap();
                    for i in 0..OU {
                        dst[i] += c * wu[i];
                    }
                }
            }
        }
    }

    fn gather_impl<const OU: usize, const OV: usize, const OW: usize>(
        &self,
        node: &[f64],
        mut apply: impl FnMut(usize, f64),
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        let [wu, wv, ww] = &self.weights;
        for (p, &b) in self.base.iter().enumerate() {
            let wu: &[f64; OU] = wu[p * OU..p * OU + OU].try_into().unwrap();
            let wv = &wv[p * OV..p * OV + OV];
            let ww = &ww[p * OW..p * OW + OW];
            let mut sum = 0.0;
            for (k, &wk) in ww.iter().enumerate() {
                let mut sk = 0.0;
                for (j, &wj) in wv.iter().enumerate() {
                    let row = b as usize + j * nu + k * nuv;
                    let src: &[f64; OU] = node[row..row + OU].try_into().unwrap();
                    let mut sj = 0.0;
                    for i in 0..OU {
                        sj += src[i] * wu[i];
                    }
                    sk += sj * wj;
                }
                sum += sk * wk;
            }
            apply(p, sum);
        }
    }

    fn gather3_impl<const OU: usize, const OV: usize, const OW: usize>(
        &self,
        node: &[DVec3],
        mut apply: impl FnMut(usize, DVec3),
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        let [wu, wv, ww] = &self.weights;
        for (p, &b) in self.base.iter().enumerate() {
            let wu = &wu[p * OU..p * OU + OU];
            let wv = &wv[p * OV..p * OV + OV];
            let ww = &ww[p * OW..p * OW + OW];
            let mut sum = DVec3::ZERO;
            for (k, &wk) in ww.iter().enumerate() {
                let mut sk = DVec3::ZERO;
                for (j, &wj) in wv.iter().enumerate() {
                    let row = b as usize + j * nu + k * nuv;
                    let mut sj = DVec3::ZERO;
                    for (i, &wi) in wu.iter().enumerate() {
                        sj += node[row + i] * wi;
                    }
                    sk += sj * wj;
                }
                sum += sk * wk;
            }
            apply(p, sum);
        }
    }

    fn scatter_dyn(
        &self,
        ou: usize,
        ov: usize,
        ow: usize,
        value: impl Fn(usize) -> f64,
        out: &mut [f64],
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        let [wu, wv, ww] = &self.weights;
        for (p, &b) in self.base.iter().enumerate() {
            let g = value(p);
            let wu = &wu[p * ou..p * ou + ou];
            for k in 0..ow {
                let gk = g * ww[p * ow + k];
                for j in 0..ov {
                    let c = gk * wv[p * ov + j];
                    let row = b as usize + j * nu + k * nuv;
                    for (d, &wi) in out[row..row + ou].iter_mut().zip(wu) {
                        *d += c * wi;
                    }
                }
            }
        }
    }

    fn gather_dyn(
        &self,
        ou: usize,
        ov: usize,
        ow: usize,
        node: &[f64],
        mut apply: impl FnMut(usize, f64),
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        let [wu, wv, ww] = &self.weights;
        for (p, &b) in self.base.iter().enumerate() {
            let wu = &wu[p * ou..p * ou + ou];
            let mut sum = 0.0;
            for k in 0..ow {
                let mut sk = 0.0;
                for j in 0..ov {
                    let row = b as usize + j * nu + k * nuv;
                    let sj: f64 = node[row..row + ou].iter().zip(wu).map(|(x, w)| x * w).sum();
                    sk += sj * wv[p * ov + j];
                }
                sum += sk * ww[p * ow + k];
            }
            apply(p, sum);
        }
    }

    fn gather3_dyn(
        &self,
        ou: usize,
        ov: usize,
        ow: usize,
        node: &[DVec3],
        mut apply: impl FnMut(usize, DVec3),
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        let [wu, wv, ww] = &self.weights;
        for (p, &b) in self.base.iter().enumerate() {
            let wu = &wu[p * ou..p * ou + ou];
            let mut sum = DVec3::ZERO;
            for k in 0..ow {
                let mut sk = DVec3::ZERO;
                for j in 0..ov {
                    let row = b as usize + j * nu + k * nuv;
                    let sj: DVec3 = node[row..row + ou]
                        .iter()
                        .zip(wu)
                        .map(|(x, w)| *x * *w)
                        .sum();
                    sk += sj * wv[p * ov + j];
                }
                sum += sk * ww[p * ow + k];
            }
            apply(p, sum);
        }
    }
}
