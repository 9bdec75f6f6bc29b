//! `codesign bode`: the frequency response of a plant FMU from each actuator input and from
//! all four together, to zddot and z; simulated for any plant, analytic as well when the FMU
//! is one of ours (it carries its matrices in `resources/plant.json`). CSV + SVG with the
//! published points of method.md §2, and the phase-margin gains from the response.

use crate::fmu::Fmu;
use crate::frf::{self, Response, SimSettings, CHANNELS};
use crate::plot;
use crate::tuning;
use std::fmt::Write;
use std::path::{Path, PathBuf};
use suspension_models::PlantSpec;

/// The published points (method.md §2): f [Hz], |zddot/u| [dB, mm/s^2 per Nm, all four
/// actuators], phase [deg].
pub const PUBLISHED: [(f64, f64, f64); 5] = [(4.91, 40.61, -60.0), (8.76, 35.16, -90.0), (15.8, 28.38, -120.0), (19.5, 25.96, -130.0), (38.28, 15.2, -150.0)];

pub struct BodeOptions {
    pub fmu: PathBuf,
    /// system name -> FMU name (u_fr, u_fl, u_rr, u_rl, z, zddot)
    pub map: Vec<(String, String)>,
    pub f_lo: f64,
    pub f_hi: f64,
    pub points: usize,
    pub sim: SimSettings,
    pub out: PathBuf,
}

pub struct BodeResult {
    pub files: Vec<PathBuf>,
    pub simulated: Response,
    pub window_mismatch: f64,
    /// (sampled analytic, continuous analytic) on the simulated grid, for our LTI FMUs
    pub analytic: Option<(Response, Response)>,
    /// largest |dB| and |deg| difference simulated vs sampled analytic, over all channels
    pub difference: Option<(f64, f64)>,
    pub tuned: Vec<tuning::Tuned>,
}

/// The plant matrices our plant FMUs carry, if `fmu` is one.
pub fn lti_of(fmu: &Path) -> Result<Option<PlantSpec>, String> {
    let f = Fmu::open(fmu).map_err(|e| e.to_string())?;
    let p = f.dir().join("resources").join("plant.json");
    if !p.exists() {
        return Ok(None);
    }
    PlantSpec::load(&p).map(Some).map_err(|e| format!("{}: {e}", fmu.display()))
}

pub fn run(o: &BodeOptions) -> Result<BodeResult, String> {
    let name = |n: &str| o.map.iter().find(|(a, _)| a == n).map(|(_, b)| b.clone()).unwrap_or_else(|| n.to_string());
    let inputs = [name("u_fr"), name("u_fl"), name("u_rr"), name("u_rl")];
    let outputs = vec![name("zddot"), name("z")];
    if !(o.f_lo > 0.0 && o.f_hi > o.f_lo) {
        return Err(format!("frequency range {}..{} Hz: need 0 < --fmin < --fmax", o.f_lo, o.f_hi));
    }
    let f = frf::grid(o.f_lo, o.f_hi, o.points, o.sim.df);
    let sim = frf::simulate(&o.fmu, &inputs, &outputs, &f, &o.sim)?;
    let analytic = match lti_of(&o.fmu)? {
        Some(spec) => {
            let outs = spec.outputs();
            let idx: Vec<usize> = outputs.iter().map(|n| outs.iter().position(|o| o == n).ok_or_else(|| format!("plant.json has no output '{n}'"))).collect::<Result<_, _>>()?;
            Some((frf::analytic(&spec, &idx, &f, Some(o.sim.ts)), frf::analytic(&spec, &idx, &f, None)))
        }
        None => None,
    };
    let difference = analytic.as_ref().map(|(s, _)| {
        let mut w = (0.0f64, 0.0f64);
        let (i0, i1) = (f.partition_point(|x| *x < 1.0), f.partition_point(|x| *x <= 100.0));
        for ch in 0..CHANNELS.len() {
            for oi in 0..outputs.len() {
                let d = frf::difference(&sim.response.g[ch][oi][i0..i1], &s.g[ch][oi][i0..i1]);
                w = (w.0.max(d.0), w.1.max(d.1));
            }
        }
        w
    });
    let tuned = crate::baseline::tunings(&f, &sim.response.g[frf::ALL][0]).into_iter().filter_map(Result::ok).collect();
    let files = write(o, &sim.response, analytic.as_ref())?;
    Ok(BodeResult { files, simulated: sim.response, window_mismatch: sim.window_mismatch, analytic, difference, tuned })
}

fn write(o: &BodeOptions, sim: &Response, analytic: Option<&(Response, Response)>) -> Result<Vec<PathBuf>, String> {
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
    let csv_path = o.out.join("bode.csv");
    plot::write(&csv_path, &csv)?;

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
    let title = format!("frequency response of {} (step {} s)", o.fmu.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default(), o.sim.ts);
    let svg_path = o.out.join("bode.svg");
    plot::write(&svg_path, &plot::logx(&title, "f [Hz]", &panels))?;
    Ok(vec![csv_path, svg_path])
}
