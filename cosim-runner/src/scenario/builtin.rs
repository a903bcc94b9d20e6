//! The built-in matrix reproducing the paper's results section (docs/model.md and
//! docs/verification.md):
//! the collocated law on {bump, sine} x {no disturbance, disturbance} x {fixed p, r; fuzzy},
//! the paper's law, the Table 2 uncertainty case, unmodelled dynamics and a sampling study.

use super::{ParameterValue, Scenario};

/// The scenario `run` uses without arguments.
pub const DEFAULT_SCENARIO: &str = "bump-disturbance-fuzzy";

/// Name of the check of `V(t_k+1) <= V(t_k)` in the verifier.
pub const LYAPUNOV_DECREASE: &str = "lyapunov_decrease";

/// The verifier's checks of the convergence claims; a diverging run is expected to fail them.
pub const CONVERGENCE_CHECKS: [&str; 4] = [
    LYAPUNOV_DECREASE,
    "finite_time_rate",
    "reaching_time",
    "sliding_time",
];

/// Link length and tip payload of the loaded arm of the paper's Table 2 (+10 % length, a
/// payload of 10 % of the link's mass).
const LOADED_LENGTH: f64 = 0.242;
const LOADED_PAYLOAD: f64 = 0.1 * 0.7597 * 0.22;

fn set(
    parameters: &mut std::collections::BTreeMap<String, ParameterValue>,
    name: &str,
    value: ParameterValue,
) {
    parameters.insert(name.to_string(), value);
}

fn number(x: f64) -> ParameterValue {
    ParameterValue::Number(x)
}

/// A collocated-law scenario on the bump or the sine, with or without the disturbance, with
/// fixed or fuzzy `p`, `r`; `N = 1`, `theta(0) = 0.01 rad`, `h = 1e-4 s`, 0..10 s.
fn collocated(sine: bool, disturbance: bool, fuzzy: bool) -> Scenario {
    let trajectory = if sine { "sine" } else { "bump" };
    let load = if disturbance {
        "disturbance"
    } else {
        "no-disturbance"
    };
    let schedule = if fuzzy { "fuzzy" } else { "fixed" };
    let mut s = Scenario::new(&format!("{trajectory}-{load}-{schedule}"));
    s.description = format!(
        "Collocated TSMC tracking the {trajectory} reference, {}, {} p and r, N = 1, \
         theta(0) = 0.01 rad, h = 1e-4 s.",
        if disturbance {
            "with the built-in disturbance profile"
        } else {
            "without disturbance"
        },
        if fuzzy { "fuzzy-scheduled" } else { "fixed" }
    );
    s.paper_claim = format!(
        "Section 4 (Results): the {}TSMC tracks the {} reference{} with finite-time reaching and a \
         decreasing Lyapunov function.",
        if fuzzy { "fuzzy " } else { "" },
        if sine { "sinusoidal" } else { "bump" },
        if disturbance {
            " despite the disturbance torque"
        } else {
            ""
        }
    );
    set(&mut s.plant.parameters, "theta_start", number(0.01));
    set(&mut s.plant.parameters, "n_modes", number(1.0));
    set(
        &mut s.plant.parameters,
        "disturbance",
        number(if disturbance { 1.0 } else { 0.0 }),
    );
    set(&mut s.controller.parameters, "law", number(0.0));
    set(
        &mut s.controller.parameters,
        "fuzzy",
        ParameterValue::Bool(fuzzy),
    );
    set(
        &mut s.controller.parameters,
        "trajectory",
        number(if sine { 1.0 } else { 0.0 }),
    );
    s
}

fn default_based(name: &str, description: &str, paper_claim: &str) -> Scenario {
    let mut s = collocated(false, true, true);
    s.name = name.to_string();
    s.description = description.to_string();
    s.paper_claim = paper_claim.to_string();
    s
}

fn paper(rho_xi: f64, diverges: bool) -> Scenario {
    let mut s = default_based(
        if diverges {
            "paper-bump-rho-xi-25963"
        } else {
            "paper-bump"
        },
        &format!(
            "The paper's two-channel law on the bump with disturbance, \
             fuzzy p and r, rho_xi = {rho_xi}."
        ),
        "Equations 9-32: V = 1/2 s^T M s decreases and reaches zero in finite time. The law \
         drives two channels of a one-input plant (erratum E12), so the proof does not apply.",
    );
    set(&mut s.controller.parameters, "law", number(1.0));
    set(&mut s.controller.parameters, "rho_xi", number(rho_xi));
    for check in CONVERGENCE_CHECKS {
        s.checks.expectations.insert(check.to_string(), false);
    }
    s.expect_divergence = diverges;
    if diverges {
        s.checks
            .expectations
            .insert("tracking_bounded".to_string(), false);
        s.description.push_str(
            " With the paper's robust gain the sampled loop diverges within a few steps: the \
             run is expected to stop with the plant discarding a step.",
        );
    }
    s
}

fn uncertainty(nominal_loaded: bool) -> Scenario {
    let (name, description) = if nominal_loaded {
        (
            "uncertainty-nominal-loaded",
            "Table 2 uncertainty: the controller's nominal model is the loaded arm (L = 0.242 m, \
             tip payload 0.1 rho L), the plant is the unloaded arm.",
        )
    } else {
        (
            "uncertainty-plant-loaded",
            "Table 2 uncertainty: the plant is the loaded arm (L = 0.242 m, tip payload \
             0.1 rho L), the controller's nominal model is the unloaded arm.",
        )
    };
    let mut s = default_based(
        name,
        description,
        "Table 2: the fuzzy TSMC keeps tracking with +10 % link length and a tip payload of \
         10 % of the link's mass.",
    );
    let (side, prefix) = if nominal_loaded {
        (&mut s.controller.parameters, "nominal.")
    } else {
        (&mut s.plant.parameters, "")
    };
    set(side, &format!("{prefix}L"), number(LOADED_LENGTH));
    set(side, &format!("{prefix}m_p"), number(LOADED_PAYLOAD));
    if !nominal_loaded {
        s.description.push_str(
            " Measured: the loop reaches the surface (0.022 s) and then loses the arm: the tip \
             vibration grows without bound and theta drifts by hundreds of radians (max |e| after \
             1 s about 650 rad). The cause is the nominal stiffness: K scales as EI / L^3, so the \
             unloaded nominal model is about 33 % too stiff, and h_hat feeds the elastic force \
             bv^T Mee^-1 K q forward with that K. With only the nominal EI scaled to match \
             (scenarios/uncertainty-plant-loaded-stiffness-matched.json) every check holds. The \
             decrease, rate and tracking checks are expected to fail. The paper's Table 2 claim \
             does not hold for this direction of the mismatch.",
        );
        for check in [
            LYAPUNOV_DECREASE,
            "finite_time_rate",
            "tracking_bounded",
            "vibration_decay",
        ] {
            s.checks.expectations.insert(check.to_string(), false);
        }
    }
    s
}

fn unmodelled(n_modes: u8) -> Scenario {
    let mut s = default_based(
        &format!("unmodelled-n{n_modes}"),
        &format!(
            "Unmodelled dynamics: the plant has N = {n_modes} modes, the controller's nominal \
             model N = 1."
        ),
        "Section 4 (Results): robustness to the neglected higher modes of the link.",
    );
    set(
        &mut s.plant.parameters,
        "n_modes",
        number(f64::from(n_modes)),
    );
    set(&mut s.controller.parameters, "nominal.n_modes", number(1.0));
    s
}

fn sampling(step: f64, label: &str) -> Scenario {
    let mut s = default_based(
        &format!("sampling-h{label}"),
        &format!("Sampling study: the default scenario with communication step h = {step} s."),
        "The paper's continuous-time analysis; with the default gains V \
         decreases at every sample outside |s| <= eps_s only for h = 1e-4 s.",
    );
    s.step = step;
    // k_b h / phi_b = 3 at h = 1e-3 exceeds the discrete stability limit 2 (docs/verification.md,
    // section 'Sampling effects'); at h = 5e-4 it is 1.5 and the decrease was measured to hold at
    // every sample.
    if step >= 1e-3 {
        for check in [LYAPUNOV_DECREASE, "finite_time_rate"] {
            s.checks.expectations.insert(check.to_string(), false);
        }
    }
    s
}

/// The horizon of the long runs \[s\]: long enough for an instability of the elastic modes
/// of a few hundredths per second to grow by orders of magnitude.
pub const LONG_HORIZON: f64 = 600.0;

/// The output interval of the long runs \[s\]: 60 001 rows for 600 s; the checks still see
/// every communication point.
pub const LONG_OUTPUT_INTERVAL: f64 = 0.01;

/// The scenario `s` with the tip-rate law (law 2) instead of its own, named
/// `tip-rate-<name>`. Every check is expected to hold: the tip-rate law damps the elastic
/// modes, covers the uncertainty box with its robust gain and limits its reaching term for the
/// sample time.
fn tip_rate(mut s: Scenario) -> Scenario {
    s.name = format!("tip-rate-{}", s.name);
    s.description = format!(
        "Tip-rate law (law 2: s = e_dot + lambda S_p(e) + gamma w_dot, robust over the \
         uncertainty box, reaching term limited for h) instead of the collocated law. {}",
        s.description
            .split(" Measured:")
            .next()
            .unwrap_or_default()
            .replace("Collocated TSMC tracking", "Tracking")
    );
    set(&mut s.controller.parameters, "law", number(2.0));
    s.checks.expectations.clear();
    // Rows every millisecond keep `verify`'s output small; every check sees every point.
    s.output_interval = Some(TIP_RATE_OUTPUT_INTERVAL);
    s
}

/// The output interval of the tip-rate scenarios \[s\].
pub const TIP_RATE_OUTPUT_INTERVAL: f64 = 1e-3;

/// The scenario `s` run for [`LONG_HORIZON`] seconds, rows every [`LONG_OUTPUT_INTERVAL`],
/// named `<name>-600s`; `fails` lists the checks measured to fail, with the finding appended
/// to the description.
fn long(mut s: Scenario, fails: &[&str], finding: &str) -> Scenario {
    s.name = format!("{}-600s", s.name);
    s.stop = LONG_HORIZON;
    s.output_interval = Some(LONG_OUTPUT_INTERVAL);
    s.description = format!(
        "{} Run for {LONG_HORIZON} s (rows every {LONG_OUTPUT_INTERVAL} s, every check at every \
         communication point).{}{finding}",
        s.description.split(" Measured:").next().unwrap_or_default(),
        if finding.is_empty() { "" } else { " " }
    );
    for check in fails {
        s.checks.expectations.insert((*check).to_string(), false);
    }
    s
}

/// The scenario `s` at communication step `step`, labelled `-h<label>`.
fn at_step(mut s: Scenario, step: f64, label: &str) -> Scenario {
    s.name = format!("{}-h{label}", s.name);
    s.step = step;
    s.description = s
        .description
        .replace("h = 1e-4 s", &format!("h = {step} s"));
    s
}

/// The tip-rate law's matrix: the collocated matrix's ten-second runs, the Table 2 cases in
/// both directions, unmodelled modes, the 1 kHz sample rate, and long runs at both steps.
fn tip_rate_matrix() -> Vec<Scenario> {
    let mut all = Vec::new();
    for sine in [false, true] {
        for disturbance in [false, true] {
            for fuzzy in [false, true] {
                all.push(tip_rate(collocated(sine, disturbance, fuzzy)));
            }
        }
    }
    all.push(tip_rate(uncertainty(true)));
    all.push(tip_rate(uncertainty(false)));
    all.push(tip_rate(unmodelled(2)));
    all.push(tip_rate(unmodelled(4)));
    let default = || tip_rate(collocated(false, true, true));
    all.push(at_step(default(), 1e-3, "1e-3"));
    all.push(long(default(), &[], ""));
    all.push(long(at_step(default(), 1e-3, "1e-3"), &[], ""));
    all.push(long(tip_rate(uncertainty(false)), &[], ""));
    all.push(long(tip_rate(uncertainty(true)), &[], ""));
    all
}

/// Long runs of the collocated and the paper's law: what a ten-second run cannot show.
fn long_matrix() -> Vec<Scenario> {
    vec![
        long(
            collocated(false, true, true),
            &[LYAPUNOV_DECREASE, "finite_time_rate", "vibration_decay"],
            "Measured: the ten-second verdicts do not hold. Once the hub is pinned to the \
             sliding surface the elastic mode is internal dynamics the law does not damp, and \
             the sampling makes it unstable: from t = 8.5 s the tip vibration grows at 0.0252 \
             /s (`cosim-runner stability` predicts 0.0263 /s for the linearised loop) until it \
             settles near 4 mm at about 360 s; V then rises at about a million samples.",
        ),
        long(
            sampling(1e-3, "1e-3"),
            &[LYAPUNOV_DECREASE, "finite_time_rate"],
            "Measured: s chatters across the band as at 10 s (k_b h / phi_b = 3), but the \
             elastic energy stays bounded.",
        ),
        long(
            paper(0.0, false),
            &[],
            "Measured: s2 does not converge, but the tip does not keep vibrating: its start-up \
             peak of 0.27 mm (t = 0.016 s) decays below 2e-13 m by t = 10 s.",
        ),
        {
            let mut s = long(
                at_step(paper(0.0, false), 1e-3, "1e-3"),
                &["tracking_bounded", "vibration_decay"],
                "Measured: at 1 kHz the paper's law loses the arm: the vibration grows at about \
                 2.3 /s from t = 84 s until the torque is no longer a finite number (t = 225 s), \
                 where the run is expected to stop.",
            );
            s.expect_divergence = true;
            s
        },
        long(
            uncertainty(true),
            &[],
            "Measured: with a nominal model softer than the plant the vibration decays below \
             the round-off floor.",
        ),
    ]
}

/// Every built-in scenario, the default first among the collocated ones.
pub fn matrix() -> Vec<Scenario> {
    let mut all = Vec::new();
    for sine in [false, true] {
        for disturbance in [false, true] {
            for fuzzy in [false, true] {
                all.push(collocated(sine, disturbance, fuzzy));
            }
        }
    }
    all.push(paper(0.0, false));
    all.push(paper(25963.0, true));
    all.push(uncertainty(true));
    all.push(uncertainty(false));
    all.push(unmodelled(2));
    all.push(unmodelled(4));
    all.push(sampling(1e-4, "1e-4"));
    all.push(sampling(5e-4, "5e-4"));
    all.push(sampling(1e-3, "1e-3"));
    all.extend(long_matrix());
    all.extend(tip_rate_matrix());
    all
}

/// The built-in scenario called `name`.
pub fn find(name: &str) -> Option<Scenario> {
    matrix().into_iter().find(|s| s.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_the_default_exists() {
        let all = matrix();
        let mut names: Vec<&str> = all.iter().map(|s| s.name.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), all.len());
        assert_eq!(all.len(), 39);
        let default = find(DEFAULT_SCENARIO).unwrap();
        assert_eq!(default.step, 1e-4);
        assert_eq!(default.stop, 10.0);
        assert_eq!(
            default.plant.parameters["disturbance"],
            ParameterValue::Number(1.0)
        );
        assert!(all.iter().all(|s| s.validate().is_ok()));
    }

    #[test]
    fn every_scenario_round_trips_through_json() {
        for s in matrix() {
            let text = serde_json::to_string_pretty(&s).unwrap();
            let back = Scenario::from_json(&text, std::path::Path::new("x.json")).unwrap();
            assert_eq!(back, s);
        }
    }
}
