//! Compiles the C shim that turns the FMU's variadic logger call into a
//! formatted message for Rust (stable Rust cannot define C-variadic functions).

fn main() {
    println!("cargo:rerun-if-changed=csrc/logger_shim.c");
    cc::Build::new()
        .file("csrc/logger_shim.c")
        .warnings(true)
        .extra_warnings(true)
        .compile("cosim_logger_shim");
}
