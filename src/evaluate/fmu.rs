//! The closed loop through FMUs: any system the generic master runs, with the design set on
//! its design component and the loop's signals read by an observer.
//!
//! A system file names the component that takes the design (`design`, default
//! "controller") and may name the signals by role under `[probes]`: `z`, `zddot`, `u` (the
//! four actuator commands fr, fl, rr, rl) and `d` (the four road disturbances); the defaults
//! are the default system's `plant.z`, `plant.zddot`, `controller.u_*` and `road.d_*`.

use super::{diverged, Accum, EvalError, Evaluate, LoopError, Metrics, Trace};
use fmi_master::observer::{Flow, Observer};
use fmi_master::system::{ProbeSpec, SystemSpec};
use fmi_master::{FmiError, Param, Point, Signal, System};
use std::path::Path;
use suspension_models::{Catalogue, Design, DESIGN_KEYS};

/// The default system (our three FMUs, the paper's settings), shipped as an example file.
pub const DEFAULT_SYSTEM: &str = include_str!("../../examples/default_system.toml");

/// The component a system sets the design on when it does not say.
pub const DESIGN_COMPONENT: &str = "controller";

const CORNERS: [&str; 4] = ["fr", "fl", "rr", "rl"];

/// The embedded default system over the FMUs in `fmu_dir` (FMI `version`).
pub fn default_spec(fmu_dir: &Path, version: u8) -> SystemSpec {
    let text = DEFAULT_SYSTEM.replace("fmi2/", &format!("fmi{version}/"));
    SystemSpec::parse(&text, "default system", fmu_dir).expect("the embedded system is valid")
}

/// The signals the loop reads.
#[derive(Clone, Copy, Debug)]
struct Probes {
    z: Signal,
    zddot: Signal,
    u: [Signal; 4],
    d: [Signal; 4],
}

pub struct FmuLoop {
    sys: System,
    probes: Probes,
    /// the 18 design parameters on the design component, in [`DESIGN_KEYS`] order
    design: Vec<Param>,
}

impl FmuLoop {
    /// Opens the system, resolves the design parameters and the probes.
    pub fn new(spec: &SystemSpec) -> Result<FmuLoop, LoopError> {
        let mut sys = System::from_spec(spec)?;
        let comp = spec.design.clone().unwrap_or_else(|| DESIGN_COMPONENT.into());
        if !spec.components.iter().any(|c| c.name == comp) {
            return Err(LoopError::NoDesignComponent(comp));
        }
        let probes = probes(&mut sys, spec)?;
        let design = DESIGN_KEYS.iter().map(|k| sys.parameter(&format!("{comp}.{k}"))).collect::<Result<_, _>>()?;
        Ok(FmuLoop { sys, probes, design })
    }

    /// The default system over the FMUs in `fmu_dir` (FMI `version`).
    pub fn default_system(fmu_dir: &Path, version: u8) -> Result<FmuLoop, LoopError> {
        FmuLoop::new(&default_spec(fmu_dir, version))
    }

    pub fn system(&self) -> &System {
        &self.sys
    }

    pub fn system_mut(&mut self) -> &mut System {
        &mut self.sys
    }

    /// One evaluation from t = 0; `record` keeps every series.
    pub fn run(&mut self, design: &Design, record: bool) -> Result<Trace, EvalError> {
        let params: Vec<(Param, f64)> = self.design.iter().copied().zip(design.to_vec()).collect();
        let mut watch = Watch { p: self.probes, acc: Accum::default(), tr: Trace { ts: self.sys.step(), ..Default::default() }, record };
        self.sys.simulate(&params, None, &mut watch, false)?;
        let mut tr = watch.tr;
        tr.metrics = watch.acc.metrics(self.sys.samples(), tr.unstable_at.is_some());
        Ok(tr)
    }
}

/// `design`'s 18 parameters as start values of the system's design component, with their
/// FMI types (an SSP export then binds them, so another tool runs that closed loop).
pub fn bind_design(spec: &mut SystemSpec, design: &Design) {
    let comp = spec.design.clone().unwrap_or_else(|| DESIGN_COMPONENT.into());
    let Some(c) = spec.components.iter_mut().find(|c| c.name == comp) else { return };
    for (k, v) in design.parameters() {
        c.start.insert(k.into(), v);
    }
}

/// A catalogue other than the paper's, as start values of the system's design component (the
/// controller FMU's catalogue parameters); the paper's leaves the system as it is.
pub fn apply_catalogue(spec: &mut SystemSpec, cat: &Catalogue) {
    if cat.is_paper() {
        return;
    }
    let comp = spec.design.clone().unwrap_or_else(|| DESIGN_COMPONENT.into());
    let Some(c) = spec.components.iter_mut().find(|c| c.name == comp) else { return };
    let mut set = |k: &str, v: toml::Value| {
        c.start.insert(k.into(), v);
    };
    set("n_classes", toml::Value::Integer(cat.classes() as i64));
    for k in 0..suspension_models::MAX_CLASSES {
        let a = cat.actuators.get(k);
        set(&format!("class_limit_{}", k + 1), toml::Value::Float(a.map_or(0.0, |a| a.limit_nm)));
        set(&format!("class_cost_{}", k + 1), toml::Value::Float(a.map_or(0.0, |a| a.cost)));
    }
    set("sensor_z_cost", toml::Value::Float(cat.sensor_z_cost));
    set("sensor_zdd_cost", toml::Value::Float(cat.sensor_zdd_cost));
    set("loop_cost", toml::Value::Float(cat.loop_cost));
    set("sample_period", toml::Value::Float(cat.sample_period));
    set("delay_samples", toml::Value::Integer(cat.delay_samples as i64));
}

impl Evaluate for FmuLoop {
    fn evaluate(&mut self, design: &Design) -> Result<Metrics, EvalError> {
        self.run(design, false).map(|t| t.metrics)
    }
}

/// The observer of one evaluation: the metrics' sums, the series when recording, and a stop
/// when the loop diverges.
struct Watch {
    p: Probes,
    acc: Accum,
    tr: Trace,
    record: bool,
}

impl Observer for Watch {
    #[inline]
    fn observe(&mut self, k: usize, _t: f64, at: &mut Point<'_>) -> Result<Flow, FmiError> {
        let p = &self.p;
        let a = at.read(p.zddot)?;
        let (mut u, mut d) = ([0.0; 4], [0.0; 4]);
        for i in 0..4 {
            u[i] = at.read(p.u[i])?;
            d[i] = at.read(p.d[i])?;
        }
        self.acc.add(a, &u, &d);
        if self.record {
            let z = at.read(p.z)?;
            self.tr.push(z, a, &u, &d, (u[0] - d[0], u[2] - d[2]));
        }
        if diverged(a) {
            self.tr.unstable_at = Some(k);
            return Ok(Flow::Stop);
        }
        Ok(Flow::Continue)
    }
}

/// The closed loop's signal roles.
const ROLES: [&str; 4] = ["z", "zddot", "u", "d"];

/// The default system's signal of each role.
fn default_probe(role: &str) -> Vec<String> {
    match role {
        "z" => vec!["plant.z".into()],
        "zddot" => vec!["plant.zddot".into()],
        "u" => CORNERS.map(|c| format!("controller.u_{c}")).to_vec(),
        _ => CORNERS.map(|c| format!("road.d_{c}")).to_vec(),
    }
}

/// Writes the default signal of every role the system's `[probes]` leaves out into it, so
/// that a plant swap's renaming (`--map zddot=acc`) reaches them as it reaches connections.
pub fn fill_default_probes(spec: &mut SystemSpec) {
    for role in ROLES {
        spec.probes.entry(role.to_string()).or_insert_with(|| match default_probe(role) {
            one if one.len() == 1 => ProbeSpec::One(one[0].clone()),
            many => ProbeSpec::Many(many),
        });
    }
}

/// The probes by role, from the system's `[probes]` or the defaults.
fn probes(sys: &mut System, spec: &SystemSpec) -> Result<Probes, LoopError> {
    if let Some(r) = spec.probes.keys().find(|r| !ROLES.contains(&r.as_str())) {
        return Err(LoopError::Probe { role: r.clone(), why: "not a role of the closed loop".into() });
    }
    let defaults = default_probe;
    let mut resolve = |role: &str, want: usize| -> Result<Vec<Signal>, LoopError> {
        let names: Vec<String> = match spec.probes.get(role) {
            Some(p @ ProbeSpec::One(_)) | Some(p @ ProbeSpec::Many(_)) => p.names().into_iter().map(String::from).collect(),
            None => defaults(role),
        };
        if names.len() != want {
            return Err(LoopError::Probe { role: role.into(), why: format!("{} signal(s) given, {want} needed", names.len()) });
        }
        names.iter().map(|n| sys.signal(n).map_err(LoopError::from)).collect()
    };
    let four = |v: Vec<Signal>| -> [Signal; 4] { [v[0], v[1], v[2], v[3]] };
    Ok(Probes { z: resolve("z", 1)?[0], zddot: resolve("zddot", 1)?[0], u: four(resolve("u", 4)?), d: four(resolve("d", 4)?) })
}
