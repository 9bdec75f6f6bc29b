//! One steady-state FMU-path evaluation, for profilers:
//! valgrind --tool=callgrind --collect-atstart=no --toggle-collect='*profile_fmu::measured*'
fn main() {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "target/fmu".into()));
    let mut lp = codesign::bench::default_system(&dir, 2).unwrap();
    lp.samples = 3000;
    let d = codesign::bench::designs()[1];
    lp.run(&d, false).unwrap(); // warm-up: road synthesis, ZOH
    measured(&mut lp, &d);
}

#[inline(never)]
fn measured(lp: &mut codesign::cosim::System, d: &suspension_models::Design) {
    let m = lp.run(d, false).unwrap().metrics;
    println!("{m:?}");
}
