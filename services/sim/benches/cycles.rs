//! Benchmark placeholder for sim, replaced by the real benchmark.
fn main() {}
