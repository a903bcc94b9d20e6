//! Native closed loop (this crate + flexlink-model, no FMI), Gauss-Seidel
//! order: the plant is advanced over `[tc, tc + h]` with `u` held (plus the
//! disturbance if enabled), then the controller steps with the plant's
//! measurement at `tc + h` (docs/model.md, sections 'Collocated law' and 'Paper law';
//! docs/verification.md).

use flexlink_model::disturbance::tau_d;
use flexlink_model::integrator::{advance, IntegratorSettings, Method};
use flexlink_model::{ArmModel, ArmParameters, ArmState};
use tsmc_control::power::{sat, signed_power, signed_power_with_derivatives};
use tsmc_control::{Controller, ControllerParameters, ExternalReference, Law, Measurement};

/// Figures of one run, collected online (no per-sample storage).
#[derive(Debug, Default)]
struct Figures {
    /// max |e| over t >= 1 s.
    max_e_after_1s: f64,
    /// First time |s| <= eps_s.
    reach_time: Option<f64>,
    /// Samples with |s(t_k)| > eps_s and V(t_k+1) > V(t_k) (collocated V = s^2/2).
    v_increases_outside_band: usize,
    /// Largest relative increase among those.
    worst_relative_increase: f64,
    /// max |s| after the first reaching.
    max_s_after_reach: f64,
    /// Paper law: V = 1/2 s^T M s with the plant's true M, increases at
    /// samples with |s| > eps_s (either channel).
    paper_v_increases: usize,
    /// Paper law: min and max |s2| over t >= 1 s, max |tau2|.
    min_s2_after_1s: f64,
    max_s2_after_1s: f64,
    max_tau2: f64,
    /// Paper law: sign changes of s2 between consecutive samples after 1 s.
    s2_sign_changes_after_1s: usize,
    max_abs_u: f64,
    /// Index of the first step with |u| > 1e6 N m or a non-finite value.
    first_divergent_step: Option<usize>,
    all_finite: bool,
}

fn measure(plant: &ArmModel, x: &ArmState) -> Measurement {
    Measurement {
        theta: x.theta,
        theta_dot: x.theta_dot,
        q: x.q,
        q_dot: x.q_dot,
        w_tip: plant.tip_deflection(&x.q),
    }
}

/// Runs `t_end` seconds from `theta(0) = 0.01 rad` (docs/model.md, section 'Initial state') with
/// the default plant (N = 1, = the nominal model) and flexlink-model's default
/// integrator (RK6, substeps of 1e-4/3 s, energy drift < 1e-9).
fn run(params: ControllerParameters, h: f64, t_end: f64, disturbance: bool) -> Figures {
    let plant = ArmModel::new(&ArmParameters::default()).expect("default plant");
    let settings = IntegratorSettings::default();
    let eps_s = params.eps_s;
    let mut controller = Controller::new(params).expect("valid parameters");
    let mut x = ArmState {
        theta: 0.01,
        ..ArmState::default()
    };
    let external = ExternalReference::default();
    let mut out = controller.initialize(0.0, &measure(&plant, &x), &external);
    let steps = (t_end / h).round() as usize;
    let mut fig = Figures {
        min_s2_after_1s: f64::INFINITY,
        all_finite: true,
        ..Figures::default()
    };
    let true_v = |x: &ArmState, s1: f64, s2: f64| {
        let m = plant.mass_matrix(&x.q);
        0.5 * (m[0][0] * s1 * s1 + 2.0 * m[0][1] * s1 * s2 + m[1][1] * s2 * s2)
    };
    let mut paper_v = true_v(&x, out.s, out.s2);
    for k in 0..steps {
        let tc = k as f64 * h;
        let (u, v_before, s_before, s2_before) = (out.u, out.v, out.s, out.s2);
        let torque = |t: f64| if disturbance { u + tau_d(t) } else { u };
        advance(&plant, &mut x, tc, h, &torque, &settings);
        out = controller.step(tc, h, &measure(&plant, &x), &external);
        let t = tc + h;
        let finite = out.u.is_finite() && x.theta.is_finite() && x.q[0].is_finite();
        fig.all_finite &= finite;
        if fig.first_divergent_step.is_none() && !(finite && out.u.abs() <= 1e6) {
            fig.first_divergent_step = Some(k);
        }
        fig.max_abs_u = fig.max_abs_u.max(out.u.abs());
        if t >= 1.0 {
            fig.max_e_after_1s = fig.max_e_after_1s.max(out.e.abs());
            fig.min_s2_after_1s = fig.min_s2_after_1s.min(out.s2.abs());
            fig.max_s2_after_1s = fig.max_s2_after_1s.max(out.s2.abs());
            if out.s2 * s2_before < 0.0 {
                fig.s2_sign_changes_after_1s += 1;
            }
        }
        fig.max_tau2 = fig.max_tau2.max(out.tau2_unapplied.abs());
        if s_before.abs() > eps_s && out.v > v_before {
            fig.v_increases_outside_band += 1;
            fig.worst_relative_increase = fig
                .worst_relative_increase
                .max((out.v - v_before) / v_before);
        }
        let paper_v_now = true_v(&x, out.s, out.s2);
        if (s_before.abs() > eps_s || s2_before.abs() > eps_s) && paper_v_now > paper_v {
            fig.paper_v_increases += 1;
        }
        paper_v = paper_v_now;
        match fig.reach_time {
            None if out.s.abs() <= eps_s => fig.reach_time = Some(t),
            Some(_) => fig.max_s_after_reach = fig.max_s_after_reach.max(out.s.abs()),
            None => {}
        }
    }
    eprintln!("h = {h:e}, disturbance = {disturbance}: {fig:?}");
    fig
}

#[test]
fn collocated_without_disturbance_tracks_to_1e7_and_v_decreases() {
    let fig = run(ControllerParameters::default(), 1e-4, 10.0, false);
    assert!(fig.all_finite);
    assert!(
        fig.max_e_after_1s < 1e-7,
        "max|e| after 1 s = {:e}",
        fig.max_e_after_1s
    );
    // Strictly: not a single sample with |s| > eps_s where V = s^2/2 grows.
    assert_eq!(fig.v_increases_outside_band, 0, "{fig:?}");
    assert!(fig.reach_time.is_some_and(|t| t < 0.1), "{fig:?}");
    // After reaching, s stays within the boundary layer scale.
    assert!(fig.max_s_after_reach < 1e-3, "{fig:?}");
}

#[test]
fn collocated_with_disturbance_tracks_to_1e5() {
    let fig = run(ControllerParameters::default(), 1e-4, 10.0, true);
    assert!(fig.all_finite);
    assert!(
        fig.max_e_after_1s < 1e-5,
        "max|e| after 1 s = {:e}",
        fig.max_e_after_1s
    );
    assert_eq!(fig.v_increases_outside_band, 0, "{fig:?}");
}

/// At h = 1e-3 s the boundary-layer term has discrete gain
/// `k_b h / phi_b = 3 > 2` (docs/verification.md, section 'Sampling effects')
/// and the scheduler follows the 44 Hz tip vibration: V grows at thousands of samples outside the
/// band and s leaves `|s| <= eps_s` after reaching it.
#[test]
fn collocated_at_1e3_chatters_outside_the_band() {
    let params = ControllerParameters::default();
    assert_eq!(params.k_b * 1e-3 / params.phi_b, 3.0);
    let fig = run(params, 1e-3, 10.0, false);
    assert!(fig.all_finite);
    assert!(fig.v_increases_outside_band > 1000, "{fig:?}");
    assert!(fig.max_s_after_reach > 2.0 * params.eps_s, "{fig:?}");
}

/// Paper law with the paper's robust bound rho_xi = 25963 (eq. 21): the
/// robust term `Y_r xi` scales the hub torque by about
/// `rho_xi |a_r1| ~ rho_xi lambda S_p'(e) |e_dot|`, so one held step
/// multiplies `e_dot` by about `rho_xi lambda S_p'(e) h / m_eff`
/// (~1e6 at h = 1e-4 s): the sampled loop diverges within a few steps.
/// The controller must report it (huge or non-finite u), not panic.
#[test]
fn paper_law_with_paper_robust_bound_diverges_within_steps() {
    let params = ControllerParameters {
        law: Law::Paper,
        ..ControllerParameters::default()
    };
    let fig = run(params, 1e-4, 0.01, false);
    let step = fig.first_divergent_step.expect("the paper law diverges");
    assert!(step < 10, "{fig:?}");
}

/// Paper law without the robust term (rho_xi = 0, docs/model.md, section
/// 'Paper law'): it runs, but tau_2 is needed and cannot be applied, the held -K S_r(s) term has
/// discrete gain k h / m_eff ~ 1.2 and chatters the hub every step, which
/// drives the flexible coordinate through the coupling `bv`: s2 alternates
/// in sign at every sample and never gets near 0, and V = 1/2 s^T M s (true
/// M) grows at about half of the samples.
#[test]
fn paper_law_without_robust_term_runs_but_s2_does_not_converge() {
    let params = ControllerParameters {
        law: Law::Paper,
        rho_xi: 0.0,
        ..ControllerParameters::default()
    };
    let fig = run(params, 1e-4, 10.0, false);
    assert!(fig.all_finite, "{fig:?}");
    assert!(fig.max_tau2 > 1.0, "{fig:?}");
    assert!(fig.min_s2_after_1s > 0.05, "{fig:?}");
    assert!(fig.s2_sign_changes_after_1s > 80_000, "{fig:?}");
    assert!(fig.paper_v_increases > 10_000, "{fig:?}");
}

/// With the nominal model equal to the plant, the law of docs/model.md, section
/// 'Collocated law', makes
/// `s_dot = -(k S_r(s) + k_b sat(s/phi_b))` exactly, also while `p` moves:
/// that needs the `-lambda (dS_p/dp) p_f'` term of `a_r` (erratum E13),
/// which is about 6 rad/s^2 here. A short held step (1e-7 s) measures
/// `s_dot` by differences.
#[test]
fn sliding_dynamics_with_moving_p_follow_the_reaching_law() {
    let params = ControllerParameters::default();
    let plant = ArmModel::new(&params.nominal).expect("plant");
    let settings = IntegratorSettings {
        method: Method::Rk6,
        max_substep: 1e-8,
    };
    let mut controller = Controller::new(params).expect("valid");
    let external = ExternalReference::default();
    let (t0, t1) = (1.5, 1.5001);
    let at_t0 = ArmState {
        theta: params.bump.sample(t0).theta_d,
        ..ArmState::default()
    };
    controller.initialize(t0, &measure(&plant, &at_t0), &external);
    let reference = params.bump.sample(t1);
    let mut x = ArmState {
        theta: reference.theta_d + 0.005,
        theta_dot: reference.theta_d_dot + 0.01,
        q: [1e-5, 0.0, 0.0, 0.0],
        q_dot: [-2e-3, 0.0, 0.0, 0.0],
    };
    let before = controller.step(t0, t1 - t0, &measure(&plant, &x), &external);
    assert!(before.p_rate.abs() > 1.0, "p must move: {before:?}");
    let compensation = params.lambda
        * signed_power_with_derivatives(before.e, before.p, params.eps_e).d_da
        * before.p_rate;
    assert!(compensation.abs() > 1.0, "{compensation}");
    let delta = 1e-7;
    let u = before.u;
    advance(&plant, &mut x, t1, delta, &|_| u, &settings);
    let after = controller.step(t1, delta, &measure(&plant, &x), &external);
    let measured = (after.s - before.s) / delta;
    let s = before.s;
    let predicted =
        -(params.k * signed_power(s, before.r, params.eps_s) + params.k_b * sat(s / params.phi_b));
    assert!(
        (measured - predicted).abs() < 1e-3 * predicted.abs(),
        "s_dot {measured} vs reaching law {predicted} (compensation {compensation})"
    );
}
