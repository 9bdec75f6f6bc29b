//! The design space of docs/method.md §5-6: actuator class per axle, sensor and loop switches and
//! the 12 PID gains (their bounds and the hardware's cost are the catalogue's, `catalogue.rs`). The gains form one table, loop x
//! axle x term, in the paper's order; [`gain_index`] says where each block stands among the
//! 18 genes.

use crate::catalogue::{Catalogue, MAX_CLASSES};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The 18 design keys, in the paper's order.
pub const DESIGN_KEYS: [&str; 18] = [
    "i_act_f",
    "i_act_r",
    "b_sen_z",
    "b_sen_zdd",
    "b_cl_z",
    "b_cl_zdd",
    "kp_z_f",
    "ki_z_f",
    "kd_z_f",
    "kp_z_r",
    "ki_z_r",
    "kd_z_r",
    "kp_zdd_f",
    "ki_zdd_f",
    "kd_zdd_f",
    "kp_zdd_r",
    "ki_zdd_r",
    "kd_zdd_r",
];

/// The two control loops: on the position sensor and on the acceleration sensor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Loop {
    Z = 0,
    Zdd = 1,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axle {
    Front = 0,
    Rear = 1,
}

pub const LOOPS: [Loop; 2] = [Loop::Z, Loop::Zdd];
pub const AXLES: [Axle; 2] = [Axle::Front, Axle::Rear];

/// Gene index of an axle's actuator class.
pub fn class_index(a: Axle) -> usize {
    a as usize
}

/// Gene indices of a loop's sensor switch and loop switch.
pub fn switch_indices(l: Loop) -> (usize, usize) {
    (2 + l as usize, 4 + l as usize)
}

/// Gene index of the first gain (kp; then ki, kd) of loop `l` on axle `a`.
pub fn gain_index(l: Loop, a: Axle) -> usize {
    6 + 3 * (2 * l as usize + a as usize)
}

/// (name, paper symbol, upper bound, unit) of the 12 gains, in gene order.
/// (name, paper symbol, unit) of the 12 gains, in gene order.
pub const GAINS: [(&str, &str, &str); 12] = [
    ("kp_z_f", "Kp_z_f", "Nm/mm"),
    ("ki_z_f", "Ti_z_f", "Nm/(mm.s)"),
    ("kd_z_f", "Td_z_f", "Nm.s/mm"),
    ("kp_z_r", "Kp_z_r", "Nm/mm"),
    ("ki_z_r", "Ti_z_r", "Nm/(mm.s)"),
    ("kd_z_r", "Td_z_r", "Nm.s/mm"),
    ("kp_zdd_f", "Kp_zdd_f", "Nm.s2/mm"),
    ("ki_zdd_f", "Ti_zdd_f", "Nm.s/mm"),
    ("kd_zdd_f", "Td_zdd_f", "Nm.s3/mm"),
    ("kp_zdd_r", "Kp_zdd_r", "Nm.s2/mm"),
    ("ki_zdd_r", "Ti_zdd_r", "Nm.s/mm"),
    ("kd_zdd_r", "Td_zdd_r", "Nm.s3/mm"),
];

/// One point of the design space: the controller FMU's 18 parameters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Design {
    pub i_act_f: u8,
    pub i_act_r: u8,
    pub b_sen_z: bool,
    pub b_sen_zdd: bool,
    pub b_cl_z: bool,
    pub b_cl_zdd: bool,
    pub kp_z_f: f64,
    pub ki_z_f: f64,
    pub kd_z_f: f64,
    pub kp_z_r: f64,
    pub ki_z_r: f64,
    pub kd_z_r: f64,
    pub kp_zdd_f: f64,
    pub ki_zdd_f: f64,
    pub kd_zdd_f: f64,
    pub kp_zdd_r: f64,
    pub ki_zdd_r: f64,
    pub kd_zdd_r: f64,
}

/// Why a design was refused; each names the key (and the file).
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    #[error("cannot read design file {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error(transparent)]
    Toml(#[from] crate::TomlError),
    #[error("{key} = {value}: actuator classes are 0..{}", MAX_CLASSES)]
    Class { key: &'static str, value: u8 },
    #[error("{key} = {value}: gains are finite numbers >= 0")]
    Gain { key: &'static str, value: f64 },
    #[error("design file {path}: {source}")]
    File { path: PathBuf, source: Box<DesignError> },
    #[error("design file {path}: {why} (keys: i_act_f, i_act_r 0..3; b_sen_z, b_sen_zdd, b_cl_z, b_cl_zdd true/false or 1/0; the 12 gains kp/ki/kd_z/zdd_f/r)")]
    Fields { path: PathBuf, why: String },
}

impl Design {
    /// Values in [`DESIGN_KEYS`] order (integers and booleans as f64).
    pub fn to_vec(&self) -> [f64; 18] {
        let b = |x: bool| x as i32 as f64;
        [
            self.i_act_f as f64,
            self.i_act_r as f64,
            b(self.b_sen_z),
            b(self.b_sen_zdd),
            b(self.b_cl_z),
            b(self.b_cl_zdd),
            self.kp_z_f,
            self.ki_z_f,
            self.kd_z_f,
            self.kp_z_r,
            self.ki_z_r,
            self.kd_z_r,
            self.kp_zdd_f,
            self.ki_zdd_f,
            self.kd_zdd_f,
            self.kp_zdd_r,
            self.ki_zdd_r,
            self.kd_zdd_r,
        ]
    }

    pub fn from_vec(v: &[f64; 18]) -> Design {
        let mut d = Design { i_act_f: v[0] as u8, i_act_r: v[1] as u8, ..Default::default() };
        (d.b_sen_z, d.b_sen_zdd, d.b_cl_z, d.b_cl_zdd) = (v[2] != 0.0, v[3] != 0.0, v[4] != 0.0, v[5] != 0.0);
        for l in LOOPS {
            for a in AXLES {
                let i = gain_index(l, a);
                d.set_gains(l, a, [v[i], v[i + 1], v[i + 2]]);
            }
        }
        d
    }

    /// The actuator class on axle `a`.
    pub fn class(&self, a: Axle) -> u8 {
        match a {
            Axle::Front => self.i_act_f,
            Axle::Rear => self.i_act_r,
        }
    }

    /// Loop `l` acts: its sensor and its loop are both present.
    pub fn active(&self, l: Loop) -> bool {
        match l {
            Loop::Z => self.b_sen_z && self.b_cl_z,
            Loop::Zdd => self.b_sen_zdd && self.b_cl_zdd,
        }
    }

    /// Loop `l`'s switch (whether or not its sensor is there).
    pub fn loop_on(&self, l: Loop) -> bool {
        match l {
            Loop::Z => self.b_cl_z,
            Loop::Zdd => self.b_cl_zdd,
        }
    }

    /// Sets loop `l`'s sensor and loop switches.
    pub fn set_loop(&mut self, l: Loop, on: bool) {
        match l {
            Loop::Z => (self.b_sen_z, self.b_cl_z) = (on, on),
            Loop::Zdd => (self.b_sen_zdd, self.b_cl_zdd) = (on, on),
        }
    }

    /// (kp, ki, kd) of loop `l` on axle `a`.
    pub fn gains(&self, l: Loop, a: Axle) -> [f64; 3] {
        match (l, a) {
            (Loop::Z, Axle::Front) => [self.kp_z_f, self.ki_z_f, self.kd_z_f],
            (Loop::Z, Axle::Rear) => [self.kp_z_r, self.ki_z_r, self.kd_z_r],
            (Loop::Zdd, Axle::Front) => [self.kp_zdd_f, self.ki_zdd_f, self.kd_zdd_f],
            (Loop::Zdd, Axle::Rear) => [self.kp_zdd_r, self.ki_zdd_r, self.kd_zdd_r],
        }
    }

    pub fn set_gains(&mut self, l: Loop, a: Axle, g: [f64; 3]) {
        let slot = match (l, a) {
            (Loop::Z, Axle::Front) => (&mut self.kp_z_f, &mut self.ki_z_f, &mut self.kd_z_f),
            (Loop::Z, Axle::Rear) => (&mut self.kp_z_r, &mut self.ki_z_r, &mut self.kd_z_r),
            (Loop::Zdd, Axle::Front) => (&mut self.kp_zdd_f, &mut self.ki_zdd_f, &mut self.kd_zdd_f),
            (Loop::Zdd, Axle::Rear) => (&mut self.kp_zdd_r, &mut self.ki_zdd_r, &mut self.kd_zdd_r),
        };
        (*slot.0, *slot.1, *slot.2) = (g[0], g[1], g[2]);
    }

    /// Checks what a controller can run: actuator classes up to [`MAX_CLASSES`], gains finite
    /// and >= 0 (the controller FMU's min), naming the key. A catalogue's classes and bounds
    /// are its own checks (`Catalogue::outside`): they bind the optimiser, not a simulation.
    pub fn validate(&self) -> Result<(), DesignError> {
        for a in AXLES {
            if self.class(a) as usize > MAX_CLASSES {
                return Err(DesignError::Class { key: DESIGN_KEYS[class_index(a)], value: self.class(a) });
            }
        }
        let vals = self.to_vec();
        let first = gain_index(Loop::Z, Axle::Front);
        for (i, (key, ..)) in GAINS.iter().enumerate() {
            let x = vals[first + i];
            if !(x.is_finite() && x >= 0.0) {
                return Err(DesignError::Gain { key, value: x });
            }
        }
        Ok(())
    }

    /// A design file: TOML with any of the 18 keys (missing ones 0, the passive rig; switches
    /// true/false or 1/0), checked by [`Design::validate`].
    pub fn load(path: &Path) -> Result<Design, DesignError> {
        let text = std::fs::read_to_string(path).map_err(|source| DesignError::Read { path: path.into(), source })?;
        let origin = format!("design file {}", path.display());
        let mut table: toml::Table = toml::from_str(&text).map_err(|e| crate::TomlError::new(&origin, &text, &e))?;
        for key in ["b_sen_z", "b_sen_zdd", "b_cl_z", "b_cl_zdd"] {
            if let Some(toml::Value::Integer(i @ (0 | 1))) = table.get(key) {
                let b = *i == 1;
                table.insert(key.into(), toml::Value::Boolean(b));
            }
        }
        // a value of the wrong type, named by its key (the deserialiser's own error names none)
        let defaults = Design::default().parameters();
        for (key, value) in &table {
            let Some((_, want)) = defaults.iter().find(|(k, _)| k == key) else { continue };
            let fits = matches!((want, value), (toml::Value::Float(_), toml::Value::Float(_) | toml::Value::Integer(_)))
                || std::mem::discriminant(want) == std::mem::discriminant(value);
            if !fits {
                let kind = match want {
                    toml::Value::Float(_) => "a gain is a number (no quotes)",
                    toml::Value::Integer(_) => "an actuator class is a whole number",
                    _ => "a switch is true or false (or 1 or 0)",
                };
                return Err(DesignError::Fields { path: path.into(), why: format!("{key} = {value}: {kind}") });
            }
        }
        let d: Design =
            table.try_into().map_err(|e: toml::de::Error| DesignError::Fields { path: path.into(), why: e.message().to_string() })?;
        d.validate().map_err(|e| DesignError::File { path: path.into(), source: Box::new(e) })?;
        Ok(d)
    }

    /// The 18 parameters with the controller FMU's types (classes Integer, switches Boolean,
    /// gains Real: the fields' own), in [`DESIGN_KEYS`] order.
    pub fn parameters(&self) -> Vec<(&'static str, toml::Value)> {
        let toml::Value::Table(mut t) = toml::Value::try_from(self).expect("a design serialises") else {
            unreachable!("a struct serialises to a table")
        };
        DESIGN_KEYS.iter().map(|&k| (k, t.remove(k).expect("every design key is a field"))).collect()
    }

    /// A design file [`Design::load`] reads back exactly (every gain to its last bit).
    pub fn to_toml(&self, comment: &str) -> String {
        let mut s = format!("# {comment}\n");
        for (k, v) in self.parameters() {
            s.push_str(&format!("{k} = {v}\n"));
        }
        s
    }

    /// Cost on the paper's catalogue (`Catalogue::cost_percent` for another).
    pub fn cost_percent(&self) -> f64 {
        Catalogue::paper().cost_percent(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_design_file_reads_back_to_the_last_bit() {
        let d = Design {
            i_act_f: 2,
            i_act_r: 3,
            b_sen_zdd: true,
            b_cl_zdd: true,
            kp_zdd_f: 0.1 + 0.2,
            kd_zdd_r: 1.0 / 3.0,
            ki_z_r: 1e-14,
            ..Default::default()
        };
        let dir = std::env::temp_dir().join(format!("design-roundtrip-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("design.toml");
        std::fs::write(&f, d.to_toml("a test")).unwrap();
        let back = Design::load(&f).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(back.to_vec().map(f64::to_bits), d.to_vec().map(f64::to_bits));
        let p = d.parameters();
        assert_eq!((p[1].1.as_integer(), p[3].1.as_bool(), p[16].1.as_float()), (Some(3), Some(true), Some(0.0)));
    }

    #[test]
    fn a_full_design_costs_100_percent_and_the_passive_rig_0() {
        let full = Design { i_act_f: 3, i_act_r: 3, b_sen_z: true, b_sen_zdd: true, b_cl_z: true, b_cl_zdd: true, ..Default::default() };
        assert!((full.cost_percent() - 100.0).abs() < 1e-12);
        assert_eq!(Design::default().cost_percent(), 0.0);
    }

    #[test]
    fn the_gain_table_is_the_key_order() {
        for l in LOOPS {
            for a in AXLES {
                let i = gain_index(l, a);
                let (lp, ax) = (["z", "zdd"][l as usize], ["f", "r"][a as usize]);
                assert_eq!(DESIGN_KEYS[i..i + 3], [format!("kp_{lp}_{ax}"), format!("ki_{lp}_{ax}"), format!("kd_{lp}_{ax}")]);
                assert_eq!(GAINS[i - 6].0, DESIGN_KEYS[i]);
            }
        }
        let v: [f64; 18] = std::array::from_fn(|i| {
            if i < 2 {
                2.0
            } else if i < 6 {
                1.0
            } else {
                i as f64 * 1e-3
            }
        });
        assert_eq!(Design::from_vec(&v).to_vec(), v);
        assert_eq!((switch_indices(Loop::Zdd), class_index(Axle::Rear)), ((3, 5), 1));
    }
}
