//! Model Exchange components, integrated by the master with their inputs held over a
//! communication step: RK4 with fixed substeps or adaptive Dopri5 (`ode_solvers`), stopping
//! at time events and at step events (`completedIntegratorStep`).

use super::{SimError, TIME_EPS};
use crate::import::{EventUpdate, FmiError, Slave};
use crate::system::{ComponentSpec, Solver};
use std::cell::RefCell;

pub struct Me {
    pub x: Vec<f64>,
    pub next_event: Option<f64>,
    solver: Solver,
    substeps: usize,
    tolerance: f64,
}

impl Me {
    pub fn new(n_states: usize, c: &ComponentSpec) -> Me {
        Me { x: vec![0.0; n_states], next_event: None, solver: c.solver, substeps: c.substeps, tolerance: c.tolerance }
    }
}

/// Event iteration in event mode; returns the next time event.
pub fn event_iteration(s: &mut dyn Slave) -> Result<Option<f64>, FmiError> {
    let mut ev = EventUpdate { needs_update: true, ..Default::default() };
    let mut guard = 0;
    while ev.needs_update {
        ev = s.update_discrete_states()?;
        guard += 1;
        if guard > 1000 {
            break;
        }
    }
    Ok(ev.next_event)
}

pub fn handle_event(s: &mut dyn Slave, x: &mut [f64]) -> Result<Option<f64>, FmiError> {
    s.enter_event_mode()?;
    let next = event_iteration(s)?;
    s.enter_continuous_time_mode()?;
    s.get_states(x)?;
    Ok(next)
}

fn derivatives(s: &mut dyn Slave, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), FmiError> {
    s.set_time(t)?;
    s.set_states(x)?;
    s.get_derivatives(dx)
}

/// Advances an ME component from t0 to t1 with its inputs held, stopping at time events
/// inside the interval (an event at t1 waits for the next communication point's inputs).
pub fn integrate(s: &mut dyn Slave, name: &str, me: &mut Me, t0: f64, t1: f64) -> Result<(), SimError> {
    let mut t = t0;
    while t < t1 - TIME_EPS {
        let te = me.next_event.filter(|&te| te > t + TIME_EPS && te < t1 - TIME_EPS);
        let tend = te.unwrap_or(t1);
        match me.solver {
            Solver::Rk4 => {
                let n = ((me.substeps as f64) * (tend - t) / (t1 - t0)).ceil().max(1.0) as usize;
                rk4(s, &mut me.x, t, tend, n)?
            }
            Solver::Dopri5 => dopri5(s, name, &mut me.x, t, tend, me.tolerance)?,
        }
        t = tend;
        s.set_time(t)?;
        s.set_states(&me.x)?;
        let (step_event, _) = s.completed_integrator_step()?;
        if te.is_some() || step_event {
            me.next_event = handle_event(s, &mut me.x)?;
        }
    }
    Ok(())
}

fn rk4(s: &mut dyn Slave, x: &mut [f64], t0: f64, t1: f64, n: usize) -> Result<(), FmiError> {
    let nx = x.len();
    let h = (t1 - t0) / n as f64;
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (vec![0.0; nx], vec![0.0; nx], vec![0.0; nx], vec![0.0; nx], vec![0.0; nx]);
    let along = |tmp: &mut [f64], x: &[f64], k: &[f64], f: f64| {
        for ((t, x), k) in tmp.iter_mut().zip(x).zip(k) {
            *t = x + f * k;
        }
    };
    for i in 0..n {
        let t = t0 + i as f64 * h;
        derivatives(s, t, x, &mut k1)?;
        along(&mut tmp, x, &k1, 0.5 * h);
        derivatives(s, t + 0.5 * h, &tmp, &mut k2)?;
        along(&mut tmp, x, &k2, 0.5 * h);
        derivatives(s, t + 0.5 * h, &tmp, &mut k3)?;
        along(&mut tmp, x, &k3, h);
        derivatives(s, t + h, &tmp, &mut k4)?;
        for (j, xj) in x.iter_mut().enumerate() {
            *xj += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
    }
    Ok(())
}

struct OdeFmu<'a> {
    s: RefCell<&'a mut dyn Slave>,
    /// the first FMU error; the solver itself cannot carry one
    err: &'a RefCell<Option<FmiError>>,
}

impl ode_solvers::System<f64, ode_solvers::DVector<f64>> for OdeFmu<'_> {
    fn system(&self, t: f64, y: &ode_solvers::DVector<f64>, dy: &mut ode_solvers::DVector<f64>) {
        if self.err.borrow().is_some() {
            dy.fill(0.0);
            return;
        }
        let mut s = self.s.borrow_mut();
        if let Err(e) = derivatives(&mut **s, t, y.as_slice(), dy.as_mut_slice()) {
            *self.err.borrow_mut() = Some(e);
            dy.fill(0.0);
        }
    }
}

fn dopri5(s: &mut dyn Slave, name: &str, x: &mut [f64], t0: f64, t1: f64, tol: f64) -> Result<(), SimError> {
    let err = RefCell::new(None);
    let sys = OdeFmu { s: RefCell::new(s), err: &err };
    let y0 = ode_solvers::DVector::from_column_slice(x);
    let mut solver = ode_solvers::Dopri5::new(sys, t0, t1, t1 - t0, y0, tol, tol * 1e-3);
    let r = solver.integrate();
    if let Some(e) = err.borrow_mut().take() {
        return Err(SimError::Fmi(e));
    }
    let fail = |why: String| SimError::Solver { component: name.into(), solver: "Dopri5", t0, t1, why };
    r.map_err(|e| fail(e.to_string()))?;
    let last = solver.y_out().last().ok_or_else(|| fail("returned no state".into()))?;
    x.copy_from_slice(last.as_slice());
    Ok(())
}
