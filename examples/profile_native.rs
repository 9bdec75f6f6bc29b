//! Where the native loop's time goes (a development aid; `codesign bench` is the benchmark).
use codesign::evaluate::native::NativeLoop;
use std::time::Instant;
use suspension_models::linalg::DiscreteLti;
use suspension_models::{Design, PlantSpec};

fn main() {
    let s = PlantSpec::surrogate();
    let f = |m: &Vec<Vec<f64>>| m.iter().flatten().copied().collect::<Vec<_>>();
    let lti = DiscreteLti::zoh(&f(&s.a), &f(&s.b), &f(&s.c), &f(&s.d), 8, 4, 1e-3);
    println!("non-zeros: Ad {:?}", lti.ad);
    let (mut x, mut xn) = (vec![0.0; 8], vec![0.0; 8]);
    let u = [0.1, 0.2, 0.3, 0.4];
    let t = Instant::now();
    for _ in 0..30_000 {
        lti.step(&x, &u, &mut xn);
        std::mem::swap(&mut x, &mut xn);
    }
    println!("30,000 LTI steps: {:?} ({})", t.elapsed(), x[0]);
    calibrate();
    let nl = NativeLoop::default_system();
    let t = Instant::now();
    for _ in 0..10 {
        std::hint::black_box(nl.run(&Design::default(), false));
    }
    println!("native run: {:?}", t.elapsed() / 10);
}

#[allow(dead_code)]
fn calibrate() {
    // fixed-size dense 8x12 column axpy, for scale
    let m = [[0.001f64; 8]; 12];
    let mut z = [0.0f64; 12];
    let mut out = [0.0f64; 8];
    let t = Instant::now();
    for k in 0..30_000 {
        z[8] = k as f64;
        out = [0.0; 8];
        for c in 0..12 {
            for r in 0..8 {
                out[r] += m[c][r] * z[c];
            }
        }
        z[..8].copy_from_slice(&out);
    }
    println!("fixed 8x12: {:?} ({})", t.elapsed(), out[0]);
}
