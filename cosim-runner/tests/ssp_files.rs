//! SSP 1.0 archives: `export-ssp` of the default scenario and `run` of the archive reproduce
//! the scenario's `results.csv` byte for byte; a general system survives the round trip; bad
//! archives (a missing component, a dangling connection, a parameter binding to an unknown
//! variable, path escapes) are refused with one line naming the culprit and a non-zero exit.

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

mod common;
mod fixture_fmus;

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;

fn run_ok(args: &[&str]) -> String {
    let (stdout, stderr, code) = common::cosim_runner(args);
    assert_eq!(code, Some(0), "{args:?}\n{stdout}\n{stderr}");
    stdout
}

fn refused(args: &[&str]) -> String {
    let (stdout, stderr, code) = common::cosim_runner(args);
    assert!(matches!(code, Some(c) if c != 0), "{args:?} ran: {stdout}");
    assert_eq!(stderr.lines().count(), 1, "one line: {stderr}");
    stderr
}

fn s(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn the_default_scenario_round_trips_through_ssp_bit_for_bit() {
    common::dist("FlexibleLink.fmu");
    let dir = tempfile::tempdir().unwrap();
    let ssp = dir.path().join("default.ssp");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let runner = |args: &[&str]| {
        let output = std::process::Command::new(env!("CARGO_BIN_EXE_cosim-runner"))
            .current_dir(&root)
            .args(args)
            .output()
            .unwrap();
        assert!(
            output.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&output.stderr)
        );
        String::from_utf8_lossy(&output.stdout).into_owned()
    };
    runner(&["export-ssp", "bump-disturbance-fuzzy", "--out", s(&ssp)]);
    let (direct, via_ssp) = (dir.path().join("direct"), dir.path().join("ssp"));
    // The whole default scenario, 0..10 s at 1e-4 s.
    runner(&["run", "--out", s(&direct)]);
    runner(&["run", s(&ssp), "--out", s(&via_ssp)]);
    let a = fs::read(direct.join("results.csv")).unwrap();
    let b = fs::read(via_ssp.join("results.csv")).unwrap();
    assert_eq!(a.iter().filter(|&&c| c == b'\n').count(), 1 + 100_001);
    assert!(a == b, "results.csv differ");
    let checks = |dir: &Path| {
        let json: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(dir.join("verification.json")).unwrap())
                .unwrap();
        (json["checks"].clone(), json["figures"].clone())
    };
    assert_eq!(checks(&direct), checks(&via_ssp));
    // The archive: the structure, the parameter file and both FMUs.
    let mut zip = zip::ZipArchive::new(fs::File::open(&ssp).unwrap()).unwrap();
    let names: Vec<String> = zip.file_names().map(|n| n.unwrap().into_owned()).collect();
    for name in [
        "SystemStructure.ssd",
        "resources/parameters.ssv",
        "resources/plant.fmu",
        "resources/controller.fmu",
    ] {
        assert!(names.iter().any(|n| n == name), "{name} in {names:?}");
    }
    let mut ssd = String::new();
    std::io::Read::read_to_string(&mut zip.by_name("SystemStructure.ssd").unwrap(), &mut ssd)
        .unwrap();
    assert!(ssd.contains(r#"<ssd:Connection startElement="controller" startConnector="u" endElement="plant" endConnector="u"/>"#), "{ssd}");
}

#[test]
fn a_general_system_round_trips_through_ssp() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = fixture_fmus::dahlquist(dir.path());
    let system = format!(
        r#"{{"name": "loop", "instances": [
            {{"name": "a", "fmu": "{f}", "parameters": {{"k": 0.5, "hold": false, "gain_index": 1}}}},
            {{"name": "b", "fmu": "{f}", "parameters": {{"x0": -1}}}}],
          "connections": [["a.x", "b.u"], ["b.x", "a.u"], ["a.positive", "b.hold"]],
          "stop": 3, "step": 0.01, "coupling": "jacobi", "record": ["a.u"]}}"#,
        f = fmu.display()
    );
    let json = dir.path().join("loop.json");
    fs::write(&json, system).unwrap();
    let ssp = dir.path().join("loop.ssp");
    run_ok(&["export-ssp", s(&json), "--out", s(&ssp)]);
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    run_ok(&["run", "--config", s(&json), "--out", s(&a)]);
    let stdout = run_ok(&["run", s(&ssp), "--out", s(&b)]);
    assert!(stdout.contains("loop: 300 steps"), "{stdout}");
    let csv = fs::read_to_string(a.join("results.csv")).unwrap();
    assert!(
        csv.starts_with("time,a.x,a.steps,a.positive,b.x,b.steps,b.positive,a.u\n"),
        "{csv}"
    );
    assert_eq!(csv, fs::read_to_string(b.join("results.csv")).unwrap());
}

/// An SSP archive of `ssd` with `entries` (name, bytes).
fn archive(dir: &Path, name: &str, ssd: &str, entries: &[(&str, Vec<u8>)]) -> PathBuf {
    let path = dir.join(name);
    let mut zip = zip::ZipWriter::new(fs::File::create(&path).unwrap());
    let options = SimpleFileOptions::default();
    zip.start_file("SystemStructure.ssd", options).unwrap();
    zip.write_all(ssd.as_bytes()).unwrap();
    for (entry, bytes) in entries {
        zip.start_file(*entry, options).unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
    path
}

/// A one-component SSD around `component`, with `rest` after the elements.
fn ssd(component: &str, rest: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="bad">
  <ssd:System name="bad">
    <ssd:Elements>
{component}
    </ssd:Elements>
{rest}
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="1"/>
</ssd:SystemStructureDescription>
"#
    )
}

const DAHLQUIST: &str = r#"      <ssd:Component name="d" source="resources/d.fmu">
        <ssd:Connectors><ssd:Connector name="x" kind="output"/><ssd:Connector name="u" kind="input"/></ssd:Connectors>
      </ssd:Component>"#;

#[test]
fn bad_ssp_archives_are_refused_naming_the_culprit() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = fs::read(fixture_fmus::dahlquist(dir.path())).unwrap();
    let with_fmu =
        |name: &str, ssd: &str| archive(dir.path(), name, ssd, &[("resources/d.fmu", fmu.clone())]);
    let run = |ssp: &Path| refused(&["run", s(ssp), "--out", s(&dir.path().join("out"))]);

    // A good one runs (the step from the FMU's DefaultExperiment stepSize, 0.1 s).
    let good = with_fmu(
        "good.ssp",
        &ssd(
            DAHLQUIST,
            r#"    <ssd:Connections><ssd:Connection startElement="d" startConnector="x" endElement="d" endConnector="u"/></ssd:Connections>"#,
        ),
    );
    let stdout = run_ok(&["run", s(&good), "--out", s(&dir.path().join("good"))]);
    assert!(stdout.contains("bad: 10 steps"), "{stdout}");

    let missing = archive(dir.path(), "missing.ssp", &ssd(DAHLQUIST, ""), &[]);
    let e = run(&missing);
    assert!(e.contains("missing.ssp!SystemStructure.ssd:7: component \"d\": source \"resources/d.fmu\" is not in the archive"), "{e}");

    let dangling = with_fmu(
        "dangling.ssp",
        &ssd(
            DAHLQUIST,
            r#"    <ssd:Connections>
      <ssd:Connection startElement="d" startConnector="x" endElement="e" endConnector="u"/>
    </ssd:Connections>"#,
        ),
    );
    let e = run(&dangling);
    assert!(
        e.contains(
            "SystemStructure.ssd:12: dangling connection: endElement \"e\" is not a component"
        ),
        "{e}"
    );
    let dangling = with_fmu(
        "connector.ssp",
        &ssd(
            DAHLQUIST,
            r#"    <ssd:Connections><ssd:Connection startElement="d" startConnector="y" endElement="d" endConnector="u"/></ssd:Connections>"#,
        ),
    );
    assert!(run(&dangling).contains("dangling connection: component \"d\" has no connector \"y\""));

    let binding = r#"    <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
      <ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>
        <ssv:Parameter name="d.k"><ssv:Real value="2"/></ssv:Parameter>
        <ssv:Parameter name="d.nope"><ssv:Real value="2"/></ssv:Parameter>
      </ssv:Parameters></ssv:ParameterSet>
    </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>"#;
    let unknown = with_fmu("unknown.ssp", &ssd(DAHLQUIST, binding));
    let e = run(&unknown);
    assert!(e.contains("SystemStructure.ssd:14: parameter binding \"d.nope\": component \"d\" (model \"Dahlquist\") has no variable \"nope\""), "{e}");
    // The same in a .ssv file of the archive names that file.
    let ssv = r#"<?xml version="1.0"?>
<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="p">
  <ssv:Parameters><ssv:Parameter name="nope"><ssv:Real value="1"/></ssv:Parameter></ssv:Parameters>
</ssv:ParameterSet>"#;
    let component = DAHLQUIST.replace(
        "</ssd:Connectors>",
        "</ssd:Connectors>\n        <ssd:ParameterBindings><ssd:ParameterBinding source=\"resources/p.ssv\"/></ssd:ParameterBindings>",
    );
    let in_file = archive(
        dir.path(),
        "file.ssp",
        &ssd(&component, ""),
        &[
            ("resources/d.fmu", fmu.clone()),
            ("resources/p.ssv", ssv.as_bytes().to_vec()),
        ],
    );
    let e = run(&in_file);
    assert!(
        e.contains("file.ssp!resources/p.ssv:3: parameter binding \"nope\""),
        "{e}"
    );

    let escape = with_fmu(
        "escape.ssp",
        &ssd(&DAHLQUIST.replace("resources/d.fmu", "../d.fmu"), ""),
    );
    assert!(
        run(&escape).contains("component \"d\": source \"../d.fmu\" escapes the archive with '..'")
    );
    let entry = archive(
        dir.path(),
        "entry.ssp",
        &ssd(DAHLQUIST, ""),
        &[
            ("resources/d.fmu", fmu.clone()),
            ("../evil.txt", b"x".to_vec()),
        ],
    );
    let e = run(&entry);
    assert!(
        e.contains("entry \"../evil.txt\" escapes the target folder with '..'"),
        "{e}"
    );

    // An FMU in the archive that is not one is named as the archive's entry at its component,
    // not by the temporary folder it was extracted into (which the message named before).
    let not_zip = archive(
        dir.path(),
        "not-zip.ssp",
        &ssd(DAHLQUIST, ""),
        &[("resources/d.fmu", b"garbage".to_vec())],
    );
    let e = run(&not_zip);
    assert!(
        e.contains(&format!(
            "not-zip.ssp!SystemStructure.ssd:7: component \"d\": {}!resources/d.fmu is not a \
             zip archive",
            s(&not_zip)
        )),
        "{e}"
    );
    assert!(!e.contains("/fmu-not-zip-pid"), "{e}");

    let broken = with_fmu("broken.ssp", &ssd(DAHLQUIST, "<ssd:Connections>"));
    assert!(run(&broken).contains("broken.ssp!SystemStructure.ssd:"));
    let not_ssp = archive(dir.path(), "x.ssp", "", &[]);
    fs::remove_file(&not_ssp).unwrap();
    let mut zip = zip::ZipWriter::new(fs::File::create(&not_ssp).unwrap());
    zip.start_file("other.txt", SimpleFileOptions::default())
        .unwrap();
    zip.finish().unwrap();
    assert!(run(&not_ssp).contains("has no SystemStructure.ssd at its root"));
}

#[test]
fn the_worked_example_runs_and_exports() {
    common::dist("FlexibleLink.fmu");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let ssp = dir.path().join("arm-tsmc.ssp");
    let runner = |args: &[&str]| {
        let output = std::process::Command::new(env!("CARGO_BIN_EXE_cosim-runner"))
            .current_dir(&root)
            .args(args)
            .output()
            .unwrap();
        (
            String::from_utf8_lossy(&output.stdout).into_owned(),
            output.status.code(),
        )
    };
    let (stdout, code) = runner(&[
        "run",
        "--config",
        "cosim-runner/systems/arm-tsmc.json",
        "--out",
        s(&out),
    ]);
    assert_eq!(code, Some(0), "{stdout}");
    assert!(stdout.contains("step order arm, tsmc"), "{stdout}");
    for check in [
        "lyapunov_decrease",
        "tracking_bounded",
        "torque_bounded",
        "deflection_bounded",
    ] {
        assert!(stdout.contains(&format!("{check}: held")), "{stdout}");
    }
    let (stdout, code) = runner(&[
        "export-ssp",
        "cosim-runner/systems/arm-tsmc.json",
        "--out",
        s(&ssp),
    ]);
    assert_eq!(code, Some(0), "{stdout}");
    let again = dir.path().join("again");
    let (stdout, code) = runner(&["run", s(&ssp), "--out", s(&again)]);
    assert_eq!(code, Some(0), "{stdout}");
    assert_eq!(
        fs::read(out.join("results.csv")).unwrap(),
        fs::read(again.join("results.csv")).unwrap()
    );
}

/// Runs the CLI in the repository (where the scenarios' default FMUs are, `dist/`).
fn in_repository(args: &[&str]) -> (String, String, Option<i32>) {
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_cosim-runner"))
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(".."))
        .args(args)
        .output()
        .unwrap();
    (
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
        output.status.code(),
    )
}

/// The `SystemStructure.ssd` of an archive.
fn ssd_of(ssp: &Path) -> String {
    let mut zip = zip::ZipArchive::new(fs::File::open(ssp).unwrap()).unwrap();
    let mut ssd = String::new();
    std::io::Read::read_to_string(&mut zip.by_name("SystemStructure.ssd").unwrap(), &mut ssd)
        .unwrap();
    ssd
}

#[test]
fn an_output_interval_is_carried_by_the_archive_and_the_rest_is_refused_by_name() {
    common::dist("FlexibleLink.fmu");
    let dir = tempfile::tempdir().unwrap();
    // A scenario with a row every 10 steps: its archive runs to the same results.csv.
    let scenario = dir.path().join("sparse.json");
    fs::write(
        &scenario,
        r#"{"name": "sparse", "stop": 1, "output_interval": 1e-3}"#,
    )
    .unwrap();
    let ssp = dir.path().join("sparse.ssp");
    let (direct, via_ssp) = (dir.path().join("direct"), dir.path().join("via-ssp"));
    for args in [
        vec!["export-ssp", s(&scenario), "--out", s(&ssp)],
        vec!["run", "--config", s(&scenario), "--out", s(&direct)],
        vec!["run", s(&ssp), "--out", s(&via_ssp)],
    ] {
        let (stdout, stderr, code) = in_repository(&args);
        assert_eq!(code, Some(0), "{args:?}\n{stdout}\n{stderr}");
    }
    assert!(
        ssd_of(&ssp).contains("&quot;output_interval&quot;:0.001"),
        "{}",
        ssd_of(&ssp)
    );
    let a = fs::read(direct.join("results.csv")).unwrap();
    assert_eq!(a.iter().filter(|&&c| c == b'\n').count(), 1 + 1001);
    assert!(a == fs::read(via_ssp.join("results.csv")).unwrap());

    // What SSP cannot express is refused in one line naming the field, and nothing is written.
    for (field, value) in [
        ("step_rejection", r#"{"max_halvings": 2}"#),
        ("expect_divergence", "true"),
    ] {
        let file = dir.path().join(format!("{field}.json"));
        fs::write(
            &file,
            format!(r#"{{"name": "refused", "stop": 1, "{field}": {value}}}"#),
        )
        .unwrap();
        let out = dir.path().join(format!("{field}.ssp"));
        let (stdout, stderr, code) = in_repository(&["export-ssp", s(&file), "--out", s(&out)]);
        assert_eq!(code, Some(1), "{stdout}\n{stderr}");
        assert_eq!(
            stderr,
            format!(
                "cosim-runner: system \"refused\": {field}: a general system (and SSP export) \
                 does not carry it\n"
            )
        );
        assert!(!out.exists());
    }
}

#[test]
fn a_general_system_records_every_output_interval_and_the_last_point() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = fixture_fmus::dahlquist(dir.path());
    let system = |extra: &str| {
        format!(
            r#"{{"name": "loop", "instances": [
                {{"name": "a", "fmu": "{f}", "parameters": {{"k": 0.5}}}},
                {{"name": "b", "fmu": "{f}", "parameters": {{"x0": -1}}}}],
              "connections": [["a.x", "b.u"], ["b.x", "a.u"]],
              "stop": 3.02, "step": 0.01{extra}}}"#,
            f = fmu.display()
        )
    };
    let (every, sparse) = (
        dir.path().join("every.json"),
        dir.path().join("sparse.json"),
    );
    fs::write(&every, system("")).unwrap();
    fs::write(&sparse, system(r#", "output_interval": 0.05"#)).unwrap();
    let ssp = dir.path().join("sparse.ssp");
    let out = |name: &str| dir.path().join(name);
    run_ok(&["run", "--config", s(&every), "--out", s(&out("every"))]);
    run_ok(&["run", "--config", s(&sparse), "--out", s(&out("sparse"))]);
    run_ok(&[
        "run",
        "--config",
        s(&every),
        "--output-interval",
        "0.05",
        "--out",
        s(&out("option")),
    ]);
    run_ok(&["export-ssp", s(&sparse), "--out", s(&ssp)]);
    run_ok(&["run", s(&ssp), "--out", s(&out("ssp"))]);
    let csv = |name: &str| fs::read_to_string(out(name).join("results.csv")).unwrap();
    let all: Vec<String> = csv("every").lines().map(String::from).collect();
    // 302 steps: the header, t = 0, every 5th point up to 300, and the last point 302.
    assert_eq!(all.len(), 1 + 303);
    let mut expected: Vec<&str> = vec![&all[0]];
    expected.extend(
        (0..=302)
            .filter(|k| k % 5 == 0 || *k == 302)
            .map(|k| all[1 + k].as_str()),
    );
    let sparse_rows = csv("sparse");
    assert_eq!(sparse_rows.lines().collect::<Vec<_>>(), expected);
    assert_eq!(expected.len(), 1 + 1 + 60 + 1);
    assert_eq!(csv("option"), sparse_rows);
    assert_eq!(csv("ssp"), sparse_rows);
    let html = fs::read_to_string(out("sparse").join("report.html")).unwrap();
    assert!(
        html.contains("a row every 0.05 s"),
        "the report states the interval"
    );
}
