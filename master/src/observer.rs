//! What a simulation records, apart from how it steps (as libcosim separates its observers
//! from its algorithm). An [`Observer`] is called at every communication point once the
//! exchange is done, reads the signals it registered with the system, and may stop the run;
//! a [`Manipulator`] sets inputs before the exchange. [`Recorder`] keeps scalar Float64
//! signals in memory for analysis; [`Table`] writes columns of any type as CSV rows while the
//! run goes, the table `codesign run` writes.

use crate::algorithm::{Column, Input, Point, Signal};
use crate::import::FmiError;
use std::io::Write;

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

/// Columns of any type written as CSV (quoted header, time first) to a sink as the run goes,
/// so that a run that fails keeps every row before the failure.
pub struct Table<'a> {
    columns: Vec<Column>,
    sink: &'a mut dyn Write,
    line: String,
    /// rows written
    pub rows: usize,
    /// the time of the last row [s]
    pub last: Option<f64>,
    /// the first write that failed; the run was stopped there
    pub error: Option<std::io::Error>,
    /// the first value that was not a finite number (column, time); the run was stopped
    /// after writing its row
    pub not_finite: Option<(String, f64)>,
}

impl<'a> Table<'a> {
    /// Writes the header at once.
    pub fn new(columns: Vec<Column>, sink: &'a mut dyn Write) -> Table<'a> {
        let names = std::iter::once("time").chain(columns.iter().flat_map(|c| c.names.iter().map(String::as_str)));
        let header = names.map(|n| format!("\"{}\"", n.replace('"', "\"\""))).collect::<Vec<_>>().join(",");
        let mut t = Table { columns, sink, line: String::new(), rows: 0, last: None, error: None, not_finite: None };
        t.error = writeln!(t.sink, "{header}").err();
        t
    }

    /// Flushes the sink; the first error of the run, if any.
    pub fn finish(mut self) -> Result<usize, std::io::Error> {
        match self.error.take() {
            Some(e) => Err(e),
            None => self.sink.flush().map(|_| self.rows),
        }
    }
}

impl Observer for Table<'_> {
    fn observe(&mut self, _k: usize, t: f64, at: &mut Point<'_>) -> Result<Flow, FmiError> {
        if self.error.is_some() {
            return Ok(Flow::Stop);
        }
        self.line.clear();
        let events = at.event_rows();
        for (te, values) in &events {
            self.line.push_str(&format!("{te:?}"));
            for v in values {
                self.line.push(',');
                self.line.push_str(&v.csv());
            }
            self.line.push('\n');
        }
        self.line.push_str(&format!("{t:?}"));
        for c in &self.columns {
            for (name, v) in c.names.iter().zip(at.read_column(c)?) {
                if self.not_finite.is_none() && v.as_f64().is_some_and(|x| !x.is_finite()) {
                    self.not_finite = Some((name.clone(), t));
                }
                self.line.push(',');
                self.line.push_str(&v.csv());
            }
        }
        self.line.push('\n');
        match self.sink.write_all(self.line.as_bytes()) {
            Ok(()) => {
                self.rows += 1 + events.len();
                self.last = Some(t);
                Ok(if self.not_finite.is_some() { Flow::Stop } else { Flow::Continue })
            }
            Err(e) => {
                self.error = Some(e);
                Ok(Flow::Stop)
            }
        }
    }
}
