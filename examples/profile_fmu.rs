//! One FMU-path evaluation, for profilers (`valgrind --tool=callgrind`).
fn main() {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "target/fmu".into()));
    let f = codesign::bench::Fmus::open(&dir, 2).unwrap();
    let mut lp = f.closed_loop().unwrap();
    lp.samples = 3000;
    let d = codesign::bench::designs()[1];
    let m = lp.run(&d, false).unwrap().metrics;
    println!("{m:?}");
}
