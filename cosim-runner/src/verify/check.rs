//! The result of one check and the bounded recorder of its violations
//! (docs/verification.md: every violation is reported, never hidden).

use std::collections::BTreeMap;

use serde::Serialize;

/// How many violations a check keeps (the first ones); all are counted.
pub const MAX_RECORDED_VIOLATIONS: usize = 100;

/// One point where a check's inequality failed.
#[derive(Clone, Debug, Serialize)]
pub struct Violation {
    /// Time of the observation at which the failure is seen \[s\].
    pub t: f64,
    /// The quantities the inequality was evaluated on.
    pub values: BTreeMap<String, f64>,
    /// By how much the inequality failed: `lhs - rhs` of `lhs <= rhs`
    /// (tolerance included), `> 0`; non-finite when a side is not finite.
    pub margin: f64,
}

/// The outcome of one check.
#[derive(Clone, Debug, Serialize)]
pub struct Check {
    /// Stable machine name (`lyapunov_decrease`, ...).
    pub name: String,
    /// What was checked, with the tolerance.
    pub description: String,
    /// Whether every variable the check reads ([`crate::verify::needs()`]) exists in the run;
    /// a check that is not applicable is reported but neither held nor failed, and does not
    /// decide the exit code.
    pub applicable: bool,
    /// From the settings' expectations (missing = `true`).
    pub expected_to_hold: bool,
    /// Whether the check held over the run.
    pub held: bool,
    /// Figures of the check (counts, measured values, bounds).
    pub figures: BTreeMap<String, f64>,
    /// The first [`MAX_RECORDED_VIOLATIONS`] violations.
    pub violations: Vec<Violation>,
    /// Total number of violations.
    pub violation_count: u64,
}

impl Check {
    /// Whether the outcome is the expected one (always, for a check that is not applicable).
    pub fn as_expected(&self) -> bool {
        !self.applicable || self.held == self.expected_to_hold
    }

    /// Marks the check as not applicable because `missing` (the variables it reads that the
    /// run does not have) are absent: it neither held nor failed, its figures and violations
    /// computed from absent values are dropped.
    pub fn not_applicable(&mut self, missing: &[String]) {
        self.applicable = false;
        self.held = false;
        self.figures.clear();
        self.violations.clear();
        self.violation_count = 0;
        self.description = format!(
            "not applicable: the run has no {} ({})",
            missing.join(", "),
            self.description
        );
    }
}

/// Counts violations and keeps the first [`MAX_RECORDED_VIOLATIONS`]:
/// allocation only while the list is not full.
#[derive(Clone, Debug, Default)]
pub struct ViolationLog {
    violations: Vec<Violation>,
    count: u64,
}

impl ViolationLog {
    /// Records one violation; `values` is only built while the list has room.
    pub fn record<const N: usize>(
        &mut self,
        t: f64,
        margin: f64,
        values: impl FnOnce() -> [(&'static str, f64); N],
    ) {
        self.count += 1;
        if self.violations.len() < MAX_RECORDED_VIOLATIONS {
            self.violations.push(Violation {
                t,
                values: values()
                    .into_iter()
                    .map(|(name, value)| (name.to_string(), value))
                    .collect(),
                margin,
            });
        }
    }

    /// Total number of violations.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// The recorded violations and the count.
    pub fn into_parts(self) -> (Vec<Violation>, u64) {
        (self.violations, self.count)
    }
}

/// `lhs - rhs` of a failed `lhs <= rhs`: positive, or infinite when the
/// comparison failed because a side is NaN.
pub fn excess(lhs: f64, rhs: f64) -> f64 {
    let d = lhs - rhs;
    if d.is_nan() {
        f64::INFINITY
    } else {
        d
    }
}

/// `lhs <= rhs`, false when either side is NaN: an inequality of a check
/// holds only on numbers, so a diverged run fails it.
pub fn at_most(lhs: f64, rhs: f64) -> bool {
    lhs <= rhs
}

/// The smaller of `acc` and `x`, NaN as soon as `x` is NaN (a running
/// infimum that does not hide a non-finite sample).
pub fn running_min(acc: f64, x: f64) -> f64 {
    if at_most(acc, x) {
        acc
    } else {
        x
    }
}

/// The larger of `acc` and `x`, NaN as soon as `x` is NaN.
pub fn running_max(acc: f64, x: f64) -> f64 {
    if at_most(x, acc) {
        acc
    } else {
        x
    }
}

/// Builds a figures map from `(name, value)` pairs.
pub fn figures<const N: usize>(pairs: [(&str, f64); N]) -> BTreeMap<String, f64> {
    pairs
        .into_iter()
        .map(|(name, value)| (name.to_string(), value))
        .collect()
}
