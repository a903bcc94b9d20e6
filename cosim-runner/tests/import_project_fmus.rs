//! The importer against this project's own model descriptions (always in
//! the repository) and FMUs (`dist/*.fmu`, present after `make fmus`; the
//! FMU runs are skipped with a note when they have not been built yet).

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use cosim_runner::import::{
    BaseType, Causality, Fmu, InstanceOptions, LogEcho, ModelDescription, StepResult,
};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[test]
fn project_model_descriptions_parse() {
    for (file, identifier) in [
        ("modelDescription/FlexibleLink.xml", "FlexibleLink"),
        ("modelDescription/FuzzyTSMC.xml", "FuzzyTSMC"),
    ] {
        let path = workspace().join(file);
        let text = std::fs::read_to_string(&path).expect("model description in the repository");
        let md = ModelDescription::parse(&text, file).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(md.fmi_version, "2.0");
        let cs = md.co_simulation.as_ref().expect("a CoSimulation element");
        assert_eq!(cs.model_identifier, identifier);
        assert!(!md.model_variables.is_empty());
        assert!(!md.model_structure.outputs.is_empty());
        for unknown in &md.model_structure.outputs {
            let var = &md.model_variables[unknown.index - 1];
            assert_eq!(var.causality, Causality::Output, "{file}: {}", var.name);
        }
    }
}

/// Runs a few steps with default parameters, saving and restoring a state.
fn short_run(path: &Path) {
    let fmu = Fmu::open(path).unwrap_or_else(|e| panic!("{e}"));
    let md = fmu.model_description().clone();
    let experiment = md.default_experiment.unwrap_or_default();
    let start = experiment.start_time.unwrap_or(0.0);
    let h = experiment.step_size.unwrap_or(1e-3);
    let outputs: Vec<u32> = md
        .model_variables
        .iter()
        .filter(|v| v.causality == Causality::Output && v.kind.base_type() == BaseType::Real)
        .map(|v| v.value_reference)
        .collect();
    let mut values = vec![0.0; outputs.len()];

    let options = InstanceOptions {
        echo: LogEcho::Warnings,
        ..InstanceOptions::default()
    };
    let mut inst = fmu
        .instantiate("short-run", &options)
        .unwrap_or_else(|e| panic!("{e}"));
    inst.setup_experiment(experiment.tolerance, start, None)
        .unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    let state = md
        .co_simulation
        .as_ref()
        .is_some_and(|cs| cs.can_get_and_set_fmu_state)
        .then(|| inst.get_fmu_state().unwrap());
    let mut first_run = Vec::new();
    for k in 0..20 {
        let result = inst.do_step(start + f64::from(k) * h, h, false).unwrap();
        assert_eq!(result, StepResult::Ok, "{}", path.display());
        inst.get_real(&outputs, &mut values).unwrap();
        assert!(values.iter().all(|v| v.is_finite()), "{values:?}");
        first_run.push(values.clone());
    }
    if let Some(state) = state {
        inst.set_fmu_state(&state).unwrap();
        for (k, expected) in first_run.iter().enumerate() {
            let k = u32::try_from(k).unwrap();
            inst.do_step(start + f64::from(k) * h, h, false).unwrap();
            inst.get_real(&outputs, &mut values).unwrap();
            assert_eq!(&values, expected, "replay after fmi2SetFMUstate differs");
        }
    }
    inst.terminate().unwrap();
    let dir = fmu.extracted_dir().to_path_buf();
    drop(inst);
    drop(fmu);
    assert!(!dir.exists(), "{} left behind", dir.display());
}

#[test]
fn project_fmus_load_and_run_when_built() {
    for name in ["FlexibleLink.fmu", "FuzzyTSMC.fmu"] {
        let path = workspace().join("dist").join(name);
        if path.exists() {
            short_run(&path);
        } else {
            eprintln!("skipping {}: not built yet (make fmus)", path.display());
        }
    }
}
