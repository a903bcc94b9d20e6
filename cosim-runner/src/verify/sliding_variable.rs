//! The sliding variable and the Lyapunov function, recomputed from the
//! plant's true state and the controller's reference and `p`
//! (docs/verification.md, section 'Recomputed sliding variable').

use tsmc_control::power::signed_power;

use super::observation::Observation;
use super::settings::{Law, VerifierSettings};

/// `s`, `|s|` and `V` at one communication point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SlidingState {
    /// `e = theta - theta_d`.
    pub e: f64,
    /// `s` (paper law: `s_1`).
    pub s1: f64,
    /// Paper law: `s_2 = q1_dot + lambda2 S_p(q_1)`; 0 for the collocated law.
    pub s2: f64,
    /// `|s|` (paper law: Euclidean norm of `[s_1, s_2]`).
    pub norm: f64,
    /// `V = s^2/2` (collocated) or `1/2 s^T M s` with the true `M` block (paper).
    pub v: f64,
    /// Size of the terms summed into `s_1`, `max(|e_dot|, |lambda S_p(e)|)`:
    /// the scale of its rounding error.
    pub scale1: f64,
    /// The same for `s_2`.
    pub scale2: f64,
    /// The band outside which `V` must decrease ([`decrease_band`]): "reached" means
    /// `|s| <= band`.
    pub band: f64,
}

/// The band outside which the decrease of `V` is checked at observation `o`: `eps_s`, or for
/// the tip-rate law the larger of `eps_s` and the controller's reported quasi-sliding band.
pub fn decrease_band(settings: &VerifierSettings, o: &Observation) -> f64 {
    match settings.law {
        Law::TipRate => settings.eps_s.max(o.band),
        Law::Collocated | Law::Paper => settings.eps_s,
    }
}

/// `s` and `V` of observation `o` under `settings` (docs/model.md, section 'Collocated law':
/// `s = e_dot + lambda S_p(e)` with the C1-regularised power of half-width
/// `eps_e`; section 'Paper law' for the paper law; the tip-rate law adds `gamma sum_i qd_i`
/// over the controller's modes).
pub fn sliding_state(settings: &VerifierSettings, o: &Observation) -> SlidingState {
    let e = o.theta - o.theta_d;
    let e_dot = o.theta_dot - o.theta_d_dot;
    let surface1 = settings.lambda * signed_power(e, o.p, settings.eps_e);
    let s1 = e_dot + surface1;
    let scale1 = e_dot.abs().max(surface1.abs());
    match settings.law {
        Law::Collocated => SlidingState {
            e,
            s1,
            s2: 0.0,
            norm: s1.abs(),
            v: 0.5 * s1 * s1,
            scale1,
            scale2: 0.0,
            band: settings.eps_s,
        },
        Law::TipRate => {
            let tip_rate: f64 = o.q_dot.iter().take(settings.nominal_modes).sum();
            let tip_term = settings.gamma * tip_rate;
            let s1 = s1 + tip_term;
            SlidingState {
                e,
                s1,
                s2: 0.0,
                norm: s1.abs(),
                v: 0.5 * s1 * s1,
                scale1: scale1.max(tip_term.abs()),
                scale2: 0.0,
                band: decrease_band(settings, o),
            }
        }
        Law::Paper => {
            let surface2 = settings.lambda2 * signed_power(o.q[0], o.p, settings.eps_e);
            let s2 = o.q_dot[0] + surface2;
            SlidingState {
                e,
                s1,
                s2,
                norm: s1.hypot(s2),
                v: 0.5
                    * (o.m_theta_theta * s1 * s1
                        + 2.0 * o.m_theta_q1 * s1 * s2
                        + o.m_q1q1 * s2 * s2),
                scale1,
                scale2: o.q_dot[0].abs().max(surface2.abs()),
                band: settings.eps_s,
            }
        }
    }
}

/// Largest eigenvalue of the symmetric `(theta, q_1)` block of `M`
/// (`m_bar` of the paper-law `alpha`, erratum E10).
pub fn largest_mass_eigenvalue(o: &Observation) -> f64 {
    let half_trace = 0.5 * (o.m_theta_theta + o.m_q1q1);
    let half_gap = 0.5 * (o.m_theta_theta - o.m_q1q1);
    half_trace + half_gap.hypot(o.m_theta_q1)
}
