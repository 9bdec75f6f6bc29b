//! The identification against a known plant: the project's surrogate (its z and zddot
//! outputs), sampled exactly, driven by a disjoint multisine, with 40 dB of output noise.

use nalgebra::DMatrix;
use rand::SeedableRng;
use sysid::identify::{identify, Criterion, Settings};
use sysid::multisine::{design, Layout, Settings as Excitation};
use sysid::{Discrete, C64};

/// The surrogate's outputs z [mm] and zddot [mm/s^2], sampled with a zero-order hold.
fn surrogate(ts: f64) -> Discrete {
    let p = suspension_models::PlantSpec::surrogate();
    let flat = |x: &[Vec<f64>]| x.iter().flatten().copied().collect::<Vec<f64>>();
    let (n, m) = (p.n(), p.m());
    let (ad, bd) = suspension_models::linalg::zoh(&flat(&p.a), &flat(&p.b), n, m, ts);
    let rows = [0, 2];
    Discrete {
        a: DMatrix::from_row_slice(n, n, &ad),
        b: DMatrix::from_row_slice(n, m, &bd),
        c: DMatrix::from_fn(2, n, |i, j| p.c[rows[i]][j]),
        d: DMatrix::zeros(2, m),
        ts,
    }
}

#[test]
fn the_surrogate_is_recovered_within_half_a_db_and_5_degrees_over_1_to_100_hz() {
    recovered(Criterion::OutputError);
}

#[test]
fn the_time_domain_prediction_error_fit_recovers_it_too() {
    recovered(Criterion::Prediction);
}

fn recovered(criterion: Criterion) {
    let ts = 1e-3;
    let ex = Excitation { inputs: 4, fmin: 0.1, fmax: 200.0, period: 10.0, ts, amplitude: 0.5, layout: Layout::Disjoint, seed: 1 };
    let ms = design(&ex).unwrap();
    let u: Vec<Vec<f64>> = (0..4).map(|j| ms.repeat(j, 6)).collect();
    let uref: Vec<&[f64]> = u.iter().map(Vec::as_slice).collect();
    let truth = surrogate(ts);
    let mut y = truth.simulate(&uref);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    for yi in y.iter_mut() {
        sysid::data::add_noise(yi, 40.0, &mut rng);
    }
    let yref: Vec<&[f64]> = y.iter().map(Vec::as_slice).collect();
    let names: Vec<String> = ["u_fr", "u_fl", "u_rr", "u_rl"].map(String::from).to_vec();
    let t = std::time::Instant::now();
    let id = identify(&uref, &yref, &names, ts, &Settings { criterion, ..Settings::default() }, &mut |_, _| {}).unwrap();
    eprintln!("identified in {:.2} s", t.elapsed().as_secs_f64());
    eprintln!("singular values {:?}", &id.subspace.singular_values[..8]);
    eprintln!(
        "LM {} iterations, cost {:.3e} -> {:.3e}, per dof {:.3}",
        id.refined.iterations, id.refined.cost_start, id.refined.cost, id.refined.cost_per_dof
    );
    if let Some(p) = &id.predictor {
        eprintln!(
            "PEM {} iterations, cost {:.4e} -> {:.4e}, rms errors {:?}, K {:?}",
            p.iterations,
            p.cost_start,
            p.cost,
            p.rms_error,
            p.k.as_slice()
        );
    }
    eprintln!("fit est {:?} val {:?}, FRF error vs measured {:?}", id.fit_estimation, id.fit_validation, id.frf_error);
    assert_eq!(id.period, 10_000);
    // zddot (the paper's Figure 4 output): every input, 1-100 Hz
    let ratio = |i: usize, j: usize, f: f64| -> C64 { id.model.frf(f).unwrap()[(i, j)] / truth.frf(f).unwrap()[(i, j)] };
    let worst = |i: usize, hi: f64| {
        let mut w = (0.0f64, 0.0f64);
        for k in 10..=(hi * 10.0) as usize {
            for j in 0..4 {
                let r = ratio(i, j, k as f64 * 0.1);
                w = (w.0.max((20.0 * r.norm().log10()).abs()), w.1.max(r.arg().to_degrees().abs()));
            }
        }
        w
    };
    let (zdd_db, zdd_deg) = worst(1, 100.0);
    eprintln!("zddot against the true plant over 1-100 Hz: {zdd_db:.3} dB, {zdd_deg:.3} deg");
    assert!(zdd_db < 0.5 && zdd_deg < 5.0, "zddot: {zdd_db} dB, {zdd_deg} deg");
    // z falls as 1/f^4: above ~20 Hz its lines are below the noise, so there the model's z is
    // judged against the size of its response, not line by line
    let (z_db, z_deg) = worst(0, 20.0);
    eprintln!("z over 1-20 Hz: {z_db:.3} dB, {z_deg:.3} deg");
    assert!(z_db < 0.5 && z_deg < 5.0, "z: {z_db} dB, {z_deg} deg");
    let peak = (1..=1000).map(|k| truth.frf(k as f64 * 0.1).unwrap()[(0, 0)].norm()).fold(0.0, f64::max);
    let abs = (10..=1000)
        .map(|k| {
            let f = k as f64 * 0.1;
            (id.model.frf(f).unwrap()[(0, 0)] - truth.frf(f).unwrap()[(0, 0)]).norm() / peak
        })
        .fold(0.0, f64::max);
    eprintln!("z over 1-100 Hz: largest error {abs:.2e} of its peak response");
    assert!(abs < 1e-3);
    // the continuous model is the surrogate's heave part (its block of A is decoupled from
    // the pitch states, which z and zddot do not see): the same poles, within 0.5 %
    let mut poles: Vec<f64> = id.continuous.poles().iter().map(|p| p.norm()).collect();
    poles.sort_by(f64::total_cmp);
    let p = suspension_models::PlantSpec::surrogate();
    let heave: Vec<usize> = ["z", "zdot", "Fz", "Fzdot"].iter().map(|n| p.state_names.iter().position(|s| s == n).unwrap()).collect();
    let block = DMatrix::from_fn(4, 4, |i, j| p.a[heave[i]][heave[j]]);
    let mut truth: Vec<f64> = block.complex_eigenvalues().iter().map(|p| p.norm()).collect();
    truth.sort_by(f64::total_cmp);
    let worst = poles.iter().zip(&truth).map(|(a, b)| (a / b - 1.0).abs()).fold(0.0, f64::max);
    assert!(poles.len() == 4 && worst < 5e-3, "pole magnitudes {poles:?} against the heave block's {truth:?}");
}

/// Three decoupled modes (3, 12 and 40 Hz, damping 0.1 to 0.2), each seen by both outputs
/// and driven by every input: a minimal order of 6, not the surrogate's 4.
fn three_modes(ts: f64) -> Discrete {
    let (n, m) = (6, 4);
    let mut a = vec![0.0; n * n];
    for (k, (f, zeta)) in [(3.0, 0.1), (12.0, 0.15), (40.0, 0.2)].into_iter().enumerate() {
        let w = 2.0 * std::f64::consts::PI * f;
        let (i, j) = (2 * k, 2 * k + 1);
        a[i * n + j] = 1.0;
        a[j * n + i] = -w * w;
        a[j * n + j] = -2.0 * zeta * w;
    }
    let b: Vec<f64> = (0..n * m).map(|k| if (k / m) % 2 == 1 { 1.0 + 0.3 * (k % m) as f64 } else { 0.0 }).collect();
    let (ad, bd) = suspension_models::linalg::zoh(&a, &b, n, m, ts);
    Discrete {
        a: DMatrix::from_row_slice(n, n, &ad),
        b: DMatrix::from_row_slice(n, m, &bd),
        c: DMatrix::from_row_slice(2, n, &[1e3, 0.0, 2e2, 0.0, 5e1, 0.0, 1e3, 1.0, -4e2, 0.5, 3e1, 0.2]),
        d: DMatrix::zeros(2, m),
        ts,
    }
}

/// 6 periods of 2 s of `truth` driven by a multisine of `layout`, with `snr_db` of output
/// noise (None: none, as a simulated experiment gives): (inputs, outputs).
fn record(truth: &Discrete, layout: Layout, snr_db: Option<f64>) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let ex = Excitation { inputs: 4, fmin: 0.5, fmax: 200.0, period: 2.0, ts: truth.ts, amplitude: 0.5, layout, seed: 3 };
    let ms = design(&ex).unwrap();
    let u: Vec<Vec<f64>> = (0..4).map(|j| ms.repeat(j, 6)).collect();
    let uref: Vec<&[f64]> = u.iter().map(Vec::as_slice).collect();
    let mut y = truth.simulate(&uref);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    for yi in y.iter_mut() {
        if let Some(db) = snr_db {
            sysid::data::add_noise(yi, db, &mut rng);
        }
    }
    (u, y)
}

const NAMES: [&str; 4] = ["u1", "u2", "u3", "u4"];

/// `identify_best` among orders 1..=10 on a [`record`].
fn best_of(truth: &Discrete, layout: Layout, snr_db: Option<f64>) -> (sysid::identify::Identified, Vec<sysid::identify::OrderScore>) {
    let (u, y) = record(truth, layout, snr_db);
    let (uref, yref): (Vec<&[f64]>, Vec<&[f64]>) = (u.iter().map(Vec::as_slice).collect(), y.iter().map(Vec::as_slice).collect());
    let names: Vec<String> = NAMES.map(String::from).to_vec();
    let orders: Vec<usize> = (1..=10).collect();
    sysid::identify::identify_best(&uref, &yref, &names, truth.ts, &Settings::default(), &orders, &mut |_, _| {}).unwrap()
}

/// The largest |dB| and |deg| of `model` against `truth` over 1-100 Hz, every channel.
fn against_truth(model: &Discrete, truth: &Discrete) -> (f64, f64) {
    let mut w = (0.0f64, 0.0f64);
    for k in 10..=1000 {
        let f = k as f64 * 0.1;
        let (gm, gt) = (model.frf(f).unwrap(), truth.frf(f).unwrap());
        for i in 0..gt.nrows() {
            for j in 0..gt.ncols() {
                let r = gm[(i, j)] / gt[(i, j)];
                w = (w.0.max((20.0 * r.norm().log10()).abs()), w.1.max(r.arg().to_degrees().abs()));
            }
        }
    }
    w
}

/// An order above the minimal one whose fit puts its spare state at a negative real discrete
/// pole (no continuous model holds it; orders 7, 9 and 11 of this record all do): the model
/// is reduced by balanced truncation, said so, and is within half a dB of the truth when kept
/// at the minimal order (a dB above it, where its spare states fit some noise).
#[test]
fn an_order_with_a_negative_real_pole_is_reduced_not_refused() {
    let truth = three_modes(1e-3);
    let (u, y) = record(&truth, Layout::Random, Some(40.0));
    let (uref, yref): (Vec<&[f64]>, Vec<&[f64]>) = (u.iter().map(Vec::as_slice).collect(), y.iter().map(Vec::as_slice).collect());
    let names: Vec<String> = NAMES.map(String::from).to_vec();
    let mut reduced = 0;
    for order in [7, 9] {
        let id = identify(&uref, &yref, &names, truth.ts, &Settings { order, ..Settings::default() }, &mut |_, _| {}).unwrap();
        if let Some(r) = &id.reduced {
            reduced += 1;
            assert!(r.from == order && r.to < order && r.pole <= 0.0 && r.dropped < 1e-2, "{r:?}");
            let words = sysid::identify::verdict(&id, &[], 100).join(" ");
            assert!(words.contains("reduced to order") && words.contains("balanced truncation"), "{words}");
        }
        // kept at the minimal order 6, as good as it; above it, the spare states fit some noise
        let (db, deg) = against_truth(&id.model, &truth);
        let limit = if id.model.a.nrows() == 6 { 0.5 } else { 1.0 };
        assert!(db < limit && deg < 5.0, "order {order} (kept {}): {db} dB, {deg} deg", id.model.a.nrows());
    }
    assert!(reduced > 0, "neither order needed reducing: the record no longer shows the case");
}

/// The order chosen for disjoint lines ([`best_of`]).
fn chosen(truth: &Discrete, snr_db: Option<f64>) -> (usize, Vec<sysid::identify::OrderScore>) {
    let (id, scores) = best_of(truth, Layout::Disjoint, snr_db);
    (id.model.a.nrows(), scores)
}

#[test]
fn the_order_is_chosen_as_the_minimal_one_with_noise_and_without() {
    for (label, truth, want) in [("three modes", three_modes(1e-3), 6), ("the surrogate's z and zddot", surrogate(1e-3), 4)] {
        for snr in [Some(40.0), None] {
            let (got, scores) = chosen(&truth, snr);
            assert_eq!(got, want, "{label}, noise {snr:?}: {scores:#?}");
            // with noise, what the chosen order leaves is noise (cost per dof about 1) and every
            // lower order leaves more
            let per_dof = |order: usize| match scores.iter().find(|s| s.order == order).map(|s| &s.outcome) {
                Some(sysid::identify::Outcome::Fitted { cost_per_dof, .. }) => Some(*cost_per_dof),
                _ => None,
            };
            let at = per_dof(want).unwrap();
            if snr.is_some() {
                assert!((0.9..1.1).contains(&at), "{label}: order {want} cost per dof {at}");
            }
            for lower in 1..want {
                assert!(per_dof(lower).is_none_or(|c| c > at), "{label}, noise {snr:?}: order {lower} {:?} against {at}", per_dof(lower));
            }
        }
    }
}

/// Random phases on every input on every line (a rig's usual single experiment): the
/// measured FRF on every line for every input (the local polynomial method), close to the
/// true one where G is smooth over the method's window, and the model of the order chosen
/// within half a dB and 5 degrees of the truth over 1-100 Hz.
#[test]
fn random_phases_on_every_input_give_the_frf_on_every_line_and_the_model() {
    let truth = three_modes(1e-3);
    let (id, _) = best_of(&truth, Layout::Random, Some(40.0));
    assert_eq!(id.frf.len(), 4 * id.spectra.lines(), "an FRF line per input on every excited line");
    // the measured FRF against the truth, within its own standard deviation where G changes
    // little over the method's window (above 20 Hz), and the deviation itself: the rms of
    // |measured - true| / sigma about 1 (it is the complex estimate's standard deviation)
    let (mut sum, mut count) = (0.0, 0);
    for line in id.frf.iter().filter(|l| l.f_hz >= 20.0 && l.f_hz <= 100.0) {
        let sysid::periodic::Channel::One(j) = line.channel else { panic!("one input per line") };
        let g = truth.frf(line.f_hz).unwrap();
        for i in 0..2 {
            sum += ((line.g[i] - g[(i, j)]).norm() / line.sigma[i]).powi(2);
            count += 1;
        }
    }
    let rms = (sum / count as f64).sqrt();
    eprintln!("local polynomial FRF, 20-100 Hz: rms |error| / sigma {rms:.3} over {count} values");
    assert!((0.7..1.4).contains(&rms), "rms of the local polynomial FRF's error over its sigma, 20-100 Hz: {rms}");
    let w = against_truth(&id.model, &truth);
    eprintln!("order {}: {:.3} dB, {:.3} deg against the truth, 1-100 Hz", id.model.a.nrows(), w.0, w.1);
    assert!(id.model.a.nrows() == 6 && w.0 < 0.5 && w.1 < 5.0, "order {}: {} dB, {} deg", id.model.a.nrows(), w.0, w.1);
}
