//! The communication points of a run: `start + k h` for k < n, and the stop time last. When
//! the span is a whole number of steps (to 1e-9 of a step) every step is `h`; otherwise the
//! last one is shortened to end at the stop time.

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    pub start: f64,
    pub stop: f64,
    pub h: f64,
    /// steps in a run
    pub n: usize,
    uniform: bool,
}

impl Grid {
    pub fn new(start: f64, stop: f64, h: f64) -> Grid {
        let steps = (stop - start) / h;
        let n = (steps - 1e-9).ceil().max(1.0) as usize;
        let uniform = (steps - n as f64).abs() <= 1e-9 * n as f64;
        Grid { start, stop, h, n, uniform }
    }

    /// Communication point k (the stop time for k = n).
    #[inline]
    pub fn t(&self, k: usize) -> f64 {
        if k >= self.n {
            self.stop
        } else {
            self.start + k as f64 * self.h
        }
    }

    /// The step from point k to point k + 1.
    #[inline]
    pub fn dt(&self, k: usize) -> f64 {
        if k + 1 == self.n && !self.uniform {
            self.stop - self.t(k)
        } else {
            self.h
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Grid;

    #[test]
    fn the_last_point_is_the_stop_time() {
        let g = Grid::new(0.0, 1.0, 0.3);
        assert_eq!(g.n, 4);
        assert_eq!((0..=4).map(|k| g.t(k)).collect::<Vec<_>>(), [0.0, 0.3, 0.6, 0.8999999999999999, 1.0]);
        assert!((g.dt(3) - 0.1).abs() < 1e-15 && g.dt(0) == 0.3);
        let g = Grid::new(0.0, 1.0, 0.4);
        assert_eq!((g.n, g.t(3)), (3, 1.0));
        // a whole number of steps: every step h, as many as the span holds
        let g = Grid::new(0.0, 30.0, 1e-3);
        assert_eq!((g.n, g.dt(g.n - 1), g.t(29_999)), (30_000, 1e-3, 29_999.0 * 1e-3));
        let g = Grid::new(1e-5, 1e8, 2e5);
        assert_eq!((g.n, g.t(g.n)), (500, 1e8));
    }
}
