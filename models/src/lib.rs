//! The three models behind the FMUs. Each builds its variable table (the one source of truth
//! for its FMI 2.0 / 3.0 model descriptions) and implements [`fmu_template::Model`].
//!
//! The default plant is a *surrogate* of the Haemers et al. (Machines 2021) rig, built from the
//! paper's published parameters and frequency-response points (`data/surrogate_plant.json`);
//! it is not the paper's identified model, whose matrices are not public.

pub mod controller;
pub mod linalg;
pub mod plant;
pub mod road;

/// The surrogate plant file, embedded so every command works with no arguments.
pub const SURROGATE_JSON: &str = include_str!("../data/surrogate_plant.json");
/// Phases of the default road (seed 0).
pub const ROAD_SEED0_CSV: &str = include_str!("../data/road_seed0_phases.csv");

pub use controller::{cost_percent, design_bounds, Controller, Design, ACTUATOR_LIMITS, DESIGN_KEYS};
pub use plant::{Plant, PlantSpec};
pub use road::{Road, RoadParams};

/// A TOML error as one line: `origin line L: message` (toml's own text spans several lines).
pub fn toml_error(origin: &str, text: &str, e: &toml::de::Error) -> String {
    let line = e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
    let msg = e.message().trim().replace('\n', " ");
    match line {
        Some(l) => format!("{origin} line {l}: {msg}"),
        None => format!("{origin}: {msg}"),
    }
}
