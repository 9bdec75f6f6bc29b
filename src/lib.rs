//! suspension-codesign: hardware and control co-design of an active car suspension over FMI.
//!
//! - [`fmu`]: load any FMU (FMI 2.0 / 3.0, CS / ME) on top of the `fmi` crate;
//! - [`cosim`]: the closed loop of plant, controller and road FMUs;
//! - [`native`]: the same loop in plain Rust (test oracle and speed baseline);
//! - [`export`]: building the project's own FMUs.
//!
//! The default plant is a surrogate of the Haemers et al. (Machines 2021) rig built from its
//! published parameters and frequency-response points, not the paper's identified model.

pub mod archive;
pub mod baseline;
pub mod bench;
pub mod bode;
pub mod compare;
pub mod cosim;
pub mod crosscheck;
pub mod export;
pub mod fmu;
pub mod frf;
pub mod ga;
pub mod linear;
pub mod lqr;
pub mod native;
pub mod nsga2;
pub mod pareto;
pub mod plot;
pub mod pool;
pub mod report;
pub mod run;
pub mod ssp;
pub mod system;
pub mod tuning;

pub use suspension_models as models;
