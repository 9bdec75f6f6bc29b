//! Identification of a linear state-space model from a periodic experiment, the first step
//! of the Haemers et al. method (a multisine on the actuators, a prediction-error fit).
//!
//! The chain, one module per step:
//! - [`multisine`]: random-phase multisines, per input on its own lines or on shared ones;
//! - [`data`]: a measured (or simulated) experiment read from CSV, checked;
//! - [`periodic`]: the period found, the spectra averaged over periods with their noise
//!   variance, the non-parametric FRF on lines that one input excites alone;
//! - [`subspace`]: the frequency-domain subspace estimate (McKelvey, Akcay and Ljung, 1996)
//!   with its singular values; on periodic data it needs no past/future windows, which is
//!   what makes the time-domain N4SID ill-conditioned at 1 kHz with 2 Hz modes;
//! - [`fit`]: the prediction-error refinement by Levenberg-Marquardt, weighted by the noise
//!   variance of each line (output error: the maximum-likelihood estimate for periodic data
//!   with measurement noise);
//! - [`pem`]: optionally, the time-domain prediction-error method on the innovations form
//!   (a Kalman gain for coloured noise), started from that fit;
//! - [`d2c`]: the continuous-time model consistent with the zero-order hold of the samples;
//! - [`balance`]: that model in its balanced basis.
//!
//! Knows nothing of suspensions or FMI: numbers in, a model out.

pub mod balance;
pub mod d2c;
pub mod data;
pub mod fit;
pub mod identify;
pub mod lm;
pub mod model;
pub mod multisine;
pub mod pem;
pub mod periodic;
pub mod subspace;

pub use model::{Continuous, Discrete};

pub type C64 = nalgebra::Complex<f64>;

/// What the identification refused, naming the setting or the data behind it.
#[derive(Debug, thiserror::Error)]
pub enum IdError {
    #[error("{setting} = {value}: {why}")]
    Setting { setting: &'static str, value: String, why: String },
    #[error("the data are too short for order {order}: {why}")]
    TooShort { order: usize, why: String },
    #[error("the inputs {inputs} do not excite independent directions ({why}): only a combination of them can be identified; excite them on separate lines or with independent phases (codesign excite --layout disjoint or random)")]
    Collinear { inputs: String, why: String },
    #[error("{step}: {why}")]
    Numerical { step: &'static str, why: String },
}
