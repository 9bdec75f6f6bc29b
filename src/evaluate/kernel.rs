//! The native loop's plant arithmetic with its state count fixed at compile time: the
//! observed states in a fixed array, the column products through [`linalg::Fixed`] (bit for
//! bit [`Sparse::pair`]'s sums), the whole loop compiled for AVX by its caller.

#[cfg(test)]
use suspension_models::linalg::Sparse;
use suspension_models::linalg::{self, DiscreteLti};

/// The plant as the native loop steps it: `x+ = Ad x + Bd u`, `(z, zddot) = C x` (the D
/// part, when there is one, is added by the loop).
pub trait Observed {
    type X: AsRef<[f64]> + Clone;
    fn zero(&self) -> Self::X;
    /// (z, zddot) without the feedthrough
    fn output(&self, x: &Self::X) -> [f64; 2];
    fn step(&self, x: &Self::X, u: &[f64; 4], next: &mut Self::X);
}

/// The observed plant with `K` states.
pub struct Fixed<const K: usize> {
    step: linalg::Fixed<K>,
    out: linalg::Fixed<2>,
}

impl<const K: usize> Fixed<K> {
    /// None unless the system has `K` states and 2 outputs.
    pub fn new(lti: &DiscreteLti) -> Option<Fixed<K>> {
        let none = linalg::Sparse::default();
        Some(Fixed { step: linalg::Fixed::new(&lti.ad, &lti.bd)?, out: linalg::Fixed::new(&lti.c, &none)? })
    }

    /// Ad's and Bd's kept columns, for the loop that runs designs in lanes.
    pub fn step_columns(&self) -> (&[linalg::Column<K>], &[linalg::Column<K>]) {
        self.step.columns()
    }

    /// C's kept columns (z and zddot rows).
    pub fn output_columns(&self) -> &[linalg::Column<2>] {
        self.out.columns().0
    }
}

impl<const K: usize> Observed for Fixed<K> {
    type X = [f64; K];

    fn zero(&self) -> [f64; K] {
        [0.0; K]
    }

    #[inline(always)]
    fn output(&self, x: &[f64; K]) -> [f64; 2] {
        self.out.pair(x, &[])
    }

    #[inline(always)]
    fn step(&self, x: &[f64; K], u: &[f64; 4], next: &mut [f64; K]) {
        *next = self.step.pair(x, u);
    }
}

/// Any other size: the general column products.
impl Observed for DiscreteLti {
    type X = Vec<f64>;

    fn zero(&self) -> Vec<f64> {
        vec![0.0; self.ad.rows]
    }

    #[inline]
    fn output(&self, x: &Vec<f64>) -> [f64; 2] {
        let mut y = [0.0; 2];
        self.c.apply(x, &mut y, false);
        y
    }

    #[inline]
    fn step(&self, x: &Vec<f64>, u: &[f64; 4], next: &mut Vec<f64>) {
        self.ad.pair(x, &self.bd, u, next, false);
    }
}

/// The plant in the fastest form its size has.
pub enum Kernel {
    K2(Fixed<2>),
    K4(Fixed<4>),
    K6(Fixed<6>),
    K8(Fixed<8>),
    General,
}

impl Kernel {
    pub fn new(lti: &DiscreteLti) -> Kernel {
        match lti.ad.rows {
            2 => Fixed::new(lti).map(Kernel::K2),
            4 => Fixed::new(lti).map(Kernel::K4),
            6 => Fixed::new(lti).map(Kernel::K6),
            8 => Fixed::new(lti).map(Kernel::K8),
            _ => None,
        }
        .unwrap_or(Kernel::General)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every size agrees bit for bit with the general column products, zero columns included.
    #[test]
    fn fixed_equals_general() {
        fn check<const K: usize>() {
            let n = K;
            let ad: Vec<f64> = (0..n * n).map(|i| if i % 5 == 3 { 0.0 } else { (i as f64 * 0.37).sin() }).collect();
            // the second input reaches no state: a dropped column
            let bd: Vec<f64> = (0..n * 4).map(|i| if i % 4 == 1 { 0.0 } else { (i as f64 * 1.3).cos() * 1e-3 }).collect();
            let c: Vec<f64> = (0..2 * n).map(|i| if i == 1 { 0.0 } else { 1.0 / (1.0 + i as f64) }).collect();
            let lti = DiscreteLti {
                ad: Sparse::from_dense(&ad, n, n),
                bd: Sparse::from_dense(&bd, n, 4),
                c: Sparse::from_dense(&c, 2, n),
                d: Sparse::from_dense(&[0.0; 8], 2, 4),
            };
            let fixed = Fixed::<K>::new(&lti).unwrap();
            let (mut xf, mut xg) = (fixed.zero(), Observed::zero(&lti));
            let (mut nf, mut ng) = (xf, xg.clone());
            for k in 0..200 {
                let u = [(k as f64).sin(), 2.0, -(k as f64 * 0.1).cos(), 1e-3 * k as f64];
                assert_eq!(fixed.output(&xf), Observed::output(&lti, &xg), "K = {K}, sample {k}");
                fixed.step(&xf, &u, &mut nf);
                Observed::step(&lti, &xg, &u, &mut ng);
                std::mem::swap(&mut xf, &mut nf);
                std::mem::swap(&mut xg, &mut ng);
                assert_eq!(&xf[..], &xg[..], "K = {K}, sample {k}");
            }
            assert!(xf.iter().any(|&v| v != 0.0));
        }
        check::<2>();
        check::<4>();
        check::<6>();
        check::<8>();
        check::<3>();
    }
}
