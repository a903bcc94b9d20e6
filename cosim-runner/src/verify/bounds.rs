//! `torque_bounded` and `deflection_bounded`: the largest hub torque `max |u|` \[N m\] and the
//! largest tip deflection `max |w_tip|` \[m\] over the run stay within bounds the system
//! declares. Run-level checks from the summary figures `max_abs_u` and `max_abs_w_tip`; a check
//! whose bound is not declared is not applicable.

use std::collections::BTreeMap;

use super::check::Check;
use super::settings::VerifierSettings;

/// Check name of the torque bound.
pub const TORQUE_BOUNDED: &str = "torque_bounded";
/// Check name of the deflection bound.
pub const DEFLECTION_BOUNDED: &str = "deflection_bounded";

/// `max |x| <= bound` over the run with `max |x|` the summary figure `figure` (a NaN fails);
/// not applicable when `bound` is `None`.
pub fn bound_check(
    settings: &VerifierSettings,
    name: &str,
    figure: &str,
    unit: &str,
    bound: Option<f64>,
    figures: &BTreeMap<String, f64>,
) -> Check {
    let max = figures.get(figure).copied().unwrap_or(f64::NAN);
    let limit = bound.unwrap_or(f64::NAN);
    let held = max <= limit;
    let mut check = Check {
        name: name.to_string(),
        description: format!("{figure} over the run stays <= {limit:e} {unit} (a NaN fails)"),
        applicable: true,
        expected_to_hold: settings.expected_to_hold(name),
        held,
        figures: BTreeMap::from([
            (figure.to_string(), max),
            ("bound".to_string(), limit),
            ("ratio".to_string(), max / limit),
        ]),
        violations: Vec::new(),
        violation_count: u64::from(!held),
    };
    if bound.is_none() {
        check.not_applicable(&[format!("declared bound ({name} in \"bounds\")")]);
    }
    check
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bound_holds_fails_or_is_not_applicable() {
        let settings = VerifierSettings::default();
        let figures = BTreeMap::from([("max_abs_u".to_string(), 2.0)]);
        let check = |bound| {
            bound_check(
                &settings,
                TORQUE_BOUNDED,
                "max_abs_u",
                "N m",
                bound,
                &figures,
            )
        };
        assert!(check(Some(2.5)).held);
        let failed = check(Some(1.5));
        assert!(!failed.held && failed.applicable && failed.violation_count == 1);
        let absent = check(None);
        assert!(!absent.applicable && !absent.held && absent.as_expected());
        let nan = BTreeMap::from([("max_abs_u".to_string(), f64::NAN)]);
        assert!(
            !bound_check(
                &settings,
                TORQUE_BOUNDED,
                "max_abs_u",
                "N m",
                Some(1.0),
                &nan
            )
            .held
        );
    }
}
