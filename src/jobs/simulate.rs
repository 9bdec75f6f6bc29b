//! `codesign simulate`: one design's closed loop, its series and figure, its FV.

use super::{JobError, SystemOptions};
use crate::evaluate::fmu::FmuLoop;
use crate::evaluate::native::NativeLoop;
use crate::evaluate::Trace;
use crate::report::trace::write_trace;
use std::path::PathBuf;
use suspension_models::{Design, PlantSpec, RoadParams};

/// Where the loop runs.
pub enum Source {
    /// the reference equations in plain Rust, on the surrogate or a plant file
    Native { plant_file: Option<PathBuf> },
    /// through the FMUs of a system
    Fmu(SystemOptions),
}

pub struct SimulateJob {
    pub design: Design,
    pub source: Source,
    /// where simulation.csv and simulation.svg go
    pub out: PathBuf,
}

pub struct Simulated {
    pub trace: Trace,
    pub files: Vec<PathBuf>,
    /// what the master decided on the user's behalf
    pub notes: Vec<String>,
    /// "native" or "FMU"
    pub path: &'static str,
}

pub fn run(job: &SimulateJob) -> Result<Simulated, JobError> {
    // one run per output folder: a second would overwrite the first one's files
    let _lock = fmi_master::files::FolderLock::acquire(&job.out)?;
    let (trace, notes, path) = match &job.source {
        Source::Native { plant_file } => {
            let native = match plant_file {
                Some(f) => NativeLoop::new(&PlantSpec::load(f)?, &RoadParams::default(), 2)?,
                None => NativeLoop::default_system(),
            };
            (native.run(&job.design, true), vec![], "native")
        }
        Source::Fmu(opts) => {
            let mut l = FmuLoop::new(&opts.spec()?)?;
            let notes = l.system().notes.clone();
            (l.run(&job.design, true)?, notes, "FMU")
        }
    };
    let mut notes = notes;
    if let Some((key, value, hi)) = job.design.outside_search_space() {
        notes.push(format!("note: {key} = {value} is outside the co-design search space (0..{hi}); simulated as given"));
    }
    let title = format!("{path} path, cost {:.1} %", job.design.cost_percent());
    let files = write_trace(&job.out, &trace, &title)?;
    Ok(Simulated { trace, files, notes, path })
}
