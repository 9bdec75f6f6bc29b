//! Four designs in one pass of the native loop, one per lane of a 256-bit AVX vector. Every
//! lane does exactly the scalar loop's operations in its order (the same sums over the same
//! columns, `pid_sample`'s expressions, saturation as `f64::clamp` defines it, `Accum::add`),
//! so each design's metrics are bit for bit those of [`NativeLoop::run`]; what the lanes
//! share is the loop's overhead, the road, the delay line's index and the plant's
//! coefficients. x86-64 with AVX only (checked at run time); elsewhere designs run one by one.

use super::kernel::Fixed;
use super::native::NativeLoop;
use super::Metrics;
#[cfg(target_arch = "x86_64")]
use super::{Accum, DIVERGENCE_MM_S2};
#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;
use suspension_models::Design;

/// Designs per pass: one 256-bit vector of f64.
pub const LANES: usize = 4;

/// Four f64 lanes. Every operation is the IEEE operation of the scalar code, lane by lane.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct F4(__m256d);

// The methods carry the AVX feature so that they inline into the AVX loop; they are only
// ever called from it.
#[cfg(target_arch = "x86_64")]
impl F4 {
    #[inline]
    #[target_feature(enable = "avx")]
    fn splat(x: f64) -> F4 {
        F4(_mm256_set1_pd(x))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    fn new(a: [f64; LANES]) -> F4 {
        F4(_mm256_setr_pd(a[0], a[1], a[2], a[3]))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    fn lanes(self) -> [f64; LANES] {
        let mut out = [0.0; LANES];
        // SAFETY: `out` holds four f64, the unaligned store writes exactly those
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
        out
    }

    /// All ones where `on`, zero elsewhere: a mask for [`F4::keep`].
    #[inline]
    #[target_feature(enable = "avx")]
    fn mask(on: [bool; LANES]) -> F4 {
        F4::new(on.map(|b| f64::from_bits(if b { u64::MAX } else { 0 })))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    fn add(self, b: F4) -> F4 {
        F4(_mm256_add_pd(self.0, b.0))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    fn sub(self, b: F4) -> F4 {
        F4(_mm256_sub_pd(self.0, b.0))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    fn mul(self, b: F4) -> F4 {
        F4(_mm256_mul_pd(self.0, b.0))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    fn div(self, b: F4) -> F4 {
        F4(_mm256_div_pd(self.0, b.0))
    }

    /// `-x`: the sign flipped (not 0 - x, which differs at zero).
    #[inline]
    #[target_feature(enable = "avx")]
    fn neg(self) -> F4 {
        F4(_mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)))
    }

    #[inline]
    #[target_feature(enable = "avx")]
    fn abs(self) -> F4 {
        F4(_mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0))
    }

    /// The value where the mask is set, +0.0 elsewhere.
    #[inline]
    #[target_feature(enable = "avx")]
    fn keep(self, mask: F4) -> F4 {
        F4(_mm256_and_pd(self.0, mask.0))
    }

    /// `a.max(self)` for a that is never NaN: maxpd returns its second operand when either is
    /// NaN, as f64::max returns the one that is not.
    #[inline]
    #[target_feature(enable = "avx")]
    fn max_into(self, a: F4) -> F4 {
        F4(_mm256_max_pd(self.0, a.0))
    }

    /// `self.clamp(-l, l)`: below -l, -l; above l, l; otherwise (NaN too) the value.
    #[inline]
    #[target_feature(enable = "avx")]
    fn clamp(self, l: F4) -> F4 {
        let lo = l.neg();
        let above = _mm256_blendv_pd(self.0, l.0, _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, l.0));
        F4(_mm256_blendv_pd(above, lo.0, _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, lo.0)))
    }

    /// Lanes that count as diverged ([`super::diverged`]: not finite, or beyond the bound), as
    /// bits.
    #[inline]
    #[target_feature(enable = "avx")]
    fn diverged(self) -> i32 {
        let beyond = _mm256_cmp_pd::<_CMP_GT_OQ>(self.abs().0, _mm256_set1_pd(DIVERGENCE_MM_S2));
        let nan = _mm256_cmp_pd::<_CMP_UNORD_Q>(self.0, self.0);
        _mm256_movemask_pd(_mm256_or_pd(beyond, nan))
    }
}

#[cfg(target_arch = "x86_64")]
/// kp e + ki I + kd D, `pid_sample`'s expression, for four designs.
#[inline]
#[target_feature(enable = "avx")]
fn term(k: &[F4; 3], e: F4, i: F4, d: F4) -> F4 {
    k[0].mul(e).add(k[1].mul(i)).add(k[2].mul(d))
}

impl NativeLoop {
    /// Four designs through the plant `plant`, one per lane; None without AVX.
    pub(super) fn run_lanes<const K: usize>(&self, plant: &Fixed<K>, designs: &[Design; LANES]) -> Option<[Metrics; LANES]> {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX, checked just above
            return Some(unsafe { self.lanes_avx(plant, designs) });
        }
        let _ = (plant, designs);
        None
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn lanes_avx<const K: usize>(&self, plant: &Fixed<K>, designs: &[Design; LANES]) -> [Metrics; LANES] {
        let lane = |f: &dyn Fn(&Design) -> f64| F4::new(std::array::from_fn(|l| f(&designs[l])));
        let z_on = F4::mask(designs.map(|d| d.b_sen_z && d.b_cl_z));
        let a_on = F4::mask(designs.map(|d| d.b_sen_zdd && d.b_cl_zdd));
        // [kp, ki, kd] per axle (front, rear) of the position loop and of the acceleration loop
        let kz = [
            [lane(&|d| d.kp_z_f), lane(&|d| d.ki_z_f), lane(&|d| d.kd_z_f)],
            [lane(&|d| d.kp_z_r), lane(&|d| d.ki_z_r), lane(&|d| d.kd_z_r)],
        ];
        let ka = [
            [lane(&|d| d.kp_zdd_f), lane(&|d| d.ki_zdd_f), lane(&|d| d.kd_zdd_f)],
            [lane(&|d| d.kp_zdd_r), lane(&|d| d.ki_zdd_r), lane(&|d| d.kd_zdd_r)],
        ];
        let lim = [lane(&|d| self.limit(d.i_act_f)), lane(&|d| self.limit(d.i_act_r))];
        let ts = F4::splat(self.ts);
        let zero = F4::splat(0.0);
        let (ad, bd) = plant.step_columns();
        let out = plant.output_columns();
        let mut x = [zero; K];
        let (mut i_z, mut i_a, mut e_z0, mut e_a0) = (zero, zero, zero, zero);
        let len = self.delay + 1;
        let mut hist = vec![[zero; 2]; len];
        let mut head = 0;
        // Accum's sums; a lane that diverged adds +0.0 from then on (its sums never hold -0.0)
        let (mut sq, mut peak, mut effort) = (zero, zero, zero);
        let mut peak_effort = [zero; 2];
        let mut live = F4::mask([true; LANES]);
        let mut dead = 0i32;
        // the PID rests at zero: the samples before the plant feels the road add 0.0
        let start = if self.skip_rest { self.first_input() } else { 0 };
        for k in start..self.samples {
            let mut y = [zero; 2];
            for (c, col) in out {
                for (r, yr) in y.iter_mut().enumerate() {
                    *yr = yr.add(F4::splat(col[r]).mul(x[*c]));
                }
            }
            let dk = self.lagged_disturbance(k);
            // pid_sample; an inactive loop's term is masked to +0.0, and 0.0 + t, v + 0.0 are
            // what adding or not adding gives for every v a sum starting at 0.0 can be
            let (e_z, e_a) = (y[0].neg(), y[1].neg());
            i_z = i_z.add(ts.mul(e_z));
            i_a = i_a.add(ts.mul(e_a));
            let (d_z, d_a) = (e_z.sub(e_z0).div(ts), e_a.sub(e_a0).div(ts));
            (e_z0, e_a0) = (e_z, e_a);
            let mut f = [zero; 2];
            for (axle, fa) in f.iter_mut().enumerate() {
                let v = zero.add(term(&kz[axle], e_z, i_z, d_z).keep(z_on));
                *fa = v.add(term(&ka[axle], e_a, i_a, d_a).keep(a_on));
            }
            head = if head == 0 { len - 1 } else { head - 1 };
            hist[head] = f;
            let [hf, hr] = hist[super::native::wrap(head + self.delay, len)];
            let (sf, sr) = (hf.clamp(lim[0]), hr.clamp(lim[1]));
            let d4 = [F4::splat(dk[0]), F4::splat(dk[1]), F4::splat(dk[2]), F4::splat(dk[3])];
            let u = [sf.add(d4[0]), sf.add(d4[1]), sr.add(d4[2]), sr.add(d4[3])];
            // Accum::add in its order
            let a = y[1];
            sq = sq.add(a.mul(a).keep(live));
            peak = a.abs().keep(live).max_into(peak);
            for (i, (ui, di)) in u.iter().zip(&d4).enumerate() {
                let fi = ui.sub(*di);
                effort = effort.add(fi.mul(fi).keep(live));
                peak_effort[i / 2] = fi.abs().keep(live).max_into(peak_effort[i / 2]);
            }
            let now = dead | a.diverged();
            if now != dead {
                dead = now;
                live = F4::mask(std::array::from_fn(|l| dead >> l & 1 == 0));
                if dead == 0b1111 {
                    break;
                }
            }
            let mut nx = [zero; K];
            for (s, v) in [(ad, &x[..]), (bd, &u[..])] {
                for (c, col) in s {
                    for (r, xr) in nx.iter_mut().enumerate() {
                        *xr = xr.add(F4::splat(col[r]).mul(v[*c]));
                    }
                }
            }
            x = nx;
        }
        let (sq, peak, effort) = (sq.lanes(), peak.lanes(), effort.lanes());
        let pe = [peak_effort[0].lanes(), peak_effort[1].lanes()];
        std::array::from_fn(|l| {
            Accum { sq: sq[l], peak: peak[l], effort_sq: effort[l], peak_effort: [pe[0][l], pe[1][l]] }
                .metrics(self.samples, dead >> l & 1 == 1)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Random designs over the whole space (every class, loops on and off, gains up to twice
    /// the search bounds so that some diverge and some saturate): in lanes, in chunks of 1 to
    /// 4, each design's metrics are bit for bit the scalar loop's.
    #[test]
    fn lanes_equal_the_scalar_loop() {
        // the paper's actuators, and ones 1e6 times stronger, with which unstable loops diverge
        // instead of settling into a saturated limit cycle
        let lp = NativeLoop::default_system();
        let mut strong = NativeLoop::default_system();
        let mut cat = suspension_models::Catalogue::paper().clone();
        for a in &mut cat.actuators {
            a.limit_nm *= 1e6;
        }
        strong.use_catalogue(&cat);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let bounds = suspension_models::Catalogue::paper().design_bounds();
        let designs: Vec<Design> = (0..23)
            .map(|_| {
                let v: [f64; 18] = std::array::from_fn(|i| {
                    let (lo, hi, int) = bounds[i];
                    if int {
                        rng.gen_range(lo as i64..=hi as i64) as f64
                    } else {
                        rng.gen_range(lo..2.0 * hi)
                    }
                });
                Design::from_vec(&v)
            })
            .collect();
        for (name, lp) in [("paper", &lp), ("strong", &strong)] {
            let scalar: Vec<Metrics> = designs.iter().map(|d| lp.run(d, false).metrics).collect();
            let lanes = lp.run_many(&designs);
            for (i, (a, b)) in scalar.iter().zip(&lanes).enumerate() {
                assert_eq!(a.fv.to_bits(), b.fv.to_bits(), "{name} design {i}: {a:?} vs {b:?}");
                assert_eq!(a.peak_zddot.to_bits(), b.peak_zddot.to_bits(), "{name} design {i}");
                assert_eq!(a.rms_effort.to_bits(), b.rms_effort.to_bits(), "{name} design {i}");
                assert_eq!(a.peak_effort.map(f64::to_bits), b.peak_effort.map(f64::to_bits), "{name} design {i}");
                assert_eq!(a.unstable, b.unstable, "{name} design {i}");
            }
            // a short last chunk (23 = 5 x 4 + 3) and a pass of one design
            assert_eq!(lp.run_many(&designs[..1])[0], scalar[0]);
            let diverged = scalar.iter().filter(|m| m.unstable).count();
            if name == "strong" {
                assert!(diverged > 0 && diverged < designs.len(), "{diverged} of {} diverged", designs.len());
            }
        }
    }
}
