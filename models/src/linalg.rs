//! Small dense helpers: exact zero-order-hold discretisation and row-major mat-vec.

use nalgebra::DMatrix;

/// Exact ZOH of `dx/dt = A x + B u` over `h`: `(Ad, Bd)` row-major, via the matrix exponential
/// of the augmented matrix `[[A, B], [0, 0]] h`.
pub fn zoh(a: &[f64], b: &[f64], n: usize, m: usize, h: f64) -> (Vec<f64>, Vec<f64>) {
    let mut aug = DMatrix::<f64>::zeros(n + m, n + m);
    for i in 0..n {
        for j in 0..n {
            aug[(i, j)] = a[i * n + j] * h;
        }
        for j in 0..m {
            aug[(i, n + j)] = b[i * m + j] * h;
        }
    }
    let e = aug.exp();
    let mut ad = vec![0.0; n * n];
    let mut bd = vec![0.0; n * m];
    for i in 0..n {
        for j in 0..n {
            ad[i * n + j] = e[(i, j)];
        }
        for j in 0..m {
            bd[i * m + j] = e[(i, n + j)];
        }
    }
    (ad, bd)
}

/// `out = M x` for row-major `M` (rows x cols).
#[inline]
pub fn matvec(m: &[f64], x: &[f64], out: &mut [f64]) {
    let cols = x.len();
    for (r, o) in out.iter_mut().enumerate() {
        let row = &m[r * cols..(r + 1) * cols];
        *o = row.iter().zip(x).map(|(a, b)| a * b).sum();
    }
}

/// `out += M x` for row-major `M`.
#[inline]
pub fn matvec_add(m: &[f64], x: &[f64], out: &mut [f64]) {
    let cols = x.len();
    for (r, o) in out.iter_mut().enumerate() {
        let row = &m[r * cols..(r + 1) * cols];
        *o += row.iter().zip(x).map(|(a, b)| a * b).sum::<f64>();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zoh_of_scalar_first_order_is_analytic() {
        // dx/dt = -a x + b u: Ad = e^{-ah}, Bd = b (1 - e^{-ah}) / a
        let (a, b, h) = (3.0, 2.0, 0.01);
        let (ad, bd) = zoh(&[-a], &[b], 1, 1, h);
        assert!((ad[0] - (-a * h).exp()).abs() < 1e-15);
        assert!((bd[0] - b * (1.0 - (-a * h).exp()) / a).abs() < 1e-15);
    }

    #[test]
    fn zoh_of_double_integrator() {
        // x'' = u: Ad = [[1, h], [0, 1]], Bd = [h^2/2, h]
        let h = 0.1;
        let (ad, bd) = zoh(&[0.0, 1.0, 0.0, 0.0], &[0.0, 1.0], 2, 1, h);
        let want_a = [1.0, h, 0.0, 1.0];
        for (x, y) in ad.iter().zip(want_a) {
            assert!((x - y).abs() < 1e-15);
        }
        assert!((bd[0] - h * h / 2.0).abs() < 1e-15 && (bd[1] - h).abs() < 1e-15);
    }
}
