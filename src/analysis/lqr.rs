//! Discrete-time LQR and steady-state Kalman gains from the discrete algebraic Riccati
//! equation `P = A'PA - A'PB (R + B'PB)^-1 B'PA + Q`, solved by the structured doubling
//! algorithm (quadratic convergence; plain iteration needs tens of thousands of steps for a
//! plant sampled at 1 kHz whose slowest pole is at 7 rad/s).

use super::AnalysisError;
use nalgebra::DMatrix;

/// The stabilising solution P of the DARE, checked by its residual.
pub fn dare(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<DMatrix<f64>, AnalysisError> {
    let n = a.nrows();
    let rinv = r.clone().try_inverse().ok_or(AnalysisError::Singular("R"))?;
    let (mut ak, mut gk, mut hk) = (a.clone(), b * rinv * b.transpose(), q.clone());
    let eye = DMatrix::<f64>::identity(n, n);
    for _ in 0..200 {
        let w = (&eye + &gk * &hk)
            .try_inverse()
            .ok_or(AnalysisError::Singular("I + G H in the Riccati iteration (is (A, B) stabilisable?)"))?;
        let a_next = &ak * &w * &ak;
        let g_next = &gk + &ak * &w * &gk * ak.transpose();
        let h_next = &hk + ak.transpose() * &hk * &w * &ak;
        let change = (&h_next - &hk).norm() / h_next.norm().max(1e-300);
        (ak, gk, hk) = (a_next, g_next, h_next);
        if change < 1e-15 {
            break;
        }
    }
    let p = (&hk + hk.transpose()) * 0.5;
    let res = riccati_residual(a, b, q, r, &p);
    if !res.is_finite() || res > 1e-8 {
        return Err(AnalysisError::Riccati(res));
    }
    Ok(p)
}

/// ||A'PA - A'PB (R + B'PB)^-1 B'PA + Q - P|| / ||P||.
pub fn riccati_residual(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>, p: &DMatrix<f64>) -> f64 {
    let Some(s) = (r + b.transpose() * p * b).try_inverse() else { return f64::INFINITY };
    let rhs = a.transpose() * p * a - a.transpose() * p * b * s * b.transpose() * p * a + q;
    (rhs - p).norm() / p.norm().max(1e-300)
}

/// State-feedback gain K (u = -K x) of the discrete LQR.
pub fn lqr(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<DMatrix<f64>, AnalysisError> {
    let p = dare(a, b, q, r)?;
    let s = (r + b.transpose() * &p * b).try_inverse().ok_or(AnalysisError::Singular("R + B'PB"))?;
    Ok(s * b.transpose() * p * a)
}

/// Predictor gain L of the steady-state Kalman filter for `x+ = A x + w`, `y = C x + v`
/// (cov w = W, cov v = V): `xhat+ = A xhat + B u + L (y - C xhat)`.
pub fn kalman(a: &DMatrix<f64>, c: &DMatrix<f64>, w: &DMatrix<f64>, v: &DMatrix<f64>) -> Result<DMatrix<f64>, AnalysisError> {
    let p = dare(&a.transpose(), &c.transpose(), w, v)?;
    let s = (c * &p * c.transpose() + v).try_inverse().ok_or(AnalysisError::Singular("C P C' + V"))?;
    Ok(a * p * c.transpose() * s)
}

/// Largest eigenvalue modulus.
pub fn spectral_radius(m: &DMatrix<f64>) -> f64 {
    if m.nrows() == 0 {
        return 0.0;
    }
    m.complex_eigenvalues().iter().map(|z| z.norm()).fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_riccati_has_its_closed_form() {
        // p = a^2 p - a^2 b^2 p^2 / (r + b^2 p) + q  <=>  b^2 p^2 + (r (1 - a^2) - q b^2) p - q r = 0
        let (a, b, q, r) = (1.2f64, 0.5, 2.0, 3.0);
        let (qa, qb, qc) = (b * b, r * (1.0 - a * a) - q * b * b, -q * r);
        let want = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        let m = |x: f64| DMatrix::from_element(1, 1, x);
        let p = dare(&m(a), &m(b), &m(q), &m(r)).unwrap();
        assert!((p[(0, 0)] - want).abs() < 1e-12 * want, "{} vs {want}", p[(0, 0)]);
        let k = lqr(&m(a), &m(b), &m(q), &m(r)).unwrap();
        assert!((k[(0, 0)] - b * want * a / (r + b * b * want)).abs() < 1e-12);
        assert!((a - b * k[(0, 0)]).abs() < 1.0);
    }

    #[test]
    fn lqr_stabilises_a_double_integrator() {
        let h = 1e-3;
        let a = DMatrix::from_row_slice(2, 2, &[1.0, h, 0.0, 1.0]);
        let b = DMatrix::from_row_slice(2, 1, &[h * h / 2.0, h]);
        let k = lqr(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap();
        assert!(spectral_radius(&(&a - &b * &k)) < 1.0);
        assert!(spectral_radius(&a) >= 1.0);
    }
}
