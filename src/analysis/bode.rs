//! `codesign bode`: the frequency response of a plant FMU from each actuator input and from
//! all four together, to zddot and z; simulated for any plant, analytic as well when the FMU
//! is one of ours (it carries its matrices in `resources/plant.json`). CSV + SVG with the
//! published points of docs/method.md §2, and the phase-margin gains from the response.

use super::frf::{self, Response, SimSettings, CHANNELS};
use super::{tuning, AnalysisError};
use fmi_master::Fmu;
use std::path::{Path, PathBuf};
use suspension_models::PlantSpec;

/// The published points (docs/method.md §2): f [Hz], |zddot/u| [dB, mm/s^2 per Nm, all four
/// actuators], phase [deg].
pub const PUBLISHED: [(f64, f64, f64); 5] =
    [(4.91, 40.61, -60.0), (8.76, 35.16, -90.0), (15.8, 28.38, -120.0), (19.5, 25.96, -130.0), (38.28, 15.2, -150.0)];

pub struct BodeOptions {
    pub fmu: PathBuf,
    /// system name -> FMU name (u_fr, u_fl, u_rr, u_rl, z, zddot)
    pub map: Vec<(String, String)>,
    pub f_lo: f64,
    pub f_hi: f64,
    pub points: usize,
    pub sim: SimSettings,
}

pub struct BodeResult {
    pub simulated: Response,
    pub window_mismatch: f64,
    /// (sampled analytic, continuous analytic) on the simulated grid, for our LTI FMUs
    pub analytic: Option<(Response, Response)>,
    /// largest |dB| and |deg| difference simulated vs sampled analytic, over all channels
    pub difference: Option<(f64, f64)>,
    pub tuned: Vec<tuning::Tuned>,
}

/// The plant matrices our plant FMUs carry, if `f` is one.
pub fn lti_of(f: &Fmu) -> Result<Option<PlantSpec>, AnalysisError> {
    let p = f.resources().join(suspension_models::plant::RESOURCE);
    if !p.exists() {
        return Ok(None);
    }
    Ok(Some(PlantSpec::load(&p)?))
}

/// Another tool's plant: its linear model at the start of a run from its Model Exchange
/// interface (`fmi_master::linear`), from the loop's four inputs (named by `map`, system name
/// -> FMU name) to every scalar Float64 output. None for an FMU without Model Exchange (its
/// state derivatives are hidden) or without the loop's inputs (the swap says which).
pub fn linearised(f: &Fmu, map: &[(String, String)]) -> Result<Option<PlantSpec>, AnalysisError> {
    let inputs: Vec<String> = CHANNELS[..frf::ALL].iter().map(|n| fmu_name(map, n)).collect();
    if f.md.me_identifier.is_none() || inputs.iter().any(|n| f.md.variable(n).is_none()) {
        return Ok(None);
    }
    let real = |v: &&fmi_master::import::Variable| v.ty == fmi_master::VarType::Float64 && v.size == 1 && !v.negated;
    let outputs: Vec<&fmi_master::import::Variable> =
        f.md.variables.iter().filter(|v| v.causality == fmi_master::Causality::Output).filter(real).collect();
    let (ins, outs): (Vec<&str>, Vec<&str>) =
        (inputs.iter().map(String::as_str).collect(), outputs.iter().map(|v| v.name.as_str()).collect());
    let l = fmi_master::linear::linearise(f, &ins, &outs, 0.0)?;
    let unit = |n: &str| f.md.variable(n).and_then(|v| v.unit.clone()).unwrap_or_default();
    Ok(Some(PlantSpec {
        a: l.a,
        b: l.b,
        c: l.c,
        d: l.d,
        state_names: l.states.iter().map(|(n, _)| n.clone()).collect(),
        state_units: l.states.iter().map(|(_, u)| u.clone().unwrap_or_default()).collect(),
        state_desc: vec![],
        input_units: inputs.iter().map(|n| unit(n)).collect(),
        input_names: inputs,
        output_names: outs.iter().map(|n| n.to_string()).collect(),
        output_units: outs.iter().map(|n| unit(n)).collect(),
        description: match l.note {
            Some(note) => format!("{} {LINEARISED} {}; {note}", f.name(), l.method),
            None => format!("{} {LINEARISED} {}", f.name(), l.method),
        },
    }))
}

/// How [`linearised`] names its models.
const LINEARISED: &str = "linearised at t = 0 by";
/// How a model identified through an FMU (`jobs::identify::through_fmu`) is named.
pub const IDENTIFIED: &str = "identified from a multisine played through";

/// For a plant model made from an FMU without matrices ([`linearised`], or identified
/// through it): how it was made (its description), to say beside what is computed on it.
pub fn derived_how(p: &PlantSpec) -> Option<&str> {
    (p.description.contains(LINEARISED) || p.description.contains(IDENTIFIED)).then_some(p.description.as_str())
}

/// The plant's linear model under the system's names (`map`: system name -> FMU name;
/// `--map z=y1` makes the FMU's y1 the loop's z) and in the loop's units, what the master's
/// converted connections make of the plant: the matrices our plant FMUs carry, else another
/// tool's plant linearised ([`linearised`]).
pub fn lti_in_loop_terms(fmu: &Path, map: &[(String, String)]) -> Result<Option<PlantSpec>, AnalysisError> {
    // opened once for both (another tool's plant is read, then linearised)
    let f = Fmu::open(fmu)?;
    let found = match lti_of(&f)? {
        Some(p) => Some(p),
        None => linearised(&f, map)?,
    };
    Ok(found.and_then(|p| in_loop_terms(p, map)))
}

/// A model in the FMU's names and units (`p`) under the system's names and in the loop's
/// units; None when its units cannot be the loop's.
pub fn in_loop_terms(mut p: PlantSpec, map: &[(String, String)]) -> Option<PlantSpec> {
    for names in [&mut p.input_names, &mut p.output_names] {
        for n in names.iter_mut() {
            if let Some((system, _)) = map.iter().find(|(_, f)| f == n) {
                *n = system.clone();
            }
        }
    }
    p.in_loop_units().ok()
}

/// The FMU's name for the loop's signal `n` under `map` (system name -> FMU name).
pub fn fmu_name(map: &[(String, String)], n: &str) -> String {
    map.iter().find(|(a, _)| a == n).map_or_else(|| n.to_string(), |(_, b)| b.clone())
}

/// The largest relative difference between the two analysed periods for a response to count
/// as settled (a linear, stable plant gives about 1e-9).
pub const SETTLED: f64 = 1e-3;

/// `progress(run, runs)` after each of the simulations (see [`frf::simulate_with`]).
pub fn run(o: &BodeOptions, progress: &mut dyn FnMut(usize, usize)) -> Result<BodeResult, AnalysisError> {
    let name = |n: &str| fmu_name(&o.map, n);
    let inputs = [name("u_fr"), name("u_fl"), name("u_rr"), name("u_rl")];
    let outputs = vec![name("zddot"), name("z")];
    if !(o.f_lo > 0.0 && o.f_hi > o.f_lo) {
        let why = format!("the range {}..{} Hz needs 0 < --fmin < --fmax", o.f_lo, o.f_hi);
        return Err(AnalysisError::Setting { setting: "--fmin", value: o.f_lo, why });
    }
    let f = frf::grid(o.f_lo, o.f_hi, o.points, o.sim.df);
    let sim = frf::simulate_with(&o.fmu, &inputs, &outputs, &f, &o.sim, progress)?;
    let analytic = match lti_in_loop_terms(&o.fmu, &o.map)? {
        Some(spec) => {
            let outs = spec.outputs();
            let missing = |n: &str| AnalysisError::Fmu { fmu: o.fmu.clone(), why: format!("resources/plant.json has no output '{n}'") };
            let idx: Vec<usize> =
                ["zddot", "z"].iter().map(|n| outs.iter().position(|o| o == n).ok_or_else(|| missing(n))).collect::<Result<_, _>>()?;
            Some((frf::analytic(&spec, &idx, &f, Some(o.sim.ts)), frf::analytic(&spec, &idx, &f, None)))
        }
        None => None,
    };
    let difference = analytic.as_ref().map(|(s, _)| {
        let mut w = (0.0f64, 0.0f64);
        let (i0, i1) = (f.partition_point(|x| *x < 1.0), f.partition_point(|x| *x <= 100.0));
        for ch in 0..CHANNELS.len() {
            for oi in 0..outputs.len() {
                let d = frf::difference(&sim.response.g[ch][oi][i0..i1], &s.g[ch][oi][i0..i1]);
                w = (w.0.max(d.0), w.1.max(d.1));
            }
        }
        w
    });
    let tuned = super::baseline::tunings(&f, &sim.response.g[frf::ALL][0]).into_iter().filter_map(Result::ok).collect();
    Ok(BodeResult { simulated: sim.response, window_mismatch: sim.window_mismatch, analytic, difference, tuned })
}
