//! Touchline's flaw detectors: streaming, pure detectors of the cloned agent's flawed
//! behaviours of the paper's §4.1 (`kick-forever`, `turn-cycle`, `collision-stuck`,
//! `no-effect`), and the optional escape mechanism with its with/without harness.
//!
//! No I/O: the binary reads configs and sessions and hands cycles in as [`CycleInput`];
//! flaws come out as [`Flaw`] values, which the store persists.

pub mod config;
pub mod detect;
pub mod escape;
pub mod input;

pub use config::{ConfigError, ConfigTextError, FlawConfig, TABLE2_ATTRIBUTES};
pub use detect::{Detection, Flaw, FlawKind, LiveDetectors, RuleCount, UnknownFlawKind};
pub use escape::{
    compare_escape, judge_episode, EscapeComparison, EscapeConfig, EscapePolicy, FlawObserver,
    JudgedEpisode, VariantSummary,
};
pub use input::{
    from_percept, from_runner, CycleInput, NoAttributes, PerceptAttributes, RuleRef, Truth,
};
