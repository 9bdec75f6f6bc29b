//! One closed-loop evaluation of a design, and what it reports: on the native path
//! ([`native`], the reference equations in plain Rust: the test oracle and speed baseline),
//! on the FMU path ([`fmu`], the FMUs stepped by the generic master), and many at once on
//! worker threads ([`pool`]), optionally each with its FMUs in a worker process
//! ([`isolated`]), or on MPI ranks ([`ranks`]); the last three are backends of one
//! [`Batch`] interface.

pub mod fmu;
pub mod isolated;
mod kernel;
mod lanes;
pub mod native;
pub mod pool;
pub mod ranks;

use suspension_models::Design;

/// What an evaluation reports (docs/method.md §4).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Metrics {
    /// FV [um/s^2] = 1000 rms(zddot) over the window; infinite when unstable
    pub fv: f64,
    /// max |zddot| [mm/s^2]
    pub peak_zddot: f64,
    /// rms of the saturated control effort over the four actuators [Nm]
    pub rms_effort: f64,
    /// largest |saturated control effort| per axle (front, rear) [Nm]: below the axle's limit,
    /// the saturation never acted, so any class of a limit at least this gives the same run
    pub peak_effort: [f64; 2],
    pub unstable: bool,
}

/// Running sums behind [`Metrics`], updated every sample in the same order by both paths.
#[derive(Clone, Copy, Debug, Default)]
pub struct Accum {
    sq: f64,
    peak: f64,
    effort_sq: f64,
    peak_effort: [f64; 2],
}

impl Accum {
    #[inline]
    pub fn add(&mut self, zddot: f64, u: &[f64; 4], d: &[f64; 4]) {
        self.sq += zddot * zddot;
        self.peak = self.peak.max(zddot.abs());
        for i in 0..4 {
            let f = u[i] - d[i];
            self.effort_sq += f * f;
            self.peak_effort[i / 2] = self.peak_effort[i / 2].max(f.abs());
        }
    }

    pub fn metrics(&self, samples: usize, unstable: bool) -> Metrics {
        let n = samples.max(1) as f64;
        Metrics {
            fv: if unstable { f64::INFINITY } else { 1000.0 * (self.sq / n).sqrt() },
            peak_zddot: self.peak,
            rms_effort: (self.effort_sq / (4.0 * n)).sqrt(),
            peak_effort: self.peak_effort,
            unstable,
        }
    }
}

/// Time series of one closed-loop run on the sample grid t_k = k Ts.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    pub metrics: Metrics,
    pub ts: f64,
    pub z: Vec<f64>,
    pub zddot: Vec<f64>,
    pub u: [Vec<f64>; 4],
    pub f_sat: [Vec<f64>; 2],
    pub d: [Vec<f64>; 4],
    /// Set when the run stopped early because it diverged.
    pub unstable_at: Option<usize>,
}

impl Trace {
    /// FV [um/s^2] = 1000 rms(zddot [mm/s^2]) over the window (docs/method.md §4).
    pub fn fv(&self) -> f64 {
        self.metrics.fv
    }

    /// Appends one sample of every series.
    #[inline]
    pub fn push(&mut self, z: f64, zddot: f64, u: &[f64; 4], d: &[f64; 4], f_sat: (f64, f64)) {
        self.zddot.push(zddot);
        self.z.push(z);
        for i in 0..4 {
            self.u[i].push(u[i]);
            self.d[i].push(d[i]);
        }
        self.f_sat[0].push(f_sat.0);
        self.f_sat[1].push(f_sat.1);
    }
}

/// FV [um/s^2] of a zddot series [mm/s^2].
pub fn fv(zddot: &[f64]) -> f64 {
    let n = zddot.len().max(1) as f64;
    1000.0 * (zddot.iter().map(|a| a * a).sum::<f64>() / n).sqrt()
}

/// |zddot| beyond which a run counts as diverged [mm/s^2] (1e3 x the passive peak).
pub const DIVERGENCE_MM_S2: f64 = 1e6;

/// Did the run diverge at this sample?
#[inline]
pub fn diverged(zddot: f64) -> bool {
    !zddot.is_finite() || zddot.abs() > DIVERGENCE_MM_S2
}

/// One closed-loop evaluator (native or FMU path), owned by one worker.
pub trait Evaluate: Send {
    fn evaluate(&mut self, design: &Design) -> Result<Metrics, EvalError>;

    /// Designs this evaluator runs in one pass at best (the native loop's SIMD lanes).
    fn lanes(&self) -> usize {
        1
    }

    /// Several designs, `out[i]` for `designs[i]`, each exactly what [`Evaluate::evaluate`]
    /// gives it.
    fn evaluate_many(&mut self, designs: &[Design]) -> Vec<Result<Metrics, EvalError>> {
        designs.iter().map(|d| self.evaluate(d)).collect()
    }
}

/// Many evaluations at once, results by index (`out[i]` belongs to `designs[i]`), so the same
/// designs give the same answers on every backend: threads in this process ([`pool::Pool`],
/// each thread's FMUs in process or in a worker process), or MPI ranks ([`ranks`]).
pub trait Batch {
    fn map(&self, designs: &[Design]) -> Vec<Result<Metrics, EvalError>>;

    /// What the backend measured of its messages (MPI ranks), for the run's outputs.
    fn traffic(&self) -> Option<ranks::Traffic> {
        None
    }

    /// The backend in a few words, for summaries: "2 thread(s)", "2 MPI ranks x 1 thread".
    fn describe(&self) -> String;

    /// Designs it evaluates at once (its threads, over every rank).
    fn width(&self) -> usize {
        1
    }
}

/// Why an evaluation produced no metrics.
#[derive(Clone, Debug, thiserror::Error)]
pub enum EvalError {
    #[error(transparent)]
    Sim(#[from] std::sync::Arc<fmi_master::SimError>),
    #[error("the evaluation panicked: {0}")]
    Panicked(String),
    #[error("not evaluated: worker {0} died")]
    WorkerDied(usize),
    #[error("{0}")]
    Crashed(String),
    #[error("in the worker process: {0}")]
    Remote(String),
}

impl From<fmi_master::SimError> for EvalError {
    fn from(e: fmi_master::SimError) -> EvalError {
        EvalError::Sim(std::sync::Arc::new(e))
    }
}

/// Why a closed loop could not be set up on a plant or system.
#[derive(Debug, thiserror::Error)]
pub enum LoopError {
    #[error("the plant has no output '{name}' (outputs: {outputs})")]
    NoOutput { name: &'static str, outputs: String },
    #[error("the plant has {0} inputs; the closed loop drives 4 (u_fr, u_fl, u_rr, u_rl)")]
    Inputs(usize),
    #[error("delay 0 with a non-zero D is an algebraic loop; use delay >= 1")]
    AlgebraicLoop,
    #[error(transparent)]
    Road(#[from] suspension_models::road::RoadError),
    #[error(transparent)]
    Plant(#[from] suspension_models::plant::PlantError),
    #[error(transparent)]
    Build(#[from] fmi_master::BuildError),
    #[error(transparent)]
    Spec(#[from] fmi_master::system::SpecError),
    #[error("the system has no component '{0}' to set the design on (its `design` field)")]
    NoDesignComponent(String),
    #[error("[probes] {role}: {why} (roles: z, zddot, u = [4 signals], d = [4 signals])")]
    Probe { role: String, why: String },
    #[error("worker process: {0}")]
    Worker(String),
    #[error("the catalogue's sample_period = {catalogue} s differs from the road's {road} s; the native loop runs at one rate (use the FMU path)")]
    Rate { catalogue: f64, road: f64 },
}
