//! The verifier on a native closed loop (flexlink-model + tsmc-control, no
//! FMI), Gauss-Seidel: plant advanced over `[tc, tc + h]` with `u` held, then
//! the controller steps on the plant's state at `tc + h` (docs/verification.md).

use cosim_runner::native;
use cosim_runner::verify::{Observation, Verification, Verifier, VerifierSettings};
use flexlink_model::integrator::{advance, IntegratorSettings};
use flexlink_model::{ArmModel, ArmParameters, ArmState};
use tsmc_control::{Controller, ControllerParameters, ExternalReference, Measurement, Outputs};

fn observation(plant: &ArmModel, x: &ArmState, out: &Outputs) -> Observation {
    native::observation(out.time, plant, x, out)
}

/// Default plant and controller (bump, fuzzy), `theta(0) = 0.01 rad`.
fn run(h: f64, t_end: f64) -> Verification {
    let plant = ArmModel::new(&ArmParameters::default()).expect("default plant");
    let integrator = IntegratorSettings::default();
    let mut controller = Controller::new(ControllerParameters::default()).expect("defaults");
    let mut verifier = Verifier::new(VerifierSettings {
        step: h,
        ..VerifierSettings::default()
    });
    let external = ExternalReference::default();
    let mut x = ArmState {
        theta: 0.01,
        ..ArmState::default()
    };
    let measure = |x: &ArmState| Measurement {
        theta: x.theta,
        theta_dot: x.theta_dot,
        q: x.q,
        q_dot: x.q_dot,
        w_tip: plant.tip_deflection(&x.q),
    };
    let mut out = controller.initialize(0.0, &measure(&x), &external);
    verifier.observe(&observation(&plant, &x, &out));
    let steps = (t_end / h).round() as usize;
    for k in 0..steps {
        let tc = k as f64 * h;
        let u = out.u;
        advance(&plant, &mut x, tc, h, &|_| u, &integrator);
        out = controller.step(tc, h, &measure(&x), &external);
        verifier.observe(&observation(&plant, &x, &out));
    }
    verifier.finish()
}

fn check<'a>(v: &'a Verification, name: &str) -> &'a cosim_runner::verify::Check {
    v.check(name).expect("check exists")
}

#[test]
fn at_1e4_v_decreases_and_s_reaches_within_the_bound() {
    let v = run(1e-4, 2.5);
    for name in [
        "lyapunov_decrease",
        "reaching_time",
        "finite_time_rate",
        "s_consistency",
    ] {
        assert!(check(&v, name).held, "{:#?}", check(&v, name));
    }
    assert!(v.figures["reaching_time"] < v.figures["reaching_time_bound"]);
    assert_eq!(v.figures["c_min"], 1.0);
    assert!(
        v.figures["max_abs_e_after_settle"] < 1e-6,
        "{:?}",
        v.figures
    );
}

#[test]
fn at_1e3_v_increases_at_thousands_of_samples() {
    let v = run(1e-3, 10.0);
    let decrease = check(&v, "lyapunov_decrease");
    assert!(!decrease.held);
    assert!(decrease.violation_count > 1000, "{:?}", decrease.figures);
    assert_eq!(decrease.violations.len(), 100);
    assert!(decrease.violations.iter().all(|x| x.margin > 0.0));
    assert!(v.figures["max_v_increase_ratio"] > 1.0);
}
