//! `codesign simulate`: one design's closed loop, its series and figure, its FV.

use super::{JobError, SystemOptions};
use crate::analysis::baseline::{design_verdict, Verdict};
use crate::evaluate::fmu::FmuLoop;
use crate::evaluate::native::NativeLoop;
use crate::evaluate::Trace;
use crate::report::trace::write_trace;
use std::path::PathBuf;
use suspension_models::{Catalogue, Design, PlantSpec};

/// Where the loop runs.
pub enum Source {
    /// the reference equations in plain Rust, on the surrogate or a plant file
    Native { plant_file: Option<PathBuf> },
    /// through the FMUs of a system
    Fmu(Box<SystemOptions>),
}

pub struct SimulateJob {
    pub design: Design,
    pub source: Source,
    /// the hardware catalogue (the FMU path carries it in the system's start values)
    pub catalogue: Catalogue,
    /// where simulation.csv and simulation.svg go
    pub out: PathBuf,
    /// the plant as an LTI model when it is known (a plant file, the surrogate, one of our plant
    /// FMUs, which carry their matrices, or another tool's linearised): the linear verdict is
    /// computed on it
    pub linear: Option<PlantSpec>,
}

pub struct Simulated {
    pub trace: Trace,
    pub files: Vec<PathBuf>,
    /// what the master decided on the user's behalf
    pub notes: Vec<String>,
    /// "native" or "FMU"
    pub path: &'static str,
    /// the sampled closed loop's spectral radius (roots at z = 1 left out) and verdict; None
    /// when the plant is not known as an LTI model
    pub linear: Option<(f64, Verdict)>,
}

pub fn run(job: &SimulateJob) -> Result<Simulated, JobError> {
    // one run per output folder: a second would overwrite the first one's files
    let _lock = fmi_master::files::FolderLock::acquire(&job.out)?;
    if !job.catalogue.has_classes(&job.design) {
        let n = job.catalogue.classes();
        let (f, r) = (job.design.i_act_f, job.design.i_act_r);
        return Err(JobError::Design(format!("the design's actuator classes {f}/{r} go beyond the catalogue's {n}")));
    }
    let mut linear_plant = job.linear.clone();
    let (trace, notes, path) = match &job.source {
        Source::Native { plant_file } => {
            let plant = match plant_file {
                Some(f) => PlantSpec::load(f)?,
                None => PlantSpec::surrogate(),
            };
            let native = NativeLoop::with_catalogue(&plant, &job.catalogue)?;
            linear_plant.get_or_insert(plant);
            (native.run(&job.design, true), vec![], "native")
        }
        Source::Fmu(opts) => {
            let mut l = FmuLoop::new(&opts.spec()?)?;
            let notes = l.system().notes.clone();
            (l.run(&job.design, true)?, notes, "FMU")
        }
    };
    let mut notes = notes;
    if let Some((key, value, hi)) = job.catalogue.outside(&job.design) {
        notes.push(format!("note: {key} = {value} is outside the co-design search space (0..{hi}); simulated as given"));
    }
    let title = format!("{path} path, cost {:.1} %", job.catalogue.cost_percent(&job.design));
    // the verdict is extra: a plant the linear model cannot read (its names) is said, not fatal
    let linear = match linear_plant.map(|p| design_verdict(&p, &job.design, &job.catalogue)) {
        Some(Ok(v)) => Some(v),
        Some(Err(e)) => {
            notes.push(format!("note: no linear verdict: {e}"));
            None
        }
        None => None,
    };
    let files = write_trace(&job.out, &trace, &title, linear)?;
    Ok(Simulated { trace, files, notes, path, linear })
}
