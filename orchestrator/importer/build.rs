//! Builds the C shim of the FMI logger callback (csrc/fmi_logger.c): the FMI 2.0 logger is a
//! variadic C function, which stable Rust cannot define, so a few lines of C format the message
//! with `vsnprintf` and forward it to the importer (src/importer/ffi.rs).

fn main() {
    println!("cargo:rerun-if-changed=csrc/fmi_logger.c");
    cc::Build::new()
        .file("csrc/fmi_logger.c")
        .warnings(true)
        .extra_warnings(true)
        // Hidden: the shim is linked into FMU binaries that depend on this crate
        // (RobotWorld.so), which must export nothing but their fmi2* functions.
        .flag("-fvisibility=hidden")
        .compile("fopid_fmi_logger");
}
