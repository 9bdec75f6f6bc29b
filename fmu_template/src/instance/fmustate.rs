//! FMU states: a snapshot of the instance's [`Core`], its restore, and the serialized format
//! (`SCFMUST1`, the instantiation token, mode, times, then every value as little-endian f64).

use super::state::Mode;
use super::{Instance, Status};
use crate::{Model, Values};

/// The part of an instance that an FMU state captures.
#[derive(Clone, Debug, PartialEq)]
pub struct Core {
    pub values: Values,
    pub time: f64,
    pub mode: Mode,
    pub next_event: Option<f64>,
    pub stop_time: Option<f64>,
}

impl<M: Model> Instance<M> {
    pub fn snapshot(&self) -> Core {
        self.core.clone()
    }

    pub fn restore(&mut self, core: &Core, fname: &str) -> Result<(), Status> {
        use Mode::*;
        self.check_mode(fname, &[Instantiated, Initialization, Event, ContinuousTime, Step, Terminated, Error])?;
        if core.values.0.len() != self.core.values.0.len() {
            return Err(self.fail(format!("{fname}: the FMU state belongs to a model of another size")));
        }
        self.core = core.clone();
        self.model.invalidate();
        self.needs_prepare = true;
        self.dirty = true;
        self.refresh()
    }

    pub fn serialize(&self, core: &Core) -> Vec<u8> {
        let mut b = Vec::with_capacity(64 + 8 * core.values.0.len());
        b.extend_from_slice(b"SCFMUST1");
        let token = self.model.info().token();
        b.extend_from_slice(&(token.len() as u64).to_le_bytes());
        b.extend_from_slice(token.as_bytes());
        b.push(mode_code(core.mode));
        for x in [core.time, core.next_event.unwrap_or(f64::NAN), core.stop_time.unwrap_or(f64::NAN)] {
            b.extend_from_slice(&x.to_le_bytes());
        }
        b.extend_from_slice(&(core.values.0.len() as u64).to_le_bytes());
        for x in &core.values.0 {
            b.extend_from_slice(&x.to_le_bytes());
        }
        b
    }

    pub fn deserialize(&self, b: &[u8], fname: &str) -> Result<Core, Status> {
        let bad = |why: &str| self.fail(format!("{fname}: {why}"));
        let mut r = Reader { b, p: 0 };
        if r.take(8) != Some(b"SCFMUST1".as_slice()) {
            return Err(bad("not an FMU state of this FMU (bad header)"));
        }
        let n = r.u64().ok_or_else(|| bad("truncated"))? as usize;
        let token = r.take(n).ok_or_else(|| bad("truncated"))?;
        if token != self.model.info().token().as_bytes() {
            return Err(bad("the state was saved by another model"));
        }
        let mode = r.take(1).and_then(|m| mode_from(m[0])).ok_or_else(|| bad("bad mode"))?;
        let f = |r: &mut Reader| r.u64().map(f64::from_bits);
        let time = f(&mut r).ok_or_else(|| bad("truncated"))?;
        let ne = f(&mut r).ok_or_else(|| bad("truncated"))?;
        let st = f(&mut r).ok_or_else(|| bad("truncated"))?;
        let n = r.u64().ok_or_else(|| bad("truncated"))? as usize;
        if n != self.core.values.0.len() || r.b.len() != r.p + 8 * n {
            return Err(bad("size does not match this model"));
        }
        let values = (0..n).map(|_| f(&mut r).unwrap()).collect();
        let opt = |x: f64| if x.is_nan() { None } else { Some(x) };
        Ok(Core { values: Values(values), time, mode, next_event: opt(ne), stop_time: opt(st) })
    }
}

struct Reader<'a> {
    b: &'a [u8],
    p: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let s = self.b.get(self.p..self.p.checked_add(n)?)?;
        self.p += n;
        Some(s)
    }
    fn u64(&mut self) -> Option<u64> {
        self.take(8).map(|s| u64::from_le_bytes(s.try_into().unwrap()))
    }
}

const MODES: [Mode; 9] = [
    Mode::Instantiated,
    Mode::Configuration,
    Mode::Initialization,
    Mode::Event,
    Mode::ContinuousTime,
    Mode::Step,
    Mode::Terminated,
    Mode::Error,
    Mode::Fatal,
];

fn mode_code(m: Mode) -> u8 {
    MODES.iter().position(|&x| x == m).unwrap() as u8
}

fn mode_from(c: u8) -> Option<Mode> {
    MODES.get(c as usize).copied()
}
