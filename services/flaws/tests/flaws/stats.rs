//! The stats totals of `migrations/0005_flaw_stat_totals.sql` against 0003's definitions,
//! which group every session, episode and flaw at query time: equal for every grouping and
//! session kind after inserts (live, upserted rule counts, flaws outside any trial), rescans,
//! replacements, session deletes and flaws added to deleted sessions; and backfilled equal
//! for rows stored before the migration.

use super::rescan::{detector, record_agent_session, record_human_session};
use sqlx::{Any, QueryBuilder};
use touchline_flaws::FlawConfig;
use touchline_store::flaws::{FlawGroupBy, FlawRuleCount, FlawStatsQuery, NewFlaw, FLAW_KINDS};
use touchline_store::schema::SessionKind;
use touchline_store::{DeleteOptions, RuleSetVersion, SessionId, Store, CATALOGUE_FILE};

/// 0003's view definitions, the reference the totals must equal.
const REFERENCE_SQL: &str = include_str!("../../../../migrations/0003_flaw_stats.sql");

const GROUPINGS: [FlawGroupBy; 4] = [
    FlawGroupBy::Version,
    FlawGroupBy::Scenario,
    FlawGroupBy::Kind,
    FlawGroupBy::Rule,
];

const SESSION_KINDS: [Option<SessionKind>; 4] = [
    None,
    Some(SessionKind::Agent),
    Some(SessionKind::Human),
    Some(SessionKind::Synthetic),
];

/// One stats row as (key, flaws, cycles, trials, trials with a flaw).
type Row = (String, u64, u64, u64, u64);

/// The body of 0003's `CREATE VIEW {name} AS ...;`.
fn reference_view(name: &str) -> &'static str {
    let start = REFERENCE_SQL
        .find(&format!("CREATE VIEW {name} AS"))
        .unwrap_or_else(|| panic!("0003 defines {name}"));
    let body = &REFERENCE_SQL[start + format!("CREATE VIEW {name} AS").len()..];
    &body[..body.find(';').unwrap()]
}

/// What `flaw_stats` answers when computed from 0003's views.
async fn reference(store: &Store, by: FlawGroupBy, kind: Option<SessionKind>) -> Vec<Row> {
    let (view, key, group) = match by {
        FlawGroupBy::Version => (
            "flaw_stats_by_version",
            "COALESCE(CAST(rule_set_version AS TEXT), '-')",
            "rule_set_version",
        ),
        FlawGroupBy::Scenario => ("flaw_stats_by_scenario", "scenario", "scenario"),
        FlawGroupBy::Kind => ("flaw_stats_by_kind", "kind", "kind"),
        FlawGroupBy::Rule => (
            "flaw_stats_by_rule",
            "rule_set_version || ':' || rule_index",
            "rule_set_version, rule_index",
        ),
    };
    let mut sql: QueryBuilder<Any> = QueryBuilder::new(format!(
        "SELECT {key}, SUM(flaws), SUM(cycles), SUM(trials), SUM(trials_with_flaw) FROM ({}) v",
        reference_view(view)
    ));
    if let Some(kind) = kind {
        sql.push(" WHERE session_kind = ").push_bind(kind.as_str());
    }
    sql.push(format!(" GROUP BY {group} ORDER BY {group}"));
    let rows: Vec<(String, i64, i64, i64, i64)> =
        sql.build_query_as().fetch_all(store.pool()).await.unwrap();
    rows.into_iter()
        .map(|(k, f, c, t, w)| (k, f as u64, c as u64, t as u64, w as u64))
        .collect()
}

/// The rules' fired counts inside flaws from 0003's view, most first (as `top_flaw_rules`).
async fn reference_top_rules(store: &Store) -> Vec<(u32, u32, u64, u64)> {
    let sql = format!(
        "SELECT rule_set_version, rule_index, SUM(fired_count) AS fired, SUM(flaws) FROM ({}) v \
         GROUP BY rule_set_version, rule_index ORDER BY fired DESC, rule_set_version, rule_index",
        reference_view("flaw_stats_by_rule")
    );
    let rows: Vec<(i64, i64, i64, i64)> =
        sqlx::query_as(&sql).fetch_all(store.pool()).await.unwrap();
    rows.into_iter()
        .map(|(v, i, f, n)| (v as u32, i as u32, f as u64, n as u64))
        .collect()
}

/// Every grouping and session kind through `Store::flaw_stats`, each checked equal to the
/// reference; returns them all so that callers can compare states.
async fn checked_stats(store: &Store) -> Vec<Vec<Row>> {
    let mut all = Vec::new();
    for by in GROUPINGS {
        for kind in SESSION_KINDS {
            let rows: Vec<Row> = store
                .flaw_stats(&FlawStatsQuery {
                    by,
                    session_kind: kind,
                })
                .await
                .unwrap()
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
                rows,
                reference(store, by, kind).await,
                "stats --by {} --session-kind {kind:?}",
                by.as_str()
            );
            all.push(rows);
        }
    }
    let top: Vec<_> = store
        .top_flaw_rules(None, 1000)
        .await
        .unwrap()
        .iter()
        .map(|t| (t.rule_set_version.0, t.rule_index, t.fired_count, t.flaws))
        .collect();
    assert_eq!(top, reference_top_rules(store).await, "top-rules");
    all
}

/// xorshift64: the generated catalogue is the same on every run.
struct Rng(u64);

impl Rng {
    fn below(&mut self, n: u64) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0 % n
    }
}

/// Inserts `n` sessions (rows only, as the bench does) with 0 to 3 episodes of 100 cycles.
async fn generate_sessions(pool: &sqlx::AnyPool, rng: &mut Rng, first_id: i64, n: i64) {
    let kinds = ["agent", "agent", "synthetic", "human"];
    let scenarios = ["find-ball", "dribble-static", "match"];
    for id in first_id..first_id + n {
        let kind = kinds[rng.below(4) as usize];
        let version = (kind == "agent").then(|| 1 + rng.below(3) as i64);
        let episodes = rng.below(4) as i64;
        let status = ["complete", "complete", "interrupted", "deleted"][rng.below(4) as usize];
        sqlx::query(
            "INSERT INTO sessions (id, kind, scenario, seed, rule_set_version, server_mode, \
             protocol_version, controlled_side, controlled_unum, started_at_ms, cycles, status, \
             mcap_path) VALUES (?, ?, ?, ?, ?, 'embedded', 19, 'l', 1, ?, ?, ?, '')",
        )
        .bind(id)
        .bind(kind)
        .bind(scenarios[rng.below(3) as usize])
        .bind(id)
        .bind(version)
        .bind(id * 1000)
        .bind(episodes.max(1) * 100)
        .bind(status)
        .execute(pool)
        .await
        .unwrap();
        for e in 0..episodes {
            sqlx::query(
                "INSERT INTO episodes (session_id, episode_index, first_cycle, last_cycle, result) \
                 VALUES (?, ?, ?, ?, 'timeout')",
            )
            .bind(id)
            .bind(e)
            .bind(e * 100)
            .bind(e * 100 + 99)
            .execute(pool)
            .await
            .unwrap();
        }
    }
}

/// Up to four random flaws in cycles 0..450 (so some lie outside every episode), with up to
/// three rules of versions 1-3, repeated rules included (the insert adds their counts up).
fn random_flaws(rng: &mut Rng) -> Vec<NewFlaw> {
    (0..rng.below(5))
        .map(|_| {
            let first = rng.below(450) as u32;
            NewFlaw {
                kind: FLAW_KINDS[rng.below(4) as usize].to_string(),
                first_cycle: first,
                last_cycle: first + 10,
                rules: (0..rng.below(4))
                    .map(|_| FlawRuleCount {
                        rule_set_version: RuleSetVersion(1 + rng.below(3) as u32),
                        rule_index: rng.below(4) as u32,
                        fired_count: 1 + rng.below(9) as u32,
                    })
                    .collect(),
            }
        })
        .collect()
}

#[tokio::test]
async fn stats_totals_equal_the_0003_definitions_through_rescans_replacements_and_deletes() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).await.unwrap();
    let empty = checked_stats(&store).await;
    assert!(empty.iter().all(|rows| rows.is_empty()), "{empty:?}");

    // Two recorded sessions (real files), rescanned, and 200 generated ones with live flaws.
    let agent = record_agent_session(&store).await;
    let human = record_human_session(&store).await;
    for id in [agent, human] {
        store
            .rescan_session(id, &mut detector(FlawConfig::default()))
            .await
            .unwrap();
    }
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    generate_sessions(store.pool(), &mut rng, 100, 200).await;
    for id in 100..300 {
        let flaws = random_flaws(&mut rng);
        store
            .insert_flaws(SessionId(id), Some("live"), &flaws)
            .await
            .unwrap();
    }
    let stored = checked_stats(&store).await;
    assert!(
        stored[0].iter().any(|r| r.1 > 0 && r.4 > 0),
        "the catalogue has flaws: {stored:?}"
    );

    // A rescan with the same thresholds replaces the flaws by equal ones: stats unchanged.
    let report = store
        .rescan_session(agent, &mut detector(FlawConfig::default()))
        .await
        .unwrap();
    assert_eq!((report.removed, report.inserted), (2, 2));
    assert_eq!(checked_stats(&store).await, stored);
    // Other thresholds: one flaw fewer, and the totals follow.
    let strict = FlawConfig {
        kick_min_cycles: 10,
        ..FlawConfig::default()
    };
    store
        .rescan_session(agent, &mut detector(strict))
        .await
        .unwrap();
    let after_strict = checked_stats(&store).await;
    assert_ne!(after_strict, stored);
    store
        .rescan_session(agent, &mut detector(FlawConfig::default()))
        .await
        .unwrap();
    assert_eq!(checked_stats(&store).await, stored);

    // Replacements of generated sessions' flaws, some by none.
    for id in (100..300).step_by(7) {
        let flaws = random_flaws(&mut rng);
        store
            .replace_flaws(SessionId(id), Some("replaced"), &flaws)
            .await
            .unwrap();
    }
    let replaced = checked_stats(&store).await;

    // Deletes: the recorded agent session (with flaws) and every fifth generated one.
    store
        .delete_session(agent, DeleteOptions { purge: false })
        .await
        .unwrap();
    let without_agent = checked_stats(&store).await;
    assert_ne!(without_agent, replaced);
    for id in (100..300).step_by(5) {
        store
            .delete_session(SessionId(id), DeleteOptions { purge: false })
            .await
            .unwrap();
    }
    checked_stats(&store).await;
    // Flaws stored for a deleted session, and replaced there, count nowhere.
    let before = checked_stats(&store).await;
    store
        .insert_flaws(SessionId(105), None, &random_flaws(&mut Rng(3)))
        .await
        .unwrap();
    store
        .replace_flaws(SessionId(110), None, &random_flaws(&mut Rng(5)))
        .await
        .unwrap();
    assert_eq!(checked_stats(&store).await, before);
    // Removing every flaw leaves the trial and cycle totals only.
    for id in (100..300).chain([agent.0, human.0]) {
        store.replace_flaws(SessionId(id), None, &[]).await.unwrap();
    }
    let cleared = checked_stats(&store).await;
    assert!(cleared.iter().flatten().all(|r| r.1 == 0 && r.4 == 0));
    let by_rule = &cleared[GROUPINGS.len() * SESSION_KINDS.len() - SESSION_KINDS.len()];
    assert!(
        by_rule.is_empty(),
        "no rule fired inside a flaw: {by_rule:?}"
    );
    store.close().await;
}

#[tokio::test]
async fn the_migration_backfills_the_totals_of_rows_stored_before_it() {
    // A catalogue at migration 0004, filled, then opened by the store (which adds 0005).
    let dir = tempfile::tempdir().unwrap();
    let migrations = tempfile::tempdir().unwrap();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../migrations");
    for entry in std::fs::read_dir(&root).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if name.as_str() < "0005" {
            std::fs::copy(&path, migrations.path().join(&name)).unwrap();
        }
    }
    // SQLite through the Any driver, as the store's own pool.
    sqlx::any::install_default_drivers();
    let url = format!(
        "sqlite://{}?mode=rwc",
        dir.path().join(CATALOGUE_FILE).display()
    );
    let pool = sqlx::AnyPool::connect(&url).await.unwrap();
    let migrator = sqlx::migrate::Migrator::new(migrations.path())
        .await
        .unwrap();
    assert_eq!(migrator.iter().count(), 4);
    migrator.run(&pool).await.unwrap();
    let mut rng = Rng(0x2545_F491_4F6C_DD1D);
    generate_sessions(&pool, &mut rng, 1, 150).await;
    let mut flaw_id = 0;
    for id in 1..=150i64 {
        for flaw in random_flaws(&mut rng) {
            flaw_id += 1;
            sqlx::query(
                "INSERT INTO flaws (id, session_id, episode_index, kind, first_cycle, last_cycle, \
                 detected_at_ms) VALUES (?, ?, (SELECT episode_index FROM episodes WHERE \
                 session_id = ? AND first_cycle <= ? AND last_cycle >= ?), ?, ?, ?, 0)",
            )
            .bind(flaw_id)
            .bind(id)
            .bind(id)
            .bind(i64::from(flaw.first_cycle))
            .bind(i64::from(flaw.first_cycle))
            .bind(&flaw.kind)
            .bind(i64::from(flaw.first_cycle))
            .bind(i64::from(flaw.last_cycle))
            .execute(&pool)
            .await
            .unwrap();
            for rule in flaw.rules {
                sqlx::query(
                    "INSERT OR IGNORE INTO flaw_rules (flaw_id, rule_set_version, rule_index, \
                     fired_count) VALUES (?, ?, ?, ?)",
                )
                .bind(flaw_id)
                .bind(i64::from(rule.rule_set_version.0))
                .bind(i64::from(rule.rule_index))
                .bind(i64::from(rule.fired_count))
                .execute(&pool)
                .await
                .unwrap();
            }
        }
    }
    pool.close().await;

    let store = Store::open(dir.path()).await.unwrap();
    let backfilled = checked_stats(&store).await;
    assert!(backfilled[0].iter().any(|r| r.1 > 0), "{backfilled:?}");
    // And the triggers carry on from the backfilled totals.
    store
        .insert_flaws(SessionId(2), None, &random_flaws(&mut Rng(11)))
        .await
        .unwrap();
    store
        .delete_session(SessionId(3), DeleteOptions { purge: false })
        .await
        .unwrap();
    checked_stats(&store).await;
    store.close().await;
}
