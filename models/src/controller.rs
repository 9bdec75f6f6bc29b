//! SuspensionController: the paper's PID control architecture (docs/method.md §5-6).
//!
//! Two optional platform sensors (z, zddot), each with an optional PID loop applied
//! separately to the front and the rear axle; the axle's effort saturates at its actuator
//! class's limit, is delayed by `delay_samples`, and the road force `d_i` is added after
//! saturation. Sampled at `sample_period`: Co-Simulation steps through the samples,
//! Model Exchange handles them as time events.
//!
//! Per sample k (sensor units mm and mm/s^2; e = -z or -zddot):
//! `I[k] = I[k-1] + Ts e[k]`, `D[k] = (e[k] - e[k-1]) / Ts`, `f = kp e + ki I + kd D`
//! (e[-1] = 0, I[-1] = 0), `u_i[k] = sat(f_axle[k - delay], limit) + d_i[k]`, f[k < 0] = 0.

use crate::catalogue::{Actuator, Catalogue, MAX_CLASSES};
use crate::design::{Design, GAINS};
use fmu_template::{Model, ModelError, ModelInfo, Values, Var, VarId, TIME_EPS};
use std::path::Path;

pub const MAX_DELAY: usize = 100;

/// The units of the controller's sensor inputs (z, zddot): its gains are per these, so a
/// plant in other units is converted into them at the connections.
pub const SENSOR_UNITS: [(&str, &str); 2] = [("z", "mm"), ("zddot", "mm/s^2")];
/// The unit of the controller's efforts (u_fr ... u_rl) and of the road's disturbances.
pub const EFFORT_UNIT: &str = "Nm";

/// Discrete PID state shared by front and rear loops (they see the same error signals).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PidState {
    pub i_z: f64,
    pub i_a: f64,
    pub e_z: f64,
    pub e_a: f64,
}

/// One controller sample: returns (f_front, f_rear) before saturation and the next PID state.
/// The one implementation of the control law, used by the FMU and by the native path.
#[inline]
pub fn pid_sample(d: &Design, ts: f64, s: &PidState, z: f64, zddot: f64) -> ((f64, f64), PidState) {
    let (e_z, e_a) = (-z, -zddot);
    let n = PidState { i_z: s.i_z + ts * e_z, i_a: s.i_a + ts * e_a, e_z, e_a };
    let (d_z, d_a) = ((e_z - s.e_z) / ts, (e_a - s.e_a) / ts);
    let (mut f, mut r) = (0.0, 0.0);
    if d.b_sen_z && d.b_cl_z {
        f += d.kp_z_f * e_z + d.ki_z_f * n.i_z + d.kd_z_f * d_z;
        r += d.kp_z_r * e_z + d.ki_z_r * n.i_z + d.kd_z_r * d_z;
    }
    if d.b_sen_zdd && d.b_cl_zdd {
        f += d.kp_zdd_f * e_a + d.ki_zdd_f * n.i_a + d.kd_zdd_f * d_a;
        r += d.kp_zdd_r * e_a + d.ki_zdd_r * n.i_a + d.kd_zdd_r * d_a;
    }
    ((f, r), n)
}

/// The effort `f` within an actuator's output limit `l` [Nm].
#[inline]
pub fn saturate(f: f64, l: f64) -> f64 {
    f.clamp(-l, l)
}

/// The catalogue's parameters on the controller FMU (limits and costs of the classes, sensor
/// and loop costs), so that the FMU alone reproduces a custom catalogue in any tool.
#[derive(Clone, Copy, Debug)]
struct CatalogueVars {
    n_classes: VarId,
    limit: [VarId; MAX_CLASSES],
    cost: [VarId; MAX_CLASSES],
    sensor_z: VarId,
    sensor_zdd: VarId,
    loop_cost: VarId,
}

impl CatalogueVars {
    fn add(info: &mut ModelInfo) -> CatalogueVars {
        let paper = Catalogue::paper();
        let n_classes = info.add(
            Var::integer("n_classes")
                .fixed(paper.classes() as f64)
                .range(1.0, MAX_CLASSES as f64)
                .desc("actuator classes of the catalogue (class_limit_k, class_cost_k for k = 1..n_classes)"),
        );
        let class = |k: usize| paper.actuators.get(k).cloned().unwrap_or(Actuator { name: String::new(), limit_nm: 0.0, cost: 0.0 });
        let limit = std::array::from_fn(|k| {
            let v = Var::real(&format!("class_limit_{}", k + 1)).fixed(class(k).limit_nm).min(0.0).unit("Nm");
            info.add(v.desc(&format!("largest output of actuator class {}", k + 1)))
        });
        let cost = std::array::from_fn(|k| {
            let v = Var::real(&format!("class_cost_{}", k + 1)).fixed(class(k).cost).min(0.0);
            info.add(v.desc(&format!("raw cost of actuator class {} per axle", k + 1)))
        });
        let raw = |name: &str, value: f64, what: &str| Var::real(name).fixed(value).min(0.0).desc(what);
        let sensor_z = info.add(raw("sensor_z_cost", paper.sensor_z_cost, "raw cost of the position sensor"));
        let sensor_zdd = info.add(raw("sensor_zdd_cost", paper.sensor_zdd_cost, "raw cost of the acceleration sensor"));
        let loop_cost = info.add(raw("loop_cost", paper.loop_cost, "raw cost of each PID loop"));
        CatalogueVars { n_classes, limit, cost, sensor_z, sensor_zdd, loop_cost }
    }

    /// The catalogue these parameters describe (sample period and delay as given).
    fn read(&self, v: &Values, ts: f64, delay: usize) -> Catalogue {
        let n = (v.int(self.n_classes).max(1) as usize).min(MAX_CLASSES);
        let actuators = (0..n)
            .map(|k| Actuator { name: format!("class {}", k + 1), limit_nm: v.get(self.limit[k]), cost: v.get(self.cost[k]) })
            .collect();
        Catalogue {
            name: String::new(),
            sample_period: ts,
            delay_samples: delay,
            sensor_z_cost: v.get(self.sensor_z),
            sensor_zdd_cost: v.get(self.sensor_zdd),
            loop_cost: v.get(self.loop_cost),
            actuators,
            bounds: Catalogue::paper().bounds,
        }
    }
}

pub struct Controller {
    info: ModelInfo,
    z: VarId,
    zddot: VarId,
    d: [VarId; 4],
    design: [VarId; 18],
    ts: VarId,
    delay: VarId,
    u: [VarId; 4],
    f_sat: [VarId; 2],
    cost: VarId,
    catalogue: CatalogueVars,
    /// (design, sample period, delay, catalogue, cost [%]) as of the last prepare; None until then
    cached: Option<(Design, f64, usize, Catalogue, f64)>,
    /// internal slots: k_next, PID state (4), then history of (f_front, f_rear), newest first
    k_next: usize,
    pid: usize,
    hist: usize,
}

/// The 18 design parameters, in design-key order.
fn design_vars(info: &mut ModelInfo) -> [VarId; 18] {
    let mut design = Vec::new();
    for (name, what) in [("i_act_f", "front"), ("i_act_r", "rear")] {
        design.push(
            info.add(
                Var::integer(name)
                    .tunable(0.0)
                    .range(0.0, MAX_CLASSES as f64)
                    .desc(&format!("actuator class on the {what} axle: 0 none, else 1..n_classes with output limit class_limit_k")),
            ),
        );
    }
    for (name, what) in [
        ("b_sen_z", "position sensor present"),
        ("b_sen_zdd", "acceleration sensor present"),
        ("b_cl_z", "position PID loop present (needs b_sen_z)"),
        ("b_cl_zdd", "acceleration PID loop present (needs b_sen_zdd)"),
    ] {
        design.push(info.add(Var::boolean(name).tunable(0.0).desc(what)));
    }
    let bounds = crate::catalogue::Catalogue::paper().design_bounds();
    for (i, (name, paper, unit)) in GAINS.into_iter().enumerate() {
        let kind = match &name[..2] {
            "kp" => "proportional gain",
            "ki" => "integral gain of the parallel PID Kp + Ki/s + Kd s",
            _ => "derivative gain of the parallel PID Kp + Ki/s + Kd s",
        };
        let hi = bounds[6 + i].1;
        let desc = format!("{kind}; the paper's {paper} column (its Ti/Td act as parallel Ki/Kd); the paper's search space 0..{hi}");
        design.push(info.add(Var::real(name).tunable(0.0).min(0.0).unit(unit).desc(&desc)));
    }
    design.try_into().expect("18 design parameters")
}

impl Controller {
    pub fn build() -> Controller {
        let mut info = ModelInfo::new(
            "SuspensionController",
            "PID control architecture of the Haemers et al. active suspension (actuator class per axle, sensor and loop switches, 12 gains, saturation, delay)",
        );
        let z = info.add(Var::real("z").input(0.0).unit(SENSOR_UNITS[0].1).desc("measured heave of the platform (position sensor)"));
        let zddot =
            info.add(Var::real("zddot").input(0.0).unit(SENSOR_UNITS[1].1).desc("measured heave acceleration (acceleration sensor)"));
        let corners = ["fr", "fl", "rr", "rl"];
        let d = corners.map(|c| {
            info.add(
                Var::real(&format!("d_{c}"))
                    .input(0.0)
                    .unit("Nm")
                    .desc(&format!("road disturbance at actuator {c}, added after saturation")),
            )
        });
        let design = design_vars(&mut info);
        let paper = Catalogue::paper();
        let ts = info.add(Var::real("sample_period").fixed(paper.sample_period).min(1e-6).unit("s").desc("controller sample period"));
        let delay = info.add(
            Var::integer("delay_samples")
                .fixed(paper.delay_samples as f64)
                .range(0.0, MAX_DELAY as f64)
                .desc("delay of the control effort in samples (the rig's measurement and computation latency)"),
        );
        let deps: Vec<VarId> = [z, zddot].into_iter().chain(d).collect();
        let u = corners.map(|c| {
            let i = corners.iter().position(|x| *x == c).unwrap();
            info.add(
                Var::real(&format!("u_{c}"))
                    .output()
                    .unit("Nm")
                    .depends(&deps)
                    .desc(&format!("actuator command {c}: saturated {} effort (delayed) plus d_{c}", if i < 2 { "front" } else { "rear" })),
            )
        });
        let f_sat = [("f_front_sat", "front"), ("f_rear_sat", "rear")]
            .map(|(n, w)| info.add(Var::real(n).output().discrete().unit("Nm").desc(&format!("saturated, delayed {w} control effort"))));
        let cost = info.add(
            Var::real("cost_percent")
                .output()
                .discrete()
                .unit("%")
                .desc("hardware cost in percent of the most expensive configuration (see the FMU documentation, Cost)"),
        );
        let catalogue = CatalogueVars::add(&mut info);
        let k_next = info.add_internal(1);
        let pid = info.add_internal(4);
        let hist = info.add_internal(2 * (MAX_DELAY + 1));
        info.time_events = true;
        info.documentation = DOC.to_string();
        Controller { info, z, zddot, d, design, ts, delay, u, f_sat, cost, catalogue, cached: None, k_next, pid, hist }
    }

    /// The parameters in force: cached between parameter changes (the template prepares after
    /// every change once initialised), read afresh before.
    /// `f` sees them by reference: a Design is 18 values, copied twice a step otherwise. The
    /// last value is the design's cost [%], which depends on parameters only.
    #[inline]
    fn with_params<R>(&self, v: &mut Values, f: impl FnOnce(&mut Values, &Design, f64, usize, &Catalogue, f64) -> R) -> R {
        match &self.cached {
            Some((d, ts, delay, cat, cost)) => f(v, d, *ts, *delay, cat, *cost),
            None => {
                let (d, ts, delay) = (self.design(v), v.get(self.ts), v.int(self.delay) as usize);
                let cat = self.catalogue.read(v, ts, delay);
                let cost = cat.cost_percent(&d);
                f(v, &d, ts, delay, &cat, cost)
            }
        }
    }

    fn design(&self, v: &Values) -> Design {
        let mut x = [0.0; 18];
        for (o, id) in x.iter_mut().zip(&self.design) {
            *o = v.get(*id);
        }
        Design::from_vec(&x)
    }

    fn pid_state(&self, v: &Values) -> PidState {
        let s = &v.0[self.pid..self.pid + 4];
        PidState { i_z: s[0], i_a: s[1], e_z: s[2], e_a: s[3] }
    }

    fn commit(&self, v: &mut Values, d: &Design, ts: f64, delay: usize) {
        let (f, n) = pid_sample(d, ts, &self.pid_state(v), v.get(self.z), v.get(self.zddot));
        v.0[self.pid..self.pid + 4].copy_from_slice(&[n.i_z, n.i_a, n.e_z, n.e_a]);
        let h = self.hist;
        // the delay line moves by one sample; a loop, as copy_within called memmove for 4 values
        for i in (h..h + 2 * delay).rev() {
            v.0[i + 2] = v.0[i];
        }
        v.0[h] = f.0;
        v.0[h + 1] = f.1;
        v.0[self.k_next] += 1.0;
    }

    fn due(&self, v: &Values, ts: f64, t: f64) -> bool {
        v.0[self.k_next] * ts <= t + TIME_EPS
    }
}

impl Model for Controller {
    fn new(_resources: Option<&Path>) -> Result<Self, ModelError> {
        Ok(Controller::build())
    }

    fn info(&self) -> &ModelInfo {
        &self.info
    }

    fn prepare(&mut self, v: &mut Values) -> Result<(), ModelError> {
        // Every other constraint is a min/max of the variable table, checked when set.
        let (d, ts, delay) = (self.design(v), v.get(self.ts), v.int(self.delay) as usize);
        let cat = self.catalogue.read(v, ts, delay);
        for (name, class) in [("i_act_f", d.i_act_f), ("i_act_r", d.i_act_r)] {
            if class as usize > cat.classes() {
                let reason = format!("the catalogue has {} actuator classes (n_classes)", cat.classes());
                return Err(ModelError::Parameter { name: name.into(), value: class as f64, reason });
            }
        }
        let cost = cat.cost_percent(&d);
        self.cached = Some((d, ts, delay, cat, cost));
        Ok(())
    }

    fn invalidate(&mut self) {
        self.cached = None;
    }

    fn outputs(&mut self, v: &mut Values, t: f64) {
        let ((sf, sr), cost) = self.with_params(v, |v, d, ts, delay, cat, cost| (self.effort(v, d, ts, delay, cat, t), cost));
        for (i, u) in self.u.iter().enumerate() {
            let s = if i < 2 { sf } else { sr };
            v.set(*u, s + v.get(self.d[i]));
        }
        v.set(self.f_sat[0], sf);
        v.set(self.f_sat[1], sr);
        v.set(self.cost, cost);
    }

    fn do_step(&mut self, v: &mut Values, t: f64, h: f64) -> Result<(), ModelError> {
        self.commit_due(v, t + h - 2.0 * TIME_EPS);
        Ok(())
    }

    fn event(&mut self, v: &mut Values, t: f64) -> Result<Option<f64>, ModelError> {
        self.commit_due(v, t);
        Ok(Some(v.0[self.k_next] * self.with_params(v, |_, _, ts, _, _, _| ts)))
    }
}

impl Controller {
    /// The saturated (front, rear) effort in force at t.
    fn effort(&self, v: &Values, d: &Design, ts: f64, delay: usize, cat: &Catalogue, t: f64) -> (f64, f64) {
        let h = self.hist;
        // A sample due now but not yet committed (Co-Simulation at a communication point):
        // the output is what committing it would give.
        let (ff, fr) = if self.due(v, ts, t) {
            if delay == 0 {
                pid_sample(d, ts, &self.pid_state(v), v.get(self.z), v.get(self.zddot)).0
            } else {
                (v.0[h + 2 * (delay - 1)], v.0[h + 2 * (delay - 1) + 1])
            }
        } else {
            (v.0[h + 2 * delay], v.0[h + 2 * delay + 1])
        };
        (saturate(ff, cat.limit(d.i_act_f)), saturate(fr, cat.limit(d.i_act_r)))
    }

    /// Commits every sample due by t.
    fn commit_due(&self, v: &mut Values, t: f64) {
        self.with_params(v, |v, d, ts, delay, _, _| {
            while self.due(v, ts, t) {
                self.commit(v, d, ts, delay);
            }
        })
    }
}

const DOC: &str = r#"<h2>Architecture</h2>
<p>Two optional sensors on the platform (<code>z</code> [mm], <code>zddot</code> [mm/s^2]); for each an optional PID loop, applied separately to the front and to the rear actuators (4 PID controllers). The front (rear) effort drives both front (rear) actuators, saturates at its actuator class's output limit <code>class_limit_k</code> (class 0: none; the paper's classes 1 / 2 / 3: 1 / 2 / 5 Nm), and the road force <code>d_i</code> is added after saturation. A loop without its sensor contributes nothing.</p>
<h2>Equations (per sample k, period Ts = <code>sample_period</code>)</h2>
<pre>e_z[k] = -z[k]          e_a[k] = -zddot[k]
I[k]   = I[k-1] + Ts e[k]             (I[-1] = 0)
D[k]   = (e[k] - e[k-1]) / Ts          (e[-1] = 0)
f_axle[k] = sum over active loops of  kp e[k] + ki I[k] + kd D[k]
u_i[k] = sat(f_axle[k - delay_samples], limit of the axle's class) + d_i[k]   (f[k &lt; 0] = 0)</pre>
<p>The gains are those of the parallel PID C(s) = kp + ki/s + kd s. The paper's Kp / Ti / Td columns are our kp / ki / kd: with Ti = 0 in its optimal results, Ti and Td act as the parallel integral and derivative gains. No anti-windup.</p>
<h2>Cost</h2>
<p><code>cost_percent</code> = 100 raw / full with raw = <code>class_cost_k</code> of each axle's class (class 0: 0) + <code>sensor_z_cost</code> and <code>sensor_zdd_cost</code> for each sensor present + <code>loop_cost</code> per PID loop, and full the raw cost of the largest class on both axles with both sensors and both loops. The defaults are the paper's catalogue: classes 1 / 2 / 3 with limits 1 / 2 / 5 Nm and costs 5.7 / 14.3 / 42.9, sensors 1.4 and 4.3, loops 2.1 (full = 95.7). Another catalogue is set through these parameters (<code>n_classes</code> up to 8).</p>
<h2>Timing</h2>
<p>Co-Simulation: a sample is taken at every multiple of Ts; at a communication point the outputs already reflect the sample due at that instant (computed from the inputs just set), and <code>fmi*DoStep</code> commits it. Steps longer than Ts hold the inputs for the samples inside. Model Exchange: the samples are time events; outputs are piecewise constant in the effort, plus the continuous input d.</p>"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pid_by_hand() {
        let d = Design {
            b_sen_zdd: true,
            b_cl_zdd: true,
            kp_zdd_f: 0.01,
            ki_zdd_f: 0.002,
            kd_zdd_f: 0.003,
            kp_zdd_r: 0.02,
            ..Default::default()
        };
        let ((f, r), s) = pid_sample(&d, 1e-3, &PidState::default(), 1.0, 100.0);
        // e = -100, I = -0.1, D = -100 / 1e-3 = -1e5
        assert!((f - (0.01 * -100.0 + 0.002 * -0.1 + 0.003 * -1e5)).abs() < 1e-12);
        assert!((r - 0.02 * -100.0).abs() < 1e-12);
        assert_eq!(s, PidState { i_z: -1e-3, i_a: -0.1, e_z: -1.0, e_a: -100.0 });
        // the position loop without its sensor contributes nothing
        let d2 = Design { b_cl_z: true, kp_z_f: 1.0, ..Default::default() };
        assert_eq!(pid_sample(&d2, 1e-3, &PidState::default(), 5.0, 0.0).0, (0.0, 0.0));
    }
}
