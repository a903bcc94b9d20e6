//! `tracking_bounded`: after the settle time the tracking error stays within a tolerance. A
//! run-level check, so that a loop which reaches the surface and then loses the arm (the
//! Lyapunov checks only look at `|s| > eps_s`) cannot pass as tracking.

use std::collections::BTreeMap;

use super::check::Check;
use super::settings::VerifierSettings;

/// Check name.
pub const TRACKING_BOUNDED: &str = "tracking_bounded";

/// The check from the run's summary figures (`max_abs_e_after_settle`).
pub fn tracking_check(settings: &VerifierSettings, figures: &BTreeMap<String, f64>) -> Check {
    let max_e = figures
        .get("max_abs_e_after_settle")
        .copied()
        .unwrap_or(f64::NAN);
    let duration = figures.get("duration").copied().unwrap_or(f64::NAN);
    let tolerance = settings.tracking_tolerance;
    // A run that ended before the settle time (a divergence the plant discarded) has tracked
    // nothing: it fails rather than passing on an empty interval.
    let held = duration >= settings.settle_time && max_e <= tolerance;
    Check {
        name: TRACKING_BOUNDED.to_string(),
        description: format!(
            "the run lasts past settle_time = {} s and max |e| over t >= settle_time stays \
             <= {tolerance:e} rad (a NaN fails)",
            settings.settle_time
        ),
        applicable: true,
        expected_to_hold: settings.expected_to_hold(TRACKING_BOUNDED),
        held,
        figures: BTreeMap::from([
            ("max_abs_e_after_settle".to_string(), max_e),
            ("tolerance".to_string(), tolerance),
            ("duration".to_string(), duration),
            ("ratio".to_string(), max_e / tolerance),
        ]),
        violations: Vec::new(),
        violation_count: u64::from(!held),
    }
}
