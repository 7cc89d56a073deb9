//! `touchline sessions ...`: list, show, export, delete and repair recorded sessions, and
//! record synthetic ones for tests and demonstrations.

use anyhow::Context as _;
use clap::{Args, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};
use touchline_app::views::{SessionDetail, SessionView};
use touchline_store::blocking::Store;
use touchline_store::schema::SessionKind;
use touchline_store::synthetic::{record_synthetic, SyntheticRun};
use touchline_store::{
    DeleteOptions, ExportFormat, SessionFilter, SessionId, SessionRow, SessionStatus,
};

/// The store's location, shared by every command that touches it.
#[derive(Debug, Clone, Args)]
pub struct DataDirArg {
    /// Data directory holding the SQLite catalogue and the MCAP folder
    /// [env: TOUCHLINE_DATA_DIR] [default: ./touchline-data]. Accepted before or after the
    /// subcommands below this one.
    #[arg(long, value_name = "DIR", global = true)]
    pub data_dir: Option<PathBuf>,
}

impl DataDirArg {
    /// `--data-dir`, else `$TOUCHLINE_DATA_DIR`, else `./touchline-data`.
    pub fn resolve(&self) -> PathBuf {
        crate::cmd::data_dir_flag(self.data_dir.clone())
            .or_else(|| std::env::var_os("TOUCHLINE_DATA_DIR").map(PathBuf::from))
            .unwrap_or_else(|| PathBuf::from("./touchline-data"))
    }

    /// Opens the store (creating it when new).
    pub fn open(&self) -> anyhow::Result<Store> {
        let dir = self.resolve();
        let location = crate::cmd::store_location(&dir)?;
        Store::open_at(&location)
            .with_context(|| format!("opening the session store in {}", dir.display()))
    }
}

/// Session kinds as command-line values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum KindArg {
    /// A person played.
    Human,
    /// A rule-set agent played.
    Agent,
    /// Generated for tests and demonstrations.
    Synthetic,
    /// Imported from an rcssserver game log.
    Imported,
}

impl From<KindArg> for SessionKind {
    fn from(kind: KindArg) -> SessionKind {
        match kind {
            KindArg::Human => SessionKind::Human,
            KindArg::Agent => SessionKind::Agent,
            KindArg::Synthetic => SessionKind::Synthetic,
            KindArg::Imported => SessionKind::Imported,
        }
    }
}

/// Which sessions a command selects.
#[derive(Debug, Clone, Args)]
pub struct SelectArgs {
    /// Only sessions of this kind.
    #[arg(long, value_enum)]
    pub kind: Option<KindArg>,
    /// Only sessions of this scenario.
    #[arg(long)]
    pub scenario: Option<String>,
    /// Only sessions started at or after this date (YYYY-MM-DD or YYYY-MM-DDTHH:MM:SSZ, UTC).
    #[arg(long, value_name = "DATE")]
    pub since: Option<String>,
    /// Only sessions started before this date (YYYY-MM-DD or YYYY-MM-DDTHH:MM:SSZ, UTC).
    #[arg(long, value_name = "DATE")]
    pub until: Option<String>,
    /// Only sessions with this tag (repeat for several: all must match).
    #[arg(long = "tag", value_name = "TAG")]
    pub tags: Vec<String>,
}

impl SelectArgs {
    /// The validated store filter.
    pub fn filter(&self) -> anyhow::Result<SessionFilter> {
        let date = |d: &Option<String>| -> anyhow::Result<Option<i64>> {
            d.as_deref()
                .map(touchline_store::time::parse_date_ms)
                .transpose()
                .map_err(anyhow::Error::from)
        };
        Ok(SessionFilter {
            kind: self.kind.map(SessionKind::from),
            scenario: self.scenario.clone(),
            since_ms: date(&self.since)?,
            until_ms: date(&self.until)?,
            tags: self.tags.clone(),
            ..SessionFilter::default()
        })
    }
}

/// Output formats of `list` and `show`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ListFormat {
    /// Aligned columns for people.
    Table,
    /// A JSON array of objects.
    Json,
}

/// `SIDE:UNUM` (`l:1`, `r:10`).
pub(crate) fn parse_player(text: &str) -> anyhow::Result<(touchline_protocol::Side, u8)> {
    text.split_once(':')
        .and_then(|(s, u)| {
            let side = match s {
                "l" => touchline_protocol::Side::Left,
                "r" => touchline_protocol::Side::Right,
                _ => return None,
            };
            u.parse::<u8>()
                .ok()
                .filter(|u| (1..=11).contains(u))
                .map(|u| (side, u))
        })
        .ok_or_else(|| {
            anyhow::anyhow!("--player `{text}`: expected SIDE:UNUM, such as l:1 or r:10, or all")
        })
}

/// Export formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ExportFormatArg {
    /// A copy of the MCAP file.
    Mcap,
    /// One JSON object per message and line.
    Jsonl,
    /// An rcssserver 19 game log (`.rcg`, text version 6) of the session's ground truth, for
    /// rcssmonitor, soccerwindow2 and librcsc's log tools.
    Rcg,
}

/// Arguments of `touchline sessions`.
#[derive(Debug, Args)]
pub struct SessionsArgs {
    #[command(flatten)]
    data_dir: DataDirArg,
    #[command(subcommand)]
    command: SessionsCommand,
}

#[derive(Debug, Subcommand)]
enum SessionsCommand {
    /// List sessions (deleted ones only with --status deleted).
    List {
        #[command(flatten)]
        select: SelectArgs,
        /// Only sessions in this status.
        #[arg(long)]
        status: Option<String>,
        /// Output format.
        #[arg(long, value_enum, default_value_t = ListFormat::Table)]
        format: ListFormat,
    },
    /// Show one session and its episodes.
    Show {
        /// Session id.
        id: String,
        /// Output format (json: an array holding one object, with its episodes).
        #[arg(long, value_enum, default_value_t = ListFormat::Table)]
        format: ListFormat,
    },
    /// Write a session's recording to a file.
    Export {
        /// Session id.
        id: String,
        /// Output file.
        #[arg(long, short = 'o')]
        out: PathBuf,
        /// Output format.
        #[arg(long, value_enum, default_value_t = ExportFormatArg::Mcap)]
        format: ExportFormatArg,
    },
    /// Mark a session deleted (its row stays); --purge also removes its MCAP file.
    Delete {
        /// Session id.
        id: String,
        /// Remove the MCAP file too.
        #[arg(long)]
        purge: bool,
    },
    /// Rewrite an interrupted session's MCAP file as a valid, indexed file.
    Repair {
        /// Session id.
        id: String,
    },
    /// Store a game played anywhere from its rcssserver game log (kind `imported`): ground
    /// truth from the `.rcg`, one player's commands from the `.rcl` when given.
    Import {
        /// The game log (`.rcg`, text version 6 as rcssserver 19 writes it).
        rcg: PathBuf,
        /// The server's text log of the same game (`.rcl`): the chosen player's commands.
        #[arg(long)]
        rcl: Option<PathBuf>,
        /// The player the session follows, as SIDE:UNUM (`l:1`, `r:10`), or `all`: one
        /// session per player in the game, so the stuck-loop detectors judge each.
        #[arg(long, default_value = "l:1")]
        player: String,
    },
    /// Record a synthetic one-against-four session (kind `synthetic`: not real play).
    RecordSynthetic {
        /// Cycles to record.
        #[arg(long, default_value_t = 1000)]
        cycles: u64,
        /// Seed of the generator.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Scenario name.
        #[arg(long, default_value = "synthetic-1v4")]
        scenario: String,
        /// Tags (repeatable).
        #[arg(long = "tag", value_name = "TAG")]
        tags: Vec<String>,
    },
}

fn parse_id(text: &str) -> anyhow::Result<SessionId> {
    Ok(text.parse::<SessionId>()?)
}

fn print_table(rows: &[SessionRow]) {
    let header = [
        "ID", "KIND", "SCENARIO", "STATUS", "CYCLES", "STARTED", "RESULT", "TAGS", "MCAP",
    ];
    let lines: Vec<[String; 9]> = rows
        .iter()
        .map(|r| {
            [
                r.id.to_string(),
                r.kind.as_str().to_string(),
                r.scenario.clone(),
                r.status.as_str().to_string(),
                r.cycles.to_string(),
                touchline_store::time::format_ms(r.started_at_ms),
                r.result.map_or("-", |o| o.as_str()).to_string(),
                if r.tags.is_empty() {
                    "-".to_string()
                } else {
                    r.tags.join(",")
                },
                r.mcap_path.display().to_string(),
            ]
        })
        .collect();
    let mut widths = header.map(str::len);
    for line in &lines {
        for (w, cell) in widths.iter_mut().zip(line) {
            *w = (*w).max(cell.len());
        }
    }
    let print = |cells: &[String]| {
        let text: Vec<String> = cells
            .iter()
            .zip(widths)
            .map(|(c, w)| format!("{c:<w$}"))
            .collect();
        println!("{}", text.join("  ").trim_end());
    };
    print(&header.map(String::from));
    for line in &lines {
        print(line);
    }
}

/// The fields `show --format table` prints, in this order.
const SHOW_KEYS: [&str; 22] = [
    "id",
    "kind",
    "scenario",
    "status",
    "cycles",
    "started_at",
    "ended_at",
    "result",
    "goals_for",
    "goals_against",
    "seed",
    "policy",
    "rule_set_version",
    "server_mode",
    "server_address",
    "protocol_version",
    "controlled_side",
    "controlled_unum",
    "tags",
    "mcap_path",
    "mcap_size_bytes",
    "repaired_at",
];

fn show_session(store: &Store, id: SessionId, format: ListFormat) -> anyhow::Result<()> {
    let row = store.session(id)?;
    let episodes = store.episodes(id)?;
    match format {
        ListFormat::Json => {
            let detail = SessionDetail {
                session: SessionView::from(row),
                episodes,
            };
            println!("{}", serde_json::to_string_pretty(&[detail])?);
        }
        ListFormat::Table => {
            let object = serde_json::to_value(SessionView::from(row))?;
            for key in SHOW_KEYS {
                let text = match &object[key] {
                    serde_json::Value::String(s) => s.clone(),
                    serde_json::Value::Null => "-".to_string(),
                    serde_json::Value::Array(items) if key == "tags" => items
                        .iter()
                        .filter_map(serde_json::Value::as_str)
                        .collect::<Vec<_>>()
                        .join(","),
                    other => other.to_string(),
                };
                println!("{key:<17} {text}");
            }
            println!("episodes          {}", episodes.len());
            for e in &episodes {
                println!(
                    "  #{:<4} cycles {:>6}..{:<6} {:<10} goals {}-{}",
                    e.index,
                    e.first_cycle,
                    e.last_cycle,
                    e.outcome.as_str(),
                    e.goals_for,
                    e.goals_against
                );
            }
        }
    }
    Ok(())
}

fn print_rows(rows: &[SessionRow], format: ListFormat) -> anyhow::Result<()> {
    match format {
        ListFormat::Table => print_table(rows),
        ListFormat::Json => {
            let array: Vec<SessionView> = rows.iter().cloned().map(SessionView::from).collect();
            println!("{}", serde_json::to_string_pretty(&array)?);
        }
    }
    Ok(())
}

fn display(path: &Path) -> String {
    path.display().to_string()
}

/// Runs `touchline sessions`.
pub fn run(args: SessionsArgs) -> anyhow::Result<()> {
    let store = args.data_dir.open()?;
    match args.command {
        SessionsCommand::List {
            select,
            status,
            format,
        } => {
            let mut filter = select.filter()?;
            filter.status = status.as_deref().map(SessionStatus::parse).transpose()?;
            let rows = store.sessions(&filter)?;
            print_rows(&rows, format)?;
        }
        SessionsCommand::Show { id, format } => show_session(&store, parse_id(&id)?, format)?,
        SessionsCommand::Export { id, out, format } => {
            let id = parse_id(&id)?;
            let format = match format {
                ExportFormatArg::Mcap => ExportFormat::Mcap,
                ExportFormatArg::Jsonl => ExportFormat::Jsonl,
                ExportFormatArg::Rcg => {
                    let row = store.session(id)?;
                    anyhow::ensure!(!row.purged, "session {id}: its file was purged");
                    let (bytes, shows) = crate::cmd::rcg::export(&row, &out)
                        .with_context(|| format!("exporting session {id} to {}", display(&out)))?;
                    println!(
                        "exported session {id} to {} as an rcssserver game log ({shows} cycles, {bytes} bytes)",
                        display(&out)
                    );
                    return Ok(());
                }
            };
            let bytes = store
                .export_session(id, &out, format)
                .with_context(|| format!("exporting session {id} to {}", display(&out)))?;
            println!("exported session {id} to {} ({bytes} bytes)", display(&out));
        }
        SessionsCommand::Delete { id, purge } => {
            let row = store.delete_session(parse_id(&id)?, DeleteOptions { purge })?;
            let what = if row.purged {
                "deleted and purged"
            } else {
                "deleted (file kept)"
            };
            println!("session {} {what}", row.id);
        }
        SessionsCommand::Repair { id } => {
            let report = store.repair_session(parse_id(&id)?)?;
            println!(
                "repaired session {}: {} cycles, {} messages kept; {} -> {} bytes{}",
                report.id,
                report.cycles,
                report.messages,
                report.size_before_bytes,
                report.size_after_bytes,
                report
                    .stopped_early
                    .map(|s| format!(" (old file stopped at: {s})"))
                    .unwrap_or_default()
            );
        }
        SessionsCommand::Import { rcg, rcl, player } => {
            let game = crate::cmd::rcg::GameLog::load(&rcg, rcl.as_deref())
                .with_context(|| format!("importing {}", display(&rcg)))?;
            let players = if player == "all" {
                game.players()
            } else {
                vec![parse_player(&player)?]
            };
            for (side, unum) in players {
                let who = format!("{}:{unum}", side.letter());
                let imported = crate::cmd::rcg::import(&store, &game, (side, unum))
                    .with_context(|| format!("importing {} for {who}", display(&rcg)))?;
                println!(
                    "imported {} as session {} (kind imported, {} vs {}, {} cycles, {} commands of {who}, score {}-{})",
                    display(&rcg),
                    imported.row.id,
                    imported.teams.0,
                    imported.teams.1,
                    imported.cycles,
                    imported.commands,
                    imported.row.goals_for,
                    imported.row.goals_against
                );
            }
        }
        SessionsCommand::RecordSynthetic {
            cycles,
            seed,
            scenario,
            tags,
        } => {
            let mut run = SyntheticRun::new(seed, Some(cycles));
            run.scenario = scenario;
            run.tags = tags;
            let row = record_synthetic(&store, &run, |_| {})?;
            println!(
                "recorded synthetic session {} ({} cycles) in {}",
                row.id,
                row.cycles,
                display(&row.mcap_path)
            );
        }
    }
    store.close();
    Ok(())
}
