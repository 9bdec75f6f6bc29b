//! `codesign fmu build`: builds the model libraries and writes the FMU archives;
//! `codesign fmu descriptions`: the checked-in `modelDescription/` files.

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

/// The workspace this binary was built from (for `cargo build` of the FMU libraries).
pub fn workspace_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| workspace_dir().join("target"))
}

pub struct BuildOptions {
    pub out: PathBuf,
    pub plant: Option<PathBuf>,
    /// Use libraries already built in this folder instead of running cargo.
    pub lib_dir: Option<PathBuf>,
}

/// Builds the release libraries (unless `lib_dir` is given) and writes
/// `out/fmi2/<Name>.fmu` and `out/fmi3/<Name>.fmu`; returns the archives written.
pub fn build(opts: &BuildOptions) -> Result<Vec<PathBuf>, String> {
    let plant = match &opts.plant {
        Some(p) => PlantSpec::load(p)?,
        None => PlantSpec::surrogate(),
    };
    let lib_dir = match &opts.lib_dir {
        Some(d) => d.clone(),
        None => {
            cargo_build_release()?;
            target_dir().join("release")
        }
    };
    let mut written = vec![];
    for m in models(&plant) {
        let lib = lib_dir.join(format!("lib{}.so", m.crate_name));
        for v in [2u8, 3] {
            let out = opts.out.join(format!("fmi{v}")).join(format!("{}.fmu", m.info.name));
            package::write_fmu(&out, &m.info, v, &lib, &m.resources)?;
            written.push(out);
        }
    }
    Ok(written)
}

fn cargo_build_release() -> Result<(), String> {
    let ws = workspace_dir();
    if !ws.join("Cargo.toml").exists() {
        return Err(format!(
            "the source tree this binary was built from ({}) is gone, so the FMU libraries cannot be built: pass --lib-dir with the folder holding libfmu_plant.so, libfmu_controller.so and libfmu_road.so",
            ws.display()
        ));
    }
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let status = std::process::Command::new(cargo)
        // the whole workspace, so that features unify with the binary's own build
        .args(["build", "--release", "--quiet", "--workspace", "--manifest-path"])
        .arg(ws.join("Cargo.toml"))
        .status()
        .map_err(|e| format!("cannot run cargo to build the FMU libraries: {e}"))?;
    if !status.success() {
        return Err(format!("cargo build of the FMU libraries failed ({status})"));
    }
    Ok(())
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

pub fn write_descriptions(dir: &Path) -> Result<(), String> {
    for (rel, text) in descriptions() {
        let p = dir.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).map_err(|e| format!("{}: {e}", p.display()))?;
        std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))?;
    }
    Ok(())
}

/// Names every checked-in file that differs from what the code generates.
pub fn check_descriptions(dir: &Path) -> Result<(), String> {
    let mut bad = vec![];
    for (rel, text) in descriptions() {
        let p = dir.join(&rel);
        match std::fs::read_to_string(&p) {
            Ok(t) if t == text => {}
            Ok(t) => {
                let line = t.lines().zip(text.lines()).position(|(a, b)| a != b).map(|i| i + 1).unwrap_or(t.lines().count().min(text.lines().count()) + 1);
                bad.push(format!("{} differs from the generated description (first at line {line})", p.display()));
            }
            Err(e) => bad.push(format!("{}: {e}", p.display())),
        }
    }
    if bad.is_empty() {
        Ok(())
    } else {
        Err(format!("{}\nregenerate with: cargo run --release -- fmu descriptions", bad.join("\n")))
    }
}
