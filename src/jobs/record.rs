//! What a result was made from: the plant (file and sha256; for an FMU its model name, FMI
//! version, interface and solver), the other components' FMUs, the system file, the
//! catalogue, start values and renames. The sweep writes it into run.json and pareto.json and
//! checks it on `--resume`; compare, validate and bode write theirs beside their results, and
//! the report compares them with the sweep's.

use super::pareto::EvalPath;
use super::{JobError, PLANT_COMPONENT};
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
    pub fn of(path: &Path) -> Result<FileRecord, JobError> {
        let bytes = std::fs::read(path).map_err(|source| JobError::Read { path: path.into(), source })?;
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
    /// The record of a run on `path` with the files `named`.
    pub fn of(path: &EvalPath, named: &Named) -> Result<Inputs, JobError> {
        let (plant, components, catalogue) = match path {
            EvalPath::Native { catalogue, .. } => {
                let plant = match named.plant_file {
                    Some(f) => PlantRecord::PlantFile(FileRecord::of(f)?),
                    None => PlantRecord::Surrogate,
                };
                (plant, vec![], catalogue.name.clone())
            }
            EvalPath::Fmu { spec, limits, .. } => {
                let mut fmus = vec![];
                for c in &spec.components {
                    let md = fmi_master::import::peek_model_description(&spec.fmu_path(c));
                    fmus.push(FmuRecord {
                        component: c.name.clone(),
                        file: FileRecord::of(&spec.fmu_path(c))?,
                        model: md.as_ref().map(|m| m.model_name.clone()).unwrap_or_default(),
                        fmi_version: md.as_ref().map(|m| format!("{}.0", m.fmi_version)).unwrap_or_default(),
                        interface: format!("{:?}", c.interface),
                        solver: format!("{:?}", c.solver),
                    });
                }
                let plant = match fmus.iter().position(|f| f.component == PLANT_COMPONENT) {
                    Some(i) => PlantRecord::Fmu(fmus.remove(i)),
                    None => PlantRecord::InTheSystem,
                };
                let catalogue = limits.as_ref().map(|c| c.name.clone()).unwrap_or_else(|| "the system's controller's".into());
                (plant, fmus, catalogue)
            }
        };
        Ok(Inputs {
            plant,
            components,
            system: named.system_file.map(FileRecord::of).transpose()?,
            catalogue,
            catalogue_file: named.catalogue_file.map(FileRecord::of).transpose()?,
            starts: named.starts.to_vec(),
            map: named.map.to_vec(),
        })
    }

    /// The default sweep's: the native loop on the surrogate, the paper's catalogue.
    pub fn native_default() -> Inputs {
        Inputs {
            plant: PlantRecord::Surrogate,
            components: vec![],
            system: None,
            catalogue: suspension_models::Catalogue::paper().name.clone(),
            catalogue_file: None,
            starts: vec![],
            map: vec![],
        }
    }

    /// The plant and catalogue in the fewest words, for a figure's title.
    pub fn short(&self) -> String {
        let plant = match &self.plant {
            PlantRecord::Surrogate => "surrogate plant".into(),
            PlantRecord::InTheSystem => "the system's plant".into(),
            PlantRecord::PlantFile(f) => file_name(&f.file),
            PlantRecord::Fmu(f) => file_name(&f.file.file),
        };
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
