//! suspension-codesign: hardware and control co-design of an active car suspension over FMI.
//!
//! The library is in folders by job (see `ARCHITECTURE.md`):
//! - [`evaluate`]: one design's closed loop and its FV, on the native path and through the
//!   FMUs (with the generic master, crate `fmi_master`), and many at once in a pool;
//! - [`optimise`]: the mixed-integer GA, NSGA-II and the paper's cost-capped sweep;
//! - [`analysis`]: frequency responses, phase-margin tuning, LQR, the closed loop's linear
//!   model and the classical baselines;
//! - [`report`]: the CSV, JSON and SVG files;
//! - [`jobs`]: what each command does, composed from the above (the binary parses and prints);
//! - [`export`], [`crosscheck`], [`bench`]: our FMUs as archives, FMI Cross-Check files, speed.
//!
//! The default plant is a surrogate of the Haemers et al. (Machines 2021) rig built from its
//! published parameters and frequency-response points, not the paper's identified model.

pub mod analysis;
pub mod bench;
pub mod crosscheck;
pub mod evaluate;
pub mod export;
pub mod jobs;
pub mod optimise;
pub mod report;

pub use fmi_master as master;
pub use suspension_models as models;
