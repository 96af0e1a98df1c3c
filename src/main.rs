//! The `nhsim` command line.
fn main() {}
