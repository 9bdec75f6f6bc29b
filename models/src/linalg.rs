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

/// A matrix stored by columns, zero columns dropped: `M x` becomes a sum of column axpys,
/// which the compiler vectorises across rows (row-wise dot products of these 8x8 matrices are
/// latency-bound, about 4x slower).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sparse {
    pub rows: usize,
    pub cols: usize,
    /// indices of the kept columns
    index: Vec<usize>,
    /// their values, column after column (`rows` each)
    values: Vec<f64>,
}

impl Sparse {
    pub fn from_dense(m: &[f64], rows: usize, cols: usize) -> Sparse {
        let (mut index, mut values) = (vec![], vec![]);
        for c in 0..cols {
            if (0..rows).any(|r| m[r * cols + c] != 0.0) {
                index.push(c);
                values.extend((0..rows).map(|r| m[r * cols + c]));
            }
        }
        Sparse { rows, cols, index, values }
    }

    /// The kept columns: (index, values of its rows).
    pub fn columns(&self) -> impl Iterator<Item = (usize, &[f64])> {
        self.index.iter().copied().zip(self.values.chunks_exact(self.rows.max(1)))
    }

    /// `out (+)= M x`.
    #[inline]
    pub fn apply(&self, x: &[f64], out: &mut [f64], add: bool) {
        const NONE: Sparse = Sparse { rows: 0, cols: 0, index: Vec::new(), values: Vec::new() };
        self.pair(x, &NONE, &[], out, add)
    }

    /// `out (+)= M x + N u` in one pass (`N` with the same rows, or none): the sum runs over
    /// M's columns, then N's, as two separate products would.
    #[inline]
    pub fn pair(&self, x: &[f64], n: &Sparse, u: &[f64], out: &mut [f64], add: bool) {
        let out = &mut out[..self.rows];
        // common sizes get a fixed-width accumulator the compiler keeps in registers, 4-wide
        // where the CPU has AVX (no FMA: the roundings, and so the results, stay the same);
        // it starts from zeros itself (a memset call for 2 to 8 values cost more than the sum)
        match self.rows {
            2 => return pair_fixed::<2>(self, x, n, u, out, add),
            4 => return wide::<4>(self, x, n, u, out, add),
            8 => return wide::<8>(self, x, n, u, out, add),
            _ => {}
        }
        if !add {
            out.fill(0.0);
        }
        for (m, v) in [(self, x), (n, u)] {
            for (&c, col) in m.index.iter().zip(m.values.chunks_exact(m.rows.max(1))) {
                let vc = v[c];
                for (o, e) in out.iter_mut().zip(col) {
                    *o += e * vc;
                }
            }
        }
    }
}

#[inline(always)]
fn pair_fixed<const R: usize>(m: &Sparse, x: &[f64], n: &Sparse, u: &[f64], out: &mut [f64], add: bool) {
    let mut acc: [f64; R] = if add { out[..R].try_into().unwrap() } else { [0.0; R] };
    for (s, v) in [(m, x), (n, u)] {
        for (&c, col) in s.index.iter().zip(s.values.chunks_exact(R)) {
            let vc = v[c];
            for r in 0..R {
                acc[r] += col[r] * vc;
            }
        }
    }
    out[..R].copy_from_slice(&acc);
}

#[inline(always)]
fn wide<const R: usize>(m: &Sparse, x: &[f64], n: &Sparse, u: &[f64], out: &mut [f64], add: bool) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX, checked just above
        return unsafe { pair_avx::<R>(m, x, n, u, out, add) };
    }
    pair_fixed::<R>(m, x, n, u, out, add)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn pair_avx<const R: usize>(m: &Sparse, x: &[f64], n: &Sparse, u: &[f64], out: &mut [f64], add: bool) {
    pair_fixed::<R>(m, x, n, u, out, add)
}

/// A discrete LTI system `x+ = Ad x + Bd u`, `y = C x + D u`.
#[derive(Clone, Debug, Default)]
pub struct DiscreteLti {
    pub ad: Sparse,
    pub bd: Sparse,
    pub c: Sparse,
    pub d: Sparse,
}

impl DiscreteLti {
    /// Exact ZOH of the continuous system (row-major A, B, C, D) at step `h`.
    pub fn zoh(a: &[f64], b: &[f64], c: &[f64], d: &[f64], n: usize, m: usize, h: f64) -> DiscreteLti {
        let p = c.len() / n;
        let (ad, bd) = zoh(a, b, n, m, h);
        DiscreteLti {
            ad: Sparse::from_dense(&ad, n, n),
            bd: Sparse::from_dense(&bd, n, m),
            c: Sparse::from_dense(c, p, n),
            d: Sparse::from_dense(d, p, m),
        }
    }

    /// `y = C x + D u`.
    #[inline]
    pub fn output(&self, x: &[f64], u: &[f64], y: &mut [f64]) {
        self.c.pair(x, &self.d, u, y, false);
    }

    /// `x_next = Ad x + Bd u`.
    #[inline]
    pub fn step(&self, x: &[f64], u: &[f64], x_next: &mut [f64]) {
        self.ad.pair(x, &self.bd, u, x_next, false);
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
    fn column_product_equals_dense() {
        let m = [1.0, 0.0, 2.0, 0.0, 0.0, 0.0, -3.0, 4.0, 0.5];
        let x = [0.3, -1.2, 2.5];
        let mut dense = [0.0; 3];
        matvec(&m, &x, &mut dense);
        let mut sp = [0.0; 3];
        Sparse::from_dense(&m, 3, 3).apply(&x, &mut sp, false);
        for (a, b) in dense.iter().zip(sp) {
            assert!((a - b).abs() < 1e-15);
        }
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
