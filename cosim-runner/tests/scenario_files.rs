//! The example scenario files in `cosim-runner/scenarios/` load, run, and end as they say: no
//! check behaves other than expected. The two uncertainty experiments hold the figures the
//! README's findings quote.

mod common;

use std::path::{Path, PathBuf};

use cosim_runner::master::{self, RunOutput};
use cosim_runner::scenario::Scenario;

use common::dist;

fn scenario_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios")
}

fn run(file: &Path) -> RunOutput {
    let mut s = Scenario::from_file(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    s.plant.fmu = Some(dist("FlexibleLink.fmu"));
    s.controller.fmu = Some(dist("FuzzyTSMC.fmu"));
    master::run(&s, &mut |_, _| {}).unwrap_or_else(|e| panic!("{}: {e}", file.display()))
}

fn held(output: &RunOutput, name: &str) -> bool {
    let check = output.verification.checks.iter().find(|c| c.name == name);
    check.unwrap_or_else(|| panic!("check {name} missing")).held
}

#[test]
fn every_example_scenario_ends_as_it_expects() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(scenario_dir())
        .expect("scenarios/ is readable")
        .map(|entry| entry.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    assert!(files.len() >= 5, "{files:?}");
    for file in &files {
        let output = run(file);
        let v = &output.verification;
        let names = |checks: Vec<&cosim_runner::verify::Check>| -> Vec<String> {
            checks.iter().map(|c| c.name.clone()).collect()
        };
        assert!(
            v.unexpected_failures().is_empty(),
            "{}: {:?}",
            file.display(),
            names(v.unexpected_failures())
        );
        assert!(
            v.unexpected_passes().is_empty(),
            "{}: {:?}",
            file.display(),
            names(v.unexpected_passes())
        );
    }
}

/// README, "Findings": with the nominal stiffness matched to the loaded plant, and everything
/// else still wrong, the loop tracks; the longer link alone already loses it.
#[test]
fn the_loaded_plant_diverges_through_the_nominal_stiffness() {
    let matched = run(&scenario_dir().join("uncertainty-plant-loaded-stiffness-matched.json"));
    assert!(matched.verification.checks.iter().all(|c| c.held));
    let e = matched.verification.figures["max_abs_e_after_settle"];
    assert!(e < 1e-5, "max |e| after settle {e}");

    let longer = run(&scenario_dir().join("uncertainty-plant-longer.json"));
    assert!(!held(&longer, "tracking_bounded"));
    let e = longer.verification.figures["max_abs_e_after_settle"];
    assert!((0.1..1.0).contains(&e), "max |e| after settle {e}");
}
