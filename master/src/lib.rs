//! A generic FMI 1.0 / 2.0 / 3.0 master, in the layers libcosim separates:
//!
//! - [`import`]: opening any FMU (archive, model description, binary) and calling it through
//!   one version-independent [`import::Slave`];
//! - [`system`] and [`ssp`]: systems of FMUs as TOML or SSP 1.0;
//! - [`algorithm`]: stepping a system (Gauss-Seidel or Jacobi, Model Exchange integration,
//!   replay of input-free components);
//! - [`observer`]: what a run records and what drives its inputs;
//! - [`run`]: one FMU or SSP from start to stop time, as a CSV table;
//! - [`linear`]: the linear model of a Model Exchange FMU at its initial point;
//! - [`files`]: outputs written whole or not at all, and output folders locked.
//!
//! Nothing here knows what the FMUs model.

pub mod algorithm;
pub mod files;
pub mod import;
pub mod linear;
pub mod observer;
pub mod run;
pub mod ssp;
pub mod system;

pub use algorithm::{BuildError, Input, Outcome, Param, Point, Signal, SimError, System};
pub use import::{Causality, FmiError, Fmu, Kind, LoadError, Slave, VarType, Variability};
pub use observer::{Flow, Manipulator, Observer, Recorder};
pub use system::SystemSpec;
