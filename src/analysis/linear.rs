//! The closed loop as one linear discrete system (saturation inactive, no road): plant,
//! controller and the effort delay line in one state vector. Its spectral radius decides
//! stability, independently of the simulated loop in `native.rs`, which tests check against it.
//!
//! Controllers are written as discrete LTI systems ([`LtiLaw`]) whose input is
//! `v = [z, zddot, x_obs, f_applied_front, f_applied_rear]`: the two sensors, the plant's
//! observed state (only idealised full-state feedback reads it) and the efforts the
//! actuators received this sample (what an estimator tracks). The same object runs in the
//! simulated loop and builds the matrix, so the two cannot describe different controllers.

use super::AnalysisError;
use crate::evaluate::native::{observed_states, pick, sampled, Law, Sampled};
use crate::evaluate::LoopError;
use nalgebra::{DMatrix, DVector};
use suspension_models::{Design, PlantSpec, AXLES, LOOPS};

/// The plant sampled with a zero-order hold, restricted to the outputs z and zddot.
#[derive(Clone, Debug)]
pub struct LinearPlant {
    pub ad: DMatrix<f64>,
    pub bd: DMatrix<f64>,
    /// rows z, zddot
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
    /// the states z and zddot observe (the loop's state vector), see [`observed_states`]
    pub kept: Vec<usize>,
    pub ts: f64,
}

/// Front effort drives fr and fl, rear drives rr and rl: u = M f.
pub fn axle_map() -> DMatrix<f64> {
    DMatrix::from_row_slice(4, 2, &[1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0])
}

impl LinearPlant {
    pub fn new(spec: &PlantSpec, ts: f64) -> Result<LinearPlant, LoopError> {
        let Sampled { ad, bd, c, d, n, m, rows } = sampled(spec, ts)?;
        let kept = observed_states(&ad, &c, n, &rows);
        let all_n: Vec<usize> = (0..n).collect();
        let all_m: Vec<usize> = (0..m).collect();
        Ok(LinearPlant {
            ad: DMatrix::from_row_slice(n, n, &ad),
            bd: DMatrix::from_row_slice(n, m, &bd),
            c: DMatrix::from_row_slice(2, n, &pick(&c, n, &rows, &all_n)),
            d: DMatrix::from_row_slice(2, m, &pick(&d, m, &rows, &all_m)),
            kept,
            ts,
        })
    }

    /// The observed rows of Bd: the four actuator inputs into the observed states.
    pub fn observed_bd(&self) -> DMatrix<f64> {
        DMatrix::from_fn(self.kept.len(), 4, |i, j| self.bd[(self.kept[i], j)])
    }

    /// The observed subsystem with the two axle efforts as inputs: (Ad, B2, C, D2).
    pub fn reduced(&self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let k = &self.kept;
        let ad = DMatrix::from_fn(k.len(), k.len(), |i, j| self.ad[(k[i], k[j])]);
        let b2 = self.observed_bd() * axle_map();
        let c = DMatrix::from_fn(2, k.len(), |i, j| self.c[(i, k[j])]);
        (ad, b2, c, &self.d * axle_map())
    }
}

/// A discrete LTI controller `xc+ = Ac xc + Bc v`, `f = Cc xc + Dc v` (see the module text).
#[derive(Clone, Debug)]
pub struct LtiLaw {
    pub ac: DMatrix<f64>,
    pub bc: DMatrix<f64>,
    pub cc: DMatrix<f64>,
    pub dc: DMatrix<f64>,
    xc: DVector<f64>,
    v: DVector<f64>,
}

impl LtiLaw {
    /// `k` is the number of observed plant states in `v`.
    pub fn new(ac: DMatrix<f64>, bc: DMatrix<f64>, cc: DMatrix<f64>, dc: DMatrix<f64>, k: usize) -> Result<LtiLaw, AnalysisError> {
        let (nc, nv) = (ac.nrows(), 2 + k + 2);
        if ac.ncols() != nc || bc.shape() != (nc, nv) || cc.shape() != (2, nc) || dc.shape() != (2, nv) {
            return Err(AnalysisError::Shapes(format!(
                "Ac {:?}, Bc {:?}, Cc {:?}, Dc {:?}; v has {nv} entries",
                ac.shape(),
                bc.shape(),
                cc.shape(),
                dc.shape()
            )));
        }
        if dc.columns(nv - 2, 2).iter().any(|x| *x != 0.0) {
            return Err(AnalysisError::AlgebraicLoop("the efforts may not depend directly on the applied efforts (an algebraic loop)"));
        }
        Ok(LtiLaw { xc: DVector::zeros(nc), v: DVector::zeros(nv), ac, bc, cc, dc })
    }

    pub fn states(&self) -> usize {
        self.ac.nrows()
    }

    /// The architecture's PID law of `design` (the same equations as `pid_sample`). States,
    /// only those a gain reads: I_z, I_zddot (integrals), e_z(k-1), e_zddot(k-1) (for the D
    /// terms); an integral nobody reads would add a spurious eigenvalue at z = 1.
    pub fn pid(d: &Design, ts: f64, k: usize) -> LtiLaw {
        let nv = 4 + k;
        let on = LOOPS.map(|l| d.active(l) as i32 as f64);
        // [signal][axle] = (kp, ki, kd); signal 0 is z (v[0]), 1 is zddot (v[1])
        let g = LOOPS.map(|l| AXLES.map(|a| d.gains(l, a)).map(|[p, i, k]| (p, i, k)));
        // (signal, is_integral) of each kept state
        let mut states = vec![];
        for sig in 0..2 {
            if on[sig] != 0.0 && g[sig].iter().any(|x| x.1 != 0.0) {
                states.push((sig, true));
            }
            if on[sig] != 0.0 && g[sig].iter().any(|x| x.2 != 0.0) {
                states.push((sig, false));
            }
        }
        let nc = states.len();
        let (mut ac, mut bc) = (DMatrix::zeros(nc, nc), DMatrix::zeros(nc, nv));
        let (mut cc, mut dc) = (DMatrix::zeros(2, nc), DMatrix::zeros(2, nv));
        for (i, &(sig, integral)) in states.iter().enumerate() {
            // I+ = I + ts e, e_prev+ = e, with e = -y
            if integral {
                ac[(i, i)] = 1.0;
                bc[(i, sig)] = -ts;
            } else {
                bc[(i, sig)] = -1.0;
            }
            for axle in 0..2 {
                let (_, ki, kd) = g[sig][axle];
                cc[(axle, i)] = on[sig] * if integral { ki } else { -kd / ts };
            }
        }
        for sig in 0..2 {
            for axle in 0..2 {
                // f = kp e + ki (I + ts e) + kd (e - e_prev) / ts
                let (kp, ki, kd) = g[sig][axle];
                dc[(axle, sig)] = -on[sig] * (kp + ki * ts + kd / ts);
            }
        }
        LtiLaw::new(ac, bc, cc, dc, k).expect("PID shapes")
    }

    /// Idealised full-state feedback f = -K x on the observed states (no controller states).
    pub fn state_feedback(gain: &DMatrix<f64>) -> LtiLaw {
        let k = gain.ncols();
        let mut dc = DMatrix::zeros(2, 4 + k);
        dc.columns_mut(2, k).copy_from(&(-gain));
        LtiLaw::new(DMatrix::zeros(0, 0), DMatrix::zeros(0, 4 + k), DMatrix::zeros(2, 0), dc, k).expect("state feedback shapes")
    }

    /// f = -K xhat with a predictor from the two sensors and the applied efforts:
    /// `xhat+ = Ad xhat + B2 f_applied + L (y - C xhat - D2 f_applied)`.
    pub fn estimator(gain: &DMatrix<f64>, l: &DMatrix<f64>, plant: &LinearPlant) -> LtiLaw {
        let (ad, b2, c, d2) = plant.reduced();
        let k = ad.nrows();
        let ac = &ad - l * &c;
        let mut bc = DMatrix::zeros(k, 4 + k);
        bc.columns_mut(0, 2).copy_from(l);
        bc.columns_mut(2 + k, 2).copy_from(&(&b2 - l * &d2));
        LtiLaw::new(ac, bc, -gain, DMatrix::zeros(2, 4 + k), k).expect("estimator shapes")
    }

    pub fn reset(&mut self) {
        self.xc.fill(0.0);
    }
}

impl Law for LtiLaw {
    fn effort(&mut self, z: f64, zddot: f64, x: &[f64]) -> (f64, f64) {
        let nv = self.v.len();
        self.v[0] = z;
        self.v[1] = zddot;
        for (i, xi) in x.iter().take(nv - 4).enumerate() {
            self.v[2 + i] = *xi;
        }
        self.v[nv - 2] = 0.0;
        self.v[nv - 1] = 0.0;
        let f = &self.cc * &self.xc + &self.dc * &self.v;
        (f[0], f[1])
    }

    fn applied(&mut self, f: (f64, f64)) {
        let nv = self.v.len();
        self.v[nv - 2] = f.0;
        self.v[nv - 1] = f.1;
        self.xc = &self.ac * &self.xc + &self.bc * &self.v;
    }
}

/// The closed-loop transition matrix of plant, controller and a `delay`-sample effort delay,
/// state [x (all plant states), xc, f(k-1), ..., f(k-delay)].
pub fn closed_loop(plant: &LinearPlant, law: &LtiLaw, delay: usize) -> Result<DMatrix<f64>, AnalysisError> {
    let (n, nc) = (plant.ad.nrows(), law.states());
    if delay == 0 && plant.d.iter().any(|x| *x != 0.0) {
        return Err(AnalysisError::AlgebraicLoop("delay 0 with a non-zero D is an algebraic loop"));
    }
    let k = plant.kept.len();
    let total = n + nc + 2 * delay;
    let m = axle_map();
    let step = |xs: &DVector<f64>| -> DVector<f64> {
        let x = xs.rows(0, n).into_owned();
        let xc = xs.rows(n, nc).into_owned();
        let hist = |j: usize| xs.rows(n + nc + 2 * j, 2).into_owned();
        let mut v = DVector::zeros(4 + k);
        let mut applied = if delay > 0 { hist(delay - 1) } else { DVector::zeros(2) };
        let y = &plant.c * &x + &plant.d * (&m * &applied);
        v[0] = y[0];
        v[1] = y[1];
        for (i, &s) in plant.kept.iter().enumerate() {
            v[2 + i] = x[s];
        }
        let f = &law.cc * &xc + &law.dc * &v;
        if delay == 0 {
            applied = f.clone();
        }
        v[2 + k] = applied[0];
        v[3 + k] = applied[1];
        let mut out = DVector::zeros(total);
        out.rows_mut(0, n).copy_from(&(&plant.ad * &x + &plant.bd * (&m * &applied)));
        out.rows_mut(n, nc).copy_from(&(&law.ac * &xc + &law.bc * &v));
        if delay > 0 {
            out.rows_mut(n + nc, 2).copy_from(&f);
            for j in 1..delay {
                out.rows_mut(n + nc + 2 * j, 2).copy_from(&hist(j - 1));
            }
        }
        out
    };
    let mut phi = DMatrix::zeros(total, total);
    for i in 0..total {
        let mut e = DVector::zeros(total);
        e[i] = 1.0;
        phi.set_column(i, &step(&e));
    }
    Ok(phi)
}
