//! The variables each check reads, by FMU role (`plant.NAME`, `controller.NAME`), so that a run
//! of any controller against `FlexibleLink` reports a check whose variables are absent as not
//! applicable instead of refusing the run (docs/verification.md, section 'Checks by need').
//!
//! `controller.theta_d` and `controller.theta_d_dot` may also come from a reference trajectory
//! that the system declares (the master then supplies them).

use super::bounds::{DEFLECTION_BOUNDED, TORQUE_BOUNDED};
use super::reaching::{REACHING, SLIDING};
use super::tracking::TRACKING_BOUNDED;
use super::{finite_time_rate, lyapunov_decrease, s_consistency, vibration};

/// The plant's true state the recomputed `s` and `V` use.
const PLANT_STATE: [&str; 14] = [
    "plant.theta",
    "plant.theta_dot",
    "plant.q[1]",
    "plant.q[2]",
    "plant.q[3]",
    "plant.q[4]",
    "plant.q_dot[1]",
    "plant.q_dot[2]",
    "plant.q_dot[3]",
    "plant.q_dot[4]",
    "plant.m_eff",
    "plant.M_theta_theta",
    "plant.M_theta_q1",
    "plant.M_q1q1",
];

/// What the controller must expose for the recomputed `s`, `V` and their bounds: its reference,
/// the exponents and the nominal inertia in use, its band, and the law and gains.
const CONTROLLER_CLAIMS: [&str; 16] = [
    "controller.theta_d",
    "controller.theta_d_dot",
    "controller.p",
    "controller.r",
    "controller.m_hat",
    "controller.band",
    "controller.law",
    "controller.nominal.n_modes",
    "controller.lambda",
    "controller.k",
    "controller.eps_e",
    "controller.eps_s",
    "controller.lambda2",
    "controller.k2",
    "controller.phi_b",
    "controller.gamma",
];

/// The variables `check` reads (empty for a name no check has).
pub fn needs(check: &str) -> Vec<&'static str> {
    let lyapunov = || PLANT_STATE.iter().chain(&CONTROLLER_CLAIMS).copied();
    match check {
        lyapunov_decrease::NAME | finite_time_rate::NAME | REACHING | SLIDING => {
            lyapunov().collect()
        }
        s_consistency::NAME => lyapunov()
            .chain(["controller.s", "controller.s2"])
            .collect(),
        TRACKING_BOUNDED => vec!["plant.theta", "controller.theta_d"],
        vibration::NAME => vec!["plant.elastic_energy", "plant.omega_1"],
        TORQUE_BOUNDED => vec!["plant.u"],
        DEFLECTION_BOUNDED => vec!["plant.w_tip"],
        _ => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_check_declares_what_it_reads() {
        for name in [
            lyapunov_decrease::NAME,
            finite_time_rate::NAME,
            REACHING,
            SLIDING,
            s_consistency::NAME,
            TRACKING_BOUNDED,
            vibration::NAME,
            TORQUE_BOUNDED,
            DEFLECTION_BOUNDED,
        ] {
            assert!(!needs(name).is_empty(), "{name}");
        }
        assert!(needs("no_such_check").is_empty());
        assert!(needs(lyapunov_decrease::NAME).contains(&"controller.m_hat"));
        assert!(!needs(TRACKING_BOUNDED).contains(&"controller.m_hat"));
    }
}
