//! Summary figures of a run (docs/verification.md, section 'Summary figures'): tracking, tip
//! deflection, control effort and chattering, collected in one pass.

use std::collections::BTreeMap;

use super::check::{figures, running_max};
use super::sample::Sample;
use super::settings::{Law, VerifierSettings};

/// Streaming accumulators of the summary figures.
#[derive(Clone, Debug)]
pub struct RunFigures {
    samples: u64,
    t_first: f64,
    t_last: f64,
    settled_samples: u64,
    max_e_settled: f64,
    sum_e2_settled: f64,
    max_w_tip: f64,
    max_w_tip_settled: f64,
    max_u: f64,
    u_squared_integral: f64,
    u_variation: f64,
    min_v: f64,
    final_s: f64,
    v_increases: u64,
    max_s2: f64,
    max_tau2: f64,
}

impl Default for RunFigures {
    fn default() -> Self {
        Self {
            samples: 0,
            t_first: f64::NAN,
            t_last: f64::NAN,
            settled_samples: 0,
            max_e_settled: 0.0,
            sum_e2_settled: 0.0,
            max_w_tip: 0.0,
            max_w_tip_settled: 0.0,
            max_u: 0.0,
            u_squared_integral: 0.0,
            u_variation: 0.0,
            min_v: f64::INFINITY,
            final_s: f64::NAN,
            v_increases: 0,
            max_s2: 0.0,
            max_tau2: 0.0,
        }
    }
}

/// `max` that keeps a NaN (a diverged run must not look tame).
fn max_nan(acc: f64, x: f64) -> f64 {
    if acc.is_nan() {
        acc
    } else {
        running_max(acc, x)
    }
}

impl RunFigures {
    /// Takes observation `cur`, with `prev` the one before it (if any).
    pub fn observe(&mut self, settings: &VerifierSettings, prev: Option<&Sample>, cur: &Sample) {
        let o = &cur.o;
        if self.samples == 0 {
            self.t_first = o.t;
        }
        self.samples += 1;
        self.t_last = o.t;
        if o.t >= settings.settle_time {
            self.settled_samples += 1;
            self.max_e_settled = max_nan(self.max_e_settled, cur.sliding.e.abs());
            self.sum_e2_settled += cur.sliding.e * cur.sliding.e;
            self.max_w_tip_settled = max_nan(self.max_w_tip_settled, o.w_tip.abs());
        }
        self.max_w_tip = max_nan(self.max_w_tip, o.w_tip.abs());
        self.max_u = max_nan(self.max_u, o.u.abs());
        self.min_v = self.min_v.min(cur.sliding.v);
        self.final_s = cur.sliding.norm;
        self.max_s2 = max_nan(self.max_s2, cur.sliding.s2.abs());
        self.max_tau2 = max_nan(self.max_tau2, o.tau2_unapplied.abs());
        if let Some(prev) = prev {
            let dt = o.t - prev.o.t;
            self.u_squared_integral += prev.o.u * prev.o.u * dt;
            self.u_variation += (o.u - prev.o.u).abs();
            if cur.sliding.v > prev.sliding.v {
                self.v_increases += 1;
            }
        }
    }

    /// The summary figures; `max_v_increase_ratio` comes from the decrease check.
    pub fn finish(
        self,
        settings: &VerifierSettings,
        max_v_increase_ratio: f64,
    ) -> BTreeMap<String, f64> {
        let duration = self.t_last - self.t_first;
        let mut out = figures([
            ("samples", self.samples as f64),
            ("duration", duration),
            ("max_abs_e_after_settle", self.max_e_settled),
            (
                "rms_e_after_settle",
                (self.sum_e2_settled / self.settled_samples as f64).sqrt(),
            ),
            ("max_abs_w_tip", self.max_w_tip),
            ("max_abs_w_tip_after_settle", self.max_w_tip_settled),
            ("max_abs_u", self.max_u),
            ("control_effort_u2_integral", self.u_squared_integral),
            ("chattering_u_variation_per_s", self.u_variation / duration),
            ("min_v", self.min_v),
            ("final_abs_s", self.final_s),
            ("v_increases", self.v_increases as f64),
            ("max_v_increase_ratio", max_v_increase_ratio),
        ]);
        if settings.law == Law::Paper {
            out.insert("max_abs_s2".to_string(), self.max_s2);
            out.insert("max_abs_tau2_unapplied".to_string(), self.max_tau2);
        }
        out
    }
}
