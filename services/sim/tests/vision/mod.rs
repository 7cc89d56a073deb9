//! Vision tests: the captured verification scenes byte for byte, quantisation, the view cone
//! edges, team/number cut-offs, lines, and `sense_body` against the captured samples.

use touchline_sim::landmarks::{LandmarkId, LANDMARKS};
use touchline_sim::quantize::{quantized_distance, write_g6};
use touchline_sim::rng::SimRng;
use touchline_sim::vision::body::{write_sense_body, BodyState, Card, Collisions};
use touchline_sim::vision::text::{write_see, TeamNames};
use touchline_sim::vision::{
    BallView, Detail, Draws, FlagName, Observer, Percept, PlayerIdentity, PlayerView, Protocol,
    Scene, SeenAction, Side, Vec2, ViewQuality, ViewWidth, Vision,
};

const NAMES: TeamNames<'static> = TeamNames {
    left: "Verif",
    right: "Opp",
};

fn data(name: &str) -> String {
    let path = format!("{}/tests/data/vision/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("reading {path}: {e}"))
}

/// The message lines of a sample file (comment lines start with `#`).
fn message(name: &str) -> String {
    data(name)
        .lines()
        .find(|l| l.starts_with('('))
        .unwrap()
        .to_string()
}

fn see_text(obs: &Observer, scene: &Scene<'_>, draws: &mut Draws<'_>) -> String {
    let mut percept = Percept::default();
    Vision::default().see(obs, scene, Detail::Full, draws, &mut percept);
    let mut out = String::new();
    write_see(&mut out, &percept, &NAMES);
    out
}

fn percept_of(obs: &Observer, scene: &Scene<'_>, draws: &mut Draws<'_>) -> Percept {
    let mut percept = Percept::default();
    Vision::default().see(obs, scene, Detail::Full, draws, &mut percept);
    percept
}

/// Splits `(see T (a) (b) ...)` into its time and its top-level objects.
fn objects(msg: &str) -> (String, Vec<String>) {
    let inner = msg
        .strip_prefix("(see ")
        .and_then(|s| s.strip_suffix(')'))
        .unwrap();
    let (time, rest) = inner.split_once(' ').unwrap_or((inner, ""));
    let mut out = Vec::new();
    let mut depth = 0;
    let mut start = 0;
    for (i, c) in rest.char_indices() {
        match c {
            '(' => {
                if depth == 0 {
                    start = i;
                }
                depth += 1;
            }
            ')' => {
                depth -= 1;
                if depth == 0 {
                    out.push(rest[start..=i].to_string());
                }
            }
            _ => {}
        }
    }
    (time.to_string(), out)
}

/// The verification scene of `samples/verify_see_v*.txt`: observer at (-10, 5) body 30 neck 0
/// normal view, ball at rest at (0, 8), opponent Opp 1 at rest at (3, 12) body 180,
/// teammate at (-45, -30); everything at rest.
fn verify_scene(protocol: Protocol, time: u32) -> (Observer, Vec<PlayerView>, BallView) {
    let unum = if protocol == Protocol::V19 { 1 } else { 2 };
    let obs = Observer::new(
        Side::Left,
        unum,
        time,
        Vec2::new(-10.0, 5.0),
        30.0,
        protocol,
    );
    let mate = if unum == 1 { 2 } else { 1 };
    let mut players = vec![
        PlayerView::new(Side::Left, 1, Vec2::new(-10.0, 5.0), 30.0),
        PlayerView::new(Side::Left, 2, Vec2::new(-10.0, 5.0), 30.0),
        PlayerView::new(Side::Right, 1, Vec2::new(3.0, 12.0), 180.0),
    ];
    players[mate - 1].pos_m = Vec2::new(-45.0, -30.0);
    let ball = BallView {
        pos_m: Vec2::new(0.0, 8.0),
        vel_per_cycle: Vec2::default(),
    };
    (obs, players, ball)
}

/// Checks our output against a captured see: same objects in the same order, each equal to
/// either the form with change info or the form without (the server draws that at random
/// between 20 and 40 m), and every object outside 20..40 m equal in both forms.
fn check_matches_capture(captured: &str, keep: &str, drop: &str) {
    let (t_cap, cap) = objects(captured);
    let (t_keep, keep) = objects(keep);
    let (t_drop, drop) = objects(drop);
    assert_eq!(t_cap, t_keep);
    assert_eq!(t_cap, t_drop);
    assert_eq!(cap.len(), keep.len(), "captured {cap:?}\nours {keep:?}");
    assert_eq!(cap.len(), drop.len());
    for ((c, k), d) in cap.iter().zip(&keep).zip(&drop) {
        assert!(c == k || c == d, "captured {c}, ours {k} or {d}");
    }
}

#[test]
fn verify_scene_v19_byte_for_byte() {
    let captured = message("verify_see_v19.txt");
    let (obs, players, ball) = verify_scene(Protocol::V19, 8);
    let scene = Scene {
        ball: Some(ball),
        players: &players,
    };
    let drop = see_text(&obs, &scene, &mut Draws::DropAll);
    let keep = see_text(&obs, &scene, &mut Draws::KeepAll);
    // In this capture the server happened to drop every optional change info.
    assert_eq!(drop, captured);
    assert_ne!(keep, captured);
    check_matches_capture(&captured, &keep, &drop);
    for seed in 0..20 {
        let mut rng = SimRng::new(seed);
        let random = see_text(&obs, &scene, &mut Draws::Random(&mut rng));
        check_matches_capture(&random, &keep, &drop);
    }
}

#[test]
fn verify_scene_v15_byte_for_byte() {
    let captured = message("verify_see_v15.txt");
    let (obs, players, ball) = verify_scene(Protocol::V15, 420);
    let scene = Scene {
        ball: Some(ball),
        players: &players,
    };
    let drop = see_text(&obs, &scene, &mut Draws::DropAll);
    let keep = see_text(&obs, &scene, &mut Draws::KeepAll);
    check_matches_capture(&captured, &keep, &drop);
    // The capture kept the change info of (f c b) at 30.6 m and dropped the others.
    assert!(captured.contains("((f c b) 30.6 41 0 0)"));
    assert!(keep.contains("((f c b) 30.6 41 0 0)"));
    assert!(drop.contains("((f c b) 30.6 41)"));
    // Some seed reproduces the capture exactly (3 independent 20..40 m objects).
    let exact = (0..200).any(|seed| {
        let mut rng = SimRng::new(seed);
        see_text(&obs, &scene, &mut Draws::Random(&mut rng)) == captured
    });
    assert!(exact);
}

#[test]
fn verify_scene_structured_percept() {
    let (obs, players, ball) = verify_scene(Protocol::V19, 8);
    let scene = Scene {
        ball: Some(ball),
        players: &players,
    };
    let p = percept_of(&obs, &scene, &mut Draws::DropAll);
    assert_eq!(p.time, 8);
    assert_eq!(p.flags.len(), 22);
    assert_eq!(p.object_count(), 25);
    let first = p.flags[0];
    assert_eq!(first.name, FlagName::Known(LandmarkId(0)));
    assert!((first.dist_m.unwrap() - 11.1).abs() < 1e-9);
    assert_eq!(first.dir_deg, -57);
    let ball = p.ball.unwrap();
    assert_eq!((ball.close, ball.dir_deg), (false, -13));
    assert!((ball.dist_m.unwrap() - 10.0).abs() < 1e-9);
    let change = ball.change.unwrap();
    assert_eq!((change.dist_chg_m, change.dir_chg_deg), (0.0, 0.0));
    assert_eq!(p.players.len(), 1);
    let opp = p.players[0];
    assert_eq!(
        opp.identity,
        PlayerIdentity::Full {
            side: Side::Right,
            unum: 1,
            goalie: false
        }
    );
    assert_eq!(opp.dir_deg, -2);
    assert!((opp.dist_m.unwrap() - 14.9).abs() < 1e-9);
    assert_eq!((opp.body_dir_deg, opp.head_dir_deg), (Some(150), Some(150)));
    assert_eq!(p.lines.len(), 1);
    assert_eq!(p.lines[0].dir_deg, -30);
    assert!((p.lines[0].dist_m.unwrap() - 58.0).abs() < 1e-9);
}

#[test]
fn captured_sees_list_landmarks_in_table_order() {
    for file in [
        "see_v19.txt",
        "see_v15.txt",
        "verify_see_v19.txt",
        "verify_see_v15.txt",
    ] {
        let (_, objs) = objects(&message(file));
        let mut last = None;
        for o in objs
            .iter()
            .filter(|o| o.starts_with("((f") || o.starts_with("((g"))
        {
            let name_end = o[1..].find(')').unwrap() + 2;
            let name = &o[1..name_end];
            let idx = LANDMARKS.iter().position(|l| l.name == name).unwrap();
            assert!(last.is_none_or(|l| l < idx), "{file}: {name} out of order");
            last = Some(idx);
        }
    }
}

fn check_qdist(dist_m: f64, step: f64, expected: &str) {
    let mut s = String::new();
    write_g6(&mut s, quantized_distance(dist_m, step));
    assert_eq!(s, expected, "distance {dist_m} step {step}");
}

#[test]
fn log_space_distance_quantisation() {
    // Ball/player values are Q(e^(0.1 k), 0.1): ..., 9, 10, 11, 12.2, 13.5, ... (reference §6.3).
    let expected = [
        "9", "10", "11", "12.2", "13.5", "14.9", "16.4", "18.2", "20.1", "22.2", "24.5", "27.1",
        "30", "33.1", "36.6", "40.4", "44.7", "49.4", "54.6", "60.3", "66.7",
    ];
    for (i, e) in expected.iter().enumerate() {
        let k = 22 + i as i32;
        check_qdist((0.1 * f64::from(k)).exp(), 0.1, e);
        // Anywhere within the bin gives the same value.
        check_qdist((0.1 * f64::from(k) + 0.049).exp(), 0.1, e);
        check_qdist((0.1 * f64::from(k) - 0.049).exp(), 0.1, e);
    }
    check_qdist(0.0, 0.1, "0");
    check_qdist(10.44, 0.1, "10");
    check_qdist(14.76, 0.1, "14.9");
    // Flags: ~1% steps.
    check_qdist(11.18, 0.01, "11.1");
    check_qdist(30.6, 0.01, "30.6");
    check_qdist(57.97, 0.01, "58");
    check_qdist(125.0, 0.01, "125.2");
}

fn single_flag_view(obs: &Observer) -> Percept {
    percept_of(obs, &Scene::default(), &mut Draws::KeepAll)
}

#[test]
fn distance_change_is_relative_to_the_quantised_distance() {
    // Observer running at 0.4 m/cycle straight at (f c) 27.72 m ahead: raw -0.4/27.72 is
    // quantised to -0.02 and multiplied by the quantised 27.7: -0.554 (as in the capture).
    let mut obs = Observer::new(
        Side::Left,
        1,
        16,
        Vec2::new(-27.72, 0.0),
        0.0,
        Protocol::V19,
    );
    obs.vel_per_cycle = Vec2::new(0.4, 0.0);
    let mut out = String::new();
    write_see(&mut out, &single_flag_view(&obs), &NAMES);
    assert!(out.starts_with("(see 16 ((f c) 27.7 0 -0.554 0)"), "{out}");
    // A small closing speed rounds to minus zero, printed "-0" like the server.
    obs.vel_per_cycle = Vec2::new(0.1, 0.0);
    out.clear();
    write_see(&mut out, &single_flag_view(&obs), &NAMES);
    assert!(out.starts_with("(see 16 ((f c) 27.7 0 -0 0)"), "{out}");
}

fn ball_at(obs: &Observer, pos: Vec2) -> Option<touchline_sim::vision::SeenBall> {
    let scene = Scene {
        ball: Some(BallView {
            pos_m: pos,
            vel_per_cycle: Vec2::default(),
        }),
        players: &[],
    };
    percept_of(obs, &scene, &mut Draws::KeepAll).ball
}

fn at_angle(dist_m: f64, dir_deg: f64) -> Vec2 {
    Vec2::new(
        dist_m * dir_deg.to_radians().cos(),
        dist_m * dir_deg.to_radians().sin(),
    )
}

#[test]
fn view_cone_edges() {
    let cases = [
        (Protocol::V15, ViewWidth::Narrow, 22.5),
        (Protocol::V15, ViewWidth::Normal, 45.0),
        (Protocol::V15, ViewWidth::Wide, 90.0),
        (Protocol::V19, ViewWidth::Narrow, 30.0),
        (Protocol::V19, ViewWidth::Normal, 60.0),
        (Protocol::V19, ViewWidth::Wide, 90.0),
    ];
    for (protocol, width, half) in cases {
        let mut obs = Observer::new(Side::Left, 1, 0, Vec2::new(0.0, 0.0), 0.0, protocol);
        obs.view_width = width;
        for sign in [1.0, -1.0] {
            let inside = ball_at(&obs, at_angle(10.0, sign * (half - 0.1))).unwrap();
            assert!(!inside.close, "{protocol:?} {width:?}");
            assert_eq!(inside.dist_m, Some(10.0));
            assert!(
                ball_at(&obs, at_angle(10.0, sign * (half + 0.1))).is_none(),
                "{protocol:?} {width:?} {half}"
            );
        }
    }
    // The cone is strict: exactly 45 deg is outside a v15 normal cone (atan2(1, 1) == pi/4).
    let obs = Observer::new(Side::Left, 1, 0, Vec2::new(0.0, 0.0), 0.0, Protocol::V15);
    assert!(ball_at(&obs, Vec2::new(10.0, 10.0)).is_none());
    assert!(ball_at(&obs, Vec2::new(10.0, 9.99)).is_some());
    // The cone follows the head (body + neck).
    let mut turned = obs.clone();
    turned.body_dir_deg = 60.0;
    turned.neck_dir_deg = -60.0;
    assert_eq!(ball_at(&turned, Vec2::new(10.0, 0.0)).unwrap().dir_deg, 0);
}

#[test]
fn close_objects_are_felt_behind() {
    let obs = Observer::new(Side::Left, 1, 3, Vec2::new(0.0, 0.0), 0.0, Protocol::V19);
    // Exactly visible_distance (3 m) behind: felt (<=); beyond: not.
    let b = ball_at(&obs, Vec2::new(-3.0, 0.0)).unwrap();
    assert!(b.close);
    assert_eq!((b.dist_m, b.dir_deg, b.change), (Some(3.0), 180, None));
    assert!(ball_at(&obs, Vec2::new(-3.01, 0.0)).is_none());
    let players = [
        PlayerView::new(Side::Right, 4, Vec2::new(0.0, -2.0), 0.0),
        PlayerView::new(Side::Right, 5, Vec2::new(-4.0, 0.0), 0.0),
    ];
    let scene = Scene {
        ball: Some(BallView {
            pos_m: Vec2::new(-1.0, 1.0),
            vel_per_cycle: Vec2::new(1.0, 0.0),
        }),
        players: &players,
    };
    let mut out = String::new();
    let mut percept = Percept::default();
    let vision = Vision::default();
    vision.see(
        &obs,
        &scene,
        Detail::MovingOnly,
        &mut Draws::KeepAll,
        &mut percept,
    );
    write_see(&mut out, &percept, &NAMES);
    // Ball 1.41 m behind-left: ln 1.414 = 0.347 -> 0.3 -> e^0.3 = 1.3499 -> 1.3.
    assert_eq!(out, "(see 3 ((B) 1.3 135) ((P) 2 -90))");
    // (f c) under the player's feet is in the cone at distance 0; the line of sight meets
    // (l r) head-on (sight angle 0 gives direction +90, as the server prints it).
    vision.see(
        &obs,
        &scene,
        Detail::Full,
        &mut Draws::KeepAll,
        &mut percept,
    );
    out.clear();
    write_see(&mut out, &percept, &NAMES);
    assert!(out.starts_with("(see 3 ((f c) 0 0 0 0) "), "{out}");
    assert!(out.ends_with(" ((l r) 52.5 90))"), "{out}");
    // Lines: inside the pitch only the first visible of l, r, t, b.
    assert_eq!(percept.lines.len(), 1);
}

#[test]
fn goals_and_flags_close_behind_are_unnamed() {
    let obs = Observer::new(Side::Left, 1, 0, Vec2::new(-51.0, 0.5), 0.0, Protocol::V19);
    let p = single_flag_view(&obs);
    assert!(p.flags.iter().any(|f| f.name == FlagName::CloseGoal));
    let mut out = String::new();
    write_see(&mut out, &p, &NAMES);
    assert!(out.contains(" ((G) 1.6 -162)"), "{out}");
}

#[test]
fn max_observation_length_limits_the_view() {
    // From the corner of the playing area, (f r b 20) at 126.1 m is in the cone but too far.
    let obs = Observer::new(
        Side::Left,
        1,
        0,
        Vec2::new(-55.0, -37.0),
        30.77,
        Protocol::V19,
    );
    let p = single_flag_view(&obs);
    let names: Vec<&str> = p
        .flags
        .iter()
        .filter_map(|f| match f.name {
            FlagName::Known(id) => Some(id.landmark().name),
            _ => None,
        })
        .collect();
    assert!(names.contains(&"(f r b 10)"));
    assert!(!names.contains(&"(f r b 20)"));
    assert!(!names.contains(&"(f r b 30)"));
}

#[test]
fn two_lines_outside_the_pitch() {
    // The captured `((l t) 3 90) ((l b) 70.8 90)` of a player waiting at (-3, -37) facing +y.
    let obs = Observer::new(
        Side::Left,
        1,
        2,
        Vec2::new(-3.0, -37.0),
        90.0,
        Protocol::V19,
    );
    let p = single_flag_view(&obs);
    let mut out = String::new();
    write_see(&mut out, &p, &NAMES);
    assert!(out.ends_with(" ((l t) 3 90) ((l b) 70.8 90))"), "{out}");
}

fn player_text(protocol: Protocol, dist_m: f64, draws: &mut Draws<'_>) -> String {
    let obs = Observer::new(Side::Left, 1, 0, Vec2::new(0.0, 0.0), 0.0, protocol);
    let players = [PlayerView::new(
        Side::Right,
        7,
        Vec2::new(dist_m, 0.0),
        180.0,
    )];
    let scene = Scene {
        ball: None,
        players: &players,
    };
    let mut percept = Percept::default();
    Vision::default().see(&obs, &scene, Detail::MovingOnly, draws, &mut percept);
    let mut out = String::new();
    write_see(&mut out, &percept, &NAMES);
    out
}

#[test]
fn team_and_number_cut_offs() {
    use Protocol::{V15, V19};
    // Below 20 m: always everything.
    for draws in [&mut Draws::KeepAll, &mut Draws::DropAll] {
        assert_eq!(
            player_text(V19, 10.0, draws),
            "(see 0 ((p \"Opp\" 7) 10 0 0 0 180 180))"
        );
    }
    // 20..40 m: the number (and the change info with it) may be hidden.
    assert_eq!(
        player_text(V19, 30.0, &mut Draws::KeepAll),
        "(see 0 ((p \"Opp\" 7) 30 0 0 0 180 180))"
    );
    assert_eq!(
        player_text(V19, 30.0, &mut Draws::DropAll),
        "(see 0 ((p \"Opp\") 30 0))"
    );
    // 50 m: v19 always shows the team, never the number; v15 hides the team at random.
    for draws in [&mut Draws::KeepAll, &mut Draws::DropAll] {
        assert_eq!(
            player_text(V19, 50.0, draws),
            "(see 0 ((p \"Opp\") 49.4 0))"
        );
    }
    assert_eq!(
        player_text(V15, 50.0, &mut Draws::KeepAll),
        "(see 0 ((p \"Opp\") 49.4 0))"
    );
    assert_eq!(
        player_text(V15, 50.0, &mut Draws::DropAll),
        "(see 0 ((p) 49.4 0))"
    );
    // Beyond 60 m v15 never shows the team; v19 still does.
    assert_eq!(
        player_text(V15, 66.0, &mut Draws::KeepAll),
        "(see 0 ((p) 66.7 0))"
    );
    assert_eq!(
        player_text(V19, 66.0, &mut Draws::DropAll),
        "(see 0 ((p \"Opp\") 66.7 0))"
    );
}

#[test]
fn v15_hides_the_team_at_50_m_about_half_the_time() {
    // Reference §6.2: p = (49.4 - 40) / (60 - 40) = 0.47 (the server hid it in 47% of sees).
    let mut rng = SimRng::new(42);
    let n = 4000;
    let hidden = (0..n)
        .filter(|_| player_text(Protocol::V15, 50.0, &mut Draws::Random(&mut rng)).contains("((p)"))
        .count();
    let frac = hidden as f64 / f64::from(n);
    assert!((0.44..0.50).contains(&frac), "fraction {frac}");
}

#[test]
fn player_details_goalie_neck_point_and_action_flags() {
    let mut obs = Observer::new(Side::Left, 1, 5, Vec2::new(0.0, 0.0), 10.0, Protocol::V19);
    obs.neck_dir_deg = -10.0;
    let mut keeper = PlayerView::new(Side::Right, 1, Vec2::new(5.0, 0.0), 170.0);
    keeper.goalie = true;
    keeper.neck_dir_deg = 30.0;
    keeper.kicked = true;
    let mut mate = PlayerView::new(Side::Left, 3, Vec2::new(8.0, -1.0), -45.0);
    mate.arm_target_m = Some(Vec2::new(8.0, 9.0));
    mate.tackling = true;
    mate.kicked = true;
    mate.vel_per_cycle = Vec2::new(0.0, 1.5);
    // Given out of order: the message lists left players first.
    let players = [keeper, mate];
    let scene = Scene {
        ball: None,
        players: &players,
    };
    let mut percept = Percept::default();
    Vision::default().see(
        &obs,
        &scene,
        Detail::MovingOnly,
        &mut Draws::KeepAll,
        &mut percept,
    );
    let mut out = String::new();
    write_see(&mut out, &percept, &NAMES);
    // mate: 8.062 m (ln 2.087 -> 2.1 -> e^2.1 = 8.17 -> 8.2) at -7.1 deg; its velocity
    // (0, 1.5) gives dist_chg 8.2 * Q(-0.186 / 8.062, 0.02) = -0.164 and dir_chg
    // Q(deg(1.488 / 8.062), 0.1) = 10.6; it points straight down (+90 deg) and tackles
    // (t wins over k).
    assert_eq!(
        out,
        "(see 5 ((p \"Verif\" 3) 8.2 -7 -0.164 10.6 -45 -45 90 t) ((p \"Opp\" 1 goalie) 5 0 0 0 170 -160 k))"
    );
    assert_eq!(percept.players[1].action, SeenAction::Kicked);
    assert_eq!(percept.players[0].point_dir_deg, Some(90));
}

#[test]
fn low_quality_gives_directions_only() {
    let (mut obs, players, ball) = verify_scene(Protocol::V15, 7);
    obs.view_quality = ViewQuality::Low;
    let scene = Scene {
        ball: Some(ball),
        players: &players,
    };
    let out = see_text(&obs, &scene, &mut Draws::KeepAll);
    assert!(
        out.starts_with("(see 7 ((f c b) 41) ((f r b) -5) ((f g r b) -28)"),
        "{out}"
    );
    assert!(
        out.ends_with(" ((b) -13) ((p \"Opp\" 1) -2) ((l b) -30))"),
        "{out}"
    );
}

#[test]
fn the_observer_is_not_seen_and_buffers_are_reused() {
    let (obs, players, ball) = verify_scene(Protocol::V19, 8);
    let scene = Scene {
        ball: Some(ball),
        players: &players,
    };
    let vision = Vision::default();
    let mut percept = Percept::default();
    vision.see(
        &obs,
        &scene,
        Detail::Full,
        &mut Draws::DropAll,
        &mut percept,
    );
    let caps = (percept.flags.capacity(), percept.players.capacity());
    vision.see(
        &obs,
        &scene,
        Detail::Full,
        &mut Draws::DropAll,
        &mut percept,
    );
    assert_eq!((percept.flags.capacity(), percept.players.capacity()), caps);
    assert_eq!(percept.players.len(), 1);
    vision.see(
        &obs,
        &scene,
        Detail::MovingOnly,
        &mut Draws::DropAll,
        &mut percept,
    );
    assert_eq!((percept.flags.len(), percept.lines.len()), (0, 0));
    assert!(percept.ball.is_some());
}

fn body_text(body: &BodyState) -> String {
    let mut out = String::new();
    write_sense_body(&mut out, body);
    out
}

#[test]
fn sense_body_matches_the_samples() {
    assert_eq!(
        body_text(&BodyState::new(0, Protocol::V19)),
        message("sense_body_v19.txt")
    );
    assert_eq!(
        body_text(&BodyState::new(0, Protocol::V15)),
        message("sense_body_v15.txt")
    );
}

#[test]
fn sense_body_fields() {
    // Captured during a dash sequence: `(sense_body 13 ... (stamina 7945 1 130555)
    // (speed 0.24 -3) ... (dash 1) (turn 7) ...`.
    let mut body = BodyState::new(13, Protocol::V19);
    body.stamina = 7945.0;
    body.stamina_capacity = 130_555.0;
    body.body_dir_deg = 33.4;
    body.vel_per_cycle = Vec2::new(
        0.24 * 30f64.to_radians().cos(),
        0.24 * 30f64.to_radians().sin(),
    );
    body.counts.dash = 1;
    body.counts.turn = 7;
    let text = body_text(&body);
    assert!(
        text.starts_with("(sense_body 13 (view_mode high normal) (stamina 7945 1 130555) (speed 0.24 -3) (head_angle 0) (kick 0) (dash 1) (turn 7)"),
        "{text}"
    );
    // At rest the direction is -(body + neck), truncated: `(speed 0 -29)` after a turn.
    let mut rest = BodyState::new(0, Protocol::V15);
    rest.body_dir_deg = 29.7;
    rest.neck_dir_deg = 0.0;
    assert!(body_text(&rest).contains(" (speed 0 -29) (head_angle 0)"));
    // Neck, view mode, effort, collisions, focus, tackle, foul, focus point.
    let mut b = BodyState::new(77, Protocol::V19);
    b.view_width = ViewWidth::Wide;
    b.neck_dir_deg = -45.6;
    b.effort = 0.995;
    b.collision = Collisions {
        ball: true,
        player: true,
        post: false,
    };
    b.focus_target = Some((Side::Right, 9));
    b.focus_count = 2;
    b.tackle_expires_cycles = 8;
    b.tackle_count = 1;
    b.foul_charged_cycles = 3;
    b.card = Card::Yellow;
    b.focus_dist_m = 12.5;
    b.focus_dir_deg = -20.0;
    b.arm.movable_cycles = 4;
    b.arm.expires_cycles = 19;
    b.arm.target_dist_m = 10.2;
    b.arm.target_dir_deg = -33;
    b.arm.count = 1;
    assert_eq!(
        body_text(&b),
        "(sense_body 77 (view_mode high wide) (stamina 8000 0.995 130600) (speed 0 45) (head_angle -45) (kick 0) (dash 0) (turn 0) (say 0) (turn_neck 0) (catch 0) (move 0) (change_view 0) (change_focus 0) (arm (movable 4) (expires 19) (target 10.2 -33) (count 1)) (focus (target r 9) (count 2)) (tackle (expires 8) (count 1)) (collision (ball) (player)) (foul (charged 3) (card yellow)) (focus_point 12.5 -20))"
    );
}

#[test]
fn glue_builds_the_verification_scene_from_a_world() {
    use touchline_sim::vision::glue;
    use touchline_sim::world::{Role, World, WorldConfig};
    use touchline_sim::PlayerId;
    let mut world = World::new(WorldConfig::noiseless());
    let me = PlayerId::new(Side::Left, 1).unwrap();
    let mate = PlayerId::new(Side::Left, 2).unwrap();
    let opp = PlayerId::new(Side::Right, 1).unwrap();
    for id in [me, mate, opp] {
        world.add_player(id, Role::FieldPlayer).unwrap();
    }
    // A fresh player's sense_body is the captured one.
    let mut text = String::new();
    write_sense_body(
        &mut text,
        &glue::body_state(&world, me, Protocol::V19).unwrap(),
    );
    assert_eq!(text, message("sense_body_v19.txt"));
    world
        .trainer_move_player(me, Vec2::new(-10.0, 5.0), Some(30.0), None)
        .unwrap();
    world
        .trainer_move_player(mate, Vec2::new(-45.0, -30.0), None, None)
        .unwrap();
    world
        .trainer_move_player(opp, Vec2::new(3.0, 12.0), Some(180.0), None)
        .unwrap();
    world.trainer_move_ball(Vec2::new(0.0, 8.0), Vec2::default());
    let obs = glue::observer(&world, me, Protocol::V19).unwrap();
    let mut players = Vec::new();
    glue::fill_players(&world, &mut players);
    let scene = Scene {
        ball: Some(glue::ball_view(&world)),
        players: &players,
    };
    let ours = see_text(&obs, &scene, &mut Draws::DropAll);
    let captured = message("verify_see_v19.txt").replacen("(see 8 ", "(see 0 ", 1);
    assert_eq!(ours, captured);
}

/// A player waiting off-pitch at (-3, -37) before kick-off, ball at the centre spot.
fn waiting_scene_text(protocol: Protocol, body_dir_deg: f64, draws: &mut Draws<'_>) -> String {
    let obs = Observer::new(
        Side::Left,
        1,
        0,
        Vec2::new(-3.0, -37.0),
        body_dir_deg,
        protocol,
    );
    let scene = Scene {
        ball: Some(BallView::default()),
        players: &[],
    };
    see_text(&obs, &scene, draws)
}

#[test]
fn captured_v15_see_of_a_waiting_player() {
    // `samples/v15/see_v15.txt`: the first see of a v15 player at (-3, -37) facing 0.
    let captured = message("see_v15.txt");
    let keep = waiting_scene_text(Protocol::V15, 0.0, &mut Draws::KeepAll);
    let drop = waiting_scene_text(Protocol::V15, 0.0, &mut Draws::DropAll);
    check_matches_capture(&captured, &keep, &drop);
}

#[test]
fn captured_v19_see_of_a_waiting_player() {
    // `samples/v19/see_v19.txt`: the same spot after `(turn 30)` with turn noise; the
    // sense_body of that cycle says `(speed 0 -29)`, so the body is in [29, 30) deg. Some body
    // angle there reproduces all 32 objects.
    let captured = message("see_v19.txt");
    let matching: Vec<f64> = (0..1000)
        .map(|i| 29.0 + f64::from(i) * 0.001)
        .filter(|&body| {
            let keep = waiting_scene_text(Protocol::V19, body, &mut Draws::KeepAll);
            let drop = waiting_scene_text(Protocol::V19, body, &mut Draws::DropAll);
            let (_, cap) = objects(&captured);
            let (_, k) = objects(&keep);
            let (_, d) = objects(&drop);
            cap.len() == k.len()
                && cap
                    .iter()
                    .zip(k.iter().zip(&d))
                    .all(|(c, (k, d))| c == k || c == d)
        })
        .collect();
    assert!(!matching.is_empty());
    assert!(matching.iter().all(|b| (29.0..30.0).contains(b)));
}
