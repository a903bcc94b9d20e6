//! `s_consistency`: the controller's reported `s` equals the one recomputed
//! from the plant's true state (docs/verification.md, section 's_consistency') — catches a
//! controller that misreports its state.

use super::check::{at_most, excess, figures, running_max, Check, ViolationLog};
use super::sample::Sample;
use super::settings::{Law, VerifierSettings};

/// Name of the check.
pub const NAME: &str = "s_consistency";

/// Relative tolerance of the comparison.
pub const RELATIVE: f64 = 1e-9;

/// Streaming state of the consistency check.
///
/// At every observation, `|s_reported - s| <= 1e-9 max(|s|, |e_dot|,
/// |lambda S_p(e)|)`: relative to the largest term summed into `s`, so the
/// rounding of a cancelling sum near `s = 0` cannot fail it. The paper law
/// checks `s2_reported` against `s_2` the same way. NaN fails.
#[derive(Clone, Debug, Default)]
pub struct SConsistency {
    log: ViolationLog,
    max_relative_deviation: f64,
}

fn deviation(reported: f64, recomputed: f64, scale: f64) -> (f64, f64) {
    let allowed = RELATIVE * recomputed.abs().max(scale);
    let relative =
        (reported - recomputed).abs() / recomputed.abs().max(scale).max(f64::MIN_POSITIVE);
    (excess((reported - recomputed).abs(), allowed), relative)
}

impl SConsistency {
    /// Takes one observation.
    #[inline]
    pub fn observe(&mut self, settings: &VerifierSettings, x: &Sample) {
        let (mut margin, mut relative) = deviation(x.o.s_reported, x.sliding.s1, x.sliding.scale1);
        if settings.law == Law::Paper {
            let (margin2, relative2) = deviation(x.o.s2_reported, x.sliding.s2, x.sliding.scale2);
            margin = margin.max(margin2);
            relative = relative.max(relative2);
        }
        self.max_relative_deviation = running_max(self.max_relative_deviation, relative);
        if !at_most(margin, 0.0) {
            self.log.record(x.o.t, margin, || {
                [
                    ("s_reported", x.o.s_reported),
                    ("s_recomputed", x.sliding.s1),
                    ("s2_reported", x.o.s2_reported),
                    ("s2_recomputed", x.sliding.s2),
                    ("relative_deviation", relative),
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
                "the controller's reported s{} equals s recomputed from the plant's true state, \
                 theta_d, theta_d_dot, p and lambda within {RELATIVE:e} of the largest term of s",
                if settings.law == Law::Paper {
                    " (and s2)"
                } else {
                    ""
                }
            ),
            applicable: true,
            expected_to_hold: settings.expected_to_hold(NAME),
            held: violation_count == 0,
            figures: figures([("max_relative_deviation", self.max_relative_deviation)]),
            violations,
            violation_count,
        }
    }
}
