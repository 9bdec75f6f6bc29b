//! One native-path evaluation, for profilers (the bench's active design, as profile_fmu), or
//! with `lanes` four of them in one pass:
//! valgrind --tool=callgrind --collect-atstart=no --toggle-collect="*profile_native::measured*" target/release/examples/profile_native [N] [lanes]
fn main() {
    let lp = codesign::evaluate::native::NativeLoop::default_system();
    let d = codesign::bench::designs()[1];
    lp.run(&d, false); // warm-up
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(1);
    let lanes = std::env::args().nth(2).is_some_and(|a| a == "lanes");
    for _ in 0..n {
        if lanes {
            measured_lanes(&lp, &[d; 4]);
        } else {
            measured(&lp, &d);
        }
    }
}

#[inline(never)]
fn measured(lp: &codesign::evaluate::native::NativeLoop, d: &suspension_models::Design) {
    let m = lp.run(d, false).metrics;
    println!("{m:?}");
}

#[inline(never)]
fn measured_lanes(lp: &codesign::evaluate::native::NativeLoop, d: &[suspension_models::Design]) {
    let m = lp.run_many(d);
    println!("{:?}", m[3]);
}
