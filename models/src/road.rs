//! RoadDisturbance: ISO 8608 random road (harmonic superposition) seen by the four wheels,
//! turned into an equivalent actuator disturbance by a blocked-body quarter car.
//!
//! `h(x) = sum_i sqrt(dn) 2^k 1e-3 (n0/n_i) cos(2 pi n_i x + phi_i)`, `n_i = i dn`, `dn = 1/L`,
//! `i = 1..round(n_max L)`; on the road the height is `h(x) - h(0)`, off it 0. The front axle
//! enters at `t_rest`, the rear `wheelbase / v` later. Right track -> fr, rr; left -> fl, rl.
//! Per corner, `F_b / z_r = k_t (B_s s + K_s) / (m_u s^2 + B_s s + K_s + k_t)`, discretised by
//! ZOH at `sample_period`, and `d = G_CAL F_b` [Nm].

use crate::linalg::zoh;
use fmu_template::{Model, ModelError, ModelInfo, Values, Var, VarId, TIME_EPS};
use rand::{Rng, SeedableRng};
use std::f64::consts::PI;
use std::path::Path;

/// Name of the default road's phases inside the FMU's `resources/`.
pub const RESOURCE: &str = "road_seed0_phases.csv";

#[derive(Clone, Debug, PartialEq)]
pub struct RoadParams {
    pub k: f64,
    pub v: f64,
    pub length: f64,
    pub t_rest: f64,
    pub t_rest_after: f64,
    pub wheelbase: f64,
    pub seed: u64,
    pub n0: f64,
    pub n_max: f64,
    pub m_u: f64,
    pub k_t: f64,
    pub k_s: f64,
    pub b_s: f64,
    pub g_cal: f64,
    pub ts: f64,
}

impl Default for RoadParams {
    fn default() -> Self {
        RoadParams {
            k: 5.0,
            v: 20.0,
            length: 400.0,
            t_rest: 5.0,
            t_rest_after: 5.0,
            wheelbase: 1.0,
            seed: 0,
            n0: 0.1,
            n_max: 10.0,
            m_u: 5.0,
            k_t: 100_000.0,
            k_s: 13_000.0,
            b_s: 1_800.0,
            g_cal: 0.004350835157910178,
            ts: 1e-3,
        }
    }
}

/// Why a road could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RoadError {
    #[error("{origin} line {line}: column {column} is not a number")]
    Phases { origin: String, line: usize, column: usize },
    #[error("seed = 0 is the default road with {have} harmonics (L = 400 m, n_max = 10 /m), but L = {length} m and n_max = {n_max} /m need {need}: choose a seed > 0")]
    Harmonics { have: usize, need: usize, length: f64, n_max: f64 },
}

/// Phases (left, right) of the default road, from its CSV (columns n_i, A_i, phi_left, phi_right).
pub fn parse_phases(csv: &str, origin: &str) -> Result<(Vec<f64>, Vec<f64>), RoadError> {
    let mut left = vec![];
    let mut right = vec![];
    for (ln, line) in csv.lines().enumerate().skip(1) {
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        let parse = |i: usize| -> Result<f64, RoadError> {
            let bad = || RoadError::Phases { origin: origin.into(), line: ln + 1, column: i + 1 };
            f.get(i).and_then(|s| s.trim().parse::<f64>().ok()).ok_or_else(bad)
        };
        left.push(parse(2)?);
        right.push(parse(3)?);
    }
    Ok((left, right))
}

impl RoadParams {
    pub fn harmonics(&self) -> usize {
        (self.n_max * self.length).round() as usize
    }

    /// Samples in the evaluation window (rest, road, rest).
    pub fn window_samples(&self) -> usize {
        ((self.t_rest + self.length / self.v + self.t_rest_after) / self.ts).round() as usize
    }

    /// Phases (left, right): seed 0 is the default road, others are drawn from ChaCha8 seeded
    /// with `seed` (left track first, then right, uniform in [0, 2 pi)).
    pub fn phases(&self, seed0: &str) -> Result<(Vec<f64>, Vec<f64>), RoadError> {
        let n = self.harmonics();
        if self.seed == 0 {
            let (l, r) = parse_phases(seed0, RESOURCE)?;
            if l.len() != n {
                return Err(RoadError::Harmonics { have: l.len(), need: n, length: self.length, n_max: self.n_max });
            }
            return Ok((l, r));
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(self.seed);
        let l = (0..n).map(|_| rng.gen::<f64>() * 2.0 * PI).collect();
        let r = (0..n).map(|_| rng.gen::<f64>() * 2.0 * PI).collect();
        Ok((l, r))
    }

    /// Road height [m] under one axle at samples 0..n, entering the road at `t_enter`.
    pub fn heights(&self, phases: &[f64], t_enter: f64, n: usize) -> Vec<f64> {
        let dn = 1.0 / self.length;
        let amp = |i: usize| dn.sqrt() * 2f64.powf(self.k) * 1e-3 * (self.n0 / (i as f64 * dn));
        let h0: f64 = phases.iter().enumerate().map(|(j, p)| amp(j + 1) * p.cos()).sum();
        let dx = self.v * self.ts;
        // first and last sample on the road
        let first = ((t_enter / self.ts) - 1e-9).ceil().max(0.0) as usize;
        let mut out = vec![0.0; n];
        let on_road: Vec<usize> = (first..n).take_while(|&k| self.v * (k as f64 * self.ts - t_enter) < self.length).collect();
        let Some(&k0) = on_road.first() else { return out };
        let x0 = self.v * (k0 as f64 * self.ts - t_enter);
        let mut acc = vec![0.0; on_road.len()];
        for (j, &phi) in phases.iter().enumerate() {
            let ni = (j + 1) as f64 * dn;
            let a = amp(j + 1);
            // rotate a phasor along the samples; re-anchor every 512 samples against drift
            let w = 2.0 * PI * ni * dx;
            let (sw, cw) = w.sin_cos();
            let mut m = 0;
            while m < acc.len() {
                let (s, c) = (2.0 * PI * ni * (x0 + m as f64 * dx) + phi).sin_cos();
                let (mut re, mut im) = (c, s);
                let end = (m + 512).min(acc.len());
                for slot in &mut acc[m..end] {
                    *slot += a * re;
                    let r2 = re * cw - im * sw;
                    im = re * sw + im * cw;
                    re = r2;
                }
                m = end;
            }
        }
        for (idx, &k) in on_road.iter().enumerate() {
            out[k] = acc[idx] - h0;
        }
        out
    }

    /// Road heights [m] per corner (fr, fl, rr, rl) over `n` samples.
    pub fn corner_heights(&self, seed0: &str, n: usize) -> Result<[Vec<f64>; 4], RoadError> {
        let (left, right) = self.phases(seed0)?;
        let delay = self.wheelbase / self.v;
        let shift = delay / self.ts;
        let front_r = self.heights(&right, self.t_rest, n);
        let front_l = self.heights(&left, self.t_rest, n);
        let (rear_r, rear_l) = if (shift - shift.round()).abs() < 1e-9 {
            let s = shift.round() as usize;
            let sh = |v: &[f64]| (0..n).map(|k| if k >= s { v[k - s] } else { 0.0 }).collect::<Vec<_>>();
            (sh(&front_r), sh(&front_l))
        } else {
            (self.heights(&right, self.t_rest + delay, n), self.heights(&left, self.t_rest + delay, n))
        };
        Ok([front_r, front_l, rear_r, rear_l])
    }

    /// Quarter car (ZOH at ts): (Ad 2x2, Bd 2x1, C 1x2) with F_b = C xq.
    pub fn quarter_car(&self) -> ([f64; 4], [f64; 2], [f64; 2]) {
        let a = [0.0, 1.0, -(self.k_s + self.k_t) / self.m_u, -self.b_s / self.m_u];
        let b = [0.0, self.k_t / self.m_u];
        let (ad, bd) = zoh(&a, &b, 2, 1, self.ts);
        ([ad[0], ad[1], ad[2], ad[3]], [bd[0], bd[1]], [self.k_s, self.b_s])
    }

    /// Disturbance d [Nm] per corner over `n` samples (the native path's road).
    pub fn disturbance(&self, seed0: &str, n: usize) -> Result<[Vec<f64>; 4], RoadError> {
        let zr = self.corner_heights(seed0, n)?;
        let (ad, bd, c) = self.quarter_car();
        Ok(zr.map(|z| {
            let mut x = [0.0, 0.0];
            z.iter()
                .map(|&zk| {
                    let d = self.g_cal * (c[0] * x[0] + c[1] * x[1]);
                    x = [ad[0] * x[0] + ad[1] * x[1] + bd[0] * zk, ad[2] * x[0] + ad[3] * x[1] + bd[1] * zk];
                    d
                })
                .collect()
        }))
    }
}

/// What `prepare` derives from the parameters: the road heights per corner and the
/// discretised quarter car (Ad, Bd, C).
struct Prepared {
    params: RoadParams,
    heights: [Vec<f64>; 4],
    quarter_car: ([f64; 4], [f64; 2], [f64; 2]),
}

pub struct Road {
    info: ModelInfo,
    seed0: String,
    p: [VarId; 15],
    d: [VarId; 4],
    zr: [VarId; 4],
    /// internal: k, quarter-car states (4 corners x 2)
    k: usize,
    xq: usize,
    cache: Option<Prepared>,
}

/// One road parameter as the FMU declares it, and the [`RoadParams`] field it sets.
struct Param {
    name: &'static str,
    unit: &'static str,
    min: f64,
    max: f64,
    desc: &'static str,
    get: fn(&RoadParams) -> f64,
    set: fn(&mut RoadParams, f64),
}

macro_rules! param {
    ($name:literal, $field:ident, $min:expr, $max:expr, $unit:literal, $desc:literal) => {
        Param { name: $name, unit: $unit, min: $min, max: $max, desc: $desc, get: |r| r.$field as f64, set: |r, x| r.$field = x as _ }
    };
}

/// Index of `sample_period` in [`PARAMS`] (the one read on every step).
const SAMPLE_PERIOD: usize = 14;

/// The road's parameters, by name.
const PARAMS: [Param; 15] = [
    param!("k", k, 3.0, 9.0, "", "ISO 8608 roughness factor (3..9: classes A-B .. G-H)"),
    param!("v", v, 0.1, 100.0, "m/s", "vehicle speed"),
    param!("L", length, 1.0, 10_000.0, "m", "road length (also the period of the harmonic sum)"),
    param!("t_rest", t_rest, 0.0, 1e4, "s", "rest before the front axle enters the road"),
    param!("t_rest_after", t_rest_after, 0.0, 1e4, "s", "rest after the front axle leaves the road (sets the evaluation window)"),
    param!("wheelbase", wheelbase, 0.0, 100.0, "m", "front-rear axle distance"),
    param!(
        "seed",
        seed,
        0.0,
        2_147_483_647.0,
        "",
        "0: the default road (shipped phases); otherwise phases drawn from ChaCha8 with this seed"
    ),
    param!("n0", n0, 1e-3, 10.0, "1/m", "reference spatial frequency"),
    param!("n_max", n_max, 0.01, 100.0, "1/m", "highest spatial frequency (harmonics: round(n_max L))"),
    param!("m_u", m_u, 1e-3, 1e4, "kg", "unsprung mass per corner"),
    param!("k_t", k_t, 1.0, 1e8, "N/m", "tyre stiffness"),
    param!("K_s", k_s, 0.0, 1e8, "N/m", "suspension stiffness per corner"),
    param!("B_s", b_s, 0.0, 1e8, "N.s/m", "suspension damping per corner"),
    param!("G_CAL", g_cal, 0.0, 1.0, "Nm/N", "calibration gain from body force to actuator units"),
    param!("sample_period", ts, 1e-6, 1.0, "s", "sample period of the road and the quarter car"),
];

impl Road {
    pub fn build(seed0: String) -> Road {
        let mut info = ModelInfo::new(
            "RoadDisturbance",
            "ISO 8608 random road under four wheels, as actuator disturbances through a quarter-car model",
        );
        let d0 = RoadParams::default();
        let p = PARAMS.map(|q| {
            let var = if q.name == "seed" { Var::integer(q.name) } else { Var::real(q.name) };
            info.add(var.fixed((q.get)(&d0)).range(q.min, q.max).unit(q.unit).desc(q.desc))
        });
        let corners = ["fr", "fl", "rr", "rl"];
        let d = corners.map(|c| {
            info.add(
                Var::real(&format!("d_{c}")).output().discrete().unit("Nm").init_depends(&p).desc(&format!("disturbance at actuator {c}")),
            )
        });
        let zr = corners.map(|c| {
            info.add(
                Var::real(&format!("zr_{c}")).output().discrete().unit("m").init_depends(&p).desc(&format!("road height under wheel {c}")),
            )
        });
        let k = info.add_internal(1);
        let xq = info.add_internal(8);
        info.time_events = true;
        info.documentation = DOC.to_string();
        Road { info, seed0, p, d, zr, k, xq, cache: None }
    }

    pub fn params(&self, v: &Values) -> RoadParams {
        let mut r = RoadParams::default();
        for (q, id) in PARAMS.iter().zip(self.p) {
            (q.set)(&mut r, v.get(id));
        }
        r
    }

    fn advance(&self, v: &mut Values) {
        let Some(Prepared { heights, quarter_car: (ad, bd, _), .. }) = self.cache.as_ref() else { return };
        let k = v.0[self.k] as usize;
        for (c, h) in heights.iter().enumerate() {
            let z = h.get(k).copied().unwrap_or(0.0);
            let s = self.xq + 2 * c;
            let (x0, x1) = (v.0[s], v.0[s + 1]);
            v.0[s] = ad[0] * x0 + ad[1] * x1 + bd[0] * z;
            v.0[s + 1] = ad[2] * x0 + ad[3] * x1 + bd[1] * z;
        }
        v.0[self.k] += 1.0;
    }
}

impl Model for Road {
    fn new(resources: Option<&Path>) -> Result<Self, ModelError> {
        let seed0 = match resources.map(|r| r.join(RESOURCE)).filter(|p| p.exists()) {
            Some(p) => std::fs::read_to_string(&p).map_err(|source| ModelError::Resource { path: p.clone(), source })?,
            None => crate::ROAD_SEED0_CSV.to_string(),
        };
        Ok(Road::build(seed0))
    }

    fn info(&self) -> &ModelInfo {
        &self.info
    }

    fn prepare(&mut self, v: &mut Values) -> Result<(), ModelError> {
        let p = self.params(v);
        if self.cache.as_ref().is_some_and(|c| c.params == p) {
            return Ok(());
        }
        // heights past the window are 0; the rear axle leaves wheelbase/v after the front
        let n = p.window_samples().max(((p.t_rest + (p.length + p.wheelbase) / p.v) / p.ts).ceil() as usize + 1);
        let zr = p.corner_heights(&self.seed0, n).map_err(|e| match e {
            RoadError::Harmonics { .. } => ModelError::Parameter { name: "seed".into(), value: p.seed as f64, reason: e.to_string() },
            RoadError::Phases { .. } => ModelError::File { file: RESOURCE.into(), reason: e.to_string() },
        })?;
        let qc = p.quarter_car();
        self.cache = Some(Prepared { params: p, heights: zr, quarter_car: qc });
        Ok(())
    }

    fn outputs(&mut self, v: &mut Values, _t: f64) {
        let Some(Prepared { params: p, heights, quarter_car: (_, _, c) }) = self.cache.as_ref() else {
            // before initialisation: the road has not started
            for i in 0..4 {
                v.set(self.d[i], 0.0);
                v.set(self.zr[i], 0.0);
            }
            return;
        };
        let k = v.0[self.k] as usize;
        for (i, h) in heights.iter().enumerate() {
            let s = self.xq + 2 * i;
            v.set(self.d[i], p.g_cal * (c[0] * v.0[s] + c[1] * v.0[s + 1]));
            v.set(self.zr[i], h.get(k).copied().unwrap_or(0.0));
        }
    }

    fn do_step(&mut self, v: &mut Values, t: f64, h: f64) -> Result<(), ModelError> {
        let ts = v.get(self.p[SAMPLE_PERIOD]);
        while (v.0[self.k] + 1.0) * ts <= t + h + TIME_EPS {
            self.advance(v);
        }
        Ok(())
    }

    fn event(&mut self, v: &mut Values, t: f64) -> Result<Option<f64>, ModelError> {
        let ts = v.get(self.p[SAMPLE_PERIOD]);
        while (v.0[self.k] + 1.0) * ts <= t + TIME_EPS {
            self.advance(v);
        }
        Ok(Some((v.0[self.k] + 1.0) * ts))
    }
}

const DOC: &str = r#"<h2>Road</h2>
<p>ISO 8608 random road by harmonic superposition:</p>
<pre>h(x) = sum_{i=1..N} sqrt(dn) 2^k 1e-3 (n0 / n_i) cos(2 pi n_i x + phi_i)  [m],  n_i = i dn,  dn = 1/L,  N = round(n_max L)</pre>
<p>On the road (0 &lt;= x &lt; L) the height is h(x) - h(0), off the road 0. The front axle is at x = v (t - t_rest), the rear at x = v (t - t_rest) - wheelbase. The right track (phi_right) feeds fr and rr, the left track fl and rl. <code>seed = 0</code> is the default road, whose phases are shipped as <code>resources/road_seed0_phases.csv</code>; any other seed draws the phases (left track, then right) uniformly in [0, 2 pi) from ChaCha8 seeded with it.</p>
<h2>Road to actuator disturbance</h2>
<p>Per corner, a quarter car with the body held fixed: <code>m_u z_u'' = k_t (z_r - z_u) - K_s z_u - B_s z_u'</code>, body force <code>F_b = K_s z_u + B_s z_u'</code>, i.e. F_b / z_r = k_t (B_s s + K_s) / (m_u s^2 + B_s s + K_s + k_t), discretised by zero-order hold at <code>sample_period</code>: <code>F_b[k] = C xq[k]</code>, <code>xq[k+1] = Ad xq[k] + Bd z_r[k]</code>. Then <code>d_i = G_CAL F_b,i</code> [Nm]. G_CAL was calibrated so that the passive surrogate rig on the default road gives FV = 85,526 um/s^2, the paper's passive value.</p>
<h2>Timing</h2>
<p>Outputs are piecewise constant on the sample grid t_k = k Ts. Co-Simulation advances through the samples in each step; Model Exchange announces every sample as a time event.</p>"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heights_match_the_direct_sum() {
        let p = RoadParams::default();
        let (l, _) = p.phases(crate::ROAD_SEED0_CSV).unwrap();
        let h = p.heights(&l, p.t_rest, 30_000);
        let dn = 1.0 / p.length;
        let direct = |x: f64| -> f64 {
            l.iter()
                .enumerate()
                .map(|(j, ph)| {
                    let ni = (j + 1) as f64 * dn;
                    dn.sqrt() * 32e-3 * (0.1 / ni) * (2.0 * PI * ni * x + ph).cos()
                })
                .sum()
        };
        let h0 = direct(0.0);
        for k in [5000usize, 5001, 7777, 12_345, 24_999] {
            let x = 20.0 * (k as f64 * 1e-3 - 5.0);
            let want = direct(x) - h0;
            assert!((h[k] - want).abs() < 1e-12, "k = {k}: {} vs {want}", h[k]);
        }
        assert_eq!(h[4999], 0.0);
        assert_eq!(h[25_000], 0.0);
    }

    #[test]
    fn the_parameter_table_is_by_name() {
        assert_eq!(PARAMS[SAMPLE_PERIOD].name, "sample_period");
        let r = Road::build(crate::ROAD_SEED0_CSV.into());
        let v = Values(r.info.start_values());
        assert_eq!(r.params(&v), RoadParams::default());
    }

    #[test]
    fn seeds_are_reproducible_and_distinct() {
        let p = RoadParams { seed: 7, ..Default::default() };
        assert_eq!(p.phases("").unwrap(), p.phases("").unwrap());
        let q = RoadParams { seed: 8, ..Default::default() };
        assert_ne!(p.phases("").unwrap().0, q.phases("").unwrap().0);
    }
}
