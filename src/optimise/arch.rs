//! The per-architecture sweep (`--method arch`, the default). A design's cost depends only on
//! its architecture (actuator class per axle, which loops act), so instead of one GA per cost
//! cap, every architecture of the catalogue is optimised once: its active gains by BOBYQA
//! (Powell's model-based derivative-free method, in the bounds), and every cap's best is then
//! read off the architectures' optima.
//!
//! Architectures are solved in levels by how many (loop, axle) controllers they run: 1 (one
//! loop on one axle), 2 (one loop on both axles, or both loops on one axle), 4. An
//! architecture starts from the best of its candidates: its sub-architectures' optima (one
//! loop or one axle fewer, the missing gains 0, which is the sub-architecture's own closed
//! loop) and the unions of two complementary ones (front gains from one, rear from the
//! other; or each loop's); the first level starts from the best of a few random points drawn
//! from the seed and the passive gains. All the architectures of one level run at once,
//! their evaluations gathered into batches ([`super::lockstep`]).
//!
//! BOBYQA works in gains scaled to 0..1 of their ranges; it minimises FV over the passive
//! rig's FV, with an unstable design scored [`BARRIER`] (a bounded cliff: a value of 1e12
//! would wreck the quadratic model around it). When its trust region reaches `rho_end` with
//! budget left and the last cycle still improved, it restarts from the best point.

use super::fronts::{combinations, restricted_genes, Combination};
use super::lockstep::{self, Objective, Solver};
use super::{canonical, caps, design_of, mark_front, Evaluator, Feasible, Point, UNSTABLE_FV};
use crate::evaluate::EvalError;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use suspension_models::design::gain_index;
use suspension_models::{Catalogue, Design, AXLES, LOOPS};

/// An unstable or failed design's objective value, in units of the passive rig's FV.
pub const BARRIER: f64 = 1.0;

/// The per-architecture method's settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ArchSettings {
    /// evaluations per architecture and start, its candidates included
    pub budget: usize,
    /// starts per architecture: from the best candidate, then from the next ones, then from
    /// fixed points spread over the box (each start with its own budget)
    pub starts: usize,
    /// random points drawn for a first-level architecture's candidates
    pub random_points: usize,
    /// BOBYQA's initial trust-region radius, in units of each gain's range
    pub rho_begin: f64,
    /// its final radius, likewise
    pub rho_end: f64,
}

impl Default for ArchSettings {
    fn default() -> Self {
        ArchSettings { budget: 60, starts: 1, random_points: 3, rho_begin: 0.2, rho_end: 1e-4 }
    }
}

/// A setting out of its range, named as in a sweep config file.
#[derive(Debug, thiserror::Error)]
pub enum ArchSettingsError {
    #[error("budget = {0}: an architecture needs at least 8 evaluations")]
    Budget(usize),
    #[error("starts = 0: an architecture needs at least one start")]
    Starts,
    #[error("rho_begin = {begin}, rho_end = {end}: the radii must satisfy 0 < rho_end <= rho_begin <= 0.5")]
    Radius { begin: f64, end: f64 },
}

impl ArchSettings {
    pub fn validate(&self) -> Result<(), ArchSettingsError> {
        if self.budget < 8 {
            return Err(ArchSettingsError::Budget(self.budget));
        }
        if self.starts == 0 {
            return Err(ArchSettingsError::Starts);
        }
        let (begin, end) = (self.rho_begin, self.rho_end);
        if !(end > 0.0 && end <= begin && begin <= 0.5) {
            return Err(ArchSettingsError::Radius { begin, end });
        }
        Ok(())
    }

    /// The settings as a person reads them (the report's run table).
    pub fn describe(&self) -> String {
        format!(
            "BOBYQA per architecture: {} evaluations per start, {} start(s), {} random points on the first level, trust region {} to {:e} of each gain's range",
            self.budget, self.starts, self.random_points, self.rho_begin, self.rho_end
        )
    }
}

/// One architecture's optimum.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Solved {
    pub combination: Combination,
    /// the best design found (canonical), or the architecture with zero gains if none was
    /// stable
    pub design: Design,
    /// its FV [um/s^2]; [`UNSTABLE_FV`] when no stable design was found
    pub fv: f64,
    /// objective calls this architecture made (candidates and solver; cache hits included)
    pub calls: usize,
    /// why BOBYQA stopped, per start
    pub status: Vec<String>,
}

/// (loop, axle) controllers an architecture runs: its level.
pub fn level(c: &Combination) -> usize {
    c.loops.iter().filter(|&&l| l).count() * c.classes.iter().filter(|&&k| k > 0).count()
}

/// One loop or one axle fewer (the passive rig for a first-level architecture is not listed).
pub fn subs(c: &Combination) -> Vec<Combination> {
    let mut out = vec![];
    if c.loops == [true, true] {
        for l in 0..2 {
            let mut s = *c;
            s.loops[l] = false;
            out.push(s);
        }
    }
    if c.classes.iter().all(|&k| k > 0) {
        for a in 0..2 {
            let mut s = *c;
            s.classes[a] = 0;
            out.push(s);
        }
    }
    out
}

/// The architecture's design with the gains of each of its controllers taken from the first of
/// `from` that runs that controller (0 where none does).
fn transplant(c: &Combination, cat: &Catalogue, from: &[&Design]) -> [f64; 18] {
    let genes = restricted_genes(*c, cat);
    let mut x: [f64; 18] = std::array::from_fn(|i| genes[i].lo);
    for l in LOOPS {
        for a in AXLES {
            if !c.loops[l as usize] || c.classes[a as usize] == 0 {
                continue;
            }
            if let Some(d) = from.iter().find(|d| d.active(l) && d.class(a) > 0) {
                let i = gain_index(l, a);
                x[i..i + 3].copy_from_slice(&d.gains(l, a));
            }
        }
    }
    x
}

/// One architecture's problem: which genes move, within which bounds.
struct Problem {
    combination: Combination,
    free: Vec<usize>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// the architecture with every free gene at its lower bound
    base: [f64; 18],
}

impl Problem {
    fn new(c: Combination, cat: &Catalogue) -> Problem {
        let g = restricted_genes(c, cat);
        let free: Vec<usize> = (0..18).filter(|&i| g[i].hi > g[i].lo).collect();
        Problem {
            combination: c,
            lo: free.iter().map(|&i| g[i].lo).collect(),
            hi: free.iter().map(|&i| g[i].hi).collect(),
            free,
            base: std::array::from_fn(|i| g[i].lo),
        }
    }

    fn design(&self, u: &[f64]) -> [f64; 18] {
        let mut x = self.base;
        for (k, &i) in self.free.iter().enumerate() {
            x[i] = (self.lo[k] + u[k].clamp(0.0, 1.0) * (self.hi[k] - self.lo[k])).clamp(self.lo[k], self.hi[k]);
        }
        x
    }

    fn scaled(&self, x: &[f64; 18]) -> Vec<f64> {
        self.free.iter().enumerate().map(|(k, &i)| ((x[i] - self.lo[k]) / (self.hi[k] - self.lo[k])).clamp(0.0, 1.0)).collect()
    }
}

/// A candidate start: a design and, when already known, its FV.
struct Candidate {
    x: [f64; 18],
    fv: Option<f64>,
}

fn candidates(p: &Problem, solved: &[Solved], cat: &Catalogue, s: &ArchSettings, seed: u64, index: usize) -> Vec<Candidate> {
    let c = &p.combination;
    let found: Vec<&Solved> = subs(c).iter().filter_map(|sc| solved.iter().find(|x| x.combination == *sc && x.fv < UNSTABLE_FV)).collect();
    let mut out = vec![];
    for f in &found {
        // the sub-architecture's own closed loop: the added controllers' gains are 0
        out.push(Candidate { x: transplant(c, cat, &[&f.design]), fv: Some(f.fv) });
    }
    for (i, a) in found.iter().enumerate() {
        for b in &found[i + 1..] {
            let x = transplant(c, cat, &[&a.design, &b.design]);
            if out.iter().all(|k| k.x != x) {
                out.push(Candidate { x, fv: None });
            }
        }
    }
    if found.is_empty() {
        out.push(Candidate { x: p.base, fv: None });
        let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(index as u64));
        for _ in 0..s.random_points {
            let u: Vec<f64> = p.free.iter().map(|_| rng.gen_range(0.0..1.0)).collect();
            out.push(Candidate { x: p.design(&u), fv: None });
        }
    }
    out
}

/// What BOBYQA minimises: FV / passive FV, [`BARRIER`] for an unstable design, NaN (which
/// ends it) when the driver stopped the architecture (a failed evaluation).
fn objective(fv: f64, passive_fv: f64) -> f64 {
    match fv {
        v if v.is_nan() => v,
        v if v < UNSTABLE_FV => v / passive_fv,
        _ => BARRIER,
    }
}

/// Solves one architecture through `f` (FV of a design, [`UNSTABLE_FV`] when unstable); the
/// best design it reports is one `feasible` accepts.
fn solve(p: &Problem, cands: Vec<Candidate>, s: &ArchSettings, passive_fv: f64, f: &mut Objective, feasible: &Feasible) -> Solved {
    let mut calls = 0usize;
    let mut best: ([f64; 18], f64) = (p.base, UNSTABLE_FV);
    // NaN: the driver stopped this architecture (an evaluation failed)
    let stopped = std::cell::Cell::new(false);
    let mut eval = |x: &[f64; 18], calls: &mut usize| -> f64 {
        if stopped.get() {
            return f64::NAN;
        }
        *calls += 1;
        let v = f(x);
        stopped.set(v.is_nan());
        v
    };
    let mut scored: Vec<([f64; 18], f64)> = vec![];
    for c in cands {
        let fv = match c.fv {
            Some(v) => v,
            None => eval(&c.x, &mut calls),
        };
        if !fv.is_nan() {
            scored.push((c.x, fv));
        }
    }
    // best first; ties keep the candidates' order
    scored.sort_by(|a, b| a.1.total_cmp(&b.1));
    for (x, fv) in &scored {
        if *fv < best.1 && feasible(&design_of(x)) {
            best = (*x, *fv);
        }
    }
    let mut status = vec![];
    let n = p.free.len();
    if n > 0 {
        let npt = 2 * n + 1;
        for start in (0..s.starts).take_while(|_| !stopped.get()) {
            let x0 = match scored.get(start) {
                Some(c) => c.0,
                None => p.design(&(0..n).map(|k| ((start * 7 + k * 3) % 10) as f64 / 10.0 + 0.05).collect::<Vec<_>>()),
            };
            let mut u = p.scaled(&x0);
            let mut cfg = bobyqa::Config::new(n);
            cfg.npt = npt;
            cfg.rho_begin = s.rho_begin;
            cfg.rho_end = s.rho_end;
            cfg.max_fun = s.budget.saturating_sub(if start == 0 { calls } else { 0 }).max(npt + 1);
            let mut restart = bobyqa::RestartConfig::new();
            restart.cycle_budget_frac = 0.0;
            restart.max_restarts = 3;
            cfg.restart = Some(restart);
            let outcome = match bobyqa::Bobyqa::new(n, cfg) {
                Ok(mut solver) => solver.minimize(
                    |u| {
                        let x = p.design(u);
                        let fv = eval(&x, &mut calls);
                        if fv < best.1 && feasible(&design_of(&x)) {
                            best = (x, fv);
                        }
                        objective(fv, passive_fv)
                    },
                    &mut u,
                    &vec![0.0; n],
                    &vec![1.0; n],
                ),
                Err(e) => {
                    status.push(format!("not started: {e}"));
                    continue;
                }
            };
            if !stopped.get() {
                status.push(format!("{:?} after {} evaluations", outcome.status, outcome.n_eval));
            }
        }
    }
    let design = canonical(&design_of(&best.0));
    Solved { combination: p.combination, design, fv: best.1, calls, status }
}

/// The architecture a design runs (its canonical form's classes and active loops).
pub fn combination_of(d: &Design) -> Combination {
    let c = canonical(d);
    Combination { classes: [c.i_act_f, c.i_act_r], loops: [c.active(suspension_models::Loop::Z), c.active(suspension_models::Loop::Zdd)] }
}

/// `d`'s gains refined by BOBYQA within its architecture, from `d` itself (its FV when known):
/// the GA's hybrid step. Returns the better of `d` and what BOBYQA found.
pub fn polish(
    d: &Design,
    fv: Option<f64>,
    cat: &Catalogue,
    s: &ArchSettings,
    passive_fv: f64,
    f: &mut Objective,
    feasible: &Feasible,
) -> Solved {
    let p = Problem::new(combination_of(d), cat);
    let x = canonical(d).to_vec();
    solve(&p, vec![Candidate { x, fv }], s, passive_fv, f, feasible)
}

/// What the method reports as it goes.
pub struct ArchProgress<'a> {
    /// architectures solved so far (resumed ones included), of `count`
    pub solved: usize,
    pub count: usize,
    pub level: usize,
    /// the architecture just solved; None after a round of evaluations (a slow plant's level
    /// takes many rounds before its first architecture ends)
    pub latest: Option<&'a Solved>,
    /// distinct designs evaluated so far in this process
    pub evaluations: usize,
}

/// The architectures of level `lv` not in `solved`, each with the index in `all` that seeds
/// its random starts: that of the first architecture of the same loops on the same axles, so
/// architectures that differ only in classes start alike, and share their runs while no
/// actuator saturates ([`Evaluator::with_limits`]).
fn unsolved(all: &[Combination], lv: usize, solved: &[Solved], cat: &Catalogue) -> Vec<(usize, Problem)> {
    let shape = |c: &Combination| (c.loops, c.classes.map(|k| k > 0));
    all.iter()
        .filter(|c| level(c) == lv && !solved.iter().any(|x| x.combination == **c))
        .map(|c| (all.iter().position(|o| shape(o) == shape(c)).unwrap_or(0), Problem::new(*c, cat)))
        .collect()
}

/// Every architecture of `cat`, solved in levels. `done` holds architectures already solved
/// (from a checkpoint); `save` sees the list after each new one (checkpoints), `progress`
/// likewise. The passive rig is evaluated first and listed as an architecture of its own.
pub fn solve_all(
    s: &ArchSettings,
    seed: u64,
    cat: &Catalogue,
    ev: &mut Evaluator,
    done: Vec<Solved>,
    save: &mut dyn FnMut(&[Solved]) -> bool,
    progress: &mut dyn FnMut(&ArchProgress),
) -> Result<Vec<Solved>, EvalError> {
    let all = combinations(cat);
    let passive = Design::default();
    let passive_fv = ev.fv(&[passive.to_vec().to_vec()])?[0];
    let mut solved = done;
    if !solved.iter().any(|x| x.combination == all[0]) {
        solved.push(Solved { combination: all[0], design: passive, fv: passive_fv, calls: 1, status: vec![] });
    }
    let mut levels: Vec<usize> = all.iter().map(level).filter(|&l| l > 0).collect();
    levels.sort();
    levels.dedup();
    let mut failure: Option<EvalError> = None;
    let feasible = ev.feasible();
    for lv in levels {
        let todo = unsolved(&all, lv, &solved, cat);
        let prior = solved.clone();
        let solvers: Vec<Solver<Solved>> = todo
            .iter()
            .map(|(i, p)| {
                let cands = candidates(p, &prior, cat, s, seed, *i);
                let feasible = feasible.clone();
                Box::new(move |f: &mut Objective| solve(p, cands, s, passive_fv, f, &*feasible)) as Solver<Solved>
            })
            .collect();
        let count = all.len();
        let evaluations = std::cell::Cell::new(ev.evaluations);
        let done_so_far = std::cell::Cell::new(solved.len());
        // both the rounds and the architectures' ends report
        let progress = std::cell::RefCell::new(&mut *progress);
        let mut evaluate = |xs: &[Vec<f64>]| -> Vec<f64> {
            // simulated, the screen left to `feasible`: a smoother model for BOBYQA
            let r = ev.fv_simulated(xs);
            evaluations.set(ev.evaluations);
            (progress.borrow_mut())(&ArchProgress {
                solved: done_so_far.get(),
                count,
                level: lv,
                latest: None,
                evaluations: ev.evaluations,
            });
            match r {
                Ok(v) => v,
                Err(e) => {
                    failure.get_or_insert(e);
                    vec![]
                }
            }
        };
        let mut fresh: Vec<Solved> = vec![];
        let mut stop = false;
        let mut on_done = |_: usize, r: &Solved| {
            fresh.push(r.clone());
            let mut now = solved.clone();
            now.extend(fresh.iter().cloned());
            stop |= !save(&now);
            done_so_far.set(now.len());
            (progress.borrow_mut())(&ArchProgress { solved: now.len(), count, level: lv, latest: Some(r), evaluations: evaluations.get() });
        };
        let results = lockstep::run(solvers, &mut evaluate, &mut on_done);
        if let Some(e) = failure.take() {
            return Err(e);
        }
        solved.extend(results);
        if stop {
            break;
        }
    }
    // the order of the catalogue's architectures, whatever order they were solved in
    solved.sort_by_key(|x| all.iter().position(|c| *c == x.combination));
    Ok(solved)
}

/// Each cap's point: the best architecture that costs at most the cap (the passive rig
/// always does).
pub fn front(solved: &[Solved], cat: &Catalogue, ncaps: usize) -> Vec<Point> {
    let mut points: Vec<Point> = caps(ncaps)
        .iter()
        .enumerate()
        .map(|(k, &cap)| {
            let best = solved
                .iter()
                .filter(|x| x.fv < UNSTABLE_FV && cat.cost_percent(&x.design) <= cap + 1e-9)
                .min_by(|a, b| a.fv.total_cmp(&b.fv).then(cat.cost_percent(&a.design).total_cmp(&cat.cost_percent(&b.design))))
                .expect("the passive rig is within every cap");
            Point {
                point: k + 1,
                cap_percent: cap,
                cost_percent: cat.cost_percent(&best.design),
                fv: best.fv,
                nondominated: false,
                design: best.design,
                generations: 0,
            }
        })
        .collect();
    mark_front(&mut points);
    points
}

/// Every architecture's optimum as a front of its own (`--exact`'s layout: one point per
/// architecture with a stable design).
pub fn architecture_points(solved: &[Solved], cat: &Catalogue) -> Vec<Point> {
    let mut points: Vec<Point> = solved
        .iter()
        .filter(|x| x.fv < UNSTABLE_FV)
        .enumerate()
        .map(|(k, x)| {
            let cost = cat.cost_percent(&x.design);
            Point { point: k + 1, cap_percent: cost, cost_percent: cost, fv: x.fv, nondominated: false, design: x.design, generations: 0 }
        })
        .collect();
    mark_front(&mut points);
    points
}

#[cfg(test)]
mod tests {
    use super::*;
    use suspension_models::{Axle, Loop};

    #[test]
    fn levels_and_sub_architectures() {
        let all = combinations(Catalogue::paper());
        let count = |l| all.iter().filter(|c| level(c) == l).count();
        assert_eq!((count(0), count(1), count(2), count(4)), (1, 12, 24, 9));
        let full = Combination { classes: [2, 3], loops: [true, true] };
        assert_eq!(
            subs(&full),
            vec![
                Combination { classes: [2, 3], loops: [false, true] },
                Combination { classes: [2, 3], loops: [true, false] },
                Combination { classes: [0, 3], loops: [true, true] },
                Combination { classes: [2, 0], loops: [true, true] },
            ]
        );
        assert!(subs(&Combination { classes: [1, 0], loops: [false, true] }).is_empty());
    }

    /// A quadratic bowl over an architecture's free gains (in units of their ranges) with its
    /// minimum at `centre`: f = passive (0.2 + sum (u_i - c_i)^2) where stable; the minimiser
    /// over the box is the centre clamped to it, and the minimum is known analytically.
    fn bowl<'a>(p: &'a Problem, centre: &[f64], unstable_above: f64) -> impl FnMut(&[f64]) -> f64 + 'a {
        let centre = centre.to_vec();
        move |x: &[f64]| {
            let x: &[f64; 18] = x.try_into().unwrap();
            let u = p.scaled(x);
            if u[0] > unstable_above {
                return UNSTABLE_FV;
            }
            85_526.0 * (0.2 + u.iter().zip(&centre).map(|(a, c)| (a - c).powi(2)).sum::<f64>())
        }
    }

    fn solved_on(c: Combination, centre: &[f64], unstable_above: f64, budget: usize) -> (Solved, Vec<f64>, f64) {
        let cat = Catalogue::paper();
        let p = Problem::new(c, cat);
        assert_eq!(p.free.len(), centre.len());
        let s = ArchSettings { budget, ..Default::default() };
        let cands = candidates(&p, &[], cat, &s, 1, 0);
        let mut f = bowl(&p, centre, unstable_above);
        let r = solve(&p, cands, &s, 85_526.0, &mut f, &|_| true);
        let want: Vec<f64> = centre
            .iter()
            .enumerate()
            .map(|(k, c)| if k == 0 { c.clamp(0.0, unstable_above.min(1.0)) } else { c.clamp(0.0, 1.0) })
            .collect();
        let fmin = 85_526.0 * (0.2 + want.iter().zip(centre).map(|(a, c)| (a - c).powi(2)).sum::<f64>());
        (r, want, fmin)
    }

    /// Known optima inside the box, on its bounds (both), and at the edge of an unstable
    /// region, in 3 and 6 dimensions (the first two levels), within the default budget; 12
    /// dimensions with a larger one.
    #[test]
    fn bobyqa_finds_known_optima_inside_and_on_the_bounds() {
        let one = Combination { classes: [1, 0], loops: [false, true] };
        let two = Combination { classes: [2, 3], loops: [false, true] };
        let four = Combination { classes: [2, 3], loops: [true, true] };
        // (architecture, centre, unstable above this u_0, budget, relative FV tolerance): the
        // optimum against the unstable region's cliff is the hard case for a quadratic model
        let cases: Vec<(Combination, Vec<f64>, f64, usize, f64)> = vec![
            (one, vec![0.3, 0.6, 0.45], 2.0, 60, 1e-4),
            (one, vec![1.4, -0.3, 0.5], 2.0, 60, 1e-4),
            (two, vec![0.2, 0.7, 0.1, 0.9, 0.35, 0.5], 2.0, 60, 1e-4),
            (two, vec![-0.5, 1.2, 0.1, 0.9, 2.0, 0.5], 2.0, 60, 1e-4),
            (one, vec![0.9, 0.5, 0.5], 0.6, 150, 5e-3),
            (four, (0..12).map(|k| (k as f64 * 0.37) % 1.3 - 0.1).collect(), 2.0, 300, 1e-4),
        ];
        for (c, centre, edge, budget, tol) in cases {
            let (r, want, fmin) = solved_on(c, &centre, edge, budget);
            let p = Problem::new(c, Catalogue::paper());
            let got = p.scaled(&r.design.to_vec());
            let dist = got.iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(r.fv >= fmin * (1.0 - 1e-12), "{c:?}: below the analytic minimum");
            assert!(
                (r.fv - fmin) / fmin < tol && dist < 100.0 * tol.sqrt() * 0.02,
                "{c:?} centre {centre:?}: FV {} vs {fmin}, at {got:?} vs {want:?}, {} calls, {:?}",
                r.fv,
                r.calls,
                r.status
            );
            assert!(r.calls <= budget, "{c:?}: {} calls for a budget of {budget}", r.calls);
        }
    }

    /// The union of the front-only and the rear-only optimum takes each axle's gains from the
    /// architecture that runs it.
    #[test]
    fn transplant_takes_each_controller_from_the_architecture_that_runs_it() {
        let cat = Catalogue::paper();
        let front = Design { i_act_f: 2, b_sen_zdd: true, b_cl_zdd: true, kp_zdd_f: 0.01, ki_zdd_f: 0.002, ..Default::default() };
        let rear = Design { i_act_r: 1, b_sen_zdd: true, b_cl_zdd: true, kp_zdd_r: 0.03, kd_zdd_r: 0.004, ..Default::default() };
        let c = Combination { classes: [2, 1], loops: [false, true] };
        let d = design_of(&transplant(&c, cat, &[&front, &rear]));
        assert_eq!(d.gains(Loop::Zdd, Axle::Front), [0.01, 0.002, 0.0]);
        assert_eq!(d.gains(Loop::Zdd, Axle::Rear), [0.03, 0.0, 0.004]);
        assert_eq!((d.i_act_f, d.i_act_r, d.b_cl_zdd, d.b_cl_z), (2, 1, true, false));
    }
}
