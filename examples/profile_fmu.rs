//! One steady-state FMU-path evaluation, for profilers:
//! valgrind --tool=callgrind --collect-atstart=no --toggle-collect="*profile_fmu::measured*" target/release/examples/profile_fmu target/fmu [N] [FMI version: 2 or 3]
fn main() {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "target/fmu".into()));
    let version: u8 = std::env::args().nth(3).and_then(|s| s.parse().ok()).unwrap_or(2);
    let mut lp = codesign::evaluate::fmu::FmuLoop::default_system(&dir, version).unwrap();
    let d = codesign::bench::designs()[1];
    lp.run(&d, false).unwrap(); // warm-up: road synthesis, ZOH
    let n: usize = std::env::args().nth(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    for _ in 0..n {
        measured(&mut lp, &d);
    }
}

#[inline(never)]
fn measured(lp: &mut codesign::evaluate::fmu::FmuLoop, d: &suspension_models::Design) {
    let m = lp.run(d, false).unwrap().metrics;
    println!("{m:?}");
}
