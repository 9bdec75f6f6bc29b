//! `codesign compare`: the co-design front against the paper's baselines on the plant the
//! sweep optimised (an LTI one: the baselines need its matrices) and its catalogue.

use super::JobError;
use crate::analysis::baseline::{self, Baseline};
use crate::analysis::compare::{read_front, summary};
use crate::analysis::tuning::Tuned;
use crate::optimise::{mark_front, Point, UNSTABLE_FV};
use crate::report::record::{FileRecord, PlantRecord, Source};
use std::path::{Path, PathBuf};
use suspension_models::{Catalogue, PlantSpec};

pub struct Compared {
    /// the front's points with their FV re-simulated on the compare's plant
    pub front: Vec<Point>,
    /// the same points evaluated as the baselines are (FV, spectral radius, both verdicts)
    pub front_rows: Vec<Baseline>,
    /// the largest relative difference between the FVs the front file records and those
    /// re-simulated here
    pub recorded_difference: f64,
    /// the front was made on another plant: its FVs differ by more than [`SAME_PLANT`] from
    /// this plant's or, for a model identified through a plant FMU, the front's run record
    /// names another plant file
    pub other_plant: bool,
    pub tuned: Vec<Tuned>,
    pub baselines: Vec<Baseline>,
    pub files: Vec<PathBuf>,
    pub summary: String,
}

/// Relative FV difference below which a front's recorded FVs are those of the compare's plant
/// (the FMU paths agree with the native loop to 1e-9).
pub const SAME_PLANT: f64 = 1e-6;

/// Baselines of an LTI `plant` with the catalogue's actuators, costs and delay against the
/// front in `front_file` (a pareto.json), whose designs are re-simulated on `plant` so that
/// the two never mix plants; files into `out`.
/// `record` is the plant's, for `source.json` beside the files.
pub fn run(front_file: &Path, out: &Path, plant: &PlantSpec, record: PlantRecord, cat: &Catalogue) -> Result<Compared, JobError> {
    // one run per output folder: a second would overwrite the first one's files
    let _lock = fmi_master::files::FolderLock::acquire(out)?;
    let recorded = read_front(front_file)?;
    let front_rows = baseline::front_points(&recorded, plant, cat)?;
    let recorded_difference = recorded.iter().zip(&front_rows).map(|(p, b)| ((b.fv - p.fv) / p.fv).abs()).fold(0.0, f64::max);
    let mut front: Vec<Point> = recorded
        .iter()
        .zip(&front_rows)
        .map(|(p, b)| Point { fv: if b.stable() && b.fv.is_finite() { b.fv } else { UNSTABLE_FV }, ..p.clone() })
        .collect();
    mark_front(&mut front);
    let (tuned, baselines) = baseline::all(plant, cat)?;
    let identified = plant.description.contains(crate::analysis::bode::IDENTIFIED);
    // a model identified through the plant FMU differs from it by its fit: whether the front
    // is that FMU's is read off the front's run record, not off the FVs
    let same_file = identified.then(|| front_plant_sha256(front_file).is_some_and(|sha| Some(sha.as_str()) == record.sha256()));
    let other_plant = same_file.map_or(recorded_difference > SAME_PLANT, |same| !same);
    let note = if other_plant {
        Some(format!(
            "The front in {} was made on another plant (its recorded FVs differ from this plant's by up to {:.2} %): every FV here is re-simulated on this plant.",
            front_file.display(),
            100.0 * recorded_difference
        ))
    } else if identified {
        Some(format!(
            "Every FV here is on a linear model identified from a multisine played through the front's own plant FMU ({}); the front's recorded FVs, simulated through the FMU itself, differ from the model's by up to {:.4} %.",
            plant.description,
            100.0 * recorded_difference
        ))
    } else {
        None
    };
    let about = crate::report::compare::About { plant: record.describe(), short: record.short(), catalogue: cat };
    let mut files = crate::report::compare::write(out, &about, &front, &front_rows, &baselines, note.as_deref())?;
    let front_record = FileRecord::of(front_file)?;
    let source = Source {
        command: "compare".into(),
        front: Some(front_record),
        plant: record,
        recorded_difference: Some(recorded_difference),
        same_plant: same_file,
    };
    files.push(source.write(out)?);
    let summary = summary(&front, &baselines);
    Ok(Compared { front, front_rows, recorded_difference, other_plant, tuned, baselines, files, summary })
}

/// The sha256 of the plant file a front's run record names (None for a bare front file).
fn front_plant_sha256(front_file: &Path) -> Option<String> {
    let text = std::fs::read_to_string(front_file).ok()?;
    let (_, run) = crate::report::front::parse_front(&text).ok()?;
    run?.pointer("/inputs/plant/sha256")?.as_str().map(String::from)
}
