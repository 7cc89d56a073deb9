//! `touchline sim serve`: the embedded simulator served over the rcssserver protocol (player
//! port, trainer port = port + 1, online coach port = port + 2), in real time or synch mode,
//! until the process is stopped or, in auto mode, the game is over (then `--record` stores it).
//! It takes rcssserver's own `server::NAME=VALUE` / `player::NAME=VALUE` options, so scripts
//! that start rcssserver can start it.

use anyhow::Context;
use clap::Args;
use std::net::{IpAddr, SocketAddr};
use touchline_net::{GameLogConfig, ParamOverrides, Server, ServerConfig, Timing};
use touchline_sim::{NoiseConfig, RefereeMode, ServerParams, WorldConfig};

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
    /// rcssserver's options, as its command line takes them: `server::port=6000`,
    /// `server::coach_port=6001`, `server::olcoach_port=6002` (the online coaches),
    /// `server::synch_mode=true`, `server::coach_w_referee=false`, `server::half_time=300`,
    /// `server::nr_extra_halfs=2`, any physics parameter the simulator models
    /// (`server::ball_decay=0.94`), `server::auto_mode` with its waits, `server::fullstate_l` /
    /// `fullstate_r` (the full state after each `sense_body`), `server::game_logging` and
    /// `server::text_logging` (the `.rcg` and `.rcl`), the heterogeneous types'
    /// `player::player_types`, `player::random_seed`, `player::pt_max`, ... ; a parameter it
    /// does not model is accepted only with the value it behaves as (rcssserver's default,
    /// `penalty_shoot_outs` false), else refused with its name, as is a name rcssserver 19
    /// does not have or a value of the wrong kind. Every value is written into the
    /// `server_param` / `player_param` messages. They win over the flags above.
    #[arg(value_name = "server::NAME=VALUE")]
    options: Vec<String>,
    /// Store the game as a session when it ends (it must end by itself:
    /// `server::auto_mode=true`): every player's ground truth each cycle, `--player`'s
    /// commands as its actions and every other player's as `command` events, from the game
    /// and text logs the server writes (in `game_log_dir`, else `DATA_DIR/gamelogs`).
    #[arg(long)]
    record: bool,
    /// With `--record`: the player whose commands are the session's actions (`l:1`, `r:4`).
    #[arg(long, default_value = "l:1", requires = "record")]
    player: String,
    #[command(flatten)]
    data_dir: super::sessions::DataDirArg,
}

/// Parameters the embedded server does not take from its options, with the value its
/// behaviour matches where that is not the reference run's (it writes its game log as
/// uncompressed version 6).
const OWN_VALUES: [(&str, &str); 2] = [("game_log_version", "6"), ("game_log_compression", "0")];

/// What rcssserver-style options asked for.
#[derive(Debug, Default, PartialEq)]
struct ServerOptions {
    port: Option<u16>,
    coach_port: Option<u16>,
    olcoach_port: Option<u16>,
    /// `player::` parameters of the heterogeneous types.
    hetero: touchline_sim::hetero::HeteroParams,
    /// Whether `player::random_seed` was given.
    hetero_seed_given: bool,
    synch: Option<bool>,
    referee: Option<bool>,
    /// Simulated parameters (rcssserver names) and their values.
    simulated: Vec<(String, f64)>,
    /// The simulator's parameters with those values set.
    params: ServerParams,
    /// Every option, as the parameter messages write it.
    overrides: ParamOverrides,
    /// `game_logging`, `game_log_dir`, `game_log_fixed`, `game_log_fixed_name`.
    game_logging: Option<bool>,
    game_log_dir: Option<String>,
    game_log_fixed: Option<bool>,
    game_log_fixed_name: Option<String>,
    text_logging: Option<bool>,
}

/// A value as rcssserver's command line takes it, written as its parameter messages write
/// it: booleans as 0/1, numbers as given, strings quoted.
fn option_value(option: &str, default: &str, value: &str) -> anyhow::Result<(String, Option<f64>)> {
    if default.starts_with('"') {
        let v = value.trim_matches('"');
        anyhow::ensure!(!v.contains('"'), "{option}: a text value cannot hold `\"`");
        return Ok((format!("\"{v}\""), None));
    }
    let boolean = match value {
        "true" | "on" | "yes" => Some(1.0),
        "false" | "off" | "no" => Some(0.0),
        _ => None,
    };
    let n = match boolean {
        Some(b) if default == "0" || default == "1" => b,
        _ => value
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                anyhow::anyhow!(
                    "{option}: `{value}` is not a number (rcssserver's default is {default})"
                )
            })?,
    };
    // Whole-number parameters are checked where the simulator models them (rcssserver prints
    // `ball_speed_max 3` as it prints `half_time 300`: the text does not tell them apart).
    Ok((touchline_protocol::Num(n).to_string(), Some(n)))
}

fn parse_options(options: &[String]) -> anyhow::Result<ServerOptions> {
    let known_params = ParamOverrides::known();
    let mut out = ServerOptions::default();
    for option in options {
        let (scope, rest) = option.split_once("::").ok_or_else(|| {
            anyhow::anyhow!("`{option}`: expected server::NAME=VALUE or player::NAME=VALUE")
        })?;
        let (name, value) = rest.split_once('=').ok_or_else(|| {
            anyhow::anyhow!("`{option}`: expected {scope}::NAME=VALUE (an `=` and the value)")
        })?;
        let known = match scope {
            "server" => &known_params.server,
            "player" => &known_params.player,
            other => anyhow::bail!(
                "`{option}`: unknown option group `{other}`: expected server or player"
            ),
        };
        let Some((_, default)) = known.iter().find(|(n, _)| n == name) else {
            anyhow::bail!("`{option}`: rcssserver 19 has no {scope} parameter `{name}`");
        };
        let (text, number) = option_value(option, default, value)?;
        let on = number.map(|n| n != 0.0);
        let port = || -> anyhow::Result<u16> {
            number
                .and_then(|n| (n >= 0.0 && n <= f64::from(u16::MAX)).then_some(n as u16))
                .ok_or_else(|| anyhow::anyhow!("`{option}`: expected a port 0..=65535"))
        };
        let mut simulated = true;
        match (scope, name) {
            ("server", "port") => out.port = Some(port()?),
            ("server", "coach_port") => out.coach_port = Some(port()?),
            ("server", "olcoach_port") => out.olcoach_port = Some(port()?),
            ("server", "synch_mode") => out.synch = on,
            ("server", "coach_w_referee") => out.referee = on,
            // The server's auto mode and full state read these from the parameter values.
            (
                "server",
                "auto_mode" | "kick_off_wait" | "connect_wait" | "game_over_wait" | "fullstate_l"
                | "fullstate_r",
            ) => {}
            ("server", "game_logging") => out.game_logging = on,
            ("server", "text_logging") => out.text_logging = on,
            ("server", "game_log_fixed") => out.game_log_fixed = on,
            ("server", "game_log_dir") => {
                out.game_log_dir = Some(text.trim_matches('"').to_string())
            }
            ("server", "game_log_fixed_name") => {
                out.game_log_fixed_name = Some(text.trim_matches('"').to_string())
            }
            ("server", _) => {
                let n = number.unwrap_or(f64::NAN);
                simulated = number.is_some()
                    && out
                        .params
                        .set_by_name(name, n)
                        .map_err(|e| anyhow::anyhow!("`{option}`: {e}"))?;
                if simulated {
                    out.simulated.push((name.to_string(), n));
                }
            }
            ("player", _) => {
                let n = number.unwrap_or(f64::NAN);
                simulated = number.is_some()
                    && out
                        .hetero
                        .set_by_name(name, n)
                        .map_err(|e| anyhow::anyhow!("`{option}`: {e}"))?;
                if name == "random_seed" {
                    out.hetero_seed_given = true;
                }
            }
            _ => simulated = false,
        }
        if !simulated {
            // Not modelled: accepted only where it asks for what this server does anyway.
            let own = OWN_VALUES
                .iter()
                .find(|(n, _)| *n == name)
                .map_or(default.as_str(), |(_, v)| v);
            let same = match (number, own.parse::<f64>().ok()) {
                (Some(n), Some(o)) => n == o,
                _ => text == own,
            };
            if !same {
                anyhow::bail!(
                    "`{option}`: the embedded server does not model {scope}::{name}; it runs as rcssserver does with {name} {own}"
                );
            }
        }
        let list = if scope == "server" {
            &mut out.overrides.server
        } else {
            &mut out.overrides.player
        };
        list.retain(|(n, _)| n != name);
        list.push((name.to_string(), text));
    }
    Ok(out)
}

/// Runs `touchline sim serve`.
pub fn run(args: ServeArgs) -> anyhow::Result<()> {
    let options = parse_options(&args.options)?;
    let port = options.port.unwrap_or(args.port);
    let addr = SocketAddr::new(args.host, port);
    let trainer_addr = SocketAddr::new(
        args.host,
        options
            .coach_port
            .unwrap_or(if port == 0 { 0 } else { port.saturating_add(1) }),
    );
    let synch = options.synch.unwrap_or(args.synch);
    let referee = options.referee.unwrap_or(args.referee == "on");
    let known = ParamOverrides::known();
    let default_text = |name: &str| {
        known
            .server
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.trim_matches('"').to_string())
            .unwrap_or_default()
    };
    let text_log = options.text_logging.unwrap_or(false);
    anyhow::ensure!(
        !text_log || options.game_logging == Some(true) || args.record,
        "server::text_logging=true: the text log is written beside the game log here; add server::game_logging=true"
    );
    let auto_mode = options
        .overrides
        .server
        .iter()
        .any(|(n, v)| n == "auto_mode" && v == "1");
    anyhow::ensure!(
        !args.record || auto_mode,
        "--record stores the game when it ends, and only a game in auto mode ends by itself: add server::auto_mode=true"
    );
    let record_player = if args.record {
        Some(super::sessions::parse_player(&args.player)?)
    } else {
        None
    };
    // A recorded game's logs go to a folder of their own, so the pair is found at the end.
    let record_dir = if args.record {
        let base = match &options.game_log_dir {
            Some(d) => std::path::PathBuf::from(d),
            None => args.data_dir.resolve().join("gamelogs"),
        };
        let dir = base.join(format!(
            "serve-{}-{}",
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
            std::process::id()
        ));
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("creating the game log folder {}", dir.display()))?;
        Some(dir)
    } else {
        None
    };
    let game_log = (options.game_logging.unwrap_or(false) || args.record).then(|| GameLogConfig {
        text_log: text_log || args.record,
        dir: record_dir.clone().unwrap_or_else(|| {
            options
                .game_log_dir
                .clone()
                .unwrap_or_else(|| default_text("game_log_dir"))
                .into()
        }),
        fixed_name: options
            .game_log_fixed
            // rcssserver's default (GAME_LOG_FIXED false), not the reference run's 1.
            .unwrap_or(false)
            .then(|| {
                options
                    .game_log_fixed_name
                    .clone()
                    .unwrap_or_else(|| default_text("game_log_fixed_name"))
            }),
    });
    let config = ServerConfig {
        game_log,
        timing: if synch {
            Timing::Synch
        } else {
            Timing::REAL_TIME
        },
        params: {
            let mut o = options.overrides.clone();
            if options.game_log_fixed.is_none() {
                o.server
                    .push(("game_log_fixed".to_string(), "0".to_string()));
            }
            o
        },
        world: WorldConfig {
            seed: args.seed,
            params: options.params.clone(),
            referee: if referee {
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
        hetero: {
            let mut h = options.hetero.clone();
            if !options.hetero_seed_given {
                // rcssserver draws an unseeded run's seed; here the run's seed decides it.
                h.random_seed = i64::from((args.seed & 0x7fff_ffff) as u32);
            }
            h
        },
        ..ServerConfig::default()
    };
    let olcoach_addr = SocketAddr::new(
        args.host,
        options
            .olcoach_port
            .unwrap_or(if port == 0 { 0 } else { port.saturating_add(2) }),
    );
    let olcoach = std::net::UdpSocket::bind(olcoach_addr)
        .with_context(|| format!("binding the online coach port {olcoach_addr}"))?;
    let server = Server::bind_ports(addr, trainer_addr, config)
        .with_context(|| {
            format!("binding the player port {addr} and the trainer port {trainer_addr}")
        })?
        .with_online_coach(olcoach);
    let handle = server.spawn().context("starting the server")?;
    eprintln!(
        "serving the embedded simulator: players {} trainer {} online coach {} ({} mode); Ctrl-C stops",
        handle.player_addr(),
        handle.trainer_addr(),
        handle
            .online_coach_addr()
            .map_or_else(|| "-".to_string(), |a| a.to_string()),
        if synch { "synch" } else { "real-time" }
    );
    let stats = handle.wait().context("running the server")?;
    eprintln!("stopped after {} steps", stats.steps);
    if let (Some(dir), Some(player)) = (record_dir, record_player) {
        record_game(&dir, player, &args.data_dir)?;
    }
    Ok(())
}

/// Stores the game whose `.rcg` and `.rcl` the server left in `dir` as one session, and runs
/// the flaw detectors over it.
fn record_game(
    dir: &std::path::Path,
    player: (touchline_protocol::Side, u8),
    data_dir: &super::sessions::DataDirArg,
) -> anyhow::Result<()> {
    let find = |ext: &str| -> anyhow::Result<std::path::PathBuf> {
        std::fs::read_dir(dir)
            .with_context(|| format!("reading {}", dir.display()))?
            .filter_map(Result::ok)
            .map(|e| e.path())
            .find(|p| p.extension().is_some_and(|x| x == ext))
            .ok_or_else(|| {
                anyhow::anyhow!("no .{ext} in {}: the game was not logged", dir.display())
            })
    };
    let (rcg, rcl) = (find("rcg")?, find("rcl")?);
    let game = super::rcg::GameLog::load(&rcg, Some(&rcl))?;
    let store = data_dir.open()?;
    let imported = super::rcg::import_with(&store, &game, player, &["served".to_string()])
        .with_context(|| format!("recording {}", rcg.display()))?;
    let (gf, ga) = (imported.row.goals_for, imported.row.goals_against);
    let (left, right) = if player.0 == touchline_protocol::Side::Left {
        (gf, ga)
    } else {
        (ga, gf)
    };
    println!(
        "recorded the game {} vs {} as session {} ({} cycles, score {left}-{right}; logs {} and {})",
        imported.teams.0,
        imported.teams.1,
        imported.row.id,
        imported.cycles,
        rcg.display(),
        rcl.display()
    );
    super::agent::report_recorded(&store, &imported.row)?;
    store.close();
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts(list: &[&str]) -> anyhow::Result<ServerOptions> {
        parse_options(&list.iter().map(|s| s.to_string()).collect::<Vec<_>>())
    }

    fn check_error(list: &[&str], says: &str) {
        let e = opts(list).unwrap_err().to_string();
        assert!(e.contains(says), "{e}");
    }

    #[test]
    fn check_rcssserver_options_are_read_as_rcssserver_reads_them() {
        let o = opts(&[
            "server::port=7000",
            "server::coach_port=7100",
            "server::synch_mode=true",
            "server::coach_w_referee=off",
            "server::half_time=30",
            "server::ball_decay=0.9",
            "server::auto_mode=on",
            "server::game_logging=false",
            "server::game_log_dir=\"./logs\"",
            "player::pt_max=1",
        ])
        .unwrap();
        assert_eq!(
            (o.port, o.coach_port, o.synch, o.referee),
            (Some(7000), Some(7100), Some(true), Some(false))
        );
        assert_eq!(
            o.simulated,
            vec![
                ("half_time".to_string(), 30.0),
                ("ball_decay".to_string(), 0.9)
            ]
        );
        assert!(o
            .overrides
            .server
            .contains(&("synch_mode".to_string(), "1".to_string())));
        assert!(o
            .overrides
            .server
            .contains(&("auto_mode".to_string(), "1".to_string())));
        assert!(o
            .overrides
            .server
            .contains(&("game_logging".to_string(), "0".to_string())));
        assert!(o
            .overrides
            .player
            .contains(&("pt_max".to_string(), "1".to_string())));
        check_error(
            &["server::colour=3"],
            "rcssserver 19 has no server parameter `colour`",
        );
        check_error(&["server::half_time=soon"], "`soon` is not a number");
        check_error(&["server::half_time=2.5"], "takes a whole number");
        assert!(opts(&["server::ball_speed_max=2.5"]).is_ok());
        check_error(&["server::port=70000"], "expected a port");
        check_error(&["server:port=1"], "expected server::NAME=VALUE");
        check_error(&["server::port"], "an `=` and the value");
        check_error(&["coach::port=1"], "unknown option group `coach`");
        // What it does not model is refused with its name, unless asked for what it does.
        assert_eq!(
            opts(&["server::text_logging=true"]).unwrap().text_logging,
            Some(true)
        );
        check_error(
            &["server::game_log_version=5"],
            "does not model server::game_log_version",
        );
        let o = opts(&[
            "server::game_logging=true",
            "server::game_log_dir=\"/tmp/logs\"",
        ])
        .unwrap();
        assert_eq!(
            (o.game_logging, o.game_log_dir.as_deref()),
            (Some(true), Some("/tmp/logs"))
        );
        // The online coach port, the types' parameters and extra halves are modelled now.
        let o = opts(&[
            "server::olcoach_port=7102",
            "player::player_types=5",
            "player::random_seed=42",
            "server::nr_extra_halfs=1",
        ])
        .unwrap();
        assert_eq!(o.olcoach_port, Some(7102));
        assert_eq!((o.hetero.player_types, o.hetero.random_seed), (5, 42));
        assert!(o.hetero_seed_given);
        assert_eq!(o.params.nr_extra_halfs, 1);
        check_error(&["player::player_types=0"], "at least 1");
        check_error(&["player::random_seed=1.5"], "whole number");
        // The shoot-out is played as rcssserver plays it, the referee placing the players.
        let o = opts(&["server::penalty_shoot_outs=false", "server::pen_nr_kicks=3"]).unwrap();
        assert!(!o.params.penalty.penalty_shoot_outs);
        assert_eq!(o.params.penalty.pen_nr_kicks, 3);
        check_error(
            &["server::pen_coach_moves_players=false"],
            "does not model server::pen_coach_moves_players",
        );
        // The full state is modelled: the option reaches the parameter messages, which the
        // server reads it from.
        let o = parse_options(&["server::fullstate_r=1".to_string()]).unwrap();
        assert!(o
            .overrides
            .server
            .contains(&("fullstate_r".to_string(), "1".to_string())));
    }
}
