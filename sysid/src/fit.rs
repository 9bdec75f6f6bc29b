//! The prediction-error refinement: Levenberg-Marquardt on the weighted output error of the
//! periodic data, `sum_k |W_k (Y_k - G(z_k) U_k)|^2`, over every entry of A, B, C (and D).
//! With `W_k` the inverse noise standard deviation of each line and output this is the
//! maximum-likelihood estimate for periodic data with output noise; for a periodic steady
//! state it is the frequency-domain form of the time-domain output-error criterion.
//!
//! The full parametrisation is redundant (any similarity transform gives the same G); the
//! Marquardt damping keeps the normal equations regular along those directions. Steps that
//! would leave the model unstable are refused.

use crate::subspace::Problem;
use crate::{Discrete, IdError, C64};
use nalgebra::{DMatrix, DVector};

/// What the refinement did.
#[derive(Clone, Debug)]
pub struct Refined {
    pub model: Discrete,
    pub iterations: usize,
    /// weighted cost at the start and at the end
    pub cost_start: f64,
    pub cost: f64,
    /// the cost per degree of freedom: about 1 when the model explains all but the noise
    pub cost_per_dof: f64,
}

struct Layout {
    n: usize,
    m: usize,
    p: usize,
    feedthrough: bool,
}

impl Layout {
    fn len(&self) -> usize {
        self.n * self.n + self.n * self.m + self.p * self.n + if self.feedthrough { self.p * self.m } else { 0 }
    }
    fn pack(&self, d: &Discrete) -> DVector<f64> {
        let mut v: Vec<f64> = vec![];
        for mat in [&d.a, &d.b, &d.c] {
            v.extend(mat.transpose().iter());
        }
        if self.feedthrough {
            v.extend(d.d.transpose().iter());
        }
        DVector::from_vec(v)
    }
    fn unpack(&self, v: &DVector<f64>, ts: f64) -> Discrete {
        let (n, m, p) = (self.n, self.m, self.p);
        let take = |at: usize, r: usize, c: usize| DMatrix::from_row_slice(r, c, &v.as_slice()[at..at + r * c]);
        let d = if self.feedthrough { take(n * n + n * m + p * n, p, m) } else { DMatrix::zeros(p, m) };
        Discrete { a: take(0, n, n), b: take(n * n, n, m), c: take(n * n + n * m, p, n), d, ts }
    }
}

/// Residuals (real, imaginary per line and output) and, when asked, their Jacobian.
fn residuals(pb: &Problem, lay: &Layout, d: &Discrete, jac: bool) -> Option<(DVector<f64>, Option<DMatrix<f64>>)> {
    let sp = pb.spectra;
    let (n, m, p) = (lay.n, lay.m, lay.p);
    let rows = 2 * p * sp.lines();
    let mut r = DVector::<f64>::zeros(rows);
    let mut j = if jac { Some(DMatrix::<f64>::zeros(rows, lay.len())) } else { None };
    let cx = |v: &DMatrix<f64>| v.map(|e| C64::new(e, 0.0));
    let (a, b, c, dd) = (cx(&d.a), cx(&d.b), cx(&d.c), cx(&d.d));
    for l in 0..sp.lines() {
        let z = C64::from_polar(1.0, std::f64::consts::TAU * sp.f_hz[l] * sp.ts);
        let lu = (DMatrix::<C64>::identity(n, n) * z - &a).lu();
        let x = lu.solve(&(&b * &sp.u[l]))?;
        let gu = &c * &x + &dd * &sp.u[l];
        let phi = if jac { Some(lu.solve(&DMatrix::<C64>::identity(n, n))?) } else { None };
        let phi = phi.map(|inv| &c * inv);
        for i in 0..p {
            let w = pb.weights[l][i];
            let e = (sp.y[l][i] - gu[i]) * w;
            let row = 2 * (l * p + i);
            r[row] = e.re;
            r[row + 1] = e.im;
            let (Some(jm), Some(phi)) = (j.as_mut(), phi.as_ref()) else { continue };
            let mut put = |col: usize, v: C64| {
                jm[(row, col)] = -w * v.re;
                jm[(row + 1, col)] = -w * v.im;
            };
            for a_ in 0..n {
                for b_ in 0..n {
                    put(a_ * n + b_, phi[(i, a_)] * x[b_]);
                }
                for b_ in 0..m {
                    put(n * n + a_ * m + b_, phi[(i, a_)] * sp.u[l][b_]);
                }
            }
            for b_ in 0..n {
                put(n * n + n * m + i * n + b_, x[b_]);
            }
            if lay.feedthrough {
                for b_ in 0..m {
                    put(n * n + n * m + p * n + i * m + b_, sp.u[l][b_]);
                }
            }
        }
    }
    Some((r, j))
}

/// Refines `start` (stable) for at most `max_iterations` Levenberg-Marquardt steps, until a
/// step gains less than 1e-8 of the cost; `progress(iteration, cost)` after each.
pub fn refine(pb: &Problem, start: &Discrete, max_iterations: usize, progress: &mut dyn FnMut(usize, f64)) -> Result<Refined, IdError> {
    let lay = Layout { n: start.n(), m: start.m(), p: start.p(), feedthrough: pb.feedthrough };
    let numerical = |why: &str| IdError::Numerical { step: "the prediction-error fit", why: why.into() };
    let (r0, _) = residuals(pb, &lay, start, false).ok_or_else(|| numerical("the start model has a pole on an excited line"))?;
    let cost_start = r0.norm_squared();
    let mut normal = |_: &DVector<f64>, model: &Discrete| {
        let (r, j) = residuals(pb, &lay, model, true)?;
        let j = j.expect("asked for");
        Some((j.tr_mul(&j), j.tr_mul(&r)))
    };
    let mut trial = |theta: &DVector<f64>| {
        let model = lay.unpack(theta, start.ts);
        let cost = if model.spectral_radius() < 1.0 { residuals(pb, &lay, &model, false).map(|(r, _)| r.norm_squared()) } else { None };
        cost.map(|c| (c, model))
    };
    let end = crate::lm::minimise(lay.pack(start), cost_start, start.clone(), max_iterations, &mut normal, &mut trial, progress);
    let (model, cost, iterations) = (end.at, end.cost, end.iterations);
    // each line's complex residual has the noise variance of the weights in its two parts
    // together: one degree of freedom per line and output, less the parameters (a pair per
    // line's real equations), less the n^2 that only change the state basis
    let dof = (lay.p * pb.spectra.lines()).saturating_sub((lay.len() - lay.n * lay.n).div_ceil(2)).max(1);
    Ok(Refined { model, iterations, cost_start, cost, cost_per_dof: cost / dof as f64 })
}
