//! The prediction-error method in the time domain, on the innovations form
//! `x[k+1] = A x[k] + B u[k] + K e[k]`, `y[k] = C x[k] + D u[k] + e[k]`: Levenberg-Marquardt
//! on the one-step prediction errors `e[k]` over A, B, C, K (and D), the Jacobian from the
//! predictor's sensitivity recursions. K models coloured output noise, which the
//! frequency-domain output error of [`crate::fit`] takes as white per line; that fit is the
//! start (with K = 0). Outputs are weighted by the inverse rms of their start residual, so
//! that outputs in different units count alike.

use crate::{Discrete, IdError};
use nalgebra::{DMatrix, DVector};
use std::ops::Range;

/// The refined model, its Kalman gain, and the cost on the way.
#[derive(Clone, Debug)]
pub struct Predictor {
    pub model: Discrete,
    pub k: DMatrix<f64>,
    pub iterations: usize,
    /// weighted sum of squared prediction errors at the start (K = 0) and at the end
    pub cost_start: f64,
    pub cost: f64,
    /// rms of each output's one-step prediction error at the end [output unit]
    pub rms_error: Vec<f64>,
}

struct Data<'a> {
    u: &'a [&'a [f64]],
    y: &'a [&'a [f64]],
    /// samples whose errors count (the predictor runs from sample 0)
    span: Range<usize>,
    w: Vec<f64>,
}

/// Parameter vector <-> matrices, in the order A, B, C, K, (D), each row-major.
#[derive(Clone, Copy)]
struct Dims {
    n: usize,
    m: usize,
    p: usize,
    d: bool,
}

impl Dims {
    fn len(&self) -> usize {
        self.n * self.n + self.n * self.m + self.p * self.n + self.n * self.p + if self.d { self.p * self.m } else { 0 }
    }
}

struct Params {
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    k: Vec<f64>,
    d: Vec<f64>,
}

impl Params {
    fn of(m: &Discrete, k: &DMatrix<f64>) -> Params {
        let rm = |x: &DMatrix<f64>| x.transpose().iter().copied().collect::<Vec<f64>>();
        Params { a: rm(&m.a), b: rm(&m.b), c: rm(&m.c), k: rm(k), d: rm(&m.d) }
    }
    fn vector(&self, dims: Dims) -> DVector<f64> {
        let mut v: Vec<f64> = [&self.a, &self.b, &self.c, &self.k].iter().flat_map(|x| x.iter().copied()).collect();
        if dims.d {
            v.extend(&self.d);
        }
        DVector::from_vec(v)
    }
    fn from_vector(v: &DVector<f64>, dims: Dims, d_fixed: &[f64]) -> Params {
        let Dims { n, m, p, d } = dims;
        let mut at = 0;
        let mut take = |len: usize| {
            let s = v.as_slice()[at..at + len].to_vec();
            at += len;
            s
        };
        let (a, b, c, k) = (take(n * n), take(n * m), take(p * n), take(n * p));
        let d = if d { take(p * m) } else { d_fixed.to_vec() };
        Params { a, b, c, k, d }
    }
    fn model(&self, dims: Dims, ts: f64) -> (Discrete, DMatrix<f64>) {
        let Dims { n, m, p, .. } = dims;
        let mk = |r: usize, c: usize, x: &[f64]| DMatrix::from_row_slice(r, c, x);
        (Discrete { a: mk(n, n, &self.a), b: mk(n, m, &self.b), c: mk(p, n, &self.c), d: mk(p, m, &self.d), ts }, mk(n, p, &self.k))
    }
}

/// `out = M x` for row-major `M` (out.len() rows), added to `out` when `add`.
fn matvec(mat: &[f64], x: &[f64], out: &mut [f64], add: bool) {
    let cols = x.len();
    for (o, row) in out.iter_mut().zip(mat.chunks_exact(cols)) {
        let v: f64 = row.iter().zip(x).map(|(a, b)| a * b).sum();
        *o = if add { *o + v } else { v };
    }
}

/// The predictor's state and, for the Jacobian, its sensitivities per parameter.
struct Run {
    xh: Vec<f64>,
    next: Vec<f64>,
    e: Vec<f64>,
    /// d xhat / d theta_q: one n-vector per parameter
    xi: Vec<f64>,
    xi_next: Vec<f64>,
    /// d e / d theta_q: one p-vector per parameter
    de: Vec<f64>,
}

/// Offsets of B, C, K, D in the parameter vector.
fn offsets(d: Dims) -> (usize, usize, usize, usize) {
    let (n, m, p) = (d.n, d.m, d.p);
    (n * n, n * n + n * m, n * n + n * m + p * n, n * n + n * m + p * n + n * p)
}

impl Run {
    fn new(dims: Dims, jac: bool) -> Run {
        let np = if jac { dims.len() } else { 0 };
        Run {
            xh: vec![0.0; dims.n],
            next: vec![0.0; dims.n],
            e: vec![0.0; dims.p],
            xi: vec![0.0; np * dims.n],
            xi_next: vec![0.0; np * dims.n],
            de: vec![0.0; np * dims.p],
        }
    }

    /// e = y - C xhat - D u, and de/dtheta = -C xi - (dC) xhat - (dD) u.
    fn errors(&mut self, x: &Params, dims: Dims, y: &[f64], u: &[f64]) {
        let (n, m, p) = (dims.n, dims.m, dims.p);
        matvec(&x.c, &self.xh, &mut self.e, false);
        matvec(&x.d, u, &mut self.e, true);
        self.e.iter_mut().zip(y).for_each(|(e, y)| *e = y - *e);
        if self.xi.is_empty() {
            return;
        }
        for (xi, de) in self.xi.chunks_exact(n).zip(self.de.chunks_exact_mut(p)) {
            matvec(&x.c, xi, de, false);
            de.iter_mut().for_each(|v| *v = -*v);
        }
        let (_, oc, _, od) = offsets(dims);
        for i in 0..p {
            for (j, xh) in self.xh.iter().enumerate() {
                self.de[(oc + i * n + j) * p + i] -= xh;
            }
            if dims.d {
                for (j, uj) in u.iter().enumerate() {
                    self.de[(od + i * m + j) * p + i] -= uj;
                }
            }
        }
    }

    /// x[t+1] = A x + B u + K e, and xi' = A xi + K de + (dA) xhat + (dB) u + (dK) e.
    fn advance(&mut self, x: &Params, dims: Dims, u: &[f64]) {
        let (n, m, p) = (dims.n, dims.m, dims.p);
        matvec(&x.a, &self.xh, &mut self.next, false);
        matvec(&x.b, u, &mut self.next, true);
        matvec(&x.k, &self.e, &mut self.next, true);
        if !self.xi.is_empty() {
            for ((xi, de), out) in self.xi.chunks_exact(n).zip(self.de.chunks_exact(p)).zip(self.xi_next.chunks_exact_mut(n)) {
                matvec(&x.a, xi, out, false);
                matvec(&x.k, de, out, true);
            }
            let (ob, _, ok, _) = offsets(dims);
            for j in 0..n {
                for (l, xh) in self.xh.iter().enumerate() {
                    self.xi_next[(j * n + l) * n + j] += xh;
                }
                for (l, ul) in u.iter().enumerate() {
                    self.xi_next[(ob + j * m + l) * n + j] += ul;
                }
                for (l, el) in self.e.iter().enumerate() {
                    self.xi_next[(ok + j * p + l) * n + j] += el;
                }
            }
            std::mem::swap(&mut self.xi, &mut self.xi_next);
        }
        std::mem::swap(&mut self.xh, &mut self.next);
    }

    /// Adds this sample's weighted rows to the upper triangle of J^T J and to J^T r.
    fn accumulate(&self, w: &[f64], h: &mut DMatrix<f64>, g: &mut DVector<f64>) {
        let p = self.e.len();
        let np = g.len();
        for (i, (&wi, &ei)) in w.iter().zip(&self.e).enumerate() {
            let r = wi * ei;
            for a in 0..np {
                let ja = self.de[a * p + i];
                if ja == 0.0 {
                    continue;
                }
                g[a] += wi * ja * r;
                for b in a..np {
                    h[(a, b)] += wi * wi * ja * self.de[b * p + i];
                }
            }
        }
    }
}

/// Runs the predictor over the data; with `normal`, accumulates `J^T J` (upper triangle)
/// and `J^T r` of the weighted errors. Returns the cost and each output's sum of squares.
fn predict(x: &Params, dims: Dims, data: &Data, normal: Option<(&mut DMatrix<f64>, &mut DVector<f64>)>) -> (f64, Vec<f64>) {
    let mut run = Run::new(dims, normal.is_some());
    let (mut cost, mut sse) = (0.0, vec![0.0; dims.p]);
    let mut normal = normal;
    let len = data.u.first().map_or(0, |c| c.len()).min(data.span.end);
    let (mut u, mut y) = (vec![0.0; dims.m], vec![0.0; dims.p]);
    for t in 0..len {
        u.iter_mut().zip(data.u).for_each(|(v, col)| *v = col[t]);
        y.iter_mut().zip(data.y).for_each(|(v, col)| *v = col[t]);
        run.errors(x, dims, &y, &u);
        if data.span.contains(&t) {
            for ((s, e), w) in sse.iter_mut().zip(&run.e).zip(&data.w) {
                cost += (w * e).powi(2);
                *s += e * e;
            }
            if let Some((h, g)) = normal.as_mut() {
                run.accumulate(&data.w, h, g);
            }
        }
        run.advance(x, dims, &u);
    }
    (cost, sse)
}

/// Both the model and its predictor `A - K C` must be stable.
fn stable(model: &Discrete, k: &DMatrix<f64>) -> bool {
    let pred = Discrete { a: &model.a - k * &model.c, ..model.clone() };
    model.spectral_radius() < 1.0 && pred.spectral_radius() < 1.0
}

/// Refines `start` (an output-error model, K = 0) on the samples `span` of the data.
pub fn refine(
    start: &Discrete,
    inputs: &[&[f64]],
    outputs: &[&[f64]],
    span: Range<usize>,
    feedthrough: bool,
    max_iterations: usize,
    progress: &mut dyn FnMut(usize, f64),
) -> Result<Predictor, IdError> {
    let dims = Dims { n: start.n(), m: start.m(), p: start.p(), d: feedthrough };
    let k0 = DMatrix::<f64>::zeros(dims.n, dims.p);
    let x = Params::of(start, &k0);
    let residual = start.simulate(inputs);
    let w: Vec<f64> = (0..dims.p)
        .map(|i| {
            let ss: f64 = span.clone().map(|t| (outputs[i][t] - residual[i][t]).powi(2)).sum();
            1.0 / (ss / span.len().max(1) as f64).sqrt().max(1e-300)
        })
        .collect();
    let data = Data { u: inputs, y: outputs, span: span.clone(), w };
    let (cost_start, sse) = predict(&x, dims, &data, None);
    let theta = x.vector(dims);
    let d_fixed = x.d.clone();
    let mut normal = |_: &DVector<f64>, at: &(Params, Vec<f64>)| {
        let np = dims.len();
        let (mut h, mut g) = (DMatrix::<f64>::zeros(np, np), DVector::<f64>::zeros(np));
        predict(&at.0, dims, &data, Some((&mut h, &mut g)));
        h.fill_lower_triangle_with_upper_triangle();
        Some((h, g))
    };
    let mut trial = |theta: &DVector<f64>| {
        let cand = Params::from_vector(theta, dims, &d_fixed);
        let (model, k) = cand.model(dims, start.ts);
        if !stable(&model, &k) {
            return None;
        }
        let (c, s) = predict(&cand, dims, &data, None);
        Some((c, (cand, s)))
    };
    let end = crate::lm::minimise(theta, cost_start, (x, sse), max_iterations, &mut normal, &mut trial, progress);
    let (cost, iterations, (x, sse)) = (end.cost, end.iterations, end.at);
    let (model, k) = x.model(dims, start.ts);
    let rms_error = sse.iter().map(|s| (s / span.len().max(1) as f64).sqrt()).collect();
    Ok(Predictor { model, k, iterations, cost_start, cost, rms_error })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// A first-order plant with coloured output noise: `y = G u + H e`, `G = b / (z - a)`,
    /// `H = (z - a + k) / (z - a)` (the innovations form with gain k). The prediction-error
    /// fit from K = 0 must find a, b and k.
    #[test]
    fn finds_the_plant_and_the_kalman_gain_of_an_innovations_model() {
        let (a, b, k) = (0.9, 0.5, 0.6);
        let len = 20_000;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let u: Vec<f64> = (0..len).map(|_| if rand::Rng::gen_bool(&mut rng, 0.5) { 1.0 } else { -1.0 }).collect();
        // the innovations: white, rms 0.05
        let normal: Vec<f64> = (0..len).map(|_| 0.05 * crate::data::gaussian(&mut rng)).collect();
        let (mut x, mut y) = (0.0, vec![0.0; len]);
        for t in 0..len {
            y[t] = x + normal[t];
            x = a * x + b * u[t] + k * normal[t];
        }
        let start = Discrete {
            a: DMatrix::from_element(1, 1, 0.85),
            b: DMatrix::from_element(1, 1, 0.6),
            c: DMatrix::from_element(1, 1, 1.0),
            d: DMatrix::zeros(1, 1),
            ts: 1.0,
        };
        let r = refine(&start, &[&u], &[&y], 100..len, false, 50, &mut |_, _| {}).unwrap();
        // the realisation is free up to a scale s of the state: a, b c and k c are not
        let (ah, bc, kc) = (r.model.a[(0, 0)], r.model.b[(0, 0)] * r.model.c[(0, 0)], r.k[(0, 0)] * r.model.c[(0, 0)]);
        assert!((ah - a).abs() < 0.01 && (bc - b).abs() < 0.01 && (kc - k).abs() < 0.03, "a {ah}, bc {bc}, kc {kc}");
        // the innovations are what is left: rms 0.05
        assert!((r.rms_error[0] - 0.05).abs() < 0.002, "rms {}", r.rms_error[0]);
        assert!(r.cost < r.cost_start);
    }
}
