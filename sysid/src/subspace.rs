//! Frequency-domain subspace identification (T. McKelvey, H. Akcay, L. Ljung, "Subspace-based
//! multivariable system identification from frequency response data", IEEE TAC 41(7), 1996),
//! the input-output version: on line k, `Y_k = (C (z_k I - A)^{-1} B + D) U_k`.
//!
//! Stacking `W(z) = [1, z, ..., z^{q-1}]` gives `Yq = Oq X + Gq Uq`; projecting `Uq` out
//! leaves the column space of the extended observability matrix `Oq`, read off an SVD whose
//! singular values show the order. `A` follows from Oq's shift invariance, `C` from its first
//! block, and `B`, `D` from a linear least-squares fit of the data. Periodic data need no
//! initial-state term: their spectra are of the steady state.

use crate::periodic::Spectra;
use crate::{Discrete, IdError, C64};
use nalgebra::{DMatrix, DVector};

/// The estimate and the singular values behind it (largest first).
#[derive(Clone, Debug)]
pub struct Estimate {
    pub model: Discrete,
    pub singular_values: Vec<f64>,
    /// block rows used
    pub q: usize,
}

/// What the estimate works on: every line of the spectra, and how to weigh each output.
#[derive(Clone, Debug)]
pub struct Problem<'a> {
    pub spectra: &'a Spectra,
    /// per line and output: the weight of its residual (1 / noise standard deviation)
    pub weights: &'a [DVector<f64>],
    pub feedthrough: bool,
}

/// Iterations nalgebra's SVD may take (its own default is no limit: data near the float range
/// made it loop for ever).
const MAX_SVD_ITERATIONS: usize = 100_000;

/// The SVD of `a`, or an error naming `step` when it does not converge.
fn svd(a: DMatrix<f64>, compute_v: bool, step: &'static str) -> Result<nalgebra::SVD<f64, nalgebra::Dyn, nalgebra::Dyn>, IdError> {
    let finite = a.iter().all(|x| x.is_finite());
    let why = if finite {
        format!("the SVD did not converge in {MAX_SVD_ITERATIONS} iterations (values near the float range? scale the record)")
    } else {
        "a value is not finite (the record's values overflow the computation: scale them)".to_string()
    };
    if !finite {
        return Err(IdError::Numerical { step, why });
    }
    a.try_svd(true, compute_v, f64::EPSILON, MAX_SVD_ITERATIONS).ok_or(IdError::Numerical { step, why })
}

fn lstsq(a: &DMatrix<f64>, b: &DMatrix<f64>, step: &'static str) -> Result<DMatrix<f64>, IdError> {
    let svd = svd(a.clone(), true, step)?;
    let tol = svd.singular_values.max() * 1e-12 * a.nrows().max(a.ncols()) as f64;
    svd.solve(b, tol).map_err(|why| IdError::Numerical { step, why: why.into() })
}

impl Problem<'_> {
    fn z(&self, l: usize) -> C64 {
        C64::from_polar(1.0, std::f64::consts::TAU * self.spectra.f_hz[l] * self.spectra.ts)
    }

    /// Per-output weight (one number per output, the median of its lines' weights): the
    /// subspace step weighs outputs, not lines.
    fn output_scale(&self) -> Vec<f64> {
        (0..self.spectra.p())
            .map(|i| {
                let mut w: Vec<f64> = self.weights.iter().map(|w| w[i]).collect();
                w.sort_by(f64::total_cmp);
                w[w.len() / 2]
            })
            .collect()
    }
}

/// Order-`n` estimate with `q` block rows (`q > n`).
pub fn estimate(pb: &Problem, n: usize, q: usize) -> Result<Estimate, IdError> {
    let sp = pb.spectra;
    let (m, p, lines) = (sp.m(), sp.p(), sp.lines());
    if q <= n {
        return Err(IdError::Setting { setting: "block rows", value: q.to_string(), why: format!("must exceed the order {n}") });
    }
    if 2 * lines < q * (m + p) || p * q < n {
        let why = format!(
            "{lines} lines give {} equations; the subspace step needs {} (more lines: a longer period or a wider band)",
            2 * lines,
            q * (m + p)
        );
        return Err(IdError::TooShort { order: n, why });
    }
    let wy = pb.output_scale();
    // rows: the lines' real and imaginary parts; columns: [W(z) (x) U, W(z) (x) Y]
    let mut h = DMatrix::<f64>::zeros(2 * lines, q * (m + p));
    for l in 0..lines {
        let z = pb.z(l);
        let mut zi = C64::new(1.0, 0.0);
        for blk in 0..q {
            for j in 0..m {
                let v = zi * sp.u[l][j];
                h[(2 * l, blk * m + j)] = v.re;
                h[(2 * l + 1, blk * m + j)] = v.im;
            }
            for i in 0..p {
                let v = zi * sp.y[l][i] * wy[i];
                h[(2 * l, q * m + blk * p + i)] = v.re;
                h[(2 * l + 1, q * m + blk * p + i)] = v.im;
            }
            zi *= z;
        }
    }
    let r = h.qr().r();
    let r22 = r.view((q * m, q * m), (q * p, q * p)).transpose();
    let svd = svd(r22.into_owned(), false, "subspace SVD")?;
    let u = svd.u.ok_or(IdError::Numerical { step: "subspace SVD", why: "no left singular vectors".into() })?;
    // nalgebra's SVD is not sorted: order the directions by singular value
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|a, b| svd.singular_values[*b].total_cmp(&svd.singular_values[*a]));
    let singular_values: Vec<f64> = order.iter().map(|&i| svd.singular_values[i]).collect();
    let o = DMatrix::from_fn(q * p, n, |i, j| u[(i, order[j])]);
    let a = lstsq(&o.rows(0, (q - 1) * p).into(), &o.rows(p, (q - 1) * p).into(), "the shift equation for A")?;
    let mut c: DMatrix<f64> = o.rows(0, p).into();
    for (i, w) in wy.iter().enumerate() {
        c.row_mut(i).scale_mut(1.0 / w);
    }
    let (b, d) = input_matrices(pb, &a, &c)?;
    let mut model = Discrete { a, b, c, d, ts: sp.ts };
    stabilise(pb, &mut model)?;
    Ok(Estimate { model, singular_values, q })
}

/// A start for the refinement must be stable: an unstable estimate is contracted to a
/// spectral radius of 0.999 and its B, D fitted again.
fn stabilise(pb: &Problem, model: &mut Discrete) -> Result<(), IdError> {
    let rho = model.spectral_radius();
    if rho >= 1.0 {
        model.a *= 0.999 / rho;
        (model.b, model.d) = input_matrices(pb, &model.a, &model.c)?;
    }
    Ok(())
}

/// The weighted least-squares `B` and `D` (D = 0 without feedthrough) for given `A`, `C`.
pub fn input_matrices(pb: &Problem, a: &DMatrix<f64>, c: &DMatrix<f64>) -> Result<(DMatrix<f64>, DMatrix<f64>), IdError> {
    let sp = pb.spectra;
    let (n, m, p) = (a.nrows(), sp.m(), sp.p());
    let unknowns = n * m + if pb.feedthrough { p * m } else { 0 };
    let rows = 2 * p * sp.lines();
    let mut x = DMatrix::<f64>::zeros(rows, unknowns);
    let mut t = DMatrix::<f64>::zeros(rows, 1);
    let cx = |v: &DMatrix<f64>| v.map(|e| C64::new(e, 0.0));
    let (ac, cc) = (cx(a), cx(c));
    for l in 0..sp.lines() {
        let mz = DMatrix::<C64>::identity(n, n) * pb.z(l) - &ac;
        // Phi = C (zI - A)^{-1}, from (zI - A)^T Phi^T = C^T
        let phi = mz
            .transpose()
            .lu()
            .solve(&cc.transpose())
            .ok_or(IdError::Numerical { step: "the input matrices", why: format!("a pole on the unit circle at {} Hz", sp.f_hz[l]) })?;
        for i in 0..p {
            let w = pb.weights[l][i];
            let (re, im) = (2 * (l * p + i), 2 * (l * p + i) + 1);
            t[(re, 0)] = w * sp.y[l][i].re;
            t[(im, 0)] = w * sp.y[l][i].im;
            for a_ in 0..n {
                for j in 0..m {
                    let v = phi[(a_, i)] * sp.u[l][j] * w;
                    x[(re, a_ * m + j)] = v.re;
                    x[(im, a_ * m + j)] = v.im;
                }
            }
            if pb.feedthrough {
                for j in 0..m {
                    let v = sp.u[l][j] * w;
                    x[(re, n * m + i * m + j)] = v.re;
                    x[(im, n * m + i * m + j)] = v.im;
                }
            }
        }
    }
    let s = lstsq(&x, &t, "the input matrices")?;
    let b = DMatrix::from_fn(n, m, |i, j| s[(i * m + j, 0)]);
    let d = if pb.feedthrough { DMatrix::from_fn(p, m, |i, j| s[(n * m + i * m + j, 0)]) } else { DMatrix::zeros(p, m) };
    Ok((b, d))
}
