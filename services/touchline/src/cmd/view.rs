//! `touchline view SESSION` (open a session in a rerun viewer, spawned or running),
//! `touchline export-rrd SESSION -o FILE` (write it as an `.rrd` recording), and the daemon's
//! bridge to the viewer (`.rrd` downloads, streams that follow live sessions).

use crate::cmd::sessions::DataDirArg;
use crate::progress::Progress;
use anyhow::Context as _;
use clap::Args;
use std::path::{Path, PathBuf};
use touchline_daemon::viewing::{SessionViewer, ViewContext, ViewSent, ViewerFailure, FOLLOW_POLL};
use touchline_store::{ReadMode, SessionId, Store, StoreError};
use touchline_viewer::{export, follow, SessionView, Snapshot, ViewOptions, ViewerTarget};

/// Which session, and how to draw it.
#[derive(Debug, Clone, Args)]
pub struct SessionArgs {
    /// A catalogue session id, or the path of a session's `.mcap` file (then without flaws).
    #[arg(value_name = "SESSION")]
    session: String,
    #[command(flatten)]
    data_dir: DataDirArg,
    /// The controlled agent's team name as `see` messages show it (default: learnt from
    /// the ground truth).
    #[arg(long, value_name = "NAME")]
    own_team: Option<String>,
    /// Ghosts fade out over this many cycles since last seen.
    #[arg(long, default_value_t = 100, value_name = "CYCLES")]
    ghost_fade_cycles: u32,
}

/// `touchline view`.
#[derive(Debug, Clone, Args)]
pub struct ViewArgs {
    #[command(flatten)]
    session: SessionArgs,
    /// Stream to a running viewer at this URL (e.g. `rerun+http://127.0.0.1:9876/proxy`)
    /// instead of spawning `rerun` from PATH.
    #[arg(long, value_name = "URL")]
    connect: Option<String>,
}

/// `touchline export-rrd`.
#[derive(Debug, Clone, Args)]
pub struct ExportRrdArgs {
    #[command(flatten)]
    session: SessionArgs,
    /// The `.rrd` file to write.
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    output: PathBuf,
}

/// Opens the session in a viewer.
pub fn run(args: ViewArgs) -> anyhow::Result<()> {
    let target = match args.connect {
        Some(url) => ViewerTarget::Connect(url),
        None => ViewerTarget::Spawn,
    };
    send(&args.session, &target)
}

/// Writes the session as an `.rrd` file.
pub fn run_export(args: ExportRrdArgs) -> anyhow::Result<()> {
    send(&args.session, &ViewerTarget::File(args.output))
}

fn send(args: &SessionArgs, target: &ViewerTarget) -> anyhow::Result<()> {
    let progress = Progress::fraction("export-rrd");
    progress.set_fraction(0.0, "reading the session");
    let view = load(args)?;
    let options = ViewOptions {
        own_team: args.own_team.clone(),
        ghost_fade_cycles: args.ghost_fade_cycles,
        ..ViewOptions::default()
    };
    // Reading the MCAP file is about half the work, building and writing the recording the
    // other half.
    progress.set_fraction(
        0.5,
        &format!("writing {} cycles to {target}", view.cycles.len()),
    );
    let summary = export(&view, &options, target)
        .with_context(|| format!("sending session {} to {target}", args.session))?;
    progress.finish();
    let rows: usize = summary.rows.values().sum();
    println!(
        "sent session {} ({} cycles, {} entities, {rows} rows, {} flaw windows) to {target}",
        view.metadata.session_id,
        summary.cycles,
        summary.rows.len(),
        view.flaws.len()
    );
    Ok(())
}

/// The daemon's way into the viewer: `.rrd` downloads and streams to running viewers, live
/// sessions followed while they record (`touchline serve` plugs it into the daemon's config).
#[derive(Debug, Default)]
pub struct RerunBridge;

fn failure(e: touchline_viewer::ViewerError) -> ViewerFailure {
    match e {
        touchline_viewer::ViewerError::Store(StoreError::UnknownSession(id)) => {
            ViewerFailure::NotFound(id)
        }
        other => ViewerFailure::Failed(other.to_string()),
    }
}

fn sent_of(summary: &touchline_viewer::ExportSummary, parts: usize) -> ViewSent {
    ViewSent {
        cycles: summary.cycles as u64,
        rows: summary.rows.values().sum::<usize>() as u64,
        parts: parts as u64,
    }
}

impl SessionViewer for RerunBridge {
    fn write_rrd(
        &self,
        ctx: &ViewContext<'_>,
        id: SessionId,
        out: &Path,
    ) -> Result<ViewSent, ViewerFailure> {
        let view = ctx
            .handle
            .block_on(SessionView::load(ctx.store, id))
            .map_err(failure)?;
        let summary = export(
            &view,
            &ViewOptions::default(),
            &ViewerTarget::File(out.to_path_buf()),
        )
        .map_err(failure)?;
        Ok(sent_of(&summary, 1))
    }

    fn stream(
        &self,
        ctx: &ViewContext<'_>,
        id: SessionId,
        url: &str,
    ) -> Result<ViewSent, ViewerFailure> {
        let look = || {
            // Asked before reading: once it says finished, this read holds everything.
            let finished = (ctx.finished)();
            let view = ctx.handle.block_on(SessionView::load(ctx.store, id))?;
            Ok(Snapshot { view, finished })
        };
        let followed = follow(
            &ViewerTarget::Connect(url.to_string()),
            &ViewOptions::default(),
            FOLLOW_POLL,
            ctx.stop,
            look,
            |s| (ctx.progress)(sent_of(&s.sent, s.parts)),
        )
        .map_err(failure)?;
        Ok(sent_of(&followed.sent, followed.parts))
    }
}

fn load(args: &SessionArgs) -> anyhow::Result<SessionView> {
    let as_path = Path::new(&args.session);
    if as_path.extension().is_some_and(|e| e == "mcap") || as_path.is_file() {
        return SessionView::read(as_path, ReadMode::Tolerant)
            .with_context(|| format!("reading session file {}", as_path.display()));
    }
    let id: SessionId = args.session.parse().with_context(|| {
        format!(
            "SESSION `{}`: expected a session id or a .mcap file",
            args.session
        )
    })?;
    let dir = args.data_dir.resolve();
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    let location = crate::cmd::store_location(&dir)?;
    runtime.block_on(async {
        let store = Store::open_at(&location)
            .await
            .with_context(|| format!("opening the session store in {}", dir.display()))?;
        let view = SessionView::load(&store, id)
            .await
            .with_context(|| format!("loading session {id}"));
        store.close().await;
        view
    })
}

#[cfg(test)]
mod tests {
    //! The command-line path end to end, in process: `sessions record-synthetic`, `flaws
    //! rescan`, `export-rrd ID -o FILE` parsed by the binary's own clap definitions, then the
    //! file checked with the pinned `rerun rrd verify` and `rerun rrd print`.

    use crate::{Cli, Command};
    use clap::Parser as _;
    use std::path::Path;

    fn touchline(args: &[&str]) -> anyhow::Result<()> {
        let cli = Cli::try_parse_from(std::iter::once("touchline").chain(args.iter().copied()))?;
        match cli.command {
            Command::Sessions(a) => crate::cmd::sessions::run(a),
            Command::Flaws(a) => crate::cmd::flaws::run(a),
            Command::ExportRrd(a) => super::run_export(a),
            other => anyhow::bail!("not used here: {other:?}"),
        }
    }

    fn rerun(args: &[&str], rrd: &Path) -> String {
        let out = std::process::Command::new("rerun")
            .args(args)
            .arg(rrd)
            .output()
            .unwrap_or_else(|e| {
                panic!("cannot run `rerun` ({e}); install it: pip install rerun-sdk==0.36.3")
            });
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            out.status.success(),
            "rerun {args:?}: {}\n{text}",
            out.status
        );
        text
    }

    #[test]
    fn export_rrd_writes_a_recording_rerun_verifies() {
        let dir = tempfile::tempdir().unwrap();
        let data = dir.path().join("data");
        let data = data.to_str().unwrap();
        let rrd = dir.path().join("f.rrd");
        let rrd_arg = rrd.to_str().unwrap();
        touchline(&[
            "sessions",
            "--data-dir",
            data,
            "record-synthetic",
            "--seed",
            "7",
            "--cycles",
            "120",
        ])
        .unwrap();
        touchline(&["flaws", "rescan", "--data-dir", data, "--session", "1"]).unwrap();
        touchline(&["export-rrd", "1", "--data-dir", data, "-o", rrd_arg]).unwrap();

        let verify = rerun(&["rrd", "verify"], &rrd);
        assert!(verify.contains("1 file verified without error"), "{verify}");
        let print = rerun(&["rrd", "print"], &rrd);
        // 120 cycles of ground truth, in one chunk or several.
        let truth_rows: usize = print
            .lines()
            .filter(|l| l.contains(" - /truth/players - ") && l.contains("Points2D:positions"))
            .filter_map(|l| {
                l.split_once(" with ")?
                    .1
                    .split_once(" rows")?
                    .0
                    .parse::<usize>()
                    .ok()
            })
            .sum();
        assert_eq!(truth_rows, 120, "{print}");
        assert!(print.contains("/panel/rule"), "{print}");

        // Bad input names the input and the problem.
        let err =
            touchline(&["export-rrd", "seven", "--data-dir", data, "-o", rrd_arg]).unwrap_err();
        assert!(
            format!("{err:#}").contains("SESSION `seven`: expected a session id or a .mcap file"),
            "{err:#}"
        );
        let err = touchline(&["export-rrd", "99", "--data-dir", data, "-o", rrd_arg]).unwrap_err();
        assert!(format!("{err:#}").contains("loading session 99"), "{err:#}");
    }
}
