//! Shared by the integration tests: where the built FMUs are.
#![allow(dead_code)]

use codesign::master::{Fmu, Kind, Slave};
use std::path::PathBuf;

/// `CODESIGN_FMU_DIR`, or `target/fmu` as written by `codesign fmu build`.
pub fn fmu_dir() -> PathBuf {
    let d = std::env::var_os("CODESIGN_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/fmu"));
    assert!(
        d.join("fmi3/RoadDisturbance.fmu").exists(),
        "no FMUs in {}: run `cargo run --release -- fmu build` first (the README's test command does)",
        d.display()
    );
    d
}

pub fn open(version: u8, model: &str) -> Fmu {
    let p = fmu_dir().join(format!("fmi{version}")).join(format!("{model}.fmu"));
    Fmu::open(&p).unwrap_or_else(|e| panic!("{e}"))
}

pub fn vr(f: &Fmu, name: &str) -> u32 {
    f.var(name).unwrap_or_else(|e| panic!("{e}")).vr
}

pub fn cs(f: &Fmu) -> Box<dyn Slave> {
    f.instantiate("test", Kind::CoSimulation, false).unwrap_or_else(|e| panic!("{e}"))
}

pub fn me(f: &Fmu) -> Box<dyn Slave> {
    f.instantiate("test", Kind::ModelExchange, false).unwrap_or_else(|e| panic!("{e}"))
}

pub const MODELS: [&str; 3] = ["SuspensionPlant", "SuspensionController", "RoadDisturbance"];
