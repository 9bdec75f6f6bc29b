//! A system: components (an FMU each, with start values), connections by name, a
//! communication step and a stop time. Read from a small TOML form (SSP 1.0 in `ssp.rs`).
//!
//! ```toml
//! step = 0.001          # communication step [s]
//! stop = 30.0           # stop time [s]
//! design = "controller" # the component that receives a design's 18 parameters
//!
//! [[component]]
//! name = "plant"
//! fmu = "fmi2/SuspensionPlant.fmu"  # relative to this file
//! interface = "cs"                  # or "me": integrated by the master
//! solver = "rk4"                    # ME: "rk4" (fixed, `substeps` per step) or "dopri5" (adaptive)
//! start = { }                       # parameter and input start values by name
//!
//! [[connection]]
//! from = "controller.u_fr"
//! to = "plant.u_fr"
//!
//! [probes]              # which signals the evaluation reads (defaults shown)
//! z = "plant.z"
//! zddot = "plant.zddot"
//! ```

use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The default system (our three FMUs, the paper's settings), shipped as an example file.
pub const DEFAULT_SYSTEM: &str = include_str!("../examples/default_system.toml");

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemSpec {
    pub step: f64,
    pub stop: f64,
    #[serde(default = "default_design")]
    pub design: String,
    #[serde(rename = "component", default)]
    pub components: Vec<ComponentSpec>,
    #[serde(rename = "connection", default)]
    pub connections: Vec<ConnectionSpec>,
    #[serde(default)]
    pub probes: Probes,
    /// "gauss-seidel" (the default, see cosim.rs) or "jacobi": every component gets the
    /// connection values of the previous communication point, all step, then outputs are
    /// read (the order of fmpy.ssp and of libcosim's fixed-step algorithm)
    #[serde(default = "default_order")]
    pub order: String,
    /// Record the outputs of input-free Co-Simulation components (the road) in the first
    /// complete evaluation and replay them in later ones instead of stepping those FMUs
    /// (cosim.rs, "Replay"); false steps every component in every evaluation
    #[serde(default = "default_replay")]
    pub replay: bool,
    /// Folder that relative FMU paths start from (the system file's folder).
    #[serde(skip)]
    pub base: PathBuf,
}

fn default_order() -> String {
    "gauss-seidel".into()
}

fn default_replay() -> bool {
    true
}

fn default_design() -> String {
    "controller".into()
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComponentSpec {
    pub name: String,
    pub fmu: PathBuf,
    #[serde(default = "default_interface")]
    pub interface: String,
    #[serde(default = "default_solver")]
    pub solver: String,
    #[serde(default = "default_substeps")]
    pub substeps: usize,
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    #[serde(default)]
    pub start: BTreeMap<String, toml::Value>,
}

fn default_interface() -> String {
    "cs".into()
}
fn default_solver() -> String {
    "rk4".into()
}
fn default_substeps() -> usize {
    10
}
fn default_tolerance() -> f64 {
    1e-10
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConnectionSpec {
    pub from: String,
    pub to: String,
}

/// Signals an evaluation reads, as "component.variable".
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Probes {
    pub z: String,
    pub zddot: String,
    pub u: [String; 4],
    pub d: [String; 4],
}

impl Default for Probes {
    fn default() -> Self {
        let c = ["fr", "fl", "rr", "rl"];
        Probes {
            z: "plant.z".into(),
            zddot: "plant.zddot".into(),
            u: c.map(|c| format!("controller.u_{c}")),
            d: c.map(|c| format!("road.d_{c}")),
        }
    }
}

impl SystemSpec {
    pub fn parse(text: &str, origin: &str, base: &Path) -> Result<SystemSpec, String> {
        let mut s: SystemSpec = toml::from_str(text).map_err(|e| suspension_models::toml_error(origin, text, &e))?;
        s.base = base.to_path_buf();
        s.validate().map_err(|e| format!("{origin}: {e}"))?;
        Ok(s)
    }

    pub fn load(path: &Path) -> Result<SystemSpec, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read system file {}: {e}", path.display()))?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        SystemSpec::parse(&text, &path.display().to_string(), &base)
    }

    /// The embedded default system over the FMUs in `fmu_dir` (FMI `version`).
    pub fn default_system(fmu_dir: &Path, version: u8) -> SystemSpec {
        let text = DEFAULT_SYSTEM.replace("fmi2/", &format!("fmi{version}/"));
        SystemSpec::parse(&text, "default system", fmu_dir).expect("the embedded system is valid")
    }

    /// Puts another FMU in place of component `name`; `map` renames that component's
    /// variables in the connections and probes (system name -> FMU name).
    pub fn swap(&mut self, name: &str, fmu: PathBuf, interface: Option<&str>, solver: Option<&str>, map: &[(String, String)]) -> Result<(), String> {
        let c = self.components.iter_mut().find(|c| c.name == name).ok_or_else(|| format!("the system has no component '{name}' to swap"))?;
        c.fmu = std::path::absolute(&fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
        c.start.clear();
        if let Some(i) = interface {
            c.interface = i.to_string();
        }
        if let Some(s) = solver {
            c.solver = s.to_string();
        }
        let rename = |end: &mut String| {
            if let Ok((comp, var)) = split(end) {
                if comp == name {
                    if let Some((_, to)) = map.iter().find(|(from, _)| from == var) {
                        *end = format!("{comp}.{to}");
                    }
                }
            }
        };
        for conn in &mut self.connections {
            rename(&mut conn.from);
            rename(&mut conn.to);
        }
        let p = &mut self.probes;
        for end in [&mut p.z, &mut p.zddot].into_iter().chain(p.u.iter_mut()).chain(p.d.iter_mut()) {
            rename(end);
        }
        self.validate()
    }

    pub fn fmu_path(&self, c: &ComponentSpec) -> PathBuf {
        if c.fmu.is_absolute() {
            c.fmu.clone()
        } else {
            self.base.join(&c.fmu)
        }
    }

    pub fn validate(&self) -> Result<(), String> {
        if !matches!(self.order.as_str(), "gauss-seidel" | "jacobi") {
            return Err(format!("order = '{}' (expected \"gauss-seidel\" or \"jacobi\")", self.order));
        }
        if !(self.step > 0.0 && self.step.is_finite()) {
            return Err(format!("step = {} must be a positive number of seconds", self.step));
        }
        if !(self.stop >= self.step && self.stop.is_finite()) {
            return Err(format!("stop = {} must be at least one step ({})", self.stop, self.step));
        }
        let mut names: Vec<&str> = self.components.iter().map(|c| c.name.as_str()).collect();
        if names.is_empty() {
            return Err("the system has no [[component]]".into());
        }
        names.sort();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(format!("component name '{}' is used twice", w[0]));
        }
        for c in &self.components {
            if c.name.is_empty() || c.name.contains('.') {
                return Err(format!("component name '{}' must be non-empty and contain no '.'", c.name));
            }
            if !matches!(c.interface.as_str(), "cs" | "me") {
                return Err(format!("component '{}': interface = '{}' (expected \"cs\" or \"me\")", c.name, c.interface));
            }
            if !matches!(c.solver.as_str(), "rk4" | "dopri5") {
                return Err(format!("component '{}': solver = '{}' (expected \"rk4\" or \"dopri5\")", c.name, c.solver));
            }
            if c.substeps == 0 {
                return Err(format!("component '{}': substeps must be at least 1", c.name));
            }
        }
        for conn in &self.connections {
            for end in [&conn.from, &conn.to] {
                let (comp, _) = split(end).map_err(|e| format!("connection {} -> {}: {e}", conn.from, conn.to))?;
                if !self.components.iter().any(|c| c.name == comp) {
                    return Err(format!("connection {} -> {}: no component '{comp}'", conn.from, conn.to));
                }
            }
        }
        let mut targets: Vec<&str> = self.connections.iter().map(|c| c.to.as_str()).collect();
        targets.sort();
        if let Some(w) = targets.windows(2).find(|w| w[0] == w[1]) {
            return Err(format!("input '{}' is connected twice", w[0]));
        }
        Ok(())
    }
}

/// "component.variable" -> (component, variable); the variable may itself contain dots.
pub fn split(s: &str) -> Result<(&str, &str), String> {
    s.split_once('.').filter(|(a, b)| !a.is_empty() && !b.is_empty()).ok_or_else(|| format!("'{s}' is not of the form component.variable"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_system_parses() {
        let s = SystemSpec::default_system(Path::new("/x"), 3);
        assert_eq!(s.components.len(), 3);
        assert_eq!(s.connections.len(), 10);
        assert!(s.fmu_path(&s.components[0]).starts_with("/x/fmi3"));
    }

    #[test]
    fn bad_systems_are_named() {
        let bad = |t: &str| SystemSpec::parse(t, "s.toml", Path::new(".")).unwrap_err();
        assert!(bad("step = 0.0\nstop = 1.0\n[[component]]\nname='a'\nfmu='a.fmu'\n").contains("step = 0"));
        assert!(bad("step = 0.1\nstop = 1.0\n").contains("no [[component]]"));
        let e = bad("step = 0.1\nstop = 1.0\n[[component]]\nname='a'\nfmu='a.fmu'\n[[connection]]\nfrom='a.y'\nto='b.u'\n");
        assert!(e.contains("no component 'b'"), "{e}");
        let e = bad("step = 0.1\nstop = 1.0\n[[component]]\nname='a'\nfmu='a.fmu'\ninterface='xx'\n");
        assert!(e.contains("interface = 'xx'"), "{e}");
        let e = bad("step = 0.1\nstop = 1.0\nfoo = 1\n");
        assert!(e.contains("unknown field `foo`"), "{e}");
    }
}
