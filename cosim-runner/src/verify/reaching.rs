//! `reaching_time` and `sliding_time`: the measured reaching of `|s| <= eps_s`
//! and then of `|e| <= eps_e`, against the finite-time bounds of docs/model.md,
//! section 'Finite-time bounds'.

use super::check::{at_most, figures, running_max, Check, ViolationLog};
use super::finite_time_rate::alpha_n;
use super::sample::Sample;
use super::settings::{Law, VerifierSettings};

/// Name of the reaching check.
pub const REACHING: &str = "reaching_time";
/// Name of the sliding-phase check.
pub const SLIDING: &str = "sliding_time";

/// Time for `x' <= -g sig(x)^a` to bring `x` from `x0` to 0 when `x0 <= 1`:
/// `x0^(1-a) / (g (1-a))`; for `x0 > 1` the part above 1 uses the smallest
/// exponent `a_min` (slowest there) and the part below the largest `a_max`
/// (slowest below 1). Infinite when the exponent that applies is `>= 1`.
pub fn finite_time_bound(x0: f64, gain: f64, a_min: f64, a_max: f64) -> f64 {
    let below_one = |x: f64| {
        if a_max >= 1.0 {
            f64::INFINITY
        } else {
            x.powf(1.0 - a_max) / (gain * (1.0 - a_max))
        }
    };
    if x0 <= 1.0 {
        below_one(x0)
    } else {
        let above_one = if a_min >= 1.0 {
            x0.ln() / gain
        } else {
            (x0.powf(1.0 - a_min) - 1.0) / (gain * (1.0 - a_min))
        };
        above_one + below_one(1.0)
    }
}

/// Extrema of an exponent over a phase.
#[derive(Clone, Copy, Debug)]
struct Range {
    min: f64,
    max: f64,
}

impl Range {
    const EMPTY: Range = Range {
        min: f64::INFINITY,
        max: f64::NEG_INFINITY,
    };

    fn include(&mut self, x: f64) {
        self.min = self.min.min(x);
        self.max = self.max.max(x);
    }
}

/// Streaming state of both phase checks.
///
/// Reaching phase: from the first observation `t0` to the first `t` with
/// `|s| <= eps_s` (both included in the ranges of `r`, `c`, `m_bar`).
/// Collocated bound: [`finite_time_bound`]`(|s(t0)|, c k, r_min, r_max)`,
/// which is `|s(0)|^(1-r) / (c k (1-r))` of docs/model.md, section 'Finite-time bounds', for
/// `|s(0)| <= 1`.
/// Paper law: `V(t0)^(1-n) / (alpha (1-n))` with `n = (1 + r_max)/2` and
/// `alpha = min(k, k2) (2/m_bar)^n` (valid while `2V/m_bar <= 1`).
/// Held if `t_reach - t0 <= bound`; a run that never reaches has an infinite measured time,
/// which only an infinite bound admits.
///
/// Sliding phase: from `t_reach` to the first `t` with `|e| <= eps_e`
/// (paper law: `|e|` is the norm of `[theta - theta_d, q_1]`). Bound:
/// [`finite_time_bound`]`(|e(t_reach)|, lambda, p_min, p_max)`, that section's
/// `|e(t_r)|^(1-p) / (lambda (1-p))` (paper law: `min(lambda, lambda2)`).
/// The bound assumes `s = 0` after reaching; the run only keeps
/// `|s| <= eps_s`, so it is a figure of merit more than a theorem. Held if
/// reached and within the bound.
#[derive(Clone, Debug)]
pub struct Phases {
    t0: Option<f64>,
    s0: f64,
    v0: f64,
    r: Range,
    c_min: f64,
    m_bar_max: f64,
    t_reach: Option<f64>,
    e_reach: f64,
    p: Range,
    t_slide: Option<f64>,
    max_s_after_reach: f64,
    band_exits_after_reach: u64,
    inside_band: bool,
}

impl Default for Phases {
    fn default() -> Self {
        Self {
            t0: None,
            s0: f64::NAN,
            v0: f64::NAN,
            r: Range::EMPTY,
            c_min: f64::INFINITY,
            m_bar_max: 0.0,
            t_reach: None,
            e_reach: f64::NAN,
            p: Range::EMPTY,
            t_slide: None,
            max_s_after_reach: 0.0,
            band_exits_after_reach: 0,
            inside_band: false,
        }
    }
}

/// `|e|` of the law: scalar for the collocated law, `[e, q_1]` for the paper law.
fn error_norm(settings: &VerifierSettings, x: &Sample) -> f64 {
    match settings.law {
        Law::Collocated | Law::TipRate => x.sliding.e.abs(),
        Law::Paper => x.sliding.e.hypot(x.o.q[0]),
    }
}

impl Phases {
    /// Takes one observation.
    pub fn observe(&mut self, settings: &VerifierSettings, x: &Sample) {
        let t = x.o.t;
        if self.t0.is_none() {
            self.t0 = Some(t);
            self.s0 = x.sliding.norm;
            self.v0 = x.sliding.v;
        }
        let inside = x.sliding.norm <= x.sliding.band;
        match self.t_reach {
            None => {
                self.r.include(x.o.r);
                self.c_min = x.c_min;
                self.m_bar_max = x.m_bar_max;
                if inside {
                    self.t_reach = Some(t);
                    self.e_reach = error_norm(settings, x);
                }
            }
            Some(_) => {
                self.max_s_after_reach = running_max(self.max_s_after_reach, x.sliding.norm);
                if self.inside_band && !inside {
                    self.band_exits_after_reach += 1;
                }
            }
        }
        self.inside_band = inside;
        if self.t_reach.is_some() && self.t_slide.is_none() {
            self.p.include(x.o.p);
            if error_norm(settings, x) <= settings.eps_e {
                self.t_slide = Some(t);
            }
        }
    }

    /// `(alpha, n)` of the reaching bound (largest `r` of the reaching phase):
    /// the integrated bound is `V(t)^(1-n) = V(t0)^(1-n) - alpha (1-n) (t - t0)`.
    pub fn bound_rate(&self, settings: &VerifierSettings) -> (f64, f64) {
        alpha_n(settings, self.r.max, self.c_min, self.m_bar_max)
    }

    /// The reaching bound `t_r` (docs/model.md, section 'Finite-time bounds').
    pub fn reaching_bound(&self, settings: &VerifierSettings) -> f64 {
        match settings.law {
            Law::Collocated | Law::TipRate => {
                finite_time_bound(self.s0, self.c_min * settings.k, self.r.min, self.r.max)
            }
            Law::Paper => {
                let (alpha, n) = self.bound_rate(settings);
                if n >= 1.0 {
                    f64::INFINITY
                } else {
                    self.v0.powf(1.0 - n) / (alpha * (1.0 - n))
                }
            }
        }
    }

    /// Measured reaching time `t_reach - t0` (infinite if never reached).
    pub fn reaching_time(&self) -> f64 {
        match (self.t0, self.t_reach) {
            (Some(t0), Some(t)) => t - t0,
            _ => f64::INFINITY,
        }
    }

    /// Both checks' results.
    pub fn finish(self, settings: &VerifierSettings) -> [Check; 2] {
        let bound = self.reaching_bound(settings);
        let measured = self.reaching_time();
        let (alpha, n) = self.bound_rate(settings);
        let reached = self.t_reach.is_some();
        let mut reach_log = ViolationLog::default();
        if !at_most(measured, bound) {
            reach_log.record(
                self.t_reach.unwrap_or(f64::INFINITY),
                measured - bound,
                || {
                    [
                        ("measured", measured),
                        ("bound", bound),
                        ("abs_s0", self.s0),
                    ]
                },
            );
        }
        let reaching = {
            let (violations, violation_count) = reach_log.into_parts();
            Check {
                name: REACHING.to_string(),
                description: format!(
                    "first time |s| <= eps_s = {:e} no later than the finite-time bound t_r \
                     ({}; r_max over the reaching phase; docs/verification.md)",
                    settings.eps_s,
                    match settings.law {
                        Law::Collocated => "|s(0)|^(1-r) / (c k (1-r)), c = inf(m_hat/m)",
                        Law::TipRate =>
                            "|s(0)|^(1-r) / (c k (1-r)), c = inf(m_s_hat/m_s); reached means \
                             |s| <= the controller's quasi-sliding band",
                        Law::Paper => "V(0)^(1-n) / (alpha (1-n)), alpha = min(k,k2) (2/m_bar)^n",
                    }
                ),
                applicable: true,
                expected_to_hold: settings.expected_to_hold(REACHING),
                held: violation_count == 0,
                figures: figures([
                    ("measured", measured),
                    ("bound", bound),
                    ("ratio", measured / bound),
                    ("abs_s0", self.s0),
                    ("v0", self.v0),
                    ("r_min", self.r.min),
                    ("r_max", self.r.max),
                    ("c_min", self.c_min),
                    ("alpha", alpha),
                    ("n", n),
                    ("reached", f64::from(u8::from(reached))),
                    ("max_abs_s_after_reach", self.max_s_after_reach),
                    ("band_exits_after_reach", self.band_exits_after_reach as f64),
                ]),
                violations,
                violation_count,
            }
        };
        let lambda = match settings.law {
            Law::Collocated | Law::TipRate => settings.lambda,
            Law::Paper => settings.lambda.min(settings.lambda2),
        };
        let slide_bound = if reached {
            finite_time_bound(self.e_reach, lambda, self.p.min, self.p.max)
        } else {
            f64::INFINITY
        };
        let slide_measured = match (self.t_reach, self.t_slide) {
            (Some(t_r), Some(t_s)) => t_s - t_r,
            _ => f64::INFINITY,
        };
        let mut slide_log = ViolationLog::default();
        if !(reached && at_most(slide_measured, slide_bound)) {
            slide_log.record(
                self.t_slide.unwrap_or(f64::INFINITY),
                slide_measured - slide_bound,
                || {
                    [
                        ("measured", slide_measured),
                        ("bound", slide_bound),
                        ("abs_e_at_reach", self.e_reach),
                    ]
                },
            );
        }
        let (violations, violation_count) = slide_log.into_parts();
        let sliding = Check {
            name: SLIDING.to_string(),
            description: format!(
                "after reaching, first time |e| <= eps_e = {:e} no later than \
                 t_s = |e(t_r)|^(1-p) / (lambda (1-p)), p_max over the sliding phase \
                 (assumes s = 0 after reaching; docs/verification.md)",
                settings.eps_e
            ),
            applicable: true,
            expected_to_hold: settings.expected_to_hold(SLIDING),
            held: violation_count == 0,
            figures: figures([
                ("measured", slide_measured),
                ("bound", slide_bound),
                ("ratio", slide_measured / slide_bound),
                ("abs_e_at_reach", self.e_reach),
                ("p_min", self.p.min),
                ("p_max", self.p.max),
            ]),
            violations,
            violation_count,
        };
        [reaching, sliding]
    }
}
