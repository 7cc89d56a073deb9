//! `touchline sim serve`: the embedded simulator served over the rcssserver protocol (player
//! port, trainer port = port + 1), in real time or synch mode, until the process is stopped.

use anyhow::Context;
use clap::Args;
use std::net::{IpAddr, SocketAddr};
use touchline_net::{Server, ServerConfig, Timing};
use touchline_sim::{NoiseConfig, RefereeMode, WorldConfig};

/// Arguments of `touchline sim serve`.
#[derive(Debug, Args)]
pub struct ServeArgs {
    /// Player port; the trainer (offline coach) port is this plus one.
    #[arg(long, default_value_t = 6000)]
    port: u16,
    /// Address to bind (`0.0.0.0` to accept clients from other machines).
    #[arg(long, default_value = "127.0.0.1")]
    host: IpAddr,
    /// Synch mode: step, sensors, `(think)`, wait for every `(done)` (as rcssserver with
    /// `server::synch_mode=true`); otherwise real time, 100 ms per cycle.
    #[arg(long)]
    synch: bool,
    /// Seed of the simulator's noise and the vision's random details.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Referee: `on` judges goals, balls out, set plays and time (rcssserver with
    /// `coach_w_referee`); `off` leaves the play mode to the trainer (`coach`).
    #[arg(long, value_parser = ["on", "off"], default_value = "on")]
    referee: String,
    /// Movement, kick and turn noise: `on` (the server's) or `off`.
    #[arg(long, value_parser = ["on", "off"], default_value = "on")]
    noise: String,
}

/// Runs `touchline sim serve`.
pub fn run(args: ServeArgs) -> anyhow::Result<()> {
    let addr = SocketAddr::new(args.host, args.port);
    let config = ServerConfig {
        timing: if args.synch {
            Timing::Synch
        } else {
            Timing::REAL_TIME
        },
        world: WorldConfig {
            seed: args.seed,
            referee: if args.referee == "on" {
                RefereeMode::On
            } else {
                RefereeMode::Off
            },
            noise: if args.noise == "on" {
                NoiseConfig::server()
            } else {
                NoiseConfig::off()
            },
            ..WorldConfig::default()
        },
        ..ServerConfig::default()
    };
    let server = Server::bind(addr, config)
        .with_context(|| format!("binding the player port {addr} and the trainer port"))?;
    let handle = server.spawn().context("starting the server")?;
    eprintln!(
        "serving the embedded simulator: players {} trainer {} ({} mode); Ctrl-C stops",
        handle.player_addr(),
        handle.trainer_addr(),
        if args.synch { "synch" } else { "real-time" }
    );
    let stats = handle.wait().context("running the server")?;
    eprintln!("stopped after {} steps", stats.steps);
    Ok(())
}
