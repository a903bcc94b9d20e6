//! The physics of docs/model.md, section 'Plant', as seen through FlexibleLink's C functions: the first
//! free-vibration frequency, conservation of energy, growth of the hub momentum under a
//! constant torque, and the built-in disturbance profile.

use flexible_link::DEFINITION;
use flexlink_model::disturbance::tau_d;
use fmi2_conformance::TestInstance;
use fmi2_export::sys::fmi2Status::fmi2OK;

/// Linearised first frequency for N = 1 and the default parameters (docs/model.md, section
/// 'Invariants').
const OMEGA_1_N1: f64 = 279.6910296;

/// A plant with the given parameters, initialized at t = 0.
fn plant(reals: &[(&str, f64)], integers: &[(&str, i32)]) -> TestInstance {
    let instance = TestInstance::new(&DEFINITION, "physics").expect("instantiate FlexibleLink");
    for &(name, value) in reals {
        instance
            .set_real(name, value)
            .expect("set a Real parameter");
    }
    for &(name, value) in integers {
        instance
            .set_integer(name, value)
            .expect("set an Integer parameter");
    }
    instance.initialize(0.0).expect("initialize FlexibleLink");
    instance
}

/// Steps `n` times by `h` (tc = k h), reading `outputs` after each; returns (t, values) rows,
/// the first row being the initial values.
fn simulate(plant: &TestInstance, h: f64, n: u32, outputs: &[&str]) -> Vec<(f64, Vec<f64>)> {
    let vrs: Vec<u32> = outputs
        .iter()
        .map(|name| plant.vr(name).expect("declared output"))
        .collect();
    let mut rows = Vec::with_capacity(n as usize + 1);
    rows.push((0.0, plant.get_reals(&vrs).expect("initial outputs")));
    for k in 0..n {
        let tc = f64::from(k) * h;
        assert_eq!(plant.do_step(tc, h), fmi2OK, "{:?}", plant.take_lines());
        rows.push((tc + h, plant.get_reals(&vrs).expect("outputs")));
    }
    rows
}

#[test]
fn the_free_vibration_of_w_tip_has_the_first_natural_frequency() {
    let plant = plant(&[("q_start[1]", 1e-4), ("theta_start", 0.0)], &[]);
    let rows = simulate(&plant, 1e-5, 50_000, &["w_tip"]);
    let mean = rows.iter().map(|(_, w)| w[0]).sum::<f64>() / rows.len() as f64;
    let crossings: Vec<f64> = rows
        .windows(2)
        .filter_map(|pair| {
            let ((t0, w0), (t1, w1)) = (&pair[0], &pair[1]);
            let (a, b) = (w0[0] - mean, w1[0] - mean);
            (a.is_sign_negative() != b.is_sign_negative()).then(|| t0 - a * (t1 - t0) / (b - a))
        })
        .collect();
    assert!(crossings.len() > 20, "{} zero crossings", crossings.len());
    let half_period =
        (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let omega = std::f64::consts::PI / half_period;
    assert!(
        (omega / OMEGA_1_N1 - 1.0).abs() < 1e-3,
        "omega = {omega} rad/s, expected {OMEGA_1_N1}"
    );
}

fn energy_drift(n_modes: i32) -> f64 {
    let plant = plant(
        &[
            ("beta_s", 0.0),
            ("theta_dot_start", 0.1),
            ("q_start[1]", 1e-4),
        ],
        &[("n_modes", n_modes)],
    );
    let rows = simulate(&plant, 1e-3, 10_000, &["energy"]);
    let e0 = rows[0].1[0];
    assert!(e0 > 0.0, "energy(0) = {e0}");
    rows.iter()
        .map(|(_, e)| ((e[0] - e0) / e0).abs())
        .fold(0.0, f64::max)
}

#[test]
fn energy_is_conserved_without_torque_and_damping_for_one_mode() {
    let drift = energy_drift(1);
    assert!(drift < 1e-9, "relative energy drift {drift:e} over 10 s");
}

#[test]
fn energy_is_conserved_without_torque_and_damping_for_four_modes() {
    let drift = energy_drift(4);
    assert!(drift < 1e-9, "relative energy drift {drift:e} over 10 s");
}

#[test]
fn a_constant_torque_grows_the_hub_momentum_as_u_t() {
    let u = 2e-4;
    let plant = plant(&[("theta_dot_start", 0.05), ("q_start[1]", 1e-4)], &[]);
    plant.set_real("u", u).expect("set u");
    let rows = simulate(&plant, 1e-3, 2_000, &["momentum"]);
    let m0 = rows[0].1[0];
    let scale = rows.iter().map(|(_, m)| m[0].abs()).fold(u * 2.0, f64::max);
    for (t, m) in &rows {
        let expected = m0 + u * t;
        assert!(
            (m[0] - expected).abs() <= 1e-9 * scale,
            "momentum({t}) = {} vs {expected}",
            m[0]
        );
    }
    assert!(rows[rows.len() - 1].1[0] > m0, "the momentum grew");
}

#[test]
fn the_built_in_disturbance_adds_the_model_profile() {
    let held = 2e-3;
    let plant = plant(&[], &[("disturbance", 1)]);
    plant.set_real("tau_d", held).expect("set tau_d");
    // 3072 steps of 2^-10 s end exactly at t = 3 s.
    let h = 1.0 / 1024.0;
    let rows = simulate(&plant, h, 3072, &["tau_d_total"]);
    let (t, total) = &rows[rows.len() - 1];
    assert_eq!(*t, 3.0);
    assert_eq!(
        total[0].to_bits(),
        (held + tau_d(3.0)).to_bits(),
        "tau_d_total(3) = {} vs {} + {}",
        total[0],
        held,
        tau_d(3.0)
    );
    assert!(tau_d(3.0) != 0.0, "the profile is on at 3 s");
    let off = self::plant(&[], &[]);
    off.set_real("tau_d", held).expect("set tau_d");
    let rows = simulate(&off, 0.5, 6, &["tau_d_total"]);
    assert_eq!(rows[6].1[0], held, "disturbance = 0: the input alone");
}
