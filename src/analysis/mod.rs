//! Frequency responses, classical baselines and the comparison with the co-design front:
//! [`frf`] (analytic and simulated through any plant FMU), [`bode`] (`codesign bode`),
//! [`tuning`] (phase-margin P/PI), [`lqr`] (Riccati, LQR, Kalman), [`linear`] (the closed loop
//! as one linear system and its eigenvalues), [`baseline`] (the paper's baselines) and
//! [`compare`] (them against a front).

pub mod baseline;
pub mod bode;
pub mod compare;
pub mod experiment;
pub mod frf;
pub mod linear;
pub mod lqr;
pub mod tuning;

use std::path::PathBuf;

/// Why an analysis could not be carried out; each names the file, setting or value.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    #[error(transparent)]
    Loop(#[from] crate::evaluate::LoopError),
    #[error(transparent)]
    Load(#[from] fmi_master::LoadError),
    #[error(transparent)]
    Run(#[from] fmi_master::run::RunError),
    #[error(transparent)]
    Build(#[from] fmi_master::BuildError),
    #[error(transparent)]
    Sim(#[from] fmi_master::SimError),
    #[error(transparent)]
    Plant(#[from] suspension_models::plant::PlantError),
    #[error(transparent)]
    Linear(#[from] fmi_master::linear::LinearError),
    #[error("{fmu}: {why}")]
    Fmu { fmu: PathBuf, why: String },
    #[error("{setting} = {value}: {why}")]
    Setting { setting: &'static str, value: f64, why: String },
    #[error("the phase never reaches {target} deg between {lo} and {hi} Hz; widen the frequency range")]
    NoCrossing { target: f64, lo: f64, hi: f64 },
    #[error("the Riccati equation did not converge (relative residual {0:.1e})")]
    Riccati(f64),
    #[error("{0} is singular")]
    Singular(&'static str),
    #[error("controller matrices have inconsistent shapes ({0})")]
    Shapes(String),
    #[error("{0}")]
    AlgebraicLoop(&'static str),
    #[error("front file {path}: {why}")]
    Front { path: PathBuf, why: String },
}
