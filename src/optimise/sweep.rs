//! The paper's cost-capped sweep. One GA per cap (0 % to 100 % in equal steps) minimises FV
//! subject to cost <= cap; each cap's GA starts with the previous cap's best design and its
//! architectural neighbours in its population, so FV never increases from one cap to the
//! next. State is checkpointed after every generation; `resume` continues to exactly the
//! table of an uninterrupted run.

use super::ga::{self, GaSettings, GaState, SettingsError};
use super::{canonical, caps, design_of, genes, mark_front, Evaluator, Point, UNSTABLE_FV};
use crate::evaluate::EvalError;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;
use suspension_models::{Catalogue, Design, LOOPS};

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepSettings {
    pub caps: usize,
    pub seed: u64,
    pub ga: GaSettings,
    /// the hardware catalogue and search space (a checkpoint records it; older ones, without
    /// it, were the paper's)
    #[serde(default = "paper_catalogue")]
    pub catalogue: Catalogue,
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
}

/// Why a sweep stopped; each names the file or setting.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error(transparent)]
    Settings(#[from] SettingsError),
    #[error("caps = {0}: the sweep needs at least 2 caps (0 % and 100 %)")]
    Caps(usize),
    #[error("cannot create {path}: {source}")]
    Create { path: PathBuf, source: std::io::Error },
    #[error("--resume: cannot read {path}: {source}")]
    ResumeRead { path: PathBuf, source: std::io::Error },
    #[error("--resume: {path} is not a checkpoint of this program: {why}")]
    ResumeParse { path: PathBuf, why: String },
    #[error("--resume: {path} was written with other settings or another evaluator; rerun with the same flags, or without --resume")]
    ResumeMismatch { path: PathBuf },
    #[error("cannot write {path}: {source}")]
    Write { path: PathBuf, source: std::io::Error },
    #[error(transparent)]
    Eval(#[from] EvalError),
}

/// The previous cap's best and its architectural neighbours (each loop toggled with its
/// sensor, each axle's class one up or down), as seeds for the next cap's GA: the GA's
/// integer moves alone rarely add a loop whose gains all start at zero.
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
    for (f, r) in [(1i8, 0i8), (-1, 0), (0, 1), (0, -1)] {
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
    let same = serde_json::to_string(&cp.settings).ok() == serde_json::to_string(s).ok() && cp.evaluator == ev.name;
    if !same {
        return Err(SweepError::ResumeMismatch { path: path.into() });
    }
    Ok(cp)
}

pub struct Summary {
    pub points: Vec<Point>,
    pub seconds: f64,
    pub evaluations: usize,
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
    if s.caps < 2 {
        return Err(SweepError::Caps(s.caps));
    }
    std::fs::create_dir_all(out).map_err(|source| SweepError::Create { path: out.into(), source })?;
    let cp_path = out.join("checkpoint.json");
    let mut cp = if resume {
        load(&cp_path, s, ev)?
    } else {
        Checkpoint { settings: s.clone(), evaluator: ev.name.clone(), done: vec![], current: None }
    };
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
    Ok(Summary { points, seconds: t0.elapsed().as_secs_f64(), evaluations: ev.evaluations })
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
        let mut fv = match ev.fv(&feasible) {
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
    let (design, fv) = best_point(&st, ev)?;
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

/// The cap's point: the best feasible, stable design of the final population, or the passive
/// rig (cost 0, within every cap) when it is better or the GA found none. The FV reported is
/// always that design's own, never a penalty.
fn best_point(st: &GaState, ev: &mut Evaluator) -> Result<(Design, f64), SweepError> {
    let passive = Design::default();
    let passive_fv = ev.fv(&[passive.to_vec().to_vec()])?[0];
    let found = (0..st.scores.len())
        .filter(|&i| st.scores[i].1 <= 0.0 && st.scores[i].0 < UNSTABLE_FV)
        .min_by(|&a, &b| st.scores[a].0.total_cmp(&st.scores[b].0).then(a.cmp(&b)));
    Ok(match found {
        Some(i) if st.scores[i].0 <= passive_fv => (canonical(&design_of(&st.population[i])), st.scores[i].0),
        _ => (passive, passive_fv),
    })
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
