//! `codesign compare`: the co-design front against the paper's baselines on the plant the
//! sweep optimised (an LTI one: the baselines need its matrices) and its catalogue.

use super::JobError;
use crate::analysis::baseline::{self, Baseline};
use crate::analysis::compare::{read_front, summary};
use crate::analysis::tuning::Tuned;
use crate::optimise::Point;
use std::path::{Path, PathBuf};
use suspension_models::{Catalogue, PlantSpec};

pub struct Compared {
    pub front: Vec<Point>,
    pub tuned: Vec<Tuned>,
    pub baselines: Vec<Baseline>,
    pub files: Vec<PathBuf>,
    pub summary: String,
}

/// Baselines of an LTI `plant` with the catalogue's actuators, costs and delay against the
/// front in `front_file` (a pareto.json); files into `out`.
pub fn run(front_file: &Path, out: &Path, plant: &PlantSpec, cat: &Catalogue) -> Result<Compared, JobError> {
    // one run per output folder: a second would overwrite the first one's files
    let _lock = fmi_master::files::FolderLock::acquire(out)?;
    let front = read_front(front_file)?;
    let (tuned, baselines) = baseline::all(plant, cat)?;
    let files = crate::report::compare::write(out, &front, &baselines)?;
    let summary = summary(&front, &baselines);
    Ok(Compared { front, tuned, baselines, files, summary })
}
