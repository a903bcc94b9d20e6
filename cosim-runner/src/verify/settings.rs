//! What the verifier is told: the law, the gains it recomputes `s` with, the
//! bands and the tolerances (docs/verification.md).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// Which sliding variable and Lyapunov function the verifier recomputes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum LawKind {
    /// Scalar `s = e_dot + lambda S_p(e)`, `V = s^2/2` (docs/model.md, section 'Collocated law').
    Collocated,
    /// Two-channel `s = e_dot + Lambda S_p(e)` with `e = [theta - theta_d, q_1]`,
    /// `V = 1/2 s^T M s` with the plant's true `(theta, q_1)` block of `M`
    /// (docs/model.md, section 'Paper law').
    Paper,
}

/// Settings of a [`crate::verify::Verifier`]; `Default` is the gains of
/// docs/model.md, section 'Default gains', the collocated law and `h = 1e-4 s`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VerifierSettings {
    /// The law whose `s` and `V` are recomputed.
    pub law: LawKind,
    /// `lambda` (paper law: `Lambda_11`) \[1/s\].
    pub lambda: f64,
    /// Paper law: `Lambda_22` \[1/s\].
    pub lambda2: f64,
    /// Reaching gain `k` (paper law: `K_gain_11`).
    pub k: f64,
    /// Paper law: `K_gain_22`.
    pub k2: f64,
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
    /// Check name -> whether it is expected to hold; a missing name means `true`.
    pub expectations: BTreeMap<String, bool>,
}

/// 1 mrad: two orders of magnitude above what every collocated scenario here reaches with the
/// disturbance (about 5e-6 rad), far below losing the arm.
fn default_tracking_tolerance() -> f64 {
    1e-3
}

impl Default for VerifierSettings {
    fn default() -> Self {
        Self {
            law: LawKind::Collocated,
            lambda: 10.0,
            lambda2: 10.0,
            k: 10.0,
            k2: 10.0,
            eps_e: 1e-4,
            eps_s: 1e-3,
            phi_b: 1e-3,
            step: 1e-4,
            decrease_tolerance: 1e-12,
            rate_tolerance: 1e-6,
            settle_time: 1.0,
            tracking_tolerance: default_tracking_tolerance(),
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
