//! `vibration_decay`: the flexible link does not drift into vibration. Judged from the plant's
//! true elastic energy `E_el = 1/2 q^T K q + 1/2 qd^T Mee qd` (docs/verification.md, section
//! 'vibration_decay').
//!
//! The statistic needs no tuning per scenario:
//!
//! 1. After the settle time the run is cut into windows of [`VIBRATION_PERIODS`] periods of
//!    the plant's lowest natural frequency; each window keeps the largest `E_el` in it. The
//!    maximum over several periods does not depend on the phase of the vibration.
//! 2. Windows whose maximum is below [`ENERGY_FLOOR`] (a deflection of about 5e-14 m of the
//!    default link, a few hundred times the rounding of the state) carry no information and
//!    are left out.
//! 3. The **growth ratio** compares the largest window in the second half of the time after
//!    the settle time with the largest in the first half. The first half holds the response to
//!    the start, to the trajectory and to a disturbance switched on or off early; a loop that
//!    does not drift into vibration cannot end with much more elastic energy than that.
//! 4. The **rate** `sigma` is fitted by least squares to `1/2 ln max E_el = a + sigma t` (the
//!    energy is quadratic in the amplitude, so `sigma` is the amplitude's growth rate, the
//!    quantity a linear stability analysis predicts) with its standard error `se`, over the
//!    growth phase: from the onset, the lowest window after the settle time, to the first
//!    window after it within a factor 4 of the largest (before a saturation flattens it). Without such a phase of at least [`MIN_WINDOWS`] windows (a decaying or
//!    steady vibration), over the second half.
//! 5. The check fails when the vibration grew materially and significantly: the growth ratio
//!    exceeds [`GROWTH_RATIO_LIMIT`] (the amplitude at least doubled from the first half to the
//!    second) and `sigma - 3 se > 0`; or, inside the second half alone, `sigma - 3 se > 0` and
//!    the fit at least doubles the amplitude over its span; or the growth phase is a clean
//!    exponential (`R^2 >= 0.99`, significant, at least doubling the amplitude) even when the
//!    vibration then settled into a limit cycle early in the run. Bounded forcing (a periodic
//!    trajectory, a disturbance) gives a ratio near or below 1; a damped arm a negative rate;
//!    an arm that the sampled loop destabilises a clean exponential, and a limit cycle it
//!    settles into after growing a ratio far above the limit.
//!
//! The figures report `sigma`, `se`, the span and windows of the fit, the growth ratio and the
//! onset: the time from which the growth is visible.

use super::check::{figures, Check, ViolationLog};
use super::settings::{VerifierSettings, VIBRATION_PERIODS};

/// Name of the check.
pub const NAME: &str = "vibration_decay";

/// Elastic energies below this are not counted \[J\].
pub const ENERGY_FLOOR: f64 = 1e-24;

/// The fewest windows a fit needs; with fewer, nothing can grow measurably and the check holds.
pub const MIN_WINDOWS: usize = 8;

/// How many standard errors the fitted rate must exceed 0 by to count as growth.
pub const SIGNIFICANCE: f64 = 3.0;

/// The smallest `R^2` of a fit of the growth phase that counts as a clean exponential: the
/// growth of an unstable mode, not the response to a forcing switched on.
pub const EXPONENTIAL_FIT: f64 = 0.99;

/// The largest ratio of the second half's largest window energy to the first half's that
/// counts as bounded: 4, an amplitude that at most doubled.
pub const GROWTH_RATIO_LIMIT: f64 = 4.0;

/// One window: its centre time and the largest elastic energy in it.
#[derive(Clone, Copy, Debug)]
struct Window {
    t: f64,
    max_energy: f64,
}

/// Streaming state of the check: the current window's maximum and the list of finished
/// windows (one entry per window, so memory grows with the horizon divided by the window,
/// about 3.3e3 entries for a 600 s run).
#[derive(Clone, Debug, Default)]
pub struct VibrationDecay {
    windows: Vec<Window>,
    current_start: Option<f64>,
    current_max: f64,
    max_energy: f64,
    last_t: f64,
}

/// A least-squares line `y = a + sigma t`.
#[derive(Clone, Copy, Debug)]
struct Fit {
    sigma: f64,
    /// Standard error of `sigma`.
    se: f64,
    /// Coefficient of determination `R^2`.
    r2: f64,
}

/// The least-squares line through `(t, y)`; `None` with fewer than three points.
fn fit(points: &[(f64, f64)]) -> Option<Fit> {
    let n = points.len();
    if n < 3 {
        return None;
    }
    let nf = n as f64;
    let t_mean = points.iter().map(|p| p.0).sum::<f64>() / nf;
    let y_mean = points.iter().map(|p| p.1).sum::<f64>() / nf;
    let stt: f64 = points.iter().map(|p| (p.0 - t_mean).powi(2)).sum();
    let sty: f64 = points.iter().map(|p| (p.0 - t_mean) * (p.1 - y_mean)).sum();
    let sigma = sty / stt;
    let residual: f64 = points
        .iter()
        .map(|p| (p.1 - y_mean - sigma * (p.0 - t_mean)).powi(2))
        .sum();
    let se = (residual / (nf - 2.0) / stt).sqrt();
    let syy: f64 = points.iter().map(|p| (p.1 - y_mean).powi(2)).sum();
    Some(Fit {
        sigma,
        se,
        r2: 1.0 - residual / syy,
    })
}

impl VibrationDecay {
    /// Takes the elastic energy `energy` at time `t`.
    pub fn observe(&mut self, settings: &VerifierSettings, t: f64, energy: f64) {
        self.last_t = t;
        if t < settings.settle_time {
            return;
        }
        // A NaN energy (a diverged plant) must not look tame.
        let energy = if energy.is_nan() {
            f64::INFINITY
        } else {
            energy
        };
        self.max_energy = self.max_energy.max(energy);
        let start = *self.current_start.get_or_insert(t);
        if t - start >= settings.vibration_window {
            self.windows.push(Window {
                t: start + 0.5 * settings.vibration_window,
                max_energy: self.current_max,
            });
            self.current_start = Some(t);
            self.current_max = energy;
        } else {
            self.current_max = self.current_max.max(energy);
        }
    }

    /// The check's result.
    pub fn finish(self, settings: &VerifierSettings) -> Check {
        let description = format!(
            "after settle_time = {} s, with the largest elastic energy per window of \
             {VIBRATION_PERIODS} periods of the lowest mode ({:.4} s; windows below \
             {ENERGY_FLOOR:e} J left out): the second half's largest window is at most \
             {GROWTH_RATIO_LIMIT} times the first half's, or the amplitude rate sigma fitted over \
             the growth phase is not significant (sigma - {SIGNIFICANCE} se <= 0); and the rate \
             fitted over the second half does not both exceed {SIGNIFICANCE} se and double the \
             amplitude over its span; an infinite or NaN energy fails",
            settings.settle_time, settings.vibration_window
        );
        let windows: Vec<Window> = self
            .windows
            .iter()
            .copied()
            .filter(|w| w.max_energy >= ENERGY_FLOOR)
            .collect();
        let middle = 0.5 * (settings.settle_time + self.last_t);
        let largest = |ws: &mut dyn Iterator<Item = &Window>| {
            ws.map(|w| w.max_energy).fold(0.0_f64, f64::max)
        };
        let early = largest(&mut windows.iter().filter(|w| w.t < middle));
        let late = largest(&mut windows.iter().filter(|w| w.t >= middle));
        let growth_ratio = late / early;
        let onset = windows
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.max_energy.total_cmp(&b.1.max_energy))
            .map(|(i, _)| i);
        // The growth phase ends at the first window within a factor 4 in energy (2 in
        // amplitude) of the largest after the onset, before any saturation flattens it.
        let peak = onset.and_then(|k0| {
            let top = largest(&mut windows[k0..].iter());
            windows[k0..]
                .iter()
                .position(|w| w.max_energy >= top / GROWTH_RATIO_LIMIT)
                .map(|i| k0 + i)
        });
        let points = |ws: &[Window]| -> Vec<(f64, f64)> {
            ws.iter()
                .filter(|w| w.max_energy.is_finite())
                .map(|w| (w.t, 0.5 * w.max_energy.ln()))
                .collect()
        };
        let growth_phase = match (onset, peak) {
            (Some(k0), Some(k1)) if k1 + 1 >= k0 + MIN_WINDOWS => points(&windows[k0..=k1]),
            _ => Vec::new(),
        };
        let second_half = points(
            &windows
                .iter()
                .copied()
                .filter(|w| w.t >= middle)
                .collect::<Vec<_>>(),
        );
        let fitted = |pts: &[(f64, f64)]| {
            let span = match (pts.first(), pts.last()) {
                (Some(first), Some(last)) => last.0 - first.0,
                _ => 0.0,
            };
            let none = Fit {
                sigma: f64::NAN,
                se: f64::NAN,
                r2: f64::NAN,
            };
            let line = if pts.len() >= MIN_WINDOWS {
                fit(pts).unwrap_or(none)
            } else {
                none
            };
            (line, span, pts.first().map_or(f64::NAN, |p| p.0), pts.len())
        };
        let late_fit = fitted(&second_half);
        let (line, span, fit_start, fitted_windows) = if growth_phase.is_empty() {
            late_fit
        } else {
            fitted(&growth_phase)
        };
        let (sigma, se) = (line.sigma, line.se);
        let significant = |f: &Fit| f.sigma - SIGNIFICANCE * f.se > 0.0;
        let doubles = |f: &Fit, span: f64| f.sigma * span > std::f64::consts::LN_2;
        let diverged = !self.max_energy.is_finite();
        // The vibration ends far above anything the first half saw.
        let grew = growth_ratio > GROWTH_RATIO_LIMIT && significant(&line);
        // It still grows at the end.
        let growing = significant(&late_fit.0) && doubles(&late_fit.0, late_fit.1);
        // It grew as a clean exponential over many windows (self-excited), even if it then
        // settled into a limit cycle early in the run.
        let exponential = !growth_phase.is_empty()
            && significant(&line)
            && doubles(&line, span)
            && line.r2 >= EXPONENTIAL_FIT;
        let held = !diverged && !grew && !growing && !exponential;
        let onset_time = onset.map_or(f64::NAN, |k| windows[k].t);
        let mut log = ViolationLog::default();
        if !held {
            log.record(
                onset_time,
                if diverged { f64::INFINITY } else { sigma },
                || {
                    [
                        ("growth_rate_per_s", sigma),
                        ("growth_rate_stderr", se),
                        ("onset_time", onset_time),
                        ("growth_ratio", growth_ratio),
                        ("max_elastic_energy", self.max_energy),
                    ]
                },
            );
        }
        let (violations, violation_count) = log.into_parts();
        let final_energy = self.windows.last().map_or(f64::NAN, |w| w.max_energy);
        Check {
            name: NAME.to_string(),
            description,
            applicable: true,
            expected_to_hold: settings.expected_to_hold(NAME),
            held,
            figures: figures([
                ("growth_rate_per_s", sigma),
                ("growth_rate_stderr", se),
                ("fit_start", fit_start),
                ("fit_span", span),
                ("windows_fitted", fitted_windows as f64),
                ("fit_r2", line.r2),
                ("late_growth_rate_per_s", late_fit.0.sigma),
                ("late_growth_rate_stderr", late_fit.0.se),
                ("growth_ratio", growth_ratio),
                ("onset_time", onset_time),
                ("windows", self.windows.len() as f64),
                ("window", settings.vibration_window),
                ("max_elastic_energy_after_settle", self.max_energy),
                ("final_window_max_energy", final_energy),
            ]),
            violations,
            violation_count,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(energy: impl Fn(f64) -> f64, stop: f64) -> Check {
        let settings = VerifierSettings::default();
        let mut check = VibrationDecay::default();
        let h = 1e-3;
        let steps = (stop / h) as usize;
        for k in 0..=steps {
            let t = k as f64 * h;
            check.observe(&settings, t, energy(t));
        }
        check.finish(&settings)
    }

    fn oscillation(amplitude_rate: f64) -> impl Fn(f64) -> f64 {
        move |t: f64| 1e-8 * (2.0 * amplitude_rate * t).exp() * (0.5 + 0.5 * (300.0 * t).cos())
    }

    #[test]
    fn a_growing_vibration_fails_with_its_rate() {
        let check = run(oscillation(0.025), 600.0);
        assert!(!check.held);
        let rate = check.figures["growth_rate_per_s"];
        assert!((rate - 0.025).abs() < 1e-3, "rate {rate}");
    }

    #[test]
    fn a_decaying_or_steady_vibration_holds() {
        assert!(run(oscillation(-0.5), 60.0).held);
        assert!(run(oscillation(0.0), 60.0).held);
    }

    #[test]
    fn slow_growth_that_does_not_double_the_amplitude_holds() {
        // 0.025 /s over the 4.5 s second half of a 10 s run: a factor 1.12.
        let check = run(oscillation(0.025), 10.0);
        assert!(check.held);
    }

    #[test]
    fn periodically_forced_bounded_vibration_holds() {
        let forced = |t: f64| 1e-9 * (1.2 + (2.0 * std::f64::consts::PI * 0.2 * t).sin());
        assert!(run(forced, 60.0).held);
    }

    #[test]
    fn growth_that_saturates_into_a_limit_cycle_fails_with_the_growth_rate() {
        let saturating = |t: f64| {
            let amplitude = (1e-5 * (0.025 * t).exp()).min(1e-3);
            amplitude * amplitude * (0.5 + 0.5 * (300.0 * t).cos())
        };
        let check = run(saturating, 600.0);
        assert!(!check.held, "{:?}", check.figures);
        let rate = check.figures["growth_rate_per_s"];
        assert!((rate - 0.025).abs() < 2e-3, "rate {rate}");
    }

    #[test]
    fn a_disturbance_switched_on_after_the_settle_time_holds() {
        let forced =
            |t: f64| if (2.0..8.0).contains(&t) { 1e-9 } else { 1e-12 } * (1.0 + (300.0 * t).cos());
        assert!(run(forced, 10.0).held);
        assert!(run(forced, 60.0).held);
    }

    #[test]
    fn a_diverged_plant_fails() {
        let check = run(|t| if t > 5.0 { f64::NAN } else { 1e-9 }, 10.0);
        assert!(!check.held);
    }

    #[test]
    fn energy_at_round_off_does_not_count() {
        let check = run(|t| 1e-30 * (t * 0.5).exp(), 20.0);
        assert!(check.held);
    }
}
