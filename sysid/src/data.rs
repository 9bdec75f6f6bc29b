//! An experiment as a CSV file: a header of column names (optionally `name [unit]`), a time
//! column, then one row per sample. Every refusal names the file, and the line, column or
//! value behind it.

use std::path::{Path, PathBuf};

/// The columns of an experiment, checked: a uniform time grid, every value finite.
#[derive(Clone, Debug)]
pub struct Data {
    pub path: PathBuf,
    /// sample time [s], from the time column
    pub ts: f64,
    pub t0: f64,
    /// names and units of the other columns, in file order (unit "" when not given)
    pub names: Vec<String>,
    pub units: Vec<String>,
    pub columns: Vec<Vec<f64>>,
}

#[derive(Debug, thiserror::Error)]
pub enum DataError {
    #[error("cannot read {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{path}: no header line (expected column names such as time,u_fr,...,zddot)")]
    Empty { path: PathBuf },
    #[error("{path}: no time column (columns: {columns}); name it 'time'")]
    NoTime { path: PathBuf, columns: String },
    #[error("{path}: column '{name}' appears twice in the header")]
    Duplicate { path: PathBuf, name: String },
    #[error("{path}:{line}: {got} values, the header has {want} columns")]
    RowLength { path: PathBuf, line: usize, got: usize, want: usize },
    #[error("{path}:{line}: column '{column}': '{text}' is not a number")]
    Cell { path: PathBuf, line: usize, column: String, text: String },
    #[error("{path}:{line}: column '{column}' is {value} (every sample must be a finite number; drop or repair the row)")]
    NotFinite { path: PathBuf, line: usize, column: String, value: f64 },
    #[error(
        "{path}:{line}: the time is not uniform: a step of {step} s where the file's sample time is {ts} s (a dropped or repeated sample?)"
    )]
    NonUniform { path: PathBuf, line: usize, step: f64, ts: f64 },
    #[error("{path}:{line}: the time goes backwards or stands still ({from} s, then {to} s): samples must be in time order")]
    Backwards { path: PathBuf, line: usize, from: f64, to: f64 },
    #[error("{path}: column '{column}' is missing (columns: {columns}); name the right ones with --inputs/--outputs")]
    Missing { path: PathBuf, column: String, columns: String },
    #[error("{path}: {samples} samples; at least {needed} are needed ({why})")]
    TooShort { path: PathBuf, samples: usize, needed: usize, why: String },
}

/// `v` to 7 significant digits: a time step without the float noise of its subtraction.
fn short(v: f64) -> f64 {
    format!("{v:.6e}").parse().unwrap_or(v)
}

/// `name [unit]` -> (name, unit); a bare name has unit "".
fn name_unit(field: &str) -> (String, String) {
    let f = field.trim().trim_matches('"').trim();
    match (f.find('['), f.ends_with(']')) {
        (Some(i), true) => (f[..i].trim().to_string(), f[i + 1..f.len() - 1].trim().to_string()),
        _ => (f.to_string(), String::new()),
    }
}

impl Data {
    pub fn read(path: &Path) -> Result<Data, DataError> {
        let text = std::fs::read_to_string(path).map_err(|source| DataError::Read { path: path.into(), source })?;
        Data::parse(&text, path)
    }

    /// Parses `text` as if read from `path` (the path is only for messages).
    pub fn parse(text: &str, path: &Path) -> Result<Data, DataError> {
        let p = || path.to_path_buf();
        // a spreadsheet's UTF-8 byte-order mark is not part of the first column's name
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
        let (_, header) = lines.next().ok_or_else(|| DataError::Empty { path: p() })?;
        let (names, units): (Vec<String>, Vec<String>) = header.split(',').map(name_unit).unzip();
        for (i, n) in names.iter().enumerate() {
            if names[..i].contains(n) {
                return Err(DataError::Duplicate { path: p(), name: n.clone() });
            }
        }
        let time = names
            .iter()
            .position(|n| n.eq_ignore_ascii_case("time") || n == "t")
            .ok_or_else(|| DataError::NoTime { path: p(), columns: names.join(", ") })?;
        let mut cols = vec![Vec::new(); names.len()];
        // each sample's line in the file, for the messages that follow
        let mut at = vec![];
        for (i, line) in lines {
            at.push(i + 1);
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != names.len() {
                return Err(DataError::RowLength { path: p(), line: i + 1, got: fields.len(), want: names.len() });
            }
            for (j, f) in fields.iter().enumerate() {
                let t = f.trim();
                let v: f64 = t.parse().map_err(|_| DataError::Cell { path: p(), line: i + 1, column: names[j].clone(), text: t.into() })?;
                if !v.is_finite() {
                    return Err(DataError::NotFinite { path: p(), line: i + 1, column: names[j].clone(), value: v });
                }
                cols[j].push(v);
            }
        }
        let t = cols.remove(time);
        let (mut names, mut units) = (names, units);
        names.remove(time);
        units.remove(time);
        if t.len() < 2 {
            return Err(DataError::TooShort { path: p(), samples: t.len(), needed: 2, why: "a sample time needs two samples".into() });
        }
        if let Some(k) = (1..t.len()).find(|&k| t[k] <= t[k - 1]) {
            return Err(DataError::Backwards { path: p(), line: at[k], from: t[k - 1], to: t[k] });
        }
        // the median step: one dropped sample must not move the grid it is checked against
        let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        steps.sort_by(f64::total_cmp);
        let ts = steps[steps.len() / 2];
        for k in 1..t.len() {
            let step = t[k] - t[k - 1];
            // times printed with a few digits are off by their rounding, not by a sample
            if ts.is_nan() || ts <= 0.0 || (step - ts).abs() > 0.01 * ts {
                return Err(DataError::NonUniform { path: p(), line: at[k], step: short(step), ts: short(ts) });
            }
        }
        // on a grid found uniform, the end points give the sample time to full precision
        let ts = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
        Ok(Data { path: p(), ts, t0: t[0], names, units, columns: cols })
    }

    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The columns `names` in that order, or the first that is missing.
    pub fn select(&self, names: &[String]) -> Result<Vec<&[f64]>, DataError> {
        names
            .iter()
            .map(|n| {
                self.names.iter().position(|c| c == n).map(|j| self.columns[j].as_slice()).ok_or_else(|| DataError::Missing {
                    path: self.path.clone(),
                    column: n.clone(),
                    columns: self.names.join(", "),
                })
            })
            .collect()
    }

    /// The unit of column `name` ("" when none was given or the column is missing).
    pub fn unit(&self, name: &str) -> String {
        self.names.iter().position(|c| c == name).map(|j| self.units[j].clone()).unwrap_or_default()
    }
}

/// Adds white Gaussian noise `snr_db` below `y`'s rms about its mean: the measurement noise
/// of a simulated experiment. Returns the noise's standard deviation.
pub fn add_noise(y: &mut [f64], snr_db: f64, rng: &mut impl rand::Rng) -> f64 {
    let sd = rms_about_mean(y) * 10f64.powf(-snr_db / 20.0);
    for v in y.iter_mut() {
        *v += sd * gaussian(rng);
    }
    sd
}

/// The rms of `y` about its mean (0 for no samples).
pub fn rms_about_mean(y: &[f64]) -> f64 {
    let n = y.len().max(1) as f64;
    let mean = y.iter().sum::<f64>() / n;
    (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt()
}

/// A standard normal draw (Box-Muller: two uniforms, one normal).
pub fn gaussian(rng: &mut impl rand::Rng) -> f64 {
    let (u1, u2): (f64, f64) = (rng.gen_range(f64::EPSILON..1.0), rng.gen());
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// CSV text of `columns` with a `time [s]` column first: the format [`Data::read`] reads.
pub fn to_csv(ts: f64, t0: f64, names: &[(String, String)], columns: &[&[f64]]) -> String {
    use std::fmt::Write;
    let mut s = String::from("time [s]");
    for (n, u) in names {
        if u.is_empty() {
            write!(s, ",{n}").unwrap();
        } else {
            write!(s, ",{n} [{u}]").unwrap();
        }
    }
    s.push('\n');
    let len = columns.first().map_or(0, |c| c.len());
    for k in 0..len {
        write!(s, "{:?}", t0 + k as f64 * ts).unwrap();
        for c in columns {
            write!(s, ",{:?}", c[k]).unwrap();
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Data, DataError> {
        Data::parse(text, Path::new("x.csv"))
    }

    #[test]
    fn reads_what_it_writes_with_units() {
        let names = vec![("u".to_string(), "Nm".to_string()), ("y".to_string(), String::new())];
        let text = to_csv(1e-3, 0.0, &names, &[&[1.0, 2.0, 3.0], &[0.5, -0.5, 1e-9]]);
        let d = parse(&text).unwrap();
        assert_eq!(d.names, ["u", "y"]);
        assert_eq!(d.units, ["Nm", ""]);
        assert!((d.ts - 1e-3).abs() < 1e-15);
        assert_eq!(d.columns[1], [0.5, -0.5, 1e-9]);
        assert_eq!(d.select(&["y".into()]).unwrap()[0], &[0.5, -0.5, 1e-9]);
    }

    #[test]
    fn noise_has_the_asked_level() {
        use rand::SeedableRng;
        let mut y: Vec<f64> = (0..100_000).map(|k| 3.0 + (k as f64 * 0.01).sin()).collect();
        let clean = y.clone();
        let sd = add_noise(&mut y, 20.0, &mut rand_chacha::ChaCha8Rng::seed_from_u64(1));
        // rms of a unit sine is 1/sqrt(2); 20 dB below it is a tenth of that
        assert!((sd - 0.1 / 2f64.sqrt()).abs() < 1e-3 * sd);
        let measured = (y.iter().zip(&clean).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / y.len() as f64).sqrt();
        assert!((measured / sd - 1.0).abs() < 0.02, "{measured} vs {sd}");
    }

    #[test]
    fn bad_files_are_refused_naming_line_and_column() {
        let e = |t: &str| parse(t).unwrap_err().to_string();
        assert_eq!(
            e("time,u\n0,1\n0.001,nan\n"),
            "x.csv:3: column 'u' is NaN (every sample must be a finite number; drop or repair the row)"
        );
        assert!(e("time,u\n0,1\n0.001,x\n").contains("x.csv:3: column 'u': 'x' is not a number"));
        assert!(e("time,u\n0,1\n0.001,1\n0.003,1\n0.004,1\n").starts_with("x.csv:4: the time is not uniform: a step of 0.002"));
        assert!(e("u,y\n1,2\n").contains("no time column (columns: u, y)"));
        assert_eq!(
            e("time,u\n0.002,1\n0.001,1\n0,1\n"),
            "x.csv:3: the time goes backwards or stands still (0.002 s, then 0.001 s): samples must be in time order"
        );
        let bom = Data::parse("\u{feff}time,u,y\n0,1,2\n0.001,1,2\n", Path::new("d.csv"));
        assert!(bom.is_ok(), "a byte-order mark before the header: {:?}", bom.err());
        assert!(e("time,u\n0,1,2\n").contains("x.csv:2: 3 values, the header has 2 columns"));
        let d = parse("time,u\n0,1\n0.001,1\n").unwrap();
        assert_eq!(
            d.select(&["zddot".into()]).unwrap_err().to_string(),
            "x.csv: column 'zddot' is missing (columns: u); name the right ones with --inputs/--outputs"
        );
    }
}
