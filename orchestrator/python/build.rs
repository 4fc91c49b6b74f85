//! Empty: it exists so that the `[build-dependencies]` of Cargo.toml take part in feature
//! resolution (see the comment there); it builds nothing.
fn main() {}
