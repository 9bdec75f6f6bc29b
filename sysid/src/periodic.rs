//! Periodic data in the frequency domain: the period, the DFT of every period, their mean
//! and the variance of that mean per line (the measurement noise, seen from the data alone),
//! and the non-parametric FRF: on lines where one input is excited alone, and by the local
//! polynomial method where several are.

use crate::{IdError, C64};
use nalgebra::DVector;
use rustfft::FftPlanner;

/// Spectra of the excited lines, averaged over the analysed periods.
#[derive(Clone, Debug)]
pub struct Spectra {
    pub ts: f64,
    /// samples per period
    pub period: usize,
    /// periods averaged
    pub periods: usize,
    /// DFT bin (cycles per period) of each line
    pub bins: Vec<usize>,
    pub f_hz: Vec<f64>,
    /// the inputs' mean spectrum per line (m values)
    pub u: Vec<DVector<C64>>,
    /// the outputs' mean spectrum per line (p values)
    pub y: Vec<DVector<C64>>,
    /// variance of that mean per output and line (0 when one period is analysed)
    pub y_var: Vec<DVector<f64>>,
}

/// Which input a line of the non-parametric FRF belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    One(usize),
    /// every input carries the same signal on this line: the response to all together
    All,
}

impl Channel {
    /// Output `i`'s response to this channel in a p x m frequency response.
    pub fn response(self, g: &nalgebra::DMatrix<C64>, i: usize) -> C64 {
        match self {
            Channel::One(j) => g[(i, j)],
            Channel::All => g.row(i).iter().sum(),
        }
    }
}

/// The non-parametric FRF on one line: `g[i] = Y_i / U`, with its standard deviation.
#[derive(Clone, Debug)]
pub struct FrfLine {
    /// the line's index in the spectra
    pub line: usize,
    pub f_hz: f64,
    pub channel: Channel,
    pub g: DVector<C64>,
    pub sigma: DVector<f64>,
    /// |U| of the input on this line
    pub u_norm: f64,
}

fn fft_periods(x: &[f64], period: usize, periods: std::ops::Range<usize>, planner: &mut FftPlanner<f64>) -> Vec<Vec<C64>> {
    let fft = planner.plan_fft_forward(period);
    periods
        .map(|p| {
            let mut buf: Vec<C64> = x[p * period..(p + 1) * period].iter().map(|v| C64::new(*v, 0.0)).collect();
            fft.process(&mut buf);
            buf
        })
        .collect()
}

/// The smallest lag at which every input repeats itself, if they repeat within half the
/// record: the relative difference `|u[k+P] - u[k]|^2 / |u|^2` below 1e-3 and at a minimum.
pub fn detect_period(inputs: &[&[f64]]) -> Option<usize> {
    let n = inputs.first()?.len();
    if n < 8 {
        return None;
    }
    let size = (2 * n).next_power_of_two();
    let mut planner = FftPlanner::new();
    let (fwd, inv) = (planner.plan_fft_forward(size), planner.plan_fft_inverse(size));
    let mut num = vec![0.0; n / 2 + 1];
    let mut den = vec![0.0; n / 2 + 1];
    for x in inputs {
        let mut buf: Vec<C64> = x.iter().map(|v| C64::new(*v, 0.0)).chain(std::iter::repeat(C64::new(0.0, 0.0))).take(size).collect();
        fwd.process(&mut buf);
        buf.iter_mut().for_each(|v| *v = C64::new(v.norm_sqr(), 0.0));
        inv.process(&mut buf);
        let mut prefix = vec![0.0; n + 1];
        for k in 0..n {
            prefix[k + 1] = prefix[k] + x[k] * x[k];
        }
        for lag in 1..=n / 2 {
            let r = buf[lag].re / size as f64;
            let (s1, s2) = (prefix[n - lag], prefix[n] - prefix[lag]);
            num[lag] += s1 + s2 - 2.0 * r;
            den[lag] += s1 + s2;
        }
    }
    let d: Vec<f64> = (0..=n / 2).map(|l| if l == 0 || den[l] <= 0.0 { f64::INFINITY } else { num[l].max(0.0) / den[l] }).collect();
    let best = d.iter().copied().fold(f64::INFINITY, f64::min);
    if best.is_nan() || best >= 1e-3 {
        return None;
    }
    (2..=n / 2).find(|&l| d[l] <= 2.0 * best + 1e-9 && d[l] <= d[l - 1] && d.get(l + 1).is_none_or(|&next| d[l] <= next))
}

/// The spectra of `periods` (indices of whole periods of `period` samples) of the data:
/// lines whose input power is within 60 dB of the strongest line's.
pub fn spectra(inputs: &[&[f64]], outputs: &[&[f64]], ts: f64, period: usize, periods: std::ops::Range<usize>) -> Result<Spectra, IdError> {
    let count = periods.len();
    let have = inputs.first().map_or(0, |c| c.len()) / period.max(1);
    if count == 0 || periods.end > have {
        return Err(IdError::Setting {
            setting: "periods",
            value: format!("{}..{}", periods.start, periods.end),
            why: format!("the data hold {have} whole periods of {period} samples"),
        });
    }
    let mut planner = FftPlanner::new();
    let mean = |x: &[f64], planner: &mut FftPlanner<f64>| -> (Vec<C64>, Vec<f64>) {
        let per = fft_periods(x, period, periods.clone(), planner);
        let m: Vec<C64> = (0..period).map(|k| per.iter().map(|p| p[k]).sum::<C64>() / count as f64).collect();
        let var: Vec<f64> = (0..period)
            .map(|k| if count < 2 { 0.0 } else { per.iter().map(|p| (p[k] - m[k]).norm_sqr()).sum::<f64>() / ((count - 1) * count) as f64 })
            .collect();
        (m, var)
    };
    let us: Vec<Vec<C64>> = inputs.iter().map(|x| mean(x, &mut planner).0).collect();
    let ys: Vec<(Vec<C64>, Vec<f64>)> = outputs.iter().map(|x| mean(x, &mut planner)).collect();
    let power: Vec<f64> = (0..period).map(|k| us.iter().map(|u| u[k].norm_sqr()).sum()).collect();
    let top = power[1..period.div_ceil(2)].iter().copied().fold(0.0, f64::max);
    let bins: Vec<usize> = (1..period.div_ceil(2)).filter(|&k| top > 0.0 && power[k] > 1e-6 * top).collect();
    let col = |k: usize, v: &[Vec<C64>]| DVector::from_iterator(v.len(), v.iter().map(|x| x[k]));
    let ym: Vec<Vec<C64>> = ys.iter().map(|(m, _)| m.clone()).collect();
    Ok(Spectra {
        ts,
        period,
        periods: count,
        f_hz: bins.iter().map(|&k| k as f64 / (period as f64 * ts)).collect(),
        u: bins.iter().map(|&k| col(k, &us)).collect(),
        y: bins.iter().map(|&k| col(k, &ym)).collect(),
        y_var: bins.iter().map(|&k| DVector::from_iterator(ys.len(), ys.iter().map(|(_, v)| v[k]))).collect(),
        bins,
    })
}

impl Spectra {
    pub fn lines(&self) -> usize {
        self.bins.len()
    }
    pub fn m(&self) -> usize {
        self.u.first().map_or(0, |u| u.len())
    }
    pub fn p(&self) -> usize {
        self.y.first().map_or(0, |y| y.len())
    }

    /// The non-parametric FRF on every line one input excites alone (all but 1e-6 of the
    /// line's input power), or that every input excites with the same spectrum; on a line
    /// several inputs excite with other spectra (random phases), by the local polynomial
    /// method ([`Spectra::local_polynomial`]), one line per input.
    pub fn frf(&self) -> Vec<FrfLine> {
        let mut out = vec![];
        for l in 0..self.lines() {
            let u = &self.u[l];
            let total: f64 = u.iter().map(|v| v.norm_sqr()).sum();
            let (j, top) = u.iter().enumerate().map(|(j, v)| (j, v.norm_sqr())).fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
            let channel = if total - top <= 1e-6 * total {
                Channel::One(j)
            } else if u.iter().all(|v| (v - u[0]).norm() <= 1e-9 * u[0].norm()) {
                Channel::All
            } else {
                out.extend(self.local_polynomial(l));
                continue;
            };
            let uj = u[j];
            out.push(FrfLine {
                line: l,
                f_hz: self.f_hz[l],
                channel,
                g: self.y[l].map(|y| y / uj),
                sigma: self.y_var[l].map(|v| v.sqrt() / uj.norm()),
                u_norm: uj.norm(),
            });
        }
        out
    }
}

/// Degree of the local polynomial of G over neighbouring lines ([`Spectra::local_polynomial`]).
const LPM_DEGREE: usize = 2;
/// Lines beyond the unknowns in a local polynomial's window (its residual's degrees of freedom).
const LPM_SPARE: usize = 4;

/// Lines in a local polynomial's window for `m` inputs: its unknowns per output (degree + 1
/// per input) and a few to spare.
pub fn local_polynomial_window(m: usize) -> usize {
    m * (LPM_DEGREE + 1) + LPM_SPARE
}

impl Spectra {
    /// The FRF at line `l`, excited by several inputs at once (random phases on every input),
    /// by the local polynomial method (Pintelon and Schoukens, System Identification, ch. 7,
    /// for periodic data, whose averaged spectra carry no transient): over the window of
    /// neighbouring lines l + r, `Y(l + r) = sum_d G_d r^d U(l + r)` for d up to
    /// [`LPM_DEGREE`] is solved in least squares and G(l) = G_0, one line per input; its
    /// standard deviation from the outputs' noise variance through the solution's covariance.
    /// None when the window's inputs do not separate (the same signal on every input), or the
    /// spectra have fewer lines than a window.
    fn local_polynomial(&self, l: usize) -> Vec<FrfLine> {
        let (m, p, n) = (self.m(), self.p(), self.lines());
        let unknowns = m * (LPM_DEGREE + 1);
        let width = local_polynomial_window(m);
        if n < width {
            return vec![];
        }
        let half = width / 2;
        let first = l.saturating_sub(half).min(n - width);
        let rows: Vec<usize> = (first..first + width).collect();
        let mut k = nalgebra::DMatrix::<C64>::zeros(width, unknowns);
        for (row, &line) in rows.iter().enumerate() {
            let r = self.bins[line] as f64 - self.bins[l] as f64;
            for j in 0..m {
                for d in 0..=LPM_DEGREE {
                    k[(row, j * (LPM_DEGREE + 1) + d)] = self.u[line][j] * r.powi(d as i32);
                }
            }
        }
        let kh = k.adjoint();
        let Some(inv) = (&kh * &k).try_inverse() else { return vec![] };
        // a window whose inputs barely separate gives a covariance of noise, not an FRF
        let scale = self.u[l].iter().map(|v| v.norm_sqr()).sum::<f64>() / m as f64;
        if !(0..m).all(|j| {
            let c = inv[(j * (LPM_DEGREE + 1), j * (LPM_DEGREE + 1))].re;
            c.is_finite() && c > 0.0 && c * scale < 1e6
        }) {
            return vec![];
        }
        let solve = |i: usize| -> nalgebra::DVector<C64> {
            let y = nalgebra::DVector::from_iterator(width, rows.iter().map(|&line| self.y[line][i]));
            &inv * (&kh * y)
        };
        let coef: Vec<nalgebra::DVector<C64>> = (0..p).map(solve).collect();
        (0..m)
            .map(|j| {
                let at = j * (LPM_DEGREE + 1);
                FrfLine {
                    line: l,
                    f_hz: self.f_hz[l],
                    channel: Channel::One(j),
                    g: nalgebra::DVector::from_iterator(p, coef.iter().map(|c| c[at])),
                    sigma: nalgebra::DVector::from_iterator(p, (0..p).map(|i| (self.y_var[l][i] * inv[(at, at)].re).max(0.0).sqrt())),
                    u_norm: self.u[l][j].norm(),
                }
            })
            .collect()
    }
}

impl FrfLine {
    /// Is output `i`'s response on this line `factor` times its noise, the noise given as the
    /// line's weights (1 / standard deviation of the outputs' mean spectra)?
    pub fn above_noise(&self, i: usize, weights: &DVector<f64>, factor: f64) -> bool {
        self.g[i].norm() * self.u_norm > factor / weights[i]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::multisine::{design, Layout, Settings};

    #[test]
    fn period_is_found_and_a_first_order_lag_is_measured_exactly() {
        let s = Settings { inputs: 2, fmin: 1.0, fmax: 40.0, period: 0.5, ts: 1e-3, amplitude: 1.0, layout: Layout::Disjoint, seed: 3 };
        let ms = design(&s).unwrap();
        let u: Vec<Vec<f64>> = (0..2).map(|j| ms.repeat(j, 4)).collect();
        assert_eq!(detect_period(&[&u[0], &u[1]]), Some(500));
        // y[k+1] = 0.95 y[k] + 0.05 (u0 + 2 u1): G_j(z) = 0.05 g_j / (z - 0.95)
        let mut y = vec![0.0; u[0].len()];
        for k in 0..y.len() - 1 {
            y[k + 1] = 0.95 * y[k] + 0.05 * (u[0][k] + 2.0 * u[1][k]);
        }
        // the first period holds the transient (0.95^500 ~ 7e-12 left after it)
        let sp = spectra(&[&u[0], &u[1]], &[&y], 1e-3, 500, 1..4).unwrap();
        let frf = sp.frf();
        assert_eq!(frf.len(), ms.lines[0].len() + ms.lines[1].len());
        for line in &frf {
            let Channel::One(j) = line.channel else { panic!("a disjoint line has one input") };
            let z = C64::from_polar(1.0, std::f64::consts::TAU * line.f_hz * 1e-3);
            let want = C64::new(0.05 * [1.0, 2.0][j], 0.0) / (z - 0.95);
            assert!((line.g[0] - want).norm() < 1e-9 * want.norm(), "{} Hz", line.f_hz);
            assert!(line.sigma[0] < 1e-9 * want.norm());
        }
    }

    #[test]
    fn an_aperiodic_signal_has_no_period() {
        let x: Vec<f64> = (0..1000).map(|k| ((k * k) as f64 * 1e-4).sin()).collect();
        assert_eq!(detect_period(&[&x]), None);
    }
}
