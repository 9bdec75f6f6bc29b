//! The project's FMUs as archives (`codesign fmu build` packages the libraries cargo built)
//! and the checked-in `modelDescription/` files (`codesign fmu descriptions`).

use fmu_template::{package, xml, ModelInfo};
use std::path::{Path, PathBuf};
use suspension_models::{controller::Controller, plant::Plant, road::Road, PlantSpec};

/// One exported model: its variable table, the cdylib crate that carries it, its resources.
pub struct Exported {
    pub info: ModelInfo,
    pub crate_name: &'static str,
    pub resources: Vec<(String, Vec<u8>)>,
}

/// The three models, with the given plant.
pub fn models(plant: &PlantSpec) -> Vec<Exported> {
    vec![
        Exported {
            info: fmu_template::Model::info(&Plant::from_spec(plant)).clone(),
            crate_name: "fmu_plant",
            resources: vec![(suspension_models::plant::RESOURCE.into(), plant.to_json().into_bytes())],
        },
        Exported { info: fmu_template::Model::info(&Controller::build()).clone(), crate_name: "fmu_controller", resources: vec![] },
        Exported {
            info: fmu_template::Model::info(&Road::build(suspension_models::ROAD_SEED0_CSV.into())).clone(),
            crate_name: "fmu_road",
            resources: vec![(suspension_models::road::RESOURCE.into(), suspension_models::ROAD_SEED0_CSV.as_bytes().to_vec())],
        },
    ]
}

/// Why FMUs could not be written or descriptions checked; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error(transparent)]
    Plant(#[from] suspension_models::plant::PlantError),
    #[error(transparent)]
    Package(#[from] fmu_template::package::PackageError),
    #[error(transparent)]
    Write(#[from] fmi_master::run::WriteError),
    #[error("{}; regenerate with: cargo run --release -- fmu descriptions", .0.join("; "))]
    Differ(Vec<String>),
}

/// The cdylib file name cargo gives crate `name` on this target (`libfmu_plant.so`, ...).
pub fn library_file(crate_name: &str) -> String {
    format!("{}{crate_name}{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX)
}

/// Writes `out/fmi2/<Name>.fmu` and `out/fmi3/<Name>.fmu` for the three models with `plant`,
/// from the libraries already built in `lib_dir`; returns the archives written.
pub fn package(out: &Path, plant: &PlantSpec, lib_dir: &Path) -> Result<Vec<PathBuf>, ExportError> {
    let mut written = vec![];
    for m in models(plant) {
        let library = lib_dir.join(library_file(m.crate_name));
        for v in [2u8, 3] {
            let file = out.join(format!("fmi{v}")).join(format!("{}.fmu", m.info.name));
            let binary = fmi_master::import::platform::binary(v, &m.info.name);
            let contents = package::Contents { library: &library, binary: &binary, resources: &m.resources };
            package::write_fmu(&file, &m.info, v, &contents)?;
            written.push(file);
        }
    }
    Ok(written)
}

/// (relative path, content) of every checked-in model description.
pub fn descriptions() -> Vec<(PathBuf, String)> {
    let mut out = vec![];
    for m in models(&PlantSpec::surrogate()) {
        out.push((PathBuf::from("fmi2").join(format!("{}.xml", m.info.name)), xml::fmi2(&m.info)));
        out.push((PathBuf::from("fmi3").join(format!("{}.xml", m.info.name)), xml::fmi3(&m.info)));
    }
    out
}

pub fn write_descriptions(dir: &Path) -> Result<(), ExportError> {
    for (rel, text) in descriptions() {
        fmi_master::run::write(&dir.join(rel), &text)?;
    }
    Ok(())
}

/// Names every checked-in file that differs from what the code generates.
pub fn check_descriptions(dir: &Path) -> Result<(), ExportError> {
    let mut bad = vec![];
    for (rel, text) in descriptions() {
        let p = dir.join(&rel);
        match std::fs::read_to_string(&p) {
            Ok(t) if t == text => {}
            Ok(t) => {
                let line = t
                    .lines()
                    .zip(text.lines())
                    .position(|(a, b)| a != b)
                    .map(|i| i + 1)
                    .unwrap_or(t.lines().count().min(text.lines().count()) + 1);
                bad.push(format!("{} differs from the generated description (first at line {line})", p.display()));
            }
            Err(e) => bad.push(format!("{}: {e}", p.display())),
        }
    }
    if bad.is_empty() {
        Ok(())
    } else {
        Err(ExportError::Differ(bad))
    }
}
