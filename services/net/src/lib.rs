//! UDP transport for the rcssserver text protocol, both ways round:
//!
//! * [`client`]: a player (and optionally a trainer) that connects to any rcssserver-protocol
//!   server (the real rcssserver 19 or [`server`]), does the init handshake, follows the
//!   server's dedicated reply port, and drives a `touchline-agent` policy every cycle, in
//!   real-time and in synch mode;
//! * [`server`]: the embedded simulator (`touchline-sim`) served over the same protocol, a
//!   player port and a trainer port, real-time 100 ms cycles or synch mode (`think`/`done`).
//!
//! Every byte on the wire goes through `touchline-protocol` (parsing and formatting) or the
//! simulator's byte-exact vision text; this crate only owns sockets, threads and timing.
//! Sockets are `std::net::UdpSocket`s with one reader thread each feeding a channel, so
//! nothing here needs an async runtime.

pub mod client;
mod datagram;
pub mod server;

pub use client::{
    run_agent, run_agent_against, run_team, AgentConfig, AgentSummary, ClientCycle, ClientError,
    ClientObserver, EpisodePlan, Gate, NoClientObserver, Opponents, TeamClient, TeamConfig,
    TeamPerception, TeamPlayer, TeamSummary,
};
pub use server::{
    param_lines_v19, rcg_stamp, GameLogConfig, ParamOverrides, Server, ServerConfig, ServerError,
    ServerHandle, ServerStats, Timing, Truth,
};
