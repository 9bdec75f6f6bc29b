//! Packaging: the binary builds the FMU libraries with cargo (from the source tree it was
//! built from) and has the library package them. Kept out of the library, which knows
//! nothing of cargo or of this workspace.

use anyhow::{bail, Context};
use codesign::export;
use std::path::{Path, PathBuf};

/// The workspace this binary was built from.
pub fn workspace_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| workspace_dir().join("target"))
}

/// `CODESIGN_FMU_DIR`, else the workspace's target/fmu.
pub fn default_fmu_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("CODESIGN_FMU_DIR") {
        return PathBuf::from(d);
    }
    workspace_dir().join("target").join("fmu")
}

/// The given folder, or the default FMUs (built on first use).
pub fn fmu_dir_or_default(dir: Option<PathBuf>) -> anyhow::Result<PathBuf> {
    match dir {
        Some(d) => Ok(d),
        None => ensure_default_fmus(),
    }
}

/// The default FMUs, built on first use.
pub fn ensure_default_fmus() -> anyhow::Result<PathBuf> {
    let dir = default_fmu_dir();
    if !dir.join("fmi3").join("RoadDisturbance.fmu").exists() {
        eprintln!("building the default FMUs into {} ...", dir.display());
        build(&dir, None, None, suspension_models::plant::DEFAULT_MAX_STATES)?;
    }
    Ok(dir)
}

/// Builds the release libraries (unless `lib_dir` is given) and writes every FMU into `out`.
pub fn build(out: &Path, plant: Option<&Path>, lib_dir: Option<&Path>, max_states: usize) -> anyhow::Result<Vec<PathBuf>> {
    let plant = match plant {
        Some(p) => {
            let spec = suspension_models::PlantSpec::load(p)?;
            spec.check_size(max_states).with_context(|| format!("plant file {}", p.display()))?;
            spec
        }
        None => suspension_models::PlantSpec::surrogate(),
    };
    let libs = match lib_dir {
        Some(d) => d.to_path_buf(),
        None => {
            cargo_build_release()?;
            target_dir().join("release")
        }
    };
    export::package(out, &plant, &libs).with_context(|| format!("packaging the FMUs into {}", out.display()))
}

fn cargo_build_release() -> anyhow::Result<()> {
    let ws = workspace_dir();
    if !ws.join("Cargo.toml").exists() {
        bail!(
            "the source tree this binary was built from ({}) is gone, so the FMU libraries cannot be built: pass --lib-dir with the folder holding {}, {} and {}",
            ws.display(),
            export::library_file("fmu_plant"),
            export::library_file("fmu_controller"),
            export::library_file("fmu_road")
        );
    }
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = std::process::Command::new(cargo);
    // the whole workspace with this binary's features: features unify, and the build replaces
    // this very binary, which must keep what it was built with (MPI)
    cmd.args(["build", "--release", "--quiet", "--workspace", "--manifest-path"]).arg(ws.join("Cargo.toml"));
    if cfg!(feature = "mpi") {
        cmd.args(["--features", "suspension-codesign/mpi"]);
    }
    let status = cmd.status().context("cannot run cargo to build the FMU libraries")?;
    if !status.success() {
        bail!("cargo build of the FMU libraries failed ({status})");
    }
    Ok(())
}
