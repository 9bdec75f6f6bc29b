//! The closed loop through FMUs: road -> controller -> plant, Co-Simulation, fixed step.
//!
//! Step order (Gauss-Seidel along the signal flow), at each communication point t_k:
//! 1. read the road's `d_*` and the plant's `z`, `zddot` (plant outputs at t_k);
//! 2. set them on the controller and read its `u_*` (the controller's sample at t_k);
//! 3. set `u_*` on the plant;
//! 4. step road, controller and plant from t_k to t_k + h.
//! With the plant's D = 0 this reproduces the reference equations exactly.

use crate::fmu::{Fmu, FmiError, Kind, LoadError, Slave, VarType};
use crate::native::{Accum, Trace, DIVERGENCE_MM_S2};
use suspension_models::{Design, DESIGN_KEYS};

const CORNERS: [&str; 4] = ["fr", "fl", "rr", "rl"];

/// Value references the loop needs, resolved by name and checked for type once.
struct Wiring {
    d_out: [u32; 4],
    y_out: [u32; 2],
    /// z, zddot, d_fr, d_fl, d_rr, d_rl
    ctrl_in: [u32; 6],
    u_out: [u32; 4],
    u_in: [u32; 4],
    fsat: [u32; 2],
    design: [(u32, VarType); 18],
}

fn real(f: &Fmu, name: &str) -> Result<u32, LoadError> {
    let v = f.var(name)?;
    if v.ty != VarType::Real {
        return Err(LoadError(format!("{}: '{name}' is {:?}, expected a Real/Float64", f.path.display(), v.ty)));
    }
    Ok(v.vr)
}

pub struct ClosedLoop {
    road: Box<dyn Slave>,
    ctrl: Box<dyn Slave>,
    plant: Box<dyn Slave>,
    w: Wiring,
    pub h: f64,
    pub samples: usize,
}

#[derive(Debug)]
pub enum EvalError {
    Fmi(FmiError),
}

impl std::fmt::Display for EvalError {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            EvalError::Fmi(e) => write!(f, "{e}"),
        }
    }
}

impl From<FmiError> for EvalError {
    fn from(e: FmiError) -> Self {
        EvalError::Fmi(e)
    }
}

impl ClosedLoop {
    pub fn new(plant: &Fmu, ctrl: &Fmu, road: &Fmu, h: f64, stop: f64) -> Result<ClosedLoop, LoadError> {
        let arr4 = |f: &Fmu, fmt: &dyn Fn(&str) -> String| -> Result<[u32; 4], LoadError> {
            let mut o = [0; 4];
            for (i, c) in CORNERS.iter().enumerate() {
                o[i] = real(f, &fmt(c))?;
            }
            Ok(o)
        };
        let mut design = [(0u32, VarType::Real); 18];
        for (i, k) in DESIGN_KEYS.iter().enumerate() {
            let v = ctrl.var(k)?;
            design[i] = (v.vr, v.ty);
        }
        let w = Wiring {
            d_out: arr4(road, &|c| format!("d_{c}"))?,
            y_out: [real(plant, "z")?, real(plant, "zddot")?],
            ctrl_in: {
                let d = arr4(ctrl, &|c| format!("d_{c}"))?;
                [real(ctrl, "z")?, real(ctrl, "zddot")?, d[0], d[1], d[2], d[3]]
            },
            u_out: arr4(ctrl, &|c| format!("u_{c}"))?,
            u_in: arr4(plant, &|c| format!("u_{c}"))?,
            fsat: [real(ctrl, "f_front_sat")?, real(ctrl, "f_rear_sat")?],
            design,
        };
        Ok(ClosedLoop {
            road: road.instantiate("road", Kind::CoSimulation, false)?,
            ctrl: ctrl.instantiate("controller", Kind::CoSimulation, false)?,
            plant: plant.instantiate("plant", Kind::CoSimulation, false)?,
            w,
            h,
            samples: (stop / h).round() as usize,
        })
    }

    fn set_design(&mut self, d: &Design) -> Result<(), FmiError> {
        let vals = d.to_vec();
        for (i, &(vr, ty)) in self.w.design.iter().enumerate() {
            match ty {
                VarType::Integer => self.ctrl.set_int(&[vr], &[vals[i] as i32])?,
                VarType::Boolean => self.ctrl.set_bool(&[vr], &[vals[i] != 0.0])?,
                _ => self.ctrl.set_real(&[vr], &[vals[i]])?,
            }
        }
        Ok(())
    }

    /// One evaluation from t = 0: reset, parameters, initialisation, stepping.
    pub fn run(&mut self, design: &Design, record: bool) -> Result<Trace, EvalError> {
        for s in [&mut self.road, &mut self.ctrl, &mut self.plant] {
            s.reset()?;
        }
        self.set_design(design)?;
        let stop = Some(self.samples as f64 * self.h);
        for s in [&mut self.road, &mut self.ctrl, &mut self.plant] {
            s.enter_init(0.0, stop, None)?;
        }
        for s in [&mut self.road, &mut self.ctrl, &mut self.plant] {
            s.exit_init()?;
        }
        let w = &self.w;
        let mut tr = Trace { ts: self.h, ..Default::default() };
        let mut acc = Accum::default();
        let (mut d, mut y, mut u, mut fs) = ([0.0; 4], [0.0; 2], [0.0; 4], [0.0; 2]);
        for k in 0..self.samples {
            let t = k as f64 * self.h;
            self.road.get_real(&w.d_out, &mut d)?;
            self.plant.get_real(&w.y_out, &mut y)?;
            let ins = [y[0], y[1], d[0], d[1], d[2], d[3]];
            self.ctrl.set_real(&w.ctrl_in, &ins)?;
            self.ctrl.get_real(&w.u_out, &mut u)?;
            self.plant.set_real(&w.u_in, &u)?;
            acc.add(y[1], &u, &d);
            if record {
                tr.zddot.push(y[1]);
                self.ctrl.get_real(&w.fsat, &mut fs)?;
                tr.z.push(y[0]);
                for i in 0..4 {
                    tr.u[i].push(u[i]);
                    tr.d[i].push(d[i]);
                }
                tr.f_sat[0].push(fs[0]);
                tr.f_sat[1].push(fs[1]);
            }
            if !y[1].is_finite() || y[1].abs() > DIVERGENCE_MM_S2 {
                tr.unstable_at = Some(k);
                break;
            }
            self.road.do_step(t, self.h)?;
            self.ctrl.do_step(t, self.h)?;
            self.plant.do_step(t, self.h)?;
        }
        tr.metrics = acc.metrics(self.samples, tr.unstable_at.is_some());
        Ok(tr)
    }
}

