//! `finite_time_rate`: the integrated form of `V_dot <= -alpha V^n` over each
//! communication step (docs/verification.md, section 'finite_time_rate').

use super::check::{at_most, excess, figures, running_min, Check, ViolationLog};
use super::sample::Sample;
use super::settings::{Law, VerifierSettings};

/// Name of the check.
pub const NAME: &str = "finite_time_rate";

/// Relative rounding allowance on `V(t_k)^(1-n)` (absolute on `ln V` when `n = 1`).
pub const ROUNDING: f64 = 1e-12;

/// `(alpha, n)` of the bound for reaching exponent `r` (docs/model.md, section
/// 'Finite-time bounds'):
/// collocated `alpha = 2^n c k` with `c = inf(m_hat/m)`; paper law
/// `alpha = min(k, k2) (2 / m_bar)^n` with `m_bar` the largest eigenvalue of
/// the true `M` block (erratum E10). `n = (1 + r)/2`.
pub fn alpha_n(settings: &VerifierSettings, r: f64, c_min: f64, m_bar_max: f64) -> (f64, f64) {
    let n = 0.5 * (1.0 + r);
    let alpha = match settings.law {
        Law::Collocated | Law::TipRate => n.exp2() * c_min * settings.k,
        Law::Paper => settings.k.min(settings.k2) * (2.0 / m_bar_max).powf(n),
    };
    (alpha, n)
}

/// Streaming state of the finite-time rate check.
///
/// Evaluated on every pair `(t_k, t_k+1)` with both `|s(t_k)|` and
/// `|s(t_k+1)|` above `max(eps_s, phi_b)` (the region where docs/model.md,
/// section 'Finite-time bounds', claims the rate; non-finite `s` counts as above), with
/// `n = (1 + r(t_k))/2` (the `r` of the torque held over the step), `alpha` from [`alpha_n`]
/// with `c` the infimum up to `t_k+1`, and `dt = t_k+1 - t_k`. It fails when, for `n < 1`,
///
/// `V(t_k+1)^(1-n) <= V(t_k)^(1-n) - (1 - tol) alpha (1-n) dt + ROUNDING V(t_k)^(1-n)`
///
/// is false, and for `n = 1` (exponential) when
/// `ln V(t_k+1) <= ln V(t_k) - (1 - tol) alpha dt + ROUNDING` is false;
/// `tol = rate_tolerance`. The figure `min_decrement_ratio` is the smallest
/// achieved decrement over the required one (`>= 1` means the rate holds
/// with room).
#[derive(Clone, Debug)]
pub struct FiniteTimeRate {
    log: ViolationLog,
    evaluated: u64,
    min_decrement_ratio: f64,
}

impl Default for FiniteTimeRate {
    fn default() -> Self {
        Self {
            log: ViolationLog::default(),
            evaluated: 0,
            min_decrement_ratio: f64::INFINITY,
        }
    }
}

impl FiniteTimeRate {
    /// Evaluates the pair `(prev, cur)`.
    pub fn step(&mut self, settings: &VerifierSettings, prev: &Sample, cur: &Sample) {
        let band = settings.phi_b.max(prev.sliding.band);
        if prev.sliding.norm <= band || cur.sliding.norm <= band.max(cur.sliding.band) {
            return;
        }
        self.evaluated += 1;
        let (alpha, n) = alpha_n(settings, prev.o.r, cur.c_min, cur.m_bar_max);
        let dt = cur.o.t - prev.o.t;
        let (v0, v1) = (prev.sliding.v, cur.sliding.v);
        let (lhs, start, required, rounding) = if n < 1.0 {
            let start = v0.powf(1.0 - n);
            (
                v1.powf(1.0 - n),
                start,
                alpha * (1.0 - n) * dt,
                ROUNDING * start,
            )
        } else {
            (v1.ln(), v0.ln(), alpha * dt, ROUNDING)
        };
        let ratio = (start - lhs) / required;
        self.min_decrement_ratio = running_min(self.min_decrement_ratio, ratio);
        let rhs = start - (1.0 - settings.rate_tolerance) * required + rounding;
        if !at_most(lhs, rhs) {
            self.log.record(cur.o.t, excess(lhs, rhs), || {
                [
                    ("t_prev", prev.o.t),
                    ("V_prev", v0),
                    ("V", v1),
                    ("n", n),
                    ("alpha", alpha),
                    ("c", cur.c_min),
                    ("lhs", lhs),
                    ("rhs", rhs),
                    ("decrement_ratio", ratio),
                ]
            });
        }
    }

    /// The check's result.
    pub fn finish(self, settings: &VerifierSettings) -> Check {
        let (violations, violation_count) = self.log.into_parts();
        Check {
            name: NAME.to_string(),
            description: format!(
                "V(t_k+1)^(1-n) <= V(t_k)^(1-n) - (1 - {tol:e}) alpha (1-n) h \
                 (+ {ROUNDING:e} V(t_k)^(1-n) rounding; ln V form at n = 1) on every step \
                 starting and ending with |s| > max(eps_s, phi_b) = {band:e} (tip-rate law: \
                 and above the controller's quasi-sliding band), \
                 n = (1 + r(t_k))/2, alpha = {alpha} (docs/verification.md)",
                tol = settings.rate_tolerance,
                band = settings.eps_s.max(settings.phi_b),
                alpha = match settings.law {
                    Law::Collocated => "2^n c k, c = inf(m_hat/m) so far",
                    Law::TipRate => "2^n c k, c = inf(m_s_hat/m_s) so far",
                    Law::Paper => "min(k, k2) (2/m_bar)^n, m_bar = sup eig(M) so far",
                }
            ),
            applicable: true,
            expected_to_hold: settings.expected_to_hold(NAME),
            held: violation_count == 0,
            figures: figures([
                ("evaluated_steps", self.evaluated as f64),
                ("min_decrement_ratio", self.min_decrement_ratio),
            ]),
            violations,
            violation_count,
        }
    }
}
