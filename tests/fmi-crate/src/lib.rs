//! Interop test crate (issue 7): the `fmi` 0.8 crate, an FMI importer independent of ours,
//! loads and steps FopidController.fmu; see `tests/fmi_crate.rs`. The crate needs libclang at
//! build time (bindgen), which `.ci/run` installs; it is a workspace member but not a default
//! member, so `cargo run --release` never needs libclang.
