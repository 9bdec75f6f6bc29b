//! `codesign pareto`: the sweep, its table and figures, a time-domain run per front point,
//! and optionally the exact and NSGA-II fronts with their hypervolumes.

use super::JobError;
use crate::evaluate::fmu::{default_spec, FmuLoop};
use crate::evaluate::isolated::{Isolated, Isolation};
use crate::evaluate::native::NativeLoop;
use crate::evaluate::pool::{Factory, Pool};
use crate::evaluate::{Batch, Evaluate};
use crate::optimise::arch::{self, ArchProgress, ArchSettings};
use crate::optimise::fronts;
use crate::optimise::ga::GaSettings;
use crate::optimise::nsga2::Nsga2Settings;
use crate::optimise::sweep::{self, Method, Progress, SweepError, SweepSettings};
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
    pub method: Option<Method>,
    pub budget: Option<usize>,
    pub starts: Option<usize>,
    pub population: Option<usize>,
    pub elite_count: Option<usize>,
    pub crossover_fraction: Option<f64>,
    pub max_stall_generations: Option<usize>,
    pub function_tolerance: Option<f64>,
    pub max_generations: Option<usize>,
    pub max_time: Option<f64>,
    pub hybrid: Option<usize>,
    pub allow_unstable: Option<bool>,
}

impl SweepConfig {
    pub fn load(path: &Path) -> Result<SweepConfig, JobError> {
        let text = std::fs::read_to_string(path).map_err(|source| JobError::Read { path: path.into(), source })?;
        let origin = format!("config file {}", path.display());
        Ok(toml::from_str(&text).map_err(|e| suspension_models::TomlError::new(&origin, &text, &e))?)
    }

    /// `self`'s settings where given, else `under`'s (flags over a config file).
    pub fn over(self, under: SweepConfig) -> SweepConfig {
        SweepConfig {
            seed: self.seed.or(under.seed),
            caps: self.caps.or(under.caps),
            method: self.method.or(under.method),
            budget: self.budget.or(under.budget),
            starts: self.starts.or(under.starts),
            population: self.population.or(under.population),
            elite_count: self.elite_count.or(under.elite_count),
            crossover_fraction: self.crossover_fraction.or(under.crossover_fraction),
            max_stall_generations: self.max_stall_generations.or(under.max_stall_generations),
            function_tolerance: self.function_tolerance.or(under.function_tolerance),
            max_generations: self.max_generations.or(under.max_generations),
            max_time: self.max_time.or(under.max_time),
            hybrid: self.hybrid.or(under.hybrid),
            allow_unstable: self.allow_unstable.or(under.allow_unstable),
        }
    }

    /// (key, given) of the GA's settings.
    fn ga_keys(&self) -> [(&'static str, bool); 8] {
        [
            ("population", self.population.is_some()),
            ("elite_count", self.elite_count.is_some()),
            ("crossover_fraction", self.crossover_fraction.is_some()),
            ("max_stall_generations", self.max_stall_generations.is_some()),
            ("function_tolerance", self.function_tolerance.is_some()),
            ("max_generations", self.max_generations.is_some()),
            ("max_time", self.max_time.is_some()),
            ("hybrid", self.hybrid.is_some()),
        ]
    }

    /// (key, given) of the per-architecture method's settings.
    fn arch_keys(&self) -> [(&'static str, bool); 2] {
        [("budget", self.budget.is_some()), ("starts", self.starts.is_some())]
    }

    /// The sweep's settings: what is given here over the defaults (15 caps, seed 1, the
    /// per-architecture method, the paper's Table 4 for the GA), checked.
    pub fn settings(&self, catalogue: Catalogue) -> Result<SweepSettings, JobError> {
        let mut ga = GaSettings::default();
        let g = &mut ga;
        g.population = self.population.unwrap_or(g.population);
        g.elite_count = self.elite_count.unwrap_or(g.elite_count);
        g.crossover_fraction = self.crossover_fraction.unwrap_or(g.crossover_fraction);
        g.max_stall_generations = self.max_stall_generations.unwrap_or(g.max_stall_generations);
        g.function_tolerance = self.function_tolerance.unwrap_or(g.function_tolerance);
        g.max_generations = self.max_generations.unwrap_or(g.max_generations);
        g.max_time = self.max_time.unwrap_or(g.max_time);
        g.hybrid = self.hybrid.unwrap_or(g.hybrid);
        let mut arch = ArchSettings::default();
        arch.budget = self.budget.unwrap_or(arch.budget);
        arch.starts = self.starts.unwrap_or(arch.starts);
        let method = self.method.unwrap_or_default();
        let (mine, theirs) = match method {
            Method::Arch => (&self.ga_keys()[..], Method::Ga),
            Method::Ga => (&self.arch_keys()[..], Method::Arch),
        };
        if let Some(key) = mine.iter().find_map(|(k, given)| given.then_some(*k)) {
            return Err(JobError::MethodSetting { key, method: method.name(), owner: theirs.name() });
        }
        match method {
            Method::Ga => ga.validate().map_err(SweepError::from)?,
            Method::Arch => arch.validate().map_err(SweepError::from)?,
        }
        Ok(SweepSettings {
            caps: self.caps.unwrap_or(15),
            seed: self.seed.unwrap_or(1),
            method,
            ga,
            arch,
            catalogue,
            allow_unstable: self.allow_unstable.unwrap_or(false),
            inputs: serde_json::Value::Null,
        })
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
    Fmu {
        spec: Box<SystemSpec>,
        name: String,
        isolate: Option<Isolation>,
        /// the catalogue when the design component is our controller, whose classes act only
        /// through their output limits (None: a user's controller, whose classes may mean more)
        limits: Option<Box<Catalogue>>,
        /// the plant's linear model under the system's names, when known ([`super::linear_plant`])
        linear: Option<Box<PlantSpec>>,
    },
}

impl EvalPath {
    /// The native loop on the surrogate and the paper's catalogue.
    pub fn native() -> EvalPath {
        EvalPath::Native { plant: None, catalogue: Box::new(Catalogue::paper().clone()) }
    }

    /// The default system over the FMUs in `dir`, FMI `version`, in process.
    pub fn default_fmus(dir: &Path, version: u8) -> EvalPath {
        EvalPath::Fmu {
            spec: Box::new(default_spec(dir, version)),
            name: format!("fmu-fmi{version}"),
            isolate: None,
            limits: Some(Box::new(Catalogue::paper().clone())),
            linear: Some(Box::new(PlantSpec::surrogate())),
        }
    }

    /// The catalogue whose classes act only through their limits, when that is known: designs
    /// that differ only in classes may then share unsaturated runs ([`Evaluator::with_limits`]).
    pub fn limits(&self) -> Option<&Catalogue> {
        match self {
            EvalPath::Native { catalogue, .. } => Some(catalogue),
            EvalPath::Fmu { limits, .. } => limits.as_deref(),
        }
    }

    /// The plant's linear model and the catalogue of our controller, when both are known: the
    /// closed loop of every design is then a known linear system ([`crate::analysis::baseline::Screen`]).
    pub fn linear(&self) -> Option<(PlantSpec, &Catalogue)> {
        match self {
            EvalPath::Native { plant, catalogue } => Some((plant.as_deref().cloned().unwrap_or_else(PlantSpec::surrogate), catalogue)),
            EvalPath::Fmu { linear: Some(p), limits: Some(c), .. } => Some(((**p).clone(), c)),
            EvalPath::Fmu { .. } => None,
        }
    }

    /// What a run on this path is made from, with the files `named`.
    pub fn record(&self, named: &crate::report::record::Named) -> Result<crate::report::record::Inputs, JobError> {
        Ok(match self {
            EvalPath::Native { catalogue, .. } => crate::report::record::Inputs::of(None, Some(catalogue), named),
            EvalPath::Fmu { spec, limits, .. } => crate::report::record::Inputs::of(Some(spec), limits.as_deref(), named),
        }?)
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
    /// the per-architecture method solved one more architecture
    Architecture(&'a ArchProgress<'a>),
    /// `--exact` solved one more architecture
    Exact(&'a ArchProgress<'a>),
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
    /// `--resume` found no checkpoint and the sweep started from the beginning
    pub started_fresh: bool,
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
    /// distinct designs whose linear closed loop is unstable, and how the sweep treated them
    pub linearly_unstable: (usize, &'static str),
}

/// The job's evaluator on its backend, sharing unsaturated runs where the classes are known
/// to act only through their limits.
fn evaluator(job: &ParetoJob) -> Result<Evaluator, JobError> {
    let mut ev = Evaluator::new(job.path.backend(job.threads)?, &job.path.name());
    if let Some(cat) = job.path.limits() {
        ev = ev.with_limits(cat);
    }
    if let (Some((plant, cat)), false) = (job.path.linear(), job.settings.allow_unstable) {
        let screen = crate::analysis::baseline::Screen::new(&plant, cat)?;
        ev = ev.with_screen(std::sync::Arc::new(move |d| match screen.verdict(d) {
            Ok((rho, crate::analysis::baseline::Verdict::Unstable)) => Some(rho),
            _ => None,
        }));
    }
    Ok(ev)
}

pub fn run(job: &ParetoJob, on: &mut dyn FnMut(Event)) -> Result<ParetoReport, JobError> {
    // one run per output folder: a second would overwrite the first one's files
    let _lock = fmi_master::files::FolderLock::acquire(&job.out)?;
    job.settings.ga.validate().map_err(crate::optimise::sweep::SweepError::from)?;
    let mut ev = evaluator(job)?;
    let sum = match job.settings.method {
        Method::Ga => {
            let mut cap = None;
            let sum = sweep::sweep(&job.settings, &job.out, job.resume, &mut ev, &mut |p| {
                if cap.is_some_and(|c| c != p.cap_index) {
                    on(Event::CapDone);
                }
                cap = Some(p.cap_index);
                on(Event::Generation(p));
            })?;
            on(Event::CapDone);
            sum
        }
        Method::Arch => sweep::architectures(&job.settings, &job.out, job.resume, &mut ev, &mut |p| on(Event::Architecture(p)))?,
    };
    let (record, about) = made(&job.settings);
    let made = front::Made { record: &record, about: &about };
    let mut files = front::write_outputs(&job.out, &sum.points, &made)?;
    if !sum.architectures.is_empty() {
        let points = arch::architecture_points(&sum.architectures, &job.settings.catalogue);
        files.extend(front::write_named(&job.out, "architectures", &points, &made)?);
    }
    files.extend(point_traces(&job.out, &sum.points, &job.path)?);
    files.extend(write_failures(&job.out, &ev)?);
    // the reference is the passive rig on this path's plant
    let passive = ev.fv(&[Design::default().to_vec().to_vec()])?[0];
    let refp = reference(passive);
    let front: Vec<Point> = sum.points.iter().filter(|p| p.nondominated).cloned().collect();
    let label = match job.settings.method {
        Method::Ga => "GA sweep",
        Method::Arch => "sweep",
    };
    let mut fronts: Vec<(&'static str, Vec<Point>)> = vec![(label, front)];
    let exact = if job.exact { Some(exact(job, &sum.points, &mut ev, &mut files, on)?) } else { None };
    if let Some(e) = &exact {
        fronts.push(("exact", e.points.iter().filter(|p| p.nondominated).cloned().collect()));
    }
    let nsga2 = match job.nsga2 {
        Some(generations) => {
            let ns = Nsga2Settings { generations, ..Default::default() };
            let mut step = |generation: usize, designs: usize| on(Event::Nsga2 { generation, generations, designs });
            let pts = fronts::nsga2_front(&ns, job.settings.seed, &mut ev, &job.settings.catalogue, &mut step)?;
            files.extend(front::write_named(&job.out, "nsga2", &pts, &made)?);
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
        files.extend(write_traffic(&job.out, t)?);
    }
    Ok(ParetoReport {
        verified,
        started_fresh: job.resume && !sum.resumed,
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
        linearly_unstable: (ev.linearly_unstable(), screen(job)),
    })
}

/// A front file's "run" record (what it was made from, how) and the plant and catalogue in a
/// few words: the same on every backend, so the files stay byte-identical across them.
fn made(s: &SweepSettings) -> (serde_json::Value, String) {
    let record = serde_json::json!({
        "version": env!("CARGO_PKG_VERSION"),
        "inputs": s.inputs,
        "method": s.describe_method(),
        "seed": s.seed,
        "caps": s.caps,
        "allow_unstable": s.allow_unstable,
    });
    let about = crate::report::record::Inputs::of_settings(s).map(|i| i.short()).unwrap_or_else(|| "the run's plant".into());
    (record, about)
}

/// OUT/mpi_batches.csv and mpi_maps.csv: the MPI backend's messages.
fn write_traffic(out: &Path, t: &crate::evaluate::ranks::Traffic) -> Result<Vec<PathBuf>, JobError> {
    let mut files = vec![];
    for (name, text) in [("mpi_batches.csv", t.batches_csv()), ("mpi_maps.csv", t.maps_csv())] {
        let f = out.join(name);
        crate::report::write(&f, &text).map_err(crate::report::ReportError::from)?;
        files.push(f);
    }
    Ok(files)
}

/// OUT/run.json: what the report's metadata table shows.
fn write_run(job: &ParetoJob, sum: &sweep::Summary, ev: &Evaluator) -> Result<PathBuf, JobError> {
    let s = &job.settings;
    let run = serde_json::json!({
        "version": env!("CARGO_PKG_VERSION"),
        "seed": s.seed,
        "caps": s.caps,
        "method": s.describe_method(),
        "catalogue": s.catalogue.name,
        "inputs": s.inputs,
        "evaluation path": job.path.name(),
        "evaluations on": ev.backend(),
        "designs evaluated": sum.evaluations,
        "designs answered by another class's unsaturated run": ev.shared,
        "linearly unstable designs": screen(job),
        "designs found linearly unstable": ev.linearly_unstable(),
        "sweep wall time [s]": (sum.seconds * 10.0).round() / 10.0,
        "resumed": sum.resumed,
        "finished (UTC)": crate::report::utc(std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0)),
    });
    let f = job.out.join("run.json");
    crate::report::write(&f, &serde_json::to_string_pretty(&run).expect("json serialises")).map_err(crate::report::ReportError::from)?;
    Ok(f)
}

/// How the sweep treats designs whose linear closed loop is unstable, in a few words.
pub fn screen(job: &ParetoJob) -> &'static str {
    match (job.path.linear().is_some(), job.settings.allow_unstable) {
        (_, true) => "allowed (--allow-unstable): they compete on their simulated FV",
        (true, false) => "infeasible: the plant's linear model is known, and no such design is reported",
        (false, false) => "not screened: the plant's linear model is not known (another tool's plant without Model Exchange to linearise, or a controller not ours)",
    }
}

/// A time-domain run per front point under `out/points/point_NN/`, on the sweep's path; where
/// the plant's linear model is known each point's metrics.json also carries its linear closed
/// loop's verdict.
fn point_traces(out: &Path, points: &[Point], path: &EvalPath) -> Result<Vec<PathBuf>, JobError> {
    let mut files = vec![];
    let mut tracer = path.tracer()?;
    let linear = path.linear();
    for p in points.iter().filter(|p| p.nondominated) {
        let tr = tracer.run(&p.design)?;
        let dir = out.join("points").join(format!("point_{:02}", p.point));
        let title = format!("point {}: cost {:.1} %, FV {:.0} um/s^2", p.point, p.cost_percent, p.fv);
        let verdict = match &linear {
            Some((plant, cat)) => Some(crate::analysis::baseline::design_verdict(plant, &p.design, cat)?),
            None => None,
        };
        files.extend(write_trace(&dir, &tr, &title, verdict)?);
        files.extend(write_design(&dir, &p.design, &format!("point {} of {}", p.point, out.display()))?);
    }
    Ok(files)
}

/// A front point's design for other tools: design.toml (`codesign simulate --design`) and
/// design.ssv, an SSP parameter set of the controller FMU's 18 parameters.
fn write_design(dir: &Path, d: &Design, what: &str) -> Result<Vec<PathBuf>, JobError> {
    let toml = dir.join("design.toml");
    let comment = format!("{what}: codesign simulate --design design.toml (and --plant, --catalogue as in the sweep)");
    crate::report::write(&toml, &d.to_toml(&comment)).map_err(crate::report::ReportError::from)?;
    let ssv = dir.join("design.ssv");
    crate::report::write(&ssv, &fmi_master::ssp::parameter_values("design", &d.parameters())).map_err(crate::report::ReportError::from)?;
    Ok(vec![toml, ssv])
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

/// `--exact`'s settings: the per-architecture method with 10x the sweep's budget per start, 3
/// starts, 4x the random points on the first level, a trust region down to 1e-8 of each
/// gain's range (the sweep stops at 1e-4, where FV has settled to about 1e-6).
pub fn exact_settings(s: &ArchSettings) -> ArchSettings {
    ArchSettings { budget: 10 * s.budget, starts: 3, random_points: 4 * s.random_points, rho_end: s.rho_end.min(1e-8), ..s.clone() }
}

/// `--exact`: every architecture solved with [`exact_settings`] on the same evaluator (its
/// cache serves both), and the sweep's gap to that front at each cap.
fn exact(
    job: &ParetoJob,
    sweep: &[Point],
    ev: &mut Evaluator,
    files: &mut Vec<PathBuf>,
    on: &mut dyn FnMut(Event),
) -> Result<Exact, JobError> {
    let t = std::time::Instant::now();
    let s = exact_settings(&job.settings.arch);
    let cat = &job.settings.catalogue;
    let solved = arch::solve_all(&s, job.settings.seed, cat, ev, vec![], &mut |_| true, &mut |p| on(Event::Exact(p)))?;
    let points = arch::architecture_points(&solved, cat);
    let (record, about) = made(&job.settings);
    files.extend(front::write_named(&job.out, "exact", &points, &front::Made { record: &record, about: &about })?);
    let front: Vec<Point> = points.iter().filter(|p| p.nondominated).cloned().collect();
    let gaps = sweep
        .iter()
        .filter_map(|p| best_within(&front, p.cap_percent).map(|best| (p.cap_percent, p.fv, best, (p.fv - best) / best * 100.0)))
        .collect();
    Ok(Exact { points, seconds: t.elapsed().as_secs_f64(), gaps })
}
