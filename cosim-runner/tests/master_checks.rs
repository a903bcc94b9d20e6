//! The verifier fed by the master: the collocated law without mismatch at h = 1e-4 meets every
//! expected check with the measured reaching time below the bound; the paper's law breaks the
//! Lyapunov decrease, as its scenario expects.

mod common;

use cosim_runner::master;
use cosim_runner::scenario::{builtin, Scenario};
use cosim_runner::verify::Check;

use common::dist;

fn scenario(name: &str, stop: f64) -> Scenario {
    let mut s = builtin::find(name).unwrap_or_else(|| panic!("built-in scenario {name}"));
    s.plant.fmu = Some(dist("FlexibleLink.fmu"));
    s.controller.fmu = Some(dist("FuzzyTSMC.fmu"));
    s.stop = stop;
    s
}

fn check<'a>(checks: &'a [Check], name: &str) -> &'a Check {
    checks
        .iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("check {name} missing"))
}

#[test]
fn collocated_law_meets_every_expected_check() {
    let s = scenario(builtin::DEFAULT_SCENARIO, 3.0);
    let output = master::run(&s, &mut |_, _| {}).expect("runs");
    let v = &output.verification;
    assert!(!v.checks.is_empty());
    for c in &v.checks {
        assert!(
            c.expected_to_hold,
            "{} is expected to hold by default",
            c.name
        );
        assert!(
            c.held,
            "{} failed: {} violations, figures {:?}",
            c.name, c.violation_count, c.figures
        );
    }
    assert!(v.unexpected_failures().is_empty());
    let reaching = check(&v.checks, "reaching_time");
    let (measured, bound) = (reaching.figures["measured"], reaching.figures["bound"]);
    eprintln!("reaching time {measured} s, bound {bound} s");
    assert!(measured.is_finite() && measured > 0.0 && measured <= bound);
}

#[test]
fn paper_law_breaks_the_lyapunov_decrease_as_expected() {
    let s = scenario("paper-bump", 2.0);
    let output = master::run(&s, &mut |_, _| {}).expect("runs");
    let decrease = check(&output.verification.checks, "lyapunov_decrease");
    assert!(!decrease.expected_to_hold);
    assert!(!decrease.held, "the paper law's V must increase somewhere");
    assert!(decrease.violation_count > 0 && !decrease.violations.is_empty());
    assert!(decrease.figures["increases"] > 0.0);
    assert!(decrease.figures.contains_key("max_v_ratio"));
}

#[test]
fn paper_law_with_the_paper_gain_diverges_with_a_finding() {
    let s = scenario("paper-bump-rho-xi-25963", 2.0);
    let output = master::run(&s, &mut |_, _| {}).expect("an expected divergence is a finding");
    let finding = output.divergence.as_deref().expect("the run stops early");
    assert!(finding.contains("fmi2Discard"), "{finding}");
    assert!(output.steps < 20_000);
}
