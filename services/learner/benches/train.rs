//! Benchmark placeholder for learner, replaced by the real benchmark.
fn main() {}
