//! Time-domain invariants of the arm model (docs/model.md, section 'Invariants') under the default
//! integrator settings: free-vibration frequency, energy and momentum conservation,
//! momentum growth under a constant torque, dissipation with `beta_s > 0`.

use flexlink_model::integrator::{advance, IntegratorSettings};
use flexlink_model::{ArmModel, ArmParameters, ArmState};

/// Default communication step (docs/verification.md, section 'Sampling effects').
const STEP: f64 = 1e-4;

fn model(params: ArmParameters) -> ArmModel {
    ArmModel::new(&params).expect("valid parameters")
}

fn exercising_state() -> ArmState {
    let mut s = ArmState {
        theta_dot: 0.1,
        ..ArmState::default()
    };
    s.q[0] = 1e-4;
    s
}

/// Runs `steps` communication steps with hub torque `torque(t)`, calling `observe(t, state)`
/// after every step.
fn simulate(
    m: &ArmModel,
    state: &mut ArmState,
    steps: u64,
    torque: &dyn Fn(f64) -> f64,
    mut observe: impl FnMut(f64, &ArmState),
) {
    let settings = IntegratorSettings::default();
    for k in 0..steps {
        let t = k as f64 * STEP;
        advance(m, state, t, STEP, torque, &settings);
        observe(t + STEP, state);
    }
}

#[test]
fn energy_is_conserved_over_10_s_at_default_settings() {
    for n_modes in 1..=4 {
        let m = model(ArmParameters {
            n_modes,
            ..ArmParameters::default()
        });
        let mut s = exercising_state();
        let e0 = m.energy(&s);
        let mut drift: f64 = 0.0;
        let mut max_tip: f64 = 0.0;
        simulate(&m, &mut s, 100_000, &|_| 0.0, |_, s| {
            drift = drift.max(((m.energy(s) - e0) / e0).abs());
            max_tip = max_tip.max(m.tip_deflection(&s.q).abs());
        });
        assert!(drift < 1e-9, "N={n_modes}: energy drift {drift:e}");
        // The flexible modes really are exercised and the arm really rotated.
        assert!(
            max_tip > 5e-5,
            "N={n_modes}: max tip deflection {max_tip:e}"
        );
        assert!(s.theta > 0.5, "N={n_modes}: theta(10 s) = {}", s.theta);
    }
}

#[test]
fn energy_is_conserved_over_10_s_at_the_per_mode_settings() {
    for n_modes in 1..=4 {
        let m = model(ArmParameters {
            n_modes,
            ..ArmParameters::default()
        });
        let settings = IntegratorSettings::for_modes(n_modes);
        let mut s = exercising_state();
        let e0 = m.energy(&s);
        let mut drift: f64 = 0.0;
        for k in 0..100_000u64 {
            advance(&m, &mut s, k as f64 * STEP, STEP, &|_| 0.0, &settings);
            drift = drift.max(((m.energy(&s) - e0) / e0).abs());
        }
        assert!(
            drift < 1e-9,
            "N={n_modes}: energy drift {drift:e} at {settings:?}"
        );
    }
}

#[test]
fn free_vibration_frequency_equals_omega_1() {
    let m = model(ArmParameters::default());
    let omega_1 = m.linearised_frequencies()[0];
    let mut s = ArmState::default();
    s.q[0] = 1e-6;
    // Zero crossings of w_tip, located by linear interpolation between samples.
    let mut crossings = Vec::new();
    let mut previous = (0.0, m.tip_deflection(&s.q));
    simulate(&m, &mut s, 10_000, &|_| 0.0, |t, s| {
        let w = m.tip_deflection(&s.q);
        if previous.1 != 0.0 && previous.1.signum() != w.signum() {
            crossings.push(previous.0 + (t - previous.0) * previous.1 / (previous.1 - w));
        }
        previous = (t, w);
    });
    // 1 s at omega_1 / (2 pi) = 44.5 Hz: about 89 half periods.
    assert!(crossings.len() > 80, "{} crossings", crossings.len());
    let half_periods = (crossings.len() - 1) as f64;
    let period = 2.0 * (crossings[crossings.len() - 1] - crossings[0]) / half_periods;
    let measured = 2.0 * std::f64::consts::PI / period;
    let error = ((measured - omega_1) / omega_1).abs();
    assert!(
        error < 1e-4,
        "measured {measured} vs omega_1 {omega_1}: {error:e}"
    );
    assert!(((omega_1 - 279.6910296) / 279.6910296).abs() < 1e-6);
}

#[test]
fn momentum_is_conserved_without_torque_and_grows_as_u_t() {
    for n_modes in [1, 4] {
        let m = model(ArmParameters {
            n_modes,
            ..ArmParameters::default()
        });
        for u in [0.0, 1e-3] {
            let mut s = exercising_state();
            let p0 = m.momentum(&s);
            let mut worst: f64 = 0.0;
            simulate(&m, &mut s, 20_000, &|_| u, |t, s| {
                let expected = p0 + u * t;
                let scale = expected.abs().max(u * t);
                worst = worst.max((m.momentum(s) - expected).abs() / scale);
            });
            assert!(worst < 1e-9, "N={n_modes}, u={u}: momentum error {worst:e}");
        }
    }
}

#[test]
fn damping_dissipates_energy_as_qdot_cs_qdot() {
    // dE/dt = u thd - qd^T Cs qd (docs/model.md, section 'Invariants'), here with u = 0.
    let m = model(ArmParameters {
        n_modes: 2,
        beta_s: 1e-4,
        ..ArmParameters::default()
    });
    let k = *m.stiffness();
    let dissipation = |s: &ArmState| {
        let mut p = 0.0;
        for (row, qd_i) in k.iter().zip(&s.q_dot).take(2) {
            for (k_ij, qd_j) in row.iter().zip(&s.q_dot).take(2) {
                p += qd_i * 1e-4 * k_ij * qd_j;
            }
        }
        p
    };
    let mut s = exercising_state();
    let e0 = m.energy(&s);
    let mut previous_energy = e0;
    let mut previous_power = dissipation(&s);
    let mut dissipated = 0.0;
    let mut monotone = true;
    simulate(&m, &mut s, 5_000, &|_| 0.0, |_, s| {
        let e = m.energy(s);
        monotone &= e < previous_energy;
        previous_energy = e;
        let power = dissipation(s);
        dissipated += 0.5 * STEP * (previous_power + power);
        previous_power = power;
    });
    assert!(monotone, "energy must decrease at every step");
    let e = m.energy(&s);
    // The flexible energy (0.5 K q^2 = 3.9e-6 J of 2.1e-5 J) decays by e^-(beta_s omega^2 t).
    assert!(e0 - e > 1e-6, "dissipated only {}", e0 - e);
    let balance = ((e0 - e) - dissipated).abs() / (e0 - e);
    assert!(balance < 1e-4, "energy balance error {balance:e}");
}
