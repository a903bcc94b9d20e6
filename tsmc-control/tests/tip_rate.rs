//! The tip-rate law (law 2) and its model-error bound (docs/model.md, sections 'Tip-rate law',
//! 'Tip-rate robustness' and 'Tip-rate sampling').

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

use flexlink_model::{ArmModel, ArmParameters};
use tsmc_control::law::{tip_rate, CollocatedGains, CollocatedInputs, TipRateGains, TipRateInputs};
use tsmc_control::robust::{tip_coupling, ModelErrorBound, UncertaintyBox};
use tsmc_control::{
    Controller, ControllerError, ControllerParameters, ExternalReference, Law, Measurement,
};

fn gains() -> TipRateGains {
    TipRateGains {
        collocated: CollocatedGains::new(10.0, 10.0, 3.0, 1e-3, 1e-4, 1e-3),
        gamma: 2.0,
        reaching_fraction: 0.5,
    }
}

fn inputs(e_dot: f64, step: f64) -> TipRateInputs {
    TipRateInputs {
        collocated: CollocatedInputs {
            e: 1e-3,
            e_dot,
            theta_d_ddot: 0.0,
            p: 0.75,
            p_rate: 0.0,
            r: 0.5,
            m_hat: 8.2e-4,
            h_hat: 0.0,
        },
        tip_rate: 1e-4,
        tip_coupling: 0.25,
        free_tip_acceleration: -0.02,
        step,
    }
}

#[test]
fn an_empty_box_leaves_only_the_disturbance_bound() {
    let nominal = ArmModel::new(&ArmParameters::default()).unwrap();
    let none = UncertaintyBox {
        length: 0.0,
        payload: 0.0,
        stiffness: 0.0,
        damping: 0.0,
    };
    let bound = ModelErrorBound::new(&nominal, 2.0, &none).unwrap();
    assert_eq!(bound.on_q, [0.0; 4]);
    assert_eq!(bound.on_q_dot, [0.0; 4]);
    assert_eq!(bound.on_acceleration, 0.0);
    assert_eq!((bound.c_min, bound.c_max), (1.0, 1.0));
    let q = [1e-4, 0.0, 0.0, 0.0];
    let k = bound.robust_gain(3.0, 0.0, &q, &[0.0; 4], 5.0);
    assert_eq!(k, 3.0);
}

#[test]
fn the_bound_covers_the_table_2_plant_and_grows_with_the_box() {
    let nominal = ArmModel::new(&ArmParameters::default()).unwrap();
    let small = UncertaintyBox {
        length: 0.05,
        payload: 0.05,
        stiffness: 0.1,
        damping: 5e-4,
    };
    let default = ModelErrorBound::new(&nominal, 2.0, &UncertaintyBox::default()).unwrap();
    let inner = ModelErrorBound::new(&nominal, 2.0, &small).unwrap();
    assert!(default.on_q[0] > inner.on_q[0] && inner.on_q[0] > 0.0);
    assert!(default.c_min < inner.c_min && inner.c_min < 1.0);
    // The paper's Table 2 arm: its reflected-stiffness error per metre of q.
    let loaded = ArmModel::new(&ArmParameters {
        length: 0.242,
        m_p: 0.1 * 0.7597 * 0.22,
        ..ArmParameters::default()
    })
    .unwrap();
    let b = |m: &ArmModel| (1.0 - 2.0 * tip_coupling(m, 1)) / m.m_eff(&[0.0; 4]);
    let kappa_h = |m: &ArmModel| m.mee_inv_bv()[0] * m.stiffness()[0][0];
    let kappa_y = |m: &ArmModel| m.mee_inv_k()[0][0];
    let error = b(&loaded) * (kappa_h(&loaded) - kappa_h(&nominal))
        - 2.0 * (kappa_y(&loaded) - kappa_y(&nominal));
    assert!(
        error.abs() <= default.on_q[0],
        "{error} > {}",
        default.on_q[0]
    );
}

#[test]
fn a_gamma_that_reverses_the_input_gain_is_refused_naming_gamma() {
    let params = ControllerParameters {
        law: Law::TipRate,
        gamma: 4.5,
        ..ControllerParameters::default()
    };
    let error = Controller::new(params).unwrap_err();
    assert!(
        matches!(error, ControllerError::TipRateSign { .. }),
        "{error}"
    );
    assert_eq!(error.parameter().as_deref(), Some("gamma"));
    assert!(error.to_string().contains("gamma = 4.5"), "{error}");
    // The same gamma is no error for the other laws, which do not use it.
    assert!(Controller::new(ControllerParameters {
        gamma: 4.5,
        ..ControllerParameters::default()
    })
    .is_ok());
}

#[test]
fn the_tip_rate_design_check_refuses_more_than_one_modelled_mode_naming_it() {
    // The reason (docs/model.md, section 'Tip-rate sliding variable'): with tip-normalised modes
    // the hub coupling of the second mode has the opposite sign of the first's, so the
    // tip-rate term gamma qd_2 of s anti-damps it on the sliding surface.
    let nominal = ArmModel::new(&ArmParameters {
        n_modes: 2,
        ..ArmParameters::default()
    })
    .unwrap();
    assert!(
        nominal.bv()[0] > 0.0 && nominal.bv()[1] < 0.0,
        "{:?}",
        nominal.bv()
    );
    for n_modes in 1..=4 {
        for law in [Law::Collocated, Law::Paper, Law::TipRate] {
            let mut params = ControllerParameters {
                law,
                ..ControllerParameters::default()
            };
            params.nominal.n_modes = n_modes;
            let checked = params.check_tip_rate_design();
            if law == Law::TipRate && n_modes > 1 {
                let error = checked.unwrap_err();
                assert_eq!(error, ControllerError::TipRateModes { n_modes });
                assert_eq!(error.parameter().as_deref(), Some("nominal.n_modes"));
                let line = error.to_string();
                assert!(
                    line.contains(&format!("nominal.n_modes = {n_modes}")),
                    "{line}"
                );
                assert!(!line.contains('\n'), "one line: {line}");
            } else {
                assert_eq!(checked, Ok(()), "{law:?} with {n_modes} modes");
            }
            // The library itself still builds the loop: the stability analysis linearises it.
            assert!(
                Controller::new(params).is_ok(),
                "{law:?} with {n_modes} modes"
            );
        }
    }
}

#[test]
fn the_reaching_term_never_removes_more_than_beta_of_s_in_one_step() {
    let g = gains();
    for e_dot in [-1.0, -1e-2, -1e-3, 1e-4, 1e-2, 0.3] {
        for step in [1e-4, 1e-3, 1e-2] {
            let law = tip_rate(&g, &inputs(e_dot, step), |_| 3.0);
            let s = law.sliding_variable;
            assert!(law.reaching.abs() <= 0.5 * s.abs() / step * (1.0 + 1e-15));
            assert_eq!(law.reaching.signum(), s.signum());
            assert!(law.band >= 1e-3);
            // Outside the band the continuous law acts unlimited.
            if s.abs() > law.band {
                let unlimited = tip_rate(&g, &inputs(e_dot, 0.0), |_| 3.0);
                assert_eq!(law.reaching, unlimited.reaching, "e_dot {e_dot}, h {step}");
            }
        }
    }
}

#[test]
fn the_band_grows_with_the_step_and_the_robust_gain() {
    let g = gains();
    let band = |step: f64, k: f64| tip_rate(&g, &inputs(0.0, step), |_| k).band;
    // max(eps_s, phi_b, 2 h k_robust / beta, (2 h k / beta)^(1/(1-r))) with the third largest.
    assert_eq!(band(1e-4, 3.0), 2.0 * 1e-4 * 3.0 / 0.5);
    assert!(band(1e-3, 3.0) > band(1e-4, 3.0));
    assert!(band(1e-4, 30.0) > band(1e-4, 3.0));
    assert_eq!(band(0.0, 3.0), 1e-3);
}

#[test]
fn more_s_means_less_torque() {
    let g = gains();
    let u = |e_dot: f64| tip_rate(&g, &inputs(e_dot, 1e-4), |_| 3.0).u;
    assert!(u(0.01) < u(0.0) && u(0.0) < u(-0.01));
}

#[test]
fn the_controller_reports_band_robust_gain_and_the_sliding_inertia() {
    let mut controller = Controller::new(ControllerParameters {
        law: Law::TipRate,
        ..ControllerParameters::default()
    })
    .unwrap();
    let m = Measurement {
        theta: 0.01,
        q: [1e-5, 0.0, 0.0, 0.0],
        q_dot: [1e-3, 0.0, 0.0, 0.0],
        ..Measurement::default()
    };
    let first = controller.initialize(0.0, &m, &ExternalReference::default());
    assert_eq!(first.band, 1e-3);
    let out = controller.step(0.0, 1e-3, &m, &ExternalReference::default());
    assert!(
        out.k_robust > 3.0,
        "the elastic state adds to k_b: {}",
        out.k_robust
    );
    assert!(out.band >= 2.0 * 1e-3 * out.k_robust / 0.5);
    let nominal = ArmModel::new(&ArmParameters::default()).unwrap();
    let m_eff = nominal.m_eff(&m.q);
    let expected = m_eff / (1.0 - 2.0 * tip_coupling(&nominal, 1));
    assert!((out.m_hat - expected).abs() <= 1e-15 * expected);
    assert!((out.s - (out.e_dot + 10.0 * 0.01_f64.powf(out.p) + 2.0 * 1e-3)).abs() < 1e-12);
    // The state round-trips with the new outputs.
    let words = controller.to_words();
    let mut restored = Controller::new(*controller.parameters()).unwrap();
    restored.set_from_words(&words).unwrap();
    assert_eq!(restored.outputs(), controller.outputs());
}
