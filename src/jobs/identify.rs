//! `codesign identify`: a plant model from a periodic experiment's CSV, as a plant file the
//! FMUs and the native loop take, with its report and the paper's Figure 4.

use super::JobError;
use std::path::PathBuf;
use suspension_models::PlantSpec;
use sysid::data::Data;
use sysid::identify::{identify, identify_best, Identified, OrderScore, Settings};
use sysid::IdError;

pub struct IdentifyJob {
    pub data: PathBuf,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
    /// the sample time the data must have [s] (None: the time column's)
    pub ts: Option<f64>,
    /// the excitation's period [s] (None: found from the inputs)
    pub period: Option<f64>,
    /// `settings.order` is used when `choose_from` is empty; else the order is chosen among
    /// these ([`sysid::identify::identify_best`])
    pub settings: Settings,
    pub choose_from: Vec<usize>,
    pub out: PathBuf,
}

/// What the refinement reports after each step: (iteration, weighted cost).
pub type Progress<'a> = &'a mut dyn FnMut(usize, f64);

pub struct IdentifyResult {
    pub data: Data,
    pub id: Identified,
    pub plant: PlantSpec,
    /// every order tried when the order was chosen (empty when it was given)
    pub scores: Vec<OrderScore>,
    pub files: Vec<PathBuf>,
}

fn rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// The continuous model as a plant file: the data's names and units, states x1..xn.
pub fn plant_spec(data: &Data, job: &IdentifyJob, id: &Identified) -> PlantSpec {
    let c = &id.continuous;
    PlantSpec {
        a: rows(&c.a),
        b: rows(&c.b),
        c: rows(&c.c),
        d: rows(&c.d),
        state_names: (1..=c.a.nrows()).map(|i| format!("x{i}")).collect(),
        state_units: vec![],
        state_desc: vec![],
        input_names: job.inputs.clone(),
        input_units: job.inputs.iter().map(|n| data.unit(n)).collect(),
        output_names: job.outputs.clone(),
        output_units: job.outputs.iter().map(|n| data.unit(n)).collect(),
        description: format!(
            "identified by codesign identify {} from {}: order {}, frequency-domain subspace + output-error fit, continuous by zero-order hold",
            env!("CARGO_PKG_VERSION"),
            data.path.display(),
            c.a.nrows()
        ),
    }
}

pub fn run(job: &IdentifyJob, progress: Progress) -> Result<IdentifyResult, JobError> {
    let _lock = fmi_master::files::FolderLock::acquire(&job.out)?;
    let data = Data::read(&job.data)?;
    if let Some(ts) = job.ts.filter(|ts| (ts - data.ts).abs() > 1e-6 * ts) {
        let why = format!("the time column of {} has a sample time of {} s", job.data.display(), data.ts);
        return Err(IdError::Setting { setting: "--ts", value: ts.to_string(), why }.into());
    }
    let columns: Vec<&String> = job.inputs.iter().chain(&job.outputs).collect();
    if let Some((i, c)) = columns.iter().enumerate().find(|(i, c)| columns[..*i].contains(c)) {
        let flag = if i < job.inputs.len() { "--inputs" } else { "--outputs" };
        let why = format!("column '{c}' is named twice among the inputs and outputs");
        return Err(IdError::Setting { setting: flag, value: columns.iter().map(|c| c.as_str()).collect::<Vec<_>>().join(","), why }.into());
    }
    let inputs = data.select(&job.inputs)?;
    let outputs = data.select(&job.outputs)?;
    let mut settings = job.settings.clone();
    if let Some(p) = job.period {
        let samples = (p / data.ts).round();
        if samples < 2.0 || (samples * data.ts - p).abs() > 1e-6 * p {
            let why = format!("must be a whole number of samples of {} s", data.ts);
            return Err(IdError::Setting { setting: "--period", value: p.to_string(), why }.into());
        }
        settings.period = Some(samples as usize);
    }
    let (id, scores) = if job.choose_from.is_empty() {
        (identify(&inputs, &outputs, &job.inputs, data.ts, &settings, progress), vec![])
    } else {
        match identify_best(&inputs, &outputs, &job.inputs, data.ts, &settings, &job.choose_from, progress) {
            Ok((id, scores)) => (Ok(id), scores),
            Err(e) => (Err(e), vec![]),
        }
    };
    let id = id.map_err(|source| JobError::IdentifyData { path: job.data.clone(), source })?;
    let plant = plant_spec(&data, job, &id);
    plant.validate().map_err(|problem| suspension_models::plant::PlantError::Invalid { origin: "the identified plant".into(), problem })?;
    let files = crate::report::identify::write(&job.out, &data, &job.inputs, &job.outputs, &id, &scores, &plant)?;
    Ok(IdentifyResult { data, id, plant, scores, files })
}
