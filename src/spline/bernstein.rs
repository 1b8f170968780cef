//! Bernstein polynomials `C(n,i) tⁱ (1-t)ⁿ⁻ⁱ`, evaluated by the triangular (de Casteljau)
//! recurrence, which is stable up to the highest degree a lattice allows (63).

/// All `degree + 1` Bernstein polynomials at `t` into `out[..=degree]`.
pub fn bernstein_basis(degree: usize, t: f64, out: &mut [f64]) {
    let s = 1.0 - t;
    out[0] = 1.0;
    for j in 1..=degree {
        let mut saved = 0.0;
        for o in out.iter_mut().take(j) {
            let temp = *o;
            *o = saved + s * temp;
            saved = t * temp;
        }
        out[j] = saved;
    }
}

/// Values and derivatives: `B'_{i,n} = n (B_{i-1,n-1} - B_{i,n-1})`.
pub fn bernstein_with_derivatives(degree: usize, t: f64, values: &mut [f64], derivs: &mut [f64]) {
    if degree == 0 {
        values[0] = 1.0;
        derivs[0] = 0.0;
        return;
    }
    bernstein_basis(degree - 1, t, values);
    let n = degree as f64;
    for i in 0..=degree {
        let a = if i >= 1 { values[i - 1] } else { 0.0 };
        let b = if i < degree { values[i] } else { 0.0 };
        derivs[i] = n * (a - b);
    }
    bernstein_basis(degree, t, values);
}
