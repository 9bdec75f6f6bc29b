//! `codesign identify`'s files: the plant file, identify.md (the report), frf.csv (measured
//! against model per line) and figure4.svg (the paper's Figure 4: measured FRF and model).

use super::{plot, write as write_file, ReportError};
use crate::analysis::frf::{db, unwrapped_deg};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use suspension_models::PlantSpec;
use sysid::data::Data;
use sysid::identify::{Identified, OrderScore, Outcome};
use sysid::periodic::{Channel, FrfLine};
use sysid::C64;

fn channel_name(c: Channel, inputs: &[String]) -> String {
    match c {
        Channel::One(j) => inputs[j].clone(),
        Channel::All => "all".into(),
    }
}

/// `deg` moved by whole turns onto the branch nearest `reference`.
fn on_branch(deg: f64, reference: f64) -> f64 {
    deg + 360.0 * ((reference - deg) / 360.0).round()
}

fn write_all(out: &Path, files: &[(&str, String)]) -> Result<Vec<PathBuf>, ReportError> {
    files
        .iter()
        .map(|(name, text)| {
            let p = out.join(name);
            write_file(&p, text)?;
            Ok(p)
        })
        .collect()
}

/// What identify found: the model, every order tried when the order was chosen (else none),
/// and the fit's iteration cap (for the verdict).
#[derive(Clone, Copy)]
pub struct Found<'a> {
    pub id: &'a Identified,
    pub scores: &'a [OrderScore],
    pub max_iterations: usize,
}

pub fn write(
    out: &Path,
    data: &Data,
    inputs: &[String],
    outputs: &[String],
    found: &Found,
    plant: &PlantSpec,
) -> Result<Vec<PathBuf>, ReportError> {
    let Found { id, scores, max_iterations } = *found;
    write_all(
        out,
        &[
            ("plant.json", plant.to_json()),
            ("identify.md", markdown(data, inputs, outputs, id, scores, max_iterations)),
            ("frf.csv", table(inputs, outputs, id)),
            ("figure4.svg", figure(data, inputs, outputs, id)),
        ],
    )
}

fn table(inputs: &[String], outputs: &[String], id: &Identified) -> String {
    let mut s = String::from("\"f_hz\",\"input\",\"output\",\"measured_db\",\"measured_deg\",\"sigma_db\",\"model_db\",\"model_deg\"\n");
    for line in &id.frf {
        let model = id.model.frf(line.f_hz).expect("a stable model has no pole on the unit circle");
        for (i, o) in outputs.iter().enumerate() {
            let (g, m) = (line.g[i], line.channel.response(&model, i));
            // the measurement's standard deviation as a dB offset from its gain
            let sigma_db = db(C64::new(g.norm() + line.sigma[i], 0.0)) - db(g);
            let (gd, md) = (g.arg().to_degrees(), m.arg().to_degrees());
            let md = on_branch(md, gd);
            writeln!(
                s,
                "{:?},{},{o},{:?},{:?},{:?},{:?},{:?}",
                line.f_hz,
                channel_name(line.channel, inputs),
                db(g),
                gd,
                sigma_db,
                db(m),
                md
            )
            .unwrap();
        }
    }
    s
}

fn markdown(data: &Data, inputs: &[String], outputs: &[String], id: &Identified, scores: &[OrderScore], max_iterations: usize) -> String {
    let sp = &id.spectra;
    let mut s = String::new();
    let unit = |n: &String| {
        let u = data.unit(n);
        if u.is_empty() {
            n.clone()
        } else {
            format!("{n} [{u}]")
        }
    };
    writeln!(s, "# Identified plant from {}\n", data.path.display()).unwrap();
    writeln!(
        s,
        "- data: {} samples every {} s ({:.1} s); period {} samples ({} s), found or given",
        data.len(),
        data.ts,
        data.len() as f64 * data.ts,
        id.period,
        id.period as f64 * data.ts
    )
    .unwrap();
    writeln!(
        s,
        "- periods: {} left out (transient), estimation {}..{}, validation {}..{} (0-based)",
        id.estimation.start, id.estimation.start, id.estimation.end, id.validation.start, id.validation.end
    )
    .unwrap();
    writeln!(
        s,
        "- inputs: {}; outputs: {}",
        inputs.iter().map(unit).collect::<Vec<_>>().join(", "),
        outputs.iter().map(unit).collect::<Vec<_>>().join(", ")
    )
    .unwrap();
    let (f0, f1) = (sp.f_hz.first().copied().unwrap_or(0.0), sp.f_hz.last().copied().unwrap_or(0.0));
    let mut lines: Vec<usize> = id.frf.iter().map(|l| l.line).collect();
    lines.dedup();
    writeln!(
        s,
        "- excited lines: {} from {f0} to {f1} Hz; the measured FRF on {} of them, {} values of input and line (a line one input excites alone: Y / U; every input the same signal: the response to all; several inputs with their own phases: the local polynomial method over {} neighbouring lines)",
        sp.lines(),
        lines.len(),
        id.frf.len(),
        sysid::periodic::local_polynomial_window(sp.m())
    )
    .unwrap();
    let n = id.continuous.a.nrows();
    s.push_str(&orders(outputs, n, scores));
    writeln!(s, "\n## Order\n\nOrder {n}. Singular values of the subspace step ({} block rows), largest first; a gap after the n-th suggests order n:\n", id.subspace.q).unwrap();
    writeln!(s, "| index | singular value | relative to the first |\n|---|---|---|").unwrap();
    let first = id.subspace.singular_values.first().copied().unwrap_or(1.0);
    for (k, v) in id.subspace.singular_values.iter().take(2 * n + 4).enumerate() {
        let mark = if k + 1 == n { " (order)" } else { "" };
        writeln!(s, "| {}{mark} | {v:.4e} | {:.2e} |", k + 1, v / first).unwrap();
    }
    s.push_str(&fit(outputs, id));
    for v in sysid::identify::verdict(id, scores, max_iterations) {
        writeln!(s, "\n**Verdict:** {v}.").unwrap();
    }
    s.push_str(&poles(id));
    writeln!(
        s,
        "\nFiles: plant.json (the model: `codesign fmu build --plant plant.json`, or `--plant-file plant.json`), frf.csv, figure4.svg."
    )
    .unwrap();
    s
}

/// The orders tried and the one chosen, when the order was not given.
fn orders(outputs: &[String], chosen: usize, scores: &[OrderScore]) -> String {
    let mut s = String::new();
    if scores.is_empty() {
        return s;
    }
    writeln!(s, "\n## Choice of order\n\nOrder {chosen}, of {} tried: the least Akaike criterion, the weighted cost plus twice the parameters (the cost falls by about one per parameter once only noise is left; `--order` overrides).\n", scores.len()).unwrap();
    writeln!(s, "| order | parameters | cost per dof | AIC | validation fit [%] ({}) |\n|---|---|---|---|---|", outputs.join(", "))
        .unwrap();
    for sc in scores {
        let mark = if sc.order == chosen { " (chosen)" } else { "" };
        match &sc.outcome {
            Outcome::Fitted { cost_per_dof, aic, fit_validation, .. } => {
                let fits =
                    fit_validation.as_ref().map_or("-".into(), |v| v.iter().map(|f| format!("{f:.2}")).collect::<Vec<_>>().join(", "));
                writeln!(s, "| {}{mark} | {} | {cost_per_dof:.4} | {aic:.6e} | {fits} |", sc.order, sc.parameters).unwrap();
            }
            Outcome::Failed(why) => writeln!(s, "| {} | {} | no model: {} | | |", sc.order, sc.parameters, why.replace('|', "/")).unwrap(),
        }
    }
    s
}

/// The refinement and how well the model fits, per output.
fn fit(outputs: &[String], id: &Identified) -> String {
    let mut s = String::new();
    let r = &id.refined;
    writeln!(s, "\n## Fit\n\nPrediction-error refinement (output error, weighted by each line's noise): {} Levenberg-Marquardt iterations, cost {:.4e} -> {:.4e}; cost per degree of freedom {:.3} (about 1 when only noise is left).\n", r.iterations, r.cost_start, r.cost, r.cost_per_dof).unwrap();
    if let Some(p) = &id.predictor {
        let k: Vec<String> = p.k.row_iter().map(|r| r.iter().map(|v| format!("{v:.4e}")).collect::<Vec<_>>().join(" ")).collect();
        writeln!(s, "Then the time-domain prediction-error fit of the innovations form: {} iterations, weighted cost {:.4e} -> {:.4e}; one-step prediction error rms {}; Kalman gain K (rows) [{}].\n", p.iterations, p.cost_start, p.cost, outputs.iter().zip(&p.rms_error).map(|(o, e)| format!("{o} {e:.4e}")).collect::<Vec<_>>().join(", "), k.join("; ")).unwrap();
    }
    writeln!(s, "| output | fit estimation [%] | fit validation [%] | FRF error rms [dB] | rms [deg] | largest [dB] | largest [deg] | lines used (of the band) | normalised error |\n|---|---|---|---|---|---|---|---|---|").unwrap();
    for (i, o) in outputs.iter().enumerate() {
        let e = &id.frf_error[i];
        let val = id.fit_validation.as_ref().map_or("-".into(), |v| format!("{:.2}", v[i]));
        writeln!(
            s,
            "| {o} | {:.2} | {val} | {:.3} | {:.2} | {:.3} | {:.2} | {} ({}) | {:.2} |",
            id.fit_estimation[i],
            e.rms_db,
            e.rms_deg,
            e.db,
            e.deg,
            e.lines,
            e.lines + e.noisy,
            e.normalised
        )
        .unwrap();
    }
    writeln!(s, "\nFit: 100 (1 - |y - y_model| / |y - mean y|) in the time domain, the model simulated from rest over the whole record. FRF error: the rms and the largest difference from the measured FRF over the band, on the lines measured to better than 20 dB (noise below a tenth of |G|); normalised error: the rms of |model - measured| / the measurement's standard deviation over every line of the band.").unwrap();
    s
}

/// The continuous model's poles, one per complex pair, slowest first.
fn poles(id: &Identified) -> String {
    let mut s =
        String::from("\n## Continuous-time poles (zero-order-hold equivalent)\n\n| f [Hz] | damping | real part [1/s] |\n|---|---|---|\n");
    let mut poles: Vec<C64> = id.continuous.poles().into_iter().filter(|p| p.im >= 0.0).collect();
    poles.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
    for p in poles {
        writeln!(s, "| {:.3} | {:.3} | {:.3} |", p.norm() / std::f64::consts::TAU, -p.re / p.norm().max(1e-300), p.re).unwrap();
    }
    s
}

/// Gain and phase per output: the measured FRF as markers (one colour per input), the model
/// as lines on a dense grid, over the excited band.
/// Markers per channel and panel at most: the lines of a 10 s period from 0.1 to 200 Hz are
/// 2000, one per input on each with random phases, and drawn all they make a file of
/// megabytes whose markers hide each other.
const MARKERS: usize = 150;

/// At most one line per log-spaced frequency bin of [`MARKERS`] over [lo, hi] (the first of
/// each): as many markers per decade everywhere, the few low-frequency lines all kept.
fn thinned(lines: Vec<&FrfLine>, lo: f64, hi: f64) -> Vec<&FrfLine> {
    let (a, b) = (lo.max(1e-300).log10(), hi.max(lo * 1.0001).log10());
    let bin = |f: f64| (((f.log10() - a) / (b - a)) * MARKERS as f64).floor() as i64;
    let mut last = i64::MIN;
    lines
        .into_iter()
        .filter(|l| {
            let k = bin(l.f_hz);
            let new = k != last;
            last = k;
            new
        })
        .collect()
}

fn figure(data: &Data, inputs: &[String], outputs: &[String], id: &Identified) -> String {
    let sp = &id.spectra;
    let (lo, hi) = (sp.f_hz.first().copied().unwrap_or(0.1), sp.f_hz.last().copied().unwrap_or(100.0));
    let dense = crate::analysis::frf::dense(lo, hi);
    let mut channels: Vec<Channel> = id.frf.iter().map(|l| l.channel).collect();
    channels.sort_by_key(|c| match c {
        Channel::One(j) => *j,
        Channel::All => usize::MAX,
    });
    channels.dedup();
    let model: Vec<nalgebra::DMatrix<C64>> = dense.iter().map(|&f| id.model.frf(f).expect("stable")).collect();
    let mut panels = vec![];
    for (i, o) in outputs.iter().enumerate() {
        let unit = data.unit(o);
        let per = |ch: Channel| -> Vec<C64> { model.iter().map(|g| ch.response(g, i)).collect() };
        let (mut gain, mut phase) = (vec![], vec![]);
        for (c, &ch) in channels.iter().enumerate() {
            let name = channel_name(ch, inputs);
            // lines whose response is not three times their noise show mostly the noise
            let lines: Vec<&FrfLine> = id.frf.iter().filter(|l| l.channel == ch && l.above_noise(i, &id.weights[l.line], 3.0)).collect();
            let lines = thinned(lines, lo, hi);
            let m = per(ch);
            let model_deg = unwrapped_deg(&m);
            // a measured phase is drawn on the model's branch at its frequency: unwrapping
            // measured points along frequency would follow their noise
            let branch = |f: f64| model_deg[dense.partition_point(|x| *x < f).min(dense.len() - 1)];
            let f: Vec<f64> = lines.iter().map(|l| l.f_hz).collect();
            let g: Vec<f64> = lines.iter().map(|l| db(l.g[i])).collect();
            let ph: Vec<f64> = lines.iter().map(|l| on_branch(l.g[i].arg().to_degrees(), branch(l.f_hz))).collect();
            let dots = plot::Mark::Dots { shape: plot::Shape::Circle, hollow: true };
            gain.push(plot::Layer::series(&format!("{name} measured"), c, &f, &g, dots));
            phase.push(plot::Layer::series(&format!("{name} measured"), c, &f, &ph, dots));
            gain.push(plot::Layer::series(
                &format!("{name} model"),
                c,
                &dense,
                &m.iter().map(|v| db(*v)).collect::<Vec<_>>(),
                plot::Mark::Line,
            ));
            phase.push(plot::Layer::series(&format!("{name} model"), c, &dense, &model_deg, plot::Mark::Line));
        }
        // the inputs' own unit when they share one (the actuators' Nm)
        let input_unit = data.unit(&inputs[0]);
        let shared = inputs.iter().all(|n| data.unit(n) == input_unit) && !input_unit.is_empty();
        let per_unit = match (unit.is_empty(), shared) {
            (true, _) => String::new(),
            (false, true) => format!(" ({unit} per {input_unit})"),
            (false, false) => format!(" ({unit} per input unit)"),
        };
        panels.push(plot::Axes { ylabel: format!("|{o}/u| [dB]{per_unit}"), layers: gain });
        panels.push(plot::Axes { ylabel: format!("phase {o}/u [deg]"), layers: phase });
    }
    let title = format!(
        "measured FRF (lines above the noise; at most {MARKERS} log-spaced per input drawn, frf.csv has them all) and identified model (order {}), {}",
        id.continuous.a.nrows(),
        data.path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
    );
    let mut fig = plot::Figure::new(&title, "f [Hz]", panels);
    fig.xlog = true;
    plot::svg(&fig)
}
