//! Compiles the C shim that formats the FMU's variadic log messages (src/fmu/logger.c).
fn main() {
    println!("cargo:rerun-if-changed=src/fmu/logger.c");
    cc::Build::new()
        .file("src/fmu/logger.c")
        .warnings(true)
        .extra_warnings(true)
        .compile("fmi_import_logger");
}
