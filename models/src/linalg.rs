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

/// A kept column: its index and its rows.
pub type Column<const R: usize> = (usize, [f64; R]);

/// `M x + N u` with `R` rows, each kept column a fixed array of its rows: the sums of
/// [`Sparse::pair`] in its order (M's kept columns, then N's), bit for bit, without its
/// per-call dispatch, slice bounds and two-pass walk (two thirds of the native loop's
/// instructions were those).
#[derive(Clone, Debug)]
pub struct Fixed<const R: usize> {
    m: Vec<Column<R>>,
    n: Vec<Column<R>>,
}

impl<const R: usize> Fixed<R> {
    /// None unless both matrices have `R` rows (N may be empty).
    pub fn new(m: &Sparse, n: &Sparse) -> Option<Fixed<R>> {
        let cols = |s: &Sparse| s.columns().map(|(c, v)| (c, v.try_into().expect("a column holds its matrix's rows"))).collect();
        (m.rows == R && (n.rows == R || n.index.is_empty())).then(|| Fixed { m: cols(m), n: cols(n) })
    }

    /// M's kept columns and N's: (column index, its rows).
    pub fn columns(&self) -> (&[Column<R>], &[Column<R>]) {
        (&self.m, &self.n)
    }

    #[inline(always)]
    pub fn pair(&self, x: &[f64], u: &[f64]) -> [f64; R] {
        let mut acc = [0.0; R];
        for (s, v) in [(&self.m, x), (&self.n, u)] {
            for (c, col) in s {
                let vc = v[*c];
                for r in 0..R {
                    acc[r] += col[r] * vc;
                }
            }
        }
        acc
    }
}

/// `out = M x + N u` in the fastest form its size has: [`Fixed`] for 2, 4, 6 or 8 rows,
/// 4-wide where the CPU has AVX; the general column products otherwise.
#[derive(Clone, Debug, Default)]
pub enum Stepper {
    R2(Fixed<2>),
    R4(Fixed<4>),
    R6(Fixed<6>),
    R8(Fixed<8>),
    #[default]
    General,
}

impl Stepper {
    pub fn new(m: &Sparse, n: &Sparse) -> Stepper {
        match m.rows {
            2 => Fixed::new(m, n).map(Stepper::R2),
            4 => Fixed::new(m, n).map(Stepper::R4),
            6 => Fixed::new(m, n).map(Stepper::R6),
            8 => Fixed::new(m, n).map(Stepper::R8),
            _ => None,
        }
        .unwrap_or(Stepper::General)
    }

    /// `m` and `n` are the matrices the stepper was made from (the general form uses them).
    #[inline]
    pub fn apply(&self, m: &Sparse, n: &Sparse, x: &[f64], u: &[f64], out: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX, checked just above
            return unsafe { self.apply_avx(m, n, x, u, out) };
        }
        self.apply_plain(m, n, x, u, out)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn apply_avx(&self, m: &Sparse, n: &Sparse, x: &[f64], u: &[f64], out: &mut [f64]) {
        self.apply_plain(m, n, x, u, out)
    }

    #[inline(always)]
    fn apply_plain(&self, m: &Sparse, n: &Sparse, x: &[f64], u: &[f64], out: &mut [f64]) {
        match self {
            Stepper::R2(f) => out[..2].copy_from_slice(&f.pair(x, u)),
            Stepper::R4(f) => out[..4].copy_from_slice(&f.pair(x, u)),
            Stepper::R6(f) => out[..6].copy_from_slice(&f.pair(x, u)),
            Stepper::R8(f) => out[..8].copy_from_slice(&f.pair(x, u)),
            Stepper::General => m.pair(x, n, u, out, false),
        }
    }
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

    /// Every fixed width gives the general column products bit for bit (zero entries, a
    /// dropped column, an empty N); other widths take the general path.
    #[test]
    fn stepper_equals_sparse_pair() {
        for rows in [1, 2, 3, 4, 6, 8] {
            let cols = 5;
            let m: Vec<f64> = (0..rows * rows).map(|i| if i % 4 == 2 { 0.0 } else { (i as f64 * 0.71).sin() }).collect();
            let n: Vec<f64> = (0..rows * cols).map(|i| if i % cols == 3 { 0.0 } else { (i as f64 * 1.9).cos() / 7.0 }).collect();
            let (ms, ns) = (Sparse::from_dense(&m, rows, rows), Sparse::from_dense(&n, rows, cols));
            for (nn, empty) in [(&ns, false), (&Sparse::default(), true)] {
                let st = Stepper::new(&ms, nn);
                assert_eq!(matches!(st, Stepper::General), ![2, 4, 6, 8].contains(&rows), "rows {rows}");
                let x: Vec<f64> = (0..rows).map(|i| 1.0 / (3.0 + i as f64)).collect();
                let u: Vec<f64> = (0..cols).map(|i| (i as f64 - 2.2) * 1e3).collect();
                let (mut a, mut b) = (vec![0.0; rows], vec![0.0; rows]);
                st.apply(&ms, nn, &x, &u, &mut a);
                ms.pair(&x, nn, &u, &mut b, false);
                assert_eq!(a, b, "rows {rows}, empty N {empty}");
            }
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
