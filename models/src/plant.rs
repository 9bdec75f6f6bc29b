//! SuspensionPlant: continuous LTI `dx/dt = A x + B u`, `y = C x + D u`, any size.
//!
//! Matrix entries are parameters (FMI 3.0 arrays `A`, `B`, `C`, `D`, row-major; FMI 2.0
//! scalars `A[i,j]`), so another model of the same size loads by start values alone.
//! Co-Simulation steps with the exact zero-order hold (matrix exponential, cached per step
//! size); Model Exchange exposes states, derivatives, nominals and directional derivatives.

use crate::linalg::{matvec, matvec_add, zoh, DiscreteLti, Sparse, Stepper};
use fmu_template::{Model, ModelError, ModelInfo, Values, Var, VarId};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A plant file: JSON or TOML with `A`, `B`, `C`, `D` (lists of rows) and names and units.
/// The project's surrogate file nests these under `plant`; both forms are read.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    #[serde(rename = "B")]
    pub b: Vec<Vec<f64>>,
    #[serde(rename = "C")]
    pub c: Vec<Vec<f64>>,
    #[serde(rename = "D")]
    pub d: Vec<Vec<f64>>,
    #[serde(default)]
    pub state_names: Vec<String>,
    #[serde(default)]
    pub state_units: Vec<String>,
    #[serde(default)]
    pub state_desc: Vec<String>,
    #[serde(default)]
    pub input_names: Vec<String>,
    #[serde(default)]
    pub input_units: Vec<String>,
    #[serde(default)]
    pub output_names: Vec<String>,
    #[serde(default)]
    pub output_units: Vec<String>,
    #[serde(default)]
    pub description: String,
}

/// Why a plant file was refused; each names the file and the entry.
#[derive(Debug, thiserror::Error)]
pub enum PlantError {
    #[error("cannot read plant file {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{origin}: neither JSON ({json}) nor TOML ({toml})")]
    Syntax { origin: String, json: String, toml: crate::TomlError },
    #[error("{origin}: {message}")]
    Fields { origin: String, message: String },
    #[error("{origin}: {problem}")]
    Invalid { origin: String, problem: Shape },
    #[error("the plant's {variable} is in {unit}, which the loop cannot take: {why}")]
    Unit { variable: String, unit: String, why: String },
}

/// What is wrong with a plant's matrices or names.
#[derive(Debug, thiserror::Error)]
pub enum Shape {
    #[error("A, B and C must be non-empty (got {n} states, {m} inputs, {p} outputs)")]
    Empty { n: usize, m: usize, p: usize },
    #[error("{matrix} has {got} rows, expected {want}")]
    Rows { matrix: &'static str, got: usize, want: usize },
    #[error("{matrix} row {row} has {got} entries, expected {want}")]
    Cols { matrix: &'static str, row: usize, got: usize, want: usize },
    #[error("{matrix}[{row},{col}] = {value} is not finite")]
    NotFinite { matrix: &'static str, row: usize, col: usize, value: f64 },
    #[error("{list} has {got} entries, expected {want}")]
    Names { list: &'static str, got: usize, want: usize },
    #[error("variable name '{0}' is used twice")]
    Duplicate(String),
    #[error("variable name '{0}' is not a plain identifier (a letter or '_', then letters, digits, '_'); FMI tools refuse other names")]
    BadName(String),
    #[error("{states} states is more than {max}: the FMU carries A as {states}^2 parameters; raise --max-states if it is meant to")]
    TooManyStates { states: usize, max: usize },
}

/// States a plant FMU may have unless the user raises it (`fmu build --max-states`).
pub const DEFAULT_MAX_STATES: usize = 100;

/// Fields of the surrogate file's `plant` object that describe the fit, not the model.
const FIT_FIELDS: [&str; 8] =
    ["drive_block", "fit_error_dB", "fit_error_deg", "poles_re_im", "form", "identifiability_note", "note", "state_nominal"];

/// The first non-finite number in a TOML value, with its path (`plant.A[2][1]`, 1-based).
fn non_finite(v: &toml::Value, at: String) -> Option<(String, f64)> {
    match v {
        toml::Value::Float(x) if !x.is_finite() => Some((at, *x)),
        toml::Value::Array(a) => a.iter().enumerate().find_map(|(i, x)| non_finite(x, format!("{at}[{}]", i + 1))),
        toml::Value::Table(t) => t.iter().find_map(|(k, x)| non_finite(x, if at.is_empty() { k.clone() } else { format!("{at}.{k}") })),
        _ => None,
    }
}

impl PlantSpec {
    /// The project's default plant: the documented surrogate of the Haemers et al. rig.
    pub fn surrogate() -> PlantSpec {
        PlantSpec::parse(crate::SURROGATE_JSON, "surrogate_plant.json").expect("embedded plant is valid")
    }

    /// The 4-state variant in the paper's state order (fits poorly; for testing other sizes).
    pub fn surrogate_4state() -> PlantSpec {
        let v: serde_json::Value = serde_json::from_str(crate::SURROGATE_JSON).unwrap();
        PlantSpec::from_value(v["plant_paper_order_4state"].clone(), "surrogate_plant.json#plant_paper_order_4state").unwrap()
    }

    pub fn load(path: &Path) -> Result<PlantSpec, PlantError> {
        let text = std::fs::read_to_string(path).map_err(|source| PlantError::Read { path: path.into(), source })?;
        PlantSpec::parse(&text, &path.display().to_string())
    }

    /// Parses JSON, or TOML when the text is not JSON.
    pub fn parse(text: &str, origin: &str) -> Result<PlantSpec, PlantError> {
        let fields = |e: &dyn std::fmt::Display| PlantError::Fields { origin: origin.into(), message: e.to_string() };
        let value: serde_json::Value = match serde_json::from_str(text) {
            Ok(v) => {
                // JSON lets a key appear twice (the last one wins): a plant file may not
                use serde::de::DeserializeSeed;
                Unique(String::new()).deserialize(&mut serde_json::Deserializer::from_str(text)).map_err(|e| fields(&e))?;
                v
            }
            Err(json_err) => {
                let t: toml::Value = toml::from_str(text).map_err(|e| PlantError::Syntax {
                    origin: origin.into(),
                    json: json_err.to_string(),
                    toml: crate::TomlError::new(origin, text, &e),
                })?;
                // JSON has no NaN or infinity: name the entry before they become nulls
                if let Some((at, x)) = non_finite(&t, String::new()) {
                    return Err(PlantError::Fields { origin: origin.into(), message: format!("{at} = {x} is not a finite number") });
                }
                serde_json::to_value(t).map_err(|e| fields(&e))?
            }
        };
        PlantSpec::from_value(value, origin)
    }

    fn from_value(mut value: serde_json::Value, origin: &str) -> Result<PlantSpec, PlantError> {
        let mut description = String::new();
        if let Some(p) = value.get("plant").cloned() {
            description = value.get("description").and_then(|d| d.as_str()).unwrap_or("").to_string();
            value = p;
        }
        if let Some(obj) = value.as_object_mut() {
            for f in FIT_FIELDS {
                obj.remove(f);
            }
            if !description.is_empty() && !obj.contains_key("description") {
                obj.insert("description".into(), description.into());
            }
        }
        let spec: PlantSpec =
            serde_json::from_value(value).map_err(|e| PlantError::Fields { origin: origin.into(), message: e.to_string() })?;
        spec.validate().map_err(|problem| PlantError::Invalid { origin: origin.into(), problem })?;
        Ok(spec)
    }

    pub fn n(&self) -> usize {
        self.a.len()
    }
    pub fn m(&self) -> usize {
        self.b.first().map_or(0, |r| r.len())
    }
    pub fn p(&self) -> usize {
        self.c.len()
    }

    pub fn validate(&self) -> Result<(), Shape> {
        let (n, m, p) = (self.n(), self.m(), self.p());
        if n == 0 || m == 0 || p == 0 {
            return Err(Shape::Empty { n, m, p });
        }
        let shape = |matrix: &'static str, mat: &[Vec<f64>], rows: usize, cols: usize| -> Result<(), Shape> {
            if mat.len() != rows {
                return Err(Shape::Rows { matrix, got: mat.len(), want: rows });
            }
            for (i, r) in mat.iter().enumerate() {
                if r.len() != cols {
                    return Err(Shape::Cols { matrix, row: i + 1, got: r.len(), want: cols });
                }
                if let Some(j) = r.iter().position(|x| !x.is_finite()) {
                    return Err(Shape::NotFinite { matrix, row: i + 1, col: j + 1, value: r[j] });
                }
            }
            Ok(())
        };
        shape("A", &self.a, n, n)?;
        shape("B", &self.b, n, m)?;
        shape("C", &self.c, p, n)?;
        shape("D", &self.d, p, m)?;
        let names = |list_name: &'static str, list: &[String], len: usize| -> Result<(), Shape> {
            if !list.is_empty() && list.len() != len {
                return Err(Shape::Names { list: list_name, got: list.len(), want: len });
            }
            Ok(())
        };
        names("state_names", &self.state_names, n)?;
        names("state_units", &self.state_units, n)?;
        names("input_names", &self.input_names, m)?;
        names("input_units", &self.input_units, m)?;
        names("output_names", &self.output_names, p)?;
        names("output_units", &self.output_units, p)?;
        let mut all: Vec<String> =
            self.inputs().into_iter().chain(self.outputs()).chain(self.states().into_iter().map(|s| format!("x_{s}"))).collect();
        let plain = |s: &str| {
            let mut c = s.chars();
            c.next().is_some_and(|x| x.is_ascii_alphabetic() || x == '_') && c.all(|x| x.is_ascii_alphanumeric() || x == '_')
        };
        if let Some(bad) = all.iter().find(|s| !plain(s)) {
            return Err(Shape::BadName(bad.strip_prefix("x_").filter(|_| bad.starts_with("x_")).unwrap_or(bad).to_string()));
        }
        all.sort();
        if let Some(w) = all.windows(2).find(|w| w[0] == w[1]) {
            return Err(Shape::Duplicate(w[0].clone()));
        }
        Ok(())
    }

    /// Refuses a plant of more than `max` states (building its FMU).
    pub fn check_size(&self, max: usize) -> Result<(), Shape> {
        if self.n() > max {
            return Err(Shape::TooManyStates { states: self.n(), max });
        }
        Ok(())
    }

    pub fn states(&self) -> Vec<String> {
        pick(&self.state_names, self.n(), "x")
    }
    pub fn inputs(&self) -> Vec<String> {
        pick(&self.input_names, self.m(), "u")
    }
    /// The plant with its z and zddot rows and its input columns scaled into the controller's
    /// units (mm, mm/s^2, Nm), as the master converts an FMU in other units at its
    /// connections: a plant file in m and m/s2 drives the native loop as its FMU would. An
    /// empty unit is taken as the controller's.
    pub fn in_loop_units(&self) -> Result<PlantSpec, PlantError> {
        use crate::controller::{EFFORT_UNIT, SENSOR_UNITS};
        let mut p = self.clone();
        let gain = |variable: &str, unit: Option<&String>, to: &str| -> Result<f64, PlantError> {
            match unit.filter(|u| !u.is_empty()) {
                Some(u) => fmi_units::gain(u, to).map_err(|why| PlantError::Unit { variable: variable.into(), unit: u.clone(), why }),
                None => Ok(1.0),
            }
        };
        let outputs = self.outputs();
        for (name, unit) in SENSOR_UNITS {
            let Some(i) = outputs.iter().position(|n| n == name) else { continue };
            let g = gain(name, self.output_units.get(i), unit)?;
            if g != 1.0 {
                p.c[i].iter_mut().chain(p.d[i].iter_mut()).for_each(|x| *x *= g);
                p.output_units[i] = unit.into();
            }
        }
        for (j, name) in self.inputs().iter().enumerate() {
            // an input in kN.m is 1000 Nm: a column per Nm is the column per input unit / 1000
            let g = 1.0 / gain(name, self.input_units.get(j), EFFORT_UNIT)?;
            if g != 1.0 {
                p.b.iter_mut().chain(p.d.iter_mut()).for_each(|row| row[j] *= g);
                p.input_units[j] = EFFORT_UNIT.into();
            }
        }
        Ok(p)
    }

    pub fn outputs(&self) -> Vec<String> {
        pick(&self.output_names, self.p(), "y")
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap()
    }
}

fn pick(list: &[String], n: usize, prefix: &str) -> Vec<String> {
    if list.is_empty() {
        (1..=n).map(|i| format!("{prefix}{i}")).collect()
    } else {
        list.to_vec()
    }
}

fn unit(list: &[String], i: usize) -> &str {
    list.get(i).map(String::as_str).unwrap_or("")
}

fn flat(m: &[Vec<f64>]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

/// Name of the plant file inside the FMU's `resources/`.
pub const RESOURCE: &str = "plant.json";

/// The continuous system, with y = C x + D u and der(x) = A x + B u in their fixed-size forms.
#[derive(Default)]
struct Continuous {
    lti: DiscreteLti,
    out: Stepper,
    der: Stepper,
}

impl Continuous {
    fn new(lti: DiscreteLti) -> Continuous {
        let (out, der) = (Stepper::new(&lti.c, &lti.d), Stepper::new(&lti.ad, &lti.bd));
        Continuous { lti, out, der }
    }
}

pub struct Plant {
    info: ModelInfo,
    n: usize,
    m: usize,
    p: usize,
    u: VarId,
    y: VarId,
    x: VarId,
    dx: VarId,
    a: VarId,
    d: VarId,
    /// D is zero in the exported model: outputs declare no direct feedthrough.
    no_feedthrough: bool,
    /// A, B, C, D as last prepared, row-major and contiguous (the parameter slots).
    mats: Vec<f64>,
    /// the continuous system as (A, B) and (C, D)
    cont: Continuous,
    /// the sampled systems by step size (its bits), each with its fixed-size step
    zoh: Vec<(u64, DiscreteLti, Stepper)>,
    /// Model Exchange instance: der(x_*) are needed at every output evaluation
    me: bool,
    /// scratch for the next state (or the derivatives) and the outputs, so that no step allocates
    sx: Vec<f64>,
    sy: Vec<f64>,
}

impl Plant {
    pub fn from_spec(spec: &PlantSpec) -> Plant {
        let (n, m, p) = (spec.n(), spec.m(), spec.p());
        let mut info = ModelInfo::new(
            "SuspensionPlant",
            if spec.description.is_empty() { "Linear state-space suspension plant" } else { &spec.description },
        );
        let states = spec.states();
        let no_feedthrough = spec.d.iter().flatten().all(|&x| x == 0.0);
        // Scalar variables first (inputs, outputs, states), so they keep small value
        // references in both standards; the matrices follow.
        let u0 = info.vars.len();
        for (i, name) in spec.inputs().iter().enumerate() {
            info.add(Var::real(name).input(0.0).unit(unit(&spec.input_units, i)).desc(&format!("plant input {}", i + 1)));
        }
        let y0 = info.vars.len();
        for name in spec.outputs() {
            info.add(Var::real(&name).output());
        }
        let x0 = info.vars.len();
        let nominals = state_nominals(spec);
        for (i, name) in states.iter().enumerate() {
            let desc = spec.state_desc.get(i).cloned().unwrap_or_else(|| format!("state {}", i + 1));
            info.add(Var::real(&format!("x_{name}")).state(0.0).unit(unit(&spec.state_units, i)).nominal(nominals[i]).desc(&desc));
        }
        let dx0 = info.vars.len();
        for (i, name) in states.iter().enumerate() {
            let id = info.vars[x0 + i].id(x0 + i);
            info.add(
                Var::real(&format!("der(x_{name})"))
                    .derivative(id)
                    .unit(&per_second(unit(&spec.state_units, i)))
                    .desc(&format!("time derivative of x_{name}")),
            );
        }
        let a = info.add(Var::real("A").fixed(0.0).array(&[n, n], flat(&spec.a)).desc("state matrix (row-major)"));
        let b = info.add(Var::real("B").fixed(0.0).array(&[n, m], flat(&spec.b)).desc("input matrix (row-major)"));
        let c = info.add(Var::real("C").fixed(0.0).array(&[p, n], flat(&spec.c)).desc("output matrix (row-major)"));
        let d = info.add(Var::real("D").fixed(0.0).array(&[p, m], flat(&spec.d)).desc("feedthrough matrix (row-major)"));
        let ids = |start: usize, len: usize, info: &ModelInfo| -> Vec<VarId> { (start..start + len).map(|i| info.vars[i].id(i)).collect() };
        let xs = ids(x0, n, &info);
        let us = ids(u0, m, &info);
        for k in 0..p {
            let mut deps = xs.clone();
            if !no_feedthrough {
                deps.extend(&us);
            }
            let v = std::mem::replace(&mut info.vars[y0 + k], Var::real(""));
            info.vars[y0 + k] =
                v.depends(&deps).init_depends(&[c, d]).unit(unit(&spec.output_units, k)).desc(&format!("plant output {}", k + 1));
        }
        for k in 0..n {
            let deps: Vec<VarId> = xs.iter().chain(&us).copied().collect();
            let v = std::mem::replace(&mut info.vars[dx0 + k], Var::real(""));
            info.vars[dx0 + k] = v.depends(&deps).init_depends(&[a, b]);
        }
        info.directional_derivatives = true;
        info.token_salt = format!("plant {n}x{m}x{p} feedthrough={}", !no_feedthrough);
        info.documentation = documentation(spec);
        let id = |i: usize, len: usize| VarId { index: i, slot: info.vars[i].slot, len };
        let (u, y, x, dx) = (id(u0, m), id(y0, p), id(x0, n), id(dx0, n));
        Plant {
            info,
            n,
            m,
            p,
            u,
            y,
            x,
            dx,
            a,
            d,
            no_feedthrough,
            mats: vec![],
            cont: Continuous::default(),
            zoh: vec![],
            me: true,
            sx: vec![0.0; n],
            sy: vec![0.0; p],
        }
    }

    fn split(&self) -> (&[f64], &[f64], &[f64], &[f64]) {
        let (n, m, p) = (self.n, self.m, self.p);
        let (a, r) = self.mats.split_at(n * n);
        let (b, r) = r.split_at(n * m);
        let (c, d) = r.split_at(p * n);
        (a, b, c, d)
    }

    /// The sampled system for a step of `h`. Steps within 1e-9 relative of a cached one share
    /// it: a master that steps by the difference of its communication points (t_{k+1} - t_k)
    /// gives steps that differ from h by the rounding of t, an ulp of t (3.5e-12 relative for
    /// 1 ms steps at t = 30 s), and a matrix exponential per such step would cost more than the
    /// whole run; the state then moves by the sampled system of a step 1e-9 relative away at most.
    fn zoh_for(&mut self, h: f64) -> usize {
        let key = h.to_bits();
        if let Some(i) = self.zoh.iter().position(|z| z.0 == key || (f64::from_bits(z.0) - h).abs() <= 1e-9 * h) {
            return i;
        }
        let (a, b, c, d) = self.split();
        let lti = DiscreteLti::zoh(a, b, c, d, self.n, self.m, h);
        if self.zoh.len() >= 8 {
            self.zoh.remove(0);
        }
        let step = Stepper::new(&lti.ad, &lti.bd);
        self.zoh.push((key, lti, step));
        self.zoh.len() - 1
    }
}

/// Typical magnitude of each state: the largest |x_i| over 5 s unit-step responses of each
/// input, to 2 significant digits (1 where a state never moves). ME solvers scale their
/// absolute tolerance with it (FMPy: atol = rtol * nominal), and the states here span
/// 1e-5 m to 1e2 N.
fn state_nominals(spec: &PlantSpec) -> Vec<f64> {
    let (n, m) = (spec.n(), spec.m());
    let (ad, bd) = zoh(&flat(&spec.a), &flat(&spec.b), n, m, 1e-3);
    let mut peak = vec![0.0f64; n];
    for j in 0..m {
        let mut u = vec![0.0; m];
        u[j] = 1.0;
        let mut x = vec![0.0; n];
        let mut xn = vec![0.0; n];
        for _ in 0..5000 {
            matvec(&ad, &x, &mut xn);
            matvec_add(&bd, &u, &mut xn);
            std::mem::swap(&mut x, &mut xn);
            for (p, v) in peak.iter_mut().zip(&x) {
                if v.is_finite() {
                    *p = p.max(v.abs());
                }
            }
        }
    }
    peak.iter()
        .map(|&p| {
            if p > 0.0 && p.is_finite() {
                let e = p.log10().floor() - 1.0;
                (p / 10f64.powf(e)).round() * 10f64.powf(e)
            } else {
                1.0
            }
        })
        .map(|x: f64| format!("{x:.2e}").parse().unwrap())
        .collect()
}

/// Walks a JSON document and refuses an object with a key twice, naming where.
struct Unique(String);

impl<'de> serde::de::DeserializeSeed<'de> for Unique {
    type Value = ();
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> serde::de::Visitor<'de> for Unique {
    type Value = ();
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("any JSON value")
    }
    fn visit_map<M: serde::de::MapAccess<'de>>(self, mut m: M) -> Result<(), M::Error> {
        let mut seen = std::collections::HashSet::new();
        while let Some(k) = m.next_key::<String>()? {
            let at = if self.0.is_empty() { k.clone() } else { format!("{}.{k}", self.0) };
            if !seen.insert(k) {
                return Err(serde::de::Error::custom(format!("the key {at} appears twice (which one is meant?)")));
            }
            m.next_value_seed(Unique(at))?;
        }
        Ok(())
    }
    fn visit_seq<S: serde::de::SeqAccess<'de>>(self, mut s: S) -> Result<(), S::Error> {
        let mut i = 0;
        while s.next_element_seed(Unique(format!("{}[{i}]", self.0)))?.is_some() {
            i += 1;
        }
        Ok(())
    }
    fn visit_bool<E>(self, _: bool) -> Result<(), E> {
        Ok(())
    }
    fn visit_i64<E>(self, _: i64) -> Result<(), E> {
        Ok(())
    }
    fn visit_u64<E>(self, _: u64) -> Result<(), E> {
        Ok(())
    }
    fn visit_f64<E>(self, _: f64) -> Result<(), E> {
        Ok(())
    }
    fn visit_str<E>(self, _: &str) -> Result<(), E> {
        Ok(())
    }
    fn visit_unit<E>(self) -> Result<(), E> {
        Ok(())
    }
}

/// Unit of d/dt of a quantity in `u`.
fn per_second(u: &str) -> String {
    match u {
        "" => String::new(),
        "m/s" => "m/s^2".into(),
        "m/s^2" => "m/s^3".into(),
        _ if u.ends_with("/s") => format!("{u}^2"),
        _ => format!("{u}/s"),
    }
}

fn documentation(spec: &PlantSpec) -> String {
    let (n, m, p) = (spec.n(), spec.m(), spec.p());
    let row = |names: Vec<String>, units: &[String]| -> String {
        // names and units come from a plant file (or a rig's CSV header through identify)
        let esc = fmu_template::xml::escape;
        names.iter().enumerate().map(|(i, s)| format!("<code>{}</code> [{}]", esc(s), esc(unit(units, i)))).collect::<Vec<_>>().join(", ")
    };
    format!(
        "<h2>Equations</h2>\n<pre>dx/dt = A x + B u\n    y = C x + D u</pre>\n\
<p>{n} states, {m} inputs, {p} outputs. Matrices are parameters (FMI 3.0: arrays <code>A</code> [{n}x{n}], <code>B</code> [{n}x{m}], <code>C</code> [{p}x{n}], <code>D</code> [{p}x{m}], row-major; FMI 2.0: scalars <code>A[i,j]</code>), so another model of the same size loads by start values alone. {}</p>\n\
<p>Inputs: {}.<br>Outputs: {}.<br>States (<code>x_*</code>): {}.</p>\n\
<h2>Co-Simulation</h2><p>Exact zero-order hold: over a communication step h with inputs held, <code>x(t+h) = Ad x(t) + Bd u(t)</code> with <code>[[Ad, Bd], [0, I]] = expm([[A, B], [0, 0]] h)</code>, cached per step size. Outputs at a communication point are <code>C x + D u</code> with the inputs set at that point.</p>\n\
<h2>Model Exchange</h2><p>(In Co-Simulation the <code>der(x_*)</code> locals are not evaluated.) Continuous states <code>x_*</code>, derivatives <code>der(x_*)</code>, nominals 1, directional and adjoint derivatives (the matrix entries). No events.</p>\n\
<h2>Default model</h2><p>The default matrices are a <em>surrogate</em> of the active-suspension rig of Haemers et al., Machines 2021, 9(3), 55, built from the paper's published parameters and frequency-response points. They are not the paper's identified model.</p>",
        if spec.d.iter().flatten().all(|&x| x == 0.0) {
            "This FMU was exported with D = 0 and declares no direct feedthrough; a non-zero D is refused at initialisation (export another FMU with <code>codesign fmu build --plant FILE</code>)."
        } else {
            "Outputs depend directly on the inputs (D is non-zero)."
        },
        row(spec.inputs(), &spec.input_units),
        row(spec.outputs(), &spec.output_units),
        row(spec.states(), &spec.state_units),
    )
}

impl Model for Plant {
    fn new(resources: Option<&Path>) -> Result<Self, ModelError> {
        let spec = match resources.map(|r| r.join(RESOURCE)).filter(|p| p.exists()) {
            Some(p) => PlantSpec::load(&p).map_err(|e| ModelError::File { file: RESOURCE.into(), reason: e.to_string() })?,
            None => PlantSpec::surrogate(),
        };
        Ok(Plant::from_spec(&spec))
    }

    fn info(&self) -> &ModelInfo {
        &self.info
    }

    fn prepare(&mut self, v: &mut Values) -> Result<(), ModelError> {
        let start = self.a.slot;
        let end = self.d.slot + self.d.len;
        let now = &v.0[start..end];
        if now != self.mats.as_slice() {
            if self.no_feedthrough {
                if let Some(k) = v.slice(self.d).iter().position(|&x| x != 0.0) {
                    return Err(ModelError::Parameter {
                        name: format!("D[{},{}]", k / self.m + 1, k % self.m + 1),
                        value: v.slice(self.d)[k],
                        reason: "this FMU was exported with D = 0 (no direct feedthrough in its model structure); export a plant FMU with your D: codesign fmu build --plant FILE".into(),
                    });
                }
            }
            self.mats = now.to_vec();
            self.zoh.clear();
            let (a, b, c, d) = self.split();
            let (n, m, p) = (self.n, self.m, self.p);
            self.cont = Continuous::new(DiscreteLti {
                ad: Sparse::from_dense(a, n, n),
                bd: Sparse::from_dense(b, n, m),
                c: Sparse::from_dense(c, p, n),
                d: Sparse::from_dense(d, p, m),
            });
        }
        Ok(())
    }

    fn configure(&mut self, interface: fmu_template::Interface) {
        self.me = interface == fmu_template::Interface::ModelExchange;
    }

    fn outputs(&mut self, v: &mut Values, _t: f64) {
        // y = C x + D u; der(x) = A x + B u (the continuous system's "step" is its derivative),
        // which Co-Simulation never needs. Computed into scratch, then written: the values
        // cannot be read and written through one borrow, and y is shorter than (x, u).
        let (x, u) = (v.slice(self.x), v.slice(self.u));
        let c = &self.cont;
        c.out.apply(&c.lti.c, &c.lti.d, x, u, &mut self.sy);
        if self.me {
            c.der.apply(&c.lti.ad, &c.lti.bd, x, u, &mut self.sx);
            v.slice_mut(self.dx).copy_from_slice(&self.sx);
        }
        v.slice_mut(self.y).copy_from_slice(&self.sy);
    }

    fn do_step(&mut self, v: &mut Values, t: f64, h: f64) -> Result<(), ModelError> {
        let k = self.zoh_for(h);
        let x = self.x;
        let (_, lti, step) = &self.zoh[k];
        step.apply(&lti.ad, &lti.bd, v.slice(x), v.slice(self.u), &mut self.sx);
        // checked before the states change: a step that cannot be taken leaves them as they were
        if let Some(i) = self.sx.iter().position(|s| !s.is_finite()) {
            let name = self.info.vars[self.x.index + i].name.clone();
            return Err(ModelError::Step { name, value: self.sx[i], t: t + h, reason: "the plant diverges for these inputs or this step" });
        }
        v.slice_mut(x).copy_from_slice(&self.sx);
        Ok(())
    }

    fn derivatives(&mut self, v: &Values, dx: &mut [f64]) {
        dx.copy_from_slice(v.slice(self.dx));
    }

    fn partial(&self, _v: &Values, unknown: usize, known: usize) -> Option<f64> {
        let (n, m) = (self.n, self.m);
        let (a, b, c, d) = self.split();
        let in_x = known >= self.x.slot && known < self.x.slot + n;
        let in_u = known >= self.u.slot && known < self.u.slot + m;
        let row = |base: usize, len: usize| (unknown >= base && unknown < base + len).then(|| unknown - base);
        if let Some(i) = row(self.dx.slot, n) {
            if in_x {
                return Some(a[i * n + known - self.x.slot]);
            }
            if in_u {
                return Some(b[i * m + known - self.u.slot]);
            }
        }
        if let Some(i) = row(self.y.slot, self.p) {
            if in_x {
                return Some(c[i * n + known - self.x.slot]);
            }
            if in_u {
                return Some(if self.no_feedthrough { 0.0 } else { d[i * m + known - self.u.slot] });
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A key given twice is refused by name (JSON itself keeps the last one).
    #[test]
    fn a_key_twice_is_refused() {
        let json = PlantSpec::surrogate().to_json();
        let twice = json.replacen("\"A\":", "\"A\": [[0.0]], \"A\":", 1);
        let e = PlantSpec::parse(&twice, "p.json").unwrap_err().to_string();
        assert!(e.contains("p.json") && e.contains("the key A appears twice"), "{e}");
        assert!(PlantSpec::parse(&json, "p.json").is_ok());
    }

    /// Names and units from a plant file reach the FMU's documentation escaped.
    #[test]
    fn the_documentation_escapes_what_a_plant_file_says() {
        let mut p = PlantSpec::surrogate();
        p.output_units[0] = "mm</code><script>alert(1)</script>".into();
        p.input_names[0] = "u<b>".into();
        let html = documentation(&p);
        assert!(!html.contains("<script") && !html.contains("<b>"), "{html}");
        assert!(html.contains("[mm&lt;/code&gt;&lt;script&gt;alert(1)&lt;/script&gt;]") && html.contains("<code>u&lt;b&gt;</code>"));
    }

    #[test]
    fn surrogate_has_the_documented_shape() {
        let s = PlantSpec::surrogate();
        assert_eq!((s.n(), s.m(), s.p()), (8, 4, 4));
        assert_eq!(s.inputs(), ["u_fr", "u_fl", "u_rr", "u_rl"]);
        assert_eq!(s.outputs(), ["z", "zdot", "zddot", "theta"]);
        let s4 = PlantSpec::surrogate_4state();
        assert_eq!((s4.n(), s4.m(), s4.p()), (4, 4, 4));
    }

    #[test]
    fn bad_shapes_are_named() {
        let e = PlantSpec::parse(r#"{"A": [[1, 2]], "B": [[1]], "C": [[1]], "D": [[0]]}"#, "x.json").unwrap_err().to_string();
        assert!(e.contains("A row 1 has 2 entries, expected 1"), "{e}");
        let e = PlantSpec::parse("A = [[0.0]]\nB = [[1.0]]\nC = [[1.0]]\nD = [[0.0]]\ninput_names = ['a', 'b']\n", "p.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("input_names has 2 entries, expected 1"), "{e}");
        let ok = PlantSpec::parse("A = [[-1.0]]\nB = [[1.0]]\nC = [[1.0]]\nD = [[0.0]]\n", "p.toml").unwrap();
        assert_eq!(ok.states(), ["x1"]);
    }
}
