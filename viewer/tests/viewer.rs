//! The viewer's one test binary (the only one that links rerun): geometry and perception
//! checks with hand-computed values, then a known synthetic session recorded with the real
//! store in a temp dir, exported to `.rrd`, and read back with rerun's own tooling
//! (`rerun rrd verify`, `rerun rrd print` of the pinned `rerun-sdk==0.36.3`).
#![allow(clippy::unwrap_used)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use touchline_protocol::See;
use touchline_sim::quantize::quantized_distance;
use touchline_sim::ViewWidth;
use touchline_store::flaws::{FlawRuleCount, NewFlaw};
use touchline_store::schema::{ControlledPlayer, Percept, Side};
use touchline_store::synthetic::{record_synthetic, SyntheticRun, SyntheticSession};
use touchline_store::{RuleSetVersion, SessionId};
use touchline_viewer::geometry::{
    cone_width_deg, distance_interval_m, polar_to_field, probability_radius_m, BALL_RADIUS_M,
};
use touchline_viewer::percept::{
    perceive, GhostMemory, ObjectClass, ObjectKey, ObserverPose, TeamResolver,
};
use touchline_viewer::{export, paths, SessionView, ViewOptions, ViewerTarget};

const SEED: u64 = 7;
const CYCLES: u64 = 400;

fn check_close(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got}, want {want} (± {tol})"
    );
}

// ---------------------------------------------------------------------------------------
// Geometry and perception, exact values.

/// 10 m: ln 10 / 0.1 = 23.03, so step 23 prints Q(e^2.3 = 9.974, 0.1) = 10; true distances
/// e^2.25 = 9.487736 .. e^2.35 = 10.485570 print the same.
#[test]
fn check_distance_interval_at_10m() {
    let (lo, hi) = distance_interval_m(10.0, 0.1);
    check_close("lo", lo, 9.487_735_836, 1e-8);
    check_close("hi", hi, 10.485_569_724, 1e-8);
    assert_eq!(quantized_distance(lo + 1e-6, 0.1), 10.0);
    assert_eq!(quantized_distance(hi - 1e-6, 0.1), 10.0);
    assert_ne!(quantized_distance(lo - 1e-6, 0.1), 10.0);
    assert_ne!(quantized_distance(hi + 1e-6, 0.1), 10.0);
    // Ball radius + the larger side of the interval (10 - 9.487736).
    check_close(
        "ball circle at 10 m",
        probability_radius_m(10.0, 0.1, BALL_RADIUS_M),
        0.085 + 0.512_264_164,
        1e-8,
    );
}

/// The reference's captured 14.9 m (§6.4): step 27, e^2.65 = 14.154039 .. e^2.75 = 15.642632.
#[test]
fn check_distance_interval_of_reference_sample() {
    let (lo, hi) = distance_interval_m(14.9, 0.1);
    check_close("lo", lo, 14.154_038_645, 1e-8);
    check_close("hi", hi, 15.642_631_884, 1e-8);
    // Every printed value's interval holds the distances that print as it.
    for step in 1..=60 {
        let d = 0.5 * f64::from(step) + 0.013;
        let printed = quantized_distance(d, 0.1);
        let (lo, hi) = distance_interval_m(printed, 0.1);
        assert!(lo <= d && d <= hi, "{d} m printed {printed}: [{lo}, {hi}]");
    }
}

#[test]
fn check_cone_widths() {
    assert_eq!(cone_width_deg(19, ViewWidth::Normal).round(), 120.0);
    assert_eq!(cone_width_deg(19, ViewWidth::Narrow).round(), 60.0);
    assert_eq!(cone_width_deg(19, ViewWidth::Wide).round(), 180.0);
    assert_eq!(cone_width_deg(15, ViewWidth::Normal).round(), 90.0);
    assert_eq!(cone_width_deg(15, ViewWidth::Narrow).round(), 45.0);
}

/// The reference's §6.4 scene: the observer at (-10, 5) with body 30 sees the ball (0, 8)
/// as `(b) 10 -13` and Opp 1 at (3, 12) as `(p "Opp" 1) 14.9 -2`.
#[test]
fn check_perceive_reference_scene() {
    let see = See::parse(
        br#"(see 8 ((f c) 11.1 -57 0 0) ((b) 10 -13 0 0) ((p "Opp" 1) 14.9 -2 0 0 150 150) ((l b) 58 -30))"#,
    )
    .unwrap();
    let pose = ObserverPose {
        pos: [-10.0, 5.0],
        body_dir_deg: 30.0,
        head_dir_deg: 30.0,
    };
    let mut teams = TeamResolver::new(Some("Verif".into()));
    let seen = perceive(&see, &pose, &mut teams, None);
    assert_eq!(seen.len(), 2, "{seen:?}");
    let ball = &seen[0];
    assert_eq!(ball.class, ObjectClass::Ball);
    assert_eq!(ball.key, Some(ObjectKey::Ball));
    let a = 17f64.to_radians();
    check_close("ball x", ball.pos[0], -10.0 + 10.0 * a.cos(), 1e-12);
    check_close("ball y", ball.pos[1], 5.0 + 10.0 * a.sin(), 1e-12);
    check_close("ball radius", ball.radius_m, 0.597_264_164, 1e-8);
    let miss = (ball.pos[0] - 0.0).hypot(ball.pos[1] - 8.0);
    assert!(miss <= ball.radius_m, "true ball {miss} m from its circle");
    let opp = &seen[1];
    assert_eq!(opp.class, ObjectClass::Opponent);
    assert_eq!(opp.label, "O1");
    assert_eq!(
        opp.key,
        Some(ObjectKey::Player {
            team: "Opp".into(),
            unum: 1
        })
    );
    let miss = (opp.pos[0] - 3.0).hypot(opp.pos[1] - 12.0);
    assert!(
        miss <= opp.radius_m,
        "true opponent {miss} m from its circle"
    );
    check_close(
        "polar",
        polar_to_field([0.0, 0.0], 90.0, 2.0, 0.0)[1],
        2.0,
        1e-12,
    );
}

#[test]
fn check_ghosts_fade_from_last_sighting() {
    let pose = ObserverPose {
        pos: [0.0, 0.0],
        body_dir_deg: 0.0,
        head_dir_deg: 0.0,
    };
    let mut teams = TeamResolver::new(Some("Us".into()));
    let mut memory = GhostMemory::default();
    let first = See::parse(br#"(see 10 ((b) 5 0) ((p "Us" 4) 8 10))"#).unwrap();
    memory.observe(10, &perceive(&first, &pose, &mut teams, None));
    assert!(memory.ghosts(10, 300).is_empty());
    let second = See::parse(br#"(see 12 ((p "Us" 4) 8 12))"#).unwrap();
    memory.observe(12, &perceive(&second, &pose, &mut teams, None));
    let ghosts = memory.ghosts(15, 300);
    assert_eq!(ghosts.len(), 1, "{ghosts:?}");
    assert_eq!(ghosts[0].key, ObjectKey::Ball);
    assert_eq!(ghosts[0].cycles_since, 5);
    check_close("ghost x", ghosts[0].pos[0], 5.0, 1e-12);
    assert!(memory.ghosts(311, 300).is_empty());
}

// ---------------------------------------------------------------------------------------
// A known session through the store, exported and read back with rerun's tools.

struct Fixture {
    _dir: tempfile::TempDir,
    rrd: PathBuf,
    view: SessionView,
    summary: touchline_viewer::ExportSummary,
}

fn flaws_of_fixture() -> Vec<NewFlaw> {
    let rule = |rule_index, fired_count| FlawRuleCount {
        rule_set_version: RuleSetVersion(0),
        rule_index,
        fired_count,
    };
    vec![
        NewFlaw {
            kind: "turn-cycle".into(),
            first_cycle: 20,
            last_cycle: 59,
            rules: vec![rule(0, 30), rule(3, 10)],
        },
        NewFlaw {
            kind: "kick-forever".into(),
            first_cycle: 100,
            last_cycle: 119,
            rules: vec![rule(2, 20)],
        },
        NewFlaw {
            kind: "turn-cycle".into(),
            first_cycle: 200,
            last_cycle: 229,
            rules: vec![rule(0, 30)],
        },
    ]
}

fn fixture() -> &'static Fixture {
    static FIXTURE: OnceLock<Fixture> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let data = dir.path().join("data");
        let store = touchline_store::blocking::Store::open(&data).unwrap();
        let row = record_synthetic(&store, &SyntheticRun::new(SEED, Some(CYCLES)), |_| {}).unwrap();
        store.close();
        drop(store);
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .unwrap();
        let view = runtime.block_on(async {
            let store = touchline_store::Store::open(&data).await.unwrap();
            store
                .insert_flaws(row.id, None, &flaws_of_fixture())
                .await
                .unwrap();
            let view = SessionView::load(&store, row.id).await.unwrap();
            store.close().await;
            view
        });
        let rrd = dir.path().join("session.rrd");
        let summary = export(
            &view,
            &ViewOptions::default(),
            &ViewerTarget::File(rrd.clone()),
        )
        .unwrap();
        Fixture {
            _dir: dir,
            rrd,
            view,
            summary,
        }
    })
}

/// Runs the pinned `rerun` command; fails loudly when it is missing (CI installs it with
/// `pip install rerun-sdk==0.36.3`).
fn rerun(args: &[&str], rrd: &Path) -> String {
    let output = Command::new("rerun")
        .args(args)
        .arg(rrd)
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "cannot run `rerun` ({e}): the viewer tests read .rrd files back with the \
                 `rerun` command of rerun-sdk 0.36.3; install it with \
                 `pip install rerun-sdk==0.36.3` so that `rerun` is on PATH"
            )
        });
    assert!(
        output.status.success(),
        "rerun {args:?} failed ({}):\n{}\n{}",
        output.status,
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    let mut text = String::from_utf8_lossy(&output.stdout).into_owned();
    text.push_str(&String::from_utf8_lossy(&output.stderr));
    text
}

#[test]
fn check_rerun_is_the_pinned_version() {
    let output = Command::new("rerun")
        .arg("--version")
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run `rerun` ({e}): install it with `pip install rerun-sdk==0.36.3`")
        });
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(text.contains("0.36.3"), "rerun --version says {text:?}");
}

/// The components whose presence marks a chunk as the per-cycle data of its entity (the
/// exporter also sends static styling chunks: show_labels, radii, media type, series names).
const PRIMARY: [&str; 8] = [
    "Points2D:positions",
    "Ellipses2D:centers",
    "LineStrips2D:strips",
    "Arrows2D:vectors",
    "Scalars:scalars",
    "TextDocument:text",
    "TextLog:text",
    "StateChange:state",
];

/// `Chunk(..) with N rows (..) - /entity/path - data columns: [..]` lines of `rrd print`:
/// rows of the chunks holding a primary component, added up per entity.
fn rows_by_entity(print: &str) -> BTreeMap<String, usize> {
    let mut rows = BTreeMap::new();
    for line in print.lines().filter(|l| l.starts_with("Chunk(")) {
        let Some((_, rest)) = line.split_once(" with ") else {
            continue;
        };
        let Some((n, rest)) = rest.split_once(" rows") else {
            continue;
        };
        let mut parts = rest.split(" - ");
        let (Some(path), Some(columns)) = (parts.nth(1), parts.next()) else {
            continue;
        };
        let path = path.trim().trim_start_matches('/').to_string();
        let entry = rows.entry(path).or_insert(0);
        if PRIMARY.iter().any(|c| columns.contains(c)) {
            *entry += n.trim().parse::<usize>().unwrap();
        }
    }
    rows
}

#[test]
fn check_rrd_verifies() {
    let f = fixture();
    let text = rerun(&["rrd", "verify"], &f.rrd);
    assert!(text.contains("1 file verified without error"), "{text}");
}

#[test]
fn check_rrd_entities_and_row_counts() {
    let f = fixture();
    let print = rerun(&["rrd", "print"], &f.rrd);
    let rows = rows_by_entity(&print);
    let cycles = CYCLES as usize;
    assert_eq!(f.summary.cycles, cycles);
    assert_eq!(f.view.cycles.len(), cycles);
    // Every cycle has ground truth, a pose, a rule, attributes.
    for path in [
        paths::TRUTH_PLAYERS,
        paths::TRUTH_BALL,
        paths::AGENT_CONE,
        paths::AGENT_BODY,
        paths::AGENT_HEAD,
        paths::PERCEPT_GHOSTS,
        paths::PANEL_RULE,
        paths::PLOT_BALL_TRUE,
        paths::PLOT_STAMINA,
        paths::TIMELINE_ACTION,
        "plots/attributes/Distance_Ball",
        "plots/attributes/Valid_Opponent_Goal",
        "plots/memory/Cycles_Since_Ball_Seen",
    ] {
        assert_eq!(rows.get(path), Some(&cycles), "{path} in {rows:#?}");
    }
    // The synthetic agent gets a see every cycle: one row per cycle and class.
    for class in ObjectClass::ALL {
        assert_eq!(rows.get(&paths::percept(class)), Some(&cycles), "{class:?}");
    }
    // One log line per cycle, plus one warning per flaw window.
    assert_eq!(rows.get(paths::LOG), Some(&(cycles + 3)));
    // Two turn-cycle ranges (start + reset each), one kick-forever range.
    assert_eq!(rows.get("timeline/flaws/turn-cycle"), Some(&4));
    assert_eq!(rows.get("timeline/flaws/kick-forever"), Some(&2));
    let episodes = f.view.episodes.len();
    assert!(episodes >= 1);
    assert!(rows
        .get(paths::TIMELINE_EPISODE)
        .is_some_and(|n| *n <= 2 * episodes && *n > episodes));
    // What the exporter says it sent is what the file holds, and the static layers are there.
    for (path, n) in &f.summary.rows {
        assert_eq!(rows.get(path), Some(n), "{path}");
    }
    for path in [paths::FIELD_LINES, paths::FIELD_GOALS, paths::PANEL_SESSION] {
        assert!(rows.contains_key(path), "static {path} missing: {rows:#?}");
    }
    // The blueprint travels in the same file.
    assert!(
        print.contains("Blueprint"),
        "no blueprint store in the file"
    );
    assert!(
        rows.contains_key("viewport"),
        "no viewport in the blueprint"
    );
}

/// The `show_labels` value of `entity`'s static styling chunk in `rrd print -vvv` output.
fn show_labels(print: &str, entity: &str) -> Option<bool> {
    let header = format!("- /{entity} - ");
    print
        .split("Chunk(")
        .filter(|chunk| chunk.lines().next().is_some_and(|l| l.contains(&header)))
        .filter(|chunk| chunk.contains(":show_labels"))
        .find_map(|chunk| {
            if chunk.contains("[true]") {
                Some(true)
            } else if chunk.contains("[false]") {
                Some(false)
            } else {
                None
            }
        })
}

/// No label is drawn on the controlled player but its number: the body and head arrows (which
/// start at the player) and the true ball (at the player when it dribbles) keep their labels
/// in the selection panel; the players' numbers are shown.
#[test]
fn check_labels_never_sit_on_the_player() {
    let f = fixture();
    let print = rerun(&["rrd", "print", "-vvv"], &f.rrd);
    for (entity, shown) in [
        ("truth/players", true),
        ("truth/ball", false),
        ("agent/body_dir", false),
        ("agent/head_dir", false),
    ] {
        assert_eq!(show_labels(&print, entity), Some(shown), "{entity}");
    }
    // The labels themselves are still recorded.
    assert!(print.contains("head "), "no head label in the recording");
}

#[test]
fn check_rrd_values() {
    let f = fixture();
    let print = rerun(&["rrd", "print", "-vvv"], &f.rrd);
    // The same seed gives the same records: the first cycle's values, recomputed.
    let first = SyntheticSession::new(SEED).next_cycle();
    let rule = first.rule.as_ref().unwrap();
    assert!(
        print.contains(&rule.rule_text),
        "the full rule text {:?} is not in the recording",
        rule.rule_text
    );
    assert!(print.contains(&format!("Rule {} of rule set v0 fired", rule.rule_index)));
    let x = first.percept.attributes["X"];
    assert!(
        print.contains(&format!("[{x:?}]")),
        "attribute X = {x} not found"
    );
    assert!(print.contains("[8000.0]"), "initial stamina 8000 not found");
    for flaw in ["turn-cycle", "kick-forever"] {
        assert!(
            print.contains(&format!("flaw {flaw} over cycles")),
            "{flaw} warning"
        );
    }
    assert!(print.contains(
        "flaw turn-cycle over cycles 20–59 (40 cycles); rules fired: rule 0 ×30, rule 3 ×10"
    ));
}

#[test]
fn check_session_view_reads_what_was_recorded() {
    let f = fixture();
    let md = &f.view.metadata;
    assert_eq!(md.seed, SEED);
    assert_eq!(
        md.controlled,
        ControlledPlayer {
            side: Side::Left,
            unum: 1
        }
    );
    assert_eq!(f.view.flaws.len(), 3);
    assert_eq!(f.view.flaws[0].kind, "turn-cycle");
    assert_eq!(f.view.flaws[0].rules, vec![(0, 30), (3, 10)]);
    assert!(md.session_id >= SessionId(1));
    let mut replay = SyntheticSession::new(SEED);
    for record in f.view.cycles.iter().take(50) {
        let want = replay.next_cycle();
        let percept: &Percept = &record.percept;
        assert_eq!(percept, &want.percept);
        assert_eq!(record.rule, want.rule);
    }
}

/// The fixture as a live session sees it after `cycles` cycles: the cycles and the episodes
/// ended so far, and no flaws yet (the daemon stores them at the end).
fn prefix(view: &SessionView, cycles: usize) -> SessionView {
    let mut seen = view.clone().with_flaws(Vec::new());
    seen.cycles.truncate(cycles);
    let last = seen.cycles.last().map_or(0, |c| c.cycle);
    seen.episodes.retain(|e| e.last_cycle <= last);
    seen
}

#[test]
fn check_following_in_parts_sends_what_one_export_sends() {
    let f = fixture();
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("followed.rrd");
    let total = f.view.cycles.len();
    let mut looks = vec![
        (prefix(&f.view, total / 3), false),
        (prefix(&f.view, total / 3), false),
        (prefix(&f.view, 2 * total / 3), false),
        (f.view.clone(), true),
    ]
    .into_iter();
    let mut progress = Vec::new();
    let stop = std::sync::atomic::AtomicBool::new(false);
    let followed = touchline_viewer::follow(
        &ViewerTarget::File(rrd.clone()),
        &ViewOptions::default(),
        std::time::Duration::ZERO,
        &stop,
        || {
            let (view, finished) = looks.next().unwrap();
            Ok(touchline_viewer::Snapshot { view, finished })
        },
        |s| progress.push((s.parts, s.sent.cycles)),
    )
    .unwrap();
    // The unchanged second look sends nothing; three parts carry new cycles.
    assert_eq!(followed.parts, 3);
    assert_eq!(followed.sent.cycles, total);
    assert_eq!(
        progress,
        vec![(1, total / 3), (2, 2 * total / 3), (3, total)]
    );
    let whole = rows_by_entity(&rerun(&["rrd", "print"], &f.rrd));
    let parts = rows_by_entity(&rerun(&["rrd", "print"], &rrd));
    // Every per-cycle entity holds the same rows (static layers are sent with each part;
    // the episode lane may repeat a reset row that falls between two parts).
    // Blueprint entities (no per-cycle rows) differ by their random container ids.
    let per_cycle = |rows: &BTreeMap<String, usize>| -> BTreeMap<String, usize> {
        rows.iter()
            .filter(|(path, n)| {
                **n > 0 && ![paths::PANEL_SESSION, paths::TIMELINE_EPISODE].contains(&path.as_str())
            })
            .map(|(path, n)| (path.clone(), *n))
            .collect()
    };
    assert!(per_cycle(&whole).len() > 20);
    assert_eq!(per_cycle(&parts), per_cycle(&whole));
    assert!(parts[paths::TIMELINE_EPISODE] >= whole[paths::TIMELINE_EPISODE]);
}
