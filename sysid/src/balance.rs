//! A balanced realisation of a stable continuous model: the state basis in which the
//! controllability and observability Gramians are equal and diagonal (Moore 1981). An
//! identified model's basis is whatever the subspace step and the fit left, often with
//! states scaled by 1e11 in B and 1e-12 in C; the balanced one is defined by the model's
//! input-output behaviour alone (up to the states' signs), well conditioned, and the basis
//! a state weight such as an LQR's Q = I means the same thing in on every identification.

use crate::Continuous;
use nalgebra::DMatrix;

/// The solution X of `A X + X A' + Q = 0` for a stable A (by its Kronecker form: the
/// models here have a few states).
fn lyapunov(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    let k = eye.kronecker(a) + a.kronecker(&eye);
    let rhs = -DMatrix::from_column_slice(n * n, 1, q.as_slice());
    let x = k.lu().solve(&rhs)?;
    let x = DMatrix::from_column_slice(n, n, x.as_slice());
    Some((&x + x.transpose()) * 0.5)
}

/// States scaled so that each one's row of B and column of C have the same norm: the
/// Gramians of a model scaled by 1e11 and 1e-12 would not factor in floating point.
fn equilibrated(c: &Continuous) -> Continuous {
    let n = c.a.nrows();
    let t: Vec<f64> = (0..n)
        .map(|i| {
            let (b, cc) = (c.b.row(i).norm(), c.c.column(i).norm());
            if b > 0.0 && cc > 0.0 {
                (b / cc).sqrt()
            } else {
                1.0
            }
        })
        .collect();
    // x = T x', T = diag(t): A' = T^-1 A T, B' = T^-1 B, C' = C T
    Continuous {
        a: DMatrix::from_fn(n, n, |i, j| c.a[(i, j)] * t[j] / t[i]),
        b: DMatrix::from_fn(n, c.b.ncols(), |i, j| c.b[(i, j)] / t[i]),
        c: DMatrix::from_fn(c.c.nrows(), n, |i, j| c.c[(i, j)] * t[j]),
        d: c.d.clone(),
    }
}

/// The balanced realisation of `c`, or None when it has none (A not stable, or a state
/// neither controllable nor observable enough to factor its Gramian).
pub fn balanced(c: &Continuous) -> Option<Continuous> {
    let c = equilibrated(c);
    if c.a.complex_eigenvalues().iter().any(|p| p.re >= 0.0) {
        return None;
    }
    let wc = lyapunov(&c.a, &(&c.b * c.b.transpose()))?;
    let wo = lyapunov(&c.a.transpose(), &(c.c.transpose() * &c.c))?;
    let lc = wc.cholesky()?.l();
    let lo = wo.cholesky()?.l();
    let svd = (lo.transpose() * &lc).try_svd(true, true, f64::EPSILON, 10_000)?;
    let (u, vt, s) = (svd.u?, svd.v_t?, svd.singular_values);
    if s.iter().any(|&v| !(v > 0.0 && v.is_finite())) {
        return None;
    }
    let root = DMatrix::from_diagonal(&s.map(|v| 1.0 / v.sqrt()));
    let t = &lc * vt.transpose() * &root;
    let tinv = &root * u.transpose() * lo.transpose();
    let b = Continuous { a: &tinv * &c.a * &t, b: &tinv * &c.b, c: &c.c * &t, d: c.d.clone() };
    b.a.iter().chain(b.b.iter()).chain(b.c.iter()).all(|v| v.is_finite()).then_some(b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::C64;

    /// Two modes, the second's states scaled by 1e11 and 1e-12 as an identification leaves
    /// them: balanced, the Gramians are one diagonal, the response is unchanged.
    #[test]
    fn a_badly_scaled_model_is_balanced_with_its_response_kept() {
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[0.0, 1.0, 0.0, 0.0, -400.0, -4.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1e11, 0.0, 0.0, -9e4 * 1e-11, -30.0],
        );
        let b = DMatrix::from_row_slice(4, 2, &[0.0, 0.0, 1.0, 2.0, 0.0, 0.0, 3e-11, 1e-11]);
        let cm = DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 2e11, 0.0, 0.0, 1.0, 0.0, 5e11]);
        let c = Continuous { a, b, c: cm, d: DMatrix::zeros(2, 2) };
        let bal = balanced(&c).unwrap();
        let wc = lyapunov(&bal.a, &(&bal.b * bal.b.transpose())).unwrap();
        let wo = lyapunov(&bal.a.transpose(), &(bal.c.transpose() * &bal.c)).unwrap();
        for i in 0..4 {
            for j in 0..4 {
                let scale = wc[(i, i)].max(wc[(j, j)]);
                assert!((wc[(i, j)] - wo[(i, j)]).abs() < 1e-8 * scale, "Wc {wc} Wo {wo}");
                if i != j {
                    assert!(wc[(i, j)].abs() < 1e-8 * scale, "Wc {wc}");
                }
            }
        }
        for f in [0.5, 3.0, 10.0, 40.0] {
            let s = C64::new(0.0, 2.0 * std::f64::consts::PI * f);
            let g = |m: &Continuous| crate::model::transfer(&m.a, &m.b, &m.c, &m.d, s).unwrap();
            let (g0, g1) = (g(&c), g(&bal));
            assert!((&g0 - &g1).norm() < 1e-9 * g0.norm(), "{f} Hz: {g0} against {g1}");
        }
    }

    #[test]
    fn an_unstable_model_has_no_balanced_realisation() {
        let c = Continuous {
            a: DMatrix::from_element(1, 1, 1.0),
            b: DMatrix::from_element(1, 1, 1.0),
            c: DMatrix::from_element(1, 1, 1.0),
            d: DMatrix::zeros(1, 1),
        };
        assert!(balanced(&c).is_none());
    }
}
