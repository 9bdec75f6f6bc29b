//! `codesign report`: one self-contained, offline HTML page of a sweep (OUT/report/index.html):
//! the run's metadata, the front (each point linked to its time series, the baselines marked
//! when `compare` has run), the paper's Table 5 layout of the front, the baselines, the Bode
//! plot with the published points and the validation table, when their folders hold results.
//! Every figure is inlined as SVG and every link is an anchor of the page.

use super::front::{architecture, front_figure, Marked};
use super::record::{FileRecord, Source};
use super::{plot, write, ReportError};
use crate::optimise::Point;
use fmu_template::xml::escape as esc;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Where the report's parts are read from.
#[derive(Clone, Debug)]
pub struct Sources {
    /// the sweep's folder (pareto.json, run.json, points/)
    pub sweep: PathBuf,
    /// `codesign compare`'s folder (compare.csv), `bode`'s (bode.svg), `validate`'s
    /// (validate.csv): each part is left out, with the command that makes it, when missing
    pub compare: PathBuf,
    pub bode: PathBuf,
    pub validate: PathBuf,
}

impl Sources {
    /// The sweep in `sweep` with compare's, bode's and validate's folders inside it, where
    /// those commands write by default.
    pub fn beside(sweep: &Path) -> Sources {
        Sources { sweep: sweep.into(), compare: sweep.join("compare"), bode: sweep.join("bode"), validate: sweep.join("validate") }
    }
}

fn read(path: &Path) -> Result<String, ReportError> {
    std::fs::read_to_string(path).map_err(|source| ReportError::Read { path: path.into(), source })
}

/// A CSV file as rows of fields (quoted fields may hold commas).
fn csv_rows(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let (mut out, mut cur, mut quoted) = (vec![], String::new(), false);
            for ch in l.chars() {
                match ch {
                    '"' => quoted = !quoted,
                    ',' if !quoted => out.push(std::mem::take(&mut cur)),
                    c => cur.push(c),
                }
            }
            out.push(cur);
            out
        })
        .collect()
}

/// An SVG file found in a folder, put in the page as an image (a data URI): a browser runs no
/// script and loads nothing an SVG image holds, so a file planted or edited there cannot act
/// in the page, as it could inlined.
fn inline_svg(path: &Path) -> Option<String> {
    let bytes = std::fs::read(path).ok()?;
    let alt = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    Some(format!("<img alt=\"{}\" src=\"data:image/svg+xml;base64,{}\">", esc(&alt), base64(&bytes)))
}

/// Standard base64 (RFC 4648, with padding).
fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (u32::from(c[0]) << 16) | (u32::from(*c.get(1).unwrap_or(&0)) << 8) | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            out.push(if k <= c.len() { A[(n >> (18 - 6 * k) & 63) as usize] as char } else { '=' });
        }
    }
    out
}

/// The baselines of a compare.csv.
fn baselines(rows: &[Vec<String>]) -> Vec<Marked> {
    let num = |s: &str| if s == "inf" { f64::INFINITY } else { s.parse().unwrap_or(f64::NAN) };
    rows.iter()
        .skip(1)
        .filter(|r| r.len() > 4 && r[0] != "co-design front")
        .map(|r| Marked {
            method: r[0].clone(),
            label: r[1].clone(),
            cost_percent: num(&r[2]),
            fv: num(&r[3]),
            stable: r[4].starts_with("stable"),
        })
        .collect()
}

/// Whether the results in `dir` (compare's, validate's) were made from this sweep's front:
/// Ok(None) when they were, Ok(Some(mark)) when that is not known (no source.json: an earlier
/// build wrote them), Err(why) when they were made from another front or on another plant.
fn of_this_sweep(dir: &Path, src: &Sources) -> Result<Option<String>, String> {
    let Ok(text) = read(&dir.join(Source::FILE)) else {
        return Ok(Some(format!("{} has no {} (written by an earlier build): not known to be of this sweep", dir.display(), Source::FILE)));
    };
    let source: Source = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", dir.join(Source::FILE).display()))?;
    let ours = FileRecord::of(&src.sweep.join("pareto.json")).map_err(|e| e.to_string())?;
    match &source.front {
        Some(f) if f.sha256 != ours.sha256 => {
            return Err(format!(
                "{} holds {}'s results for another front ({}), not this sweep's",
                dir.display(),
                source.command,
                f.file.display()
            ))
        }
        _ => {}
    }
    let other = source.same_plant.map_or_else(|| source.recorded_difference.is_some_and(|d| d > SAME_PLANT), |same| !same);
    match source.recorded_difference {
        Some(d) if other => Err(format!(
            "{} holds {}'s results on another plant ({}) than the one this front was made on (its FVs differ by up to {:.2} %)",
            dir.display(),
            source.command,
            source.plant.describe(),
            100.0 * d
        )),
        _ => Ok(None),
    }
}

/// Relative FV difference above which compare's re-simulated front is of another plant
/// (`jobs::compare::SAME_PLANT`).
const SAME_PLANT: f64 = 1e-6;

fn table(s: &mut String, head: &[&str], rows: impl Iterator<Item = Vec<String>>) {
    s.push_str("<table><tr>");
    for h in head {
        let _ = write!(s, "<th>{}</th>", esc(h));
    }
    s.push_str("</tr>\n");
    for r in rows {
        s.push_str("<tr>");
        for c in r {
            let _ = write!(s, "<td>{c}</td>");
        }
        s.push_str("</tr>\n");
    }
    s.push_str("</table>\n");
}

fn metadata(s: &mut String, src: &Sources) {
    s.push_str("<h2 id=\"run\">The run</h2>\n");
    let Ok(text) = read(&src.sweep.join("run.json")) else {
        s.push_str("<p>No run.json in the sweep's folder (a sweep of an older version).</p>\n");
        return;
    };
    let Ok(serde_json::Value::Object(m)) = serde_json::from_str::<serde_json::Value>(&text) else { return };
    let text = |v: &serde_json::Value| v.as_str().map(str::to_string).unwrap_or_else(|| v.to_string());
    let mut rows: Vec<Vec<String>> = m.iter().filter(|(k, _)| *k != "inputs").map(|(k, v)| vec![esc(k), esc(&text(v))]).collect();
    if let Some(inputs) = m.get("inputs").and_then(|v| serde_json::from_value::<super::record::Inputs>(v.clone()).ok()) {
        rows.extend(made_of(&inputs));
    }
    table(s, &["setting", "value"], rows.into_iter());
}

/// The run's record as table rows: the plant, every file with its sha256, start values.
fn made_of(i: &super::record::Inputs) -> Vec<Vec<String>> {
    let file = |f: &FileRecord| format!("{} (sha256 {})", f.file.display(), f.sha256);
    let mut rows = vec![vec!["plant".to_string(), esc(&i.plant.describe())]];
    match &i.plant {
        super::record::PlantRecord::PlantFile(f) => rows.push(vec!["plant file".into(), esc(&file(f))]),
        super::record::PlantRecord::Fmu(f) => {
            rows.push(vec!["plant FMU".into(), esc(&format!("{}; {} {}", file(&f.file), f.interface, f.solver))])
        }
        _ => {}
    }
    for c in &i.components {
        rows.push(vec![format!("FMU of {}", esc(&c.component)), esc(&file(&c.file))]);
    }
    if let Some(f) = &i.system {
        rows.push(vec!["system file".into(), esc(&file(f))]);
    }
    if let Some(f) = &i.catalogue_file {
        rows.push(vec!["catalogue file".into(), esc(&file(f))]);
    }
    let pairs = |v: &[(String, String)]| v.iter().map(|(a, b)| format!("{a} = {b}")).collect::<Vec<_>>().join(", ");
    if !i.starts.is_empty() {
        rows.push(vec!["start values".into(), esc(&pairs(&i.starts))]);
    }
    if !i.map.is_empty() {
        rows.push(vec!["renames (system = FMU)".into(), esc(&pairs(&i.map))]);
    }
    rows
}

/// A front point's linear verdict as its metrics.json records it, in a table cell.
fn point_verdict(src: &Sources, point: usize) -> String {
    let f = src.sweep.join("points").join(format!("point_{point:02}")).join("metrics.json");
    let m: Option<serde_json::Value> = read(&f).ok().and_then(|t| serde_json::from_str(&t).ok());
    let v = m.as_ref().and_then(|m| Some((m["spectral_radius"].as_f64()?, serde_json::from_value(m["linear_verdict"].clone()).ok()?)));
    crate::analysis::baseline::verdict_words(v)
}

fn front_section(s: &mut String, src: &Sources, points: &[Point], marks: &[Marked]) {
    let title = if marks.is_empty() { "cost / performance front" } else { "cost / performance front and the classical baselines" };
    let _ =
        write!(s, "<h2 id=\"front\">The front</h2>\n<div class=\"fig\">{}</div>\n", plot::svg(&front_figure(title, points, marks, true)));
    s.push_str("<p>Each front point links to its time series; the paper's Table 5 layout:</p>\n");
    let rows = points.iter().filter(|p| p.nondominated).map(|p| {
        let d = crate::optimise::canonical(&p.design);
        let gains: Vec<String> = suspension_models::DESIGN_KEYS
            .iter()
            .zip(d.to_vec())
            .skip(6)
            .filter(|(_, v)| *v != 0.0)
            .map(|(k, v)| format!("{k} = {}", plot::significant(v, 4)))
            .collect();
        vec![
            format!("<a href=\"#point-{:02}\">{}</a>", p.point, p.point),
            format!("{:.1}", p.cap_percent),
            format!("{:.1}", p.cost_percent),
            format!("{:.0}", p.fv),
            esc(&architecture(&p.design)),
            format!("{}/{}", d.i_act_f, d.i_act_r),
            format!("z {} / zdd {}", d.b_sen_z as u8, d.b_sen_zdd as u8),
            esc(&gains.join(", ")),
            esc(&point_verdict(src, p.point)),
        ]
    });
    let head =
        ["point", "cap [%]", "cost [%]", "FV [um/s^2]", "architecture", "actuator classes f/r", "sensors", "gains", "linear closed loop"];
    table(s, &head, rows);
}

fn points_section(s: &mut String, src: &Sources, points: &[Point]) {
    s.push_str("<h2 id=\"points\">Time series of the front points</h2>\n");
    for p in points.iter().filter(|p| p.nondominated) {
        let _ = writeln!(s, "<h3 id=\"point-{:02}\">Point {}: {}</h3>", p.point, p.point, esc(&architecture(&p.design)));
        let f = src.sweep.join("points").join(format!("point_{:02}", p.point)).join("simulation.svg");
        match inline_svg(&f) {
            Some(svg) => {
                let _ = writeln!(s, "<div class=\"fig\">{svg}</div>");
            }
            None => {
                let _ = writeln!(s, "<p>missing: {}</p>", esc(&f.display().to_string()));
            }
        }
        s.push_str("<p><a href=\"#front\">back to the front</a></p>\n");
    }
}

fn compare_section(s: &mut String, src: &Sources, rows: &Option<Vec<Vec<String>>>) {
    s.push_str("<h2 id=\"baselines\">The classical baselines</h2>\n");
    let rerun = format!("codesign compare --front {}", src.sweep.join("pareto.json").display());
    match of_this_sweep(&src.compare, src) {
        Err(why) if rows.is_some() => {
            let _ = writeln!(s, "<p><strong>Not shown:</strong> {}. Rerun: <code>{}</code>.</p>", esc(&why), esc(&rerun));
            return;
        }
        Ok(Some(mark)) if rows.is_some() => {
            let _ = writeln!(s, "<p><strong>Note:</strong> {}.</p>", esc(&mark));
        }
        _ => {}
    }
    let Some(rows) = rows else {
        let _ = writeln!(
            s,
            "<p>Not run yet: <code>codesign compare --front {}</code>.</p>",
            esc(&src.sweep.join("pareto.json").display().to_string())
        );
        return;
    };
    let body = rows.iter().skip(1).filter(|r| r.len() > 13 && r[0] != "co-design front").map(|r| {
        let fv =
            r[3].parse::<f64>().map(|f| if f.is_finite() { format!("{f:.0}") } else { "diverges".into() }).unwrap_or_else(|_| esc(&r[3]));
        let gap = r[13].parse::<f64>().map(|g| format!("{g:+.1}")).unwrap_or_default();
        let cost = r[2].parse::<f64>().map(|c| format!("{c:.1}")).unwrap_or_default();
        vec![esc(&r[1]), cost, fv, esc(&r[4]), gap]
    });
    table(s, &["baseline", "cost [%]", "FV [um/s^2]", "verdict", "FV against the front at that cost [%]"], body);
}

fn bode_section(s: &mut String, src: &Sources) {
    s.push_str("<h2 id=\"bode\">Frequency response</h2>\n");
    let bode = read(&src.bode.join(Source::FILE)).ok().and_then(|t| serde_json::from_str::<Source>(&t).ok());
    let sweep = read(&src.sweep.join("run.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| serde_json::from_value::<super::record::Inputs>(v["inputs"].clone()).ok());
    if let (Some(b), Some(sw)) = (&bode, &sweep) {
        let other = matches!((b.plant.sha256(), &sw.plant), (Some(x), super::record::PlantRecord::Fmu(f)) if x != f.file.sha256);
        let _ = writeln!(
            s,
            "<p>Measured on {}; the sweep ran on {}{}.</p>",
            esc(&b.plant.describe()),
            esc(&sw.plant.describe()),
            if other { " (<strong>another plant</strong>)" } else { "" }
        );
    }
    match inline_svg(&src.bode.join("bode.svg")) {
        Some(svg) => {
            let _ = writeln!(s, "<div class=\"fig\">{svg}</div>");
        }
        None => {
            let _ = writeln!(s, "<p>Not run yet: <code>codesign bode --out {}</code>.</p>", esc(&src.bode.display().to_string()));
        }
    }
}

fn validate_section(s: &mut String, src: &Sources) {
    s.push_str("<h2 id=\"validation\">Validation on a second model</h2>\n");
    let Ok(text) = read(&src.validate.join("validate.csv")) else {
        let _ = writeln!(
            s,
            "<p>Not run yet: <code>codesign validate --front {} --plant OTHER.fmu</code>.</p>",
            esc(&src.sweep.join("pareto.json").display().to_string())
        );
        return;
    };
    match of_this_sweep(&src.validate, src) {
        Err(why) => {
            let rerun = format!("codesign validate --front {} --plant OTHER.fmu", src.sweep.join("pareto.json").display());
            let _ = writeln!(s, "<p><strong>Not shown:</strong> {}. Rerun: <code>{}</code>.</p>", esc(&why), esc(&rerun));
            return;
        }
        Ok(Some(mark)) => {
            let _ = writeln!(s, "<p><strong>Note:</strong> {}.</p>", esc(&mark));
        }
        Ok(None) => {}
    }
    if let Some(source) = read(&src.validate.join(Source::FILE)).ok().and_then(|t| serde_json::from_str::<Source>(&t).ok()) {
        let _ = writeln!(s, "<p>The front on {}.</p>", esc(&source.plant.describe()));
    }
    let rows = csv_rows(&text);
    let head: Vec<&str> = rows.first().map(|h| h.iter().map(String::as_str).collect()).unwrap_or_default();
    table(s, &head, rows.iter().skip(1).map(|r| r.iter().map(|c| esc(c)).collect()));
}

const STYLE: &str = "body{font-family:sans-serif;max-width:960px;margin:24px auto;color:#222}\
table{border-collapse:collapse;margin:8px 0 16px}td,th{border:1px solid #ccc;padding:3px 8px;font-size:13px;text-align:left}\
th{background:#f3f3f3}.fig svg,.fig img{max-width:100%;height:auto}nav a{margin-right:12px}";

/// Writes `sweep/report/index.html`; returns its path.
pub fn write_report(src: &Sources) -> Result<PathBuf, ReportError> {
    let front_file = src.sweep.join("pareto.json");
    let text = read(&front_file)?;
    let (points, _) = super::front::parse_front(&text).map_err(|e| ReportError::Parse { path: front_file.clone(), why: e.to_string() })?;
    let compare = read(&src.compare.join("compare.csv")).ok().map(|t| csv_rows(&t));
    // baselines of another front or plant are not drawn beside this front
    let theirs = of_this_sweep(&src.compare, src).is_err();
    let marks = if theirs { vec![] } else { compare.as_deref().map(baselines).unwrap_or_default() };
    let mut s = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>co-design sweep: {}</title><style>{STYLE}</style></head><body>\n",
        esc(&src.sweep.display().to_string())
    );
    let _ = writeln!(s, "<h1>Hardware and control co-design: {}</h1>", esc(&src.sweep.display().to_string()));
    s.push_str("<nav><a href=\"#run\">run</a><a href=\"#front\">front</a><a href=\"#points\">time series</a><a href=\"#baselines\">baselines</a><a href=\"#bode\">Bode</a><a href=\"#validation\">validation</a></nav>\n");
    s.push_str("<p>The default plant is a surrogate of the paper's rig built from its published parameters and frequency-response points, not the paper's identified model; the run's own plant and files are in its table below.</p>\n");
    metadata(&mut s, src);
    front_section(&mut s, src, &points, &marks);
    points_section(&mut s, src, &points);
    compare_section(&mut s, src, &compare);
    bode_section(&mut s, src);
    validate_section(&mut s, src);
    s.push_str("</body></html>\n");
    let out = src.sweep.join("report").join("index.html");
    std::fs::create_dir_all(src.sweep.join("report")).map_err(|source| ReportError::Read { path: src.sweep.join("report"), source })?;
    write(&out, &s)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    /// RFC 4648's test vectors.
    #[test]
    fn base64_is_the_standards() {
        for (plain, coded) in
            [("", ""), ("f", "Zg=="), ("fo", "Zm8="), ("foo", "Zm9v"), ("foob", "Zm9vYg=="), ("fooba", "Zm9vYmE="), ("foobar", "Zm9vYmFy")]
        {
            assert_eq!(super::base64(plain.as_bytes()), coded);
        }
    }
}
