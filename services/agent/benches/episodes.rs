//! Benchmark placeholder for the agent, replaced by the real benchmark.
fn main() {}
