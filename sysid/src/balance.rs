//! A balanced realisation of a stable continuous model: the state basis in which the
//! controllability and observability Gramians are equal and diagonal (Moore 1981). An
//! identified model's basis is whatever the subspace step and the fit left, often with
//! states scaled by 1e11 in B and 1e-12 in C; the balanced one is defined by the model's
//! input-output behaviour alone (up to the states' signs), well conditioned, and the basis
//! a state weight such as an LQR's Q = I means the same thing in on every identification.

use crate::{Continuous, Discrete};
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

/// The solution X of the discrete `A X A' - X + Q = 0` for a stable A (Kronecker form).
fn stein(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let k = DMatrix::<f64>::identity(n * n, n * n) - a.kronecker(a);
    let x = k.lu().solve(&DMatrix::from_column_slice(n * n, 1, q.as_slice()))?;
    let x = DMatrix::from_column_slice(n, n, x.as_slice());
    Some((&x + x.transpose()) * 0.5)
}

/// The balancing transformation from the Gramians: (T, T^-1, Hankel singular values, largest
/// first), so that `T^-1 A T` is balanced.
fn transformation(wc: &DMatrix<f64>, wo: &DMatrix<f64>) -> Option<(DMatrix<f64>, DMatrix<f64>, Vec<f64>)> {
    let lc = wc.clone().cholesky()?.l();
    let lo = wo.clone().cholesky()?.l();
    let svd = (lo.transpose() * &lc).try_svd(true, true, f64::EPSILON, 10_000)?;
    let (u, vt, s) = (svd.u?, svd.v_t?, svd.singular_values);
    if s.iter().any(|&v| !(v > 0.0 && v.is_finite())) {
        return None;
    }
    let root = DMatrix::from_diagonal(&s.map(|v| 1.0 / v.sqrt()));
    Some((&lc * vt.transpose() * &root, &root * u.transpose() * lo.transpose(), s.iter().copied().collect()))
}

fn finite(m: &[&DMatrix<f64>]) -> bool {
    m.iter().all(|m| m.iter().all(|v| v.is_finite()))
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
    let (t, tinv, _) = transformation(&wc, &wo)?;
    let b = Continuous { a: &tinv * &c.a * &t, b: &tinv * &c.b, c: &c.c * &t, d: c.d.clone() };
    finite(&[&b.a, &b.b, &b.c]).then_some(b)
}

/// A stable discrete model in its balanced basis with its Hankel singular values (largest
/// first): the states in that order, so that keeping the first k is balanced truncation
/// (Moore 1981; the error of the response bounded by twice the sum of those dropped).
pub fn balanced_discrete(d: &Discrete) -> Option<(Discrete, Vec<f64>)> {
    if d.a.complex_eigenvalues().iter().any(|p| p.norm() >= 1.0) {
        return None;
    }
    // the Gramians of a badly scaled model do not factor: equilibrated first, as above
    let e = equilibrated(&Continuous { a: d.a.clone(), b: d.b.clone(), c: d.c.clone(), d: d.d.clone() });
    let wc = stein(&e.a, &(&e.b * e.b.transpose()))?;
    let wo = stein(&e.a.transpose(), &(e.c.transpose() * &e.c))?;
    let (t, tinv, hsv) = transformation(&wc, &wo)?;
    let b = Discrete { a: &tinv * &e.a * &t, b: &tinv * &e.b, c: &e.c * &t, d: e.d.clone(), ts: d.ts };
    finite(&[&b.a, &b.b, &b.c]).then_some((b, hsv))
}

/// The first `k` states of a balanced model ([`balanced_discrete`]).
pub fn truncated(d: &Discrete, k: usize) -> Discrete {
    Discrete { a: d.a.view((0, 0), (k, k)).into(), b: d.b.rows(0, k).into(), c: d.c.columns(0, k).into(), d: d.d.clone(), ts: d.ts }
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

    /// An order-3 discrete model: one mode of the surrogate's kind and a spurious real pole at
    /// -0.4 that barely reaches the output, as a fit above the minimal order leaves one. The
    /// balanced truncation to 2 states drops it (the smallest Hankel singular value) and keeps
    /// the response within twice that value.
    #[test]
    fn balanced_truncation_drops_a_weak_negative_real_pole() {
        let (r, th) = (0.995f64, 0.02f64);
        let a = DMatrix::from_row_slice(3, 3, &[r * th.cos(), -r * th.sin(), 0.0, r * th.sin(), r * th.cos(), 0.0, 0.0, 0.0, -0.4]);
        let b = DMatrix::from_row_slice(3, 1, &[1e-3, 0.0, 1e-6]);
        let c = DMatrix::from_row_slice(1, 3, &[1.0, 0.5, 1e-3]);
        let d = Discrete { a, b, c, d: DMatrix::zeros(1, 1), ts: 1e-3 };
        let (bal, hsv) = balanced_discrete(&d).unwrap();
        assert!(hsv.windows(2).all(|w| w[0] >= w[1]) && hsv[2] < 1e-6 * hsv[0], "{hsv:?}");
        let two = truncated(&bal, 2);
        assert!(two.poles().iter().all(|p| p.re > 0.0), "the spurious pole is gone: {:?}", two.poles());
        for f in [0.5, 5.0, 50.0, 400.0] {
            let (g3, g2) = (d.frf(f).unwrap()[(0, 0)], two.frf(f).unwrap()[(0, 0)]);
            assert!((g3 - g2).norm() <= 2.0 * hsv[2] * (1.0 + 1e-9), "{f} Hz: {g3} against {g2} (bound {})", 2.0 * hsv[2]);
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
