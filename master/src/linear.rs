//! The linear model of a Model Exchange FMU at its initial point: `der(x) = A x + B u`,
//! `y = C x + D u` for the inputs and outputs named, from the FMU's directional derivatives
//! where it provides them and names its states, else from central differences of its state
//! derivatives and outputs (which any Model Exchange FMU gives, FMI 1.0 included).
//!
//! The point is the one a run starts from: start values, initialisation and the initial event
//! iteration at the start time, the inputs at their start values (0 where none is given). For
//! a linear FMU the model is exact up to rounding either way; for a nonlinear one it is the
//! tangent at that point. A Co-Simulation interface hides the state derivatives, so it has
//! none.

use crate::import::{Causality, FmiError, Fmu, Kind, LoadError, Slave, VarType};
use std::path::PathBuf;

/// How the model was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    DirectionalDerivatives,
    CentralDifferences,
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(match self {
            Method::DirectionalDerivatives => "the FMU's directional derivatives",
            Method::CentralDifferences => "central differences of its state derivatives and outputs",
        })
    }
}

/// The linear model: rows of A (nx x nx), B (nx x nu), C (ny x nx), D (ny x nu).
#[derive(Clone, Debug)]
pub struct Linear {
    pub a: Vec<Vec<f64>>,
    pub b: Vec<Vec<f64>>,
    pub c: Vec<Vec<f64>>,
    pub d: Vec<Vec<f64>>,
    /// the states' names and units as the model description gives them (`x1`.. and none when
    /// it names no states, as FMI 1.0)
    pub states: Vec<(String, Option<String>)>,
    pub method: Method,
    /// why the FMU's directional derivatives were not used although it declares them
    pub note: Option<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum LinearError {
    #[error("{path}: no Model Exchange interface: a linear model needs the state derivatives, which Co-Simulation hides")]
    NoModelExchange { path: PathBuf },
    #[error(transparent)]
    Load(#[from] LoadError),
    #[error("{path}: '{name}' is not a scalar Float64 {role}")]
    NotReal { path: PathBuf, name: String, role: &'static str },
    #[error("{path}: while linearising: {source}")]
    Fmi { path: PathBuf, source: FmiError },
    #[error("{path}: the initial event iteration did not end within {iterations} updates")]
    Events { path: PathBuf, iterations: usize },
    #[error("{path}: the linear model is not finite: d({unknown})/d({known}) = {value}")]
    NotFinite { path: PathBuf, unknown: String, known: String, value: f64 },
}

/// The point's relative perturbation for central differences (of the larger of the value and
/// its nominal): small enough for the tangent of a nonlinear model, large enough that rounding
/// stays near 1e-10 of the derivatives.
const PERTURBATION: f64 = 1e-6;

/// The linear model of `fmu` from `inputs` to `outputs` (scalar Float64 variables) at `t0`.
pub fn linearise(fmu: &Fmu, inputs: &[&str], outputs: &[&str], t0: f64) -> Result<Linear, LinearError> {
    let path = fmu.path.clone();
    if fmu.md.me_identifier.is_none() {
        return Err(LinearError::NoModelExchange { path });
    }
    let real = |name: &str, role: &'static str| -> Result<(u32, f64), LinearError> {
        let v = fmu.var(name)?;
        if v.ty != VarType::Float64 || v.size != 1 {
            return Err(LinearError::NotReal { path: path.clone(), name: name.into(), role });
        }
        Ok((v.vr, v.start.as_deref().and_then(|s| s.trim().parse().ok()).unwrap_or(0.0)))
    };
    let ins = inputs.iter().map(|n| real(n, "input")).collect::<Result<Vec<_>, _>>()?;
    let outs = outputs.iter().map(|n| real(n, "output")).collect::<Result<Vec<_>, _>>()?;
    let mut s = fmu.instantiate("linearise", Kind::ModelExchange, false)?;
    let fmi = |source: FmiError| LinearError::Fmi { path: path.clone(), source };
    let x0 = initial_point(s.as_mut(), t0, &path)?;
    let point = Point {
        ins: ins.iter().map(|i| i.0).collect(),
        u0: ins.iter().map(|i| i.1).collect(),
        outs: outs.iter().map(|o| o.0).collect(),
        x0,
    };
    let states = states(fmu, point.x0.len());
    let names: Vec<String> = states.iter().map(|x| x.name.clone()).chain(inputs.iter().map(|n| n.to_string())).collect();
    let rows: Vec<String> = states.iter().map(|x| format!("der({})", x.name)).chain(outputs.iter().map(|n| n.to_string())).collect();
    let differences = point.differences(s.as_mut()).map_err(fmi)?;
    let dd = fmu.md.me_directional_derivatives && states.iter().all(|x| x.vrs.is_some());
    // the FMU's own derivatives where they agree with the differences: some FMUs provide
    // them for the state derivatives only (the Reference FMUs give d(x)/d(x) = 0 for a state
    // that is also an output), and one that fails to provide them needs nothing more
    let (cols, method, note) = match dd.then(|| point.directional(s.as_mut(), &states)) {
        Some(Ok(exact)) => match disagreement(&exact, &differences) {
            None => (exact, Method::DirectionalDerivatives, None),
            Some((i, j)) => {
                let note = format!(
                    "its directional derivatives disagree with central differences (d({})/d({}) = {} against {}): the differences are used",
                    rows[i],
                    names[j],
                    exact[j][i],
                    // to the differences' accuracy
                    (differences[j][i] * 1e9).round() / 1e9
                );
                (differences, Method::CentralDifferences, Some(note))
            }
        },
        Some(Err(e)) => (
            differences,
            Method::CentralDifferences,
            Some(format!("its directional derivatives failed ({e}): central differences are used")),
        ),
        None => (differences, Method::CentralDifferences, None),
    };
    for (j, col) in cols.iter().enumerate() {
        if let Some(i) = col.iter().position(|v| !v.is_finite()) {
            return Err(LinearError::NotFinite { path, unknown: rows[i].clone(), known: names[j].clone(), value: col[i] });
        }
    }
    let nx = point.x0.len();
    let block = |r: std::ops::Range<usize>, c: std::ops::Range<usize>| -> Vec<Vec<f64>> {
        r.map(|i| c.clone().map(|j| cols[j][i]).collect()).collect()
    };
    let (nu, ny) = (ins.len(), outs.len());
    Ok(Linear {
        a: block(0..nx, 0..nx),
        b: block(0..nx, nx..nx + nu),
        c: block(nx..nx + ny, 0..nx),
        d: block(nx..nx + ny, nx..nx + nu),
        states: states.into_iter().map(|x| (x.name, x.unit)).collect(),
        method,
        note,
    })
}

/// The first (row, column) where the exact derivative and the difference disagree beyond
/// what the differences' rounding and truncation explain.
fn disagreement(exact: &[Vec<f64>], diff: &[Vec<f64>]) -> Option<(usize, usize)> {
    for (j, (e, d)) in exact.iter().zip(diff).enumerate() {
        let scale = d.iter().chain(e.iter()).fold(1.0f64, |m, x| m.max(x.abs()));
        if let Some(i) = e.iter().zip(d).position(|(a, b)| (a - b).abs() > 1e-5 * scale) {
            return Some((i, j));
        }
    }
    None
}

/// Initialisation at `t0`, the initial event iteration, continuous-time mode: the states then.
fn initial_point(s: &mut dyn Slave, t0: f64, path: &std::path::Path) -> Result<Vec<f64>, LinearError> {
    let fmi = |source: FmiError| LinearError::Fmi { path: path.to_path_buf(), source };
    s.enter_init(t0, None, None).map_err(fmi)?;
    s.exit_init().map_err(fmi)?;
    if crate::algorithm::me::settle(s).map_err(fmi)?.is_none() {
        return Err(LinearError::Events { path: path.to_path_buf(), iterations: crate::algorithm::me::MAX_EVENT_ITERATIONS });
    }
    s.enter_continuous_time_mode().map_err(fmi)?;
    s.set_time(t0).map_err(fmi)?;
    let mut x0 = vec![0.0; s.number_of_states().map_err(fmi)?];
    s.get_states(&mut x0).map_err(fmi)?;
    Ok(x0)
}

/// A continuous state, in the order of the state vector.
struct State {
    /// (state, its derivative) when the model description names them
    vrs: Option<(u32, u32)>,
    name: String,
    unit: Option<String>,
}

/// The states as the model structure names them (scalars, in its order), else `x1`..
fn states(fmu: &Fmu, nx: usize) -> Vec<State> {
    let md = &fmu.md;
    let named: Vec<State> = md
        .states()
        .into_iter()
        .filter(|(v, _)| v.size == 1 && v.causality != Causality::Independent)
        .map(|(v, d)| State { vrs: Some((v.vr, d)), name: v.name.clone(), unit: v.unit.clone() })
        .collect();
    if named.len() == nx {
        return named;
    }
    (1..=nx).map(|i| State { vrs: None, name: format!("x{i}"), unit: None }).collect()
}

/// The point and the variables linearised about it.
struct Point {
    ins: Vec<u32>,
    u0: Vec<f64>,
    outs: Vec<u32>,
    x0: Vec<f64>,
}

impl Point {
    /// (der(x), y) at (x, u).
    fn eval(&self, s: &mut dyn Slave, x: &[f64], u: &[f64]) -> Result<Vec<f64>, FmiError> {
        s.set_real(&self.ins, u)?;
        s.set_states(x)?;
        let (mut dx, mut y) = (vec![0.0; x.len()], vec![0.0; self.outs.len()]);
        s.get_derivatives(&mut dx)?;
        s.get_real(&self.outs, &mut y)?;
        dx.extend(y);
        Ok(dx)
    }

    /// One column per state, then per input: d(der(x), y)/d(that one).
    fn directional(&self, s: &mut dyn Slave, states: &[State]) -> Result<Vec<Vec<f64>>, FmiError> {
        self.eval(s, &self.x0, &self.u0)?;
        let vrs: Vec<(u32, u32)> = states.iter().filter_map(|x| x.vrs).collect();
        let knowns: Vec<u32> = vrs.iter().map(|v| v.0).chain(self.ins.iter().copied()).collect();
        let unknowns: Vec<u32> = vrs.iter().map(|v| v.1).chain(self.outs.iter().copied()).collect();
        let mut cols = Vec::with_capacity(knowns.len());
        for j in 0..knowns.len() {
            let mut seed = vec![0.0; knowns.len()];
            seed[j] = 1.0;
            let mut out = vec![0.0; unknowns.len()];
            s.directional_derivative(&unknowns, &knowns, &seed, &mut out)?;
            cols.push(out);
        }
        Ok(cols)
    }

    /// Central differences, one column per state, then per input.
    fn differences(&self, s: &mut dyn Slave) -> Result<Vec<Vec<f64>>, FmiError> {
        let mut nominal = vec![1.0; self.x0.len()];
        if !nominal.is_empty() {
            s.get_nominals(&mut nominal)?;
        }
        let mut cols = Vec::with_capacity(self.x0.len() + self.u0.len());
        for j in 0..self.x0.len() + self.u0.len() {
            let (mut x, mut u) = (self.x0.clone(), self.u0.clone());
            let (v, n) = if j < x.len() { (x[j], nominal[j]) } else { (u[j - x.len()], 1.0) };
            let h = PERTURBATION * v.abs().max(if n.is_finite() && n > 0.0 { n } else { 1.0 });
            let mut at = |delta: f64| {
                if j < x.len() {
                    x[j] = v + delta;
                } else {
                    u[j - x.len()] = v + delta;
                }
                self.eval(s, &x, &u)
            };
            let (hi, lo) = (at(h)?, at(-h)?);
            cols.push(hi.iter().zip(&lo).map(|(a, b)| (a - b) / (2.0 * h)).collect());
        }
        self.eval(s, &self.x0, &self.u0)?;
        Ok(cols)
    }
}
