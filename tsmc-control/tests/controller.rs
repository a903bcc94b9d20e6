//! Parameters, validation, sampled-data semantics and state save/restore of
//! the Controller (docs/model.md, sections 'Trajectories and disturbance' to 'Fuzzy scheduler';
//! semantics in the crate docs).

use flexlink_model::{ArmModel, ArmParameters};
use tsmc_control::power::{sat, signed_power, signed_power_with_derivatives};
use tsmc_control::{
    Controller, ControllerError, ControllerParameters, ExternalReference, Law, Measurement,
    TrajectoryKind, STATE_WORDS,
};

fn rejected(mutate: impl Fn(&mut ControllerParameters), name: &str) {
    let mut params = ControllerParameters::default();
    mutate(&mut params);
    let err = params.validate().expect_err(name);
    assert_eq!(err.parameter().as_deref(), Some(name), "{err}");
    assert!(err.to_string().contains(name), "{err}");
    let from_new = Controller::new(params).expect_err(name);
    assert_eq!(from_new.to_string(), err.to_string());
}

#[test]
fn validate_names_each_bad_parameter() {
    rejected(|p| p.p_fixed = 0.5, "p_fixed");
    rejected(|p| p.p_fixed = 1.01, "p_fixed");
    rejected(|p| p.p_fixed = f64::NAN, "p_fixed");
    rejected(|p| p.r_fixed = 0.0, "r_fixed");
    rejected(|p| p.r_fixed = 1.5, "r_fixed");
    rejected(|p| p.tau_p = 0.0, "tau_p");
    rejected(|p| p.tau_p = -0.02, "tau_p");
    rejected(|p| p.lambda = 0.0, "lambda");
    rejected(|p| p.lambda = f64::NAN, "lambda");
    rejected(|p| p.k = -1.0, "k");
    rejected(|p| p.k = f64::INFINITY, "k");
    rejected(|p| p.k_b = -3.0, "k_b");
    rejected(|p| p.phi_b = 0.0, "phi_b");
    rejected(|p| p.eps_e = 0.0, "eps_e");
    rejected(|p| p.eps_s = -1e-3, "eps_s");
    rejected(|p| p.e1 = 0.0, "e1");
    rejected(|p| p.e2 = -1e-4, "e2");
    rejected(|p| p.lambda2 = 0.0, "lambda2");
    rejected(|p| p.k2 = 0.0, "k2");
    rejected(|p| p.rho_xi = -1.0, "rho_xi");
    rejected(|p| p.bump.duration = 0.0, "bump.duration");
    rejected(|p| p.bump.amplitude = f64::NAN, "bump.amplitude");
    rejected(|p| p.sine.window = -1.0, "sine.window");
    rejected(|p| p.sine.frequency = -0.2, "sine.frequency");
    rejected(|p| p.nominal.n_modes = 0, "nominal.n_modes");
    rejected(|p| p.nominal.n_modes = 5, "nominal.n_modes");
    rejected(|p| p.nominal.length = -0.22, "nominal.L");
    rejected(|p| p.nominal.ei = f64::NAN, "nominal.EI");
}

#[test]
fn defaults_and_range_ends_are_valid() {
    let defaults = ControllerParameters::default();
    assert!(defaults.validate().is_ok());
    assert_eq!(defaults.law, Law::Collocated);
    assert!(defaults.fuzzy);
    assert_eq!(defaults.trajectory, TrajectoryKind::Bump);
    assert_eq!(
        (defaults.lambda, defaults.k, defaults.k_b, defaults.phi_b),
        (10.0, 10.0, 3.0, 1e-3)
    );
    assert_eq!(
        (defaults.eps_e, defaults.eps_s, defaults.tau_p),
        (1e-4, 1e-3, 0.02)
    );
    assert_eq!(
        (defaults.e1, defaults.e2, defaults.rho_xi),
        (0.01, 1e-4, 25963.0)
    );
    let ends = ControllerParameters {
        p_fixed: 1.0,
        r_fixed: 1.0,
        k_b: 0.0,
        rho_xi: 0.0,
        nominal: ArmParameters {
            n_modes: 4,
            ..ArmParameters::default()
        },
        ..defaults
    };
    assert!(ends.validate().is_ok());
}

fn at_rest(theta: f64, w_tip: f64) -> Measurement {
    Measurement {
        theta,
        w_tip,
        ..Measurement::default()
    }
}

#[test]
fn p_filter_is_advanced_exactly_with_the_held_schedule() {
    let params = ControllerParameters::default();
    let mut c = Controller::new(params).expect("valid");
    let none = ExternalReference::default();
    // At t = 0 the bump is 0: e = 0, w_tip = 0 -> p_fuzzy = 0.75.
    let out = c.initialize(0.0, &at_rest(0.0, 0.0), &none);
    assert!((out.p - 0.75).abs() < 1e-15 && out.p_rate == 0.0);
    // e = 0.005 rad -> x1 = 0.5 -> p_fuzzy = 0.875, r = 0.75 (docs/model.md, section
    // 'Reference values').
    let h = 1e-3;
    let out = c.step(0.0, h, &at_rest(0.005, 0.0), &none);
    assert!(
        (out.p - 0.75).abs() < 1e-15,
        "held 0.75 over the first step"
    );
    assert!((out.p_scheduled - 0.875).abs() < 1e-14);
    assert!((out.r - 0.75).abs() < 1e-14);
    assert!((out.p_rate - 0.125 / 0.02).abs() < 1e-10);
    let out = c.step(h, h, &at_rest(0.005, 0.0), &none);
    let expected = 0.875 - 0.125 * (-h / 0.02f64).exp();
    assert!((out.p - expected).abs() < 1e-15, "{} vs {expected}", out.p);
    // Exactness: two steps of h equal one step of 2h with the same hold.
    let mut one = c.clone();
    let mut two = c.clone();
    let a = one.step(2.0 * h, 2.0 * h, &at_rest(0.005, 0.0), &none);
    two.step(2.0 * h, h, &at_rest(0.005, 0.0), &none);
    let b = two.step(3.0 * h, h, &at_rest(0.005, 0.0), &none);
    assert!((a.p - b.p).abs() < 1e-15);
    assert!((a.time - 4.0 * h).abs() < 1e-18 && (b.time - 4.0 * h).abs() < 1e-18);
}

#[test]
fn the_filter_decay_of_each_step_is_that_of_its_own_step_size() {
    // The decay exp(-h / tau_p) is kept from the previous step while h repeats; a changed h
    // (and back) must use its own decay, to the bit.
    let params = ControllerParameters::default();
    let mut c = Controller::new(params).expect("valid");
    let none = ExternalReference::default();
    c.initialize(0.0, &at_rest(0.0, 0.0), &none);
    let mut t = 0.0;
    for (k, h) in [1e-4, 1e-4, 3e-3, 3e-3, 1e-4, 0.0, 1e-4, 2.5e-4]
        .into_iter()
        .enumerate()
    {
        let before = *c.outputs();
        let theta = 0.004 * (k as f64 + 1.0).sin();
        let out = c.step(t, h, &at_rest(theta, 1e-5 * k as f64), &none);
        let held = before.p_scheduled;
        let expected = held + (before.p - held) * (-h / params.tau_p).exp();
        assert_eq!(out.p.to_bits(), expected.to_bits(), "step {k}, h = {h}");
        assert_ne!(out.p_scheduled, held, "step {k}: the schedule moves");
        t += h;
    }
}

#[test]
fn collocated_u_follows_section_3() {
    let params = ControllerParameters::default();
    let nominal = ArmModel::new(&params.nominal).expect("nominal");
    let mut c = Controller::new(params).expect("valid");
    let none = ExternalReference::default();
    c.initialize(0.0, &at_rest(0.0, 0.0), &none);
    let m = Measurement {
        theta: 0.002,
        theta_dot: -0.03,
        q: [2e-5, 0.0, 0.0, 0.0],
        q_dot: [-4e-3, 0.0, 0.0, 0.0],
        w_tip: 2e-5,
    };
    let t = 2.0;
    let out = c.step(t - 1e-4, 1e-4, &m, &none);
    let reference = params.bump.sample(t);
    let (e, e_dot) = (
        m.theta - reference.theta_d,
        m.theta_dot - reference.theta_d_dot,
    );
    let sp = signed_power_with_derivatives(e, out.p, params.eps_e);
    let s = e_dot + params.lambda * sp.value;
    let p_rate = (out.p_scheduled - out.p) / params.tau_p;
    assert!(p_rate != 0.0);
    let a_r =
        reference.theta_d_ddot - params.lambda * sp.d_dx * e_dot - params.lambda * sp.d_da * p_rate;
    let reduced = nominal.reduced(&m.q, m.theta_dot, &m.q_dot);
    let u = reduced.h
        + reduced.m_eff
            * (a_r
                - params.k * signed_power(s, out.r, params.eps_s)
                - params.k_b * sat(s / params.phi_b));
    assert!((out.s - s).abs() < 1e-15, "{} vs {s}", out.s);
    assert!(
        (out.u - u).abs() < 1e-15 * u.abs().max(1e-3),
        "{} vs {u}",
        out.u
    );
    assert!((out.v - 0.5 * s * s).abs() < 1e-18);
    assert_eq!(out.m_hat, reduced.m_eff);
    assert!((out.n - 0.5 * (1.0 + out.r)).abs() < 1e-16);
    assert!((out.alpha - out.n.exp2() * 10.0).abs() < 1e-14);
    assert_eq!((out.s2, out.tau2_unapplied), (0.0, 0.0));
}

#[test]
fn fixed_exponents_and_external_reference() {
    let params = ControllerParameters {
        fuzzy: false,
        trajectory: TrajectoryKind::External,
        ..ControllerParameters::default()
    };
    let mut c = Controller::new(params).expect("valid");
    let external = ExternalReference {
        theta_d: 0.02,
        theta_d_dot: 0.1,
        theta_d_ddot: -0.5,
    };
    let out = c.initialize(3.0, &at_rest(0.015, 5e-5), &external);
    assert_eq!((out.p, out.r, out.p_rate), (0.75, 0.5, 0.0));
    assert_eq!(
        (out.theta_d, out.theta_d_dot, out.theta_d_ddot),
        (0.02, 0.1, -0.5)
    );
    assert!((out.e + 0.005).abs() < 1e-17 && (out.e_dot + 0.1).abs() < 1e-17);
    assert!((out.alpha - 2f64.powf(0.75) * 10.0).abs() < 1e-14);
}

#[test]
fn step_before_initialize_initialises_at_the_end_of_the_step() {
    let mut c = Controller::new(ControllerParameters::default()).expect("valid");
    assert!(!c.is_initialized());
    let out = c.step(
        0.5,
        0.25,
        &at_rest(0.004, 0.0),
        &ExternalReference::default(),
    );
    assert!(c.is_initialized());
    assert_eq!(out.time, 0.75);
    assert_eq!(out.p, out.p_scheduled);
    assert_eq!(out.p_rate, 0.0);
}

#[test]
fn paper_law_reports_the_second_channel() {
    let params = ControllerParameters {
        law: Law::Paper,
        ..ControllerParameters::default()
    };
    let mut c = Controller::new(params).expect("valid");
    let m = Measurement {
        theta: 0.01,
        theta_dot: 0.02,
        q: [3e-5, 0.0, 0.0, 0.0],
        q_dot: [1e-3, 0.0, 0.0, 0.0],
        w_tip: 3e-5,
    };
    let out = c.initialize(0.0, &m, &ExternalReference::default());
    let s2 = 1e-3 + 10.0 * signed_power(3e-5, out.p, params.eps_e);
    assert!((out.s2 - s2).abs() < 1e-15, "{} vs {s2}", out.s2);
    assert!(out.tau2_unapplied != 0.0 && out.tau2_unapplied.is_finite());
    assert!(out.v > 0.0 && out.u.is_finite());
}

#[test]
fn state_words_restore_the_exact_trajectory() {
    let mut c = Controller::new(ControllerParameters::default()).expect("valid");
    let none = ExternalReference::default();
    let measurement = |k: usize| Measurement {
        theta: 0.01 * (-(k as f64) * 0.01).exp(),
        theta_dot: -1e-3 * k as f64,
        q: [1e-5 * (k as f64).sin(), 0.0, 0.0, 0.0],
        q_dot: [1e-3 * (k as f64).cos(), 0.0, 0.0, 0.0],
        w_tip: 1e-5 * (k as f64).sin(),
    };
    c.initialize(0.0, &measurement(0), &none);
    let h = 1e-3;
    for k in 1..20 {
        c.step((k - 1) as f64 * h, h, &measurement(k), &none);
    }
    let words = c.to_words();
    assert_eq!(words.len(), STATE_WORDS);
    let snapshot = c.clone();
    let forward: Vec<_> = (20..40)
        .map(|k| c.step((k - 1) as f64 * h, h, &measurement(k), &none))
        .collect();
    let mut restored = Controller::new(ControllerParameters::default()).expect("valid");
    restored.set_from_words(&words).expect("own words");
    assert_eq!(restored.outputs(), snapshot.outputs());
    let mut cloned = snapshot;
    for (i, k) in (20..40).enumerate() {
        let a = restored.step((k - 1) as f64 * h, h, &measurement(k), &none);
        let b = cloned.step((k - 1) as f64 * h, h, &measurement(k), &none);
        assert_eq!(a, forward[i]);
        assert_eq!(b, forward[i]);
    }
    let mut bad = words.clone();
    bad[0] = 1.0;
    assert!(matches!(
        restored.set_from_words(&bad),
        Err(ControllerError::InvalidState { .. })
    ));
    assert!(restored.set_from_words(&words[1..]).is_err());
    let mut bad = words;
    bad[1] = 0.5;
    assert!(restored.set_from_words(&bad).is_err());
}
