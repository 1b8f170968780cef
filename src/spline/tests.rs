use super::*;

/// Every basis a lattice can use, at a spread of point counts.
fn all_bases() -> Vec<AxisBasis> {
    let mut out = Vec::new();
    for degree in 1..=MAX_BSPLINE_DEGREE {
        for knots in [KnotKind::Uniform, KnotKind::Clamped] {
            for count in [degree + 1, degree + 2, 7.max(degree + 1), 13, MAX_POINTS] {
                out.push(AxisBasis::new(BasisKind::BSpline(knots), degree, count, "").unwrap());
            }
        }
    }
    for count in [2, 3, 4, 6, 10, 24, MAX_POINTS] {
        out.push(AxisBasis::new(BasisKind::Bernstein, count - 1, count, "").unwrap());
    }
    out
}

fn samples(basis: &AxisBasis) -> Vec<f64> {
    let mut t: Vec<f64> = (0..=400).map(|i| i as f64 / 400.0).collect();
    t.extend(
        basis
            .knots()
            .iter()
            .copied()
            .filter(|k| (0.0..=1.0).contains(k)),
    );
    t.extend([1e-12, 1.0 - 1e-12, 0.5 + 1e-9]);
    t
}

#[test]
fn partition_of_unity_and_linear_precision() {
    for basis in all_bases() {
        let o = basis.order();
        let mut w = vec![0.0; o];
        let mut d = vec![0.0; o];
        for t in samples(&basis) {
            let first = basis.eval(t, &mut w);
            assert!(first + o <= basis.count(), "{basis:?} t={t}");
            let sum: f64 = w.iter().sum();
            assert!(
                (sum - 1.0).abs() < 1e-13,
                "{:?} deg {} t={t}: Σ={sum}",
                basis.kind(),
                basis.degree()
            );
            assert!(
                w.iter().all(|&x| x >= -1e-15),
                "negative basis value at t={t}"
            );
            // Linear precision: control values at the Greville abscissae reproduce t.
            let g = basis.greville();
            let lin: f64 = w.iter().enumerate().map(|(i, x)| x * g[first + i]).sum();
            assert!(
                (lin - t).abs() < 1e-13,
                "{:?} deg {} n {} t={t}: {lin}",
                basis.kind(),
                basis.degree(),
                basis.count()
            );
            // Same values from the derivative evaluator; Σ B' = 0 and Σ ξ B' = 1.
            let mut w2 = vec![0.0; o];
            let first2 = basis.eval_with_derivatives(t, &mut w2, &mut d);
            assert_eq!(first, first2);
            for (a, b) in w.iter().zip(&w2) {
                assert!((a - b).abs() < 1e-14);
            }
            let scale = d.iter().map(|x| x.abs()).sum::<f64>().max(1.0);
            assert!(d.iter().sum::<f64>().abs() < 1e-12 * scale, "Σ B' at t={t}");
            let dlin: f64 = d.iter().enumerate().map(|(i, x)| x * g[first + i]).sum();
            assert!(
                (dlin - 1.0).abs() < 1e-11 * scale,
                "Σ ξ B' = {dlin} at t={t}"
            );
        }
    }
}

#[test]
fn derivatives_match_finite_differences() {
    for basis in all_bases() {
        let o = basis.order();
        let n = basis.count();
        let full = |t: f64| {
            let mut w = vec![0.0; o];
            let first = basis.eval(t, &mut w);
            let mut f = vec![0.0; n];
            f[first..first + o].copy_from_slice(&w);
            f
        };
        let h = 1e-6;
        for i in 1..40 {
            let t = (i as f64 + 0.37) / 41.0;
            // Skip points within h of a knot, where a low-degree basis has a kink.
            if basis.knots().iter().any(|k| (k - t).abs() < 4.0 * h) {
                continue;
            }
            let mut w = vec![0.0; o];
            let mut d = vec![0.0; o];
            let first = basis.eval_with_derivatives(t, &mut w, &mut d);
            let (fp, fm) = (full(t + h), full(t - h));
            let scale = d.iter().map(|x| x.abs()).fold(1.0, f64::max);
            for r in 0..o {
                let fd = (fp[first + r] - fm[first + r]) / (2.0 * h);
                assert!(
                    (fd - d[r]).abs() < 1e-6 * scale,
                    "{:?} deg {} n {n} t={t} r={r}: {} vs {fd}",
                    basis.kind(),
                    basis.degree(),
                    d[r]
                );
            }
        }
    }
}

#[test]
fn uniform_cubic_fast_path_equals_cox_de_boor() {
    for count in [4, 5, 10, 64] {
        let basis = AxisBasis::new(BasisKind::BSpline(KnotKind::Uniform), 3, count, "").unwrap();
        assert!(basis.is_uniform_cubic());
        let mut fast = [0.0; 4];
        let mut general = [0.0; 4];
        for i in 0..=1000 {
            let t = i as f64 / 1000.0;
            let first = basis.eval(t, &mut fast);
            let span = find_span(basis.knots(), 3, count, t);
            bspline::basis_funs(basis.knots(), 3, span, t, &mut general);
            assert_eq!(first, span - 3, "t={t}");
            for r in 0..4 {
                assert!(
                    (fast[r] - general[r]).abs() < 1e-14,
                    "t={t}: {} vs {}",
                    fast[r],
                    general[r]
                );
            }
        }
    }
}

#[test]
fn greville_spans_the_box() {
    let clamped = AxisBasis::new(BasisKind::BSpline(KnotKind::Clamped), 3, 10, "").unwrap();
    assert_eq!(clamped.greville()[0], 0.0);
    assert_eq!(*clamped.greville().last().unwrap(), 1.0);
    // Uniform cubic, 10 points: 7 spans of 1/7, Greville at (i - 1)/7.
    let uniform = AxisBasis::new(BasisKind::BSpline(KnotKind::Uniform), 3, 10, "").unwrap();
    for (i, g) in uniform.greville().iter().enumerate() {
        assert!((g - (i as f64 - 1.0) / 7.0).abs() < 1e-15);
    }
}

#[test]
fn invalid_bases_are_refused_with_the_field() {
    let bs = BasisKind::BSpline(KnotKind::Uniform);
    let cases = [
        (bs, 0, 4, "degree[1]"),
        (bs, 6, 10, "degree[1]"),
        (bs, 3, 1, "dims[1]"),
        (bs, 3, 65, "dims[1]"),
        (bs, 3, 3, "dims[1]"),
        (BasisKind::Bernstein, 3, 5, "degree[1]"),
    ];
    for (kind, degree, count, field) in cases {
        match AxisBasis::new(kind, degree, count, "[1]") {
            Err(crate::Error::Lattice { field: f, message }) => {
                assert_eq!(f, field, "{message}");
            }
            other => panic!("{kind:?} d{degree} n{count}: expected a lattice error, got {other:?}"),
        }
    }
}
