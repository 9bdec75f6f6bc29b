//! `codesign identify`: a plant model from a periodic experiment's CSV, as a plant file the
//! FMUs and the native loop take, with its report and the paper's Figure 4.

use super::JobError;
use crate::analysis::experiment::{record, Experiment};
use fmi_master::system::SystemSpec;
use rand::SeedableRng;
use std::path::PathBuf;
use suspension_models::PlantSpec;
use sysid::data::Data;
use sysid::identify::{identify, identify_best, Identified, OrderScore, Settings};
use sysid::multisine;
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
    /// units of columns whose header gives none (column, unit)
    pub units: Vec<(String, String)>,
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
    let units = |names: &[String]| names.iter().map(|n| data.unit(n)).collect();
    let description = format!(
        "identified by codesign identify {} from {}: order {}, frequency-domain subspace + output-error fit, continuous by zero-order hold",
        env!("CARGO_PKG_VERSION"),
        data.path.display(),
        id.continuous.a.nrows()
    );
    spec_of(id, (&job.inputs, units(&job.inputs)), (&job.outputs, units(&job.outputs)), description)
}

/// The continuous model with its inputs and outputs (names, units), states x1..xn.
fn spec_of(id: &Identified, inputs: (&[String], Vec<String>), outputs: (&[String], Vec<String>), description: String) -> PlantSpec {
    let c = &id.continuous;
    PlantSpec {
        a: rows(&c.a),
        b: rows(&c.b),
        c: rows(&c.c),
        d: rows(&c.d),
        state_names: (1..=c.a.nrows()).map(|i| format!("x{i}")).collect(),
        state_units: vec![],
        state_desc: vec![],
        input_names: inputs.0.to_vec(),
        input_units: inputs.1,
        output_names: outputs.0.to_vec(),
        output_units: outputs.1,
        description,
    }
}

/// The experiment [`through_fmu`] plays: periods of [`PERIOD`] s, the first left out as the
/// transient and the last kept for validation.
const PERIODS: usize = 4;
const PERIOD: f64 = 10.0;
/// Each input's peak [Nm]: the loop's own scale (the catalogue's actuators give 1 to 6 Nm).
const AMPLITUDE_NM: f64 = 0.5;
/// The measurement noise [`through_fmu`] adds, in dB below each output's rms.
const NOISE_DB: f64 = 80.0;
/// The orders [`through_fmu`] chooses among: those `codesign identify` does by default.
const ORDERS: std::ops::RangeInclusive<usize> = 1..=sysid::identify::MAX_ORDER;

/// A linear model of the system's plant FMU identified from a multisine played through it,
/// in the loop's names and units: for a plant whose matrices and state derivatives are hidden
/// (Co-Simulation only), what needs a linear model (compare's baselines) gets the paper's
/// own route to one. The loop's four inputs (under `map`: system name -> FMU name) each on
/// lines of their own from 0.1 Hz to 200 Hz (or 0.4 / `ts`), every `ts` s; z and zddot
/// recorded; the order the least Akaike criterion of 1..=10. The model's description says
/// how it was made and how well it fits ([`crate::analysis::bode::derived_how`]). None
/// without a plant component, or when the model's units cannot be the loop's.
pub fn through_fmu(spec: &SystemSpec, map: &[(String, String)], ts: f64) -> Result<Option<PlantSpec>, JobError> {
    use crate::analysis::bode::{fmu_name, in_loop_terms, IDENTIFIED};
    use crate::analysis::frf::{ALL, CHANNELS};
    let Some(c) = spec.components.iter().find(|c| c.name == super::PLANT_COMPONENT) else { return Ok(None) };
    let fmu = spec.fmu_path(c);
    let inputs: Vec<String> = CHANNELS[..ALL].iter().map(|n| fmu_name(map, n)).collect();
    let outputs: Vec<String> = ["z", "zddot"].iter().map(|n| fmu_name(map, n)).collect();
    let md = fmi_master::import::peek_model_description(&fmu);
    let unit = |n: &str| md.as_ref().and_then(|m| m.variable(n)).and_then(|v| v.unit.clone()).unwrap_or_default();
    // the peak in the FMU's own input unit where it declares one the loop's Nm converts to
    let amplitude = AMPLITUDE_NM * fmi_units::gain("Nm", &unit(&inputs[0])).unwrap_or(1.0);
    let settings = multisine::Settings {
        inputs: inputs.len(),
        fmin: 0.1,
        fmax: (0.4 / ts).min(200.0),
        period: PERIOD,
        ts,
        amplitude,
        layout: multisine::Layout::Disjoint,
        seed: 1,
    };
    let ms = multisine::design(&settings)?;
    let signals: Vec<Vec<f64>> = (0..inputs.len()).map(|j| ms.repeat(j, PERIODS)).collect();
    let exp = Experiment {
        fmu: fmu.clone(),
        inputs: inputs.clone(),
        outputs: outputs.clone(),
        ts,
        starts: super::start_texts(c),
        interface: Some(c.interface),
        solver: Some(c.solver),
    };
    let mut rec = record(&exp, &signals)?;
    // a simulation has no noise, and a fit weighted by round-off would read its last bits
    // as information: noise of known size makes the criterion's "only noise left" mean
    // what it does on a rig, far below anything the loop's metrics see
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    for y in rec.outputs.iter_mut() {
        sysid::data::add_noise(y, NOISE_DB, &mut rng);
    }
    let (u, y): (Vec<&[f64]>, Vec<&[f64]>) = (signals.iter().map(Vec::as_slice).collect(), rec.outputs.iter().map(Vec::as_slice).collect());
    let orders: Vec<usize> = ORDERS.collect();
    let (id, _) = identify_best(&u, &y, &inputs, ts, &Settings::default(), &orders, &mut |_, _| {})
        .map_err(|source| JobError::IdentifyData { path: fmu.clone(), source })?;
    let fits: Vec<String> = outputs
        .iter()
        .zip(&id.frf_error)
        .zip(id.fit_validation.as_deref().unwrap_or(&[]))
        .map(|((o, e), fit)| format!("{o} {:.3} dB / {:.2} deg, validation fit {fit:.2} %", e.rms_db, e.rms_deg))
        .collect();
    let description = format!(
        "{IDENTIFIED} {} ({PERIODS} periods of {PERIOD} s every {ts} s, each input alone on its lines {}-{} Hz, peak {amplitude} {}); order {}, the least Akaike criterion of orders {}..={}; against the measured FRF, 1-100 Hz: {}",
        fmu.file_name().map_or_else(|| fmu.display().to_string(), |n| n.to_string_lossy().into_owned()),
        settings.fmin,
        settings.fmax,
        unit(&inputs[0]),
        id.continuous.a.nrows(),
        ORDERS.start(),
        ORDERS.end(),
        fits.join("; ")
    );
    let p = spec_of(&id, (&inputs, rec.input_units.clone()), (&outputs, rec.output_units.clone()), description);
    p.validate().map_err(|problem| suspension_models::plant::PlantError::Invalid {
        origin: format!("the model identified through {}", fmu.display()),
        problem,
    })?;
    Ok(in_loop_terms(p, map))
}

/// Every input and output column with its unit: the header's, or `--units`'; an empty one
/// refused naming the column and the fix.
fn with_units(data: &mut Data, job: &IdentifyJob) -> Result<(), JobError> {
    let columns: Vec<&String> = job.inputs.iter().chain(&job.outputs).collect();
    for (column, unit) in &job.units {
        if !columns.contains(&column) {
            let columns = columns.iter().map(|c| c.as_str()).collect::<Vec<_>>().join(", ");
            return Err(JobError::UnitColumn { column: column.clone(), columns });
        }
        let Some(j) = data.names.iter().position(|n| n == column) else { continue };
        let header = &data.units[j];
        if !header.is_empty() && header != unit {
            return Err(JobError::UnitClash {
                path: data.path.clone(),
                column: column.clone(),
                header: header.clone(),
                given: unit.clone(),
            });
        }
        data.units[j] = unit.clone();
    }
    match columns.iter().find(|c| data.names.contains(c) && data.unit(c).is_empty()) {
        Some(c) => Err(JobError::NoUnit { path: data.path.clone(), column: c.to_string() }),
        None => Ok(()),
    }
}

pub fn run(job: &IdentifyJob, progress: Progress) -> Result<IdentifyResult, JobError> {
    let _lock = fmi_master::files::FolderLock::acquire(&job.out)?;
    let mut data = Data::read(&job.data)?;
    with_units(&mut data, job)?;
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
    let of_data = |source| JobError::IdentifyData { path: job.data.clone(), source };
    let (id, scores) = if job.choose_from.is_empty() {
        (identify(&inputs, &outputs, &job.inputs, data.ts, &settings, progress).map_err(of_data)?, vec![])
    } else {
        identify_best(&inputs, &outputs, &job.inputs, data.ts, &settings, &job.choose_from, progress).map_err(of_data)?
    };
    let plant = plant_spec(&data, job, &id);
    plant.validate().map_err(|problem| suspension_models::plant::PlantError::Invalid { origin: "the identified plant".into(), problem })?;
    let files = crate::report::identify::write(
        &job.out,
        &data,
        &job.inputs,
        &job.outputs,
        &crate::report::identify::Found { id: &id, scores: &scores, max_iterations: job.settings.max_iterations },
        &plant,
    )?;
    Ok(IdentifyResult { data, id, plant, scores, files })
}
