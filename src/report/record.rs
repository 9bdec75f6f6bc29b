//! What a result was made from: the plant (file and sha256; for an FMU its model name, FMI
//! version, interface and solver), the other components' FMUs, the system file, the
//! catalogue, start values and renames. The sweep writes it into run.json and pareto.json and
//! checks it on `--resume`; compare, validate and bode write theirs beside their results, and
//! the report compares them with the sweep's.

use super::ReportError;
use fmi_master::system::SystemSpec;
use serde::{Deserialize, Serialize};
use sha2::Digest;
use std::path::{Path, PathBuf};

/// A file and the sha256 of its bytes (hex).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FileRecord {
    pub file: PathBuf,
    pub sha256: String,
}

impl FileRecord {
    pub fn of(path: &Path) -> Result<FileRecord, ReportError> {
        let bytes = std::fs::read(path).map_err(|source| ReportError::Read { path: path.into(), source })?;
        let hex: String = sha2::Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect();
        Ok(FileRecord { file: std::path::absolute(path).unwrap_or(path.into()), sha256: hex })
    }
}

/// One FMU of a system.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FmuRecord {
    pub component: String,
    #[serde(flatten)]
    pub file: FileRecord,
    /// the model description's modelName and fmiVersion (empty when it cannot be read)
    pub model: String,
    pub fmi_version: String,
    pub interface: String,
    pub solver: String,
}

/// The plant: the embedded surrogate, a plant file for the native loop, or an FMU.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PlantRecord {
    Surrogate,
    /// a system file with no component named "plant": its FMUs are all in `components`
    InTheSystem,
    PlantFile(FileRecord),
    Fmu(FmuRecord),
}

impl PlantRecord {
    /// The plant in a few words, for titles.
    pub fn describe(&self) -> String {
        match self {
            PlantRecord::Surrogate => "the surrogate plant (not the paper's identified model)".into(),
            PlantRecord::InTheSystem => "the system file's plant".into(),
            PlantRecord::PlantFile(f) => format!("plant file {}", file_name(&f.file)),
            PlantRecord::Fmu(f) => format!("plant FMU {} ({}, FMI {})", file_name(&f.file.file), f.model, f.fmi_version),
        }
    }

    /// The plant in the fewest words, for a figure's title.
    pub fn short(&self) -> String {
        match self {
            PlantRecord::Surrogate => "surrogate plant".into(),
            PlantRecord::InTheSystem => "the system's plant".into(),
            PlantRecord::PlantFile(f) => file_name(&f.file),
            PlantRecord::Fmu(f) => file_name(&f.file.file),
        }
    }

    /// The sha256 of the plant's file; None for the embedded surrogate.
    pub fn sha256(&self) -> Option<&str> {
        match self {
            PlantRecord::Surrogate | PlantRecord::InTheSystem => None,
            PlantRecord::PlantFile(f) => Some(&f.sha256),
            PlantRecord::Fmu(f) => Some(&f.file.sha256),
        }
    }
}

fn file_name(p: &Path) -> String {
    p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| p.display().to_string())
}

fn fmu_record(spec: &SystemSpec, c: &fmi_master::system::ComponentSpec) -> Result<FmuRecord, ReportError> {
    let r = FmuRecord::of_file(&spec.fmu_path(c), &format!("{:?}", c.interface), &format!("{:?}", c.solver))?;
    Ok(FmuRecord { component: c.name.clone(), ..r })
}

impl FmuRecord {
    /// An FMU run alone (bode's plant) as component "plant".
    pub fn of_file(fmu: &Path, interface: &str, solver: &str) -> Result<FmuRecord, ReportError> {
        let md = fmi_master::import::peek_model_description(fmu);
        Ok(FmuRecord {
            component: PLANT_COMPONENT.into(),
            file: FileRecord::of(fmu)?,
            model: md.as_ref().map(|m| m.model_name.clone()).unwrap_or_default(),
            fmi_version: md.as_ref().map(|m| format!("{}.0", m.fmi_version)).unwrap_or_default(),
            interface: interface.into(),
            solver: solver.into(),
        })
    }
}

/// The plant component's record and the other components'.
fn split_plant(spec: &SystemSpec) -> Result<(PlantRecord, Vec<FmuRecord>), ReportError> {
    let mut fmus = spec.components.iter().map(|c| fmu_record(spec, c)).collect::<Result<Vec<_>, _>>()?;
    let plant = match fmus.iter().position(|f| f.component == PLANT_COMPONENT) {
        Some(i) => PlantRecord::Fmu(fmus.remove(i)),
        None => PlantRecord::InTheSystem,
    };
    Ok((plant, fmus))
}

impl PlantRecord {
    /// A plant file's record, else that of `spec`'s plant component.
    pub fn of(plant_file: Option<&Path>, spec: Option<&SystemSpec>) -> Result<PlantRecord, ReportError> {
        match (plant_file, spec) {
            (Some(f), _) => Ok(PlantRecord::PlantFile(FileRecord::of(f)?)),
            (None, Some(spec)) => Ok(split_plant(spec)?.0),
            (None, None) => Ok(PlantRecord::Surrogate),
        }
    }
}

/// What compare, validate or bode made its result from: `source.json` in its folder, which
/// the report checks against the sweep's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Source {
    pub command: String,
    /// the front it read (compare, validate)
    pub front: Option<FileRecord>,
    /// the plant it ran (validate: the other plant)
    pub plant: PlantRecord,
    /// compare: the largest relative difference between the front's recorded FVs and those on
    /// its plant (above 1e-6: the front was made on another plant)
    pub recorded_difference: Option<f64>,
    /// compare: whether the front was made on this plant, where that is not read off
    /// `recorded_difference` (a model identified through the front's own plant FMU differs
    /// from it by its fit); absent: by the difference
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub same_plant: Option<bool>,
}

impl Source {
    pub const FILE: &'static str = "source.json";

    pub fn write(&self, dir: &Path) -> Result<PathBuf, ReportError> {
        let f = dir.join(Source::FILE);
        let text = serde_json::to_string_pretty(self).expect("a record serialises");
        super::write(&f, &text)?;
        Ok(f)
    }
}

/// Everything a result was made from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    pub plant: PlantRecord,
    /// the other components' FMUs (the controller, the road), empty on the native path
    pub components: Vec<FmuRecord>,
    pub system: Option<FileRecord>,
    /// the catalogue's name, and its file (None: the paper's, embedded)
    pub catalogue: String,
    pub catalogue_file: Option<FileRecord>,
    /// start values as given (name, value)
    pub starts: Vec<(String, String)>,
    /// plant renames (system name, FMU name)
    pub map: Vec<(String, String)>,
}

/// The component a plant swap replaces (`jobs::PLANT_COMPONENT`).
const PLANT_COMPONENT: &str = "plant";

/// The files a command names besides its system.
#[derive(Clone, Debug, Default)]
pub struct Named<'a> {
    pub plant_file: Option<&'a Path>,
    pub system_file: Option<&'a Path>,
    pub catalogue_file: Option<&'a Path>,
    pub starts: &'a [(String, String)],
    pub map: &'a [(String, String)],
}

impl Inputs {
    /// The record of a run on the native loop (`spec` None) or on the FMUs of `spec`, with
    /// the catalogue of our controller (None: the system's controller is another), and the
    /// files `named`.
    pub fn of(spec: Option<&SystemSpec>, catalogue: Option<&suspension_models::Catalogue>, named: &Named) -> Result<Inputs, ReportError> {
        let (plant, components) = match (spec, named.plant_file) {
            (Some(spec), _) => split_plant(spec)?,
            (None, Some(f)) => (PlantRecord::PlantFile(FileRecord::of(f)?), vec![]),
            (None, None) => (PlantRecord::Surrogate, vec![]),
        };
        Ok(Inputs {
            plant,
            components,
            system: named.system_file.map(FileRecord::of).transpose()?,
            catalogue: catalogue.map(|c| c.name.clone()).unwrap_or_else(|| "the system's controller's".into()),
            catalogue_file: named.catalogue_file.map(FileRecord::of).transpose()?,
            starts: named.starts.to_vec(),
            map: named.map.to_vec(),
        })
    }

    /// The plant and catalogue in the fewest words, for a figure's title.
    pub fn short(&self) -> String {
        let plant = self.plant.short();
        let cat = match &self.catalogue_file {
            Some(f) => file_name(&f.file),
            None => "paper's catalogue".into(),
        };
        format!("{plant}, {cat}")
    }

    /// A sweep's record as its settings carry it (None: a job built without one).
    pub fn of_settings(s: &crate::optimise::sweep::SweepSettings) -> Option<Inputs> {
        serde_json::from_value(s.inputs.clone()).ok()
    }

    /// The plant and catalogue in a few words, for titles.
    pub fn describe(&self) -> String {
        let cat = match &self.catalogue_file {
            Some(f) => format!("catalogue {}", file_name(&f.file)),
            None => "the paper's catalogue".into(),
        };
        format!("{}, {cat}", self.plant.describe())
    }
}
