//! The portable kernels: plain Rust, generic over the per-axis orders so that the common cases
//! (linear, quadratic, cubic) unroll; any other order runs the `_dyn` loops. Every ISA's kernels
//! are checked against these (`tests.rs`).

use std::ops::Range;

use glam::DVec3;

use super::Embedding;

impl Embedding {
    pub(super) fn scatter_impl<const OU: usize, const OV: usize, const OW: usize>(
        &self,
        points: Range<usize>,
        value: impl Fn(usize) -> f64,
        out: &mut [f64],
        offset: usize,
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        for p in points {
            let b = self.base[p] as usize - offset;
            let g = value(p);
            let (wu, wv, ww) = (self.w::<OU>(0, p), self.w::<OV>(1, p), self.w::<OW>(2, p));
            for k in 0..OW {
                let gk = g * ww[k];
                for j in 0..OV {
                    let c = gk * wv[j];
                    let row = b + j * nu + k * nuv;
                    let dst: &mut [f64; OU] = (&mut out[row..row + OU]).try_into().unwrap();
                    for i in 0..OU {
                        dst[i] += c * wu[i];
                    }
                }
            }
        }
    }

    pub(super) fn gather_impl<const OU: usize, const OV: usize, const OW: usize>(
        &self,
        points: Range<usize>,
        node: &[f64],
        mut apply: impl FnMut(usize, f64),
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        for p in points {
            let b = self.base[p];
            let (wu, wv, ww) = (self.w::<OU>(0, p), self.w::<OV>(1, p), self.w::<OW>(2, p));
            let mut sum = 0.0;
            for k in 0..OW {
                let mut sk = 0.0;
                for j in 0..OV {
                    let row = b as usize + j * nu + k * nuv;
                    let src: &[f64; OU] = node[row..row + OU].try_into().unwrap();
                    let mut sj = 0.0;
                    for i in 0..OU {
                        sj += src[i] * wu[i];
                    }
                    sk += sj * wv[j];
                }
                sum += sk * ww[k];
            }
            apply(p, sum);
        }
    }

    pub(super) fn gather3_impl<const OU: usize, const OV: usize, const OW: usize>(
        &self,
        points: Range<usize>,
        node: [&[f64]; 3],
        mut apply: impl FnMut(usize, DVec3),
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        for p in points {
            let b = self.base[p];
            let (wu, wv, ww) = (self.w::<OU>(0, p), self.w::<OV>(1, p), self.w::<OW>(2, p));
            let mut sum = DVec3::ZERO;
            for k in 0..OW {
                let mut sk = DVec3::ZERO;
                for j in 0..OV {
                    let row = b as usize + j * nu + k * nuv;
                    let mut sj = DVec3::ZERO;
                    for i in 0..OU {
                        let n = DVec3::new(node[0][row + i], node[1][row + i], node[2][row + i]);
                        sj += n * wu[i];
                    }
                    sk += sj * wv[j];
                }
                sum += sk * ww[k];
            }
            apply(p, sum);
        }
    }

    // Any orders (mixed degrees, Bernstein): weights are always stored then.

    #[allow(clippy::too_many_arguments)]
    pub(super) fn scatter_dyn(
        &self,
        ou: usize,
        ov: usize,
        ow: usize,
        points: Range<usize>,
        value: impl Fn(usize) -> f64,
        out: &mut [f64],
        offset: usize,
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        let [wu, wv, ww] = &self.weights;
        for p in points {
            let b = self.base[p] as usize - offset;
            let g = value(p);
            let wu = &wu[p * ou..p * ou + ou];
            for k in 0..ow {
                let gk = g * ww[p * ow + k];
                for j in 0..ov {
                    let c = gk * wv[p * ov + j];
                    let row = b + j * nu + k * nuv;
                    for (d, &wi) in out[row..row + ou].iter_mut().zip(wu) {
                        *d += c * wi;
                    }
                }
            }
        }
    }

    pub(super) fn gather_dyn(
        &self,
        ou: usize,
        ov: usize,
        ow: usize,
        points: Range<usize>,
        node: &[f64],
        mut apply: impl FnMut(usize, f64),
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        let [wu, wv, ww] = &self.weights;
        for p in points {
            let b = self.base[p];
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

    pub(super) fn gather3_dyn(
        &self,
        ou: usize,
        ov: usize,
        ow: usize,
        points: Range<usize>,
        node: [&[f64]; 3],
        mut apply: impl FnMut(usize, DVec3),
    ) {
        let (nu, nuv) = (self.dims[0], self.dims[0] * self.dims[1]);
        let [wu, wv, ww] = &self.weights;
        for p in points {
            let b = self.base[p];
            let wu = &wu[p * ou..p * ou + ou];
            let mut sum = DVec3::ZERO;
            for k in 0..ow {
                let mut sk = DVec3::ZERO;
                for j in 0..ov {
                    let row = b as usize + j * nu + k * nuv;
                    let mut sj = DVec3::ZERO;
                    for (i, &w) in wu.iter().enumerate() {
                        sj += DVec3::new(node[0][row + i], node[1][row + i], node[2][row + i]) * w;
                    }
                    sk += sj * wv[p * ov + j];
                }
                sum += sk * ww[p * ow + k];
            }
            apply(p, sum);
        }
    }
}
