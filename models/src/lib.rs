//! The three models behind the FMUs. Each builds its variable table (the one source of truth
//! for its FMI 2.0 / 3.0 model descriptions) and implements [`fmu_template::Model`].
//!
//! The default plant is a *surrogate* of the Haemers et al. (Machines 2021) rig, built from the
//! paper's published parameters and frequency-response points (`data/surrogate_plant.json`);
//! it is not the paper's identified model, whose matrices are not public.

pub mod catalogue;
pub mod controller;
pub mod design;
pub mod linalg;
pub mod plant;
pub mod road;

/// The surrogate plant file, embedded so every command works with no arguments.
pub const SURROGATE_JSON: &str = include_str!("../data/surrogate_plant.json");
/// Phases of the default road (seed 0).
pub const ROAD_SEED0_CSV: &str = include_str!("../data/road_seed0_phases.csv");

pub use catalogue::{Catalogue, CatalogueError, MAX_CLASSES};
pub use controller::Controller;
pub use design::{Axle, Design, DesignError, Loop, AXLES, DESIGN_KEYS, LOOPS};
pub use plant::{Plant, PlantSpec};
pub use road::{Road, RoadParams};

/// A TOML file that did not parse, as one line: origin, line number and the line itself.
#[derive(Debug, thiserror::Error)]
#[error("{origin}{}: {message}", .line.as_ref().map(|(n, l)| format!(" line {n} ({l})")).unwrap_or_default())]
pub struct TomlError {
    pub origin: String,
    /// (1-based number, text) of the offending line
    pub line: Option<(usize, String)>,
    pub message: String,
}

impl TomlError {
    pub fn new(origin: &str, text: &str, e: &toml::de::Error) -> TomlError {
        let line = e.span().map(|s| {
            let at = s.start.min(text.len());
            let n = text[..at].matches('\n').count() + 1;
            (n, text.lines().nth(n - 1).unwrap_or("").trim().to_string())
        });
        TomlError { origin: origin.into(), line, message: e.message().trim().replace('\n', " ") }
    }
}
