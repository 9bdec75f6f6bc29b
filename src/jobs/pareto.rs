//! `codesign pareto`: the sweep, its table and figures, a time-domain run per front point,
//! and optionally the exact and NSGA-II fronts with their hypervolumes.

use super::JobError;
use crate::evaluate::fmu::{default_spec, FmuLoop};
use crate::evaluate::isolated::{Isolated, Isolation};
use crate::evaluate::native::NativeLoop;
use crate::evaluate::pool::{Factory, Pool};
use crate::evaluate::{Batch, Evaluate};
use crate::optimise::fronts::{self, Combination};
use crate::optimise::ga::GaSettings;
use crate::optimise::nsga2::Nsga2Settings;
use crate::optimise::sweep::{self, Progress, SweepSettings};
use crate::optimise::{best_within, hypervolume, reference, Evaluator, Point};
use crate::report::{front, trace::write_trace};
use fmi_master::SystemSpec;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use suspension_models::{Catalogue, Design, PlantSpec};

/// A sweep config file: any of the sweep's settings (flags override it).
#[derive(Deserialize, Default, Debug)]
#[serde(deny_unknown_fields)]
pub struct SweepConfig {
    pub seed: Option<u64>,
    pub caps: Option<usize>,
    pub population: Option<usize>,
    pub elite_count: Option<usize>,
    pub crossover_fraction: Option<f64>,
    pub max_stall_generations: Option<usize>,
    pub function_tolerance: Option<f64>,
    pub max_generations: Option<usize>,
    pub max_time: Option<f64>,
}

impl SweepConfig {
    pub fn load(path: &Path) -> Result<SweepConfig, JobError> {
        let text = std::fs::read_to_string(path).map_err(|source| JobError::Read { path: path.into(), source })?;
        let origin = format!("config file {}", path.display());
        Ok(toml::from_str(&text).map_err(|e| suspension_models::TomlError::new(&origin, &text, &e))?)
    }
}

/// Where designs are evaluated.
#[derive(Clone, Debug)]
pub enum EvalPath {
    /// the closed loop in plain Rust on an LTI plant file (None: the surrogate), with the
    /// catalogue's actuators and delay
    Native { plant: Option<Box<PlantSpec>>, catalogue: Box<Catalogue> },
    /// a system of FMUs (the default one over our FMUs, or the user's, or with a swapped
    /// plant); `name` identifies it in checkpoints and summaries; with `isolate`, each pool
    /// thread's FMUs live in a worker process
    Fmu { spec: Box<SystemSpec>, name: String, isolate: Option<Isolation> },
}

impl EvalPath {
    /// The native loop on the surrogate and the paper's catalogue.
    pub fn native() -> EvalPath {
        EvalPath::Native { plant: None, catalogue: Box::new(Catalogue::paper().clone()) }
    }

    /// The default system over the FMUs in `dir`, FMI `version`, in process.
    pub fn default_fmus(dir: &Path, version: u8) -> EvalPath {
        EvalPath::Fmu { spec: Box::new(default_spec(dir, version)), name: format!("fmu-fmi{version}"), isolate: None }
    }

    /// The name checkpoints record and summaries print.
    pub fn name(&self) -> String {
        match self {
            EvalPath::Native { plant: None, .. } => "native".into(),
            EvalPath::Native { plant: Some(p), .. } => format!("native (plant of {} states)", p.n()),
            EvalPath::Fmu { name, isolate, .. } => format!("{name}{}", if isolate.is_some() { ", isolated" } else { "" }),
        }
    }

    fn native_loop(plant: &Option<Box<PlantSpec>>, cat: &Catalogue) -> Result<NativeLoop, crate::evaluate::LoopError> {
        match plant {
            Some(p) => NativeLoop::with_catalogue(p, cat),
            None => NativeLoop::with_catalogue(&PlantSpec::surrogate(), cat),
        }
    }

    /// `threads` evaluator threads on this path in this process.
    pub fn pool(&self, threads: usize) -> Result<Pool, crate::evaluate::pool::PoolError> {
        Pool::new(threads, self.factory())
    }

    /// Where a job's batches go: the other MPI ranks when this is rank 0 of a run over MPI,
    /// else `threads` threads here.
    pub fn backend(&self, threads: usize) -> Result<Box<dyn Batch>, JobError> {
        #[cfg(feature = "mpi")]
        if crate::evaluate::ranks::rank() == Some(0) {
            return Ok(Box::new(crate::evaluate::ranks::connect()?));
        }
        Ok(Box::new(self.pool(threads)?))
    }

    fn factory(&self) -> Factory {
        match self.clone() {
            EvalPath::Native { plant, catalogue } => {
                Arc::new(move |_| Ok(Box::new(EvalPath::native_loop(&plant, &catalogue)?) as Box<dyn Evaluate>))
            }
            EvalPath::Fmu { spec, isolate: None, .. } => Arc::new(move |_| Ok(Box::new(FmuLoop::new(&spec)?) as Box<dyn Evaluate>)),
            EvalPath::Fmu { spec, isolate: Some(iso), .. } => {
                Arc::new(move |_| Ok(Box::new(Isolated::new(iso.clone(), &spec)?) as Box<dyn Evaluate>))
            }
        }
    }

    /// One loop on this path (in process) for any number of recorded runs: setting a loop up
    /// (the FMUs extracted and instantiated, the road synthesised) took longer than a run.
    pub fn tracer(&self) -> Result<Tracer, JobError> {
        Ok(match self {
            EvalPath::Native { plant, catalogue } => Tracer::Native(Box::new(EvalPath::native_loop(plant, catalogue)?)),
            EvalPath::Fmu { spec, .. } => Tracer::Fmu(Box::new(FmuLoop::new(spec)?)),
        })
    }
}

/// Recorded runs on one path, see [`EvalPath::tracer`].
pub enum Tracer {
    Native(Box<NativeLoop>),
    Fmu(Box<FmuLoop>),
}

impl Tracer {
    pub fn run(&mut self, design: &Design) -> Result<crate::evaluate::Trace, JobError> {
        Ok(match self {
            Tracer::Native(l) => l.run(design, true),
            Tracer::Fmu(l) => l.run(design, true)?,
        })
    }
}

pub struct ParetoJob {
    pub out: PathBuf,
    pub settings: SweepSettings,
    pub threads: usize,
    pub path: EvalPath,
    /// paths the front is re-simulated on at the end; every FV must agree to [`VERIFY_REL`]
    pub verify: Vec<EvalPath>,
    pub resume: bool,
    /// also every architecture with its gains optimised
    pub exact: bool,
    /// also one NSGA-II run of this many generations
    pub nsga2: Option<usize>,
}

/// What happened, for the progress display.
pub enum Event<'a> {
    Generation(&'a Progress<'a>),
    CapDone,
    Combination {
        index: usize,
        count: usize,
        combination: Combination,
        fv: f64,
    },
    /// NSGA-II evaluated generation `generation` (0: the initial population) of `generations`
    Nsga2 {
        generation: usize,
        generations: usize,
        designs: usize,
    },
}

/// The exact front and the GA sweep's distance to it at each cap.
pub struct Exact {
    pub points: Vec<Point>,
    pub seconds: f64,
    /// (cap, GA FV, exact FV, gap [%])
    pub gaps: Vec<(f64, f64, f64, f64)>,
}

/// Relative FV agreement required of a front re-simulated on another path.
pub const VERIFY_REL: f64 = 1e-9;

pub struct ParetoReport {
    /// (path, front points re-simulated, largest relative FV difference)
    pub verified: Vec<(String, usize, f64)>,
    pub points: Vec<Point>,
    pub seconds: f64,
    pub evaluations: usize,
    pub files: Vec<PathBuf>,
    pub exact: Option<Exact>,
    pub nsga2: Option<Vec<Point>>,
    /// the hypervolume reference (100 % cost, passive FV)
    pub reference: [f64; 2],
    /// (front, hypervolume, points)
    pub hypervolumes: Vec<(&'static str, f64, usize)>,
    pub path: String,
    /// where the evaluations ran: "2 thread(s)", or the MPI ranks
    pub backend: String,
    /// over MPI: the summary of its messages (also in OUT/mpi_batches.csv, mpi_maps.csv)
    pub traffic: Option<String>,
}

pub fn run(job: &ParetoJob, on: &mut dyn FnMut(Event)) -> Result<ParetoReport, JobError> {
    // one run per output folder: a second would overwrite the first one's files
    let _lock = fmi_master::files::FolderLock::acquire(&job.out)?;
    job.settings.ga.validate().map_err(crate::optimise::sweep::SweepError::from)?;
    let mut ev = Evaluator::new(job.path.backend(job.threads)?, &job.path.name());
    let mut cap = None;
    let sum = sweep::sweep(&job.settings, &job.out, job.resume, &mut ev, &mut |p| {
        if cap.is_some_and(|c| c != p.cap_index) {
            on(Event::CapDone);
        }
        cap = Some(p.cap_index);
        on(Event::Generation(p));
    })?;
    on(Event::CapDone);
    let mut files = front::write_outputs(&job.out, &sum.points)?;
    files.extend(point_traces(&job.out, &sum.points, &job.path)?);
    files.extend(write_failures(&job.out, &ev)?);
    // the reference is the passive rig on this path's plant
    let passive = ev.fv(&[Design::default().to_vec().to_vec()])?[0];
    let refp = reference(passive);
    let front: Vec<Point> = sum.points.iter().filter(|p| p.nondominated).cloned().collect();
    let mut fronts: Vec<(&'static str, Vec<Point>)> = vec![("GA sweep", front)];
    let exact = if job.exact { Some(exact(job, &sum.points, &mut ev, &mut files, on)?) } else { None };
    if let Some(e) = &exact {
        fronts.push(("exact", e.points.iter().filter(|p| p.nondominated).cloned().collect()));
    }
    let nsga2 = match job.nsga2 {
        Some(generations) => {
            let ns = Nsga2Settings { generations, ..Default::default() };
            let mut step = |generation: usize, designs: usize| on(Event::Nsga2 { generation, generations, designs });
            let pts = fronts::nsga2_front(&ns, job.settings.seed, &mut ev, &job.settings.catalogue, &mut step)?;
            files.extend(front::write_named(&job.out, "nsga2", &pts)?);
            fronts.push(("NSGA-II", pts.clone()));
            Some(pts)
        }
        None => None,
    };
    let hypervolumes = fronts.iter().map(|(n, f)| (*n, hypervolume(f, refp), f.len())).collect();
    let verified = verify(job, &sum.points)?;
    files.push(write_run(job, &sum, &ev)?);
    let traffic = ev.traffic();
    if let Some(t) = &traffic {
        for (name, text) in [("mpi_batches.csv", t.batches_csv()), ("mpi_maps.csv", t.maps_csv())] {
            let f = job.out.join(name);
            crate::report::write(&f, &text).map_err(crate::report::ReportError::from)?;
            files.push(f);
        }
    }
    Ok(ParetoReport {
        verified,
        points: sum.points,
        seconds: sum.seconds,
        evaluations: sum.evaluations,
        files,
        exact,
        nsga2,
        reference: refp,
        hypervolumes,
        path: job.path.name(),
        backend: ev.backend(),
        traffic: traffic.map(|t| t.summary()),
    })
}

/// OUT/run.json: what the report's metadata table shows.
fn write_run(job: &ParetoJob, sum: &sweep::Summary, ev: &Evaluator) -> Result<PathBuf, JobError> {
    let s = &job.settings;
    let run = serde_json::json!({
        "version": env!("CARGO_PKG_VERSION"),
        "seed": s.seed,
        "caps": s.caps,
        "ga": s.ga.describe(),
        "catalogue": s.catalogue.name,
        "evaluation path": job.path.name(),
        "evaluations on": ev.backend(),
        "designs evaluated": sum.evaluations,
        "sweep wall time [s]": (sum.seconds * 10.0).round() / 10.0,
        "resumed": job.resume,
        "finished (UTC)": crate::report::utc(std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0)),
    });
    let f = job.out.join("run.json");
    crate::report::write(&f, &serde_json::to_string_pretty(&run).expect("json serialises")).map_err(crate::report::ReportError::from)?;
    Ok(f)
}

/// A time-domain run per front point under `out/points/point_NN/`, on the sweep's path.
fn point_traces(out: &Path, points: &[Point], path: &EvalPath) -> Result<Vec<PathBuf>, JobError> {
    let mut files = vec![];
    let mut tracer = path.tracer()?;
    for p in points.iter().filter(|p| p.nondominated) {
        let tr = tracer.run(&p.design)?;
        let dir = out.join("points").join(format!("point_{:02}", p.point));
        let title = format!("point {}: cost {:.1} %, FV {:.0} um/s^2", p.point, p.cost_percent, p.fv);
        files.extend(write_trace(&dir, &tr, &title)?);
    }
    Ok(files)
}

/// Each front point re-simulated on every verification path; a difference above
/// [`VERIFY_REL`] fails the run, naming the point and the path.
fn verify(job: &ParetoJob, points: &[Point]) -> Result<Vec<(String, usize, f64)>, JobError> {
    let mut out = vec![];
    for path in &job.verify {
        let mut worst = 0.0f64;
        let front: Vec<&Point> = points.iter().filter(|p| p.nondominated).collect();
        let mut tracer = path.tracer()?;
        for p in &front {
            let fv = tracer.run(&p.design)?.fv();
            let rel = ((fv - p.fv) / p.fv).abs();
            if rel.is_nan() || rel > VERIFY_REL {
                return Err(JobError::Design(format!(
                    "front point {} re-simulated on the {} path gives FV {fv} against {} on the sweep's ({rel:.1e} relative, more than {VERIFY_REL:e})",
                    p.point,
                    path.name(),
                    p.fv
                )));
            }
            worst = worst.max(rel);
        }
        out.push((path.name(), front.len(), worst));
    }
    Ok(out)
}

/// `failed.csv`: every design whose evaluation failed, with its cause (none: no file, and an
/// old one is removed).
fn write_failures(out: &Path, ev: &Evaluator) -> Result<Vec<PathBuf>, JobError> {
    let failed = ev.failures.lock().unwrap_or_else(|p| p.into_inner()).clone();
    let path = out.join("failed.csv");
    if failed.is_empty() {
        let _ = std::fs::remove_file(&path);
        return Ok(vec![]);
    }
    let mut text = String::from("\"cause\"");
    for k in suspension_models::DESIGN_KEYS {
        text.push_str(&format!(",\"{k}\""));
    }
    text.push('\n');
    for (d, cause) in &failed {
        text.push_str(&format!("\"{}\"", cause.replace('"', "'")));
        for v in d.to_vec() {
            text.push_str(&format!(",{v:?}"));
        }
        text.push('\n');
    }
    crate::report::write(&path, &text).map_err(crate::report::ReportError::from)?;
    Ok(vec![path])
}

/// `--exact` with a GA restricted to each combination (population at most 60), and the gap
/// of the sweep to it at each cap.
fn exact(
    job: &ParetoJob,
    sweep: &[Point],
    ev: &mut Evaluator,
    files: &mut Vec<PathBuf>,
    on: &mut dyn FnMut(Event),
) -> Result<Exact, JobError> {
    let t = std::time::Instant::now();
    let pop = job.settings.ga.population.min(60);
    let ga = GaSettings { population: pop, elite_count: (pop / 10).max(1), ..job.settings.ga.clone() };
    let points = fronts::exact(&ga, job.settings.seed, ev, &job.settings.catalogue, &mut |index, count, combination, fv| {
        on(Event::Combination { index, count, combination, fv })
    })?;
    files.extend(front::write_named(&job.out, "exact", &points)?);
    let front: Vec<Point> = points.iter().filter(|p| p.nondominated).cloned().collect();
    let gaps = sweep
        .iter()
        .filter_map(|p| best_within(&front, p.cap_percent).map(|best| (p.cap_percent, p.fv, best, (p.fv - best) / best * 100.0)))
        .collect();
    Ok(Exact { points, seconds: t.elapsed().as_secs_f64(), gaps })
}
