//! A simulated experiment: given input signals played through any plant FMU, its outputs
//! recorded at every sample, as a rig's log would have them (`codesign excite --plant`).
//!
//! The master holds each input over a communication step and reads the outputs at the
//! communication points: sample k of an output is the plant's state after the inputs of
//! samples 0..k-1, which is what a zero-order-hold rig measures.

use super::frf::{check_causality, one_fmu};
use super::AnalysisError;
use fmi_master::observer::{Held, Recorder};
use fmi_master::{BuildError, Causality, Signal};
use std::path::PathBuf;

/// The plant FMU and how to drive it.
#[derive(Clone, Debug)]
pub struct Experiment {
    pub fmu: PathBuf,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
    /// sample time = communication step [s]
    pub ts: f64,
    /// start values of the plant FMU (name, value as text)
    pub starts: Vec<(String, String)>,
    pub interface: Option<fmi_master::system::Interface>,
    pub solver: Option<fmi_master::system::Solver>,
}

/// The outputs at every sample, and the units the FMU declares ("" where none).
#[derive(Clone, Debug)]
pub struct Recorded {
    pub outputs: Vec<Vec<f64>>,
    pub input_units: Vec<String>,
    pub output_units: Vec<String>,
}

/// Plays `signals` (one per input, all of one length) through the FMU.
pub fn record(e: &Experiment, signals: &[Vec<f64>]) -> Result<Recorded, AnalysisError> {
    let samples = signals.first().map_or(0, Vec::len);
    let mut sys = one_fmu(&e.fmu, samples, e.ts, &e.starts, e.interface, e.solver)?;
    check_causality(&sys, &e.fmu, &e.inputs, Causality::Input)?;
    check_causality(&sys, &e.fmu, &e.outputs, Causality::Output)?;
    let unit = |n: &String| sys.variable(n).map(|(_, v)| v.unit.clone().unwrap_or_default());
    let input_units = e.inputs.iter().map(unit).collect::<Result<_, _>>()?;
    let output_units = e.outputs.iter().map(unit).collect::<Result<_, _>>()?;
    let driven: Vec<_> = e.inputs.iter().map(|n| sys.input(n)).collect::<Result<_, _>>()?;
    let watched: Vec<(String, Signal)> = e.outputs.iter().map(|o| Ok((o.clone(), sys.signal(o)?))).collect::<Result<_, BuildError>>()?;
    let at = |t: f64| {
        let k = ((t / e.ts).round() as usize).min(samples.saturating_sub(1));
        signals.iter().map(|s| s[k]).collect::<Vec<f64>>()
    };
    let mut held = Held { inputs: &driven, values: &at };
    let mut rec = Recorder::new(watched);
    sys.simulate(&[], Some(&mut held), &mut rec, true)?;
    let mut outputs = vec![Vec::with_capacity(samples); e.outputs.len()];
    for row in rec.rows.iter().take(samples) {
        for (i, y) in outputs.iter_mut().enumerate() {
            y.push(row[i + 1]);
        }
    }
    for (o, y) in e.outputs.iter().zip(&outputs) {
        if y.len() < samples {
            let why = format!("the run ended after {} of {samples} samples", y.len());
            return Err(AnalysisError::Fmu { fmu: e.fmu.clone(), why });
        }
        if let Some(k) = y.iter().position(|v| !v.is_finite()) {
            let why = format!("output '{o}' is not finite at t = {} s (the plant diverged: lower --amplitude?)", k as f64 * e.ts);
            return Err(AnalysisError::Fmu { fmu: e.fmu.clone(), why });
        }
    }
    Ok(Recorded { outputs, input_units, output_units })
}
