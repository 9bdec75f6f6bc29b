//! `codesign excite` and `codesign identify`: flags onto the jobs, results printed.

use super::args::{Criterion, ExciteArgs, IdentifyArgs, Layout};
use anyhow::Context;
use codesign::analysis::experiment::Experiment;
use codesign::jobs::excite::{self, ExciteJob};
use codesign::jobs::identify::{self as job, IdentifyJob};
use sysid::multisine::{self, Settings};

pub fn excite(a: ExciteArgs) -> anyhow::Result<()> {
    let layout = match a.layout {
        Layout::Disjoint => multisine::Layout::Disjoint,
        Layout::Random => multisine::Layout::Random,
        Layout::Same => multisine::Layout::Same,
    };
    let settings = Settings {
        inputs: a.inputs.len(),
        fmin: a.fmin,
        fmax: a.fmax,
        period: a.period,
        ts: a.ts,
        amplitude: a.amplitude,
        layout,
        seed: a.seed,
    };
    let plant = a.plant.as_ref().map(|fmu| {
        let e = Experiment {
            fmu: fmu.clone(),
            inputs: a.inputs.clone(),
            outputs: a.outputs.clone(),
            ts: a.ts,
            starts: a.start.clone(),
            interface: a.interface.map(Into::into),
            solver: a.solver.map(Into::into),
        };
        (e, a.snr_db)
    });
    let job = ExciteJob {
        multisine: settings,
        inputs: a.inputs.clone(),
        input_unit: a.input_unit.clone(),
        periods: a.periods as usize,
        plant,
        out: a.out.clone(),
    };
    let r = excite::run(&job).with_context(|| format!("excite {}", a.out.display()))?;
    let ms = &r.multisine;
    // the distinct lines: with --layout random or same every input has all of them
    let mut all: Vec<usize> = ms.lines.iter().flatten().copied().collect();
    all.sort_unstable();
    all.dedup();
    let (lines, lo, hi) = (all.len(), all.first().copied().unwrap_or(0), all.last().copied().unwrap_or(0));
    let df = 1.0 / (ms.period as f64 * ms.ts);
    println!(
        "{} periods of {} s = {} samples every {} s; {} lines from {} to {} Hz ({:?}), crest factor {:.2}",
        a.periods,
        a.period,
        r.samples,
        a.ts,
        lines,
        lo as f64 * df,
        hi as f64 * df,
        a.layout,
        (0..ms.signals.len()).map(|j| ms.crest_factor(j)).fold(0.0, f64::max)
    );
    for (name, rms, sd) in &r.outputs {
        let noise = if *sd > 0.0 { format!(", noise sd {sd:.4e} ({} dB)", a.snr_db.unwrap_or(0.0)) } else { ", no noise".into() };
        println!("  {name}: rms {rms:.4e}{noise}");
    }
    println!("wrote {}", r.file.display());
    Ok(())
}

pub fn identify(a: IdentifyArgs, quiet: bool) -> anyhow::Result<()> {
    let settings = sysid::identify::Settings {
        // the order errors name when it is chosen: the highest tried
        order: a.order.unwrap_or(a.max_order) as usize,
        criterion: match a.criterion {
            Criterion::Oe => sysid::identify::Criterion::OutputError,
            Criterion::Pem => sysid::identify::Criterion::Prediction,
        },
        period: None,
        skip_periods: a.skip_periods as usize,
        validation_fraction: a.validation_fraction,
        feedthrough: a.feedthrough,
        block_rows: a.block_rows.map(|q| q as usize),
        max_iterations: a.max_iterations as usize,
        band: a.band,
    };
    let j = IdentifyJob {
        data: a.data.clone(),
        inputs: a.inputs.clone(),
        outputs: a.outputs.clone(),
        ts: a.ts,
        period: a.period,
        settings,
        choose_from: if a.order.is_some() { vec![] } else { (1..=a.max_order as usize).collect() },
        units: a.units.clone(),
        out: a.out.clone(),
    };
    // a high order takes a while: a bar on a terminal, a line every 5 s in a log
    let mut bars = super::progress::Bars::new(quiet, 5);
    // every error names the data file or the flag already
    let r = job::run(&j, &mut |i, c| {
        bars.phase("prediction-error fit: iteration", a.max_iterations, true);
        bars.at(i as u64, &format!("prediction-error fit: iteration {i}, cost {c:.4e}"));
    })?;
    drop(bars);
    let id = &r.id;
    let order = id.continuous.a.nrows();
    let sv: Vec<String> = id.subspace.singular_values.iter().take(2 * order + 2).map(|v| format!("{v:.3e}")).collect();
    println!(
        "{} samples every {} s, period {} samples, {} excited lines; estimation periods {:?}, validation {:?}",
        r.data.len(),
        r.data.ts,
        id.period,
        id.spectra.lines(),
        id.estimation,
        id.validation
    );
    println!("singular values: {}", sv.join(" "));
    print_scores(&r.scores, order, a.max_order);
    println!("order {}: {} LM iterations, cost per degree of freedom {:.3}", order, id.refined.iterations, id.refined.cost_per_dof);
    for v in sysid::identify::verdict(id, &r.scores, a.max_iterations as usize) {
        println!("verdict: {v}");
    }
    if let Some(p) = &id.predictor {
        let rms: Vec<String> = a.outputs.iter().zip(&p.rms_error).map(|(o, e)| format!("{o} {e:.4e}")).collect();
        println!(
            "prediction error (innovations form): {} iterations, cost {:.4e} -> {:.4e}; one-step error rms {}",
            p.iterations,
            p.cost_start,
            p.cost,
            rms.join(", ")
        );
    }
    for (i, o) in a.outputs.iter().enumerate() {
        let e = &id.frf_error[i];
        let val = id.fit_validation.as_ref().map_or("-".into(), |v| format!("{:.2} %", v[i]));
        println!(
            "  {o}: fit {:.2} % (validation {val}); FRF error {}-{} Hz: rms {:.3} dB, {:.2} deg (largest {:.2} dB, {:.1} deg) on {} lines, normalised {:.2}",
            id.fit_estimation[i], a.band.0, a.band.1, e.rms_db, e.rms_deg, e.db, e.deg, e.lines, e.normalised
        );
    }
    for f in &r.files {
        println!("wrote {}", f.display());
    }
    Ok(())
}

/// The orders tried when the order was chosen, the chosen one marked.
fn print_scores(scores: &[sysid::identify::OrderScore], order: usize, max_order: u64) {
    if scores.is_empty() {
        return;
    }
    println!("order chosen among 1..={max_order}: the least AIC (weighted cost + 2 parameters); --order overrides");
    for sc in scores {
        let mark = if sc.order == order { "  <- chosen" } else { "" };
        match &sc.outcome {
            sysid::identify::Outcome::Fitted { cost_per_dof, aic, .. } => {
                let per_dof = if *cost_per_dof < 1e5 { format!("{cost_per_dof:.4}") } else { format!("{cost_per_dof:.3e}") };
                println!("  order {:>2}: cost per dof {per_dof:>10}, AIC {aic:.6e}{mark}", sc.order)
            }
            sysid::identify::Outcome::Failed(why) => println!("  order {:>2}: no model ({})", sc.order, super::printable(why)),
        }
    }
}
