//! Optimisation of the design: the mixed-integer GA ([`ga`]) and NSGA-II ([`nsga2`]) as
//! generic algorithms, the paper's cost-capped sweep ([`sweep`]), and the two fronts that
//! check it ([`fronts`]: every architecture with its gains optimised, and one NSGA-II run).
//! What they share lives here: the genes of a design, canonical designs, the batch evaluator
//! with its cache, front points and hypervolumes.

pub mod arch;
pub mod fronts;
pub mod ga;
pub(crate) mod lockstep;
pub mod nsga2;
pub mod sweep;

use crate::evaluate::{Batch, EvalError, Metrics};
use ga::Gene;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use suspension_models::{Catalogue, Design, AXLES, LOOPS};

/// FV given to unstable designs [um/s^2]: worse than any stable one, still ordered.
pub const UNSTABLE_FV: f64 = 1e12;

/// One point of a front: the best design at a cost cap (or of an architecture).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub point: usize,
    pub cap_percent: f64,
    pub cost_percent: f64,
    pub fv: f64,
    pub nondominated: bool,
    pub design: Design,
    pub generations: usize,
}

/// The GA's genes: the design's 18 values with the catalogue's bounds.
pub fn genes(cat: &Catalogue) -> Vec<Gene> {
    cat.design_bounds().iter().map(|&(lo, hi, int)| Gene { lo, hi, int }).collect()
}

/// A gene vector as a design (the GA keeps every individual at 18 genes).
pub fn design_of(x: &[f64]) -> Design {
    let v: &[f64; 18] = x.try_into().expect("a design has 18 genes");
    Design::from_vec(v)
}

fn key(x: &[f64]) -> [u64; 18] {
    let mut k = [0u64; 18];
    for (o, v) in k.iter_mut().zip(x) {
        *o = v.to_bits();
    }
    k
}

/// Designs that are the same closed loop share one key: their canonical form's (the loop
/// computes exactly the same, bit for bit, so one evaluation serves them all).
fn canonical_key(x: &[f64]) -> [u64; 18] {
    key(&canonical(&design_of(x)).to_vec())
}

/// Evaluates batches through a backend (threads, worker processes, MPI ranks), each distinct closed loop once per sweep. A design whose
/// evaluation fails (its FMU crashed, returned an error, hung) scores as unstable and is
/// listed in `failures`; only when no evaluation has succeeded yet is a failure an error (the
/// setup is broken, not the design).
pub struct Evaluator {
    backend: Box<dyn Batch>,
    cache: HashMap<[u64; 18], Option<Metrics>>,
    pub evaluations: usize,
    succeeded: usize,
    /// the evaluation path, e.g. "native" or "fmu-fmi2" (checkpoints record it)
    pub name: String,
    /// every failed design with its cause, in the order they failed
    pub failures: Arc<Mutex<Vec<(Design, String)>>>,
}

impl Evaluator {
    pub fn new(backend: Box<dyn Batch>, name: &str) -> Evaluator {
        Evaluator { backend, cache: HashMap::new(), evaluations: 0, succeeded: 0, name: name.into(), failures: Default::default() }
    }

    /// FV of each design ([`UNSTABLE_FV`] for an unstable or failed one).
    pub fn fv(&mut self, xs: &[Vec<f64>]) -> Result<Vec<f64>, EvalError> {
        let mut todo: Vec<Design> = vec![];
        let mut keys = vec![];
        for x in xs {
            let k = canonical_key(x);
            if !self.cache.contains_key(&k) && !keys.contains(&k) {
                keys.push(k);
                todo.push(canonical(&design_of(x)));
            }
        }
        let mut first = None;
        for ((k, d), r) in keys.into_iter().zip(&todo).zip(self.backend.map(&todo)) {
            match r {
                Ok(m) => {
                    self.succeeded += 1;
                    self.cache.insert(k, Some(m));
                }
                Err(e) => {
                    self.failures.lock().unwrap_or_else(|p| p.into_inner()).push((*d, e.to_string()));
                    first.get_or_insert(e);
                    self.cache.insert(k, None);
                }
            }
        }
        if let (Some(e), 0) = (first, self.succeeded) {
            return Err(e);
        }
        self.evaluations += todo.len();
        let fv = |x: &Vec<f64>| match self.cache[&canonical_key(x)] {
            Some(m) if !m.unstable && m.fv.is_finite() => m.fv,
            _ => UNSTABLE_FV,
        };
        Ok(xs.iter().map(fv).collect())
    }

    /// The backend's messages, when it is MPI ranks.
    pub fn traffic(&self) -> Option<crate::evaluate::ranks::Traffic> {
        self.backend.traffic()
    }

    /// The backend in a few words.
    pub fn backend(&self) -> String {
        self.backend.describe()
    }
}

/// The cheapest design equivalent to `d`: a sensor without its loop, a loop without its
/// sensor, gains of inactive loops or axles, and actuators without any loop are all dropped.
/// The closed loop computes exactly the same, so FV is unchanged and the cost can only fall.
pub fn canonical(d: &Design) -> Design {
    let mut c = *d;
    for l in LOOPS {
        c.set_loop(l, d.active(l));
    }
    for l in LOOPS {
        for a in AXLES {
            if !c.active(l) || c.class(a) == 0 {
                c.set_gains(l, a, [0.0; 3]);
            }
        }
    }
    if !LOOPS.iter().any(|&l| c.active(l)) {
        c = Design::default();
    }
    c
}

/// `n` cost caps from 0 % to 100 % in equal steps.
pub fn caps(n: usize) -> Vec<f64> {
    (0..n).map(|i| if n == 1 { 100.0 } else { 100.0 * i as f64 / (n - 1) as f64 }).collect()
}

/// Marks the points no other point beats in both cost and FV.
pub fn mark_front(points: &mut [Point]) {
    let snapshot: Vec<(f64, f64)> = points.iter().map(|p| (p.cost_percent, p.fv)).collect();
    for (i, p) in points.iter_mut().enumerate() {
        let beaten =
            snapshot.iter().enumerate().any(|(j, &(c, f))| j != i && c <= p.cost_percent && f <= p.fv && (c < p.cost_percent || f < p.fv));
        let repeated = snapshot[..i].iter().any(|&(c, f)| c == p.cost_percent && f == p.fv);
        p.nondominated = !beaten && !repeated;
    }
}

/// Hypervolume reference: 100 % cost and the passive FV; both fronts' points must beat it.
pub fn reference(passive_fv: f64) -> [f64; 2] {
    [100.0 + 1e-9, passive_fv * 1.0000001]
}

pub fn hypervolume(points: &[Point], reference: [f64; 2]) -> f64 {
    let pts: Vec<[f64; 2]> = points.iter().filter(|p| p.fv < UNSTABLE_FV).map(|p| [p.cost_percent, p.fv]).collect();
    nsga2::hypervolume(&pts, reference)
}

/// The active gains of `d` at their catalogue bound (within 1e-9 of it), by key.
pub fn at_bounds(d: &Design, cat: &Catalogue) -> Vec<&'static str> {
    let (v, b) = (d.to_vec(), cat.design_bounds());
    let c = canonical(d);
    let active = c.to_vec();
    (6..18)
        .filter(|&i| active[i] != 0.0 && b[i].1 > 0.0 && v[i] >= b[i].1 * (1.0 - 1e-9))
        .map(|i| suspension_models::DESIGN_KEYS[i])
        .collect()
}

/// Best FV among `front` points that cost at most `cap`.
pub fn best_within(front: &[Point], cap: f64) -> Option<f64> {
    front.iter().filter(|p| p.cost_percent <= cap + 1e-9).map(|p| p.fv).min_by(f64::total_cmp)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(c: f64, f: f64) -> Point {
        Point { point: 0, cap_percent: c, cost_percent: c, fv: f, nondominated: false, design: Design::default(), generations: 1 }
    }

    #[test]
    fn canonical_designs_drop_what_does_nothing() {
        let d = Design {
            i_act_f: 2,
            i_act_r: 1,
            b_sen_z: true,
            b_cl_z: false,
            b_sen_zdd: true,
            b_cl_zdd: true,
            kp_z_f: 1.0,
            kp_zdd_f: 0.01,
            kd_zdd_r: 0.001,
            ..Default::default()
        };
        let c = canonical(&d);
        assert!(!c.b_sen_z && c.kp_z_f == 0.0 && c.kp_zdd_f == 0.01 && c.kd_zdd_r == 0.001);
        assert!(c.cost_percent() < d.cost_percent());
        let native = crate::evaluate::native::NativeLoop::default_system();
        assert_eq!(native.run(&d, false).fv().to_bits(), native.run(&c, false).fv().to_bits());
        let idle = Design { i_act_f: 3, b_sen_z: true, kp_z_f: 1.0, ..Default::default() };
        assert_eq!(canonical(&idle), Design::default());
    }

    #[test]
    fn the_front_keeps_only_undominated_points() {
        let mut p = vec![pt(0.0, 10.0), pt(10.0, 8.0), pt(20.0, 8.0), pt(30.0, 5.0), pt(30.0, 5.0)];
        mark_front(&mut p);
        assert_eq!(p.iter().map(|x| x.nondominated).collect::<Vec<_>>(), [true, true, false, true, false]);
        assert_eq!(caps(15).len(), 15);
        assert!((caps(15)[1] - 100.0 / 14.0).abs() < 1e-12 && caps(15)[14] == 100.0);
    }
}
