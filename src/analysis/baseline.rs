//! The paper's classical baselines (docs/method.md §8), evaluated like any design: phase-margin
//! P and PI tuning of the acceleration loop, and LQR, each with actuator classes [1,1],
//! [2,2] and [3,3] on the native loop (equal to the FMU path to 1e-9, see tests/master.rs).
//!
//! Two stability verdicts per baseline: the spectral radius of the closed-loop linear model
//! (`linear.rs`, saturation inactive) and the simulated one: the same run with the rest after
//! the road stretched to 65 s, where the platform acceleration must still be decaying (rms
//! over the last 10 s below 0.9 x that of the 10 s before; windows this long average over the
//! slowest closed-loop oscillations, about 0.3 Hz). With saturation an unstable linear loop
//! settles into a bounded limit cycle, so its FV stays finite; the table shows both.
//!
//! LQR is realised two ways, both with the rig's effort delay and saturation, designed (as
//! the paper's) on the delay-free sampled plant:
//! - `full state`: f = -K x on the plant states z and zddot observe, read directly. The
//!   architecture has no such sensors, so this is an idealised upper bound;
//! - `estimator`: f = -K xhat with a steady-state Kalman predictor fed by the architecture's
//!   two sensors (z, zddot) and the applied efforts; process noise = the road disturbance's
//!   covariance through B, measurement noise = 1 % of the passive rms of each sensor.
//!
//! Both LQR variants are costed as the full architecture of their actuator classes (both
//! sensors, both loops).

use super::frf::{self, C64};
use super::linear::{closed_loop, LinearPlant, LtiLaw};
use super::lqr;
use super::tuning::{self, Tuned};
use super::AnalysisError;
use crate::evaluate::native::NativeLoop;
use crate::evaluate::{LoopError, Trace};
use nalgebra::DMatrix;
use serde::Serialize;
use suspension_models::{Catalogue, Design, PlantSpec};

pub const MARGINS: [f64; 3] = [30.0, 60.0, 90.0];
/// An eigenvalue this close to 1 is the integrator's constant mode (see [`Verdict`]).
const UNIT_ROOT: f64 = 1e-6;

/// Linear-model verdict from the closed-loop eigenvalues.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
pub enum Verdict {
    Stable,
    /// every other eigenvalue inside the unit circle, one (or more) at z = 1: an integrator on
    /// zddot whose constant mode zddot cannot see (G has a double zero at s = 0), so the
    /// acceleration still settles
    Marginal,
    Unstable,
}

impl Verdict {
    pub fn settles(self) -> bool {
        self != Verdict::Unstable
    }
}

/// A verdict in a table cell: "stable (rho 0.999103)", "UNSTABLE (rho 1.007790)" or "unknown"
/// (no linear model of the plant). A marginal loop is stable: its root at z = 1 is an
/// integral's constant mode that zddot cannot see.
pub fn verdict_words(v: Option<(f64, Verdict)>) -> String {
    match v {
        Some((rho, Verdict::Unstable)) => format!("UNSTABLE (rho {rho:.6})"),
        Some((rho, _)) => format!("stable (rho {rho:.6})"),
        None => "unknown".into(),
    }
}

/// Spectral radius without the roots at z = 1, and the verdict.
pub fn eigen_verdict(phi: &DMatrix<f64>) -> (f64, Verdict) {
    let eig = phi.clone().complex_eigenvalues();
    let unit = eig.iter().filter(|z| (*z - nalgebra::Complex::new(1.0, 0.0)).norm() < UNIT_ROOT).count();
    let rho = eig.iter().filter(|z| (*z - nalgebra::Complex::new(1.0, 0.0)).norm() >= UNIT_ROOT).map(|z| z.norm()).fold(0.0, f64::max);
    let v = if rho >= 1.0 {
        Verdict::Unstable
    } else if unit > 0 {
        Verdict::Marginal
    } else {
        Verdict::Stable
    };
    (rho, v)
}

/// The linear closed loop of any design on one LTI plant: the plant sampled once, then per
/// design the PID law, the closed-loop matrix and its eigenvalues (a sweep asks this of every
/// design before simulating it, see `jobs::pareto`).
#[derive(Clone, Debug)]
pub struct Screen {
    plant: LinearPlant,
    delay: usize,
}

impl Screen {
    pub fn new(spec: &PlantSpec, cat: &Catalogue) -> Result<Screen, AnalysisError> {
        Ok(Screen { plant: LinearPlant::new(spec, cat.sample_period)?, delay: cat.delay_samples })
    }

    /// The spectral radius of `d`'s sampled closed loop (ZOH plant, the PID's integral and
    /// derivative states, the delay line; saturation linearised at zero, i.e. left out)
    /// without its roots at z = 1, and the verdict ([`eigen_verdict`]). A design whose
    /// simulation settles can still be linearly unstable: a limit cycle held by saturation.
    pub fn verdict(&self, d: &Design) -> Result<(f64, Verdict), AnalysisError> {
        let law = LtiLaw::pid(&crate::optimise::canonical(d), self.plant.ts, self.plant.kept.len());
        Ok(eigen_verdict(&closed_loop(&self.plant, &law, self.delay)?))
    }
}

/// [`Screen::verdict`] of one design on the LTI plant `spec`.
pub fn design_verdict(spec: &PlantSpec, d: &Design, cat: &Catalogue) -> Result<(f64, Verdict), AnalysisError> {
    Screen::new(spec, cat)?.verdict(d)
}

/// Rest after the road in the verdict run [s], and the length of the windows compared [s].
pub const VERDICT_REST_S: f64 = 65.0;
pub const VERDICT_WINDOW_S: f64 = 10.0;

/// The loop of the simulated verdict: `plant` on the default road with a long rest after it.
pub fn verdict_loop(plant: &PlantSpec, cat: &Catalogue) -> Result<NativeLoop, LoopError> {
    let mut lp =
        NativeLoop::new(plant, &suspension_models::RoadParams { t_rest_after: VERDICT_REST_S, ..Default::default() }, cat.delay_samples)?;
    lp.use_catalogue(cat);
    Ok(lp)
}

fn rms(s: &[f64]) -> f64 {
    (s.iter().map(|a| a * a).sum::<f64>() / s.len() as f64).sqrt()
}

/// How far below the whole run's rms the last window's must fall to count as settled even
/// when it no longer decays: a slow integral mode (ki_z 1e-4) leaves z an offset that decays
/// over hours, and with it a zddot of 1e-9 mm/s^2 that shrinks by only 0.4 % per window.
const SETTLED_FLOOR: f64 = 1e-6;

/// Simulated verdict on a run of [`verdict_loop`]: no divergence, and zddot still decaying or
/// decayed to a millionth of the run's rms.
pub fn settles(tr: &Trace) -> bool {
    if tr.unstable_at.is_some() {
        return false;
    }
    let w = (VERDICT_WINDOW_S / tr.ts).round() as usize;
    let n = tr.zddot.len();
    if n < 2 * w {
        return false;
    }
    let (prev, last) = (rms(&tr.zddot[n - 2 * w..n - w]), rms(&tr.zddot[n - w..]));
    last < 0.9 * prev || last < 1e-9 || last < SETTLED_FLOOR * rms(&tr.zddot)
}

#[derive(Clone, Debug, Serialize)]
pub struct Baseline {
    /// "P", "PI", "LQR full state", "LQR estimator"
    pub method: String,
    /// "PM 30", "Q, R = I", "Bryson"
    pub tuning: String,
    pub classes: [u8; 2],
    pub cost_percent: f64,
    /// parallel-form acceleration-loop gains (P/PI), or the LQR gain's norm
    pub gains: String,
    /// FV [um/s^2] with saturation (infinite when the run diverged)
    pub fv: f64,
    pub peak_zddot: f64,
    pub rms_effort: f64,
    pub spectral_radius: f64,
    pub linear: Verdict,
    pub simulated_settles: bool,
    /// a point of the co-design search space (P/PI gains within docs/method.md §5's bounds);
    /// false for LQR, a control law outside the architecture
    pub in_design_space: bool,
}

impl Baseline {
    pub fn stable(&self) -> bool {
        self.linear.settles() && self.simulated_settles
    }

    pub fn label(&self) -> String {
        format!("{} {} [{},{}]", self.method, self.tuning, self.classes[0], self.classes[1])
    }
}

/// P then PI tuning for each of [`MARGINS`], from the response `g` on `f_hz`.
pub fn tunings(f_hz: &[f64], g: &[C64]) -> Vec<Result<Tuned, AnalysisError>> {
    let p = MARGINS.iter().map(|&pm| tuning::p(f_hz, g, pm));
    p.chain(MARGINS.iter().map(|&pm| tuning::pi(f_hz, g, pm))).collect()
}

/// The phase-margin gains from the sampled response u(all four) -> zddot of `plant`.
pub fn tuned_gains(plant: &PlantSpec, ts: f64) -> Result<Vec<Tuned>, AnalysisError> {
    // the gains are per the controller's units, whatever units the plant file is in
    let plant = &plant.in_loop_units().map_err(crate::evaluate::LoopError::from)?;
    let outputs = plant.outputs();
    let no = || LoopError::NoOutput { name: "zddot", outputs: outputs.join(", ") };
    let ia = outputs.iter().position(|o| o == "zddot").ok_or_else(no)?;
    let f = frf::dense(0.5, 0.45 / ts);
    let r = frf::analytic(plant, &[ia], &f, Some(ts));
    tunings(&f, &r.g[frf::ALL][0]).into_iter().collect()
}

/// The acceleration-loop design of a tuning with classes [c, c].
pub fn pid_design(t: &Tuned, class: u8) -> Design {
    Design {
        i_act_f: class,
        i_act_r: class,
        b_sen_zdd: true,
        b_cl_zdd: true,
        kp_zdd_f: t.kp,
        kp_zdd_r: t.kp,
        ki_zdd_f: t.ki,
        ki_zdd_r: t.ki,
        ..Design::default()
    }
}

/// LQR weights: identity, or Bryson's rule (1 / max^2 of each state in the passive run on the
/// default road, 1 / limit^2 of each axle effort).
pub fn lqr_weights(plant: &LinearPlant, native: &NativeLoop, bryson: Option<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let (ad, _, _, _) = plant.reduced();
    let k = ad.nrows();
    let Some(l) = bryson else { return (DMatrix::identity(k, k), DMatrix::identity(2, 2)) };
    let bd = plant.observed_bd();
    let (mut x, mut xmax) = (nalgebra::DVector::zeros(k), vec![0.0f64; k]);
    for s in 0..native.samples {
        let d = nalgebra::DVector::from_row_slice(&native.disturbance(s));
        x = &ad * &x + &bd * d;
        for i in 0..k {
            xmax[i] = xmax[i].max(x[i].abs());
        }
    }
    let q = DMatrix::from_fn(k, k, |i, j| if i == j && xmax[i] > 0.0 { 1.0 / (xmax[i] * xmax[i]) } else { 0.0 });
    (q, DMatrix::identity(2, 2) / (l * l))
}

/// Kalman predictor gain for the estimator realisation (see the module text).
pub fn kalman_gain(plant: &LinearPlant, native: &NativeLoop) -> Result<DMatrix<f64>, AnalysisError> {
    let (ad, _, c, _) = plant.reduced();
    let n = native.samples as f64;
    let mut cov = DMatrix::<f64>::zeros(4, 4);
    for s in 0..native.samples {
        let d = nalgebra::DVector::from_row_slice(&native.disturbance(s));
        cov += &d * d.transpose() / n;
    }
    let bd = plant.observed_bd();
    let w = &bd * cov * bd.transpose();
    let passive = native.run(&Design::default(), true);
    let v =
        DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![(0.01 * rms(&passive.z)).powi(2), (0.01 * rms(&passive.zddot)).powi(2)]));
    lqr::kalman(&ad, &c, &w, &v)
}

/// `tr` on the evaluation window, `long` on the verdict loop's.
#[allow(clippy::too_many_arguments)]
fn evaluate(
    method: &str,
    tuning: String,
    class: u8,
    gains: String,
    design: Option<&Design>,
    cat: &Catalogue,
    tr: &Trace,
    long: &Trace,
    phi: &DMatrix<f64>,
) -> Baseline {
    let (rho, linear) = eigen_verdict(phi);
    let m = tr.metrics;
    Baseline {
        method: method.into(),
        tuning,
        classes: [class, class],
        cost_percent: match design {
            Some(d) => cat.cost_percent(d),
            None => cat.cost_of([class, class], true, true, true, true),
        },
        gains,
        fv: m.fv,
        peak_zddot: m.peak_zddot,
        rms_effort: m.rms_effort,
        spectral_radius: rho,
        linear,
        simulated_settles: settles(long),
        in_design_space: design.is_some_and(|d| d.validate().is_ok() && cat.outside(d).is_none()),
    }
}

/// Front points re-simulated on `spec` as the baselines are (FV, both verdicts), labelled
/// "co-design front" / "point N": compare shows them on the plant of its baselines whatever
/// plant the front was made on.
pub fn front_points(front: &[crate::optimise::Point], spec: &PlantSpec, cat: &Catalogue) -> Result<Vec<Baseline>, AnalysisError> {
    let native = NativeLoop::with_catalogue(spec, cat)?;
    let long = verdict_loop(spec, cat)?;
    let plant = LinearPlant::new(spec, native.ts)?;
    let k = plant.kept.len();
    let mut out = vec![];
    for p in front {
        let d = crate::optimise::canonical(&p.design);
        let (tr, tl) = (native.run(&d, false), long.run(&d, true));
        let phi = closed_loop(&plant, &LtiLaw::pid(&d, native.ts, k), cat.delay_samples)?;
        let mut b = evaluate("co-design front", format!("point {}", p.point), 0, String::new(), Some(&d), cat, &tr, &tl, &phi);
        b.classes = [d.i_act_f, d.i_act_r];
        out.push(b);
    }
    Ok(out)
}

/// Every baseline on `plant` (the default road; the catalogue's delay, actuators and costs;
/// each of its classes on both axles).
pub fn all(spec: &PlantSpec, cat: &Catalogue) -> Result<(Vec<Tuned>, Vec<Baseline>), AnalysisError> {
    let native = NativeLoop::with_catalogue(spec, cat)?;
    let delay = cat.delay_samples;
    let long = verdict_loop(spec, cat)?;
    let classes: Vec<u8> = (1..=cat.classes() as u8).collect();
    let plant = LinearPlant::new(spec, native.ts)?;
    let tuned = tuned_gains(spec, native.ts)?;
    let k = plant.kept.len();
    let mut out = vec![];
    for t in &tuned {
        for &c in &classes {
            let d = pid_design(t, c);
            let (tr, tl) = (native.run(&d, false), long.run(&d, true));
            let phi = closed_loop(&plant, &LtiLaw::pid(&d, native.ts, k), delay)?;
            let gains = format!("kp={:.5} ki={:.5}", t.kp, t.ki);
            out.push(evaluate(t.kind, format!("PM {:.0}", t.pm_deg), c, gains, Some(&d), cat, &tr, &tl, &phi));
        }
    }
    let (a, b2, _, _) = plant.reduced();
    let l = kalman_gain(&plant, &native)?;
    for &c in &classes {
        for (name, bryson) in [("Q, R = I", None), ("Bryson", Some(cat.limit(c)))] {
            let (q, r) = lqr_weights(&plant, &native, bryson);
            let gain = lqr::lqr(&a, &b2, &q, &r)?;
            for (method, law) in
                [("LQR full state", LtiLaw::state_feedback(&gain)), ("LQR estimator", LtiLaw::estimator(&gain, &l, &plant))]
            {
                let phi = closed_loop(&plant, &law, delay)?;
                let tr = native.run_law(&mut law.clone(), (c, c), false);
                let tl = long.run_law(&mut law.clone(), (c, c), true);
                out.push(evaluate(method, name.into(), c, format!("|K|={:.4e}", gain.norm()), None, cat, &tr, &tl, &phi));
            }
        }
    }
    Ok((tuned, out))
}
