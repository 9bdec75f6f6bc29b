//! The whole chain on one periodic experiment: period, spectra and FRF, subspace estimate,
//! prediction-error refinement, the continuous model, and how well it fits.

use crate::fit::{refine, Refined};
use crate::pem::Predictor;
use crate::periodic::{detect_period, spectra, FrfLine, Spectra};
use crate::subspace::{estimate, Estimate, Problem};
use crate::{Continuous, IdError};
use nalgebra::{DMatrix, DVector};
use std::ops::Range;

/// The criterion the model is refined on after the subspace step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Criterion {
    /// output error on the periodic spectra, each line weighted by its noise (white noise
    /// per line: the maximum-likelihood fit of periodic data)
    OutputError,
    /// that, then the one-step prediction error of the innovations form in the time domain
    /// (a Kalman gain K for coloured noise)
    Prediction,
}

#[derive(Clone, Debug)]
pub struct Settings {
    pub order: usize,
    pub criterion: Criterion,
    /// samples per period; None: found from the inputs
    pub period: Option<usize>,
    /// leading periods left out (the transient)
    pub skip_periods: usize,
    /// share of the remaining periods kept for validation (the last ones)
    pub validation_fraction: f64,
    pub feedthrough: bool,
    /// block rows of the subspace step [default: 2 order + 2]
    pub block_rows: Option<usize>,
    pub max_iterations: usize,
    /// the band [Hz] of the FRF error
    pub band: (f64, f64),
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            order: 4,
            criterion: Criterion::OutputError,
            period: None,
            skip_periods: 1,
            validation_fraction: 0.2,
            feedthrough: false,
            block_rows: None,
            max_iterations: 100,
            band: (1.0, 100.0),
        }
    }
}

/// The largest gain [dB] and phase [deg] difference of the model from the measured FRF on
/// the lines measured to better than 20 dB (noise standard deviation below a tenth of |G|).
#[derive(Clone, Copy, Debug, Default)]
pub struct FrfError {
    pub db: f64,
    pub deg: f64,
    /// the rms of the differences over those lines
    pub rms_db: f64,
    pub rms_deg: f64,
    pub lines: usize,
    /// lines of the band left out as noise
    pub noisy: usize,
    /// rms over every line of the band of |model - measured| / its standard deviation: about
    /// 1 when the model is within the noise (0 when the data have no noise estimate)
    pub normalised: f64,
}

/// The identified model and everything that shows how good it is.
#[derive(Clone, Debug)]
pub struct Identified {
    pub period: usize,
    pub estimation: Range<usize>,
    pub validation: Range<usize>,
    /// spectra of the estimation periods
    pub spectra: Spectra,
    /// the non-parametric FRF of the estimation periods
    pub frf: Vec<FrfLine>,
    pub subspace: Estimate,
    /// the frequency-domain output-error fit
    pub refined: Refined,
    /// the time-domain prediction-error fit, with `Criterion::Prediction`
    pub predictor: Option<Predictor>,
    /// the model identified: the last fit's
    pub model: crate::Discrete,
    pub continuous: Continuous,
    /// fit [%] per output on the estimation and the validation periods (time domain)
    pub fit_estimation: Vec<f64>,
    pub fit_validation: Option<Vec<f64>>,
    /// per output: the model against the non-parametric FRF in the band
    pub frf_error: Vec<FrfError>,
    /// per line and output: 1 / the noise's standard deviation ([`noise_weights`]), the
    /// weights of the fit
    pub weights: Vec<DVector<f64>>,
    /// when the model has fewer states than the order asked for, why
    pub reduced: Option<Reduction>,
}

fn setting(setting: &'static str, value: impl ToString, why: String) -> IdError {
    IdError::Setting { setting, value: value.to_string(), why }
}

/// Per line and output: 1 / the noise standard deviation, smoothed over 11 neighbouring
/// lines (the noise spectrum is smooth; a few periods give a noisy variance per line), and
/// floored at a tenth of the output's median so that no line dominates.
pub fn noise_weights(sp: &Spectra) -> Vec<DVector<f64>> {
    let (lines, p) = (sp.lines(), sp.p());
    let mut w = vec![DVector::<f64>::zeros(p); lines];
    for i in 0..p {
        let var: Vec<f64> = sp.y_var.iter().map(|v| v[i]).collect();
        let smooth: Vec<f64> = (0..lines)
            .map(|l| {
                let (lo, hi) = (l.saturating_sub(5), (l + 6).min(lines));
                var[lo..hi].iter().sum::<f64>() / (hi - lo) as f64
            })
            .collect();
        let mut sorted: Vec<f64> = smooth.iter().map(|v| v.sqrt()).collect();
        sorted.sort_by(f64::total_cmp);
        let peak = sp.y.iter().fold(0.0f64, |a, y| a.max(y[i].norm()));
        let floor = (0.1 * sorted[lines / 2]).max(1e-12 * peak).max(1e-300);
        for l in 0..lines {
            w[l][i] = 1.0 / smooth[l].sqrt().max(floor);
        }
    }
    w
}

/// Refuses inputs that do not excite m independent directions over the lines.
fn check_directions(sp: &Spectra, names: &[String]) -> Result<(), IdError> {
    let m = sp.m();
    // the Hermitian sum of U U^H as a real symmetric matrix of twice the size
    let mut h = DMatrix::<f64>::zeros(2 * m, 2 * m);
    for u in &sp.u {
        for a in 0..m {
            for b in 0..m {
                let v = u[a] * u[b].conj();
                h[(a, b)] += v.re;
                h[(a + m, b + m)] += v.re;
                h[(a, b + m)] -= v.im;
                h[(a + m, b)] += v.im;
            }
        }
    }
    // capped like the SVDs (nalgebra's own default has no limit); not converging reads as NaN
    let ev = h.try_symmetric_eigen(f64::EPSILON, 100_000).map_or_else(|| nalgebra::DVector::from_element(1, f64::NAN), |e| e.eigenvalues);
    let (lo, hi) = (ev.min(), ev.max());
    if lo.is_nan() || lo <= 1e-10 * hi {
        return Err(IdError::Collinear {
            inputs: names.join(", "),
            why: format!("the weakest direction has {:.1e} of the strongest's power", lo / hi),
        });
    }
    Ok(())
}

/// The period (given or found) and the estimation and validation periods.
fn split(inputs: &[&[f64]], s: &Settings) -> Result<(usize, Range<usize>, Range<usize>), IdError> {
    let len = inputs.first().map_or(0, |c| c.len());
    let period = match s.period {
        Some(p) => p,
        None => detect_period(inputs).ok_or_else(|| {
            let why = format!("the inputs do not repeat within half the record ({len} samples); give the excitation's period, or a record of two periods or more");
            setting("--period", "auto", why)
        })?,
    };
    let whole = len / period.max(1);
    if period < 2 || whole < s.skip_periods + 1 {
        let why = format!(
            "{len} samples hold {whole} whole periods of {period} samples; {} are needed ({} left out as the transient, one to estimate on)",
            s.skip_periods + 1,
            s.skip_periods
        );
        return Err(IdError::TooShort { order: s.order, why });
    }
    let usable = whole - s.skip_periods;
    let n_val = if usable > 1 { ((usable as f64 * s.validation_fraction).round() as usize).min(usable - 1) } else { 0 };
    Ok((period, s.skip_periods..whole - n_val, whole - n_val..whole))
}

/// The model against the non-parametric FRF, per output, on the lines in `band`.
fn frf_errors(
    model: &crate::Discrete,
    sp: &Spectra,
    weights: &[DVector<f64>],
    frf: &[FrfLine],
    band: (f64, f64),
) -> Result<Vec<FrfError>, IdError> {
    let in_band: Vec<&FrfLine> = frf.iter().filter(|l| l.f_hz >= band.0 && l.f_hz <= band.1).collect();
    let mut errors = vec![FrfError::default(); sp.p()];
    for line in &in_band {
        let g = model.frf(line.f_hz).ok_or(IdError::Numerical { step: "the model's FRF", why: "a pole on the unit circle".into() })?;
        for (i, e) in errors.iter_mut().enumerate() {
            let (mdl, meas) = (line.channel.response(&g, i), line.g[i]);
            if line.sigma[i] > 0.0 {
                e.normalised += ((mdl - meas).norm() / line.sigma[i]).powi(2);
            }
            // a line whose measurement is mostly noise says nothing about the model there (the
            // smoothed noise level: one line's own variance from a few periods is too rough)
            if !line.above_noise(i, &weights[line.line], 10.0) {
                e.noisy += 1;
                continue;
            }
            e.lines += 1;
            let (ddb, ddeg) = ((20.0 * (mdl.norm() / meas.norm()).log10()).abs(), (mdl / meas).arg().to_degrees().abs());
            (e.db, e.deg) = (e.db.max(ddb), e.deg.max(ddeg));
            (e.rms_db, e.rms_deg) = (e.rms_db + ddb * ddb, e.rms_deg + ddeg * ddeg);
        }
    }
    for e in errors.iter_mut() {
        e.normalised = (e.normalised / (e.lines + e.noisy).max(1) as f64).sqrt();
        e.rms_db = (e.rms_db / e.lines.max(1) as f64).sqrt();
        e.rms_deg = (e.rms_deg / e.lines.max(1) as f64).sqrt();
    }
    Ok(errors)
}

/// The experiment's spectra and noise weights, shared by every order tried on it.
struct Prepared {
    period: usize,
    estimation: Range<usize>,
    validation: Range<usize>,
    spectra: Spectra,
    weights: Vec<DVector<f64>>,
}

fn prepare(inputs: &[&[f64]], outputs: &[&[f64]], names: &[String], ts: f64, s: &Settings) -> Result<Prepared, IdError> {
    if !(0.0..1.0).contains(&s.validation_fraction) {
        return Err(setting("--validation-fraction", s.validation_fraction, "must be in [0, 1)".into()));
    }
    let (period, estimation, validation) = split(inputs, s)?;
    let spectra = spectra(inputs, outputs, ts, period, estimation.clone())?;
    check_directions(&spectra, names)?;
    let weights = noise_weights(&spectra);
    Ok(Prepared { period, estimation, validation, spectra, weights })
}

/// The parameters of an order-`n` model of `sp`'s channels (B, C and D where estimated; A's
/// n^2 less the n^2 of the state basis).
fn parameters(sp: &Spectra, n: usize, feedthrough: bool) -> usize {
    n * (sp.m() + sp.p()) + if feedthrough { sp.m() * sp.p() } else { 0 }
}

/// Identifies an order-`s.order` model of `outputs` driven by `inputs` (named for messages).
/// `progress(iteration, cost)` is called after each step of the refinement.
pub fn identify(
    inputs: &[&[f64]],
    outputs: &[&[f64]],
    names: &[String],
    ts: f64,
    s: &Settings,
    progress: &mut dyn FnMut(usize, f64),
) -> Result<Identified, IdError> {
    if s.order == 0 {
        return Err(setting("--order", 0, "must be at least 1".into()));
    }
    let p = prepare(inputs, outputs, names, ts, s)?;
    fit_order(&p, inputs, outputs, s, progress)
}

/// One order tried by [`identify_best`].
#[derive(Clone, Debug)]
pub struct OrderScore {
    pub order: usize,
    pub parameters: usize,
    pub outcome: Outcome,
}

#[derive(Clone, Debug)]
pub enum Outcome {
    Fitted {
        /// the weighted output-error cost and that per degree of freedom
        cost: f64,
        cost_per_dof: f64,
        /// Akaike's criterion for a fit weighted by the measured noise: cost + 2 parameters
        aic: f64,
        /// the time-domain fit [%] per output on the validation periods
        fit_validation: Option<Vec<f64>>,
    },
    /// the order gave no model (the message says why)
    Failed(String),
}

/// Every order in `orders` fitted to the same experiment, and the one chosen: the least
/// Akaike criterion, the weighted cost plus twice the parameters. The cost is a sum of squares
/// each divided by its measured noise variance, so it falls by about one per parameter once
/// only noise is left: the criterion then rises, and an order that explains no more than
/// noise is not chosen. Errors when no order gives a model (the last order's reason).
pub fn identify_best(
    inputs: &[&[f64]],
    outputs: &[&[f64]],
    names: &[String],
    ts: f64,
    s: &Settings,
    orders: &[usize],
    progress: &mut dyn FnMut(usize, f64),
) -> Result<(Identified, Vec<OrderScore>), IdError> {
    let p = prepare(inputs, outputs, names, ts, s)?;
    let mut scores = vec![];
    let mut best: Option<(f64, Identified)> = None;
    let mut last_error = None;
    for &order in orders.iter().filter(|&&n| n > 0) {
        let parameters = parameters(&p.spectra, order, s.feedthrough);
        let outcome = match fit_order(&p, inputs, outputs, &Settings { order, ..s.clone() }, progress) {
            Ok(id) => {
                let aic = id.refined.cost + 2.0 * parameters as f64;
                let outcome = Outcome::Fitted {
                    cost: id.refined.cost,
                    cost_per_dof: id.refined.cost_per_dof,
                    aic,
                    fit_validation: id.fit_validation.clone(),
                };
                if best.as_ref().is_none_or(|(b, _)| aic < *b) {
                    best = Some((aic, id));
                }
                outcome
            }
            Err(e) => {
                let why = e.to_string();
                last_error = Some(e);
                Outcome::Failed(why)
            }
        };
        scores.push(OrderScore { order, parameters, outcome });
    }
    match (best, last_error) {
        (Some((_, id)), _) => Ok((id, scores)),
        (None, Some(e)) => Err(e),
        (None, None) => Err(setting("--order", "none", "no order to try".into())),
    }
}

/// The highest order tried when the order is chosen and no other is asked for.
pub const MAX_ORDER: usize = 10;

/// Cost per degree of freedom up to which what a model leaves is taken for noise (noise
/// alone gives about 1; a few thousand lines put its spread well below this).
pub const NOISE_ONLY: f64 = 1.2;

/// The identification's verdict in words: whether only noise is left, and if not, what the
/// rest may be; whether the fit stopped at its iteration cap. `scores`: every order tried
/// when the order was chosen (empty when it was given).
pub fn verdict(id: &Identified, scores: &[OrderScore], max_iterations: usize) -> Vec<String> {
    let mut out = vec![];
    if let Some(r) = &id.reduced {
        out.push(format!(
            "order {}'s model has a discrete pole at {:.4}, real and not positive (no continuous model holds it: a spare state of the fit): reduced to order {} by balanced truncation (the dropped states' Hankel singular values sum to {:.1e} of the largest)",
            r.from, r.pole, r.to, r.dropped
        ));
    }
    let r = &id.refined;
    if max_iterations > 0 && r.iterations >= max_iterations {
        out.push(format!(
            "the fit stopped at its iteration cap ({max_iterations}) before converging: more iterations may improve the model"
        ));
    }
    let least = scores
        .iter()
        .filter_map(|s| match s.outcome {
            Outcome::Fitted { cost_per_dof, .. } => Some((s.order, cost_per_dof)),
            Outcome::Failed(_) => None,
        })
        .fold(None, |a: Option<(usize, f64)>, b| if a.is_none_or(|a| b.1 < a.1) { Some(b) } else { a });
    out.push(if r.cost_per_dof <= NOISE_ONLY {
        format!("only noise left: the model explains the data to their measured noise (cost per degree of freedom {:.3}, noise alone about 1)", r.cost_per_dof)
    } else if let Some((order, best)) = least.filter(|l| l.1 > NOISE_ONLY) {
        format!(
            "NOT explained by a linear time-invariant model at any order tried (1 to {}; the least cost per degree of freedom {best:.3}, at order {order}, where noise alone gives about 1): a nonlinearity, a plant that changes during the record, or noise that differs between periods; the model is the best linear approximation at this excitation",
            scores.iter().map(|s| s.order).max().unwrap_or(order)
        )
    } else {
        format!("more than noise left (cost per degree of freedom {:.3}, noise alone about 1): too low an order (let the order be chosen), a nonlinearity, or noise that differs between periods", r.cost_per_dof)
    });
    out
}

/// The chain from the subspace step on, for the order `s.order`.
fn fit_order(
    p: &Prepared,
    inputs: &[&[f64]],
    outputs: &[&[f64]],
    s: &Settings,
    progress: &mut dyn FnMut(usize, f64),
) -> Result<Identified, IdError> {
    let Prepared { period, estimation, validation, spectra: sp, weights } = p;
    let (period, estimation, validation) = (*period, estimation.clone(), validation.clone());
    let pb = Problem { spectra: sp, weights, feedthrough: s.feedthrough };
    let params = parameters(sp, s.order, s.feedthrough);
    if 2 * sp.lines() * sp.p() <= params {
        let why = format!("{} excited lines give {} equations for {params} parameters", sp.lines(), 2 * sp.lines() * sp.p());
        return Err(IdError::TooShort { order: s.order, why });
    }
    let q = s.block_rows.unwrap_or(2 * s.order + 2);
    let sub = estimate(&pb, s.order, q)?;
    let refined = refine(&pb, &sub.model, s.max_iterations, progress)?;
    let predictor = match s.criterion {
        Criterion::OutputError => None,
        Criterion::Prediction => {
            let span = estimation.start * period..estimation.end * period;
            Some(crate::pem::refine(&refined.model, inputs, outputs, span, s.feedthrough, s.max_iterations, progress)?)
        }
    };
    let model = predictor.as_ref().map_or_else(|| refined.model.clone(), |p| p.model.clone());
    let (model, reduced) = holdable(model);
    // in its balanced basis where it has one: the fit's own basis may scale states by 1e11
    let continuous = crate::d2c::d2c(&model)?;
    let continuous = crate::balance::balanced(&continuous).unwrap_or(continuous);
    let sim = model.simulate(inputs);
    let fit_on = |r: &Range<usize>| -> Vec<f64> {
        let span = r.start * period..r.end * period;
        outputs.iter().zip(&sim).map(|(y, yh)| crate::model::fit_percent(&y[span.clone()], &yh[span.clone()])).collect()
    };
    let frf = sp.frf();
    let frf_error = frf_errors(&model, sp, weights, &frf, s.band)?;
    Ok(Identified {
        period,
        fit_estimation: fit_on(&estimation),
        fit_validation: (!validation.is_empty()).then(|| fit_on(&validation)),
        estimation,
        validation,
        weights: weights.clone(),
        frf,
        spectra: sp.clone(),
        subspace: sub,
        refined,
        predictor,
        model,
        continuous,
        frf_error,
        reduced,
    })
}

/// Why an identified model has fewer states than asked for.
#[derive(Clone, Debug)]
pub struct Reduction {
    pub from: usize,
    pub to: usize,
    /// the real, non-positive discrete pole no continuous model holds
    pub pole: f64,
    /// the dropped states' Hankel singular values, summed, over the largest
    pub dropped: f64,
}

/// Balanced truncation may drop states whose Hankel singular values sum to this share of the
/// largest: a mode that weak is a fit's spare state, not the plant's.
const WEAK: f64 = 1e-2;

/// `model`, or, when it has a real non-positive discrete pole (an order above the minimal
/// one often puts its spare state there, and no continuous model holds it), its balanced
/// truncation to the largest order a continuous model holds, when the states dropped are weak
/// ([`WEAK`]); else `model` as it is, for the conversion to say why not.
fn holdable(model: crate::Discrete) -> (crate::Discrete, Option<Reduction>) {
    use crate::d2c::unholdable_pole;
    let Some(pole) = unholdable_pole(&model) else { return (model, None) };
    let Some((bal, hsv)) = crate::balance::balanced_discrete(&model) else { return (model, None) };
    let n = model.a.nrows();
    for k in (1..n).rev() {
        let dropped = hsv[k..].iter().sum::<f64>() / hsv[0];
        if dropped > WEAK {
            break;
        }
        let t = crate::balance::truncated(&bal, k);
        if unholdable_pole(&t).is_none() {
            return (t, Some(Reduction { from: n, to: k, pole: pole.re, dropped }));
        }
    }
    (model, None)
}
