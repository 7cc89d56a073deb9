//! Touchline's embedded 2D soccer simulator, faithful to rcssserver 19: pure, no I/O, no clock.
//!
//! The crate is a set of pure functions over plain data: the same seed and the same commands
//! give the same trajectory bit for bit.

pub mod command;
pub mod episode;
pub mod field;
pub mod geom;
pub mod hetero;
pub mod ids;
pub mod landmarks;
pub mod params;
pub mod penalty;
pub mod playmode;
pub mod quantize;
pub mod referee;
pub mod rng;
pub mod script;
mod step;
pub mod vision;
pub mod world;

pub use command::{Command, CommandOutcome};
pub use geom::Vec2;
pub use ids::{PlayerId, Side, Unum};
pub use params::{NoiseConfig, PlayerType, ServerParams};
pub use playmode::PlayMode;
pub use referee::RefereeEvent;
pub use world::{
    Ball, Player, PlayerFlags, RefereeMode, Role, Score, ViewQuality, ViewWidth, World,
    WorldConfig, WorldError,
};
