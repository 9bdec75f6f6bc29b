//! Model Exchange components, integrated by the master with their inputs held over a
//! communication step, with the events of FMI 2.0 §3.1 / FMI 3.0 §3.1:
//!
//! - **time events**: the integration stops at the `nextEventTime` the FMU announced;
//! - **state events**: after every accepted integrator step the event indicators are read;
//!   a sign change (`z > 0` against `z <= 0`) is located by bisection on the step, each trial
//!   a fresh solver step from the step's start, to [`EVENT_TIME_TOL`];
//! - **step events**: `completedIntegratorStep` after every accepted step (when the FMU
//!   asks for it) may request event mode, or the end of the simulation.
//!
//! At an event the FMU is put in event mode and its discrete states are updated until it
//! needs no further update ([`MAX_EVENT_ITERATIONS`]: more is an error naming the component
//! and the time); then states, nominals and indicators are read again (the FMU may have
//! re-initialised them) and the adaptive solver restarts its step-size control.
//!
//! Solvers: `rk4` (fixed, `substeps` per communication step), `dopri5` (Dormand-Prince
//! 5(4), adaptive) and `rosenbrock` (the L-stable Rosenbrock 2(3) of Shampine and Reichelt's
//! ode23s, adaptive, for stiff models; Jacobian by finite differences). Adaptive solvers take
//! `tolerance` as the relative tolerance and `tolerance x nominal` as each state's absolute
//! one, as FMPy does.

use super::{SimError, TIME_EPS};
use crate::import::{FmiError, Slave, Value, VarType};
use crate::system::{ComponentSpec, Solver};

/// Event times are located to within this, relative to max(1, |t|) [s].
pub const EVENT_TIME_TOL: f64 = 1e-12;
/// Updates of the discrete states at one event before the iteration counts as not converging.
pub const MAX_EVENT_ITERATIONS: usize = 1000;
/// Integrator steps within one communication step before the solver counts as stalled.
const MAX_SOLVER_STEPS: usize = 10_000_000;

pub struct Me {
    pub x: Vec<f64>,
    nominal: Vec<f64>,
    /// event indicators at the current point
    z: Vec<f64>,
    pub next_event: Option<f64>,
    solver: Solver,
    substeps: usize,
    tolerance: f64,
    needs_step_call: bool,
    /// the adaptive solvers' last accepted step, restarted after an event
    h_last: Option<f64>,
    /// the FMU asked to end the simulation
    pub terminated: bool,
    /// rows at events for a recording (`System::record_events`)
    pub tap: Option<Tap>,
}

/// What a recording wants at every event: the values of its columns (type, value reference,
/// elements) at the event time before the event and after it, as FMPy's `record_events`.
/// An event at a communication point gives the row before it only: the point's own row is
/// the one after.
pub struct Tap {
    pub cols: Vec<(VarType, u32, usize)>,
    pub rows: Vec<(f64, Vec<Value>)>,
}

impl Tap {
    fn sample(&mut self, s: &mut dyn Slave, t: f64) -> Result<(), FmiError> {
        let mut row = vec![];
        for &(ty, vr, n) in &self.cols {
            row.extend(s.get_typed(ty, &[vr], n)?);
        }
        self.rows.push((t, row));
        Ok(())
    }
}

/// Where an integration between two points ended.
enum Reached {
    End,
    /// a state event located at the point the FMU now holds
    StateEvent,
    StepEvent,
    Terminated,
}

/// The solver's derivative calls: set time and states, read the derivatives.
fn derivatives(s: &mut dyn Slave, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), FmiError> {
    s.set_time(t)?;
    s.set_states(x)?;
    s.get_derivatives(dx)
}

impl Me {
    pub fn new(n_states: usize, c: &ComponentSpec, needs_step_call: bool) -> Me {
        Me {
            x: vec![0.0; n_states],
            nominal: vec![1.0; n_states],
            z: vec![],
            next_event: None,
            solver: c.solver,
            substeps: c.substeps,
            tolerance: c.tolerance,
            needs_step_call,
            h_last: None,
            terminated: false,
            tap: None,
        }
    }

    /// After `exitInitializationMode`: the initial event iteration, continuous-time mode, and
    /// the states, nominals and indicators as the FMU now has them (their number too: FMI
    /// 3.0 arrays follow the structural parameters).
    pub fn start(&mut self, s: &mut dyn Slave, name: &str, t: f64) -> Result<(), SimError> {
        self.terminated = false;
        self.h_last = None;
        self.x = vec![0.0; s.number_of_states()?];
        self.nominal = vec![1.0; self.x.len()];
        self.z = vec![0.0; s.number_of_event_indicators()?];
        self.iterate(s, name, t)?;
        s.enter_continuous_time_mode()?;
        self.reread(s, true)
    }

    /// The event iteration in event mode (the FMU is already there).
    fn iterate(&mut self, s: &mut dyn Slave, name: &str, t: f64) -> Result<(), SimError> {
        let ev = settle(s)?.ok_or_else(|| SimError::EventIteration { component: name.into(), t, iterations: MAX_EVENT_ITERATIONS })?;
        self.next_event = ev.next_event;
        self.terminated |= ev.terminate;
        Ok(())
    }

    /// States (which an event may re-initialise), nominals and indicators, read again.
    fn reread(&mut self, s: &mut dyn Slave, nominals: bool) -> Result<(), SimError> {
        s.get_states(&mut self.x)?;
        if nominals && !self.nominal.is_empty() {
            s.get_nominals(&mut self.nominal)?;
            for n in &mut self.nominal {
                *n = if n.is_finite() && *n > 0.0 { *n } else { 1.0 };
            }
        }
        if !self.z.is_empty() {
            s.get_event_indicators(&mut self.z)?;
        }
        self.h_last = None;
        Ok(())
    }

    /// An event at t: event mode, the iteration, continuous-time mode, everything read again;
    /// the tap's rows before it and, when `after`, after it.
    pub fn event(&mut self, s: &mut dyn Slave, name: &str, t: f64, after: bool) -> Result<(), SimError> {
        if let Some(tap) = self.tap.as_mut() {
            tap.sample(s, t)?;
        }
        s.enter_event_mode()?;
        self.iterate(s, name, t)?;
        s.enter_continuous_time_mode()?;
        self.reread(s, true)?;
        if let (Some(tap), true) = (self.tap.as_mut(), after) {
            tap.sample(s, t)?;
        }
        Ok(())
    }

    /// At a communication point, after the inputs were set: a time event due now, or a state
    /// event the new inputs caused.
    pub fn at_point(&mut self, s: &mut dyn Slave, name: &str, t: f64) -> Result<(), SimError> {
        if self.next_event.is_some_and(|te| te <= t + TIME_EPS) {
            return self.event(s, name, t, false);
        }
        if !self.z.is_empty() {
            let before = self.z.clone();
            s.get_event_indicators(&mut self.z)?;
            if crossed(&before, &self.z) {
                return self.event(s, name, t, false);
            }
        }
        Ok(())
    }

    /// From t0 to t1 with the inputs held, stopping at every event on the way.
    pub fn integrate(&mut self, s: &mut dyn Slave, name: &str, t0: f64, t1: f64) -> Result<(), SimError> {
        let mut t = t0;
        while t < t1 - TIME_EPS && !self.terminated {
            let te = self.next_event.filter(|&te| te > t + TIME_EPS && te < t1 - TIME_EPS);
            let tend = te.unwrap_or(t1);
            let (reached, at) = self.advance(s, name, t, tend, t1 - t0)?;
            t = at;
            // an event on the communication point: its row is the one after
            let inside = t < t1 - TIME_EPS;
            match reached {
                Reached::Terminated => self.terminated = true,
                Reached::End if te.is_some() => self.event(s, name, t, inside)?,
                Reached::End => {}
                Reached::StateEvent | Reached::StepEvent => self.event(s, name, t, inside)?,
            }
        }
        Ok(())
    }

    /// Solver steps from t to tend; returns where and why they stopped, the FMU holding that
    /// point's time and states.
    fn advance(&mut self, s: &mut dyn Slave, name: &str, t0: f64, tend: f64, comm: f64) -> Result<(Reached, f64), SimError> {
        let mut t = t0;
        let fixed = match self.solver {
            Solver::Rk4 => Some((tend - t0) / ((self.substeps as f64) * (tend - t0) / comm).ceil().max(1.0)),
            _ => None,
        };
        let mut h = fixed.or(self.h_last).unwrap_or_else(|| (tend - t0).min(comm / 100.0));
        for _ in 0..MAX_SOLVER_STEPS {
            if t >= tend - TIME_EPS {
                return Ok((Reached::End, tend));
            }
            let last = t + h >= tend - TIME_EPS;
            let step = if last { tend - t } else { h };
            let (x_new, err) = self.try_step(s, t, step)?;
            if fixed.is_none() && err > 1.0 {
                h = step * (0.9 * err.powf(-1.0 / self.order())).clamp(0.1, 0.9);
                if h < 1e-14 * t.abs().max(1.0) {
                    return Err(self.fail(name, t0, tend, format!("step size underflow at t = {t} s")));
                }
                continue;
            }
            let t_new = if last { tend } else { t + step };
            match self.accept(s, t, t_new, x_new)? {
                Some(r) => return Ok(r),
                None => t = t_new,
            }
            // a step cut short to reach tend says nothing of the step size the next one can take
            if fixed.is_none() && !last {
                h = step * (0.9 * err.max(1e-10).powf(-1.0 / self.order())).clamp(0.2, 5.0);
                self.h_last = Some(h);
            }
        }
        Err(self.fail(name, t0, tend, format!("more than {MAX_SOLVER_STEPS} steps in one communication step")))
    }

    fn fail(&self, name: &str, t0: f64, t1: f64, why: String) -> SimError {
        SimError::Solver { component: name.into(), solver: self.solver_name(), t0, t1, why }
    }

    fn solver_name(&self) -> &'static str {
        match self.solver {
            Solver::Rk4 => "RK4",
            Solver::Dopri5 => "Dopri5",
            Solver::Rosenbrock => "Rosenbrock",
        }
    }

    /// The order of the adaptive solvers' error estimate, for step-size control.
    fn order(&self) -> f64 {
        match self.solver {
            Solver::Rosenbrock => 3.0,
            _ => 5.0,
        }
    }

    /// An accepted step to (t_new, x_new): the FMU told, indicators checked (a crossing
    /// located), completedIntegratorStep called. `Some` when the integration must stop here.
    fn accept(&mut self, s: &mut dyn Slave, t: f64, t_new: f64, x_new: Vec<f64>) -> Result<Option<(Reached, f64)>, SimError> {
        s.set_time(t_new)?;
        s.set_states(&x_new)?;
        if !self.z.is_empty() {
            let mut z_new = vec![0.0; self.z.len()];
            s.get_event_indicators(&mut z_new)?;
            if crossed(&self.z, &z_new) {
                let (te, xe) = self.locate(s, t, t_new, x_new)?;
                s.set_time(te)?;
                s.set_states(&xe)?;
                self.x = xe;
                return Ok(Some((Reached::StateEvent, te)));
            }
            self.z = z_new;
        }
        self.x = x_new;
        if self.needs_step_call {
            let (enter, terminate) = s.completed_integrator_step()?;
            if terminate {
                return Ok(Some((Reached::Terminated, t_new)));
            }
            if enter {
                return Ok(Some((Reached::StepEvent, t_new)));
            }
        }
        Ok(None)
    }

    /// The first time in (t, t_hi] where an indicator has changed sign, by bisection; each
    /// trial point is a fresh solver step from (t, self.x).
    fn locate(&mut self, s: &mut dyn Slave, t: f64, mut hi: f64, mut x_hi: Vec<f64>) -> Result<(f64, Vec<f64>), SimError> {
        let mut lo = t;
        let tol = EVENT_TIME_TOL * t.abs().max(1.0);
        let mut z = vec![0.0; self.z.len()];
        for _ in 0..200 {
            if hi - lo <= tol {
                break;
            }
            let mid = 0.5 * (lo + hi);
            let (x_mid, _) = self.try_step(s, t, mid - t)?;
            s.set_time(mid)?;
            s.set_states(&x_mid)?;
            s.get_event_indicators(&mut z)?;
            if crossed(&self.z, &z) {
                (hi, x_hi) = (mid, x_mid);
            } else {
                lo = mid;
            }
        }
        Ok((hi, x_hi))
    }

    /// One solver step of size h from (t, self.x): the new state and the error norm (0 for
    /// RK4).
    fn try_step(&self, s: &mut dyn Slave, t: f64, h: f64) -> Result<(Vec<f64>, f64), SimError> {
        // no continuous states: nothing to integrate, and an exact (empty) step; the solvers'
        // matrices would have no rows
        if self.x.is_empty() {
            return Ok((vec![], 0.0));
        }
        match self.solver {
            Solver::Rk4 => Ok((rk4(s, t, &self.x, h)?, 0.0)),
            Solver::Dopri5 => Ok(dopri5(s, t, &self.x, h, &self.scale(&self.x))?),
            Solver::Rosenbrock => rosenbrock(s, t, &self.x, h, &self.nominal, &self.scale(&self.x)),
        }
    }

    /// The error scale of each state: its absolute tolerance plus the relative one.
    fn scale(&self, x: &[f64]) -> Vec<f64> {
        x.iter().zip(&self.nominal).map(|(xi, n)| self.tolerance * (n + xi.abs())).collect()
    }
}

/// Has any indicator changed sign (`z > 0` on one side, `z <= 0` on the other)?
fn crossed(before: &[f64], after: &[f64]) -> bool {
    before.iter().zip(after).any(|(a, b)| (*a > 0.0) != (*b > 0.0))
}

/// `x + f * k`, element by element.
fn along(x: &[f64], k: &[f64], f: f64) -> Vec<f64> {
    x.iter().zip(k).map(|(x, k)| x + f * k).collect()
}

fn rk4(s: &mut dyn Slave, t: f64, x: &[f64], h: f64) -> Result<Vec<f64>, FmiError> {
    let n = x.len();
    let (mut k1, mut k2, mut k3, mut k4) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    derivatives(s, t, x, &mut k1)?;
    derivatives(s, t + 0.5 * h, &along(x, &k1, 0.5 * h), &mut k2)?;
    derivatives(s, t + 0.5 * h, &along(x, &k2, 0.5 * h), &mut k3)?;
    derivatives(s, t + h, &along(x, &k3, h), &mut k4)?;
    Ok((0..n).map(|j| x[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])).collect())
}

/// Dormand-Prince 5(4): the 5th-order solution and the scaled max-norm of the error.
fn dopri5(s: &mut dyn Slave, t: f64, x: &[f64], h: f64, scale: &[f64]) -> Result<(Vec<f64>, f64), FmiError> {
    const C: [f64; 6] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0];
    const A: [&[f64]; 6] = [
        &[],
        &[0.2],
        &[3.0 / 40.0, 9.0 / 40.0],
        &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
        &[19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0],
        &[9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0],
    ];
    const B: [f64; 7] = [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0];
    const E: [f64; 7] = [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0];
    let n = x.len();
    let mut k: Vec<Vec<f64>> = vec![vec![0.0; n]; 7];
    for stage in 0..6 {
        let xs: Vec<f64> = (0..n).map(|j| x[j] + h * A[stage].iter().enumerate().map(|(i, a)| a * k[i][j]).sum::<f64>()).collect();
        derivatives(s, t + C[stage] * h, &xs, &mut k[stage])?;
    }
    let x_new: Vec<f64> = (0..n).map(|j| x[j] + h * (0..7).map(|i| B[i] * k[i][j]).sum::<f64>()).collect();
    derivatives(s, t + h, &x_new, &mut k[6])?;
    let err = (0..n).map(|j| (h * (0..7).map(|i| E[i] * k[i][j]).sum::<f64>()).abs() / scale[j].max(f64::MIN_POSITIVE)).fold(0.0, f64::max);
    Ok((x_new, err))
}

/// One step of the Rosenbrock 2(3) method of ode23s (Shampine & Reichelt 1997): the
/// 2nd-order solution and the scaled max-norm of its 3rd-order error estimate.
fn rosenbrock(s: &mut dyn Slave, t: f64, x: &[f64], h: f64, nominal: &[f64], scale: &[f64]) -> Result<(Vec<f64>, f64), SimError> {
    use nalgebra::{DMatrix, DVector};
    let n = x.len();
    let d = 1.0 / (2.0 + std::f64::consts::SQRT_2);
    let e32 = 6.0 + std::f64::consts::SQRT_2;
    let f = |s: &mut dyn Slave, t: f64, x: &[f64]| -> Result<DVector<f64>, FmiError> {
        let mut dx = vec![0.0; n];
        derivatives(s, t, x, &mut dx)?;
        Ok(DVector::from_vec(dx))
    };
    let f0 = f(s, t, x)?;
    // the Jacobian and df/dt by forward differences, each perturbation scaled to its state
    let mut jac = DMatrix::zeros(n, n);
    for j in 0..n {
        let delta = f64::EPSILON.sqrt() * x[j].abs().max(nominal[j]).max(1e-10);
        let mut xp = x.to_vec();
        xp[j] += delta;
        jac.set_column(j, &((f(s, t, &xp)? - &f0) / delta));
    }
    let dt = f64::EPSILON.sqrt() * t.abs().max(1.0);
    let tdot = (f(s, t + dt, x)? - &f0) / dt;
    let w = (DMatrix::identity(n, n) - &jac * (h * d)).lu();
    let solve = |b: DVector<f64>| w.solve(&b);
    let component = s.name().to_string();
    let singular =
        || SimError::Solver { component: component.clone(), solver: "Rosenbrock", t0: t, t1: t + h, why: "I - h d J is singular".into() };
    let k1 = solve(&f0 + &tdot * (h * d)).ok_or_else(singular)?;
    let x1: Vec<f64> = along(x, k1.as_slice(), 0.5 * h);
    let f1 = f(s, t + 0.5 * h, &x1)?;
    let k2 = solve(&f1 - &k1).ok_or_else(singular)? + &k1;
    let x_new: Vec<f64> = along(x, k2.as_slice(), h);
    let f2 = f(s, t + h, &x_new)?;
    let k3 = solve(&f2 - (&k2 - &f1) * e32 - (&k1 - &f0) * 2.0 + &tdot * (h * d)).ok_or_else(singular)?;
    let err_vec = (&k1 - &k2 * 2.0 + &k3) * (h / 6.0);
    let err = err_vec.iter().zip(scale).map(|(e, sc)| e.abs() / sc.max(f64::MIN_POSITIVE)).fold(0.0, f64::max);
    Ok((x_new, err))
}

/// The event iteration: discrete states updated until they need no further update or the FMU
/// asks to terminate; that last update, or None after [`MAX_EVENT_ITERATIONS`] without either.
pub(crate) fn settle(s: &mut dyn Slave) -> crate::import::FmiResult<Option<crate::import::EventUpdate>> {
    for _ in 0..MAX_EVENT_ITERATIONS {
        let ev = s.update_discrete_states()?;
        if ev.terminate || !ev.needs_update {
            return Ok(Some(ev));
        }
    }
    Ok(None)
}
