//! The paper's protocol end to end (`touchline paper table3`): demonstrations in the trainer's
//! scenario mix, data sets of exactly the paper's sizes, its three rule sets, six matches
//! against the zone team and 20 judged `dribble-static` trials each, and Touchline's own rows
//! beyond the paper, printed beside the paper's Table 3.

use crate::demonstrations::{record_demonstrations, DemonstrationPlan};
use crate::error::AppError;
use crate::record::{play_session, SessionPlan};
use crate::retrain::learn_with_cv;
use crate::rules::PlayableRules;
use serde::Serialize;
use std::fmt::Write as _;
use std::sync::atomic::AtomicBool;
use std::sync::Mutex;
use tokio::runtime::Handle;
use touchline_agent::policy::{Policy, RuleSetPolicy};
use touchline_agent::runner::PerceptionPath;
use touchline_agent::scenario::ScenarioKind;
use touchline_flaws::escape::{EscapeConfig, EscapePolicy};
use touchline_flaws::FlawConfig;
use touchline_learner::{learn, parse_arff, Dataset, PartOptions, Pruning, RuleSet};
use touchline_store::dataset::{Dataset as StoreDataset, DatasetOptions};
use touchline_store::schema::SessionKind;
use touchline_store::{SessionFilter, Store};

/// The smaller data set of Table 3 (§4.2).
pub const SMALL_INSTANCES: usize = 16_124;
/// The larger data set of Table 3 (§4.2).
pub const LARGE_INSTANCES: usize = 24_594;
/// The "more data" beyond row: three times the paper's larger set (synthetic demonstrations
/// only; with human ones, as many as the store holds up to this).
pub const MORE_INSTANCES: usize = 3 * LARGE_INSTANCES;
/// The rule count the paper pruned its third classifier to (§4.2).
pub const TARGET_RULES: u32 = 69;
/// Matches per rule set (§4.2: six testing matches).
pub const MATCHES: u32 = 6;
/// Judged `dribble-static` trials per rule set.
pub const TRIALS: u32 = 20;
/// The paper's share of flawed trials for its final dribbling agent (§4.1).
pub const PAPER_FLAWED_TRIALS: f64 = 0.12;

/// Where the demonstrations come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Demonstrations {
    /// The scripted demonstrator (kind `synthetic`), recorded here when the store has too few.
    Synthetic,
    /// The people's sessions in the store (kind `human`, from `/play`).
    Human,
}

/// How to run the protocol.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperOptions {
    /// Matches are seeds `seed..seed+6`, trials `seed..seed+20`; demonstrations are recorded
    /// on seeds from `1_000_000 + 1000 * seed`, so they never meet an evaluation seed.
    pub seed: u64,
    /// Where the demonstrations come from.
    pub demonstrations: Demonstrations,
    /// The lags (cycles) cross-validation chooses from.
    pub lags: Vec<u32>,
    /// Worker threads for the evaluation episodes and the cross-validation.
    pub threads: usize,
    /// Where each row's rule set is written (`<slug>.rules.json`, Touchline's format, and
    /// `<slug>.rules.txt`, Weka's text), so that it can be played again
    /// (`touchline run match --policy rules:FILE`); None writes nothing.
    pub rules_dir: Option<std::path::PathBuf>,
}

impl Default for PaperOptions {
    fn default() -> Self {
        PaperOptions {
            seed: 1,
            demonstrations: Demonstrations::Synthetic,
            lags: vec![0, 1, 2, 3],
            threads: std::thread::available_parallelism().map_or(2, |n| n.get()),
            rules_dir: None,
        }
    }
}

/// The paper's figures for one row of its Table 3.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperFigures {
    /// Instances.
    pub instances: usize,
    /// Pruned.
    pub pruned: bool,
    /// Rules.
    pub rules: u32,
    /// 10-fold CV accuracy, fraction.
    pub cv_accuracy: f64,
    /// Matches.
    pub matches: u32,
    /// Goals scored over the six matches.
    pub goals_for: u32,
    /// Goals conceded over the six matches.
    pub goals_against: u32,
}

/// Table 3 as printed in the paper. (The text of §4.2 says the 24,594-instance rules were 332
/// unpruned, 93.65 %, and 164 after pruning, 92.65 %; the table prints 332 with 92.65 %.)
pub const PAPER_ROWS: [PaperFigures; 3] = [
    PaperFigures {
        instances: 16_124,
        pruned: false,
        rules: 234,
        cv_accuracy: 0.9344,
        matches: 6,
        goals_for: 5,
        goals_against: 29,
    },
    PaperFigures {
        instances: 24_594,
        pruned: true,
        rules: 332,
        cv_accuracy: 0.9265,
        matches: 6,
        goals_for: 19,
        goals_against: 25,
    },
    PaperFigures {
        instances: 24_594,
        pruned: true,
        rules: 69,
        cv_accuracy: 0.9190,
        matches: 6,
        goals_for: 17,
        goals_against: 20,
    },
];

/// One row of the table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// What the row is.
    pub label: String,
    /// Instances trained on.
    pub instances: usize,
    /// Whether the rules were pruned.
    pub pruned: bool,
    /// The learner options, as Weka's flags (`-U -M 2`, `-C 0.25 -M 2`, ...).
    pub options: String,
    /// Rules, the default rule included.
    pub rules: u32,
    /// 10-fold CV accuracy, fraction.
    pub cv_accuracy: Option<f64>,
    /// The lag the data set pairs actions with (cycles).
    pub lag_cycles: u32,
    /// The attributes: `table2` or `table2+memory`.
    pub attributes: String,
    /// Whether the escape mechanism plays on top of the rules.
    pub escape: bool,
    /// Matches played against the zone team.
    pub matches: u32,
    /// Goals scored in those matches.
    pub goals_for: u32,
    /// Goals conceded in those matches.
    pub goals_against: u32,
    /// Each match's score, `for-against`.
    pub scores: Vec<String>,
    /// `dribble-static` trials played.
    pub trials: u32,
    /// Trials in which a flaw detector fired.
    pub trials_with_flaw: u32,
    /// Trials that ended in a goal.
    pub trials_scored: u32,
    /// A row beyond the paper (Touchline's answer to its future work).
    pub beyond: bool,
    /// The paper's figures for this row; None for beyond rows.
    pub paper: Option<PaperFigures>,
    /// The rule set's JSON file, when the run wrote them.
    pub rules_file: Option<String>,
}

/// The whole run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table3 {
    /// The rows: the paper's three, then the beyond rows.
    pub rows: Vec<Row>,
    /// The lag chosen by cross-validation.
    pub lag_cycles: u32,
    /// CV accuracy of each lag tried (default PART on the smaller data set).
    pub lag_cv: Vec<(u32, f64)>,
    /// Demonstration sessions used.
    pub sessions: usize,
    /// The evaluation seed.
    pub seed: u64,
    /// The paper's flawed-trial share of its final dribbling agent (§4.1).
    pub paper_flawed_trials: f64,
}

/// Progress: a fraction in [0, 1] and what is being done.
pub type Progress<'a> = &'a (dyn Fn(f64, &str) + Sync);

fn kind_of(d: Demonstrations) -> SessionKind {
    match d {
        Demonstrations::Synthetic => SessionKind::Synthetic,
        Demonstrations::Human => SessionKind::Human,
    }
}

fn build(
    store: &Store,
    handle: &Handle,
    kind: SessionKind,
    options: &DatasetOptions,
) -> Result<StoreDataset, AppError> {
    let filter = SessionFilter {
        kind: Some(kind),
        ..SessionFilter::default()
    };
    Ok(handle.block_on(store.build_dataset(&filter, options))?)
}

/// The first `n` instances of `ds` for the learner (through ARFF, as retrain does).
fn to_learner(ds: &StoreDataset, n: usize) -> Result<Dataset, AppError> {
    let first = StoreDataset {
        attributes: ds.attributes.clone(),
        instances: ds.instances[..n.min(ds.instances.len())].to_vec(),
        sessions: ds.sessions.clone(),
    };
    parse_arff(&first.to_arff())
        .map_err(|e| AppError::Internal(format!("the data set's own ARFF does not parse: {e}")))
}

/// Weka's flags for `o`.
pub fn weka_flags(o: &PartOptions) -> String {
    let flags = match o.pruning {
        Pruning::Unpruned => format!("-U -M {}", o.min_obj),
        Pruning::Pessimistic { confidence } => format!("-C {confidence} -M {}", o.min_obj),
        Pruning::ReducedError { folds, seed } => {
            format!("-R -N {folds} -Q {seed} -M {}", o.min_obj)
        }
    };
    if o.binary_splits {
        format!("{flags} -B")
    } else {
        flags
    }
}

/// Records synthetic demonstrations until the data set at the largest lag tried holds
/// `LARGE_INSTANCES`; human demonstrations are never made up: too few is an error that says
/// how many are missing.
fn ensure_demonstrations(
    store: &Store,
    handle: &Handle,
    opts: &PaperOptions,
    progress: Progress<'_>,
) -> Result<(), AppError> {
    let max_lag = opts.lags.iter().copied().max().unwrap_or(0);
    let probe = DatasetOptions {
        lag_cycles: max_lag,
        ..DatasetOptions::default()
    };
    let kind = kind_of(opts.demonstrations);
    let mut round = 0u64;
    let target = if opts.demonstrations == Demonstrations::Human {
        LARGE_INSTANCES
    } else {
        MORE_INSTANCES
    };
    loop {
        let have = build(store, handle, kind, &probe)?.instances.len();
        if have >= target {
            return Ok(());
        }
        if opts.demonstrations == Demonstrations::Human {
            return Err(AppError::Unprocessable(format!(
                "the store holds {have} play-on instances from human sessions (lag {max_lag}); \
                 the paper's protocol needs {LARGE_INSTANCES}: {} more are missing (play more at /play)",
                LARGE_INSTANCES - have
            )));
        }
        if round > 20 {
            return Err(AppError::Internal(format!(
                "recorded 20 rounds of demonstrations and still only {have} instances"
            )));
        }
        progress(
            0.02 + 0.18 * have as f64 / target as f64,
            &format!("recording demonstrations ({have} of {target} instances)"),
        );
        // Cycles include the ones play-on filtering drops, hence the margin.
        let missing = (target - have) as u64;
        let plan = DemonstrationPlan {
            target_instances: missing + missing / 2 + 500,
            first_seed: 1_000_000 + 1000 * opts.seed + 200 * round,
            ..DemonstrationPlan::default()
        };
        record_demonstrations(store, handle, &plan)?;
        round += 1;
    }
}

/// One rule set to evaluate.
struct Candidate {
    label: String,
    instances: usize,
    options: PartOptions,
    rules: RuleSet,
    cv_accuracy: Option<f64>,
    lag_cycles: u32,
    memory: bool,
    escape: bool,
    paper: Option<PaperFigures>,
}

/// Episodes of one candidate: (matches, trials).
#[derive(Default)]
struct Played {
    scores: Vec<(u64, u32, u32)>,
    trials: u32,
    trials_with_flaw: u32,
    trials_scored: u32,
}

fn play_candidate(
    handle: &Handle,
    c: &Candidate,
    seed: u64,
    threads: usize,
    stop: &AtomicBool,
) -> Result<Played, AppError> {
    // Learned from the demonstrations' data sets, whose classes are the actions.
    let rules = PlayableRules::new(c.rules.clone())
        .map_err(|e| AppError::Internal(format!("{}: {e}", c.label)))?;
    let tasks: Vec<(ScenarioKind, u64)> = (0..u64::from(MATCHES))
        .map(|k| (ScenarioKind::Match, seed + k))
        .chain((0..u64::from(TRIALS)).map(|k| (ScenarioKind::DribbleStatic, seed + k)))
        .collect();
    let out = Mutex::new(Played::default());
    let flaws = FlawConfig::default();
    crate::evaluate::for_each_parallel(&tasks, threads, stop, &|&(scenario, s)| {
        let plain = RuleSetPolicy::new(c.label.clone(), rules.clone());
        let mut policy: Box<dyn Policy> = if c.escape {
            Box::new(EscapePolicy::new(
                plain,
                EscapeConfig {
                    seed: s,
                    ..EscapeConfig::default()
                },
            ))
        } else {
            Box::new(plain)
        };
        let plan = SessionPlan {
            scenario,
            first_seed: s,
            episodes: 1,
            perception: PerceptionPath::Text,
        };
        let played = play_session(
            handle,
            None,
            None,
            &plan,
            policy.as_mut(),
            None,
            stop,
            &flaws,
        )?;
        let Some(o) = played.outcomes.first() else {
            return Ok(());
        };
        let mut out = out
            .lock()
            .map_err(|_| AppError::Internal("an evaluation thread panicked".into()))?;
        if scenario.is_trial() {
            out.trials += 1;
            out.trials_with_flaw += u32::from(!played.flaws.is_empty());
            out.trials_scored += u32::from(o.result.name() == "goal");
        } else {
            out.scores.push((s, o.goals_for, o.goals_against));
        }
        Ok(())
    })?;
    let mut played = out
        .into_inner()
        .map_err(|_| AppError::Internal("an evaluation thread panicked".into()))?;
    played.scores.sort_by_key(|s| s.0);
    Ok(played)
}

/// The pruned options, from Weka's standard ones towards fewer rules, whose rule count comes
/// closest to `TARGET_RULES` (`-M` grows; `-C` is Weka's standard 0.25).
fn options_for_target(data: &Dataset, progress: Progress<'_>, at: f64) -> (PartOptions, RuleSet) {
    let mut best: Option<(u32, PartOptions, RuleSet)> = None;
    for min_obj in [2u32, 5, 10, 15, 20, 30, 40, 50, 60, 80, 100, 130, 160, 200] {
        let o = PartOptions {
            min_obj,
            ..PartOptions::default()
        };
        progress(
            at,
            &format!("pruning towards {TARGET_RULES} rules: -M {min_obj}"),
        );
        let rules = learn(data, &o);
        let n = rules.rules.len() as u32;
        let gap = n.abs_diff(TARGET_RULES);
        if best.as_ref().is_none_or(|b| gap < b.0) {
            best = Some((gap, o, rules));
        }
        if n <= TARGET_RULES {
            break;
        }
    }
    match best {
        Some((_, o, r)) => (o, r),
        None => {
            let o = PartOptions::default();
            let r = learn(data, &o);
            (o, r)
        }
    }
}

/// Runs the protocol (blocking; call from a blocking thread).
pub fn run_table3(
    store: &Store,
    handle: &Handle,
    opts: &PaperOptions,
    progress: Progress<'_>,
) -> Result<Table3, AppError> {
    let stop = AtomicBool::new(false);
    let threads = opts.threads.max(1);
    progress(0.0, "checking the demonstrations");
    ensure_demonstrations(store, handle, opts, progress)?;
    let kind = kind_of(opts.demonstrations);

    // The lag: the one whose data set cross-validates best (default PART, smaller set).
    let mut lag_cv = Vec::new();
    let mut sets = Vec::new();
    for (k, &lag) in opts.lags.iter().enumerate() {
        progress(
            0.2 + 0.2 * k as f64 / opts.lags.len().max(1) as f64,
            &format!("choosing the lag: 10-fold CV at lag {lag}"),
        );
        let ds = build(
            store,
            handle,
            kind,
            &DatasetOptions {
                lag_cycles: lag,
                ..DatasetOptions::default()
            },
        )?;
        let data = to_learner(&ds, SMALL_INSTANCES)?;
        let (_, acc) = learn_with_cv(&data, &PartOptions::default(), 10, 1, threads)?;
        lag_cv.push((lag, acc.unwrap_or(0.0)));
        sets.push((lag, ds));
    }
    let (lag, table2) = sets
        .into_iter()
        .zip(&lag_cv)
        .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1).then(b.0 .0.cmp(&a.0 .0)))
        .map(|(s, _)| s)
        .ok_or_else(|| AppError::Unprocessable("no lag to try".into()))?;
    let sessions = table2.sessions.len();

    let small = to_learner(&table2, SMALL_INSTANCES)?;
    let large = to_learner(&table2, LARGE_INSTANCES)?;
    let unpruned = PartOptions {
        pruning: Pruning::Unpruned,
        ..PartOptions::default()
    };
    let mut candidates = Vec::new();
    progress(0.42, "learning the 16,124-instance unpruned rules");
    let (r, acc) = learn_with_cv(&small, &unpruned, 10, 1, threads)?;
    candidates.push(Candidate {
        label: "16,124 unpruned".into(),
        instances: SMALL_INSTANCES,
        options: unpruned,
        rules: r,
        cv_accuracy: acc,
        lag_cycles: lag,
        memory: false,
        escape: false,
        paper: Some(PAPER_ROWS[0]),
    });
    progress(0.5, "learning the 24,594-instance pruned rules");
    let (r, acc) = learn_with_cv(&large, &PartOptions::default(), 10, 1, threads)?;
    candidates.push(Candidate {
        label: "24,594 pruned".into(),
        instances: LARGE_INSTANCES,
        options: PartOptions::default(),
        rules: r,
        cv_accuracy: acc,
        lag_cycles: lag,
        memory: false,
        escape: false,
        paper: Some(PAPER_ROWS[1]),
    });
    let (o, _) = options_for_target(&large, progress, 0.58);
    progress(0.62, &format!("cross-validating {}", weka_flags(&o)));
    let (r, acc) = learn_with_cv(&large, &o, 10, 1, threads)?;
    candidates.push(Candidate {
        label: format!("24,594 pruned to ~{TARGET_RULES}"),
        instances: LARGE_INSTANCES,
        options: o,
        rules: r,
        cv_accuracy: acc,
        lag_cycles: lag,
        memory: false,
        escape: false,
        paper: Some(PAPER_ROWS[2]),
    });

    // Beyond: the hidden variables the paper's §5 asks for (memory of the ball and opponents,
    // the stamina a person sees) at the chosen lag, with the escape mechanism of §4.1 on top.
    progress(0.68, "learning the beyond rules (memory attributes)");
    let memory = build(
        store,
        handle,
        kind,
        &DatasetOptions {
            with_memory: true,
            lag_cycles: lag,
            ..DatasetOptions::default()
        },
    )?;
    let mem_large = to_learner(&memory, LARGE_INSTANCES)?;
    let (r, acc) = learn_with_cv(&mem_large, &PartOptions::default(), 10, 1, threads)?;
    for escape in [false, true] {
        candidates.push(Candidate {
            label: if escape {
                "beyond: memory + lag + escape".into()
            } else {
                "beyond: memory + lag".into()
            },
            instances: LARGE_INSTANCES,
            options: PartOptions::default(),
            rules: r.clone(),
            cv_accuracy: acc,
            lag_cycles: lag,
            memory: true,
            escape,
            paper: None,
        });
    }

    // More data (the paper's own answer to its flaws, §5): the Table 2 attributes at the
    // chosen lag from three times the demonstrations, with the escape mechanism.
    let more = to_learner(&table2, MORE_INSTANCES)?;
    progress(
        0.73,
        &format!("learning the beyond rules from {} instances", more.len()),
    );
    let (r, acc) = learn_with_cv(&more, &PartOptions::default(), 10, 1, threads)?;
    candidates.push(Candidate {
        label: "beyond: 3x data + lag + escape".into(),
        instances: more.len(),
        options: PartOptions::default(),
        rules: r,
        cv_accuracy: acc,
        lag_cycles: lag,
        memory: false,
        escape: true,
        paper: None,
    });

    let mut files = Vec::new();
    for c in &candidates {
        files.push(match &opts.rules_dir {
            Some(dir) => Some(write_rules(dir, c)?),
            None => None,
        });
    }
    let mut rows = Vec::new();
    let n = candidates.len();
    for (k, c) in candidates.iter().enumerate() {
        progress(
            0.75 + 0.25 * k as f64 / n as f64,
            &format!("{}: {MATCHES} matches and {TRIALS} trials", c.label),
        );
        let played = play_candidate(handle, c, opts.seed, threads, &stop)?;
        rows.push(Row {
            label: c.label.clone(),
            instances: c.instances,
            pruned: !matches!(c.options.pruning, Pruning::Unpruned),
            options: weka_flags(&c.options),
            rules: c.rules.rules.len() as u32,
            cv_accuracy: c.cv_accuracy,
            lag_cycles: c.lag_cycles,
            attributes: if c.memory {
                "table2+memory".into()
            } else {
                "table2".into()
            },
            escape: c.escape,
            matches: played.scores.len() as u32,
            goals_for: played.scores.iter().map(|s| s.1).sum(),
            goals_against: played.scores.iter().map(|s| s.2).sum(),
            scores: played
                .scores
                .iter()
                .map(|s| format!("{}-{}", s.1, s.2))
                .collect(),
            trials: played.trials,
            trials_with_flaw: played.trials_with_flaw,
            trials_scored: played.trials_scored,
            beyond: c.paper.is_none(),
            paper: c.paper,
            rules_file: files.get(k).cloned().flatten(),
        });
    }
    progress(1.0, "done");
    Ok(Table3 {
        rows,
        lag_cycles: lag,
        lag_cv,
        sessions,
        seed: opts.seed,
        paper_flawed_trials: PAPER_FLAWED_TRIALS,
    })
}

/// `24,594 pruned to ~69` -> `24594-pruned-to-69`.
fn slug(label: &str) -> String {
    let mut out = String::new();
    for ch in label.chars() {
        if ch.is_ascii_alphanumeric() {
            out.push(ch.to_ascii_lowercase());
        } else if (ch == ' ' || ch == '+' || ch == ':') && !out.ends_with('-') && !out.is_empty() {
            out.push('-');
        }
    }
    out.trim_end_matches('-').to_string()
}

/// Writes a candidate's rules as JSON and Weka text; returns the JSON file's path.
fn write_rules(dir: &std::path::Path, c: &Candidate) -> Result<String, AppError> {
    let io = |what: &str, e: std::io::Error| {
        AppError::Internal(format!("writing {what} in {}: {e}", dir.display()))
    };
    std::fs::create_dir_all(dir).map_err(|e| io("the rules directory", e))?;
    let base = dir.join(slug(&c.label));
    let json = base.with_extension("rules.json");
    std::fs::write(&json, c.rules.to_json()).map_err(|e| io("a rule set", e))?;
    std::fs::write(base.with_extension("rules.txt"), c.rules.to_weka_text())
        .map_err(|e| io("a rule set", e))?;
    Ok(json.display().to_string())
}

fn pct(x: Option<f64>) -> String {
    x.map_or("-".into(), |a| format!("{:.2}%", 100.0 * a))
}

/// The table as text: each paper row followed by the paper's own figures.
pub fn render(t: &Table3) -> String {
    let mut s = String::new();
    // The label column fits the longest row label.
    let w = t
        .rows
        .iter()
        .map(|r| "Touchline ".len() + r.label.chars().count())
        .max()
        .unwrap_or(0)
        .max(32);
    let _ = writeln!(
        s,
        "{:<w$} {:>9} {:>7} {:>5} {:>8} {:>12} {:>13} {:>13}",
        "",
        "Instances",
        "Pruning",
        "Rules",
        "Accuracy",
        "Goals scored",
        "Goals against",
        "Flawed trials"
    );
    for r in &t.rows {
        let flawed = if r.trials > 0 {
            format!(
                "{}/{} {:.0}%",
                r.trials_with_flaw,
                r.trials,
                100.0 * f64::from(r.trials_with_flaw) / f64::from(r.trials)
            )
        } else {
            "-".into()
        };
        let _ = writeln!(
            s,
            "{:<w$} {:>9} {:>7} {:>5} {:>8} {:>12} {:>13} {:>13}",
            format!("Touchline {}", r.label),
            r.instances,
            if r.pruned { "Yes" } else { "No" },
            r.rules,
            pct(r.cv_accuracy),
            format!("+{}", r.goals_for),
            format!("-{}", r.goals_against),
            flawed
        );
        if let Some(p) = &r.paper {
            let _ = writeln!(
                s,
                "{:<w$} {:>9} {:>7} {:>5} {:>8} {:>12} {:>13} {:>13}",
                "  paper",
                p.instances,
                if p.pruned { "Yes" } else { "No" },
                p.rules,
                pct(Some(p.cv_accuracy)),
                format!("+{}", p.goals_for),
                format!("-{}", p.goals_against),
                "-"
            );
        }
    }
    let _ = writeln!(s);
    for r in &t.rows {
        let _ = writeln!(
            s,
            "{}: options {}, lag {} (views turned by the own turns since), attributes {}{}; matches {}; trials scored {}/{}{}",
            r.label,
            r.options,
            r.lag_cycles,
            r.attributes,
            if r.escape { ", escape mechanism" } else { "" },
            r.scores.join(", "),
            r.trials_scored,
            r.trials,
            r.rules_file
                .as_ref()
                .map_or(String::new(), |f| format!("; rules {f}"))
        );
    }
    let lags: Vec<String> = t
        .lag_cv
        .iter()
        .map(|(l, a)| format!("{l}: {:.2}%", 100.0 * a))
        .collect();
    let _ = writeln!(
        s,
        "lag chosen by 10-fold CV: {} cycles ({}); {} demonstration sessions; matches on seeds {}..{}, trials on seeds {}..{}",
        t.lag_cycles,
        lags.join(", "),
        t.sessions,
        t.seed,
        t.seed + u64::from(MATCHES) - 1,
        t.seed,
        t.seed + u64::from(TRIALS) - 1
    );
    let _ = writeln!(
        s,
        "paper: flawed trials {:.0}% for its final dribbling agent (§4.1); Table 3 prints 332 rules at 92.65% for the pruned 24,594 rules, whose text says 164",
        100.0 * t.paper_flawed_trials
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(label: &str, paper: Option<PaperFigures>) -> Row {
        Row {
            label: label.into(),
            instances: 24_594,
            pruned: true,
            options: "-C 0.25 -M 2".into(),
            rules: 71,
            cv_accuracy: Some(0.9123),
            lag_cycles: 2,
            attributes: "table2".into(),
            escape: false,
            matches: 6,
            goals_for: 9,
            goals_against: 40,
            scores: vec!["1-7".into(); 6],
            trials: 20,
            trials_with_flaw: 3,
            trials_scored: 17,
            beyond: paper.is_none(),
            paper,
            rules_file: None,
        }
    }

    fn table() -> Table3 {
        Table3 {
            rows: vec![
                row("24,594 pruned", Some(PAPER_ROWS[1])),
                row("beyond: memory + lag + escape", None),
            ],
            lag_cycles: 2,
            lag_cv: vec![(0, 0.81), (2, 0.86)],
            sessions: 40,
            seed: 1,
            paper_flawed_trials: PAPER_FLAWED_TRIALS,
        }
    }

    fn check_flags(o: PartOptions, expected: &str) {
        assert_eq!(weka_flags(&o), expected);
    }

    #[test]
    fn weka_flags_are_the_command_line_weka_takes() {
        check_flags(PartOptions::default(), "-C 0.25 -M 2");
        check_flags(
            PartOptions {
                pruning: Pruning::Unpruned,
                ..PartOptions::default()
            },
            "-U -M 2",
        );
        check_flags(
            PartOptions {
                min_obj: 40,
                pruning: Pruning::ReducedError { folds: 3, seed: 1 },
                binary_splits: true,
            },
            "-R -N 3 -Q 1 -M 40 -B",
        );
    }

    #[test]
    fn the_table_prints_each_row_with_the_papers_figures_under_it() {
        let text = render(&table());
        let lines: Vec<&str> = text.lines().collect();
        assert!(lines[0].contains("Instances") && lines[0].contains("Flawed trials"));
        assert!(
            lines[1].starts_with("Touchline 24,594 pruned"),
            "{}",
            lines[1]
        );
        assert!(lines[1].contains("91.23%") && lines[1].contains("+9"));
        assert!(lines[1].contains("-40") && lines[1].contains("3/20 15%"));
        assert!(lines[2].trim_start().starts_with("paper"), "{}", lines[2]);
        assert!(lines[2].contains("332") && lines[2].contains("92.65%"));
        assert!(lines[2].contains("+19") && lines[2].contains("-25"));
        assert!(lines[3].starts_with("Touchline beyond: memory + lag + escape"));
        assert!(text.contains("lag chosen by 10-fold CV: 2 cycles (0: 81.00%, 2: 86.00%)"));
        // Every row's figures line up under the header, however long its label.
        let col = lines[0].find("Instances").map(|i| i + "Instances".len());
        for l in &lines[1..4] {
            assert_eq!(l.find("24594").map(|i| i + 5), col, "{l}");
        }
    }

    #[test]
    fn json_rows_carry_the_issue_fields_and_null_paper_for_beyond_rows() {
        let v = serde_json::to_value(table()).expect("serialises");
        let rows = v["rows"].as_array().expect("rows");
        for key in [
            "label",
            "instances",
            "pruned",
            "options",
            "rules",
            "cv_accuracy",
            "matches",
            "goals_for",
            "goals_against",
            "trials",
            "trials_with_flaw",
            "beyond",
            "paper",
        ] {
            assert!(rows[0].get(key).is_some(), "row lacks {key}");
        }
        assert_eq!(rows[0]["paper"]["rules"], 332);
        assert_eq!(rows[0]["paper"]["goals_for"], 19);
        assert_eq!(rows[1]["beyond"], true);
        assert!(rows[1]["paper"].is_null());
    }

    #[test]
    fn rule_files_are_named_after_their_row() {
        assert_eq!(slug("24,594 pruned to ~69"), "24594-pruned-to-69");
        assert_eq!(
            slug("beyond: memory + lag + escape"),
            "beyond-memory-lag-escape"
        );
        assert_eq!(slug("16,124 unpruned"), "16124-unpruned");
    }

    #[test]
    fn the_paper_rows_are_table_3() {
        let got: Vec<(usize, bool, u32, u32, u32)> = PAPER_ROWS
            .iter()
            .map(|p| (p.instances, p.pruned, p.rules, p.goals_for, p.goals_against))
            .collect();
        assert_eq!(
            got,
            vec![
                (16_124, false, 234, 5, 29),
                (24_594, true, 332, 19, 25),
                (24_594, true, 69, 17, 20)
            ]
        );
    }
}
