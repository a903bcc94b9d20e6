//! The verifier on synthetic observations whose `s` follows a known law
//! (docs/verification.md): every check must be able to fail.

use approx::assert_relative_eq;
use cosim_runner::verify::sliding_variable::sliding_state;
use cosim_runner::verify::{Law, Observation, Verification, Verifier, VerifierSettings};

const H: f64 = 1e-4;
const R: f64 = 0.5;

/// `s(t)` of `s_dot = -g sig(s)^r` from `s0` (closed form, 0 after reaching).
fn reaching_law(s0: f64, g: f64, t: f64) -> f64 {
    let base = s0.powf(1.0 - R) - g * (1.0 - R) * t;
    if base > 0.0 {
        base.powf(1.0 / (1.0 - R))
    } else {
        0.0
    }
}

/// An observation with `e = 0` (so `s = theta_dot`), `m_hat = m_eff = 1`.
fn observation(t: f64, s: f64) -> Observation {
    Observation {
        t,
        theta_dot: s,
        m_eff: 1.0,
        m_hat: 1.0,
        p: 0.75,
        r: R,
        s_reported: s,
        v_reported: 0.5 * s * s,
        ..Observation::default()
    }
}

/// Runs `steps` observations of `s(t) = reaching_law(0.1, gain * k, t)`,
/// letting `edit` change observation `i`.
fn run(gain: f64, steps: usize, edit: impl Fn(usize, &mut Observation)) -> Verification {
    // The series lasts 0.2 s: tracking is judged after 0.1 s.
    let settings = VerifierSettings {
        settle_time: 0.1,
        ..VerifierSettings::default()
    };
    let g = gain * settings.k;
    let mut verifier = Verifier::new(settings);
    for i in 0..=steps {
        let t = i as f64 * H;
        let mut o = observation(t, reaching_law(0.1, g, t));
        edit(i, &mut o);
        verifier.observe(&o);
    }
    verifier.finish()
}

fn held(v: &Verification, name: &str) -> bool {
    v.check(name).expect("check exists").held
}

#[test]
fn exact_finite_time_law_passes_every_check() {
    let v = run(1.01, 2000, |_, _| {});
    assert!(v.unexpected_failures().is_empty(), "{:#?}", v.checks);
    let reaching = v.check("reaching_time").expect("reaching");
    // t_r = |s0|^(1-r) / (c k (1-r)) = 0.1^0.5 / 5.
    assert_relative_eq!(
        reaching.figures["bound"],
        0.1f64.sqrt() / 5.0,
        max_relative = 1e-12
    );
    assert!(reaching.figures["measured"] <= reaching.figures["bound"]);
    // Reached means |s| <= eps_s = 1e-3: ratio (1 - (1e-3/0.1)^(1-r)) / 1.01.
    assert_relative_eq!(reaching.figures["ratio"], 0.9 / 1.01, max_relative = 1e-3);
    let rate = v.check("finite_time_rate").expect("rate");
    assert!(rate.figures["evaluated_steps"] > 500.0);
    assert!(rate.figures["min_decrement_ratio"] >= 1.0 - 1e-6);
    assert_eq!(v.figures["samples"], 2001.0);
    assert_eq!(v.figures["v_increases"], 0.0);
}

#[test]
fn injected_increase_fails_the_decrease_check_at_its_time_with_its_margin() {
    let g = 1.01 * 10.0;
    let v = run(1.01, 2000, |i, o| {
        if i == 100 {
            let s = 1.001 * reaching_law(0.1, g, 99.0 * H);
            *o = observation(o.t, s);
        }
    });
    let check = v.check("lyapunov_decrease").expect("decrease");
    assert!(!check.held);
    assert_eq!(check.violation_count, 1);
    let violation = &check.violations[0];
    assert_relative_eq!(violation.t, 100.0 * H);
    let v_prev = 0.5 * reaching_law(0.1, g, 99.0 * H).powi(2);
    let v_now = 0.5 * (1.001 * reaching_law(0.1, g, 99.0 * H)).powi(2);
    let tol = VerifierSettings::default().decrease_tolerance;
    let expected = v_now - (v_prev * (1.0 + tol) + tol * 0.5 * 1e-6);
    assert_relative_eq!(violation.margin, expected, max_relative = 1e-9);
    assert_relative_eq!(violation.values["V_prev"], v_prev);
    assert_eq!(v.unexpected_failures().len(), 2); // the rate fails there too
    assert!(!held(&v, "finite_time_rate"));
}

#[test]
fn reaching_later_than_the_bound_fails_reaching_and_rate() {
    let v = run(0.5, 3000, |_, _| {});
    let reaching = v.check("reaching_time").expect("reaching");
    assert!(!reaching.held, "{reaching:#?}");
    assert_relative_eq!(reaching.figures["ratio"], 0.9 / 0.5, max_relative = 1e-3);
    assert_eq!(reaching.violation_count, 1);
    assert!(reaching.violations[0].margin > 0.0);
    assert!(!held(&v, "finite_time_rate"));
    assert!(held(&v, "lyapunov_decrease"));
}

#[test]
fn never_reaching_fails_reaching_and_sliding() {
    let v = run(1.01, 100, |_, _| {});
    assert!(!held(&v, "reaching_time"));
    assert!(!held(&v, "sliding_time"));
    assert!(v.figures["reaching_time"].is_infinite());
}

#[test]
fn a_lying_controller_fails_s_consistency() {
    let v = run(1.01, 2000, |i, o| {
        if i == 700 {
            o.s_reported += 1e-6;
        }
    });
    let check = v.check("s_consistency").expect("consistency");
    assert!(!check.held);
    assert_eq!(check.violation_count, 1);
    assert_relative_eq!(check.violations[0].t, 700.0 * H);
    assert!(held(&v, "lyapunov_decrease"));
}

#[test]
fn expectations_turn_a_failure_into_an_expected_one() {
    let mut settings = VerifierSettings::default();
    settings
        .expectations
        .insert("s_consistency".to_string(), false);
    let mut verifier = Verifier::new(settings);
    verifier.observe(&Observation {
        s_reported: 1.0,
        ..observation(0.0, 0.0)
    });
    let v = verifier.finish();
    assert!(!held(&v, "s_consistency"));
    assert!(v
        .unexpected_failures()
        .iter()
        .all(|c| c.name != "s_consistency"));
}

fn paper_settings() -> VerifierSettings {
    VerifierSettings {
        law: Law::Paper,
        ..VerifierSettings::default()
    }
}

/// `theta = q_1 = 0`, so `s = [theta_dot, q1_dot]`; a given true `M` block.
fn paper_observation(t: f64, s1: f64, s2: f64) -> Observation {
    Observation {
        q_dot: [s2, 0.0, 0.0, 0.0],
        m_theta_theta: 2.0,
        m_theta_q1: 0.5,
        m_q1q1: 1.0,
        s2_reported: s2,
        ..observation(t, s1)
    }
}

#[test]
fn paper_law_v_uses_the_true_mass_block() {
    let o = Observation {
        theta: 0.02,
        q: [1e-3, 0.0, 0.0, 0.0],
        ..paper_observation(0.0, 0.3, -0.2)
    };
    let settings = paper_settings();
    let state = sliding_state(&settings, &o);
    let s1 = 0.3 + 10.0 * 0.02f64.powf(0.75);
    let s2 = -0.2 + 10.0 * 1e-3f64.powf(0.75);
    assert_relative_eq!(state.s1, s1, max_relative = 1e-14);
    assert_relative_eq!(state.s2, s2, max_relative = 1e-14);
    assert_relative_eq!(state.norm, s1.hypot(s2), max_relative = 1e-14);
    let v = 0.5 * (2.0 * s1 * s1 + 2.0 * 0.5 * s1 * s2 + s2 * s2);
    assert_relative_eq!(state.v, v, max_relative = 1e-14);
}

#[test]
fn paper_law_growing_s2_fails_decrease_but_the_collocated_view_holds() {
    let observations: Vec<Observation> = (0..=1000)
        .map(|i| {
            let t = i as f64 * H;
            let s1 = reaching_law(0.1, 10.1, t);
            paper_observation(t, s1, 0.05 * (1.0 + 10.0 * t))
        })
        .collect();
    let verify = |settings: VerifierSettings| {
        let mut verifier = Verifier::new(settings);
        observations.iter().for_each(|o| verifier.observe(o));
        verifier.finish()
    };
    let paper = verify(paper_settings());
    let decrease = paper.check("lyapunov_decrease").expect("decrease");
    assert!(!decrease.held);
    assert!(decrease.violation_count > 100, "{decrease:#?}");
    assert!(decrease.violations.len() == 100);
    assert!(paper.figures["max_abs_s2"] > 0.05);
    let collocated = verify(VerifierSettings::default());
    assert!(held(&collocated, "lyapunov_decrease"));
}

#[test]
fn tracking_bounded_fails_on_a_lost_arm_and_on_a_run_shorter_than_the_settle_time() {
    let settings = VerifierSettings {
        settle_time: 0.1,
        ..VerifierSettings::default()
    };
    let run_with_error = |steps: usize, e: f64| {
        let mut verifier = Verifier::new(settings.clone());
        for i in 0..=steps {
            let t = i as f64 * H;
            let mut o = observation(t, 0.0);
            o.theta = e;
            o.s_reported = 10.0 * tsmc_control::power::signed_power(e, 0.75, 1e-4);
            verifier.observe(&o);
        }
        verifier.finish()
    };
    assert!(held(&run_with_error(2000, 1e-6), "tracking_bounded"));
    let lost = run_with_error(2000, 0.5);
    let check = lost.check("tracking_bounded").expect("tracking");
    assert!(!check.held);
    assert_relative_eq!(check.figures["max_abs_e_after_settle"], 0.5);
    let short = run_with_error(500, 1e-6);
    assert!(
        !held(&short, "tracking_bounded"),
        "0.05 s never reaches the settle time"
    );
}
