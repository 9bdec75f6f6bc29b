//! One run of a system: reset (from the second run on; a fresh instance where Reset fails),
//! start values (structural parameters in configuration mode), the caller's parameters,
//! initialisation, then every communication point, and Terminate at the end.

use super::schedule::perform;
use super::{Component, Outcome, Param, Point, SimError, Start, System};
use crate::import::FmiError;
use crate::import::{Slave, VarType};
use crate::observer::{Flow, Manipulator, Observer};

/// Start values on a reset instance: structural parameters first, in configuration mode.
fn apply_starts(s: &mut dyn Slave, starts: &[Start]) -> Result<(), SimError> {
    let structural: Vec<&Start> = starts.iter().filter(|x| x.structural).collect();
    if !structural.is_empty() {
        s.enter_configuration_mode()?;
        for x in &structural {
            s.set_typed(x.ty, &[x.vr], &x.values)?;
        }
        s.exit_configuration_mode()?;
    }
    for x in starts.iter().filter(|x| !x.structural) {
        s.set_typed(x.ty, &[x.vr], &x.values)?;
    }
    Ok(())
}

impl System {
    /// A value that is not a number, named by its connection.
    #[cold]
    fn named(&self, e: SimError) -> SimError {
        match e {
            SimError::NotFinite { slot, value, t, refused, .. } => {
                let (from, to) = match self.slot.iter().position(|&s| s == slot) {
                    Some(i) => self.conn_names[i].clone(),
                    None => ("an output".into(), "an input".into()),
                };
                SimError::NotFinite { slot, from, to, value, t, refused }
            }
            other => other,
        }
    }

    /// Reset, start values, `params`, initialisation with initial values propagated along
    /// the step order.
    fn initialize(&mut self, params: &[(Param, f64)]) -> Result<(), SimError> {
        let (start, stop) = (self.grid.start, self.grid.stop);
        for c in &mut self.comps {
            if c.used {
                let fresh = |c: &Component, reset: Option<FmiError>| {
                    c.fmu.instantiate(&c.name, c.kind, false).map_err(|source| SimError::Reinstantiate {
                        component: c.name.clone(),
                        reset: reset.map_or_else(|| "it failed in an earlier run".into(), |e| e.to_string()),
                        source,
                    })
                };
                if !c.slave.can_reset() {
                    // FMI 1.0: freed after its run, and another one made
                    c.slave = fresh(c, None)?;
                } else if c.reset_fails {
                    // a healthy instance after its run: freed, and another one made
                    c.slave = fresh(c, None)?;
                } else if let Err(reset) = c.slave.reset() {
                    // After a failed Reset the instance's state is undefined, and some FMUs
                    // crash freeing it (pythonfmu's destructor reads the object the failed
                    // Reset dropped; a JModelica FMU its freed logger): that one instance is
                    // left allocated, and later runs free a healthy one and make another.
                    let new = fresh(c, Some(reset))?;
                    let broken = std::mem::replace(&mut c.slave, new);
                    std::mem::forget(broken);
                    c.reset_fails = true;
                }
            }
            c.used = true;
            c.terminated = false;
            c.short = false;
            apply_starts(c.slave.as_mut(), &c.starts)?;
        }
        for &(p, v) in params {
            let s = &mut self.comps[p.comp].slave;
            match p.ty {
                VarType::Int32 => s.set_int(&[p.vr], &[v as i32])?,
                VarType::Boolean => s.set_bool(&[p.vr], &[v != 0.0])?,
                _ => s.set_real(&[p.vr], &[v])?,
            }
        }
        for c in &mut self.comps {
            c.slave.enter_init(start, Some(stop), self.tolerance)?;
        }
        // Jacobi: the connections carry zeros into the first step, as in fmpy.ssp
        self.buf.fill(0.0);
        perform(&self.exchange, &mut self.comps, &mut self.buf, None, start, self.grid.h, true).map_err(|e| self.named(e))?;
        for c in &mut self.comps {
            c.slave.exit_init()?;
            if let Some(m) = c.me.as_mut() {
                m.start(c.slave.as_mut(), &c.name, start)?;
                c.terminated |= m.terminated;
            }
        }
        Ok(())
    }

    /// One run from the start time: reset, start values, `params`, initialisation, then at
    /// every communication point the manipulator, the exchange, the observer and the step.
    /// With `end_point` the observer also sees the stop time (no step after it).
    pub fn simulate<O: Observer>(
        &mut self,
        params: &[(Param, f64)],
        mut inputs: Option<&mut dyn Manipulator>,
        obs: &mut O,
        end_point: bool,
    ) -> Result<Outcome, SimError> {
        self.initialize(params)?;
        let n = self.grid.n;
        let last = if end_point { n } else { n - 1 };
        let w = self.replay.conns.len();
        let replaying = self.replay_ready() && self.replay.table.len() >= (last + 1) * w;
        let recording = !replaying && w > 0;
        if recording {
            self.replay.valid = None;
            self.replay.table.clear();
        }
        let skip = replaying.then_some(&self.replay.sources[..]);
        let mut out = Outcome { points: 0, stopped: false, terminated: false };
        for k in 0..=last {
            let t = self.grid.t(k);
            if let Some(m) = inputs.as_deref_mut() {
                m.manipulate(k, t, &mut Point { buf: &self.buf, comps: &mut self.comps })?;
            }
            if replaying {
                for (&c, &v) in self.replay.conns.iter().zip(&self.replay.table[k * w..(k + 1) * w]) {
                    self.buf[c] = v;
                }
            }
            if !out.terminated {
                // an event at t may end the simulation: t is still observed, nothing after it
                out.terminated =
                    perform(&self.exchange, &mut self.comps, &mut self.buf, skip, t, self.grid.h, false).map_err(|e| self.named(e))?;
            }
            if recording {
                self.replay.table.extend(self.replay.conns.iter().map(|&c| self.buf[c]));
            }
            out.points += 1;
            if obs.observe(k, t, &mut Point { buf: &self.buf, comps: &mut self.comps })? == Flow::Stop {
                out.stopped = true;
                break;
            }
            if out.terminated {
                break;
            }
            if k < n {
                // a component that asked to terminate ends the run after one last observation
                out.terminated =
                    perform(&self.step, &mut self.comps, &mut self.buf, skip, t, self.grid.dt(k), false).map_err(|e| self.named(e))?;
                if out.terminated && (!end_point || self.comps.iter().any(|c| c.short)) {
                    break;
                }
            }
        }
        if recording && !out.stopped && !out.terminated {
            self.replay.valid = Some(self.replay_key());
        }
        // the run is over: every component is told so (an FMU may finish its work or write
        // its files there), and an error it reports fails the run like any other call's
        for c in &mut self.comps {
            c.slave.terminate()?;
        }
        Ok(out)
    }
}
