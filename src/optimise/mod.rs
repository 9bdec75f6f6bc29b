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

/// Evaluates batches through a backend (threads, worker processes, MPI ranks), each distinct
/// closed loop once per sweep. A design whose evaluation fails (its FMU crashed, returned an
/// error, hung) scores as unstable and is listed in `failures`; only when no evaluation has
/// succeeded yet is a failure an error (the setup is broken, not the design).
///
/// With the actuators' limits known ([`Evaluator::with_limits`]), designs that differ only in
/// actuator classes share a run while no actuator saturates: a class acts on the loop only
/// through its output limit, so a run whose efforts stay below the limit on an axle is, bit
/// for bit, the run of every class on that axle whose limit is at least its largest effort.
/// Such designs of one batch are evaluated in two rounds, the largest limits first.
pub struct Evaluator {
    backend: Box<dyn Batch>,
    cache: HashMap<[u64; 18], Option<Metrics>>,
    /// the catalogue whose classes act only through their limits; None: they may mean more
    limits: Option<Catalogue>,
    /// runs by their design without classes (only whether an axle has an actuator)
    runs: HashMap<[u64; 18], Vec<([u8; 2], Metrics)>>,
    /// distinct designs run through the backend
    pub evaluations: usize,
    /// designs answered by another class's unsaturated run
    pub shared: usize,
    /// the spectral radius of a design's linear closed loop when it is unstable, None when
    /// stable or not known ([`Evaluator::with_screen`])
    screen: Option<Screen>,
    /// the screen's answers by canonical key (Some: linearly unstable, its spectral radius),
    /// shared with [`Evaluator::feasible`]'s closures
    verdicts: Arc<Mutex<HashMap<[u64; 18], Option<f64>>>>,
    succeeded: usize,
    /// the evaluation path, e.g. "native" or "fmu-fmi2" (checkpoints record it)
    pub name: String,
    /// every failed design with its cause, in the order they failed
    pub failures: Arc<Mutex<Vec<(Design, String)>>>,
}

/// Tells a linearly unstable design (its spectral radius); None when stable or not known.
pub type Screen = Arc<dyn Fn(&Design) -> Option<f64> + Send + Sync>;

/// Whether a design may be reported (on a front, as an architecture's optimum).
pub type Feasible = dyn Fn(&Design) -> bool + Send + Sync;

/// A run's largest effort must stay this much below a limit to count as unsaturated: the
/// effort is read back as (effort + road) - road, within rounding of the applied one.
const UNSATURATED: f64 = 1.0 - 1e-9;

/// `d`'s key with its classes reduced to whether each axle has an actuator.
fn classless_key(d: &Design) -> [u64; 18] {
    let mut c = *d;
    c.i_act_f = c.i_act_f.min(1);
    c.i_act_r = c.i_act_r.min(1);
    key(&c.to_vec())
}

impl Evaluator {
    pub fn new(backend: Box<dyn Batch>, name: &str) -> Evaluator {
        Evaluator {
            backend,
            cache: HashMap::new(),
            limits: None,
            runs: HashMap::new(),
            evaluations: 0,
            shared: 0,
            screen: None,
            verdicts: Default::default(),
            succeeded: 0,
            name: name.into(),
            failures: Default::default(),
        }
    }

    /// Lets designs share unsaturated runs: `cat`'s classes must act on the loop only
    /// through their limits (the native loop, our controller FMU; not a user's controller).
    pub fn with_limits(mut self, cat: &Catalogue) -> Evaluator {
        self.limits = Some(cat.clone());
        self
    }

    /// Treats the designs `screen` finds linearly unstable as infeasible: saturation can hold
    /// such a loop in a bounded limit cycle whose FV looks good, and it is not a working
    /// controller. [`Evaluator::fv`] (NSGA-II's) scores them [`UNSTABLE_FV`] without
    /// simulating them; the sweep's methods search on the simulated FV
    /// ([`Evaluator::fv_simulated`]: a cliff in the objective changed their path and cost up
    /// to 3 % of the front) and never report one ([`Evaluator::feasible`]).
    pub fn with_screen(mut self, screen: Screen) -> Evaluator {
        self.screen = Some(screen);
        self
    }

    /// Distinct designs the screen found linearly unstable.
    pub fn linearly_unstable(&self) -> usize {
        self.verdicts.lock().unwrap_or_else(|p| p.into_inner()).values().filter(|v| v.is_some()).count()
    }

    /// Whether a design may be reported (the screen's verdict, remembered): always, without a
    /// screen.
    pub fn feasible(&self) -> Arc<Feasible> {
        let Some(screen) = self.screen.clone() else { return Arc::new(|_: &Design| true) };
        let verdicts = self.verdicts.clone();
        Arc::new(move |d: &Design| {
            let c = canonical(d);
            let k = key(&c.to_vec());
            let known = verdicts.lock().unwrap_or_else(|p| p.into_inner()).get(&k).copied();
            let v = known.unwrap_or_else(|| screen(&c));
            verdicts.lock().unwrap_or_else(|p| p.into_inner()).insert(k, v);
            v.is_none()
        })
    }

    /// The metrics of an unsaturated run of another class that is `d`'s run too.
    fn equivalent(&self, d: &Design) -> Option<Metrics> {
        let cat = self.limits.as_ref()?;
        let limit = |c: u8| cat.limit(c) * UNSATURATED;
        let want = [d.i_act_f, d.i_act_r];
        let runs = self.runs.get(&classless_key(d))?;
        runs.iter()
            .find(|(had, m)| (0..2).all(|a| had[a] == want[a] || (m.peak_effort[a] < limit(had[a]) && m.peak_effort[a] < limit(want[a]))))
            .map(|(_, m)| *m)
    }

    /// The sum of `d`'s actuators' limits [Nm].
    fn reach(&self, d: &Design) -> f64 {
        self.limits.as_ref().map_or(0.0, |cat| cat.limit(d.i_act_f) + cat.limit(d.i_act_r))
    }

    /// Runs `todo` through the backend and files the answers.
    fn run(&mut self, todo: Vec<([u64; 18], Design)>, first: &mut Option<EvalError>) {
        let designs: Vec<Design> = todo.iter().map(|(_, d)| *d).collect();
        for ((k, d), r) in todo.into_iter().zip(self.backend.map(&designs)) {
            match r {
                Ok(m) => {
                    self.succeeded += 1;
                    self.cache.insert(k, Some(m));
                    if self.limits.is_some() {
                        self.runs.entry(classless_key(&d)).or_default().push(([d.i_act_f, d.i_act_r], m));
                    }
                }
                Err(e) => {
                    self.failures.lock().unwrap_or_else(|p| p.into_inner()).push((d, e.to_string()));
                    first.get_or_insert(e);
                    self.cache.insert(k, None);
                }
            }
        }
        self.evaluations += designs.len();
    }

    /// FV of each design ([`UNSTABLE_FV`] for an unstable or failed one, and without a run
    /// for one the screen finds linearly unstable, see [`Evaluator::with_screen`]).
    pub fn fv(&mut self, xs: &[Vec<f64>]) -> Result<Vec<f64>, EvalError> {
        let feasible = self.feasible();
        let bad: Vec<bool> = xs.iter().map(|x| !feasible(&design_of(x))).collect();
        let run: Vec<Vec<f64>> = xs.iter().zip(&bad).filter(|(_, b)| !**b).map(|(x, _)| x.clone()).collect();
        let mut simulated = self.fv_simulated(&run)?.into_iter();
        Ok(bad.iter().map(|b| if *b { UNSTABLE_FV } else { simulated.next().unwrap_or(UNSTABLE_FV) }).collect())
    }

    /// FV of each design as simulated ([`UNSTABLE_FV`] for a diverging or failed one), the
    /// screen left out.
    pub fn fv_simulated(&mut self, xs: &[Vec<f64>]) -> Result<Vec<f64>, EvalError> {
        let mut todo: Vec<([u64; 18], Design)> = vec![];
        for x in xs {
            let k = canonical_key(x);
            if !self.cache.contains_key(&k) && !todo.iter().any(|(t, _)| *t == k) {
                todo.push((k, canonical(&design_of(x))));
            }
        }
        let mut first = None;
        // first round: of the designs that differ only in classes, the one of the largest
        // limits (it saturates least), and in the backend's otherwise idle slots those of the
        // smallest (the likeliest to saturate); second: those the first does not answer
        let width = self.backend.width().max(1);
        for round in 0..2 {
            let mut now: Vec<([u64; 18], Design)> = vec![];
            let mut later = vec![];
            for (k, d) in todo {
                if let Some(m) = self.equivalent(&d) {
                    self.cache.insert(k, Some(m));
                    self.shared += 1;
                } else if round == 0 && self.limits.is_some() {
                    let ck = classless_key(&d);
                    match now.iter().position(|(_, o)| classless_key(o) == ck) {
                        Some(i) if self.reach(&d) > self.reach(&now[i].1) => later.push(std::mem::replace(&mut now[i], (k, d))),
                        Some(_) => later.push((k, d)),
                        None => now.push((k, d)),
                    }
                } else {
                    now.push((k, d));
                }
            }
            let idle = (width - now.len() % width) % width;
            if idle > 0 && !later.is_empty() {
                later.sort_by(|a, b| self.reach(&a.1).total_cmp(&self.reach(&b.1)));
                now.extend(later.drain(..idle.min(later.len())));
            }
            if !now.is_empty() {
                self.run(now, &mut first);
            }
            todo = later;
        }
        if let (Some(e), 0) = (first, self.succeeded) {
            return Err(e);
        }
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

    /// The same designs through an evaluator that knows the limits and one that does not:
    /// bit-identical FVs, and runs shared only where no actuator saturated.
    #[test]
    fn designs_of_other_classes_share_a_run_only_while_no_actuator_saturates() {
        use crate::evaluate::{native::NativeLoop, pool::Pool, Evaluate};
        let factory: crate::evaluate::pool::Factory = Arc::new(|_| Ok(Box::new(NativeLoop::default_system()) as Box<dyn Evaluate>));
        let pool = || Box::new(Pool::new(1, factory.clone()).unwrap());
        let mut shared = Evaluator::new(pool(), "native").with_limits(Catalogue::paper());
        let mut plain = Evaluator::new(pool(), "native");
        // a gentle heave loop on both axles, and an acceleration loop that class 1's 1 Nm
        // binds but class 2's 2 Nm and class 3's 5 Nm do not
        let gentle =
            |c: u8| Design { i_act_f: c, i_act_r: c, b_sen_z: true, b_cl_z: true, kp_z_f: 0.05, kp_z_r: 0.05, ..Default::default() };
        let strong = |c: u8| Design {
            i_act_f: c,
            i_act_r: c,
            b_sen_zdd: true,
            b_cl_zdd: true,
            kp_zdd_f: 0.01,
            kp_zdd_r: 0.01,
            ..Default::default()
        };
        let xs: Vec<Vec<f64>> = (1..=3).flat_map(|c| [gentle(c), strong(c)]).map(|d| d.to_vec().to_vec()).collect();
        let a = shared.fv(&xs).unwrap();
        let b = plain.fv(&xs).unwrap();
        assert_eq!(a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), b.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
        assert_eq!((plain.evaluations, plain.shared), (6, 0));
        // the gentle loop once (class 3, the largest limits, first); the strong one with class
        // 3 (which answers class 2) and with class 1, where the saturation acts
        assert_eq!((shared.evaluations, shared.shared), (3, 3), "{a:?}");
        assert!(b[0] == b[2] && b[2] == b[4] && b[1] != b[3] && b[3] == b[5], "{b:?}");
        // once known unsaturated, a later batch's other class is answered without a run
        let again = shared.fv(&[Design { i_act_f: 1, ..gentle(3) }.to_vec().to_vec()]).unwrap();
        assert_eq!((again[0].to_bits(), shared.evaluations, shared.shared), (b[0].to_bits(), 3, 4));
    }

    /// A screened design is scored unstable by `fv` without a run, simulated by
    /// `fv_simulated`, and refused by `feasible`; other designs pass untouched.
    #[test]
    fn the_screen_makes_designs_infeasible_without_running_them() {
        use crate::evaluate::{native::NativeLoop, pool::Pool, Evaluate};
        let factory: crate::evaluate::pool::Factory = Arc::new(|_| Ok(Box::new(NativeLoop::default_system()) as Box<dyn Evaluate>));
        let loud = Design { i_act_f: 3, i_act_r: 3, b_sen_zdd: true, b_cl_zdd: true, kp_zdd_f: 0.01, ..Default::default() };
        let quiet = Design { kp_zdd_f: 0.005, ..loud };
        let mut ev = Evaluator::new(Box::new(Pool::new(1, factory).unwrap()), "native")
            .with_screen(Arc::new(move |d: &Design| (d.kp_zdd_f == 0.01).then_some(1.5)));
        let xs = [loud, quiet].map(|d| d.to_vec().to_vec());
        let fv = ev.fv(&xs).unwrap();
        assert_eq!((fv[0], ev.evaluations, ev.linearly_unstable()), (UNSTABLE_FV, 1, 1));
        assert!(fv[1] < 85_526.0, "{fv:?}");
        let sim = ev.fv_simulated(&xs).unwrap();
        assert!(sim[0] < UNSTABLE_FV && sim[1] == fv[1] && ev.evaluations == 2, "{sim:?}");
        let ok = ev.feasible();
        assert!(!ok(&loud) && ok(&quiet));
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
