//! What a simulation records, apart from how it steps (as libcosim separates its observers
//! from its algorithm). An [`Observer`] is called at every communication point once the
//! exchange is done, reads the signals it registered with the system, and may stop the run;
//! a [`Manipulator`] sets inputs before the exchange. [`Recorder`] keeps every scalar Float64
//! output of every component, the table `codesign run` writes.

use crate::algorithm::{Input, Point, Signal};
use crate::import::FmiError;

/// Whether the run goes on after an observation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    Continue,
    Stop,
}

pub trait Observer {
    /// Communication point `k` at time `t`: every connection holds its value for `t`.
    fn observe(&mut self, k: usize, t: f64, at: &mut Point<'_>) -> Result<Flow, FmiError>;
}

pub trait Manipulator {
    /// Sets inputs for communication point `k` at time `t`, before the exchange.
    fn manipulate(&mut self, k: usize, t: f64, at: &mut Point<'_>) -> Result<(), FmiError>;
}

/// Inputs held at the value of the latest row at or before each communication point.
pub struct Held<'a> {
    pub inputs: &'a [Input],
    /// `values(t)`: one value per input
    pub values: &'a dyn Fn(f64) -> Vec<f64>,
}

impl Manipulator for Held<'_> {
    fn manipulate(&mut self, _k: usize, t: f64, at: &mut Point<'_>) -> Result<(), FmiError> {
        for (&i, v) in self.inputs.iter().zip((self.values)(t)) {
            at.set(i, v)?;
        }
        Ok(())
    }
}

/// Every signal it was given, at every communication point.
pub struct Recorder {
    pub names: Vec<String>,
    signals: Vec<Signal>,
    /// one row per point: time, then the signals in order
    pub rows: Vec<Vec<f64>>,
}

impl Recorder {
    pub fn new(signals: Vec<(String, Signal)>) -> Recorder {
        let (names, signals) = signals.into_iter().unzip();
        Recorder { names, signals, rows: vec![] }
    }

    /// The table with its header: "time", then the signal names.
    pub fn header(&self) -> Vec<String> {
        std::iter::once("time".to_string()).chain(self.names.iter().cloned()).collect()
    }
}

impl Observer for Recorder {
    fn observe(&mut self, _k: usize, t: f64, at: &mut Point<'_>) -> Result<Flow, FmiError> {
        let mut row = Vec::with_capacity(self.signals.len() + 1);
        row.push(t);
        for &s in &self.signals {
            row.push(at.read(s)?);
        }
        self.rows.push(row);
        Ok(Flow::Continue)
    }
}
