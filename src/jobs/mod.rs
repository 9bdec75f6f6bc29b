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
    #[error("{path}: column '{column}' has no unit, and a plant file names every unit (the loop converts by them): write its header as `{column} [unit]`, or give --units {column}=UNIT")]
    NoUnit { path: PathBuf, column: String },
    #[error("{path}: --units {column}={given}, where the header says {column} [{header}]")]
    UnitClash { path: PathBuf, column: String, header: String, given: String },
    #[error("--units {column}=...: '{column}' is none of the input and output columns ({columns})")]
    UnitColumn { column: String, columns: String },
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
    /// A start value's name with `--map` applied where it names a plant variable by its
    /// system name (`zddot`, `plant.zddot`): the FMU's name for it.
    fn renamed(&self, name: &str) -> String {
        let var = name.strip_prefix(&format!("{PLANT_COMPONENT}.")).unwrap_or(name);
        match self.map.iter().find(|(system, _)| system == var) {
            Some((_, fmu)) if var == name => fmu.clone(),
            Some((_, fmu)) => format!("{PLANT_COMPONENT}.{fmu}"),
            None => name.to_string(),
        }
    }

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
            spec.set_start(&self.renamed(name), fmi_master::run::start_value(value), Some(PLANT_COMPONENT))?;
        }
        if let Some(cat) = &self.catalogue {
            crate::evaluate::fmu::apply_catalogue(&mut spec, cat);
        }
        Ok(spec)
    }
}

/// The linear model of `spec`'s plant under the system's names, when no start value changes
/// it: the matrices our LTI plant FMUs carry, else another tool's plant linearised through its
/// Model Exchange interface at the start of a run; None for a plant with neither, or with start
/// values (the model may not be the FMU's then).
/// `map` is the swap's renames (system name -> FMU name): `--map z=y1` makes the FMU's output
/// y1 the loop's z.
pub fn linear_plant(spec: &SystemSpec, map: &[(String, String)]) -> Result<Option<suspension_models::PlantSpec>, JobError> {
    let Some(c) = spec.components.iter().find(|c| c.name == PLANT_COMPONENT) else { return Ok(None) };
    if !c.start.is_empty() {
        return Ok(None);
    }
    Ok(crate::analysis::bode::lti_in_loop_terms(&spec.fmu_path(c), map)?)
}

/// A component's start values as text, as FMU-level settings take them (a TOML string
/// unquoted).
pub fn start_texts(c: &fmi_master::system::ComponentSpec) -> Vec<(String, String)> {
    let text = |v: &toml::Value| match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    };
    c.start.iter().map(|(k, v)| (k.clone(), text(v))).collect()
}
