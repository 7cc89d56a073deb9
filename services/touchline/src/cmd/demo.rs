//! `touchline demo`: the whole loop in one command. Fills an empty store with synthetic
//! demonstration sessions, runs one retrain, and prints a table like the paper's Table 3.

use crate::cmd::serve::{config_from, runtime};
use crate::progress::Progress;
use clap::Args;
use std::path::PathBuf;
use touchline_app::demonstrations::{record_demonstrations_with_progress, DemonstrationPlan};
use touchline_daemon::demo::{demo_config, retrain_now_with_progress, table3};
use touchline_store::schema::SessionKind;
use touchline_store::SessionFilter;

/// Arguments of `touchline demo`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// The data directory; default $TOUCHLINE_DATA_DIR or ./touchline-data.
    #[arg(long, value_name = "DIR")]
    data_dir: Option<PathBuf>,
    /// Instances (cycles with an action) of synthetic demonstrations to record.
    #[arg(long, default_value_t = 25_000)]
    instances: u64,
    /// Evaluation matches (`match`, 6,000 cycles each).
    #[arg(long, default_value_t = 10)]
    matches: u32,
    /// Evaluation trials (`dribble-static`).
    #[arg(long, default_value_t = 10)]
    trials: u32,
}

/// Runs `touchline demo`.
pub fn run(args: DemoArgs) -> anyhow::Result<()> {
    let config = config_from(None, args.data_dir, None, None)?;
    let rt = runtime()?;
    rt.block_on(async {
        let (_lock, registry) = touchline_daemon::open_data_dir(&config).await?;
        let store = registry.store().clone();
        let existing = store
            .sessions(&SessionFilter {
                kind: Some(SessionKind::Synthetic),
                ..SessionFilter::default()
            })
            .await?;
        if existing.is_empty() {
            eprintln!(
                "recording synthetic demonstrations (about {} instances) into {}",
                args.instances,
                config.data_dir.display()
            );
            let plan = DemonstrationPlan {
                target_instances: args.instances,
                ..DemonstrationPlan::default()
            };
            let handle = tokio::runtime::Handle::current();
            let s = store.clone();
            let summary = tokio::task::spawn_blocking(move || {
                let progress = Progress::new("recording", plan.target_instances, "cycles");
                let summary = record_demonstrations_with_progress(&s, &handle, &plan, &|cycles| {
                    progress.set(cycles, "synthetic demonstrations")
                });
                progress.finish();
                summary
            })
            .await??;
            eprintln!(
                "recorded {} sessions, {} cycles",
                summary.sessions.len(),
                summary.cycles
            );
        } else {
            eprintln!(
                "the store already holds {} synthetic sessions: training on them",
                existing.len()
            );
        }
        eprintln!(
            "retraining: PART, then {} matches and {} dribble-static trials",
            args.matches, args.trials
        );
        let progress = Progress::fraction("retrain");
        let result = retrain_now_with_progress(
            &registry,
            &demo_config(&config.retrain, args.matches, args.trials),
            &|fraction, what| progress.set_fraction(fraction, what),
        )
        .await;
        progress.finish();
        let result = result?;
        print!("{}", table3(&result));
        store.close().await;
        anyhow::Ok(())
    })
}
