//! Render benchmarks.
fn main() {}
