//! Levenberg-Marquardt with Marquardt's damping (scaled by the normal matrix's diagonal),
//! shared by the frequency-domain output-error fit and the time-domain prediction-error fit.

use nalgebra::{DMatrix, DVector};

/// `J^T J` and `J^T r` at a point (None: stop there).
pub type Normal<'a, T> = &'a mut dyn FnMut(&DVector<f64>, &T) -> Option<(DMatrix<f64>, DVector<f64>)>;
/// A candidate's cost and what goes with it (None: refused).
pub type Trial<'a, T> = &'a mut dyn FnMut(&DVector<f64>) -> Option<(f64, T)>;

/// Where the minimisation ended.
pub struct Minimum<T> {
    pub theta: DVector<f64>,
    pub cost: f64,
    /// what the last accepted trial returned beside its cost (the model, its sums)
    pub at: T,
    pub iterations: usize,
}

/// From `theta` (cost `cost`, `at` what goes with it), at most `max_iterations` steps, until
/// one gains less than 1e-8 of the cost. `normal(theta, at)` gives `J^T J` and `J^T r` of the
/// residuals r (None: stop); `trial(theta)` the cost of a candidate and what goes with it
/// (None: refused, e.g. an unstable model); `progress(iteration, cost)` after each step.
pub fn minimise<T>(
    theta: DVector<f64>,
    cost: f64,
    at: T,
    max_iterations: usize,
    normal: Normal<T>,
    trial: Trial<T>,
    progress: &mut dyn FnMut(usize, f64),
) -> Minimum<T> {
    let mut m = Minimum { theta, cost, at, iterations: 0 };
    let mut lambda = 1e-3;
    while m.iterations < max_iterations {
        m.iterations += 1;
        let Some((h, g)) = normal(&m.theta, &m.at) else { break };
        let mut improved = false;
        while lambda < 1e10 {
            let mut damped = h.clone();
            for k in 0..damped.nrows() {
                damped[(k, k)] += lambda * h[(k, k)].max(1e-12 * h.max());
            }
            // the Gauss-Newton step of the damped normal equations: (J^T J + D) s = -J^T r
            let Some(step) = damped.cholesky().map(|ch| ch.solve(&-&g)) else {
                lambda *= 10.0;
                continue;
            };
            let candidate = &m.theta + &step;
            match trial(&candidate) {
                Some((c, at)) if c < m.cost => {
                    improved = (m.cost - c) / m.cost > 1e-8;
                    (m.theta, m.cost, m.at) = (candidate, c, at);
                    lambda = (lambda / 10.0).max(1e-12);
                    break;
                }
                _ => lambda *= 10.0,
            }
        }
        progress(m.iterations, m.cost);
        if !improved {
            break;
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_an_exponential_by_least_squares() {
        // y = a exp(b t) from a = 1, b = 0 to the data's a = 2, b = -0.5
        let t: Vec<f64> = (0..20).map(|k| k as f64 * 0.25).collect();
        let y: Vec<f64> = t.iter().map(|t| 2.0 * (-0.5 * t).exp()).collect();
        let res = |th: &DVector<f64>| DVector::from_iterator(t.len(), t.iter().zip(&y).map(|(t, y)| th[0] * (th[1] * t).exp() - y));
        let mut normal = |th: &DVector<f64>, _: &()| {
            let j = DMatrix::from_fn(t.len(), 2, |i, c| if c == 0 { (th[1] * t[i]).exp() } else { th[0] * t[i] * (th[1] * t[i]).exp() });
            Some((j.tr_mul(&j), j.tr_mul(&res(th))))
        };
        let mut trial = |th: &DVector<f64>| Some((res(th).norm_squared(), ()));
        let start = DVector::from_vec(vec![1.0, 0.0]);
        let c0 = res(&start).norm_squared();
        let m = minimise(start, c0, (), 100, &mut normal, &mut trial, &mut |_, _| {});
        assert!((m.theta[0] - 2.0).abs() < 1e-6 && (m.theta[1] + 0.5).abs() < 1e-6, "{:?}", m.theta);
    }
}
