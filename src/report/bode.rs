//! `codesign bode`'s files.

use super::{plot, write as write_file, ReportError};
use crate::analysis::bode::PUBLISHED;
use crate::analysis::frf::{self, Response, CHANNELS};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// bode.csv (long format: channel, output, f, simulated / sampled / continuous dB and deg) and
/// bode.svg (log-f Bode plot with the published points); `title` names the plant.
pub fn write(out: &Path, title: &str, sim: &Response, analytic: Option<&(Response, Response)>) -> Result<Vec<PathBuf>, ReportError> {
    let mut csv = String::from("\"channel\",\"output\",\"f_hz\",\"simulated_db\",\"simulated_deg\",\"sampled_db\",\"sampled_deg\",\"continuous_db\",\"continuous_deg\"\n");
    let phases = |r: &Response, ch: usize, oi: usize| frf::unwrapped_deg(&r.g[ch][oi]);
    for (ch, cname) in CHANNELS.iter().enumerate() {
        for (oi, oname) in sim.outputs.iter().enumerate() {
            let ps = phases(sim, ch, oi);
            let pa = analytic.map(|(s, c)| (phases(s, ch, oi), phases(c, ch, oi)));
            for (i, f) in sim.f_hz.iter().enumerate() {
                write!(csv, "{cname},{oname},{f:?},{:?},{:?}", frf::db(sim.g[ch][oi][i]), ps[i]).unwrap();
                match (&pa, analytic) {
                    (Some((s, c)), Some((rs, rc))) => writeln!(csv, ",{:?},{:?},{:?},{:?}", frf::db(rs.g[ch][oi][i]), s[i], frf::db(rc.g[ch][oi][i]), c[i]).unwrap(),
                    _ => csv.push_str(",,,,\n"),
                }
            }
        }
    }
    let csv_path = out.join("bode.csv");
    write_file(&csv_path, &csv)?;

    let f = &sim.f_hz;
    let mut curves: Vec<(String, usize, Vec<f64>, Vec<f64>, bool)> = vec![];
    for oi in 0..sim.outputs.len() {
        for (ch, cname) in CHANNELS.iter().enumerate() {
            if ch == 0 || ch == frf::ALL {
                curves.push((format!("{cname} simulated"), oi, sim.g[ch][oi].iter().map(|g| frf::db(*g)).collect(), phases(sim, ch, oi), false));
            }
        }
        if let Some((s, c)) = analytic {
            curves.push(("all, sampled analytic".into(), oi, s.g[frf::ALL][oi].iter().map(|g| frf::db(*g)).collect(), phases(s, frf::ALL, oi), true));
            curves.push(("all, continuous".into(), oi, c.g[frf::ALL][oi].iter().map(|g| frf::db(*g)).collect(), phases(c, frf::ALL, oi), true));
        }
    }
    let published_db: Vec<(f64, f64)> = PUBLISHED.iter().map(|p| (p.0, p.1)).collect();
    let published_deg: Vec<(f64, f64)> = PUBLISHED.iter().map(|p| (p.0, p.2)).collect();
    let mut panels = vec![];
    let labels: Vec<(String, String)> = sim.outputs.iter().map(|o| (format!("|{o}/u| [dB]"), format!("phase {o}/u [deg]"))).collect();
    for (oi, (lg, lp)) in labels.iter().enumerate() {
        let mine: Vec<&(String, usize, Vec<f64>, Vec<f64>, bool)> = curves.iter().filter(|c| c.1 == oi).collect();
        let mk = |pts: &Vec<(f64, f64)>| if oi == 0 { vec![("published (method.md §2)", pts.clone())] } else { vec![] };
        panels.push(plot::XyPanel { ylabel: lg, curves: mine.iter().map(|c| plot::Curve { label: &c.0, x: f, y: &c.2, dash: c.4 }).collect(), markers: mk(&published_db) });
        panels.push(plot::XyPanel { ylabel: lp, curves: mine.iter().map(|c| plot::Curve { label: &c.0, x: f, y: &c.3, dash: c.4 }).collect(), markers: mk(&published_deg) });
    }
    let svg_path = out.join("bode.svg");
    write_file(&svg_path, &plot::logx(title, "f [Hz]", &panels))?;
    Ok(vec![csv_path, svg_path])
}
