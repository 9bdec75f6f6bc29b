//! The continuous-time model whose zero-order-hold sampling is the identified discrete one:
//! `exp([[A, B], [0, 0]] ts) = [[Ad, Bd], [0, I]]`, so `[[A, B], [0, 0]] = log(...) / ts`.
//! (Reading the discrete response as a continuous one would lag by the hold's half sample,
//! 18 degrees at 100 Hz for 1 ms.) C and D are the same in both.

use crate::{Continuous, Discrete, IdError};
use nalgebra::DMatrix;

fn numerical(why: String) -> IdError {
    IdError::Numerical { step: "the conversion to continuous time", why }
}

/// Principal square root by the Denman-Beavers iteration.
fn sqrtm(m: &DMatrix<f64>) -> Result<DMatrix<f64>, IdError> {
    let n = m.nrows();
    let (mut y, mut z) = (m.clone(), DMatrix::<f64>::identity(n, n));
    for _ in 0..100 {
        let yi = y.clone().try_inverse().ok_or_else(|| numerical("a singular matrix in the square root".into()))?;
        let zi = z.clone().try_inverse().ok_or_else(|| numerical("a singular matrix in the square root".into()))?;
        let y_next = (&y + zi) * 0.5;
        z = (&z + yi) * 0.5;
        let change = (&y_next - &y).norm();
        y = y_next;
        if change <= 1e-15 * y.norm() {
            return Ok(y);
        }
    }
    Err(numerical("the matrix square root did not converge".into()))
}

/// Principal logarithm by inverse scaling and squaring: square roots until the matrix is
/// near I, then the series `log X = 2 atanh((X - I)(X + I)^{-1})`.
pub fn logm(m: &DMatrix<f64>) -> Result<DMatrix<f64>, IdError> {
    let n = m.nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    let (mut x, mut roots) = (m.clone(), 0);
    while (&x - &eye).norm() > 0.2 {
        if roots == 60 {
            return Err(numerical("the matrix is too far from the identity for its logarithm".into()));
        }
        x = sqrtm(&x)?;
        roots += 1;
    }
    let t = (&x - &eye) * (&x + &eye).try_inverse().ok_or_else(|| numerical("X + I is singular".into()))?;
    let t2 = &t * &t;
    let (mut term, mut sum) = (t.clone(), t.clone());
    for k in 1..40 {
        term = &term * &t2;
        sum += &term / (2 * k + 1) as f64;
    }
    Ok(sum * 2.0 * 2f64.powi(roots))
}

/// A pole of `d` with no continuous counterpart under a zero-order hold (real and not
/// positive: a mode faster than the sampling can hold), if it has one.
pub fn unholdable_pole(d: &Discrete) -> Option<crate::C64> {
    d.poles().into_iter().find(|p| p.re <= 0.0 && p.im.abs() <= 1e-9 * p.norm().max(1e-300))
}

/// The continuous model of `d` under a zero-order hold; refused when a pole has no
/// continuous counterpart ([`unholdable_pole`]).
pub fn d2c(d: &Discrete) -> Result<Continuous, IdError> {
    let (n, m) = (d.n(), d.m());
    if let Some(p) = unholdable_pole(d) {
        return Err(numerical(format!(
            "the discrete pole {:.4} is real and not positive: no continuous model holds it (lower the order, or sample faster)",
            p.re
        )));
    }
    let mut aug = DMatrix::<f64>::identity(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&d.a);
    aug.view_mut((0, n), (n, m)).copy_from(&d.b);
    let l = logm(&aug)? / d.ts;
    Ok(Continuous { a: l.view((0, 0), (n, n)).into(), b: l.view((0, n), (n, m)).into(), c: d.c.clone(), d: d.d.clone() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hold_equivalent_of_a_sampled_plant_is_the_plant() {
        // a lightly damped 2 Hz mode and a 20 Hz lag, two inputs; sampled by the models crate
        let a = [0.0, 1.0, 0.0, -157.9, -2.5, 1.0, 0.0, 0.0, -125.7];
        let b = [0.0, 0.0, 1.0, 0.0, 0.0, 2.0];
        let ts = 1e-3;
        let (ad, bd) = suspension_models::linalg::zoh(&a, &b, 3, 2, ts);
        let disc = Discrete {
            a: DMatrix::from_row_slice(3, 3, &ad),
            b: DMatrix::from_row_slice(3, 2, &bd),
            c: DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]),
            d: DMatrix::zeros(1, 2),
            ts,
        };
        let c = d2c(&disc).unwrap();
        let err_a = (&c.a - DMatrix::from_row_slice(3, 3, &a)).abs().max();
        let err_b = (&c.b - DMatrix::from_row_slice(3, 2, &b)).abs().max();
        assert!(err_a < 1e-8 && err_b < 1e-10, "A off by {err_a}, B by {err_b}");
    }

    #[test]
    fn a_negative_real_pole_is_refused() {
        let disc = Discrete {
            a: DMatrix::from_element(1, 1, -0.5),
            b: DMatrix::from_element(1, 1, 1.0),
            c: DMatrix::from_element(1, 1, 1.0),
            d: DMatrix::zeros(1, 1),
            ts: 1e-3,
        };
        assert!(d2c(&disc).unwrap_err().to_string().contains("the discrete pole -0.5000 is real and not positive"));
    }
}
