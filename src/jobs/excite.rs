//! `codesign excite`: a multisine experiment to play on a rig, or recorded through a plant
//! FMU with measurement noise, as one CSV (`time, inputs..., outputs...`).

use super::JobError;
use crate::analysis::experiment::{record, Experiment};
use rand::SeedableRng;
use std::path::PathBuf;
use sysid::multisine::{design, Multisine, Settings};

pub struct ExciteJob {
    pub multisine: Settings,
    /// the inputs' column names (the plant FMU's input variables when it records)
    pub inputs: Vec<String>,
    /// their unit in the header when no plant FMU declares theirs
    pub input_unit: String,
    pub periods: usize,
    /// the plant to record through, and the measurement noise [dB below each output's rms]
    pub plant: Option<(Experiment, Option<f64>)>,
    pub out: PathBuf,
}

pub struct Excited {
    pub multisine: Multisine,
    pub samples: usize,
    /// per output: its rms about the mean and the noise's standard deviation added (0: none)
    pub outputs: Vec<(String, f64, f64)>,
    pub file: PathBuf,
}

pub fn run(job: &ExciteJob) -> Result<Excited, JobError> {
    let ms = design(&job.multisine)?;
    let signals: Vec<Vec<f64>> = (0..job.inputs.len()).map(|j| ms.repeat(j, job.periods)).collect();
    let samples = ms.period * job.periods;
    let mut names: Vec<(String, String)> = job.inputs.iter().map(|n| (n.clone(), job.input_unit.clone())).collect();
    let mut columns = signals.clone();
    let mut outputs = vec![];
    if let Some((exp, snr)) = &job.plant {
        let mut rec = record(exp, &signals)?;
        // the FMU's declared units where it declares them
        for (n, u) in names.iter_mut().zip(&rec.input_units).filter(|(_, u)| !u.is_empty()) {
            n.1 = u.clone();
        }
        // the noise's own stream of the seed: the inputs stay those of the same seed without it
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(job.multisine.seed);
        rng.set_stream(1);
        for ((name, unit), y) in exp.outputs.iter().zip(&rec.output_units).zip(rec.outputs.iter_mut()) {
            let rms = sysid::data::rms_about_mean(y);
            let sd = snr.map_or(0.0, |db| sysid::data::add_noise(y, db, &mut rng));
            outputs.push((name.clone(), rms, sd));
            names.push((name.clone(), unit.clone()));
        }
        columns.extend(rec.outputs);
    }
    let refs: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
    crate::report::write(&job.out, &sysid::data::to_csv(job.multisine.ts, 0.0, &names, &refs)).map_err(crate::report::ReportError::from)?;
    Ok(Excited { multisine: ms, samples, outputs, file: job.out.clone() })
}
