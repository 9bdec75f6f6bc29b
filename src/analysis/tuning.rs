//! Phase-margin tuning of the acceleration loop (docs/method.md §8), from a frequency response
//! u -> zddot (all four actuators driven together, which is what equal front and rear gains
//! do) given on a frequency grid.
//!
//! - P: at the frequency where angle G = -180 + PM, Kp = 1 / |G|.
//! - PI, `C(s) = Kp (1 + Ti s) / (Ti s)`: the integrator costs 90 deg and the zero gives back
//!   60 deg at the crossover, so angle G = -180 + PM + 30 there; `Ti = tan(60 deg) / w` and
//!   `Kp = 1 / (|G| |1 + j Ti w| / (Ti w))`. In the controller's parallel form
//!   (`kp + ki / s`): kp = Kp, ki = Kp / Ti.
//!
//! The crossing is searched from the lowest frequency up, on the phase taken modulo 360 deg,
//! and interpolated linearly in log f (phase and dB).

use super::frf::{db, C64};
use super::AnalysisError;

/// Phase the zero of the PI gives back at the crossover [deg].
pub const PI_ZERO_DEG: f64 = 60.0;

#[derive(Clone, Debug, PartialEq)]
pub struct Tuned {
    /// "P" or "PI"
    pub kind: &'static str,
    pub pm_deg: f64,
    /// crossover frequency [Hz]
    pub f_hz: f64,
    /// |G| there [dB] and the target phase of G [deg]
    pub gain_db: f64,
    pub phase_deg: f64,
    /// parallel-form gains of the acceleration loop: kp [Nm s^2/mm], ki [Nm s/mm]
    pub kp: f64,
    pub ki: f64,
}

fn wrap(d: f64) -> f64 {
    let r = (d + 180.0).rem_euclid(360.0) - 180.0;
    if r == -180.0 {
        180.0
    } else {
        r
    }
}

/// First frequency (and |G| in dB) where the phase of `g` equals `target` [deg].
pub fn crossing(f_hz: &[f64], g: &[C64], target: f64) -> Option<(f64, f64)> {
    let off: Vec<f64> = g.iter().map(|z| wrap(z.arg().to_degrees() - target)).collect();
    for i in 1..f_hz.len() {
        let (a, b) = (off[i - 1], off[i]);
        // a sign change through 0, not a jump through +-180
        if a > 0.0 && b <= 0.0 && a - b < 180.0 {
            let s = a / (a - b);
            let lf = f_hz[i - 1].ln() + s * (f_hz[i].ln() - f_hz[i - 1].ln());
            let gain = db(g[i - 1]) + s * (db(g[i]) - db(g[i - 1]));
            return Some((lf.exp(), gain));
        }
    }
    None
}

/// Phase-margin P tuning.
pub fn p(f_hz: &[f64], g: &[C64], pm_deg: f64) -> Result<Tuned, AnalysisError> {
    let target = -180.0 + pm_deg;
    let (f, gain) = crossing(f_hz, g, target).ok_or_else(|| no_crossing(f_hz, target))?;
    Ok(Tuned { kind: "P", pm_deg, f_hz: f, gain_db: gain, phase_deg: target, kp: 10f64.powf(-gain / 20.0), ki: 0.0 })
}

/// Phase-margin PI tuning.
pub fn pi(f_hz: &[f64], g: &[C64], pm_deg: f64) -> Result<Tuned, AnalysisError> {
    let target = -180.0 + pm_deg + 90.0 - PI_ZERO_DEG;
    let (f, gain) = crossing(f_hz, g, target).ok_or_else(|| no_crossing(f_hz, target))?;
    let w = 2.0 * std::f64::consts::PI * f;
    let ti = PI_ZERO_DEG.to_radians().tan() / w;
    let c_over_kp = (1.0 + (ti * w).powi(2)).sqrt() / (ti * w);
    let kp = 1.0 / (10f64.powf(gain / 20.0) * c_over_kp);
    Ok(Tuned { kind: "PI", pm_deg, f_hz: f, gain_db: gain, phase_deg: target, kp, ki: kp / ti })
}

fn no_crossing(f: &[f64], target: f64) -> AnalysisError {
    AnalysisError::NoCrossing { target, lo: f.first().copied().unwrap_or(0.0), hi: f.last().copied().unwrap_or(0.0) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_of_a_pure_delay_is_where_its_phase_says() {
        // G = e^{-j w tau}: phase -w tau, so -90 deg at f = 1 / (4 tau)
        let tau = 0.01;
        let f: Vec<f64> = (1..2000).map(|i| i as f64 * 0.05).collect();
        let g: Vec<C64> = f.iter().map(|f| C64::from_polar(2.0, -2.0 * std::f64::consts::PI * f * tau)).collect();
        let (fc, gain) = crossing(&f, &g, -90.0).unwrap();
        assert!((fc - 25.0).abs() < 1e-9, "{fc}");
        assert!((gain - 20.0 * 2f64.log10()).abs() < 1e-12);
        let t = p(&f, &g, 90.0).unwrap();
        assert!((t.kp - 0.5).abs() < 1e-12);
    }
}
