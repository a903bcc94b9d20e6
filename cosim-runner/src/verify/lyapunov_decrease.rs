//! `lyapunov_decrease`: `V(t_k+1) <= V(t_k)` at every communication point
//! `t_k` with `|s(t_k)| > eps_s` (docs/verification.md, section 'lyapunov_decrease').

use super::check::{at_most, excess, figures, Check, ViolationLog};
use super::sample::Sample;
use super::settings::{Law, VerifierSettings};
use super::sliding_variable::SlidingState;

/// Name of the check.
pub const NAME: &str = "lyapunov_decrease";

/// Streaming state of the decrease check.
///
/// Evaluated on every pair `(t_k, t_k+1)` of consecutive observations with
/// `|s(t_k)| > eps_s` (or `s(t_k)` not finite); fails when
/// `V(t_k+1) <= V(t_k) (1 + tol) + tol eps_s^2/2` is false (NaN fails), with
/// `tol = decrease_tolerance`: relative to `V(t_k)` plus the same fraction of
/// `V` at the band edge, so rounding near the band cannot fail it.
#[derive(Clone, Debug, Default)]
pub struct LyapunovDecrease {
    log: ViolationLog,
    evaluated: u64,
    max_ratio: f64,
}

/// The largest `V(t_k+1)` the check accepts after `V(t_k) = v0`.
pub fn allowed_v(settings: &VerifierSettings, v0: f64) -> f64 {
    let tol = settings.decrease_tolerance;
    v0 * (1.0 + tol) + tol * 0.5 * settings.eps_s * settings.eps_s
}

/// Whether the pair `(prev, cur)` violates the decrease (evaluated only while
/// `|s(t_k)| > eps_s`); the master's step rejection asks this before committing a step.
pub fn violates(settings: &VerifierSettings, prev: &SlidingState, cur: &SlidingState) -> bool {
    prev.norm > prev.band && !at_most(cur.v, allowed_v(settings, prev.v))
}

impl LyapunovDecrease {
    /// Evaluates the pair `(prev, cur)`.
    #[inline]
    pub fn step(&mut self, settings: &VerifierSettings, prev: &Sample, cur: &Sample) {
        if prev.sliding.norm <= prev.sliding.band {
            return;
        }
        self.evaluated += 1;
        let (v0, v1) = (prev.sliding.v, cur.sliding.v);
        if v0 > 0.0 {
            self.max_ratio = self.max_ratio.max(v1 / v0);
        }
        let allowed = allowed_v(settings, v0);
        if violates(settings, &prev.sliding, &cur.sliding) {
            self.log.record(cur.o.t, excess(v1, allowed), || {
                [
                    ("t_prev", prev.o.t),
                    ("V_prev", v0),
                    ("V", v1),
                    ("V_allowed", allowed),
                    ("abs_s_prev", prev.sliding.norm),
                    ("abs_s", cur.sliding.norm),
                ]
            });
        }
    }

    /// Number of violations so far.
    pub fn violation_count(&self) -> u64 {
        self.log.count()
    }

    /// Largest `V(t_k+1)/V(t_k)` over the evaluated pairs (0 if none).
    pub fn max_ratio(&self) -> f64 {
        self.max_ratio
    }

    /// The check's result.
    pub fn finish(self, settings: &VerifierSettings) -> Check {
        let (violations, violation_count) = self.log.into_parts();
        Check {
            name: NAME.to_string(),
            description: format!(
                "V(t_k+1) <= V(t_k) (1 + {tol:e}) + {tol:e} eps_s^2/2 at every t_k with \
                 |s(t_k)| > {band} (V recomputed from the plant's true state; \
                 docs/verification.md)",
                tol = settings.decrease_tolerance,
                band = match settings.law {
                    Law::TipRate => format!(
                        "max(eps_s = {:e}, the controller's quasi-sliding band at t_k)",
                        settings.eps_s
                    ),
                    Law::Collocated | Law::Paper => format!("eps_s = {:e}", settings.eps_s),
                }
            ),
            applicable: true,
            expected_to_hold: settings.expected_to_hold(NAME),
            held: violation_count == 0,
            figures: figures([
                ("evaluated_steps", self.evaluated as f64),
                ("increases", violation_count as f64),
                ("max_v_ratio", self.max_ratio),
            ]),
            violations,
            violation_count,
        }
    }
}
