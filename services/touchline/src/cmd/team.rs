//! `touchline team --server HOST:PORT --policy zone|static [--side l|r] [--perception
//! fullstate|see]`: connects one of the scenarios' ground-truth teams to an rcssserver-protocol
//! server as ordinary player clients, deciding from the full state the server sends
//! (`server::fullstate_l=1` / `fullstate_r=1`, the default) or from each player's own
//! `sense_body` and `see` (on any server, a competition's included), to play against a person,
//! an agent, or someone else's team.

use anyhow::Context;
use clap::{Args, ValueEnum};
use std::sync::atomic::AtomicBool;
use touchline_agent::geometry::Side;
use touchline_agent::scenario::{place, OwnTeam, OPPONENT_TEAM};
use touchline_agent::team::TeamKind;
use touchline_net::{TeamClient, TeamConfig, TeamPerception, TeamPlayer};
use touchline_protocol::{ProtocolVersion, TeamName};

/// A team the scenarios play against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TeamPolicyArg {
    /// The zone defence of §3.4 (a goalie and three defenders), `match`'s opponents.
    Zone,
    /// Eleven static players that only kick the ball away, `dribble-static`'s opponents.
    Static,
}

impl TeamPolicyArg {
    /// The team.
    pub fn kind(self) -> TeamKind {
        match self {
            TeamPolicyArg::Zone => TeamKind::Zone,
            TeamPolicyArg::Static => TeamKind::Static,
        }
    }
}

/// The players of `kind` and where each stands before the kick-off: its scenario's placement
/// for `seed` (the zone team at its formation, the static 11 where `dribble-static` puts them).
pub fn team_players(kind: TeamKind, seed: u64) -> Vec<TeamPlayer> {
    TeamPlayer::from_placement(&place(kind.scenario(), seed, OwnTeam::Striker).opponents)
}

/// What the team decides from, on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PerceptionArg {
    /// The server's full state (start it with `server::fullstate_l=1` or `fullstate_r=1`).
    Fullstate,
    /// Each player's own `sense_body` and `see`, on any server.
    See,
}

impl From<PerceptionArg> for TeamPerception {
    fn from(p: PerceptionArg) -> Self {
        match p {
            PerceptionArg::Fullstate => TeamPerception::FullState,
            PerceptionArg::See => TeamPerception::See,
        }
    }
}

/// A side letter on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SideArg {
    /// Left.
    L,
    /// Right.
    R,
}

/// Arguments of `touchline team`.
#[derive(Debug, Args)]
pub struct TeamArgs {
    /// The server's player port (a real rcssserver, or `touchline sim serve`); with
    /// `--perception fullstate`, started with `server::fullstate_l=1` or
    /// `server::fullstate_r=1` for the side this team gets.
    #[arg(long, value_name = "HOST:PORT")]
    server: String,
    /// What the team decides from: the server's full state (exact, what the embedded runner's
    /// opponents use), or each player's own `sense_body` and `see` (no server option needed).
    #[arg(long, value_enum, default_value = "fullstate")]
    perception: PerceptionArg,
    /// Which team.
    #[arg(long, value_enum)]
    policy: TeamPolicyArg,
    /// The side it must get (the server gives the first team to connect the left); refused
    /// with the side it got otherwise. Default: whichever it gets.
    #[arg(long, value_enum)]
    side: Option<SideArg>,
    /// Team name.
    #[arg(long, default_value = OPPONENT_TEAM)]
    team: String,
    /// Seed of the static players' spots (`dribble-static`'s placement for this seed).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Protocol version sent at init.
    #[arg(long = "version", value_parser = ["15", "19"], default_value = "19")]
    protocol: String,
    /// Seconds of silence after which the server is taken for gone and the team leaves.
    #[arg(long, default_value_t = 5.0)]
    silence_s: f64,
}

/// Runs `touchline team`.
pub fn run(args: TeamArgs) -> anyhow::Result<()> {
    let server = crate::cmd::agent::resolve("--server", &args.server)?;
    let team = TeamName::new(&args.team).with_context(|| {
        format!(
            "--team `{}`: a team name is 1-15 of letters, digits, `-` and `_`",
            args.team
        )
    })?;
    anyhow::ensure!(
        args.silence_s.is_finite() && args.silence_s > 0.0 && args.silence_s <= 3600.0,
        "--silence-s {}: expected seconds in (0, 3600]",
        args.silence_s
    );
    let version: u32 = args.protocol.parse().context("--version")?;
    let cfg = TeamConfig {
        server,
        team,
        version: ProtocolVersion(f64::from(version)),
        side: args.side.map(|s| match s {
            SideArg::L => Side::Left,
            SideArg::R => Side::Right,
        }),
        players: team_players(args.policy.kind(), args.seed),
        silence_timeout: std::time::Duration::from_secs_f64(args.silence_s),
        perception: args.perception.into(),
    };
    let client = TeamClient::connect(&cfg)
        .with_context(|| format!("connecting team {} to {}", args.team, args.server))?;
    println!(
        "team {} connected: {} players on side {}",
        args.team,
        cfg.players.len(),
        client.side().letter()
    );
    let stop = AtomicBool::new(false);
    let summary = client
        .play(args.policy.kind().policy(client.side()), &stop)
        .with_context(|| format!("playing team {} on {}", args.team, args.server))?;
    println!(
        "team {} left: cycles={} commands={} full_states={} sees={} score={}-{} last_time={}",
        args.team,
        summary.cycles,
        summary.commands,
        summary.full_states,
        summary.sees,
        summary.score.0,
        summary.score.1,
        summary.last_time
    );
    Ok(())
}
