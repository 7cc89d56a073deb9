//! Touchline's player agent, pure like the simulator: a world model built only from `see` and
//! `sense_body`, the paper's Table 2 attributes and discrete actions, the policies that choose
//! actions (rule sets, the scripted demonstrator, static and zone-defence opponents, and the
//! field those opponents decide on when the server sends no full state), and the trainer
//! scenarios with an episode runner over the embedded simulator.
//!
//! No sockets, no files, no clock: the binary and the network client drive these types.

pub mod action;
pub mod attributes;
pub mod demonstrator;
pub mod geometry;
pub mod policy;
pub mod rules;
pub mod runner;
pub mod scenario;
pub mod sense;
pub mod team;
pub mod team_sight;
pub mod wire;
pub mod world;
