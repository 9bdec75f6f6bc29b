//! The hardware catalogue and the search space as data (docs/method.md §5-6): actuator
//! classes (output limit, cost), sensor and loop costs, the gain bounds, the controller's
//! sample period and delay. The paper's is embedded (`data/catalogue_paper.toml`); a user's
//! rig brings its own. Costs are in percent of the most expensive configuration the
//! catalogue allows (the largest class on both axles, both sensors, both loops).

use crate::design::{class_index, gain_index, Design, Loop, AXLES, LOOPS};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Actuator classes a catalogue may have (the controller FMU carries this many limit and
/// cost parameters).
pub const MAX_CLASSES: usize = 8;

/// The paper's catalogue, as shipped.
pub const PAPER_TOML: &str = include_str!("../data/catalogue_paper.toml");

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Actuator {
    #[serde(default)]
    pub name: String,
    /// the largest output [Nm]
    pub limit_nm: f64,
    /// raw cost per axle
    pub cost: f64,
}

/// Upper bounds of the gains per loop and term (lower bounds are 0), on both axles.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    pub kp_z: f64,
    pub ki_z: f64,
    pub kd_z: f64,
    pub kp_zdd: f64,
    pub ki_zdd: f64,
    pub kd_zdd: f64,
}

impl Bounds {
    /// (kp, ki, kd) bounds of loop `l`.
    pub fn of(&self, l: Loop) -> [f64; 3] {
        match l {
            Loop::Z => [self.kp_z, self.ki_z, self.kd_z],
            Loop::Zdd => [self.kp_zdd, self.ki_zdd, self.kd_zdd],
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Catalogue {
    #[serde(default)]
    pub name: String,
    /// controller sample period [s]
    pub sample_period: f64,
    /// delay of the control effort [samples]
    pub delay_samples: usize,
    pub sensor_z_cost: f64,
    pub sensor_zdd_cost: f64,
    /// raw cost of each PID loop
    pub loop_cost: f64,
    /// classes 1..=n (class 0: no actuator)
    #[serde(rename = "actuator")]
    pub actuators: Vec<Actuator>,
    pub bounds: Bounds,
}

/// Why a catalogue was refused, naming the file and field.
#[derive(Debug, thiserror::Error)]
pub enum CatalogueError {
    #[error("cannot read catalogue {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error(transparent)]
    Toml(#[from] crate::TomlError),
    #[error("{origin}: {why}")]
    Invalid { origin: String, why: String },
}

impl Catalogue {
    /// The paper's catalogue (parsed once).
    pub fn paper() -> &'static Catalogue {
        static PAPER: OnceLock<Catalogue> = OnceLock::new();
        PAPER.get_or_init(|| Catalogue::parse(PAPER_TOML, "the embedded catalogue").expect("the embedded catalogue is valid"))
    }

    pub fn parse(text: &str, origin: &str) -> Result<Catalogue, CatalogueError> {
        let c: Catalogue = toml::from_str(text).map_err(|e| crate::TomlError::new(origin, text, &e))?;
        c.validate().map_err(|why| CatalogueError::Invalid { origin: origin.into(), why })?;
        Ok(c)
    }

    pub fn load(path: &Path) -> Result<Catalogue, CatalogueError> {
        let text = std::fs::read_to_string(path).map_err(|source| CatalogueError::Read { path: path.into(), source })?;
        Catalogue::parse(&text, &format!("catalogue {}", path.display()))
    }

    /// Every number finite and >= 0, 1..=MAX_CLASSES classes, a positive sample period.
    fn validate(&self) -> Result<(), String> {
        let n = self.actuators.len();
        if n == 0 || n > MAX_CLASSES {
            return Err(format!("{n} actuator classes; a catalogue has 1 to {MAX_CLASSES}"));
        }
        let mut numbers: Vec<(String, f64)> = vec![
            ("sensor_z_cost".into(), self.sensor_z_cost),
            ("sensor_zdd_cost".into(), self.sensor_zdd_cost),
            ("loop_cost".into(), self.loop_cost),
        ];
        for (i, a) in self.actuators.iter().enumerate() {
            numbers.push((format!("actuator {} limit_nm", i + 1), a.limit_nm));
            numbers.push((format!("actuator {} cost", i + 1), a.cost));
        }
        for l in LOOPS {
            for (t, b) in ["kp", "ki", "kd"].iter().zip(self.bounds.of(l)) {
                numbers.push((format!("bounds.{t}_{}", if l == Loop::Z { "z" } else { "zdd" }), b));
            }
        }
        if let Some((k, v)) = numbers.iter().find(|(_, v)| !(v.is_finite() && *v >= 0.0)) {
            return Err(format!("{k} = {v} must be a finite number >= 0"));
        }
        if !(self.sample_period > 0.0 && self.sample_period.is_finite()) {
            return Err(format!("sample_period = {} must be a positive number of seconds", self.sample_period));
        }
        if self.delay_samples > crate::controller::MAX_DELAY {
            return Err(format!("delay_samples = {} is more than {}", self.delay_samples, crate::controller::MAX_DELAY));
        }
        if !self.full_cost().is_finite() {
            // each cost finite, their sum not: every percentage would read NaN
            return Err(format!(
                "the full configuration costs {} (the costs add up past what a number holds): use smaller units",
                self.full_cost()
            ));
        }
        if self.full_cost() <= 0.0 {
            return Err("every cost is 0: cost percentages need a configuration that costs something".into());
        }
        Ok(())
    }

    /// Actuator classes, not counting class 0.
    pub fn classes(&self) -> usize {
        self.actuators.len()
    }

    /// The output limit of class `c` [Nm] (class 0 and unknown classes: 0).
    #[inline]
    pub fn limit(&self, c: u8) -> f64 {
        if c == 0 {
            0.0
        } else {
            self.actuators.get(c as usize - 1).map_or(0.0, |a| a.limit_nm)
        }
    }

    fn class_cost(&self, c: u8) -> f64 {
        if c == 0 {
            0.0
        } else {
            self.actuators.get(c as usize - 1).map_or(0.0, |a| a.cost)
        }
    }

    /// Raw cost of the most expensive configuration.
    pub fn full_cost(&self) -> f64 {
        let top = self.actuators.iter().map(|a| a.cost).fold(0.0, f64::max);
        2.0 * top + self.sensor_z_cost + self.sensor_zdd_cost + 2.0 * self.loop_cost
    }

    /// Cost of a hardware choice in percent of [`Catalogue::full_cost`].
    pub fn cost_of(&self, classes: [u8; 2], sen_z: bool, sen_zdd: bool, cl_z: bool, cl_zdd: bool) -> f64 {
        let raw = self.class_cost(classes[0])
            + self.class_cost(classes[1])
            + self.sensor_z_cost * sen_z as i32 as f64
            + self.sensor_zdd_cost * sen_zdd as i32 as f64
            + self.loop_cost * (cl_z as i32 + cl_zdd as i32) as f64;
        100.0 * raw / self.full_cost()
    }

    /// Cost of a design in percent (as bought: switches as set, see `optimise::canonical`).
    pub fn cost_percent(&self, d: &Design) -> f64 {
        self.cost_of([d.i_act_f, d.i_act_r], d.b_sen_z, d.b_sen_zdd, d.b_cl_z, d.b_cl_zdd)
    }

    /// Bounds of the 18 genes in design-key order: (lower, upper, integer).
    pub fn design_bounds(&self) -> [(f64, f64, bool); 18] {
        let mut b = [(0.0, 1.0, true); 18];
        for a in AXLES {
            b[class_index(a)] = (0.0, self.classes() as f64, true);
        }
        for l in LOOPS {
            for a in AXLES {
                for (k, hi) in self.bounds.of(l).into_iter().enumerate() {
                    b[gain_index(l, a) + k] = (0.0, hi, false);
                }
            }
        }
        b
    }

    /// The first gain of `d` above its bound, as (key, value, bound); a class beyond the
    /// catalogue as (key, class, classes).
    pub fn outside(&self, d: &Design) -> Option<(&'static str, f64, f64)> {
        let v = d.to_vec();
        let b = self.design_bounds();
        (0..18).find(|&i| v[i] > b[i].1).map(|i| (crate::DESIGN_KEYS[i], v[i], b[i].1))
    }

    /// Does the design use a class this catalogue has?
    pub fn has_classes(&self, d: &Design) -> bool {
        AXLES.iter().all(|&a| (d.class(a) as usize) <= self.classes())
    }

    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("a catalogue serialises")
    }

    /// Is this the paper's catalogue?
    pub fn is_paper(&self) -> bool {
        self == Catalogue::paper()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_catalogue_gives_the_method_md_costs() {
        let c = Catalogue::paper();
        assert_eq!(c.full_cost(), 95.7);
        let cost = |f, r| c.cost_of([f, r], false, true, false, true);
        for (f, r, want) in [(0, 1, 12.6), (1, 1, 18.6), (1, 2, 27.6), (2, 2, 36.6), (3, 2, 66.5), (3, 3, 96.3)] {
            assert!((cost(f, r) - want).abs() < 0.05, "[{f},{r}]: {} vs {want}", cost(f, r));
        }
        assert_eq!((c.limit(0), c.limit(1), c.limit(2), c.limit(3), c.limit(4)), (0.0, 1.0, 2.0, 5.0, 0.0));
        let b = c.design_bounds();
        assert_eq!((b[0].1, b[6].1, b[12].1, b[13].1), (3.0, 2.0, 0.05, 0.01));
    }

    #[test]
    fn bad_catalogues_are_named() {
        let e = Catalogue::parse("sample_period = 0.001\ndelay_samples = 2\nsensor_z_cost = 1\nsensor_zdd_cost = 1\nloop_cost = -1\nactuator = [{limit_nm = 1, cost = 1}]\n[bounds]\nkp_z = 1\nki_z = 1\nkd_z = 1\nkp_zdd = 1\nki_zdd = 1\nkd_zdd = 1\n", "c.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("loop_cost = -1 must be a finite number >= 0"), "{e}");
        let e = Catalogue::parse("name = 3\n", "c.toml").unwrap_err().to_string();
        assert!(e.contains("c.toml line 1"), "{e}");
        // each cost finite, the total not
        let huge = "sample_period = 0.001\ndelay_samples = 2\nsensor_z_cost = 1e308\nsensor_zdd_cost = 1e308\nloop_cost = 1\nactuator = [{limit_nm = 1, cost = 1e308}]\n[bounds]\nkp_z = 1\nki_z = 1\nkd_z = 1\nkp_zdd = 1\nki_zdd = 1\nkd_zdd = 1\n";
        let e = Catalogue::parse(huge, "c.toml").unwrap_err().to_string();
        assert!(e.contains("c.toml") && e.contains("the costs add up past what a number holds"), "{e}");
    }
}
