//! `codesign bode`: the frequency response of a plant FMU, its files and tuned gains.

use super::JobError;
use crate::analysis::bode::{self, BodeOptions, BodeResult};
use crate::report::record::{FmuRecord, PlantRecord, Source};
use std::path::{Path, PathBuf};

/// The response and the files written to `out`.
/// `progress(run, runs)` after each simulation of the plant.
pub fn run(o: &BodeOptions, out: &Path, progress: &mut dyn FnMut(usize, usize)) -> Result<(BodeResult, Vec<PathBuf>), JobError> {
    // one run per output folder: a second would overwrite the first one's files
    let _lock = fmi_master::files::FolderLock::acquire(out)?;
    let r = bode::run(o, progress)?;
    let name = o.fmu.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let title = format!("frequency response of {name} (step {} s)", o.sim.ts);
    let mut files = crate::report::bode::write(out, &title, &r.simulated, r.analytic.as_ref())?;
    let how = |x: Option<String>| x.unwrap_or_else(|| "the FMU's default".into());
    let plant = FmuRecord::of_file(&o.fmu, &how(o.sim.interface.map(|i| format!("{i:?}"))), &how(o.sim.solver.map(|s| format!("{s:?}"))))?;
    let source =
        Source { command: "bode".into(), front: None, plant: PlantRecord::Fmu(plant), recorded_difference: None, same_plant: None };
    files.push(source.write(out)?);
    Ok((r, files))
}
