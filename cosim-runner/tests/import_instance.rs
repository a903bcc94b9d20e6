//! End-to-end tests of the importer against a C fixture FMU
//! (`tests/fixtures/counter_fmu.c`) compiled with the system C compiler and
//! packed as an `.fmu` here: loading, instantiation, the call sequence,
//! state save/restore, logging through the variadic shim, error handling and
//! clean-up.

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use cosim_runner::import::binding::BindingError;
use cosim_runner::import::{
    BaseType, Causality, FmiError, Fmu, FmuError, InstanceOptions, LogEcho, OpenOptions, Status,
    StepResult,
};
use fmi2_sys::fmi2Status;
use zip::write::SimpleFileOptions;

const GUID: &str = "{c0a7e2b4-counter-fixture-0001}";
const VR_COUNTER: u32 = 0;
const VR_X: u32 = 1;
const VR_U: u32 = 2;
const VR_K: u32 = 3;
const VR_MODE: u32 = 4;
const VR_LABEL: u32 = 5;
const VR_FLAG: u32 = 6;
const VR_RESOURCES: u32 = 7;
const VR_TRACE: u32 = 8;

fn model_description(guid: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Counter" guid="{guid}"
    generationTool="cosim-runner tests" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="counter" canHandleVariableCommunicationStepSize="true"
      canGetAndSetFMUstate="true" canSerializeFMUstate="true"/>
  <LogCategories>
    <Category name="logAll"/>
    <Category name="logError"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="counter" valueReference="0" causality="output" variability="discrete" initial="exact"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="1" causality="output" initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="2" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="3" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="4" causality="input" variability="discrete"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="5" causality="parameter" variability="fixed"><String start="hello"/></ScalarVariable>
    <ScalarVariable name="flag" valueReference="6" causality="parameter" variability="tunable"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="resources" valueReference="7" causality="calculatedParameter" variability="fixed"><String/></ScalarVariable>
    <ScalarVariable name="traceFile" valueReference="8" causality="parameter" variability="fixed"><String start=""/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies="3"/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
"#
    )
}

/// Compiles the fixture and packs it as `<dir>/<file_name>`.
fn build_fixture(dir: &Path, file_name: &str, guid: &str, defines: &[&str]) -> PathBuf {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/counter_fmu.c");
    let library = dir.join(format!("{file_name}.so"));
    let compiler = std::env::var("CC").unwrap_or_else(|_| "gcc".into());
    let status = Command::new(compiler)
        .args(["-shared", "-fPIC", "-fvisibility=hidden", "-O1", "-o"])
        .arg(&library)
        .arg(&source)
        .args(defines.iter().map(|d| format!("-D{d}")))
        .status()
        .expect("run the C compiler");
    assert!(status.success(), "compiling {} failed", source.display());

    let path = dir.join(file_name);
    let mut zip = zip::ZipWriter::new(fs::File::create(&path).expect("create fmu"));
    let options = SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all(model_description(guid).as_bytes()).unwrap();
    zip.add_directory("binaries/linux64/", options).unwrap();
    zip.start_file("binaries/linux64/counter.so", options)
        .unwrap();
    zip.write_all(&fs::read(&library).unwrap()).unwrap();
    zip.start_file("resources/data.txt", options).unwrap();
    zip.write_all(b"resource file\n").unwrap();
    zip.finish().unwrap();
    path
}

struct Setup {
    _work: tempfile::TempDir,
    fmu_path: PathBuf,
    /// Parent of the extraction folders; its name contains a space.
    extract_parent: PathBuf,
    trace: PathBuf,
}

fn setup(guid: &str, defines: &[&str]) -> Setup {
    let work = tempfile::tempdir().unwrap();
    let fmu_path = build_fixture(work.path(), "Counter.fmu", guid, defines);
    let extract_parent = work.path().join("extract here");
    fs::create_dir(&extract_parent).unwrap();
    let trace = work.path().join("trace.txt");
    Setup {
        fmu_path,
        extract_parent,
        trace,
        _work: work,
    }
}

impl Setup {
    fn open(&self) -> Result<Fmu, FmuError> {
        let options = OpenOptions {
            temp_parent: Some(self.extract_parent.clone()),
            ..OpenOptions::default()
        };
        Fmu::open_with(&self.fmu_path, &options)
    }

    fn extract_parent_is_empty(&self) -> bool {
        fs::read_dir(&self.extract_parent).unwrap().next().is_none()
    }

    fn trace_lines(&self) -> Vec<String> {
        fs::read_to_string(&self.trace)
            .unwrap_or_default()
            .lines()
            .map(str::to_owned)
            .collect()
    }
}

fn quiet() -> InstanceOptions {
    InstanceOptions {
        echo: LogEcho::Off,
        ..InstanceOptions::default()
    }
}

fn percent_decode(text: &str) -> String {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).unwrap();
            out.push(u8::from_str_radix(hex, 16).unwrap());
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).unwrap()
}

#[test]
fn full_call_sequence_with_state_save_and_restore() {
    let s = setup(GUID, &[]);
    let fmu = s.open().expect("open the fixture FMU");
    let md = fmu.model_description();
    assert_eq!(md.model_name, "Counter");
    assert_eq!(md.guid, GUID);
    let x = fmu.variable("x").expect("x is declared");
    assert_eq!(
        (x.value_reference, x.base_type, x.causality),
        (VR_X, BaseType::Real, Causality::Output)
    );
    assert!(fmu.variable("nope").is_none());

    let mut inst = fmu
        .instantiate("counter one", &quiet())
        .expect("instantiate");
    assert_eq!(inst.name(), "counter one");
    inst.set_string(&[VR_TRACE], &[s.trace.to_str().unwrap()])
        .unwrap();

    // The logger shim formatted the printf-style arguments of fmi2Instantiate.
    let first = &inst.log_lines()[0];
    assert_eq!(first.instance, "counter one");
    assert_eq!(first.status, Status::Known(fmi2Status::fmi2OK));
    assert_eq!(first.category, "logAll");
    assert!(
        first
            .message
            .starts_with("instantiated \"counter one\" (9 variables) with resources at file:///"),
        "{}",
        first.message
    );

    // The resource URI is a percent-encoded file URI of the extracted folder.
    let uri = inst.get_string(&[VR_RESOURCES]).unwrap().remove(0);
    assert_eq!(uri, fmu.resource_uri());
    assert!(
        uri.starts_with("file:///") && uri.contains("extract%20here"),
        "{uri}"
    );
    let resources = PathBuf::from(percent_decode(&uri["file://".len()..]));
    assert!(
        resources.join("data.txt").is_file(),
        "{}",
        resources.display()
    );

    inst.setup_experiment(None, 0.0, Some(1.0)).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.set_real(&[VR_K, VR_U], &[2.0, 0.5]).unwrap();
    inst.set_boolean(&[VR_FLAG], &[true]).unwrap();
    inst.exit_initialization_mode().unwrap();
    let mut flag = [false];
    inst.get_boolean(&[VR_FLAG], &mut flag).unwrap();
    assert_eq!(flag, [true]);

    let h = 0.1;
    let mut saved = None;
    let mut x_at = Vec::new();
    for k in 0..10 {
        if k == 5 {
            saved = Some(inst.get_fmu_state().unwrap());
        }
        assert_eq!(
            inst.do_step(k as f64 * h, h, false).unwrap(),
            StepResult::Ok
        );
        let mut x = [0.0];
        inst.get_real(&[VR_X], &mut x).unwrap();
        x_at.push(x[0]);
    }
    let mut counter = [0];
    inst.get_integer(&[VR_COUNTER], &mut counter).unwrap();
    assert_eq!(counter, [10]);
    assert!((x_at[9] - 1.0).abs() < 1e-12, "x = {}", x_at[9]);

    // Restore the state saved before step 5 and replay: identical values.
    let saved = saved.unwrap();
    inst.set_fmu_state(&saved).unwrap();
    for (k, expected) in x_at.iter().enumerate().skip(5) {
        inst.do_step(k as f64 * h, h, false).unwrap();
        let mut x = [0.0];
        inst.get_real(&[VR_X], &mut x).unwrap();
        assert_eq!(x[0].to_bits(), expected.to_bits());
    }

    // Serialize and restore through bytes.
    let bytes = inst.serialize_fmu_state(&saved).unwrap();
    let restored = inst.deserialize_fmu_state(&bytes).unwrap();
    inst.set_fmu_state(&restored).unwrap();
    inst.get_integer(&[VR_COUNTER], &mut counter).unwrap();
    assert_eq!(counter, [5]);

    // Reuse a state's memory.
    let mut reused = restored;
    inst.do_step(0.5, h, false).unwrap();
    inst.update_fmu_state(&mut reused).unwrap();
    inst.free_fmu_state(reused).unwrap();
    drop(saved);

    drop(inst);
    // Terminate before FreeInstance, both states freed exactly once.
    let trace = s.trace_lines();
    let free_states = trace.iter().filter(|l| l.starts_with("freeState")).count();
    assert_eq!(free_states, 2, "{trace:?}");
    let rest: Vec<&String> = trace
        .iter()
        .filter(|l| !l.starts_with("freeState"))
        .collect();
    assert_eq!(rest, ["terminate counter one", "freeInstance counter one"]);

    drop(fmu);
    assert!(s.extract_parent_is_empty(), "temporary folder left behind");
}

#[test]
fn fmi2_error_is_reported_with_log_and_blocks_terminate() {
    let s = setup(GUID, &[]);
    let fmu = s.open().unwrap();
    let mut inst = fmu.instantiate("failing", &quiet()).unwrap();
    inst.set_string(&[VR_TRACE], &[s.trace.to_str().unwrap()])
        .unwrap();
    inst.setup_experiment(Some(1e-6), 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst.set_integer(&[VR_MODE], &[1]).unwrap();

    let err = inst.do_step(0.0, 0.1, true).unwrap_err();
    assert_eq!(err.function(), "fmi2DoStep");
    assert_eq!(err.status(), Some(Status::Known(fmi2Status::fmi2Error)));
    let messages: Vec<&str> = err.log().iter().map(|l| l.message.as_str()).collect();
    assert!(
        messages.contains(&"step at t=0 failed on request (mode=1)"),
        "{messages:?}"
    );
    // A '%' passed as data arrives verbatim, not re-interpreted.
    assert!(
        messages.contains(&"100% sure: %d%s stays data"),
        "{messages:?}"
    );
    let text = err.to_string();
    assert!(
        text.contains("fmi2DoStep") && text.contains("fmi2Error") && text.contains("failing"),
        "{text}"
    );
    assert!(inst.is_errored());

    // After fmi2Error only Reset / SetFMUstate may follow.
    let refused = inst.get_real(&[VR_X], &mut [0.0]).unwrap_err();
    assert!(
        matches!(
            refused,
            FmiError::Refused {
                function: "fmi2GetReal",
                ..
            }
        ),
        "{refused}"
    );
    // The state is refused before the lengths are looked at.
    for refused in [
        inst.get_real(&[VR_X], &mut []).unwrap_err(),
        inst.set_real(&[VR_X], &[]).unwrap_err(),
    ] {
        let text = refused.to_string();
        assert!(
            text.contains("an earlier call returned fmi2Error") && !text.contains("values"),
            "{text}"
        );
    }
    assert!(inst.terminate().is_err());
    inst.reset().unwrap();
    assert!(!inst.is_errored());
    inst.set_integer(&[VR_MODE], &[0]).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst.do_step(0.0, 0.1, false).unwrap();

    // A second error, then drop: FreeInstance without Terminate.
    assert!(inst.do_step(0.1, -1.0, false).is_err());
    drop(inst);
    assert_eq!(s.trace_lines(), ["freeInstance failing"]);
    drop(fmu);
    assert!(s.extract_parent_is_empty());
}

#[test]
fn discard_reports_terminated_and_last_successful_time() {
    let s = setup(GUID, &[]);
    let fmu = s.open().unwrap();
    let mut inst = fmu.instantiate("discarding", &quiet()).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst.do_step(0.0, 0.25, false).unwrap();
    inst.set_integer(&[VR_MODE], &[2]).unwrap();
    let result = inst.do_step(0.25, 0.25, false).unwrap();
    assert_eq!(
        result,
        StepResult::Discard {
            terminated: true,
            last_successful_time: 0.25
        }
    );
    assert!(!inst.is_errored());
}

#[test]
fn long_messages_and_percent_signs_reach_the_log_sink_intact() {
    let s = setup(GUID, &[]);
    let fmu = s.open().unwrap();
    let options = InstanceOptions {
        log_capacity: 4,
        ..quiet()
    };
    let mut inst = fmu.instantiate("chatty", &options).unwrap();
    let label: String = "ab%d%s%%-".repeat(1200);
    inst.set_string(&[VR_LABEL], &[label.as_str()]).unwrap();
    let last = inst.log_lines().pop().unwrap();
    assert_eq!(
        last.message,
        format!("label set to \"{label}\" ({} bytes)", label.len())
    );
    assert_eq!(inst.get_string(&[VR_LABEL]).unwrap(), [label.as_str()]);

    // The sink keeps only the last `log_capacity` lines.
    inst.set_debug_logging(true, &["logAll"]).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    for k in 0..10 {
        inst.do_step(f64::from(k), 1.0, false).unwrap();
    }
    let lines = inst.take_log_lines();
    assert_eq!(lines.len(), 4);
    assert_eq!(lines[3].message, "step 10 done, x=0");
    assert!(inst.log_lines().is_empty());
}

#[test]
fn unknown_log_category_is_an_fmu_error() {
    let s = setup(GUID, &[]);
    let fmu = s.open().unwrap();
    let mut inst = fmu.instantiate("logging", &quiet()).unwrap();
    let err = inst
        .set_debug_logging(true, &["noSuchCategory"])
        .unwrap_err();
    assert_eq!(err.status(), Some(Status::Known(fmi2Status::fmi2Error)));
    assert!(
        err.to_string()
            .contains("unknown log category \"noSuchCategory\""),
        "{err}"
    );
}

#[test]
fn wrong_slice_lengths_and_foreign_states_are_refused_without_calling() {
    let s = setup(GUID, &[]);
    let fmu = s.open().unwrap();
    let mut a = fmu.instantiate("a", &quiet()).unwrap();
    let mut b = fmu.instantiate("b", &quiet()).unwrap();
    let err = a.set_real(&[VR_U, VR_K], &[1.0]).unwrap_err();
    assert!(
        matches!(
            err,
            FmiError::Refused {
                function: "fmi2SetReal",
                ..
            }
        ),
        "{err}"
    );
    assert_eq!(
        err.to_string(),
        "fmi2SetReal of instance \"a\" was not called: 2 value references but 1 values"
    );
    let err = a.get_real(&[VR_X], &mut [0.0, 0.0]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "fmi2GetReal of instance \"a\" was not called: 1 value references but 2 values"
    );
    let state = b.get_fmu_state().unwrap();
    let err = a.set_fmu_state(&state).unwrap_err();
    assert!(
        matches!(
            err,
            FmiError::Refused {
                function: "fmi2SetFMUstate",
                ..
            }
        ),
        "{err}"
    );
    assert!(!a.is_errored());
    b.set_fmu_state(&state).unwrap();
}

#[test]
fn deserializing_garbage_is_an_error_naming_the_function() {
    let s = setup(GUID, &[]);
    let fmu = s.open().unwrap();
    let mut inst = fmu.instantiate("bytes", &quiet()).unwrap();
    let err = inst.deserialize_fmu_state(b"not a state").unwrap_err();
    assert_eq!(err.function(), "fmi2DeSerializeFMUstate");
    assert_eq!(err.status(), Some(Status::Known(fmi2Status::fmi2Error)));
    assert!(err.to_string().contains("wrong header"), "{err}");
}

#[test]
fn missing_symbol_is_named_and_nothing_is_left_behind() {
    let s = setup(GUID, &["OMIT_CANCEL_STEP"]);
    let err = s.open().unwrap_err();
    match &err {
        FmuError::Binding {
            source: BindingError::MissingSymbols { missing, .. },
            ..
        } => assert_eq!(missing, &["fmi2CancelStep"]),
        other => panic!("unexpected error: {other}"),
    }
    assert!(
        err.to_string().contains("does not export fmi2CancelStep"),
        "{err}"
    );
    assert!(s.extract_parent_is_empty());
}

#[test]
fn guid_mismatch_fails_instantiation_with_the_fmu_log() {
    let s = setup("{another-guid}", &[]);
    let fmu = s.open().unwrap();
    let err = fmu.instantiate("wrong", &quiet()).unwrap_err();
    assert!(matches!(err, FmiError::InstantiateFailed { .. }), "{err}");
    assert!(
        err.log()[0]
            .message
            .starts_with("GUID mismatch: got {another-guid}"),
        "{err}"
    );
    drop(fmu);
    assert!(s.extract_parent_is_empty());
}

#[test]
fn instances_keep_the_fmu_alive_and_run_independently() {
    let s = setup(GUID, &[]);
    let fmu = s.open().unwrap();
    let mut a = fmu.instantiate("a", &quiet()).unwrap();
    let mut b = fmu.instantiate("b", &quiet()).unwrap();
    drop(fmu);
    for inst in [&mut a, &mut b] {
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
    }
    a.set_real(&[VR_U], &[1.0]).unwrap();
    b.set_real(&[VR_U], &[-3.0]).unwrap();
    let handle = std::thread::spawn(move || {
        for k in 0..100 {
            b.do_step(f64::from(k) * 0.01, 0.01, true).unwrap();
        }
        let mut x = [0.0];
        b.get_real(&[VR_X], &mut x).unwrap();
        x[0]
    });
    for k in 0..100 {
        a.do_step(f64::from(k) * 0.01, 0.01, true).unwrap();
    }
    let mut xa = [0.0];
    a.get_real(&[VR_X], &mut xa).unwrap();
    let xb = handle.join().unwrap();
    assert!(
        (xa[0] - 1.0).abs() < 1e-9 && (xb + 3.0).abs() < 1e-9,
        "{xa:?} {xb}"
    );
    assert!(!s.extract_parent_is_empty());
    drop(a);
    assert!(
        s.extract_parent_is_empty(),
        "the last instance frees the FMU"
    );
}
