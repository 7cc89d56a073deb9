//! `touchline flaws ...`: re-run the flaw detectors over stored sessions (`rescan`), print
//! flaw statistics (`stats`, `top-rules`), list a session's flaws (`list`), and measure the
//! escape mechanism with and without it on the same seeds (`escape-eval`).

use super::sessions::{DataDirArg, KindArg};
use anyhow::{bail, Context as _};
use clap::{Args, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};
use touchline_agent::demonstrator::DemonstratorConfig;
use touchline_agent::policy::PolicySpec;
use touchline_agent::scenario::ScenarioKind;
use touchline_app::policy::PolicyMaker;
use touchline_app::rescan::StoredCycleDetector;
use touchline_app::views::FlawStatView;
use touchline_flaws::{compare_escape, EscapeConfig, FlawConfig, FlawKind, VariantSummary};
use touchline_store::flaws::{FlawGroupBy, FlawStatsQuery};
use touchline_store::schema::SessionKind;
use touchline_store::{SessionFilter, SessionId, Store};

/// Arguments of `touchline flaws`.
#[derive(Debug, Args)]
pub struct FlawsArgs {
    #[command(flatten)]
    data_dir: DataDirArg,
    #[command(subcommand)]
    command: FlawsCommand,
}

#[derive(Debug, Subcommand)]
enum FlawsCommand {
    /// Re-run the detectors over stored sessions, replacing each session's flaws.
    Rescan(RescanArgs),
    /// Flaws per 1,000 cycles and trials with a flaw, grouped.
    Stats(StatsArgs),
    /// The rules that fire most often inside flaw windows.
    TopRules(TopRulesArgs),
    /// The flaws of one session.
    List(ListArgs),
    /// Play the same seeds with and without the escape mechanism and compare.
    EscapeEval(EscapeEvalArgs),
}

#[derive(Debug, Args)]
struct RescanArgs {
    /// Rescan this session.
    #[arg(
        long,
        value_name = "ID",
        conflicts_with = "all",
        required_unless_present = "all"
    )]
    session: Option<String>,
    /// Rescan every session that is not recording, deleted or purged.
    #[arg(long)]
    all: bool,
    /// Detector thresholds: a TOML (`.toml`) or JSON file of `FlawConfig` fields (missing
    /// ones keep their defaults).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
}

/// Groupings of `stats`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ByArg {
    /// Rule-set version.
    Version,
    /// Scenario.
    Scenario,
    /// Flaw kind.
    Kind,
    /// Rule that fired inside the flaw.
    Rule,
}

/// Output formats of `stats` and `top-rules`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum FormatArg {
    /// Aligned columns for people.
    Table,
    /// A JSON array of objects.
    Json,
    /// Comma-separated values with a header line.
    Csv,
}

#[derive(Debug, Args)]
struct StatsArgs {
    /// How to group.
    #[arg(long, value_enum, default_value_t = ByArg::Kind)]
    by: ByArg,
    /// Output format.
    #[arg(long, value_enum, default_value_t = FormatArg::Table)]
    format: FormatArg,
    /// Only sessions of this kind.
    #[arg(long, value_enum)]
    session_kind: Option<KindArg>,
}

#[derive(Debug, Args)]
struct TopRulesArgs {
    /// At most this many rules.
    #[arg(long, default_value_t = 10)]
    limit: u32,
    /// Output format.
    #[arg(long, value_enum, default_value_t = FormatArg::Table)]
    format: FormatArg,
    /// Only sessions of this kind.
    #[arg(long, value_enum)]
    session_kind: Option<KindArg>,
}

#[derive(Debug, Args)]
struct ListArgs {
    /// The session.
    #[arg(long, value_name = "ID")]
    session: String,
}

#[derive(Debug, Args)]
struct EscapeEvalArgs {
    /// The policy: `rules:PATH` (Weka PART text or Touchline JSON), `demonstrator` or `idle`.
    #[arg(long)]
    policy: String,
    /// The scenario: find-ball, dribble-static or match.
    #[arg(long, default_value = "dribble-static")]
    scenario: String,
    /// Episodes (seeds `seed`, `seed + 1`, ...).
    #[arg(long, default_value_t = 20)]
    episodes: u32,
    /// First seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Random actions after each detection.
    #[arg(long, default_value_t = EscapeConfig::default().random_cycles)]
    random_cycles: u32,
    /// Detector thresholds (TOML or JSON), for both the escape and the judging.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = FormatArg::Table)]
    format: FormatArg,
}

/// Runs `touchline flaws`.
pub fn run(args: FlawsArgs) -> anyhow::Result<()> {
    match args.command {
        FlawsCommand::Rescan(a) => with_store(&args.data_dir, |store| rescan(store, &a)),
        FlawsCommand::Stats(a) => with_store(&args.data_dir, |store| stats(store, &a)),
        FlawsCommand::TopRules(a) => with_store(&args.data_dir, |store| top_rules(store, &a)),
        FlawsCommand::List(a) => with_store(&args.data_dir, |store| list(store, &a)),
        FlawsCommand::EscapeEval(a) => escape_eval(&a),
    }
}

/// Opens the async store on a runtime of our own and runs `f` on it.
fn with_store<F, Fut>(data_dir: &DataDirArg, f: F) -> anyhow::Result<()>
where
    F: FnOnce(Store) -> Fut,
    Fut: std::future::Future<Output = anyhow::Result<()>>,
{
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    let dir = data_dir.resolve();
    runtime.block_on(async move {
        let store = Store::open(&dir)
            .await
            .with_context(|| format!("opening the session store in {}", dir.display()))?;
        let result = f(store.clone()).await;
        store.close().await;
        result
    })
}

/// Reads a `FlawConfig` from a TOML (`.toml`) or JSON file, or the defaults; missing fields
/// keep their defaults, unknown ones are refused.
pub fn load_config(path: Option<&Path>) -> anyhow::Result<FlawConfig> {
    let Some(path) = path else {
        return Ok(FlawConfig::default());
    };
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading the flaw config {}", path.display()))?;
    if path.extension().is_some_and(|e| e == "toml") {
        let config: FlawConfig =
            toml::from_str(&text).with_context(|| format!("flaw config {}", path.display()))?;
        config
            .validate()
            .with_context(|| format!("flaw config {}", path.display()))?;
        Ok(config)
    } else {
        FlawConfig::from_json(&text).with_context(|| format!("flaw config {}", path.display()))
    }
}

async fn rescan(store: Store, args: &RescanArgs) -> anyhow::Result<()> {
    let config = load_config(args.config.as_deref())?;
    let ids: Vec<SessionId> = match &args.session {
        Some(text) => vec![text.parse::<SessionId>()?],
        None => store
            .sessions(&SessionFilter::default())
            .await?
            .into_iter()
            .filter(|s| s.status != touchline_store::SessionStatus::Recording && !s.purged)
            .map(|s| s.id)
            .collect(),
    };
    let mut total = (0u64, 0u64, 0u64);
    for id in ids {
        let mut detector = StoredCycleDetector::new(config.clone())?;
        let report = match store.rescan_session(id, &mut detector).await {
            // Rescanning every session skips summaries (their flaws stay as found live);
            // asking for one by id says why it cannot be.
            Err(touchline_store::StoreError::SummaryOnly(_)) if args.session.is_none() => {
                println!("session {id}: recorded as a summary, its flaws kept");
                continue;
            }
            other => other.with_context(|| format!("rescanning session {id}"))?,
        };
        println!(
            "session {id}: {} cycles, {} flaws (was {}){}",
            report.cycles,
            report.inserted,
            report.removed,
            report
                .stopped_early
                .as_deref()
                .map(|s| format!(", file read up to: {s}"))
                .unwrap_or_default()
        );
        total.0 += 1;
        total.1 += report.inserted;
        total.2 += report.removed;
    }
    println!(
        "rescanned {} sessions with config {}: {} flaws (was {})",
        total.0,
        config.content_hash(),
        total.1,
        total.2
    );
    Ok(())
}

fn group_by(by: ByArg) -> FlawGroupBy {
    match by {
        ByArg::Version => FlawGroupBy::Version,
        ByArg::Scenario => FlawGroupBy::Scenario,
        ByArg::Kind => FlawGroupBy::Kind,
        ByArg::Rule => FlawGroupBy::Rule,
    }
}

async fn stats(store: Store, args: &StatsArgs) -> anyhow::Result<()> {
    let by = group_by(args.by);
    let rows = store
        .flaw_stats(&FlawStatsQuery {
            by,
            session_kind: args.session_kind.map(SessionKind::from),
        })
        .await?;
    let header = [
        by.as_str(),
        "flaws",
        "cycles",
        "flaws_per_1000_cycles",
        "trials",
        "trials_with_flaw",
        "share_of_trials_with_flaw",
    ];
    let cells: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.key.to_string(),
                r.flaws.to_string(),
                r.cycles.to_string(),
                format!("{:.3}", r.flaws_per_1000_cycles()),
                r.trials.to_string(),
                r.trials_with_flaw.to_string(),
                format!("{:.1}%", 100.0 * r.share_of_trials_with_flaw()),
            ]
        })
        .collect();
    match args.format {
        FormatArg::Json => {
            let values: Vec<FlawStatView> = rows
                .iter()
                .map(|row| FlawStatView {
                    by,
                    row: row.clone(),
                })
                .collect();
            println!("{}", serde_json::to_string_pretty(&values)?);
        }
        FormatArg::Csv => print_csv(&header, &cells),
        FormatArg::Table => print_table(&header, &cells),
    }
    Ok(())
}

async fn top_rules(store: Store, args: &TopRulesArgs) -> anyhow::Result<()> {
    let rows = store
        .top_flaw_rules(args.session_kind.map(SessionKind::from), args.limit)
        .await?;
    match args.format {
        FormatArg::Json => println!("{}", serde_json::to_string_pretty(&rows)?),
        format => {
            let header = ["rule_set_version", "rule_index", "fired_count", "flaws"];
            let cells: Vec<Vec<String>> = rows
                .iter()
                .map(|r| {
                    vec![
                        r.rule_set_version.to_string(),
                        r.rule_index.to_string(),
                        r.fired_count.to_string(),
                        r.flaws.to_string(),
                    ]
                })
                .collect();
            if format == FormatArg::Csv {
                print_csv(&header, &cells);
            } else {
                print_table(&header, &cells);
            }
        }
    }
    Ok(())
}

async fn list(store: Store, args: &ListArgs) -> anyhow::Result<()> {
    let id: SessionId = args.session.parse()?;
    let flaws = store.flaws(id).await?;
    println!("{}", serde_json::to_string_pretty(&flaws)?);
    Ok(())
}

fn print_table(header: &[&str], cells: &[Vec<String>]) {
    let mut widths: Vec<usize> = header.iter().map(|h| h.len()).collect();
    for row in cells {
        for (w, c) in widths.iter_mut().zip(row) {
            *w = (*w).max(c.len());
        }
    }
    let line = |row: Vec<&str>| {
        row.iter()
            .zip(&widths)
            .enumerate()
            .map(|(i, (c, w))| {
                if i == 0 {
                    format!("{c:<w$}")
                } else {
                    format!("{c:>w$}")
                }
            })
            .collect::<Vec<_>>()
            .join("  ")
    };
    println!("{}", line(header.to_vec()));
    for row in cells {
        println!("{}", line(row.iter().map(String::as_str).collect()));
    }
}

fn csv_field(c: &str) -> String {
    if c.contains([',', '"', '\n']) {
        format!("\"{}\"", c.replace('"', "\"\""))
    } else {
        c.to_string()
    }
}

fn print_csv(header: &[&str], cells: &[Vec<String>]) {
    println!("{}", header.join(","));
    for row in cells {
        println!(
            "{}",
            row.iter()
                .map(|c| csv_field(c))
                .collect::<Vec<_>>()
                .join(",")
        );
    }
}

fn escape_eval(args: &EscapeEvalArgs) -> anyhow::Result<()> {
    let spec: PolicySpec = args.policy.parse()?;
    let rules = match &spec {
        PolicySpec::Rules(path) => Some(crate::cmd::load_rule_file(path)?),
        PolicySpec::Demonstrator | PolicySpec::Idle => None,
        PolicySpec::Static | PolicySpec::Zone => {
            bail!("`{spec}` is a team policy; escape-eval plays one striker (rules:PATH, demonstrator, idle)")
        }
    };
    let maker = PolicyMaker::new(&spec, rules.as_ref())?;
    let scenario: ScenarioKind = args.scenario.parse()?;
    let config = load_config(args.config.as_deref())?;
    let escape = EscapeConfig {
        random_cycles: args.random_cycles,
        detectors: config.clone(),
        ..EscapeConfig::default()
    };
    let comparison = compare_escape(
        scenario,
        args.seed,
        args.episodes,
        &mut |seed| {
            maker.make(DemonstratorConfig {
                seed,
                ..DemonstratorConfig::default()
            })
        },
        &escape,
        &config,
    )?;
    let variants = [
        ("without", VariantSummary::of(&comparison.without)),
        ("with-escape", VariantSummary::of(&comparison.with)),
    ];
    let mut header = vec![
        "variant",
        "episodes",
        "goals",
        "episodes_with_flaw",
        "flaws",
        "flaws_per_1000_cycles",
        "cycles",
        "flawed_cycles",
        "escapes",
    ];
    header.extend(FlawKind::ALL.iter().map(|k| k.as_str()));
    let cells: Vec<Vec<String>> = variants
        .iter()
        .map(|(name, s)| {
            let mut row = vec![
                name.to_string(),
                s.episodes.to_string(),
                s.goals.to_string(),
                s.episodes_with_flaw.to_string(),
                s.flaws().to_string(),
                format!("{:.3}", s.flaws_per_1000_cycles()),
                s.cycles.to_string(),
                s.flawed_cycles.to_string(),
                s.escapes.to_string(),
            ];
            row.extend(s.flaws_by_kind.iter().map(u32::to_string));
            row
        })
        .collect();
    match args.format {
        FormatArg::Json => {
            // The same fields as the table's columns, from the summaries themselves.
            let values: Vec<serde_json::Value> = variants
                .iter()
                .map(|(name, s)| {
                    let mut v = serde_json::json!({
                        "variant": name,
                        "episodes": s.episodes,
                        "goals": s.goals,
                        "episodes_with_flaw": s.episodes_with_flaw,
                        "flaws": s.flaws(),
                        "flaws_per_1000_cycles": (s.flaws_per_1000_cycles() * 1000.0).round() / 1000.0,
                        "cycles": s.cycles,
                        "flawed_cycles": s.flawed_cycles,
                        "escapes": s.escapes,
                    });
                    for (kind, n) in FlawKind::ALL.iter().zip(&s.flaws_by_kind) {
                        v[kind.as_str()] = serde_json::json!(n);
                    }
                    v
                })
                .collect();
            println!("{}", serde_json::to_string_pretty(&values)?);
        }
        FormatArg::Csv => print_csv(&header, &cells),
        FormatArg::Table => {
            println!(
                "policy {} on {} seeds {}..{} (escape: {} random actions per detection)",
                spec,
                scenario,
                args.seed,
                args.seed + u64::from(args.episodes.saturating_sub(1)),
                args.random_cycles
            );
            print_table(&header, &cells);
        }
    }
    Ok(())
}
