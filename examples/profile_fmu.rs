//! One FMU-path evaluation, for profilers (`valgrind --tool=callgrind`).
fn main() {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "target/fmu".into()));
    let mut lp = codesign::bench::default_system(&dir, 2).unwrap();
    lp.samples = 3000;
    let d = codesign::bench::designs()[1];
    let m = lp.run(&d, false).unwrap().metrics;
    println!("{m:?}");
}
