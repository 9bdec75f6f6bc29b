//! Compiles the FMI 2.0 logger shim (`src/import/logger.c`).
fn main() {
    cc::Build::new().file("src/import/logger.c").warnings(true).compile("fmi_master_logger");
    println!("cargo:rerun-if-changed=src/import/logger.c");
}
