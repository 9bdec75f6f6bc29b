//! The cost of single FMI calls on one of our FMUs (FMI 2.0 CS), for profilers and for the
//! per-call floor: `profile_calls [MODEL] [get0|get1|get|set|step|stepget] [N] [FMI version 2|3] [FMU folder]`, e.g.
//! valgrind --tool=callgrind --collect-atstart=no --toggle-collect='*profile_calls::measured*' \
//!     target/release/examples/profile_calls SuspensionController set 10000
use codesign::master::{Fmu, Kind};
use std::time::Instant;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let name = a.get(1).map(|s| s.as_str()).unwrap_or("SuspensionPlant");
    let op = a.get(2).map(|s| s.as_str()).unwrap_or("get1");
    let n: usize = a.get(3).and_then(|s| s.parse().ok()).unwrap_or(30_000);
    let version = a.get(4).map(|s| s.as_str()).unwrap_or("2");
    let dir = a.get(5).map(|s| s.as_str()).unwrap_or("target/fmu");
    let f = Fmu::open(format!("{dir}/fmi{version}/{name}.fmu")).unwrap();
    let mut s = f.instantiate("x", Kind::CoSimulation, false).unwrap();
    s.enter_init(0.0, Some(1e9), None).unwrap();
    s.exit_init().unwrap();
    let outs: Vec<u32> = f.md.variables.iter().filter(|v| v.causality == codesign::master::Causality::Output).map(|v| v.vr).collect();
    let ins: Vec<u32> = f.md.variables.iter().filter(|v| v.causality == codesign::master::Causality::Input).map(|v| v.vr).collect();
    let mut o = vec![0.0; outs.len()];
    let iv = vec![0.0; ins.len()];
    let t = Instant::now();
    measured(&mut *s, op, n, &outs, &mut o, &ins, &iv);
    println!("{name} {op}: {:.1} ns", t.elapsed().as_secs_f64() / n as f64 * 1e9);
}
#[inline(never)]
fn measured(s: &mut dyn codesign::master::Slave, op: &str, n: usize, outs: &[u32], o: &mut [f64], ins: &[u32], iv: &[f64]) {
    let mut tt = 0.0;
    for _ in 0..n {
        match op {
            "get1" => s.get_real(&outs[..1], &mut o[..1]).unwrap(),
            "get" => s.get_real(outs, o).unwrap(),
            "get0" => s.get_real(&[], &mut []).unwrap(),
            "set" => s.set_real(ins, iv).unwrap(),
            "step" => {
                s.do_step(tt, 1e-3).unwrap();
                tt += 1e-3
            }
            _ => {
                s.do_step(tt, 1e-3).unwrap();
                tt += 1e-3;
                s.get_real(outs, o).unwrap()
            }
        }
    }
}
