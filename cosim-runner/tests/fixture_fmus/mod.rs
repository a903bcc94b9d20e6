//! The small C FMUs of the tests, compiled with the system C compiler: those of the
//! general-system tests (`tests/fixtures/dahlquist_fmu.c`, `tests/fixtures/pd_fmu.c` over
//! `fmu_skeleton.h`) packed with their model descriptions (`tests/fixtures/*.xml`), and the
//! plant behind a shim that injects one fault (`tests/fixtures/faulty_fmu.c`) packed with the
//! plant's model description by fmu-pack, as `.fmu` archives (each test file uses a part of
//! them).

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]
#![allow(dead_code)]

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use zip::write::SimpleFileOptions;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

/// Compiles `tests/fixtures/<source>` into the shared library `library`, linked with `libraries`
/// (such as `-ldl`).
fn compile(source: &str, library: &Path, libraries: &[&str]) {
    let compiler = std::env::var("CC").unwrap_or_else(|_| "gcc".into());
    let status = Command::new(compiler)
        .args([
            "-std=c99", "-Wall", "-Wextra", "-Werror", "-shared", "-fPIC",
        ])
        .args(["-fvisibility=hidden", "-O2", "-o"])
        .arg(library)
        .arg(fixtures().join(source))
        .args(libraries)
        .status()
        .expect("run the C compiler");
    assert!(status.success(), "compiling {source} failed");
}

/// Compiles `tests/fixtures/<source>` and packs it with `tests/fixtures/<xml>` as
/// `<dir>/<name>.fmu` (model identifier `identifier`).
fn build(dir: &Path, source: &str, xml: &str, identifier: &str, name: &str) -> PathBuf {
    let library = dir.join(format!("{identifier}.so"));
    compile(source, &library, &[]);
    let path = dir.join(format!("{name}.fmu"));
    let mut zip = zip::ZipWriter::new(fs::File::create(&path).expect("create the fmu"));
    let options = SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all(&fs::read(fixtures().join(xml)).unwrap())
        .unwrap();
    zip.start_file(format!("binaries/linux64/{identifier}.so"), options)
        .unwrap();
    zip.write_all(&fs::read(&library).unwrap()).unwrap();
    zip.finish().unwrap();
    path
}

/// `<dir>/Dahlquist.fmu`.
pub fn dahlquist(dir: &Path) -> PathBuf {
    build(
        dir,
        "dahlquist_fmu.c",
        "dahlquist.xml",
        "dahlquist",
        "Dahlquist",
    )
}

/// `<dir>/PD.fmu`.
pub fn pd(dir: &Path) -> PathBuf {
    build(dir, "pd_fmu.c", "pd.xml", "pd", "PD")
}

/// The workspace's release build `target/release/<file>` (`make fmus` builds the plant library
/// and fmu-pack).
pub fn release(file: &str) -> PathBuf {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../target/release")
        .join(file);
    assert!(
        path.exists(),
        "{} is missing: run `make fmus`",
        path.display()
    );
    path
}

/// `<dir>/Faulty.fmu`: `tests/fixtures/faulty_fmu.c` with the plant's model description. Run
/// it with `FAULTY_FMU_LIBRARY` set to the plant library ([`release`]`("libflexible_link.so")`)
/// and the fault chosen by `FAULTY_FMU_AT_STEP`, `FAULTY_FMU_FAULT` and `FAULTY_FMU_NAN_VR` (the
/// source's head comment says how).
pub fn faulty_plant(dir: &Path) -> PathBuf {
    let library = dir.join("libfaulty.so");
    compile("faulty_fmu.c", &library, &["-ldl"]);
    let fmu = dir.join("Faulty.fmu");
    let status = Command::new(release("fmu-pack"))
        .arg("--model-description")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("../modelDescription/FlexibleLink.xml"))
        .arg("--library")
        .arg(&library)
        .arg("--output")
        .arg(&fmu)
        .status()
        .expect("run fmu-pack");
    assert!(status.success(), "fmu-pack failed");
    fmu
}
