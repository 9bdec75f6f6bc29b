//! The identified models: discrete `x[k+1] = A x[k] + B u[k], y[k] = C x[k] + D u[k]` at a
//! sample time, and its continuous-time equivalent.

use crate::C64;
use nalgebra::{DMatrix, DVector};

/// A discrete-time state-space model at sample time `ts` [s].
#[derive(Clone, Debug, PartialEq)]
pub struct Discrete {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
    pub ts: f64,
}

/// A continuous-time state-space model `dx/dt = A x + B u, y = C x + D u`.
#[derive(Clone, Debug, PartialEq)]
pub struct Continuous {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
}

/// `C (zI - A)^{-1} B + D` at one complex point; None where `zI - A` is singular.
pub fn transfer(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>, d: &DMatrix<f64>, z: C64) -> Option<DMatrix<C64>> {
    let cx = |m: &DMatrix<f64>| m.map(|v| C64::new(v, 0.0));
    let n = a.nrows();
    let m = DMatrix::<C64>::identity(n, n) * z - cx(a);
    let x = m.lu().solve(&cx(b))?;
    Some(cx(c) * x + cx(d))
}

impl Discrete {
    pub fn n(&self) -> usize {
        self.a.nrows()
    }
    pub fn m(&self) -> usize {
        self.b.ncols()
    }
    pub fn p(&self) -> usize {
        self.c.nrows()
    }

    /// The frequency response at `f` [Hz]: `G(e^{j 2 pi f ts})`, p x m.
    pub fn frf(&self, f: f64) -> Option<DMatrix<C64>> {
        transfer(&self.a, &self.b, &self.c, &self.d, C64::from_polar(1.0, 2.0 * std::f64::consts::PI * f * self.ts))
    }

    pub fn poles(&self) -> Vec<C64> {
        self.a.complex_eigenvalues().iter().copied().collect()
    }

    /// Largest pole magnitude (stable below 1).
    pub fn spectral_radius(&self) -> f64 {
        self.poles().iter().fold(0.0, |r, p| r.max(p.norm()))
    }

    /// Output-error simulation from rest: `u[j]` is input j's samples; returns `y[i]`.
    pub fn simulate(&self, u: &[&[f64]]) -> Vec<Vec<f64>> {
        let len = u.first().map_or(0, |c| c.len());
        let (n, p) = (self.n(), self.p());
        let mut x = DVector::<f64>::zeros(n);
        let mut y = vec![Vec::with_capacity(len); p];
        let mut uk = DVector::<f64>::zeros(self.m());
        for k in 0..len {
            for (j, col) in u.iter().enumerate() {
                uk[j] = col[k];
            }
            let yk = &self.c * &x + &self.d * &uk;
            for (i, yi) in y.iter_mut().enumerate() {
                yi.push(yk[i]);
            }
            x = &self.a * &x + &self.b * &uk;
        }
        y
    }
}

impl Continuous {
    /// The frequency response at `f` [Hz]: `G(j 2 pi f)`, p x m.
    pub fn frf(&self, f: f64) -> Option<DMatrix<C64>> {
        transfer(&self.a, &self.b, &self.c, &self.d, C64::new(0.0, 2.0 * std::f64::consts::PI * f))
    }

    pub fn poles(&self) -> Vec<C64> {
        self.a.complex_eigenvalues().iter().copied().collect()
    }
}

/// Fit in percent, `100 (1 - |y - yhat| / |y - mean(y)|)` (100 = perfect, 0 = the mean).
pub fn fit_percent(y: &[f64], yhat: &[f64]) -> f64 {
    let mean = y.iter().sum::<f64>() / y.len().max(1) as f64;
    let err: f64 = y.iter().zip(yhat).map(|(a, b)| (a - b).powi(2)).sum();
    let var: f64 = y.iter().map(|a| (a - mean).powi(2)).sum();
    100.0 * (1.0 - (err / var.max(1e-300)).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_order_response_and_simulation_match_their_formulas() {
        // x[k+1] = 0.9 x + u, y = x: G(z) = 1 / (z - 0.9); step response 1 - 0.9^k over 0.1
        let m = Discrete {
            a: DMatrix::from_element(1, 1, 0.9),
            b: DMatrix::from_element(1, 1, 1.0),
            c: DMatrix::from_element(1, 1, 1.0),
            d: DMatrix::zeros(1, 1),
            ts: 1e-3,
        };
        let f = 50.0;
        let z = C64::from_polar(1.0, 2.0 * std::f64::consts::PI * f * 1e-3);
        assert!((m.frf(f).unwrap()[(0, 0)] - C64::new(1.0, 0.0) / (z - 0.9)).norm() < 1e-12);
        let u = vec![1.0; 5];
        let y = m.simulate(&[&u]);
        for (k, yk) in y[0].iter().enumerate() {
            assert!((yk - (1.0 - 0.9f64.powi(k as i32)) / 0.1).abs() < 1e-12, "k = {k}");
        }
        assert!((fit_percent(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0]) - 100.0).abs() < 1e-12);
        assert!(fit_percent(&[1.0, 2.0, 3.0], &[2.0, 2.0, 2.0]).abs() < 1e-12);
    }
}
