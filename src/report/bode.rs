//! `codesign bode`'s files.

use super::{plot, write as write_file, ReportError};
use crate::analysis::bode::PUBLISHED;
use crate::analysis::frf::{self, Response, ALL, CHANNELS};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// bode.csv and bode.svg; `title` names the plant. `analytic`: (sampled, continuous).
pub fn write(out: &Path, title: &str, sim: &Response, analytic: Option<&(Response, Response)>) -> Result<Vec<PathBuf>, ReportError> {
    let csv_path = out.join("bode.csv");
    write_file(&csv_path, &table(sim, analytic))?;
    let svg_path = out.join("bode.svg");
    write_file(&svg_path, &figure(title, sim, analytic))?;
    Ok(vec![csv_path, svg_path])
}

fn phases(r: &Response, ch: usize, oi: usize) -> Vec<f64> {
    frf::unwrapped_deg(&r.g[ch][oi])
}

fn gains(r: &Response, ch: usize, oi: usize) -> Vec<f64> {
    r.g[ch][oi].iter().map(|g| frf::db(*g)).collect()
}

/// Long format: channel, output, f, then dB and degrees simulated, sampled and continuous.
fn table(sim: &Response, analytic: Option<&(Response, Response)>) -> String {
    let mut csv = String::from(
        "\"channel\",\"output\",\"f_hz\",\"simulated_db\",\"simulated_deg\",\"sampled_db\",\"sampled_deg\",\"continuous_db\",\"continuous_deg\"\n",
    );
    for (ch, cname) in CHANNELS.iter().enumerate() {
        for (oi, oname) in sim.outputs.iter().enumerate() {
            let (gs, ps) = (gains(sim, ch, oi), phases(sim, ch, oi));
            let an = analytic.map(|(s, c)| (gains(s, ch, oi), phases(s, ch, oi), gains(c, ch, oi), phases(c, ch, oi)));
            for (i, f) in sim.f_hz.iter().enumerate() {
                write!(csv, "{cname},{oname},{f:?},{:?},{:?}", gs[i], ps[i]).unwrap();
                match &an {
                    Some((sg, sp, cg, cp)) => writeln!(csv, ",{:?},{:?},{:?},{:?}", sg[i], sp[i], cg[i], cp[i]).unwrap(),
                    None => csv.push_str(",,,,\n"),
                }
            }
        }
    }
    csv
}

/// One curve of the figure, on the panels of output `output`.
struct BodeCurve {
    label: String,
    output: usize,
    db: Vec<f64>,
    deg: Vec<f64>,
    dashed: bool,
}

/// Gain and phase panels per output: fr alone and all four simulated, the analytic ones
/// dashed, the published points on the zddot panels.
fn figure(title: &str, sim: &Response, analytic: Option<&(Response, Response)>) -> String {
    let mut curves = vec![];
    for oi in 0..sim.outputs.len() {
        for (ch, cname) in CHANNELS.iter().enumerate().filter(|(ch, _)| *ch == 0 || *ch == ALL) {
            curves.push(BodeCurve {
                label: format!("{cname} simulated"),
                output: oi,
                db: gains(sim, ch, oi),
                deg: phases(sim, ch, oi),
                dashed: false,
            });
        }
        if let Some((s, c)) = analytic {
            for (label, r) in [("all, sampled analytic", s), ("all, continuous", c)] {
                curves.push(BodeCurve { label: label.into(), output: oi, db: gains(r, ALL, oi), deg: phases(r, ALL, oi), dashed: true });
            }
        }
    }
    let published_db: Vec<(f64, f64)> = PUBLISHED.iter().map(|p| (p.0, p.1)).collect();
    let published_deg: Vec<(f64, f64)> = PUBLISHED.iter().map(|p| (p.0, p.2)).collect();
    let labels: Vec<(String, String)> = sim.outputs.iter().map(|o| (format!("|{o}/u| [dB]"), format!("phase {o}/u [deg]"))).collect();
    let f = &sim.f_hz;
    let mut panels = vec![];
    for (oi, (lg, lp)) in labels.iter().enumerate() {
        let mine: Vec<&BodeCurve> = curves.iter().filter(|c| c.output == oi).collect();
        let of = |y: fn(&BodeCurve) -> &Vec<f64>, published: &Vec<(f64, f64)>| {
            let mut l: Vec<plot::Layer> = mine
                .iter()
                .enumerate()
                .map(|(i, c)| {
                    let pts = f.iter().copied().zip(y(c).iter().copied()).filter(|q| q.0 > 0.0).collect();
                    plot::Layer::new(&c.label, i, pts, if c.dashed { plot::Mark::Dashed } else { plot::Mark::Line })
                })
                .collect();
            if oi == 0 {
                let dots = plot::Mark::Dots { shape: plot::Shape::Circle, hollow: true };
                l.push(plot::Layer::new("published (docs/method.md §2)", 6, published.clone(), dots));
            }
            l
        };
        panels.push(plot::Axes { ylabel: lg.clone(), layers: of(|c| &c.db, &published_db) });
        panels.push(plot::Axes { ylabel: lp.clone(), layers: of(|c| &c.deg, &published_deg) });
    }
    let mut fig = plot::Figure::new(title, "f [Hz]", panels);
    fig.xlog = true;
    plot::svg(&fig)
}
