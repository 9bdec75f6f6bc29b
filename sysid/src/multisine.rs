//! Random-phase multisines: every line a whole number of cycles per period, so after the
//! transient each period is the same and one DFT bin per line measures it without leakage.

use crate::{IdError, C64};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::FftPlanner;

/// How the inputs share the excited lines.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// Line l goes to input l mod m: every line has one input, so the FRF of each input
    /// exists per line without a model (a non-parametric MIMO FRF, interleaved).
    Disjoint,
    /// Every input on every line, independent random phases: uncorrelated inputs, but only a
    /// parametric fit separates their contributions.
    Random,
    /// The same signal on every input: the response to all of them together (the paper's
    /// Figure 4 reading); identifies only their sum.
    Same,
}

/// A periodic excitation of `inputs` channels, on the sample grid of one period.
#[derive(Clone, Debug)]
pub struct Multisine {
    pub ts: f64,
    /// samples per period
    pub period: usize,
    /// the DFT bins (cycles per period) each input excites
    pub lines: Vec<Vec<usize>>,
    /// one period of each input's signal, peak `amplitude`
    pub signals: Vec<Vec<f64>>,
}

/// The settings of [`design`]: frequencies in Hz, times in s, the peak in input units.
#[derive(Clone, Debug)]
pub struct Settings {
    pub inputs: usize,
    pub fmin: f64,
    pub fmax: f64,
    pub period: f64,
    pub ts: f64,
    pub amplitude: f64,
    pub layout: Layout,
    pub seed: u64,
}

fn setting(setting: &'static str, value: f64, why: String) -> IdError {
    IdError::Setting { setting, value: format!("{value}"), why }
}

/// The multisine of `s`: lines from `fmin` to `fmax` on the period's grid (`1/period` Hz),
/// random phases drawn from `seed`, each input scaled to its peak.
pub fn design(s: &Settings) -> Result<Multisine, IdError> {
    if s.ts.is_nan() || s.ts <= 0.0 {
        return Err(setting("--ts", s.ts, "must be positive".into()));
    }
    let period = (s.period / s.ts).round() as usize;
    if period < 8 || ((period as f64) * s.ts - s.period).abs() > 1e-9 * s.period.max(1.0) {
        return Err(setting("--period", s.period, format!("must be a whole number (at least 8) of samples of {} s", s.ts)));
    }
    let df = 1.0 / s.period;
    let nyquist = 0.5 / s.ts;
    if s.fmin.is_nan() || s.fmin <= 0.0 || s.fmin >= nyquist {
        return Err(setting("--fmin", s.fmin, format!("must be in (0, {nyquist}) Hz (the sample time's Nyquist frequency)")));
    }
    if s.fmax.is_nan() || s.fmax < s.fmin || s.fmax >= nyquist {
        return Err(setting("--fmax", s.fmax, format!("must be in [--fmin, {nyquist}) Hz")));
    }
    if !s.amplitude.is_finite() || s.amplitude <= 0.0 {
        return Err(setting("--amplitude", s.amplitude, "must be a positive peak value".into()));
    }
    let (k0, k1) = (((s.fmin / df).ceil() as usize).max(1), (s.fmax / df).floor() as usize);
    let k1 = k1.min((period - 1) / 2);
    let all: Vec<usize> = (k0..=k1).collect();
    let m = s.inputs.max(1);
    let need = if s.layout == Layout::Disjoint { m } else { 1 };
    if all.len() < need {
        let why =
            format!("[{}, {}] Hz holds {} lines of {df} Hz; {need} needed (a longer --period or a wider band)", s.fmin, s.fmax, all.len());
        return Err(setting("--period", s.period, why));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let lines: Vec<Vec<usize>> = (0..m)
        .map(|j| match s.layout {
            Layout::Disjoint => all.iter().copied().skip(j).step_by(m).collect(),
            _ => all.clone(),
        })
        .collect();
    let shared: Vec<f64> = all.iter().map(|_| rng.gen_range(0.0..std::f64::consts::TAU)).collect();
    let mut signals = Vec::with_capacity(m);
    for l in &lines {
        let phases: Vec<f64> = match s.layout {
            Layout::Same => shared.clone(),
            _ => l.iter().map(|_| rng.gen_range(0.0..std::f64::consts::TAU)).collect(),
        };
        signals.push(synthesise(period, l, &phases, s.amplitude));
    }
    Ok(Multisine { ts: s.ts, period, lines, signals })
}

/// One period with unit amplitude on `lines` at `phases`, scaled to peak `amplitude`.
fn synthesise(period: usize, lines: &[usize], phases: &[f64], amplitude: f64) -> Vec<f64> {
    let mut spec = vec![C64::new(0.0, 0.0); period];
    for (&k, &ph) in lines.iter().zip(phases) {
        spec[k] = C64::from_polar(1.0, ph);
        spec[period - k] = C64::from_polar(1.0, -ph);
    }
    FftPlanner::new().plan_fft_inverse(period).process(&mut spec);
    let peak = spec.iter().fold(0.0f64, |a, v| a.max(v.re.abs())).max(1e-300);
    spec.iter().map(|v| v.re * amplitude / peak).collect()
}

impl Multisine {
    /// `periods` repetitions of input `j`.
    pub fn repeat(&self, j: usize, periods: usize) -> Vec<f64> {
        self.signals[j].iter().copied().cycle().take(self.period * periods).collect()
    }

    /// Peak over rms of input `j` (about 3.5 for random phases).
    pub fn crest_factor(&self, j: usize) -> f64 {
        let s = &self.signals[j];
        let rms = (s.iter().map(|v| v * v).sum::<f64>() / s.len() as f64).sqrt();
        s.iter().fold(0.0f64, |a, v| a.max(v.abs())) / rms
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(layout: Layout) -> Settings {
        Settings { inputs: 3, fmin: 1.0, fmax: 20.0, period: 1.0, ts: 1e-2, amplitude: 2.0, layout, seed: 7 }
    }

    /// The DFT bins of one period with power (a plain O(N^2) DFT, independent of the FFT).
    fn excited(x: &[f64]) -> Vec<usize> {
        let n = x.len();
        (1..n / 2)
            .filter(|&k| {
                let s: C64 =
                    x.iter().enumerate().map(|(t, v)| C64::from_polar(*v, -std::f64::consts::TAU * (k * t) as f64 / n as f64)).sum();
                s.norm() > 1e-6 * n as f64
            })
            .collect()
    }

    #[test]
    fn disjoint_lines_are_split_between_inputs_and_nothing_else_is_excited() {
        let ms = design(&settings(Layout::Disjoint)).unwrap();
        assert_eq!(ms.period, 100);
        assert_eq!(ms.lines[0], [1, 4, 7, 10, 13, 16, 19]);
        assert_eq!(ms.lines[2], [3, 6, 9, 12, 15, 18]);
        for j in 0..3 {
            assert_eq!(excited(&ms.signals[j]), ms.lines[j]);
            let peak = ms.signals[j].iter().fold(0.0f64, |a, v| a.max(v.abs()));
            assert!((peak - 2.0).abs() < 1e-12);
        }
        // deterministic from the seed, different for another
        assert_eq!(design(&settings(Layout::Disjoint)).unwrap().signals, ms.signals);
        assert_ne!(design(&Settings { seed: 8, ..settings(Layout::Disjoint) }).unwrap().signals, ms.signals);
    }

    #[test]
    fn random_layout_gives_uncorrelated_inputs_and_same_gives_one_signal() {
        let r = design(&settings(Layout::Random)).unwrap();
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let corr = dot(&r.signals[0], &r.signals[1]) / (dot(&r.signals[0], &r.signals[0]) * dot(&r.signals[1], &r.signals[1])).sqrt();
        assert!(corr.abs() < 0.5, "correlation {corr}");
        let s = design(&settings(Layout::Same)).unwrap();
        assert_eq!(s.signals[0], s.signals[2]);
    }

    #[test]
    fn settings_that_cannot_be_met_are_refused_naming_the_flag() {
        let e = |s: Settings| design(&s).unwrap_err().to_string();
        assert!(e(Settings { fmax: 60.0, ..settings(Layout::Random) }).starts_with("--fmax = 60"));
        assert!(e(Settings { period: 1.005, ..settings(Layout::Random) }).starts_with("--period = 1.005"));
        assert!(e(Settings { fmin: 1.0, fmax: 1.5, ..settings(Layout::Disjoint) }).contains("3 needed"));
    }
}
