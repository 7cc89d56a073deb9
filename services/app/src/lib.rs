//! Touchline's application layer, between the pure crates (simulator, protocol, agent,
//! learner, flaw detectors) with the store below and the two front ends above (the daemon's
//! HTTP API and jobs, the `touchline` binary): playing, recording and judging a session,
//! the rule-set registry with the evaluations that judged each version, evaluation, the
//! retrain with its evaluation workers, and the paper's experiments. Both front ends call these and print what they return.

pub mod convert;
pub mod demonstrations;
pub mod error;
pub mod evaluate;
pub mod flawstore;
pub mod paper;
pub mod policy;
pub mod record;
pub mod registry;
pub mod rescan;
pub mod retrain;
pub mod rules;
pub mod settings;
pub mod udp;
pub mod views;
pub mod worker;

pub use error::AppError;
