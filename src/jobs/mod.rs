//! What each command does, composed from `evaluate`, `optimise`, `analysis` and `report`:
//! the binary parses its flags into one of these jobs, runs it and prints what it returns.

pub mod bode;
pub mod compare;
pub mod excite;
pub mod identify;
pub mod pareto;
pub mod simulate;
pub mod validate;

use crate::evaluate::fmu::default_spec;
use fmi_master::system::{Interface, Order, Problem, Solver, SpecError, SystemSpec};
use std::path::PathBuf;
use suspension_models::Catalogue;

/// Anything a job can fail with; each wraps the error of the layer that failed.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    #[error(transparent)]
    Loop(#[from] crate::evaluate::LoopError),
    #[error(transparent)]
    Eval(#[from] crate::evaluate::EvalError),
    #[error(transparent)]
    Pool(#[from] crate::evaluate::pool::PoolError),
    #[error(transparent)]
    Ranks(#[from] crate::evaluate::ranks::RanksError),
    #[error(transparent)]
    Sweep(#[from] crate::optimise::sweep::SweepError),
    #[error(transparent)]
    Front(#[from] crate::optimise::fronts::FrontError),
    #[error(transparent)]
    Analysis(#[from] crate::analysis::AnalysisError),
    #[error(transparent)]
    Report(#[from] crate::report::ReportError),
    #[error(transparent)]
    Spec(#[from] SpecError),
    #[error("{0}")]
    Problem(#[from] Problem),
    #[error(transparent)]
    Plant(#[from] suspension_models::plant::PlantError),
    #[error(transparent)]
    Toml(#[from] suspension_models::TomlError),
    #[error("cannot read {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error(transparent)]
    Files(#[from] fmi_master::files::FileError),
    #[error("{0}")]
    Design(String),
    #[error("{key} is a setting of method {owner}, and this sweep's method is {method}: set method = \"{owner}\" (--method {owner}) or leave {key} out")]
    MethodSetting { key: &'static str, method: &'static str, owner: &'static str },
    #[error(transparent)]
    Catalogue(#[from] suspension_models::CatalogueError),
    #[error(transparent)]
    Data(#[from] sysid::data::DataError),
    #[error(transparent)]
    Identify(#[from] sysid::IdError),
    #[error("{path}: {source}")]
    IdentifyData { path: PathBuf, source: sysid::IdError },
}

/// The system a command runs on: a system file or the embedded default system over the FMUs
/// in `fmu_dir` (FMI `fmi`), with the plant optionally swapped for another FMU.
#[derive(Clone, Debug, Default)]
pub struct SystemOptions {
    pub system: Option<PathBuf>,
    pub fmu_dir: PathBuf,
    pub fmi: u8,
    /// another plant FMU in place of the system's component "plant"
    pub plant: Option<PathBuf>,
    /// plant variable names (system name -> FMU name)
    pub map: Vec<(String, String)>,
    pub interface: Option<Interface>,
    pub solver: Option<Solver>,
    pub order: Option<Order>,
    /// start values: "component.variable" or a plant variable's name, and its value as text
    pub starts: Vec<(String, String)>,
    /// the hardware catalogue; another than the paper's goes to the design component as
    /// start values
    pub catalogue: Option<Catalogue>,
}

/// The component a plant swap replaces.
pub const PLANT_COMPONENT: &str = "plant";

impl SystemOptions {
    pub fn spec(&self) -> Result<SystemSpec, JobError> {
        let mut spec = match &self.system {
            Some(f) => SystemSpec::load(f)?,
            None => default_spec(&self.fmu_dir, self.fmi),
        };
        if let Some(o) = self.order {
            spec.order = o;
        }
        if self.plant.is_some() || self.interface.is_some() || self.solver.is_some() || !self.map.is_empty() {
            let comp = spec
                .components
                .iter()
                .find(|c| c.name == PLANT_COMPONENT)
                .ok_or_else(|| Problem::NoSuchComponent(PLANT_COMPONENT.into()))?;
            let before = spec.fmu_path(comp);
            let fmu = self.plant.clone().unwrap_or_else(|| before.clone());
            crate::evaluate::fmu::fill_default_probes(&mut spec);
            spec.swap(PLANT_COMPONENT, fmu, self.interface, self.solver, &self.map)?;
            spec.check_names(PLANT_COMPONENT, Some(&before))?;
        }
        for (name, value) in &self.starts {
            spec.set_start(name, fmi_master::run::start_value(value), Some(PLANT_COMPONENT))?;
        }
        if let Some(cat) = &self.catalogue {
            crate::evaluate::fmu::apply_catalogue(&mut spec, cat);
        }
        Ok(spec)
    }
}

/// The linear model of `spec`'s plant under the system's names, when the plant is one of our
/// LTI plant FMUs (they carry their matrices) and no start value changes it; None otherwise
/// (another tool's plant, or start values on ours: the matrices may not be the FMU's).
/// `map` is the swap's renames (system name -> FMU name): `--map z=y1` makes the FMU's output
/// y1 the loop's z.
pub fn linear_plant(spec: &SystemSpec, map: &[(String, String)]) -> Result<Option<suspension_models::PlantSpec>, JobError> {
    let Some(c) = spec.components.iter().find(|c| c.name == PLANT_COMPONENT) else { return Ok(None) };
    if !c.start.is_empty() {
        return Ok(None);
    }
    let Some(mut p) = crate::analysis::bode::lti_of(&spec.fmu_path(c))? else { return Ok(None) };
    for names in [&mut p.input_names, &mut p.output_names] {
        for n in names.iter_mut() {
            if let Some((system, _)) = map.iter().find(|(_, fmu)| fmu == n) {
                *n = system.clone();
            }
        }
    }
    Ok(in_loop_units(p))
}

/// The units the loop's signals are in (the controller's): the plant's z and zddot outputs,
/// its inputs.
pub const LOOP_UNITS: [(&str, &str); 2] = [("z", "mm"), ("zddot", "mm/s^2")];
pub const EFFORT_UNIT: &str = "Nm";

/// `p` with its z and zddot rows and its input columns scaled into the loop's units (as the
/// master converts a plant in SI units at its connections); None when a unit does not read
/// as one commensurable with the loop's.
fn in_loop_units(mut p: suspension_models::PlantSpec) -> Option<suspension_models::PlantSpec> {
    use fmi_master::import::units::Unit;
    let gain = |from: &str, to: &str| -> Option<f64> {
        let (g, b) = Unit::parse(from)?.conversion(&Unit::parse(to)?)?;
        (b == 0.0).then_some(g)
    };
    for (name, unit) in LOOP_UNITS {
        let Some(i) = p.output_names.iter().position(|n| n == name) else { continue };
        let g = match p.output_units.get(i).filter(|u| !u.is_empty()) {
            Some(u) => gain(u, unit)?,
            None => 1.0,
        };
        if g != 1.0 {
            p.c[i].iter_mut().chain(p.d[i].iter_mut()).for_each(|x| *x *= g);
            p.output_units[i] = unit.into();
        }
    }
    for j in 0..p.m() {
        // an input in kN.m is 1000 Nm: a column per Nm is the column per input unit / 1000
        let g = match p.input_units.get(j).filter(|u| !u.is_empty()) {
            Some(u) => 1.0 / gain(u, EFFORT_UNIT)?,
            None => 1.0,
        };
        if g != 1.0 {
            p.b.iter_mut().chain(p.d.iter_mut()).for_each(|row| row[j] *= g);
            p.input_units[j] = EFFORT_UNIT.into();
        }
    }
    Some(p)
}
