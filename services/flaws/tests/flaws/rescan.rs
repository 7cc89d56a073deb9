//! Detectors over sessions stored in a real SQLite catalogue and MCAP files in a temp dir:
//! a rescan files the flaws under their trials with their rules, the stats views count them,
//! and a rescan with other thresholds changes the stored flaws and nothing else.

use std::collections::BTreeMap;
use touchline_agent::action::Action;
use touchline_agent::geometry::Vec2;
use touchline_flaws::{CycleInput, FlawConfig, FlawKind, LiveDetectors, RuleRef, Truth};
use touchline_store::flaws::{
    FlawGroupBy, FlawGroupKey, FlawRuleCount, FlawStatsQuery, NewFlaw, SessionDetector, FLAW_KINDS,
};
use touchline_store::schema::{
    Action as StoredAction, ActionLabel, BallState, CycleRecord, Outcome, Percept, PlayerState,
    RuleFired, SessionKind, SessionMetadata, Side, Vec2 as StoredVec2, WorldState,
};
use touchline_store::{EpisodeSummary, RuleSetVersion, SessionId, SessionMeta, Store};

/// The same conversion as `touchline_app::flawstore::new_flaw`, which the rescans use (this
/// crate's tests do not depend on the daemon, which depends on it).
pub(super) struct Detector {
    detectors: LiveDetectors,
    hash: String,
}

fn to_new(f: &touchline_flaws::Flaw) -> NewFlaw {
    NewFlaw {
        kind: f.kind.as_str().to_string(),
        first_cycle: f.first_cycle,
        last_cycle: f.last_cycle,
        rules: f
            .rules
            .iter()
            .map(|c| FlawRuleCount {
                rule_set_version: RuleSetVersion(c.rule.rule_set_version),
                rule_index: c.rule.rule_index,
                fired_count: c.fired,
            })
            .collect(),
    }
}

impl SessionDetector for Detector {
    fn begin(&mut self, _metadata: &SessionMetadata) {}
    fn cycle(&mut self, r: &CycleRecord) -> Vec<NewFlaw> {
        let w = r.world.as_ref().unwrap();
        let v = |p: StoredVec2| Vec2::new(p.x, p.y);
        let input = CycleInput {
            cycle: r.cycle,
            play_on: w.play_mode == "play_on",
            action: r.action.label.as_str().parse::<Action>().unwrap(),
            rule: r.rule.as_ref().map(|x| RuleRef {
                rule_set_version: x.rule_set_version.0,
                rule_index: x.rule_index,
            }),
            truth: Some(Truth::from_positions(
                v(w.players[0].pos_m),
                v(w.ball.pos_m),
                w.players[1..].iter().map(|p| v(p.pos_m)),
            )),
            percept: &r.percept.attributes,
        };
        self.detectors.push(&input).iter().map(to_new).collect()
    }
    fn end_segment(&mut self) -> Vec<NewFlaw> {
        self.detectors.finish().iter().map(to_new).collect()
    }
    fn config_hash(&self) -> Option<String> {
        Some(self.hash.clone())
    }
}

pub(super) fn detector(config: FlawConfig) -> Detector {
    Detector {
        hash: config.content_hash(),
        detectors: LiveDetectors::new(config),
    }
}

/// A cycle of the controlled player at (x, 0) with the ball at (ball_x, 0), one opponent far
/// away, percept `Angle = angle_deg`, rule `rule` of version 3.
fn record(
    cycle: u32,
    label: ActionLabel,
    x: f64,
    ball_x: f64,
    angle_deg: f64,
    rule: u32,
) -> CycleRecord {
    let player = |side, unum, x| PlayerState {
        side,
        unum,
        goalie: false,
        pos_m: StoredVec2 { x, y: 0.0 },
        vel_m_per_cycle: StoredVec2::default(),
        body_dir_deg: 0.0,
        neck_dir_deg: 0.0,
        stamina: 8000.0,
    };
    CycleRecord {
        cycle,
        world: Some(WorldState {
            cycle,
            play_mode: "play_on".into(),
            score_left: 0,
            score_right: 0,
            ball: BallState {
                pos_m: StoredVec2 { x: ball_x, y: 0.0 },
                vel_m_per_cycle: StoredVec2::default(),
            },
            players: vec![player(Side::Left, 1, x), player(Side::Right, 1, 40.0)],
        }),
        percept: Percept {
            cycle,
            messages: vec![],
            attributes: BTreeMap::from([("Angle".to_string(), angle_deg)]),
            memory: BTreeMap::new(),
        },
        action: StoredAction {
            cycle,
            label,
            command: String::new(),
        },
        rule: Some(RuleFired {
            cycle,
            rule_set_version: RuleSetVersion(3),
            rule_index: rule,
            rule_text: format!("rule {rule}"),
        }),
        events: vec![],
    }
}

/// Episode 0 (cycles 0..=19): kicks at a ball 5 m away at cycles 2..=9 (rule 1), dashes
/// otherwise. Episode 1 (cycles 20..=59): 36 left turns at cycles 21..=56 (rule 2).
pub(super) async fn record_agent_session(store: &Store) -> SessionId {
    let mut meta = SessionMeta::new(SessionKind::Agent, "find-ball", 7);
    meta.rule_set_version = Some(RuleSetVersion(3));
    let mut rec = store.begin_session(meta).await.unwrap();
    for c in 0..20u32 {
        let r = if (2..=9).contains(&c) {
            record(c, ActionLabel::Kick60, 0.0, 5.0, 0.0, 1)
        } else {
            record(c, ActionLabel::Dash99, f64::from(c), 30.0, f64::from(c), 0)
        };
        rec.record_cycle(&r).unwrap();
    }
    let timeout = EpisodeSummary {
        outcome: Outcome::Timeout,
        goals_for: 0,
        goals_against: 0,
    };
    rec.end_episode(timeout).await.unwrap();
    for c in 20..60u32 {
        let r = if (21..=56).contains(&c) {
            record(
                c,
                ActionLabel::Turn10,
                0.0,
                30.0,
                f64::from(c * 10 % 360),
                2,
            )
        } else {
            record(c, ActionLabel::Dash99, f64::from(c), 80.0, f64::from(c), 0)
        };
        rec.record_cycle(&r).unwrap();
    }
    rec.end_episode(timeout).await.unwrap();
    rec.finish(None).await.unwrap().id
}

/// A human session of 100 cycles of varied play, one trial, no flaws.
pub(super) async fn record_human_session(store: &Store) -> SessionId {
    let mut rec = store
        .begin_session(SessionMeta::new(SessionKind::Human, "dribble-static", 1))
        .await
        .unwrap();
    for c in 0..100u32 {
        let mut r = record(
            c,
            ActionLabel::Dash60,
            f64::from(c) * 0.5,
            50.0,
            f64::from(c),
            0,
        );
        r.rule = None;
        rec.record_cycle(&r).unwrap();
    }
    rec.finish(None).await.unwrap().id
}

/// The tables a rescan may change: the flaws, their rules, and the stats totals derived from
/// them (migration 0005, maintained by triggers).
const FLAW_TABLES: [&str; 8] = [
    "flaws",
    "flaw_rules",
    "flaw_session_stats",
    "flaw_trial_kinds",
    "flaw_trial_rules",
    "flaw_totals_sessions",
    "flaw_totals_kinds",
    "flaw_totals_rules",
];

/// Every row of every table but the [`FLAW_TABLES`], as text, plus the MCAP files.
async fn everything_else(store: &Store) -> Vec<String> {
    let tables: Vec<(String,)> = sqlx::query_as(
        "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%' \
         ORDER BY name",
    )
    .fetch_all(store.pool())
    .await
    .unwrap();
    let mut out = Vec::new();
    for (table,) in tables {
        if FLAW_TABLES.contains(&table.as_str()) {
            continue;
        }
        // The store's pool is sqlx's Any driver, which decodes no DATETIME or BOOLEAN column:
        // the migrations' install time and success flag are read as SQLite stores them.
        let sql = if table == "_sqlx_migrations" {
            "SELECT version, description, CAST(installed_on AS TEXT) AS installed_on, \
             CAST(success AS INTEGER) AS success, \
             checksum, execution_time FROM _sqlx_migrations"
                .to_string()
        } else {
            format!("SELECT * FROM {table}")
        };
        let rows = sqlx::query(&sql).fetch_all(store.pool()).await.unwrap();
        for row in rows {
            use sqlx::{Column, Row, ValueRef};
            let mut cells = vec![table.clone()];
            for (i, col) in row.columns().iter().enumerate() {
                let raw = row.try_get_raw(i).unwrap();
                let text = if raw.is_null() {
                    "NULL".to_string()
                } else {
                    row.try_get::<String, _>(i)
                        .or_else(|_| row.try_get::<i64, _>(i).map(|v| v.to_string()))
                        .or_else(|_| row.try_get::<f64, _>(i).map(|v| v.to_string()))
                        .unwrap_or_else(|_| "?".into())
                };
                cells.push(format!("{}={text}", col.name()));
            }
            out.push(cells.join(" "));
        }
    }
    let mut files: Vec<_> = std::fs::read_dir(store.data_dir().join("mcap"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    for f in files {
        let bytes = std::fs::read(&f).unwrap();
        out.push(format!(
            "{} {} bytes {:?}",
            f.display(),
            bytes.len(),
            &bytes[bytes.len().saturating_sub(64)..]
        ));
    }
    out
}

/// A stored flaw as (kind, episode, first, last, [(version, rule, fired)]).
type StoredFlaw = (String, Option<u32>, u32, u32, Vec<(u32, u32, u32)>);

fn summary(flaws: &[touchline_store::flaws::FlawRow]) -> Vec<StoredFlaw> {
    flaws
        .iter()
        .map(|f| {
            (
                f.kind.clone(),
                f.episode_index,
                f.first_cycle,
                f.last_cycle,
                f.rules
                    .iter()
                    .map(|r| (r.rule_set_version.0, r.rule_index, r.fired_count))
                    .collect(),
            )
        })
        .collect()
}

#[tokio::test]
async fn rescans_file_flaws_and_other_thresholds_change_only_the_flaws() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).await.unwrap();
    let agent = record_agent_session(&store).await;
    let human = record_human_session(&store).await;

    for id in [agent, human] {
        store
            .rescan_session(id, &mut detector(FlawConfig::default()))
            .await
            .unwrap();
    }
    let flaws = store.flaws(agent).await.unwrap();
    assert_eq!(
        summary(&flaws),
        vec![
            ("kick-forever".to_string(), Some(0), 2, 9, vec![(3, 1, 8)]),
            ("turn-cycle".to_string(), Some(1), 21, 56, vec![(3, 2, 36)]),
        ]
    );
    assert_eq!(
        flaws[0].config_hash,
        Some(FlawConfig::default().content_hash())
    );
    assert!(store.flaws(human).await.unwrap().is_empty());

    // Stats: the agent session has 60 cycles and 2 trials; the human one 100 cycles and one
    // trial (no episodes).
    let by_kind = store
        .flaw_stats(&FlawStatsQuery {
            by: FlawGroupBy::Kind,
            session_kind: None,
        })
        .await
        .unwrap();
    let counts: Vec<_> = by_kind
        .iter()
        .map(|r| {
            (
                r.key.to_string(),
                r.flaws,
                r.cycles,
                r.trials,
                r.trials_with_flaw,
            )
        })
        .collect();
    assert_eq!(
        counts,
        vec![
            ("collision-stuck".to_string(), 0, 160, 3, 0),
            ("kick-forever".to_string(), 1, 160, 3, 1),
            ("no-effect".to_string(), 0, 160, 3, 0),
            ("turn-cycle".to_string(), 1, 160, 3, 1),
        ]
    );
    let by_version = store
        .flaw_stats(&FlawStatsQuery {
            by: FlawGroupBy::Version,
            session_kind: None,
        })
        .await
        .unwrap();
    let counts: Vec<_> = by_version
        .iter()
        .map(|r| {
            (
                r.key.clone(),
                r.flaws,
                r.cycles,
                r.trials,
                r.trials_with_flaw,
            )
        })
        .collect();
    assert_eq!(
        counts,
        vec![
            (FlawGroupKey::Version(None), 0, 100, 1, 0),
            (FlawGroupKey::Version(Some(RuleSetVersion(3))), 2, 60, 2, 2),
        ]
    );
    assert_eq!(by_version[1].flaws_per_1000_cycles(), 2.0 * 1000.0 / 60.0);
    assert_eq!(by_version[1].share_of_trials_with_flaw(), 1.0);
    let agent_only = store
        .flaw_stats(&FlawStatsQuery {
            by: FlawGroupBy::Scenario,
            session_kind: Some(SessionKind::Agent),
        })
        .await
        .unwrap();
    assert_eq!(agent_only.len(), 1);
    assert_eq!(
        (
            agent_only[0].key.to_string(),
            agent_only[0].flaws,
            agent_only[0].cycles
        ),
        ("find-ball".to_string(), 2, 60)
    );
    let by_rule = store
        .flaw_stats(&FlawStatsQuery {
            by: FlawGroupBy::Rule,
            session_kind: None,
        })
        .await
        .unwrap();
    let counts: Vec<_> = by_rule
        .iter()
        .map(|r| {
            (
                r.key.to_string(),
                r.flaws,
                r.cycles,
                r.trials,
                r.trials_with_flaw,
            )
        })
        .collect();
    assert_eq!(
        counts,
        vec![
            ("3:1".to_string(), 1, 60, 2, 1),
            ("3:2".to_string(), 1, 60, 2, 1)
        ]
    );
    let top = store.top_flaw_rules(None, 10).await.unwrap();
    let top: Vec<_> = top
        .iter()
        .map(|t| (t.rule_index, t.fired_count, t.flaws))
        .collect();
    assert_eq!(top, vec![(2, 36, 1), (1, 8, 1)]);

    // Other thresholds: kicks need 10 cycles now, so only the turn-cycle remains.
    let before = everything_else(&store).await;
    let strict = FlawConfig {
        kick_min_cycles: 10,
        ..FlawConfig::default()
    };
    let report = store
        .rescan_session(agent, &mut detector(strict.clone()))
        .await
        .unwrap();
    assert_eq!((report.cycles, report.removed, report.inserted), (60, 2, 1));
    let flaws = store.flaws(agent).await.unwrap();
    assert_eq!(
        summary(&flaws),
        vec![("turn-cycle".to_string(), Some(1), 21, 56, vec![(3, 2, 36)])]
    );
    assert_eq!(flaws[0].config_hash, Some(strict.content_hash()));
    let rules_left: (i64,) = sqlx::query_as("SELECT COUNT(*) FROM flaw_rules")
        .fetch_one(store.pool())
        .await
        .unwrap();
    assert_eq!(rules_left.0, 1, "the removed flaw's rule counts go with it");
    assert_eq!(everything_else(&store).await, before);
    store.close().await;
}

#[test]
fn flaw_kind_names_agree_between_detectors_and_store() {
    let names: Vec<&str> = FlawKind::ALL.iter().map(|k| k.as_str()).collect();
    assert_eq!(names, FLAW_KINDS);
}
