//! What the verifier is told: the law, the gains it recomputes `s` with, the
//! bands and the tolerances (docs/verification.md).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// Which law's sliding variable and Lyapunov function the verifier recomputes: the
/// controller's [`Law`]. Collocated: `s = e_dot + lambda S_p(e)`, `V = s^2/2`. Paper: the
/// two-channel `s = e_dot + Lambda S_p(e)` with `e = [theta - theta_d, q_1]` and
/// `V = 1/2 s^T M s` with the plant's true `(theta, q_1)` block of `M`. Tip-rate:
/// `s = e_dot + lambda S_p(e) + gamma sum_i qd_i` (the tip rate of the controller's
/// `nominal_modes` modes), `V = s^2/2`, the decrease claimed outside the controller's reported
/// quasi-sliding band (docs/model.md, section 'Tip-rate law').
pub use tsmc_control::Law;

/// Settings of a [`crate::verify::Verifier`]; `Default` is the gains of
/// docs/model.md, section 'Default gains', the collocated law and `h = 1e-4 s`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VerifierSettings {
    /// The law whose `s` and `V` are recomputed.
    pub law: Law,
    /// `lambda` (paper law: `Lambda_11`) \[1/s\].
    pub lambda: f64,
    /// Paper law: `Lambda_22` \[1/s\].
    pub lambda2: f64,
    /// Reaching gain `k` (paper law: `K_gain_11`).
    pub k: f64,
    /// Paper law: `K_gain_22`.
    pub k2: f64,
    /// Tip-rate law: `gamma` of the tip-rate term \[rad/m\] (0 for the other laws).
    #[serde(default)]
    pub gamma: f64,
    /// Tip-rate law: how many modes the controller's tip rate sums (its nominal `n_modes`).
    #[serde(default = "default_nominal_modes")]
    pub nominal_modes: usize,
    /// Regularisation half-width of `S_p(e)` \[rad\].
    pub eps_e: f64,
    /// Reaching band: "reached" means `|s| <= eps_s` \[rad/s\].
    pub eps_s: f64,
    /// Boundary-layer width `phi_b` \[rad/s\]: the finite-time rate is only
    /// claimed for `|s| >= max(eps_s, phi_b)` (docs/model.md, section
    /// 'Finite-time bounds').
    pub phi_b: f64,
    /// Nominal communication step `h` \[s\] (the checks use the observed
    /// interval between consecutive observations).
    pub step: f64,
    /// Relative tolerance `tol` of the decrease check:
    /// `V(t_k+1) <= V(t_k) (1 + tol) + tol eps_s^2 / 2`.
    pub decrease_tolerance: f64,
    /// Relative tolerance `tol` of the integrated finite-time inequality, as a
    /// fraction of the required decrement `alpha (1 - n) h` (see
    /// [`crate::verify::finite_time_rate`]).
    pub rate_tolerance: f64,
    /// The tracking-error figures are taken over `t >= settle_time` \[s\].
    pub settle_time: f64,
    /// `tracking_bounded` holds when `max |e|` over `t >= settle_time` is at most this \[rad\].
    #[serde(default = "default_tracking_tolerance")]
    pub tracking_tolerance: f64,
    /// Length of the windows of `vibration_decay` \[s\]: [`VIBRATION_PERIODS`] periods of the
    /// plant's lowest natural frequency.
    #[serde(default = "default_vibration_window")]
    pub vibration_window: f64,
    /// Check name -> whether it is expected to hold; a missing name means `true`.
    pub expectations: BTreeMap<String, bool>,
}

/// How many periods of the lowest mode one window of `vibration_decay` spans.
pub const VIBRATION_PERIODS: f64 = 8.0;

/// The window for a lowest natural frequency `omega_1` \[rad/s\]:
/// `VIBRATION_PERIODS 2 pi / omega_1`.
pub fn vibration_window(omega_1: f64) -> f64 {
    VIBRATION_PERIODS * std::f64::consts::TAU / omega_1
}

/// The window of the default plant (`omega_1 = 279.691 rad/s`, N = 1).
fn default_vibration_window() -> f64 {
    vibration_window(279.691_029_6)
}

fn default_nominal_modes() -> usize {
    1
}

/// 1 mrad: two orders of magnitude above what every collocated scenario here reaches with the
/// disturbance (about 5e-6 rad), far below losing the arm.
fn default_tracking_tolerance() -> f64 {
    1e-3
}

impl Default for VerifierSettings {
    fn default() -> Self {
        Self {
            law: Law::Collocated,
            lambda: 10.0,
            lambda2: 10.0,
            k: 10.0,
            k2: 10.0,
            gamma: 0.0,
            nominal_modes: 1,
            eps_e: 1e-4,
            eps_s: 1e-3,
            phi_b: 1e-3,
            step: 1e-4,
            decrease_tolerance: 1e-12,
            rate_tolerance: 1e-6,
            settle_time: 1.0,
            tracking_tolerance: default_tracking_tolerance(),
            vibration_window: default_vibration_window(),
            expectations: BTreeMap::new(),
        }
    }
}

impl VerifierSettings {
    /// Whether check `name` is expected to hold (missing = `true`).
    pub fn expected_to_hold(&self, name: &str) -> bool {
        self.expectations.get(name).copied().unwrap_or(true)
    }
}
