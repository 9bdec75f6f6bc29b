//! Axis ticks a person can read: round values in steps of 1, 2 or 5 times a power of ten,
//! covering the data, and their labels without float noise.

/// About `n` round ticks spanning `lo..hi`: (first, step, count). The axis runs from the first
/// tick to the last, which enclose the data.
pub fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let (lo, hi) = if lo.is_finite() && hi.is_finite() { (lo.min(hi), lo.max(hi)) } else { (0.0, 1.0) };
    let (lo, hi) =
        if hi - lo < 1e-12 * lo.abs().max(1.0) { (lo - 0.5 * lo.abs().max(1.0), hi + 0.5 * hi.abs().max(1.0)) } else { (lo, hi) };
    let raw = (hi - lo) / n.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag);
    let first = (lo / step).floor() * step;
    let last = (hi / step).ceil() * step;
    let count = ((last - first) / step).round() as usize;
    (0..=count).map(|k| round_to(first + k as f64 * step, step)).collect()
}

/// `x` rounded to the decimals of `step` (so 0.30000000000000004 prints as 0.3).
fn round_to(x: f64, step: f64) -> f64 {
    let decimals = (-step.log10().floor()).max(0.0) as i32;
    let f = 10f64.powi(decimals);
    (x * f).round() / f
}

/// A tick label: as many decimals as the step needs, thousands without separators.
pub fn label(x: f64, step: f64) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let s = format!("{x:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// The labels of `ticks` (their step from the first two).
pub fn labels(ticks: &[f64]) -> Vec<String> {
    let step = if ticks.len() > 1 { ticks[1] - ticks[0] } else { 1.0 };
    ticks.iter().map(|&t| label(t, step)).collect()
}

/// Is `x` a round tick value: 1, 2 or 5 times a power of ten times a whole number?
pub fn is_round(values: &[f64]) -> bool {
    if values.len() < 2 {
        return true;
    }
    let step = values[1] - values[0];
    let mag = 10f64.powf(step.abs().log10().floor());
    let m = step.abs() / mag;
    let one_two_five = [1.0, 2.0, 5.0, 10.0].iter().any(|r| (m - r).abs() < 1e-9);
    one_two_five && values.iter().all(|v| ((v / step) - (v / step).round()).abs() < 1e-6)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_enclose_the_data() {
        for (lo, hi) in [(58126.0, 89039.0), (19.999, 29.999), (-0.202, 4.542), (0.0, 100.0), (1e-6, 3e-6), (5.0, 5.0), (-3.2e4, -1.1e4)] {
            let t = ticks(lo, hi, 5);
            assert!(t[0] <= lo && *t.last().unwrap() >= hi, "{lo}..{hi}: {t:?}");
            assert!(is_round(&t), "{lo}..{hi}: {t:?}");
            assert!((3..=12).contains(&t.len()), "{lo}..{hi}: {t:?}");
        }
        assert_eq!(labels(&ticks(58126.0, 89039.0, 5)), ["50000", "60000", "70000", "80000", "90000"]);
        assert_eq!(labels(&ticks(-0.202, 4.542, 5)), ["-1", "0", "1", "2", "3", "4", "5"]);
        assert_eq!(labels(&ticks(0.0, 0.3, 3)), ["0.0", "0.1", "0.2", "0.3"]);
        assert!(!is_round(&[89039.0, 73582.0, 58126.0]));
    }
}
