//! Compiles the C shim behind [`formatting_logger`](../fmi2_sys/fn.formatting_logger.html): the
//! variadic FMI 2.0 logger that formats the FMU's message with vsnprintf and hands it to a
//! non-variadic Rust function (stable Rust cannot define C-variadic functions).

fn main() {
    println!("cargo:rerun-if-changed=csrc/logger.c");
    cc::Build::new()
        .file("csrc/logger.c")
        .warnings(true)
        .extra_warnings(true)
        .compile("fmi2_sys_logger");
}
