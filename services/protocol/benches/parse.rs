//! Benchmark placeholder for protocol, replaced by the real benchmark.
fn main() {}
