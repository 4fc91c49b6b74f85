//! Link arguments of the `fopid-controller-fmi3` cdylib.
//!
//! A cdylib exports the `#[no_mangle]` functions of every Rust library it links, and this one
//! links `fopid-fmu`, whose FMI 2.0 shell defines the 34 `fmi2*` functions. An FMI 3.0 binary
//! must not export them (an importer could resolve the wrong ABI, and two FMUs in one
//! process would clash). `--exclude-libs,ALL` (GNU ld and lld) keeps the symbols of every
//! linked archive (the Rust libraries are rlib archives) out of the dynamic symbol table, so
//! only this crate's own `fmi3*` functions remain; `tests/abi_symbols.rs` checks the result
//! with `nm -D --defined-only`.
fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rustc-cdylib-link-arg=-Wl,--exclude-libs,ALL");
}
