//! The paper's cost-capped sweep. One GA per cap (0 % to 100 % in equal steps) minimises FV
//! subject to cost <= cap; each cap's GA starts with the previous cap's best design and its
//! architectural neighbours in its population, so FV never increases from one cap to the
//! next. State is checkpointed after every generation; `resume` continues to exactly the
//! table of an uninterrupted run.

use super::arch::{self, ArchProgress, ArchSettings, ArchSettingsError, Solved};
use super::ga::{self, GaSettings, GaState, SettingsError};
use super::lockstep;
use super::{canonical, caps, design_of, genes, mark_front, Evaluator, Point, UNSTABLE_FV};
use crate::evaluate::EvalError;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;
use suspension_models::{Catalogue, Design, LOOPS};

/// How a sweep finds each cap's best design.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// every architecture once, its gains by BOBYQA, warm-started from its sub-architectures
    /// ([`arch`]); each cap's best read off the optima
    #[default]
    Arch,
    /// the paper's: one mixed-integer GA per cap ([`ga`])
    Ga,
}

impl Method {
    /// The name flags and config files use.
    pub fn name(self) -> &'static str {
        match self {
            Method::Arch => "arch",
            Method::Ga => "ga",
        }
    }

    /// Checkpoints written before the method was recorded were the GA's.
    fn of_old_checkpoints() -> Method {
        Method::Ga
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepSettings {
    pub caps: usize,
    pub seed: u64,
    #[serde(default = "Method::of_old_checkpoints")]
    pub method: Method,
    pub ga: GaSettings,
    #[serde(default)]
    pub arch: ArchSettings,
    /// the hardware catalogue and search space (a checkpoint records it; older ones, without
    /// it, were the paper's)
    #[serde(default = "paper_catalogue")]
    pub catalogue: Catalogue,
    /// let designs whose linear closed loop is unstable compete (held by saturation in a limit
    /// cycle, their FV can look good); by default they are infeasible where the loop is known
    #[serde(default)]
    pub allow_unstable: bool,
    /// what the run is made from (the job's record: plant, FMUs and files with their sha256,
    /// start values), compared on `--resume` like every other setting
    #[serde(default)]
    pub inputs: serde_json::Value,
}

impl SweepSettings {
    /// The method and its settings as a person reads them (the report's run table).
    pub fn describe_method(&self) -> String {
        match self.method {
            Method::Arch => self.arch.describe(),
            Method::Ga => format!("the paper's mixed-integer GA per cap: {}", self.ga.describe()),
        }
    }
}

fn paper_catalogue() -> Catalogue {
    Catalogue::paper().clone()
}

#[derive(Serialize, Deserialize)]
struct Checkpoint {
    settings: SweepSettings,
    evaluator: String,
    done: Vec<Point>,
    current: Option<GaState>,
    /// the per-architecture method's architectures solved so far
    #[serde(default)]
    solved: Vec<Solved>,
}

/// Why a sweep stopped; each names the file or setting.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error(transparent)]
    Settings(#[from] SettingsError),
    #[error(transparent)]
    Arch(#[from] ArchSettingsError),
    #[error("caps = {0}: the sweep needs at least 2 caps (0 % and 100 %)")]
    Caps(usize),
    #[error("cannot create {path}: {source}")]
    Create { path: PathBuf, source: std::io::Error },
    #[error("--resume: cannot read {path}: {source}")]
    ResumeRead { path: PathBuf, source: std::io::Error },
    #[error("--resume: {path} is not a checkpoint of this program: {why}")]
    ResumeParse { path: PathBuf, why: String },
    #[error(
        "--resume: {path} was written with another {setting} ({then} then, {now} now); rerun with the same flags, or without --resume"
    )]
    ResumeMismatch { path: PathBuf, setting: String, then: String, now: String },
    #[error("cannot write {path}: {source}")]
    Write { path: PathBuf, source: std::io::Error },
    #[error(transparent)]
    Eval(#[from] EvalError),
}

/// The previous cap's best and its architectural neighbours (each loop toggled with its
/// sensor, each axle's class one up or down, and one up with the other down), as seeds for
/// the next cap's GA: the GA's integer moves alone rarely add a loop whose gains all start at
/// zero, and a trade of classes between the axles ([2,2] -> [3,1]) is two moves whose first
/// step is worse or over the cap.
fn neighbours(d: &Design, classes: usize) -> Vec<Vec<f64>> {
    let mut out = vec![d.to_vec().to_vec()];
    let mut push = |x: Design| {
        let v = x.to_vec().to_vec();
        if !out.contains(&v) {
            out.push(v);
        }
    };
    for l in LOOPS {
        let mut t = *d;
        t.set_loop(l, !d.loop_on(l));
        push(t);
    }
    for (f, r) in [(1i8, 0i8), (-1, 0), (0, 1), (0, -1), (1, -1), (-1, 1)] {
        let (nf, nr) = (d.i_act_f as i8 + f, d.i_act_r as i8 + r);
        let n = classes as i8;
        if (0..=n).contains(&nf) && (0..=n).contains(&nr) {
            push(Design { i_act_f: nf as u8, i_act_r: nr as u8, ..*d });
        }
    }
    out
}

fn save(path: &Path, cp: &Checkpoint) -> Result<(), SweepError> {
    // written whole: a kill never leaves a half-written checkpoint
    let text = serde_json::to_string(cp).expect("a checkpoint serialises");
    fmi_master::run::write(path, &text).map_err(|e| SweepError::Write { path: e.path, source: e.source })
}

fn load(path: &Path, s: &SweepSettings, ev: &Evaluator) -> Result<Checkpoint, SweepError> {
    let text = std::fs::read_to_string(path).map_err(|source| SweepError::ResumeRead { path: path.into(), source })?;
    let cp: Checkpoint = serde_json::from_str(&text).map_err(|e| SweepError::ResumeParse { path: path.into(), why: e.to_string() })?;
    let mismatch =
        |setting: &str, then: String, now: String| SweepError::ResumeMismatch { path: path.into(), setting: setting.into(), then, now };
    if cp.evaluator != ev.name {
        return Err(mismatch("evaluation path", cp.evaluator, ev.name.clone()));
    }
    let (then, now) = (serde_json::to_value(&cp.settings).unwrap_or_default(), serde_json::to_value(s).unwrap_or_default());
    if let Some((key, a, b)) = first_difference("", &then, &now) {
        let show = |x: Option<&serde_json::Value>| x.map_or("none".to_string(), |x| abbreviate(&x.to_string()));
        return Err(mismatch(&key, show(a), show(b)));
    }
    consistent(&cp).map_err(|why| SweepError::ResumeParse {
        path: path.into(),
        why: format!("{why} (edited, or of another build?); rerun without --resume"),
    })?;
    Ok(cp)
}

/// What a checkpoint holds is what this sweep could have written: points at its caps, no
/// more of them than caps, each design one of its catalogue with its cost, within its cap,
/// and a finite FV (or the unstable mark); the architectures solved likewise.
fn consistent(cp: &Checkpoint) -> Result<(), String> {
    let cat = &cp.settings.catalogue;
    let grid = super::caps(cp.settings.caps);
    if cp.done.len() > grid.len() {
        return Err(format!("{} points for {} caps", cp.done.len(), grid.len()));
    }
    let design = |d: &Design, what: &str| -> Result<(), String> {
        d.validate().map_err(|e| format!("{what}: {e}"))?;
        if !cat.has_classes(d) {
            return Err(format!("{what}: actuator classes [{}, {}] where the catalogue has {}", d.i_act_f, d.i_act_r, cat.classes()));
        }
        match cat.outside(d) {
            Some((key, v, hi)) => Err(format!("{what}: {key} = {v:e} above its bound {hi}")),
            None => Ok(()),
        }
    };
    let fv_ok = |fv: f64| fv.is_finite() && (0.0..=super::UNSTABLE_FV).contains(&fv);
    for (i, p) in cp.done.iter().enumerate() {
        let what = format!("point {}", p.point);
        if p.cap_percent != grid[i] {
            return Err(format!("{what}: cap {} % where cap {} of the sweep is {} %", p.cap_percent, i + 1, grid[i]));
        }
        design(&p.design, &what)?;
        let cost = cat.cost_percent(&p.design);
        if (p.cost_percent - cost).abs() > 1e-9 * cost.max(1.0) || p.cost_percent > p.cap_percent + 1e-9 {
            return Err(format!("{what}: cost {} % (its design costs {cost} %) under a cap of {} %", p.cost_percent, p.cap_percent));
        }
        if !fv_ok(p.fv) {
            return Err(format!("{what}: FV {}", p.fv));
        }
    }
    for a in &cp.solved {
        let what = format!("architecture [{}, {}]", a.design.i_act_f, a.design.i_act_r);
        design(&a.design, &what)?;
        if !fv_ok(a.fv) {
            return Err(format!("{what}: FV {}", a.fv));
        }
    }
    Ok(())
}

/// The first setting (a dotted key: `arch.budget`) whose value differs between two
/// checkpoints' settings, with both values.
fn first_difference<'a>(
    at: &str,
    then: &'a serde_json::Value,
    now: &'a serde_json::Value,
) -> Option<(String, Option<&'a serde_json::Value>, Option<&'a serde_json::Value>)> {
    match (then.as_object(), now.as_object()) {
        (Some(a), Some(b)) => {
            let keys = b.keys().chain(a.keys().filter(|k| !b.contains_key(*k)));
            keys.filter_map(|k| {
                let key = if at.is_empty() { k.clone() } else { format!("{at}.{k}") };
                match (a.get(k), b.get(k)) {
                    (Some(x), Some(y)) => first_difference(&key, x, y),
                    (x, y) => Some((key, x, y)),
                }
            })
            .next()
        }
        _ => (then != now).then(|| (at.to_string(), Some(then), Some(now))),
    }
}

/// A setting's value, cut to a readable length for an error line.
fn abbreviate(s: &str) -> String {
    if s.chars().count() <= 60 {
        s.to_string()
    } else {
        format!("{}...", s.chars().take(57).collect::<String>())
    }
}

pub struct Summary {
    pub points: Vec<Point>,
    pub seconds: f64,
    pub evaluations: usize,
    /// the per-architecture method's optima (empty for the GA)
    pub architectures: Vec<Solved>,
    /// continued from a checkpoint (false for `resume` without one: a fresh start)
    pub resumed: bool,
}

/// Progress of a sweep, for whoever shows it.
pub struct Progress<'a> {
    pub cap_index: usize,
    pub caps: usize,
    pub cap_percent: f64,
    pub state: &'a GaState,
    pub designs_per_s: f64,
    /// designs whose evaluation failed since the last report, with the cause
    pub failed: &'a [(Design, String)],
}

/// `out/checkpoint.json`'s path, the checkpoint and whether it was read back: when resuming
/// (the same settings and evaluator, or an error naming the difference), else a fresh one;
/// `resume` without a checkpoint starts fresh, so that a batch job can pass it every time.
/// Checks the caps and creates `out`.
fn open_checkpoint(s: &SweepSettings, out: &Path, resume: bool, ev: &Evaluator) -> Result<(PathBuf, Checkpoint, bool), SweepError> {
    if s.caps < 2 {
        return Err(SweepError::Caps(s.caps));
    }
    std::fs::create_dir_all(out).map_err(|source| SweepError::Create { path: out.into(), source })?;
    let cp_path = out.join("checkpoint.json");
    let resumed = resume && cp_path.exists();
    let cp = if resumed {
        load(&cp_path, s, ev)?
    } else {
        Checkpoint { settings: s.clone(), evaluator: ev.name.clone(), done: vec![], current: None, solved: vec![] }
    };
    Ok((cp_path, cp, resumed))
}

/// The sweep; writes `out/checkpoint.json` as it goes and returns the table. `progress` sees
/// every generation.
pub fn sweep(
    s: &SweepSettings,
    out: &Path,
    resume: bool,
    ev: &mut Evaluator,
    progress: &mut dyn FnMut(&Progress),
) -> Result<Summary, SweepError> {
    s.ga.validate()?;
    let (cp_path, mut cp, resumed) = open_checkpoint(s, out, resume, ev)?;
    let t0 = Instant::now();
    let capv = caps(s.caps);
    for (ci, &cap) in capv.iter().enumerate().skip(cp.done.len()) {
        let p = one_cap(s, ci, cap, &mut cp, &cp_path, ev, progress)?;
        cp.done.push(p);
        cp.current = None;
        save(&cp_path, &cp)?;
    }
    let mut points = cp.done;
    mark_front(&mut points);
    Ok(Summary { points, seconds: t0.elapsed().as_secs_f64(), evaluations: ev.evaluations, architectures: vec![], resumed })
}

/// The per-architecture sweep ([`arch`]); writes `out/checkpoint.json` after every
/// architecture, and `resume` skips those already solved (the rest are solved again from
/// their candidates, which gives the uninterrupted run's table).
pub fn architectures(
    s: &SweepSettings,
    out: &Path,
    resume: bool,
    ev: &mut Evaluator,
    progress: &mut dyn FnMut(&ArchProgress),
) -> Result<Summary, SweepError> {
    s.arch.validate()?;
    let (cp_path, mut cp, resumed) = open_checkpoint(s, out, resume, ev)?;
    let t0 = Instant::now();
    let mut write_err = None;
    let before = std::mem::take(&mut cp.solved);
    let mut save_now = |now: &[Solved]| -> bool {
        cp.solved = now.to_vec();
        match save(&cp_path, &cp) {
            Ok(()) => true,
            Err(e) => {
                write_err.get_or_insert(e);
                false
            }
        }
    };
    let solved = arch::solve_all(&s.arch, s.seed, &s.catalogue, ev, before, &mut save_now, progress)?;
    if let Some(e) = write_err {
        return Err(e);
    }
    let points = arch::front(&solved, &s.catalogue, s.caps);
    cp.solved = solved.clone();
    cp.done = points.clone();
    save(&cp_path, &cp)?;
    Ok(Summary { points, seconds: t0.elapsed().as_secs_f64(), evaluations: ev.evaluations, architectures: solved, resumed })
}

/// The GA of cap `ci` (from the checkpoint's state when resuming), its best point.
fn one_cap(
    s: &SweepSettings,
    ci: usize,
    cap: f64,
    cp: &mut Checkpoint,
    cp_path: &Path,
    ev: &mut Evaluator,
    progress: &mut dyn FnMut(&Progress),
) -> Result<Point, SweepError> {
    let cat = &s.catalogue;
    let genes = genes(cat);
    let seed = s.seed.wrapping_mul(1_000_003).wrapping_add(ci as u64);
    let start = match cp.current.take() {
        Some(st) => st,
        None => {
            let seeds: Vec<Vec<f64>> = cp.done.last().map(|p| neighbours(&p.design, cat.classes())).unwrap_or_default();
            ga::fresh(ga::initial(&s.ga, &genes, &seeds, seed))
        }
    };
    let tc = Instant::now();
    let (mut failure, mut write_err) = (None, None);
    let failures = ev.failures.clone();
    let mut seen = failures.lock().unwrap_or_else(|p| p.into_inner()).len();
    // Deb's penalty never uses an infeasible design's own FV (it scores the worst feasible
    // FV plus the violation), so only designs within the cap are simulated
    let mut evaluate = |xs: &[Vec<f64>]| -> Vec<ga::Score> {
        // a design costs what its canonical form costs: sensors without loops, actuators
        // without loops do nothing and are not bought (the closed loop is the same)
        let viol: Vec<f64> = xs.iter().map(|x| (cat.cost_percent(&canonical(&design_of(x))) - cap).max(0.0)).collect();
        let feasible: Vec<Vec<f64>> = xs.iter().zip(&viol).filter(|(_, v)| **v <= 0.0).map(|(x, _)| x.clone()).collect();
        // simulated, as the per-architecture method's: a linearly unstable design steers the
        // search but is never reported (best_point, hybrid)
        let mut fv = match ev.fv_simulated(&feasible) {
            Ok(f) => f.into_iter(),
            Err(e) => {
                failure.get_or_insert(SweepError::Eval(e));
                vec![UNSTABLE_FV; feasible.len()].into_iter()
            }
        };
        viol.iter().map(|&v| if v <= 0.0 { (fv.next().unwrap_or(UNSTABLE_FV), 0.0) } else { (UNSTABLE_FV, v) }).collect()
    };
    let mut after = |st: &GaState| -> bool {
        cp.current = Some(st.clone());
        if let Err(e) = save(cp_path, cp) {
            write_err.get_or_insert(e);
            return false;
        }
        let rate = st.evaluations as f64 / tc.elapsed().as_secs_f64().max(1e-9);
        let all = failures.lock().unwrap_or_else(|p| p.into_inner());
        progress(&Progress { cap_index: ci, caps: s.caps, cap_percent: cap, state: st, designs_per_s: rate, failed: &all[seen..] });
        seen = all.len();
        true
    };
    let (st, _stop) = ga::run(&s.ga, &genes, seed, start, &mut evaluate, &mut after);
    if let Some(e) = failure.or(write_err) {
        return Err(e);
    }
    let best = best_point(&st, ev)?;
    let (design, fv) = hybrid(s, cap, &st, ev, best)?;
    Ok(Point {
        point: ci + 1,
        cap_percent: cap,
        cost_percent: cat.cost_percent(&design),
        fv,
        nondominated: false,
        design,
        generations: st.generation + 1,
    })
}

/// The cap's point: the best design of the final population within the cap, stable and
/// linearly stable ([`Evaluator::feasible`]), or the passive
/// rig (cost 0, within every cap) when it is better or the GA found none. The FV reported is
/// always that design's own, never a penalty.
fn best_point(st: &GaState, ev: &mut Evaluator) -> Result<(Design, f64), SweepError> {
    let passive = Design::default();
    let passive_fv = ev.fv(&[passive.to_vec().to_vec()])?[0];
    let ok = ev.feasible();
    let found = (0..st.scores.len())
        .filter(|&i| st.scores[i].1 <= 0.0 && st.scores[i].0 < UNSTABLE_FV && ok(&design_of(&st.population[i])))
        .min_by(|&a, &b| st.scores[a].0.total_cmp(&st.scores[b].0).then(a.cmp(&b)));
    Ok(match found {
        Some(i) if st.scores[i].0 <= passive_fv => (canonical(&design_of(&st.population[i])), st.scores[i].0),
        _ => (passive, passive_fv),
    })
}

/// The GA's hybrid step (MATLAB `ga`'s HybridFcn, which it offers only without integer
/// constraints): the best design of each of the `hybrid` best distinct architectures in the
/// final population, and the best design moved to each architectural neighbour within the cap
/// (a loop toggled, a class one up or down, classes traded between the axles), have their
/// gains refined by BOBYQA ([`arch::polish`], the per-architecture method's budget each); the
/// best of those and `best` is the cap's point. The GA finds the region; tuning 6-12 gains to
/// the last percent, and trading a class between the axles (two integer moves whose first is
/// worse), is what it does slowly.
fn hybrid(s: &SweepSettings, cap: f64, st: &GaState, ev: &mut Evaluator, best: (Design, f64)) -> Result<(Design, f64), SweepError> {
    if s.ga.hybrid == 0 {
        return Ok(best);
    }
    let cat = &s.catalogue;
    let mut order: Vec<usize> = (0..st.scores.len()).filter(|&i| st.scores[i].1 <= 0.0 && st.scores[i].0 < UNSTABLE_FV).collect();
    order.sort_by(|&a, &b| st.scores[a].0.total_cmp(&st.scores[b].0).then(a.cmp(&b)));
    let mut starts: Vec<(Design, Option<f64>)> = vec![];
    let mut seen = vec![];
    for i in order {
        let d = canonical(&design_of(&st.population[i]));
        let c = arch::combination_of(&d);
        if seen.len() < s.ga.hybrid && !seen.contains(&c) && c.loops != [false, false] {
            seen.push(c);
            starts.push((d, Some(st.scores[i].0)));
        }
    }
    for x in neighbours(&best.0, cat.classes()).into_iter().skip(1) {
        let d = canonical(&design_of(&x));
        let c = arch::combination_of(&d);
        if !seen.contains(&c) && c.loops != [false, false] && cat.cost_percent(&d) <= cap + 1e-9 {
            seen.push(c);
            starts.push((d, None));
        }
    }
    let passive_fv = ev.fv(&[Design::default().to_vec().to_vec()])?[0];
    let mut failure = None;
    let feasible = ev.feasible();
    let mut evaluate = |xs: &[Vec<f64>]| -> Vec<f64> {
        ev.fv_simulated(xs).unwrap_or_else(|e| {
            failure.get_or_insert(e);
            vec![]
        })
    };
    // every start at once, their evaluations in one batch per round (as a level's architectures)
    let arch_s = &s.arch;
    let solvers: Vec<lockstep::Solver<arch::Solved>> = starts
        .into_iter()
        .map(|(d, fv)| {
            let ok = feasible.clone();
            Box::new(move |f: &mut lockstep::Objective| arch::polish(&d, fv, cat, arch_s, passive_fv, f, &*ok))
                as lockstep::Solver<arch::Solved>
        })
        .collect();
    let polished = lockstep::run(solvers, &mut evaluate, &mut |_, _| {});
    if let Some(e) = failure {
        return Err(e.into());
    }
    let mut out = best;
    for r in polished {
        if r.fv < out.1 {
            out = (r.design, r.fv);
        }
    }
    Ok(out)
}

/// A progress line of the sweep (for logs; the CLI draws a bar on terminals).
pub fn describe(p: &Progress) -> String {
    let b = p.state.best.last().copied().unwrap_or(f64::NAN);
    format!(
        "cap {:>2}/{} ({:5.1} %): generation {:>3}, best FV {b:>10.1} um/s^2, {:>7.0} designs/s",
        p.cap_index + 1,
        p.caps,
        p.cap_percent,
        p.state.generation,
        p.designs_per_s
    )
}
