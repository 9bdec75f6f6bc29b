//! Frequency responses of a plant, two ways: analytically from its (A, B, C, D), and by
//! simulating any plant FMU with a periodic multisine (or one sine at a time).
//!
//! The simulated response is that of the sampled plant: the master holds each input over a
//! communication step and reads the outputs at the communication points, so it measures
//! `G_d(e^{jwT}) = C (e^{jwT} I - Ad)^{-1} Bd + D` of the zero-order-hold plant. That is the
//! analytic response it is compared with. The continuous `G(jw)` is reported beside it; the
//! two differ by the hold's half-sample lag (18 deg at 100 Hz for T = 1 ms), which is real:
//! the controller FMU sees the sampled plant.
//!
//! Excitation: every frequency is a multiple of `df`, so the signal repeats every `1/df`
//! seconds; after `settle` seconds the response is periodic and one DFT bin per frequency
//! gives `Y/U` exactly for a linear plant. Two windows are analysed and their difference is
//! reported, which shows when `settle` was too short (or the plant is not linear).

use super::AnalysisError;
use fmi_master::observer::{Held, Recorder};
use fmi_master::{BuildError, Causality, Input, Signal, System};
use nalgebra::{Complex, DMatrix};
use std::f64::consts::PI;
use std::path::Path;
use suspension_models::PlantSpec;

pub type C64 = Complex<f64>;

/// The excitation channels: each actuator input alone, then all four driven together.
pub const CHANNELS: [&str; 5] = ["u_fr", "u_fl", "u_rr", "u_rl", "all"];
/// Index of the all-four channel in [`CHANNELS`].
pub const ALL: usize = 4;

pub fn weights(channel: usize) -> [f64; 4] {
    if channel == ALL {
        return [1.0; 4];
    }
    let mut w = [0.0; 4];
    w[channel] = 1.0;
    w
}

/// Responses of `outputs` to each channel: `g[channel][output][frequency]` [output unit / Nm].
#[derive(Clone, Debug)]
pub struct Response {
    pub f_hz: Vec<f64>,
    pub outputs: Vec<String>,
    pub g: Vec<Vec<Vec<C64>>>,
}

pub fn db(g: C64) -> f64 {
    20.0 * g.norm().log10()
}

/// Phase in degrees, unwrapped along the frequency axis from the principal value at the first.
pub fn unwrapped_deg(g: &[C64]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(g.len());
    for z in g {
        let p = z.arg().to_degrees();
        out.push(match out.last() {
            None => p,
            Some(&prev) => p + 360.0 * ((prev - p) / 360.0).round(),
        });
    }
    out
}

/// `points` log-spaced frequencies in `[lo, hi]` rounded to multiples of `df`, distinct.
pub fn grid(lo: f64, hi: f64, points: usize, df: f64) -> Vec<f64> {
    let mut f: Vec<f64> = (0..points.max(2))
        .map(|i| {
            let x = lo * (hi / lo).powf(i as f64 / (points.max(2) - 1) as f64);
            ((x / df).round() * df).max(df)
        })
        .collect();
    f.dedup_by(|a, b| (*a - *b).abs() < df / 2.0);
    f
}

/// Dense log grid for the analytic response (400 points a decade).
pub fn dense(lo: f64, hi: f64) -> Vec<f64> {
    let n = ((hi / lo).log10() * 400.0).ceil() as usize + 1;
    (0..n).map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64)).collect()
}

fn dmat(rows: &[Vec<f64>]) -> DMatrix<f64> {
    let (r, c) = (rows.len(), rows.first().map_or(0, Vec::len));
    DMatrix::from_fn(r, c, |i, j| rows[i][j])
}

/// Analytic response of `plant` at `f_hz`: continuous (`ts = None`) or of the plant sampled
/// with a zero-order hold at `ts`. `outputs` are indices into the plant's outputs.
pub fn analytic(plant: &PlantSpec, outputs: &[usize], f_hz: &[f64], ts: Option<f64>) -> Response {
    let (n, m) = (plant.n(), plant.m());
    let (a, b) = match ts {
        None => (dmat(&plant.a), dmat(&plant.b)),
        Some(h) => {
            let flat = |x: &[Vec<f64>]| x.iter().flatten().copied().collect::<Vec<f64>>();
            let (ad, bd) = suspension_models::linalg::zoh(&flat(&plant.a), &flat(&plant.b), n, m, h);
            (DMatrix::from_row_slice(n, n, &ad), DMatrix::from_row_slice(n, m, &bd))
        }
    };
    let (c, d) = (dmat(&plant.c), dmat(&plant.d));
    let cx = |x: &DMatrix<f64>| x.map(|v| C64::new(v, 0.0));
    let (ac, bc, cc, dc) = (cx(&a), cx(&b), cx(&c), cx(&d));
    let mut g = vec![vec![Vec::with_capacity(f_hz.len()); outputs.len()]; CHANNELS.len()];
    for &f in f_hz {
        let w = 2.0 * PI * f;
        let s = match ts {
            None => C64::new(0.0, w),
            Some(h) => C64::from_polar(1.0, w * h),
        };
        let mat = DMatrix::<C64>::identity(n, n) * s - &ac;
        let x = mat.lu().solve(&bc).unwrap_or_else(|| DMatrix::from_element(n, m, C64::new(f64::NAN, 0.0)));
        let full = &cc * x + &dc;
        for (ch, gc) in g.iter_mut().enumerate() {
            let wts = weights(ch);
            for (oi, &o) in outputs.iter().enumerate() {
                gc[oi].push((0..m.min(4)).map(|j| full[(o, j)] * wts[j]).sum());
            }
        }
    }
    Response { f_hz: f_hz.to_vec(), outputs: outputs.iter().map(|&o| plant.outputs()[o].clone()).collect(), g }
}

#[derive(Clone, Debug)]
pub struct SimSettings {
    /// communication step [s]
    pub ts: f64,
    /// frequency resolution [Hz]: the signal's period is 1/df
    pub df: f64,
    /// time before the analysed windows [s]
    pub settle: f64,
    /// peak of the excitation on each driven input [Nm]
    pub amplitude: f64,
    /// one frequency per run instead of all at once
    pub sine: bool,
    /// start values of the plant FMU (name, value as text)
    pub starts: Vec<(String, String)>,
    /// Co-Simulation or Model Exchange [the FMU's Co-Simulation when it has it]
    pub interface: Option<fmi_master::system::Interface>,
    /// the Model Exchange integrator
    pub solver: Option<fmi_master::system::Solver>,
}

impl Default for SimSettings {
    fn default() -> Self {
        SimSettings { ts: 1e-3, df: 0.25, settle: 3.0, amplitude: 0.5, sine: false, starts: vec![], interface: None, solver: None }
    }
}

/// A simulated response and the largest relative difference between its two windows.
pub struct Simulated {
    pub response: Response,
    pub window_mismatch: f64,
}

/// Periodic excitation with the given frequencies, Schroeder phases (low crest factor),
/// scaled to peak `amplitude`, on the sample grid of one period.
fn multisine(f_hz: &[f64], s: &SimSettings, period: usize) -> Vec<f64> {
    let nf = f_hz.len() as f64;
    let raw: Vec<f64> = (0..period)
        .map(|k| {
            let t = k as f64 * s.ts;
            f_hz.iter().enumerate().map(|(i, f)| (2.0 * PI * f * t - PI * (i * (i + 1)) as f64 / nf).sin()).sum()
        })
        .collect();
    let peak = raw.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(1e-300);
    raw.iter().map(|v| v * s.amplitude / peak).collect()
}

/// One DFT bin of samples `x` taken from sample `start` on (phases in absolute time).
fn dft(x: &[f64], start: usize, f: f64, ts: f64) -> C64 {
    x.iter().enumerate().map(|(k, v)| C64::from_polar(*v, -2.0 * PI * f * (start + k) as f64 * ts)).sum()
}

/// Refuses a frequency grid the settings cannot measure; returns the period in samples.
fn period_of(f_hz: &[f64], s: &SimSettings) -> Result<usize, AnalysisError> {
    let period = (1.0 / (s.df * s.ts)).round() as usize;
    if period < 4 || ((period as f64) * s.df * s.ts - 1.0).abs() > 1e-9 {
        let why = format!("1/df must be a whole number of steps of {} s", s.ts);
        return Err(AnalysisError::Setting { setting: "--df", value: s.df, why });
    }
    let nyquist = 0.5 / s.ts;
    if let Some(&f) = f_hz.iter().find(|f| **f >= nyquist || **f <= 0.0) {
        let why = format!("outside (0, {nyquist}) Hz, the range step {} s can measure", s.ts);
        return Err(AnalysisError::Setting { setting: "frequency [Hz]", value: f, why });
    }
    Ok(period)
}

/// Per name, the gain from its declared unit into the one the analysis works in (the
/// controller's: its gains are per those units; no unit: taken as that one). The role is the
/// name before `--map`.
fn unit_gains<'a>(sys: &System, fmu: &Path, names: impl Iterator<Item = &'a String>) -> Result<Vec<f64>, AnalysisError> {
    use suspension_models::controller::{EFFORT_UNIT, SENSOR_UNITS};
    let mut out = vec![];
    for (n, role) in names.zip(["u_fr", "u_fl", "u_rr", "u_rl", "zddot", "z"]) {
        let (_, v) = sys.variable(n)?;
        let want = SENSOR_UNITS.iter().find(|(r, _)| *r == role).map_or(EFFORT_UNIT, |(_, u)| u);
        out.push(match &v.unit {
            Some(unit) => fmi_master::import::units::gain(unit, want)
                .map_err(|why| AnalysisError::Fmu { fmu: fmu.into(), why: format!("'{n}' ({role}): {why}") })?,
            None => 1.0,
        });
    }
    Ok(out)
}

/// `fmu` alone as a system, stepped `samples` times by `ts` from its start values.
pub(super) fn one_fmu(
    fmu: &Path,
    samples: usize,
    ts: f64,
    starts: &[(String, String)],
    interface: Option<fmi_master::system::Interface>,
    solver: Option<fmi_master::system::Solver>,
) -> Result<System, AnalysisError> {
    let o = fmi_master::run::RunOptions {
        stop: Some(samples as f64 * ts),
        step: Some(ts),
        start: starts.to_vec(),
        interface,
        solver,
        ..fmi_master::run::RunOptions::new(fmu)
    };
    let (spec, _) = fmi_master::run::single_fmu_spec(&o)?;
    Ok(System::from_spec(&spec)?)
}

/// Checks that `names` are variables of causality `want` in the one-FMU system.
pub(super) fn check_causality(sys: &System, fmu: &Path, names: &[String], want: Causality) -> Result<(), AnalysisError> {
    for n in names {
        let bad = |why: String| AnalysisError::Fmu { fmu: fmu.into(), why };
        let (_, v) = sys.variable(n).map_err(|e| bad(format!("{e}; name the plant's variable with --map {n}=NAME")))?;
        if v.causality != want {
            return Err(bad(format!(
                "'{n}' is a {} {}, not an {want}; name the plant's {want} with --map {n}=NAME",
                v.variability, v.causality
            )));
        }
    }
    Ok(())
}

/// Response of any plant FMU: `inputs` are its four actuator inputs (fr, fl, rr, rl),
/// `outputs` the outputs to measure.
pub fn simulate(fmu: &Path, inputs: &[String; 4], outputs: &[String], f_hz: &[f64], s: &SimSettings) -> Result<Simulated, AnalysisError> {
    simulate_with(fmu, inputs, outputs, f_hz, s, &mut |_, _| {})
}

/// [`simulate`], calling `progress(run, runs)` after each simulation (one per channel, or per
/// channel and frequency with `sine`).
pub fn simulate_with(
    fmu: &Path,
    inputs: &[String; 4],
    outputs: &[String],
    f_hz: &[f64],
    s: &SimSettings,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Simulated, AnalysisError> {
    let period = period_of(f_hz, s)?;
    let settle = (s.settle / s.ts).ceil() as usize;
    let samples = settle + 2 * period;
    let mut sys = one_fmu(fmu, samples, s.ts, &s.starts, s.interface, s.solver)?;
    check_causality(&sys, fmu, inputs, Causality::Input)?;
    check_causality(&sys, fmu, outputs, Causality::Output)?;
    // the response per the loop's units: inputs driven in the FMU's (an effort of 1 Nm is
    // 1 / k of a unit k Nm), outputs read back into the loop's
    let gains = unit_gains(&sys, fmu, inputs.iter().chain(outputs))?;
    let (in_gain, out_gain) = gains.split_at(4);
    let roles = ["u_fr", "u_fl", "u_rr", "u_rl"];
    let mut vrs: Vec<(u32, &str, &String)> =
        inputs.iter().zip(roles).map(|(n, r)| sys.variable(n).map(|(_, v)| (v.vr, r, n))).collect::<Result<_, _>>()?;
    vrs.sort();
    if let Some(w) = vrs.windows(2).find(|w| w[0].0 == w[1].0) {
        let why =
            format!("{} and {} both drive '{}' (value reference {}); each channel needs its own input", w[0].1, w[1].1, w[1].2, w[0].0);
        return Err(AnalysisError::Fmu { fmu: fmu.into(), why });
    }
    let driven: Vec<Input> = inputs.iter().map(|n| sys.input(n)).collect::<Result<_, _>>()?;
    let signals: Vec<(String, Signal)> = outputs.iter().map(|o| Ok((o.clone(), sys.signal(o)?))).collect::<Result<_, BuildError>>()?;
    let runs: Vec<Vec<f64>> = if s.sine { f_hz.iter().map(|f| vec![*f]).collect() } else { vec![f_hz.to_vec()] };
    let mut g = vec![vec![vec![C64::new(0.0, 0.0); f_hz.len()]; outputs.len()]; CHANNELS.len()];
    let (mut mismatch, mut done): (f64, usize) = (0.0, 0);
    for (ch, gc) in g.iter_mut().enumerate() {
        let w = weights(ch);
        let mut at = 0;
        for freqs in &runs {
            let e = multisine(freqs, s, period);
            let ex = |t: f64| {
                let k = (t / s.ts).round() as usize % period;
                w.iter().zip(in_gain).map(|(wi, g)| wi * e[k] / g).collect::<Vec<f64>>()
            };
            let mut held = Held { inputs: &driven, values: &ex };
            let mut rec = Recorder::new(signals.clone());
            sys.simulate(&[], Some(&mut held), &mut rec, true)?;
            done += 1;
            progress(done, CHANNELS.len() * runs.len());
            for (oi, o) in outputs.iter().enumerate() {
                let y: Vec<f64> = rec.rows.iter().map(|r| r[oi + 1] * out_gain[oi]).collect();
                if let Some(k) = y.iter().position(|v| !v.is_finite()) {
                    return Err(AnalysisError::Fmu {
                        fmu: fmu.into(),
                        why: format!("output '{o}' is not finite at t = {} s", k as f64 * s.ts),
                    });
                }
                let (w1, w2) = (&y[settle..settle + period], &y[settle + period..settle + 2 * period]);
                for (j, &f) in freqs.iter().enumerate() {
                    let u = dft(&e, 0, f, s.ts);
                    let (g1, g2) = (dft(w1, settle, f, s.ts) / u, dft(w2, settle + period, f, s.ts) / u);
                    mismatch = mismatch.max((g1 - g2).norm() / g2.norm().max(1e-300));
                    gc[oi][at + j] = g2;
                }
            }
            at += freqs.len();
        }
    }
    Ok(Simulated { response: Response { f_hz: f_hz.to_vec(), outputs: outputs.to_vec(), g }, window_mismatch: mismatch })
}

/// Largest gain [dB] and phase [deg] difference between two responses on the same grid.
pub fn difference(a: &[C64], b: &[C64]) -> (f64, f64) {
    let mut worst = (0.0f64, 0.0f64);
    for (x, y) in a.iter().zip(b) {
        let ph = ((x / y).arg()).to_degrees().abs();
        worst = (worst.0.max((db(*x) - db(*y)).abs()), worst.1.max(ph));
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_order_lag_matches_its_formula() {
        // dx/dt = -a x + a u, y = x: G(jw) = a / (jw + a)
        let plant =
            PlantSpec::parse(r#"{"A": [[-10.0]], "B": [[10.0, 0.0, 0.0, 0.0]], "C": [[1.0]], "D": [[0.0, 0.0, 0.0, 0.0]]}"#, "test")
                .unwrap();
        let r = analytic(&plant, &[0], &[1.0, 10.0 / (2.0 * PI)], None);
        let g = &r.g[0][0];
        assert!((g[1].norm() - 1.0 / 2f64.sqrt()).abs() < 1e-12);
        assert!((g[1].arg().to_degrees() + 45.0).abs() < 1e-10);
        // sampled: Gd(z) = (1 - e^{-aT}) / (z - e^{-aT})
        let t = 1e-3;
        let rd = analytic(&plant, &[0], &[5.0], Some(t));
        let (p, z) = ((-10.0 * t).exp(), C64::from_polar(1.0, 2.0 * PI * 5.0 * t));
        assert!((rd.g[0][0][0] - C64::new(1.0 - p, 0.0) / (z - p)).norm() < 1e-12);
    }

    #[test]
    fn unwrapping_follows_the_phase_through_180() {
        let g: Vec<C64> = [170.0f64, -170.0, -150.0].iter().map(|d| C64::from_polar(1.0, d.to_radians())).collect();
        let u = unwrapped_deg(&g);
        assert!((u[1] - 190.0).abs() < 1e-9 && (u[2] - 210.0).abs() < 1e-9);
    }
}
