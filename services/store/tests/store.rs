//! Integration tests of the session store: real SQLite files (or, with TOUCHLINE_TEST_POSTGRES,
//! a real PostgreSQL server) and MCAP files in temp dirs, the
//! official Python `mcap` reader, and a writer process killed with SIGKILL.

// Fixture helpers outside `#[test]` functions are test code too: a panic is the failure report.
#![allow(clippy::unwrap_used)]

mod support;

use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::io::BufRead;
use std::path::Path;
use touchline_store::blocking::Store;
use touchline_store::dataset::{parse_arff, DatasetOptions};
use touchline_store::schema::{
    Channel, ControlledPlayer, EpisodeEnd, Outcome, PlayEvent, PlayEventKind, ServerInfo,
    ServerMode, SessionKind, SessionMetadata, Side, SCHEMA_VERSION,
};
use touchline_store::synthetic::{record_synthetic, SyntheticRun, SyntheticSession};
use touchline_store::{
    read_percept_actions, testing, DeleteOptions, ReadMode, RuleSetVersion, SessionFilter,
    SessionId, SessionMeta, SessionStatus, StoreError,
};

const REFERENCE_ARFF: &str = include_str!("data/robosoccer_5370.arff");

/// A store in a new temp dir, on the catalogue the tests run on (SQLite, or PostgreSQL when
/// `TOUCHLINE_TEST_POSTGRES` names a server: see `touchline_store::testing`).
fn open_temp() -> (tempfile::TempDir, Store) {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open_at(&testing::location(dir.path())).unwrap();
    (dir, store)
}

/// A store in a new temp dir on the embedded SQLite catalogue, for the tests of the file
/// itself.
fn open_sqlite_temp() -> (tempfile::TempDir, Store) {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    (dir, store)
}

fn synthetic(store: &Store, seed: u64, cycles: u64, tags: &[&str]) -> touchline_store::SessionRow {
    let mut run = SyntheticRun::new(seed, Some(cycles));
    run.tags = tags.iter().map(|t| t.to_string()).collect();
    record_synthetic(store, &run, |_| {}).unwrap()
}

// ---- schema/ and the Rust types ----------------------------------------------------------

fn check_channel_samples(channel: Channel, samples: &[Value]) {
    let path = support::schema_dir().join(channel.schema_file());
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(
        text,
        channel.schema_text(),
        "embedded schema of {} differs from {}",
        channel.topic(),
        path.display()
    );
    let schema: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(schema["title"], channel.schema_name());
    let mut seen = BTreeSet::new();
    for sample in samples {
        if let Err(e) = support::check_value(sample, &schema, &schema, "", &mut seen) {
            panic!("{}: Rust type and schema drifted: {e}", channel.topic());
        }
    }
    let mut declared = BTreeSet::new();
    support::declared_paths(&schema, &schema, "", &mut declared);
    let unproduced: Vec<&String> = declared.difference(&seen).collect();
    assert!(
        unproduced.is_empty(),
        "{}: schema declares fields the Rust type never produces: {unproduced:?}",
        channel.topic()
    );
}

#[test]
fn rust_types_and_schema_files_do_not_drift() {
    let mut session = SyntheticSession::new(3);
    let records: Vec<_> = (0..400).map(|_| session.next_cycle()).collect();
    let json = |v: &dyn erased::Ser| v.to_value();
    let world: Vec<Value> = records
        .iter()
        .map(|r| json(r.world.as_ref().unwrap()))
        .collect();
    let percept: Vec<Value> = records.iter().map(|r| json(&r.percept)).collect();
    let action: Vec<Value> = records.iter().map(|r| json(&r.action)).collect();
    let rule: Vec<Value> = records
        .iter()
        .map(|r| json(r.rule.as_ref().unwrap()))
        .collect();
    let events = [
        PlayEvent {
            cycle: 1,
            kind: PlayEventKind::PlayMode,
            text: "play_on".into(),
        },
        PlayEvent {
            cycle: 2,
            kind: PlayEventKind::Referee,
            text: "goal_l_1".into(),
        },
    ];
    let episode = EpisodeEnd {
        index: 0,
        first_cycle: 0,
        last_cycle: 9,
        outcome: Outcome::BallLost,
        goals_for: 1,
        goals_against: 2,
    };
    let mut full = SessionMetadata {
        schema_version: SCHEMA_VERSION,
        session_id: SessionId(4),
        kind: SessionKind::Agent,
        scenario: "match".into(),
        seed: u64::MAX,
        policy: Some("rules".into()),
        rule_set_version: Some(RuleSetVersion(2)),
        server: ServerInfo {
            mode: ServerMode::External,
            address: Some("127.0.0.1:6000".into()),
            protocol_version: 19,
        },
        controlled: ControlledPlayer {
            side: Side::Right,
            unum: 11,
        },
        started_at_ms: 1,
        tags: vec!["a".into()],
        // Written only when false: the sample shows the field.
        cycle_messages: false,
    };
    let full_value = json(&full);
    full.policy = None;
    full.rule_set_version = None;
    full.server.address = None;
    check_channel_samples(Channel::World, &world);
    check_channel_samples(Channel::Percept, &percept);
    check_channel_samples(Channel::Action, &action);
    check_channel_samples(Channel::Rule, &rule);
    check_channel_samples(
        Channel::Events,
        &events.iter().map(|e| json(e)).collect::<Vec<_>>(),
    );
    check_channel_samples(Channel::Episode, &[json(&episode)]);
    check_channel_samples(Channel::Session, &[full_value, json(&full)]);
    // Every schema file belongs to a channel.
    let files: BTreeSet<String> = std::fs::read_dir(support::schema_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".schema.json"))
        .collect();
    let channels: BTreeSet<String> = Channel::ALL
        .iter()
        .map(|c| c.schema_file().to_string())
        .collect();
    assert_eq!(files, channels);
}

/// A tiny object-safe serialisation shim so samples of different types share one helper.
mod erased {
    pub trait Ser {
        fn to_value(&self) -> serde_json::Value;
    }
    impl<T: serde::Serialize> Ser for T {
        fn to_value(&self) -> serde_json::Value {
            serde_json::to_value(self).unwrap()
        }
    }
}

// ---- recording and the catalogue ---------------------------------------------------------

#[test]
fn recorded_session_reads_back_and_is_catalogued() {
    let (dir, store) = open_temp();
    let row = synthetic(&store, 11, 1000, &["demo", "x"]);
    assert_eq!(row.status, SessionStatus::Complete);
    assert_eq!(row.kind, SessionKind::Synthetic);
    assert_eq!(row.cycles, 1000);
    assert_eq!(row.tags, vec!["demo".to_string(), "x".to_string()]);
    assert_eq!(row.seed, 11);
    assert!(row.mcap_path.ends_with("mcap/session-000001.mcap"));
    let size = std::fs::metadata(&row.mcap_path).unwrap().len();
    assert_eq!(row.mcap_size_bytes, size);

    // The episodes cover every cycle, in order, without gaps.
    let episodes = store.episodes(row.id).unwrap();
    assert!(!episodes.is_empty());
    assert_eq!(episodes[0].first_cycle, 0);
    assert_eq!(episodes.last().unwrap().last_cycle, 999);
    for pair in episodes.windows(2) {
        assert_eq!(pair[1].first_cycle, pair[0].last_cycle + 1);
        assert_eq!(pair[1].index, pair[0].index + 1);
    }
    let goals: u32 = episodes.iter().map(|e| e.goals_for).sum();
    assert_eq!(row.goals_for, goals);

    // Percepts and actions read back exactly as generated.
    let mut session = SyntheticSession::new(11);
    let expected: Vec<_> = (0..1000).map(|_| session.next_cycle()).collect();
    let read = read_percept_actions(&row.mcap_path, ReadMode::Strict).unwrap();
    assert_eq!(read.len(), 1000);
    for (r, e) in read.iter().zip(&expected) {
        assert_eq!(r.percept, e.percept);
        assert_eq!(r.action, e.action);
    }

    // Reopening finds it complete, not interrupted.
    drop(store);
    let store = Store::open_at(&testing::location(dir.path())).unwrap();
    assert_eq!(
        store.session(row.id).unwrap().status,
        SessionStatus::Complete
    );
}

#[test]
fn catalogue_uses_wal_and_filters_sessions() {
    let (dir, store) = open_temp();
    let a = synthetic(&store, 1, 50, &["left"]);
    let b = synthetic(&store, 2, 50, &["right", "left"]);
    let mut meta = SessionMeta::new(SessionKind::Human, "dribble-static", 3);
    meta.tags = vec!["right".into()];
    let mut rec = store.begin_session(meta).unwrap();
    rec.record_cycle(&SyntheticSession::new(3).next_cycle())
        .unwrap();
    let c = rec.finish(Some(Outcome::Goal)).unwrap();
    assert_eq!(c.result, Some(Outcome::Goal));

    let ids = |f: SessionFilter| -> Vec<i64> {
        store.sessions(&f).unwrap().iter().map(|s| s.id.0).collect()
    };
    assert_eq!(ids(SessionFilter::default()), vec![a.id.0, b.id.0, c.id.0]);
    assert_eq!(
        ids(SessionFilter {
            kind: Some(SessionKind::Synthetic),
            ..Default::default()
        }),
        vec![a.id.0, b.id.0]
    );
    assert_eq!(
        ids(SessionFilter {
            scenario: Some("dribble-static".into()),
            ..Default::default()
        }),
        vec![c.id.0]
    );
    assert_eq!(
        ids(SessionFilter {
            tags: vec!["left".into(), "right".into()],
            ..Default::default()
        }),
        vec![b.id.0]
    );
    assert_eq!(
        ids(SessionFilter {
            since_ms: Some(c.started_at_ms + 1),
            ..Default::default()
        }),
        Vec::<i64>::new()
    );
    assert_eq!(
        ids(SessionFilter {
            until_ms: Some(a.started_at_ms),
            ..Default::default()
        }),
        Vec::<i64>::new()
    );
    assert_eq!(
        ids(SessionFilter {
            limit: Some(1),
            offset: Some(1),
            ..Default::default()
        }),
        vec![b.id.0]
    );
    store.close();
    if testing::on_postgres() {
        return;
    }

    // The catalogue is in WAL mode (read straight from the file with a fresh connection).
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    let mode: String = rt.block_on(async {
        use sqlx::ConnectOptions;
        let mut conn = sqlx::sqlite::SqliteConnectOptions::new()
            .filename(dir.path().join("touchline.sqlite"))
            .connect()
            .await
            .unwrap();
        sqlx::query_scalar("PRAGMA journal_mode")
            .fetch_one(&mut conn)
            .await
            .unwrap()
    });
    assert_eq!(mode, "wal");
}

#[test]
fn recorder_rejects_inconsistent_records() {
    let (_dir, store) = open_temp();
    let mut rec = store
        .begin_session(SessionMeta::new(SessionKind::Agent, "match", 1))
        .unwrap();
    let mut gen = SyntheticSession::new(1);
    let first = gen.next_cycle();
    rec.record_cycle(&first).unwrap();
    let err = rec.record_cycle(&first).unwrap_err().to_string();
    assert_eq!(
        err,
        "session 1: cycle record rejected: cycle 0 does not follow cycle 0 (cycles must increase)"
    );
    let mut second = gen.next_cycle();
    second.action.cycle = 7;
    let err = rec.record_cycle(&second).unwrap_err().to_string();
    assert_eq!(
        err,
        "session 1: cycle record rejected: /action message says cycle 7, the record says cycle 1"
    );
    second.action.cycle = 1;
    second.percept.attributes.insert("X".into(), f64::NAN);
    let err = rec.record_cycle(&second).unwrap_err().to_string();
    assert_eq!(
        err,
        "session 1: cycle record rejected: attribute `X` is NaN, expected a finite number"
    );
    let row = rec.finish(None).unwrap();
    assert_eq!(row.cycles, 1);
}

// ---- the official Python reader ----------------------------------------------------------

#[test]
fn python_mcap_reads_every_message_of_a_session() {
    let (_dir, store) = open_temp();
    let row = synthetic(&store, 5, 700, &[]);
    let episodes = store.episodes(row.id).unwrap().len() as u64;
    let mut session = SyntheticSession::new(5);
    let events: u64 = (0..700)
        .map(|_| session.next_cycle().events.len() as u64)
        .sum();
    let summary = support::python_read_mcap(&row.mcap_path);
    let counts = &summary["counts"];
    assert_eq!(counts["/session"], 1);
    assert_eq!(counts["/world"], 700);
    assert_eq!(counts["/percept"], 700);
    assert_eq!(counts["/action"], 700);
    assert_eq!(counts["/rule"], 700);
    assert_eq!(counts["/events"], events);
    assert_eq!(counts["/episode"], episodes);
    assert_eq!(summary["message_count"], 1 + 4 * 700 + events + episodes);
    assert_eq!(summary["schemas"]["/world"], "touchline.WorldState");
    assert_eq!(summary["schemas"]["/session"], "touchline.SessionMetadata");
}

// ---- kill -9, interrupted, repair --------------------------------------------------------

#[test]
fn killed_writer_leaves_an_interrupted_session_that_repair_fixes() {
    use std::os::unix::process::ExitStatusExt;
    let dir = tempfile::tempdir().unwrap();
    let mut child = support::Reaped(
        std::process::Command::new(env!("CARGO_BIN_EXE_touchline-store-writer"))
            .arg(dir.path())
            .args(["21", "forever", "40"])
            .stdout(std::process::Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let mut lines = std::io::BufReader::new(child.stdout.take().unwrap()).lines();
    let mut flushed = 0u64;
    for _ in 0..5 {
        let line = lines.next().unwrap().unwrap();
        flushed = line.strip_prefix("flushed ").unwrap().parse().unwrap();
    }
    child.kill().unwrap(); // SIGKILL
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(9));
    assert!(flushed >= 200);

    let store = Store::open_at(&testing::location(dir.path())).unwrap();
    let row = store.session(SessionId(1)).unwrap();
    assert_eq!(row.status, SessionStatus::Interrupted);
    assert!(
        row.cycles >= flushed,
        "{} readable < {flushed} flushed",
        row.cycles
    );
    assert_eq!(row.tags, vec!["writer-helper".to_string()]);

    // The torn file reads up to its last flushed chunk, and only tolerantly.
    let tolerant = read_percept_actions(&row.mcap_path, ReadMode::Tolerant).unwrap();
    assert_eq!(tolerant.len() as u64, row.cycles);
    let strict = read_percept_actions(&row.mcap_path, ReadMode::Strict).unwrap_err();
    assert!(
        strict
            .to_string()
            .starts_with(&format!("{}: damaged MCAP file", row.mcap_path.display())),
        "{strict}"
    );
    // The prefix is exactly what the generator made.
    let mut gen = SyntheticSession::new(21);
    for pa in &tolerant {
        let expected = gen.next_cycle();
        assert_eq!(pa.percept, expected.percept);
    }

    let report = store.repair_session(row.id).unwrap();
    assert_eq!(report.cycles, row.cycles);
    let repaired = read_percept_actions(&row.mcap_path, ReadMode::Strict).unwrap();
    assert_eq!(repaired.len() as u64, row.cycles);
    let summary = support::python_read_mcap(&row.mcap_path);
    assert_eq!(summary["counts"]["/percept"], row.cycles);
    let after = store.session(row.id).unwrap();
    assert_eq!(after.status, SessionStatus::Interrupted);
    assert!(after.repaired_at_ms.is_some());
    assert_eq!(after.mcap_size_bytes, report.size_after_bytes);
    // Episodes that ended before the kill are in the catalogue, and so is the one the kill
    // cut: `aborted`, up to the last readable cycle, right after the last one that ended.
    let episodes = store.episodes(row.id).unwrap();
    let cut = episodes.last().expect("the cut episode has a row");
    assert_eq!(
        cut.outcome,
        touchline_store::schema::Outcome::Aborted,
        "{episodes:?}"
    );
    assert_eq!(u64::from(cut.last_cycle) + 1, row.cycles, "{episodes:?}");
    for (k, e) in episodes.iter().enumerate() {
        assert_eq!(e.index as usize, k, "{episodes:?}");
    }
    if let Some(before) = episodes.iter().rev().nth(1) {
        assert_eq!(before.last_cycle + 1, cut.first_cycle, "{episodes:?}");
        assert_ne!(before.outcome, touchline_store::schema::Outcome::Aborted);
    }
}

/// A writer killed between filing its session's row and creating the file leaves a row with
/// no file: it is interrupted with no cycles, and repair writes the file its row describes.
#[test]
fn a_session_whose_file_was_never_created_is_repaired_from_its_row() {
    use std::os::unix::process::ExitStatusExt;
    let dir = tempfile::tempdir().unwrap();
    let mut child = support::Reaped(
        std::process::Command::new(env!("CARGO_BIN_EXE_touchline-store-writer"))
            .arg(dir.path())
            .args(["22", "forever", "40"])
            .stdout(std::process::Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let mut lines = std::io::BufReader::new(child.stdout.take().unwrap()).lines();
    assert!(lines.next().unwrap().unwrap().starts_with("flushed "));
    child.kill().unwrap(); // SIGKILL
    assert_eq!(child.wait().unwrap().signal(), Some(9));
    // As if the kill had come before the file existed.
    let file = dir.path().join("mcap/session-000001.mcap");
    std::fs::remove_file(&file).unwrap();

    let store = Store::open_at(&testing::location(dir.path())).unwrap();
    let row = store.session(SessionId(1)).unwrap();
    assert_eq!((row.status, row.cycles), (SessionStatus::Interrupted, 0));
    let report = store.repair_session(row.id).unwrap();
    assert_eq!(
        (report.cycles, report.messages, report.size_before_bytes),
        (0, 1, 0)
    );
    assert_eq!(
        report.stopped_early.as_deref(),
        Some("the file was never created")
    );
    let summary = support::python_read_mcap(&row.mcap_path);
    assert_eq!(summary["counts"]["/session"], 1, "{summary}");
    let mut seen = None;
    touchline_store::flaws::for_each_session_item(&row.mcap_path, ReadMode::Strict, |item| {
        if let touchline_store::flaws::SessionItem::Metadata(m) = item {
            seen = Some(m);
        }
        Ok(())
    })
    .unwrap();
    let seen = seen.expect("the repaired file describes its session");
    assert_eq!((seen.session_id, seen.seed), (row.id, row.seed));
    assert_eq!(seen.tags, row.tags);
    let after = store.session(row.id).unwrap();
    assert!(after.repaired_at_ms.is_some());
    assert_eq!(after.status, SessionStatus::Interrupted);
}

#[test]
fn completed_sessions_are_never_rewritten() {
    let (_dir, store) = open_temp();
    let row = synthetic(&store, 2, 100, &[]);
    let before = std::fs::read(&row.mcap_path).unwrap();
    let err = store.repair_session(row.id).unwrap_err();
    assert_eq!(
        err.to_string(),
        "session 1 is complete: completed sessions are never rewritten"
    );
    assert_eq!(std::fs::read(&row.mcap_path).unwrap(), before);
    assert_eq!(store.session(row.id).unwrap(), row);
}

#[test]
fn live_writer_is_not_marked_interrupted() {
    let (dir, store) = open_temp();
    let mut rec = store
        .begin_session(SessionMeta::new(SessionKind::Agent, "match", 9))
        .unwrap();
    rec.record_cycle(&SyntheticSession::new(9).next_cycle())
        .unwrap();
    // A second open of the same data directory while the recorder holds its lock.
    let other = Store::open_at(&testing::location(dir.path())).unwrap();
    assert_eq!(
        other.session(rec.id()).unwrap().status,
        SessionStatus::Recording
    );
    let err = other.repair_session(rec.id()).unwrap_err().to_string();
    assert_eq!(err, "session 1 is recording: it is still being recorded");
    let row = rec.finish(None).unwrap();
    assert_eq!(row.status, SessionStatus::Complete);
    // A recorder dropped without finishing is found interrupted by the next open.
    let rec = store
        .begin_session(SessionMeta::new(SessionKind::Agent, "match", 10))
        .unwrap();
    let id = rec.id();
    drop(rec);
    let reopened = Store::open_at(&testing::location(dir.path())).unwrap();
    assert_eq!(
        reopened.session(id).unwrap().status,
        SessionStatus::Interrupted
    );
}

// ---- delete ------------------------------------------------------------------------------

#[test]
fn delete_keeps_the_row_and_purge_removes_the_file() {
    let (_dir, store) = open_temp();
    let a = synthetic(&store, 1, 20, &[]);
    let b = synthetic(&store, 2, 20, &[]);
    let deleted = store
        .delete_session(a.id, DeleteOptions::default())
        .unwrap();
    assert_eq!(deleted.status, SessionStatus::Deleted);
    assert!(!deleted.purged);
    assert!(a.mcap_path.exists());
    let listed: Vec<SessionId> = store
        .sessions(&SessionFilter::default())
        .unwrap()
        .iter()
        .map(|s| s.id)
        .collect();
    assert_eq!(listed, vec![b.id]);
    let purged = store
        .delete_session(b.id, DeleteOptions { purge: true })
        .unwrap();
    assert!(purged.purged);
    assert!(!b.mcap_path.exists());
    let deleted_rows = store
        .sessions(&SessionFilter {
            status: Some(SessionStatus::Deleted),
            ..Default::default()
        })
        .unwrap();
    assert_eq!(deleted_rows.len(), 2);
}

// ---- data sets ---------------------------------------------------------------------------

#[test]
fn arff_import_then_build_reproduces_the_reference_file_exactly() {
    let (dir, store) = open_temp();
    let path = dir.path().join("robosoccer_5370.arff");
    std::fs::write(&path, REFERENCE_ARFF).unwrap();
    let mut meta = SessionMeta::new(SessionKind::Human, "dribble-static", 0);
    meta.tags = vec!["imported".into()];
    let row = store.import_arff(&path, meta).unwrap();
    assert_eq!(row.cycles, 5370);
    assert_eq!(row.kind, SessionKind::Human);
    let dataset = store
        .build_dataset(&SessionFilter::default(), &DatasetOptions::default())
        .unwrap();
    assert_eq!(dataset.instances.len(), 5370);
    assert_eq!(dataset.to_arff(), REFERENCE_ARFF);
    let csv = dataset.to_csv();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "X,Y,Angle,Angle_Ball,Distance_Ball,Distance_Opposite1,Angle_Opposite1,Valid_Opposite1,\
         Distance_Opposite2,Angle_Opposite2,Valid_Opposite2,Angle_Opponent_goal,\
         Distance_Opponent_Goal,Valid_Opponent_Goal,action"
    );
    assert_eq!(
        lines.next().unwrap(),
        "9.65,16.35,-47.3,-13,6,13.5,16,1,49.4,4,1,26,45.6,1,dash60"
    );
    assert_eq!(dataset.fingerprint().len(), 64);
}

#[test]
fn synthetic_dataset_has_the_reference_header_and_memory_on_request() {
    let (_dir, store) = open_temp();
    let row = synthetic(&store, 4, 300, &["train"]);
    synthetic(&store, 5, 300, &["other"]);
    let filter = SessionFilter {
        tags: vec!["train".into()],
        ..Default::default()
    };
    let plain = store
        .build_dataset(&filter, &DatasetOptions::default())
        .unwrap();
    assert_eq!(plain.sessions, vec![row.id]);
    assert_eq!(plain.instances.len(), 300);
    let arff = plain.to_arff();
    let reference_header = REFERENCE_ARFF.split("@data\n").next().unwrap();
    let header = arff.split("@data\n").next().unwrap();
    assert_eq!(
        header.replacen("robosoccer_trace_300", "robosoccer_trace_5370", 1),
        reference_header
    );
    let parsed = parse_arff(Path::new("x.arff"), &arff).unwrap();
    assert_eq!(parsed.rows.len(), 300);

    let memory = store
        .build_dataset(
            &filter,
            &DatasetOptions {
                with_memory: true,
                ..DatasetOptions::default()
            },
        )
        .unwrap();
    assert_eq!(
        memory.attributes[14..],
        [
            "Cycles_Since_Ball_Seen".to_string(),
            "Last_Action_Kick".to_string()
        ]
    );
    assert!(memory
        .to_arff()
        .contains("@attribute Valid_Opponent_Goal numeric\n@attribute Cycles_Since_Ball_Seen numeric\n@attribute Last_Action_Kick numeric\n@attribute action {"));
    assert_eq!(memory.instances[0].values.len(), 16);
    assert_ne!(memory.fingerprint(), plain.fingerprint());
}

/// Records one session whose cycle `c` has `X = c` (so an instance names its percept's
/// cycle), action `dash60` (`none` on every 7th cycle), and the play mode `mode(c)`, either in
/// `/world` (ground truth) or, with `world = false`, as `/events` (play-mode changes or
/// referee messages). Episodes end after the cycles in `episode_ends`.
fn mode_session(
    store: &Store,
    cycles: u32,
    episode_ends: &[u32],
    world: bool,
    mode: impl Fn(u32) -> (PlayEventKind, &'static str),
) -> touchline_store::SessionRow {
    use touchline_store::schema::{Action, ActionLabel, CycleRecord, Percept, WorldState};
    let mut recorder = store
        .begin_session(SessionMeta::new(SessionKind::Human, "match", 1))
        .unwrap();
    let mut last: Option<&str> = None;
    for cycle in 0..cycles {
        let (kind, text) = mode(cycle);
        let mut attributes = BTreeMap::new();
        attributes.insert("X".to_string(), f64::from(cycle));
        let events = if !world && last != Some(text) {
            last = Some(text);
            vec![PlayEvent {
                cycle,
                kind,
                text: text.into(),
            }]
        } else {
            Vec::new()
        };
        recorder
            .record_cycle(&CycleRecord {
                cycle,
                world: world.then(|| WorldState {
                    cycle,
                    play_mode: text.into(),
                    score_left: 0,
                    score_right: 0,
                    ball: Default::default(),
                    players: Vec::new(),
                }),
                percept: Percept {
                    cycle,
                    messages: Vec::new(),
                    attributes,
                    memory: BTreeMap::new(),
                },
                action: Action {
                    cycle,
                    label: if cycle % 7 == 6 {
                        ActionLabel::None
                    } else {
                        ActionLabel::Dash60
                    },
                    command: String::new(),
                },
                rule: None,
                events,
            })
            .unwrap();
        if episode_ends.contains(&cycle) {
            recorder
                .end_episode(touchline_store::EpisodeSummary {
                    outcome: Outcome::Timeout,
                    goals_for: 0,
                    goals_against: 0,
                })
                .unwrap();
        }
    }
    recorder.finish(None).unwrap()
}

/// The `X` (the percept's cycle) of every instance.
fn percept_cycles(store: &Store, options: DatasetOptions) -> Vec<u32> {
    let dataset = store
        .build_dataset(&SessionFilter::default(), &options)
        .unwrap();
    dataset
        .instances
        .iter()
        .map(|i| i.values[0].unwrap() as u32)
        .collect()
}

#[test]
fn lag_pairs_each_action_with_the_percept_k_cycles_before_within_its_episode() {
    let (_dir, store) = open_temp();
    // Episodes: cycles 0..=9, 10..=19, and 20..=24 (the last one never ended: a cut episode).
    mode_session(&store, 25, &[9, 19], true, |_| {
        (PlayEventKind::PlayMode, "play_on")
    });
    let acting: Vec<u32> = (0..25).filter(|c| c % 7 != 6).collect();
    let all_modes = |lag_cycles| DatasetOptions {
        lag_cycles,
        play_on_only: false,
        ..DatasetOptions::default()
    };
    assert_eq!(percept_cycles(&store, all_modes(0)), acting);
    // Lag 2: the action of cycle c gets the percept of c - 2; the first two cycles of each
    // episode have none and are dropped, whatever their own action.
    let expected: Vec<u32> = acting
        .iter()
        .filter(|&&c| ![0, 1, 10, 11, 20, 21].contains(&c))
        .map(|&c| c - 2)
        .collect();
    assert_eq!(percept_cycles(&store, all_modes(2)), expected);
    // The percept of a `none` cycle still pairs with a later action: cycle 8's action reads
    // cycle 6's percept (cycle 6's own action is `none`).
    assert!(expected.contains(&6));
    // A lag longer than every episode leaves nothing.
    assert!(percept_cycles(&store, all_modes(11)).is_empty());
}

#[test]
fn play_on_only_keeps_play_on_and_the_players_own_set_plays() {
    let (_dir, store) = open_temp();
    let mode = |c: u32| -> &'static str {
        match c {
            0..=3 => "before_kick_off",
            4..=7 => "kick_off_l",
            8..=15 => "play_on",
            16..=19 => "goal_l",
            20..=23 => "kick_off_r",
            24..=27 => "free_kick_l",
            28..=31 => "foul_charge_r",
            _ => "time_over",
        }
    };
    // Ground truth in /world.
    mode_session(&store, 36, &[35], true, |c| {
        (PlayEventKind::PlayMode, mode(c))
    });
    let kept: Vec<u32> = (0..36)
        .filter(|&c| c % 7 != 6 && matches!(mode(c), "kick_off_l" | "play_on" | "free_kick_l"))
        .collect();
    assert_eq!(kept, [4, 5, 7, 8, 9, 10, 11, 12, 14, 15, 24, 25, 26]);
    assert_eq!(percept_cycles(&store, DatasetOptions::default()), kept);
    let everything: Vec<u32> = (0..36).filter(|c| c % 7 != 6).collect();
    let off = DatasetOptions {
        play_on_only: false,
        ..DatasetOptions::default()
    };
    assert_eq!(percept_cycles(&store, off), everything);

    // The same modes recorded as play-mode events only (no ground truth), and as the referee
    // messages an external server sends (`goal_l_1` announces `goal_l`).
    for kind in [PlayEventKind::PlayMode, PlayEventKind::Referee] {
        let (_dir, store) = open_temp();
        mode_session(&store, 36, &[35], false, |c| {
            let text = match (kind, mode(c)) {
                (PlayEventKind::Referee, "goal_l") => "goal_l_1",
                (_, m) => m,
            };
            (kind, text)
        });
        assert_eq!(
            percept_cycles(&store, DatasetOptions::default()),
            kept,
            "{kind:?}"
        );
    }

    // Lag and play-on-only together: the play mode is the action's cycle's.
    let lagged = DatasetOptions {
        lag_cycles: 1,
        ..DatasetOptions::default()
    };
    let expected: Vec<u32> = kept.iter().map(|c| c - 1).collect();
    assert_eq!(percept_cycles(&store, lagged), expected);
}

/// Records one human `find-ball` session whose cycles have these (attributes, memory
/// attributes, action), from cycle 0.
fn record_percepts(
    store: &Store,
    cycles: impl IntoIterator<
        Item = (
            Vec<(&'static str, f64)>,
            Vec<(&'static str, f64)>,
            touchline_store::schema::ActionLabel,
        ),
    >,
) {
    use touchline_store::schema::{Action, CycleRecord, Percept};
    let named = |pairs: Vec<(&str, f64)>| -> BTreeMap<String, f64> {
        pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
    };
    let mut recorder = store
        .begin_session(SessionMeta::new(SessionKind::Human, "find-ball", 1))
        .unwrap();
    for (cycle, (attributes, memory, label)) in (0u32..).zip(cycles) {
        recorder
            .record_cycle(&CycleRecord {
                cycle,
                world: None,
                percept: Percept {
                    cycle,
                    messages: Vec::new(),
                    attributes: named(attributes),
                    memory: named(memory),
                },
                action: Action {
                    cycle,
                    label,
                    command: String::new(),
                },
                rule: None,
                events: Vec::new(),
            })
            .unwrap();
    }
    recorder.finish(None).unwrap();
}

#[test]
fn a_lagged_view_is_turned_by_the_players_own_turns_since() {
    use touchline_store::schema::ActionLabel;
    let (_dir, store) = open_temp();
    // (action, Angle, Angle_Ball): the player turns left twice, then right, then dashes.
    let cycles = [
        (ActionLabel::Turn10, 175.0, 40.0),
        (ActionLabel::Turn10, -175.0, 30.0),
        (ActionLabel::TurnMinus10, -165.0, 20.0),
        (ActionLabel::Dash99, -175.0, 30.0),
        (ActionLabel::Kick60, -175.0, 30.0),
    ];
    record_percepts(
        &store,
        cycles.map(|(label, angle, angle_ball)| {
            (
                vec![
                    ("Angle", angle),
                    ("Angle_Ball", angle_ball),
                    ("Distance_Ball", 8.0),
                    ("Angle_Opponent_goal", -178.0),
                ],
                vec![("Valid_Ball", 1.0), ("Mem_Ball_Age", 0.0)],
                label,
            )
        }),
    );
    let rows = |efference_copy| {
        let dataset = store
            .build_dataset(
                &SessionFilter::default(),
                &DatasetOptions {
                    lag_cycles: 2,
                    efference_copy,
                    ..DatasetOptions::default()
                },
            )
            .unwrap();
        let column = |name: &str| dataset.attributes.iter().position(|a| a == name).unwrap();
        let (angle, ball, goal, dist) = (
            column("Angle"),
            column("Angle_Ball"),
            column("Angle_Opponent_goal"),
            column("Distance_Ball"),
        );
        dataset
            .instances
            .iter()
            .map(|i| {
                [angle, ball, goal, dist]
                    .map(|c| i.values[c].unwrap())
                    .to_vec()
            })
            .collect::<Vec<_>>()
    };
    // Cycle 2's action reads cycle 0's view turned by cycles 0 and 1 (+20: the view line
    // wraps past 180, the goal's angle past -180); cycle 3's reads cycle 1's turned by +10 - 10;
    // cycle 4's reads cycle 2's turned by -10 (cycle 3 dashed).
    assert_eq!(
        rows(true),
        [
            vec![-165.0, 20.0, 162.0, 8.0],
            vec![-175.0, 30.0, -178.0, 8.0],
            vec![-175.0, 30.0, -168.0, 8.0],
        ]
    );
    assert_eq!(
        rows(false),
        [
            vec![175.0, 40.0, -178.0, 8.0],
            vec![-175.0, 30.0, -178.0, 8.0],
            vec![-165.0, 20.0, -178.0, 8.0],
        ]
    );
}

#[test]
fn a_lost_ball_is_far_behind_not_at_distance_zero() {
    use touchline_store::schema::ActionLabel;
    let (dir, store) = open_temp();
    // (Valid_Ball, Mem_Ball_Age, Distance_Ball, Angle_Ball): never seen, remembered, remembered
    // too long ago, remembered inside the view cone, remembered within 3 m, seen.
    let cycles = [
        (0.0, 999.0, 0.0, 0.0),
        (0.0, 6.0, 7.5, 60.0),
        (0.0, 12.0, 7.5, 60.0),
        (0.0, 6.0, 7.5, 20.0),
        (0.0, 6.0, 2.5, 120.0),
        (1.0, 0.0, 3.25, 0.0),
    ];
    record_percepts(
        &store,
        cycles.map(|(valid, age, distance, angle)| {
            (
                vec![
                    ("Distance_Ball", distance),
                    ("Angle_Ball", angle),
                    ("Distance_Opposite1", 0.0),
                    ("Valid_Opposite1", 0.0),
                ],
                vec![("Valid_Ball", valid), ("Mem_Ball_Age", age)],
                ActionLabel::Turn10,
            )
        }),
    );
    let dataset = store
        .build_dataset(&SessionFilter::default(), &DatasetOptions::default())
        .unwrap();
    let column = |name: &str| dataset.attributes.iter().position(|a| a == name).unwrap();
    let (angle, distance, opp) = (
        column("Angle_Ball"),
        column("Distance_Ball"),
        column("Distance_Opposite1"),
    );
    let rows: Vec<(Option<f64>, Option<f64>, Option<f64>)> = dataset
        .instances
        .iter()
        .map(|i| (i.values[angle], i.values[distance], i.values[opp]))
        .collect();
    // A lost ball is 200 m straight behind; an opponent not seen keeps the reference data
    // sets' 0 (with Valid_Opposite1 = 0).
    let lost = (Some(180.0), Some(200.0), Some(0.0));
    assert_eq!(
        rows,
        [
            lost,
            (Some(60.0), Some(7.5), Some(0.0)),
            lost,
            lost,
            lost,
            (Some(0.0), Some(3.25), Some(0.0)),
        ]
    );
    // Attributes not recorded are `?` in ARFF, an empty field in CSV, and read back as missing.
    let arff = dataset.to_arff();
    let first_row = arff
        .split("@data\n")
        .nth(1)
        .unwrap()
        .lines()
        .next()
        .unwrap();
    assert!(first_row.starts_with("?,?,?,180,200,0,?,0,"), "{first_row}");
    let csv = dataset.to_csv();
    assert!(csv.lines().nth(1).unwrap().starts_with(",,,180,200,0,,0,"));
    let parsed = parse_arff(&dir.path().join("x.arff"), &arff).unwrap();
    assert_eq!(parsed.rows[0].values[0], None);
    assert_eq!(parsed.rows[0].values[distance], Some(200.0));
    assert_eq!(parsed.rows[1].values[distance], Some(7.5));
}

// ---- bad input ---------------------------------------------------------------------------

fn session_count(store: &Store) -> usize {
    store.sessions(&SessionFilter::default()).unwrap().len()
}

#[test]
fn arff_with_a_wrong_value_names_file_and_line_and_changes_nothing() {
    let (dir, store) = open_temp();
    synthetic(&store, 1, 10, &[]);
    let mut lines: Vec<&str> = REFERENCE_ARFF.lines().collect();
    // Line 20 is the first data row; its Angle_Ball becomes text.
    let broken = lines[19].replacen(",-13,", ",abc,", 1);
    lines[19] = &broken;
    let path = dir.path().join("broken.arff");
    std::fs::write(&path, lines.join("\n")).unwrap();
    let err = store
        .import_arff(&path, SessionMeta::new(SessionKind::Human, "x", 0))
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        format!(
            "{} line 20: attribute `Angle_Ball` expects a number, got `abc`",
            path.display()
        )
    );
    let wrong_class = REFERENCE_ARFF.replacen(",dash60\n", ",jump\n", 1);
    std::fs::write(&path, wrong_class).unwrap();
    let err = store
        .import_arff(&path, SessionMeta::new(SessionKind::Human, "x", 0))
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        format!(
            "{} line 20: class attribute `action` expects one of its declared values, got `jump`",
            path.display()
        )
    );
    // A header with no data rows is not a session of 0 cycles.
    let header_only = REFERENCE_ARFF
        .split_inclusive('\n')
        .take_while(|l| !l.starts_with("@data"))
        .collect::<String>()
        + "@data\n";
    std::fs::write(&path, &header_only).unwrap();
    let err = store
        .import_arff(&path, SessionMeta::new(SessionKind::Human, "x", 0))
        .unwrap_err();
    assert!(
        err.to_string()
            .ends_with("the data set has no instances: nothing to import"),
        "{err}"
    );
    assert_eq!(session_count(&store), 1);
    let mcaps = std::fs::read_dir(dir.path().join("mcap")).unwrap().count();
    assert_eq!(mcaps, 1);
}

#[test]
fn a_lost_catalogue_beside_recordings_is_refused_not_replaced() {
    let (dir, store) = open_sqlite_temp();
    synthetic(&store, 1, 20, &[]);
    synthetic(&store, 2, 20, &[]);
    store.close();
    drop(store);
    // The catalogue replaced by a 0-byte file (its WAL gone with it), the recordings still
    // there. Unlinked rather than truncated: a closing connection's last checkpoint may still
    // write to the old file.
    let db = dir.path().join("touchline.sqlite");
    for name in [
        "touchline.sqlite",
        "touchline.sqlite-wal",
        "touchline.sqlite-shm",
    ] {
        let _ = std::fs::remove_file(dir.path().join(name));
    }
    std::fs::write(&db, b"").unwrap();
    let listing: Vec<String> = std::fs::read_dir(dir.path().join("mcap"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let err = match Store::open(dir.path()) {
        Ok(s) => panic!(
            "opened with {} sessions beside {listing:?}",
            s.sessions(&SessionFilter::default()).unwrap().len()
        ),
        Err(e) => e.to_string(),
    };
    assert!(
        err.starts_with(&format!("catalogue {} holds no session", db.display())),
        "{err}"
    );
    assert!(err.contains("holds 2 session file(s)"), "{err}");
    assert!(err.contains("restore it from a backup"), "{err}");
    // Nothing was overwritten: both recordings are still there, and a new session would not
    // collide with them because none was started.
    let mcaps = std::fs::read_dir(dir.path().join("mcap")).unwrap().count();
    assert_eq!(mcaps, 2);
    // A data directory that is a file cannot be a store: said with its path.
    let file = dir.path().join("plain-file");
    std::fs::write(&file, b"x").unwrap();
    let err = Store::open(&file).unwrap_err().to_string();
    assert!(
        err.starts_with(&format!("{} is not writable", file.join("mcap").display())),
        "{err}"
    );
}

#[test]
fn unknown_session_ids_are_named() {
    let (_dir, store) = open_temp();
    let err = store.session(SessionId(42)).unwrap_err();
    assert!(matches!(err, StoreError::UnknownSession(SessionId(42))));
    assert_eq!(err.to_string(), "unknown session id 42");
    assert_eq!(
        store.repair_session(SessionId(42)).unwrap_err().to_string(),
        "unknown session id 42"
    );
    assert_eq!(
        store
            .delete_session(SessionId(42), DeleteOptions::default())
            .unwrap_err()
            .to_string(),
        "unknown session id 42"
    );
    assert_eq!(
        "abc".parse::<SessionId>().unwrap_err().to_string(),
        "bad session id `abc`: expected a positive integer"
    );
}

#[test]
fn foreign_and_truncated_mcap_files_are_named_and_change_nothing() {
    let (dir, store) = open_temp();
    let complete = synthetic(&store, 1, 400, &[]);
    // An interrupted session whose file was replaced by something else entirely.
    let rec = store
        .begin_session(SessionMeta::new(SessionKind::Agent, "match", 2))
        .unwrap();
    let interrupted_id = rec.id();
    drop(rec);
    let store = Store::open_at(&testing::location(dir.path())).unwrap();
    let interrupted = store.session(interrupted_id).unwrap();
    assert_eq!(interrupted.status, SessionStatus::Interrupted);
    std::fs::write(&interrupted.mcap_path, b"PK\x03\x04 this is a zip file").unwrap();
    let err = store.repair_session(interrupted_id).unwrap_err();
    assert_eq!(
        err.to_string(),
        format!(
            "{}: not an MCAP file (it does not start with the MCAP magic bytes)",
            interrupted.mcap_path.display()
        )
    );
    assert_eq!(
        std::fs::read(&interrupted.mcap_path).unwrap(),
        b"PK\x03\x04 this is a zip file"
    );
    assert_eq!(store.session(interrupted_id).unwrap(), interrupted);

    // A complete session's file cut in half: building a data set names it and writes nothing.
    let bytes = std::fs::read(&complete.mcap_path).unwrap();
    std::fs::write(&complete.mcap_path, &bytes[..bytes.len() / 2]).unwrap();
    std::fs::write(&interrupted.mcap_path, b"").unwrap();
    let filter = SessionFilter {
        status: Some(SessionStatus::Complete),
        ..Default::default()
    };
    let err = store
        .build_dataset(&filter, &DatasetOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with(&format!(
            "{}: damaged MCAP file",
            complete.mcap_path.display()
        )),
        "{err}"
    );
    assert_eq!(store.session(complete.id).unwrap(), complete);
    // Exporting it as MCAP is refused too, naming it, and writes no file (it used to copy the
    // damaged bytes and say it had exported the session).
    let out = dir.path().join("exported.mcap");
    let err = store
        .export_session(complete.id, &out, touchline_store::ExportFormat::Mcap)
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with(&format!(
            "{}: damaged MCAP file",
            complete.mcap_path.display()
        )),
        "{err}"
    );
    assert!(!out.exists());
    assert!(!out.with_extension("export-tmp").exists());
    let counts: BTreeMap<_, _> = store
        .sessions(&SessionFilter::default())
        .unwrap()
        .iter()
        .map(|s| (s.id, s.status))
        .collect();
    assert_eq!(counts.len(), 2);
}

// ---- the async API -----------------------------------------------------------------------

#[tokio::test]
async fn async_api_records_a_session() {
    let dir = tempfile::tempdir().unwrap();
    let store = touchline_store::Store::open_at(&testing::location(dir.path()))
        .await
        .unwrap();
    let mut meta = SessionMeta::new(SessionKind::Agent, "dribble-static", 8);
    meta.rule_set_version = Some(RuleSetVersion(3));
    let mut rec = store.begin_session(meta).await.unwrap();
    let mut gen = SyntheticSession::new(8);
    for _ in 0..10 {
        rec.record_cycle(&gen.next_cycle()).unwrap();
    }
    let episode = rec
        .end_episode(touchline_store::EpisodeSummary {
            outcome: Outcome::Goal,
            goals_for: 1,
            goals_against: 0,
        })
        .await
        .unwrap();
    assert_eq!((episode.first_cycle, episode.last_cycle), (0, 9));
    let row = rec.finish(Some(Outcome::Win)).await.unwrap();
    assert_eq!(row.goals_for, 1);
    assert_eq!(row.rule_set_version, Some(RuleSetVersion(3)));
    assert_eq!(row.result, Some(Outcome::Win));
}

// ---- flaw-stat running totals (0005's triggers, on whichever catalogue the tests run on) ----

#[test]
fn flaw_stat_totals_follow_inserts_replacements_and_deletes() {
    use touchline_store::flaws::{
        FlawGroupBy, FlawGroupKey, FlawRuleCount, FlawStatsQuery, NewFlaw,
    };
    let (_dir, store) = open_temp();
    let a = synthetic(&store, 1, 700, &[]);
    let b = synthetic(&store, 2, 120, &[]);
    let episodes_a = store.episodes(a.id).unwrap();
    let episodes_b = store.episodes(b.id).unwrap();
    assert!(episodes_a.len() >= 2, "{episodes_a:?}");
    assert_eq!(a.rule_set_version, b.rule_set_version);
    assert_ne!(a.rule_set_version, Some(RuleSetVersion(1)));
    let trials = |eps: &[touchline_store::EpisodeRow]| eps.len().max(1) as u64;
    let rule = |index: u32, fired: u32| FlawRuleCount {
        rule_set_version: RuleSetVersion(1),
        rule_index: index,
        fired_count: fired,
    };
    let flaw =
        |kind: &str, episode: &touchline_store::EpisodeRow, rules: Vec<FlawRuleCount>| NewFlaw {
            kind: kind.into(),
            first_cycle: episode.first_cycle,
            last_cycle: episode.first_cycle + 1,
            rules,
        };
    let inner = store.inner();
    store
        .block_on(inner.insert_flaws(
            a.id,
            None,
            &[
                flaw("kick-forever", &episodes_a[0], vec![rule(3, 4), rule(2, 1)]),
                flaw("kick-forever", &episodes_a[0], vec![rule(3, 2)]),
                flaw("turn-cycle", &episodes_a[1], vec![rule(3, 5)]),
            ],
        ))
        .unwrap();
    let stats = |by: FlawGroupBy| -> Vec<(FlawGroupKey, u64, u64, u64, u64)> {
        store
            .block_on(inner.flaw_stats(&FlawStatsQuery {
                by,
                session_kind: None,
            }))
            .unwrap()
            .into_iter()
            .map(|r| (r.key, r.flaws, r.cycles, r.trials, r.trials_with_flaw))
            .collect()
    };
    let cycles = a.cycles + b.cycles;
    let all_trials = trials(&episodes_a) + trials(&episodes_b);
    let kind = |name: &str| FlawGroupKey::Kind(name.into());
    assert_eq!(
        stats(FlawGroupBy::Kind),
        vec![
            (kind("collision-stuck"), 0, cycles, all_trials, 0),
            (kind("kick-forever"), 2, cycles, all_trials, 1),
            (kind("no-effect"), 0, cycles, all_trials, 0),
            (kind("turn-cycle"), 1, cycles, all_trials, 1),
        ]
    );
    assert_eq!(
        stats(FlawGroupBy::Version),
        vec![(
            FlawGroupKey::Version(a.rule_set_version),
            3,
            cycles,
            all_trials,
            2
        )]
    );
    let rule_key = |index: u32| FlawGroupKey::Rule {
        rule_set_version: RuleSetVersion(1),
        rule_index: index,
    };
    // No session played rule set 1: no cycles or trials of its own.
    assert_eq!(
        stats(FlawGroupBy::Rule),
        vec![(rule_key(2), 1, 0, 0, 1), (rule_key(3), 3, 0, 0, 2)]
    );
    let top = store.block_on(inner.top_flaw_rules(None, 10)).unwrap();
    assert_eq!(
        top.iter()
            .map(|r| (r.rule_index, r.fired_count, r.flaws))
            .collect::<Vec<_>>(),
        vec![(3, 11, 3), (2, 1, 1)]
    );

    // Names order by bytes on both engines (a database the store creates on PostgreSQL has
    // the `C` collation, as SQLite's BINARY).
    if testing::on_postgres() {
        let collation: String = store
            .block_on(
                sqlx::query_scalar(
                    "SELECT CAST(datcollate AS TEXT) FROM pg_database \
                     WHERE datname = current_database()",
                )
                .fetch_one(inner.pool()),
            )
            .unwrap();
        assert_eq!(collation, "C");
    }

    // The identity-changing update 0005 refuses is refused on this catalogue too.
    let err = store
        .block_on(
            sqlx::query("UPDATE flaws SET kind = 'no-effect' WHERE session_id = $1")
                .bind(a.id.0)
                .execute(inner.pool()),
        )
        .unwrap_err()
        .to_string();
    assert!(err.contains("fixed once stored"), "{err}");

    // Replacing a session's flaws moves its shares; its rules leave with its old flaws.
    store
        .block_on(inner.replace_flaws(a.id, None, &[flaw("no-effect", &episodes_a[1], vec![])]))
        .unwrap();
    assert_eq!(
        stats(FlawGroupBy::Kind),
        vec![
            (kind("collision-stuck"), 0, cycles, all_trials, 0),
            (kind("kick-forever"), 0, cycles, all_trials, 0),
            (kind("no-effect"), 1, cycles, all_trials, 1),
            (kind("turn-cycle"), 0, cycles, all_trials, 0),
        ]
    );
    assert_eq!(stats(FlawGroupBy::Rule), vec![]);

    // A deleted session leaves every total.
    store
        .delete_session(b.id, DeleteOptions::default())
        .unwrap();
    assert_eq!(
        stats(FlawGroupBy::Scenario),
        vec![(
            FlawGroupKey::Scenario(a.scenario.clone()),
            1,
            a.cycles,
            trials(&episodes_a),
            1
        )]
    );
}
