//! The communication points of a run: `start + k h` for k < n, and the stop time last (when
//! the span is not a whole number of steps, to 1e-9 of a step, the last step is shorter).
//! Each step is the difference of its two points, h_k = t_{k+1} - t_k, never `h` itself:
//! `0.28 + 0.02` is 0.30000000000000004, past a stop time of 0.3, and an FMU that adds up its
//! steps would drift from the points it is given (a sampled event at 0.2 one step late).
//! Neighbouring points are within a factor of 2 of each other from k = 1 on, so the
//! difference is exact (Sterbenz) and t_k + h_k is t_{k+1} to the bit.

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    pub start: f64,
    pub stop: f64,
    pub h: f64,
    /// steps in a run
    pub n: usize,
}

impl Grid {
    pub fn new(start: f64, stop: f64, h: f64) -> Grid {
        let steps = (stop - start) / h;
        let n = (steps - 1e-9).ceil().max(1.0) as usize;
        Grid { start, stop, h, n }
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
        self.t(k + 1) - self.t(k)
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
        assert_eq!((g.n, g.t(29_999)), (30_000, 29_999.0 * 1e-3));
        // every step ends exactly on the next point, the last on the stop time
        for g in [Grid::new(0.0, 30.0, 1e-3), Grid::new(0.0, 0.3, 0.02), Grid::new(0.1, 1.0, 0.3), Grid::new(1e-5, 1e8, 2e5)] {
            for k in 0..g.n {
                assert_eq!(g.t(k) + g.dt(k), g.t(k + 1), "{g:?} step {k}");
                assert!((g.dt(k) - g.h).abs() <= 1e-9 * g.h || k + 1 == g.n, "{g:?} step {k}: {}", g.dt(k));
            }
        }
        // the case FMPy runs and a constant step failed: 0.28 + 0.02 > 0.3
        let g = Grid::new(0.0, 0.3, 0.02);
        assert_eq!((g.n, g.t(14) + g.dt(14)), (15, 0.3));
        let g = Grid::new(1e-5, 1e8, 2e5);
        assert_eq!((g.n, g.t(g.n)), (500, 1e8));
    }
}
