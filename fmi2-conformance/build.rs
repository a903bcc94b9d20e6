//! Compiles the C shim that receives the FMU's variadic logger call, formats it with
//! vsnprintf and hands the text to the Rust capture (stable Rust cannot define C-variadic
//! functions).

fn main() {
    println!("cargo:rerun-if-changed=csrc/capture_logger.c");
    cc::Build::new()
        .file("csrc/capture_logger.c")
        .warnings(true)
        .extra_warnings(true)
        .compile("fmi2_conformance_capture_logger");
}
