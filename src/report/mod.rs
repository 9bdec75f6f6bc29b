//! The files the commands write: CSV, JSON and SVG of a closed-loop run and a road
//! ([`trace`]), of a front ([`front`]), of a frequency response ([`bode`]) and of the
//! comparison with the baselines ([`compare`]); the plots themselves in [`plot`].

pub mod axis;
pub mod bode;
pub mod compare;
pub mod front;
pub mod html;
pub mod identify;
pub mod plot;
pub mod trace;

pub use fmi_master::run::{csv, write, WriteError};

/// A report that could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    Write(#[from] WriteError),
    #[error(transparent)]
    Road(#[from] suspension_models::road::RoadError),
    #[error("cannot read {path}: {source}")]
    Read { path: std::path::PathBuf, source: std::io::Error },
    #[error("{path}: {why}")]
    Parse { path: std::path::PathBuf, why: String },
}
