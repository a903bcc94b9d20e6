//! The streaming [`Verifier`]: O(1) work per observation, no allocation
//! except the bounded violation lists (docs/verification.md).

use std::collections::BTreeMap;

use serde::Serialize;

use super::check::{running_min, Check};
use super::finite_time_rate::FiniteTimeRate;
use super::lyapunov_decrease::{self, LyapunovDecrease};
use super::observation::Observation;
use super::reaching::Phases;
use super::run_figures::RunFigures;
use super::s_consistency::SConsistency;
use super::sample::Sample;
use super::settings::{Law, VerifierSettings};
use super::sliding_variable::{largest_mass_eigenvalue, sliding_state};
use super::tracking::tracking_check;
use super::vibration::VibrationDecay;

/// Checks a run while it runs; feed every communication point in time order.
#[derive(Clone, Debug)]
pub struct Verifier {
    settings: VerifierSettings,
    prev: Option<Sample>,
    c_min: f64,
    m_bar_max: f64,
    decrease: LyapunovDecrease,
    rate: FiniteTimeRate,
    phases: Phases,
    consistency: SConsistency,
    run: RunFigures,
    vibration: VibrationDecay,
}

/// The verdict of a run: the checks (in a fixed order: `lyapunov_decrease`,
/// `finite_time_rate`, `reaching_time`, `sliding_time`, `s_consistency`, `tracking_bounded`,
/// `vibration_decay`) and
/// the summary figures.
#[derive(Clone, Debug, Serialize)]
pub struct Verification {
    /// The settings the run was verified with.
    pub settings: VerifierSettings,
    /// One entry per check.
    pub checks: Vec<Check>,
    /// Summary figures (see [`crate::verify`]).
    pub figures: BTreeMap<String, f64>,
}

impl Verification {
    /// Applicable checks expected to hold that did not.
    pub fn unexpected_failures(&self) -> Vec<&Check> {
        self.checks
            .iter()
            .filter(|c| c.applicable && c.expected_to_hold && !c.held)
            .collect()
    }

    /// Applicable checks expected to fail that held (a claimed failure not reproduced).
    pub fn unexpected_passes(&self) -> Vec<&Check> {
        self.checks
            .iter()
            .filter(|c| c.applicable && !c.expected_to_hold && c.held)
            .collect()
    }

    /// The checks that are not applicable to the run.
    pub fn not_applicable(&self) -> Vec<&Check> {
        self.checks.iter().filter(|c| !c.applicable).collect()
    }

    /// The check called `name`.
    pub fn check(&self, name: &str) -> Option<&Check> {
        self.checks.iter().find(|c| c.name == name)
    }
}

impl Verifier {
    /// A verifier with `settings`.
    pub fn new(settings: VerifierSettings) -> Self {
        Self {
            settings,
            prev: None,
            c_min: f64::INFINITY,
            m_bar_max: 0.0,
            decrease: LyapunovDecrease::default(),
            rate: FiniteTimeRate::default(),
            phases: Phases::default(),
            consistency: SConsistency::default(),
            run: RunFigures::default(),
            vibration: VibrationDecay::default(),
        }
    }

    /// The settings.
    pub fn settings(&self) -> &VerifierSettings {
        &self.settings
    }

    /// Violations of `lyapunov_decrease` so far (for live progress display).
    pub fn decrease_violations(&self) -> u64 {
        self.decrease.violation_count()
    }

    /// Takes the next communication point.
    pub fn observe(&mut self, o: &Observation) {
        // c = inf(m_hat / m): for the tip-rate law the inertia of the sliding dynamics,
        // m_s = m_eff / (1 - gamma G), the controller reporting its nominal m_s_hat as m_hat.
        let ratio = match self.settings.law {
            Law::TipRate => o.m_hat * (1.0 - self.settings.gamma * o.tip_coupling) / o.m_eff,
            Law::Collocated | Law::Paper => o.m_hat / o.m_eff,
        };
        self.c_min = running_min(self.c_min, ratio);
        self.m_bar_max = self.m_bar_max.max(largest_mass_eigenvalue(o));
        let cur = Sample {
            o: *o,
            sliding: sliding_state(&self.settings, o),
            c_min: self.c_min,
            m_bar_max: self.m_bar_max,
        };
        let settings = &self.settings;
        if let Some(prev) = &self.prev {
            self.decrease.step(settings, prev, &cur);
            self.rate.step(settings, prev, &cur);
        }
        self.phases.observe(settings, &cur);
        self.consistency.observe(settings, &cur);
        self.run.observe(settings, self.prev.as_ref(), &cur);
        self.vibration.observe(settings, o.t, o.elastic_energy);
        self.prev = Some(cur);
    }

    /// Whether observing `o` next would violate `lyapunov_decrease` (nothing is recorded): the
    /// master's step rejection retries such a step with smaller steps.
    pub fn would_violate_decrease(&self, o: &Observation) -> bool {
        self.prev.as_ref().is_some_and(|prev| {
            let next = sliding_state(&self.settings, o);
            lyapunov_decrease::violates(&self.settings, &prev.sliding, &next)
        })
    }

    /// Ends the run and returns the verdict.
    pub fn finish(self) -> Verification {
        let settings = self.settings;
        let reaching_time = self.phases.reaching_time();
        let reaching_bound = self.phases.reaching_bound(&settings);
        let mut figures = self.run.finish(&settings, self.decrease.max_ratio());
        figures.insert("reaching_time".to_string(), reaching_time);
        figures.insert("reaching_time_bound".to_string(), reaching_bound);
        figures.insert("c_min".to_string(), self.c_min);
        let [reaching, sliding] = self.phases.finish(&settings);
        let checks = vec![
            self.decrease.finish(&settings),
            self.rate.finish(&settings),
            reaching,
            sliding,
            self.consistency.finish(&settings),
            tracking_check(&settings, &figures),
            self.vibration.finish(&settings),
        ];
        Verification {
            settings,
            checks,
            figures,
        }
    }
}
