//! The `touchline` binary: a thin clap front end over the library crates.

mod cmd;
mod progress;

use clap::{Parser, Subcommand};

/// Record-replay observability for behavioural cloning in RoboCup 2D soccer.
#[derive(Debug, Parser)]
#[command(name = "touchline", version, about)]
struct Cli {
    /// The data directory (the embedded SQLite catalogue and MCAP folder, unless --catalogue
    /// and --mcap-dir say otherwise) for every command that opens the store; the same flag after the subcommand wins [env: TOUCHLINE_DATA_DIR] [default:
    /// ./touchline-data].
    #[arg(long, value_name = "DIR")]
    data_dir: Option<std::path::PathBuf>,
    /// The catalogue for every command that opens the store: `postgres://USER@HOST/DB` (one
    /// several machines share) or a SQLite file; accepted before or after any subcommand
    /// [env: TOUCHLINE_CATALOGUE] [default: the SQLite file in the data directory].
    #[arg(long, global = true, value_name = "URL")]
    catalogue: Option<String>,
    /// The folder of MCAP files (with a shared catalogue: the folder every machine mounts);
    /// accepted before or after any subcommand [env: TOUCHLINE_MCAP_DIR] [default:
    /// DATA_DIR/mcap].
    #[arg(long, global = true, value_name = "DIR")]
    mcap_dir: Option<std::path::PathBuf>,
    /// No progress on stderr (long commands otherwise draw a bar on a terminal, or write a
    /// line every few seconds); accepted before or after any subcommand.
    #[arg(long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// The embedded simulator: episodes, command scripts, serving the rcssserver protocol.
    Sim(cmd::sim::SimArgs),
    /// Learn a PART rule list from an ARFF file, as Weka 3.6's PART does.
    Train(cmd::train::TrainArgs),
    /// Flawed behaviours: rescan sessions, statistics, the escape mechanism's effect.
    Flaws(cmd::flaws::FlawsArgs),
    /// Recorded sessions: list, show, export, delete, repair, record-synthetic.
    Sessions(cmd::sessions::SessionsArgs),
    /// Data sets of (attributes, action) instances: build from sessions, import ARFF.
    Dataset(cmd::dataset::DatasetArgs),
    /// Run the trainer's scenarios (find-ball, dribble-static, match) with a policy.
    Run(cmd::run::RunArgs),
    /// The daemon: HTTP API, live sessions, rule-set registry, jobs, nightly retrain.
    Serve(cmd::serve::ServeArgs),
    /// Train, evaluate against the champion, and promote when better.
    Retrain(cmd::retrain::RetrainArgs),
    /// The whole loop on synthetic demonstrations, ending with a table like the paper's Table 3.
    Demo(cmd::demo::DemoArgs),
    /// The paper's experiments, end to end: `paper table3` reproduces its Table 3.
    Paper(cmd::paper::PaperArgs),
    /// Play a policy as one player on an rcssserver-protocol server over UDP (a real
    /// rcssserver or `touchline sim serve`), optionally with a trainer and recording.
    Agent(cmd::agent::AgentArgs),
    /// Connect a scenario's team (the zone defence or the static 11) to an rcssserver-protocol
    /// server as player clients, deciding from the server's full state or the players' sights.
    Team(cmd::team::TeamArgs),
    /// Open a recorded session in a rerun viewer (spawned, or one already running).
    View(cmd::view::ViewArgs),
    /// Write a recorded session as a rerun `.rrd` recording.
    ExportRrd(cmd::view::ExportRrdArgs),
    /// An evaluation worker: claim queued evaluation episodes from the catalogue, play,
    /// record and store them (any number, on any machine sharing the catalogue).
    Worker(cmd::worker::WorkerArgs),
}

fn main() -> std::process::ExitCode {
    init_tracing();
    quiet_on_broken_pipe();
    let cli = Cli::parse();
    progress::set_quiet(cli.quiet);
    if let Some(dir) = cli.data_dir {
        cmd::set_top_data_dir(dir);
    }
    cmd::set_store_flags(cli.catalogue, cli.mcap_dir);
    let result = match cli.command {
        Command::Sim(args) => cmd::sim::run(args),
        Command::Train(args) => cmd::train::run(args),
        Command::Flaws(args) => cmd::flaws::run(args),
        Command::Sessions(args) => cmd::sessions::run(args),
        Command::Dataset(args) => cmd::dataset::run(args),
        Command::Run(args) => cmd::run::run(args),
        Command::Serve(args) => cmd::serve::run(args),
        Command::Retrain(args) => cmd::retrain::run(args),
        Command::Demo(args) => cmd::demo::run(args),
        Command::Paper(args) => cmd::paper::run(args),
        Command::Agent(args) => cmd::agent::run(args),
        Command::Team(args) => cmd::team::run(args),
        Command::View(args) => cmd::view::run(args),
        Command::ExportRrd(args) => cmd::view::run_export(args),
        Command::Worker(args) => cmd::worker::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) if is_broken_pipe(&err) => std::process::ExitCode::from(BROKEN_PIPE_EXIT),
        Err(err) => {
            eprintln!("error: {}", error_text(&err));
            std::process::ExitCode::FAILURE
        }
    }
}

/// The error and its causes, each said once. Library errors whose message already prints
/// their source (`{path}: {source}`) would otherwise show it twice in the chain
/// (`… (os error 2): … (os error 2)`), SQLite's three times: a cause the text so far
/// already contains is left out.
fn error_text(err: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in err.chain() {
        let text = cause.to_string();
        if out.is_empty() {
            out = text;
        } else if !out.contains(&text) {
            out.push_str(": ");
            out.push_str(&text);
        }
    }
    out
}

/// The exit status of a tool killed by SIGPIPE, as shells report it (128 + 13).
const BROKEN_PIPE_EXIT: u8 = 141;

/// A command that writes with `?` stops at the closed pipe with this error.
fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// `touchline sessions list | head` closes stdout early; Rust ignores SIGPIPE, so the next
/// `println!` panics. End quietly, as a tool killed by SIGPIPE would, instead of printing a
/// panic message for what is the reader's choice.
fn quiet_on_broken_pipe() {
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let text = info.payload_as_str().unwrap_or("");
        if text.starts_with("failed printing to stdout") && text.contains("Broken pipe") {
            std::process::exit(i32::from(BROKEN_PIPE_EXIT));
        }
        default_hook(info);
    }));
}

/// Logs go to stderr so that stdout stays scriptable; `RUST_LOG` selects the level.
fn init_tracing() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn"));
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .init();
}
