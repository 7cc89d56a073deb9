//! The `fullstate` message: the two lines of `fullstate_from_source.txt` (written from
//! rcssserver 19.0.0's fullstatesender.cpp, no capture has one) parse field by field and
//! format back byte for byte; malformed variants are errors, never panics.

use crate::data;
use touchline_protocol::{
    ArmPointing, ArmState, Card, CommandCounts, FocusPoint, FullState, FullStateBall,
    FullStatePlayMode, FullStatePlayer, ParseError, PlayMode, PlayerTypeId, SeenAction,
    ServerMessage, Side, Unum, ViewQuality, ViewWidth,
};

/// The message lines of the sample file, v19 first, then v15.
fn sample_lines() -> Vec<String> {
    data("fullstate_from_source.txt")
        .lines()
        .filter(|l| l.starts_with("(fullstate"))
        .map(str::to_string)
        .collect()
}

fn parse_exact(text: &str) -> FullState {
    let msg = ServerMessage::parse(text.as_bytes()).unwrap_or_else(|e| panic!("{e}\n  in: {text}"));
    assert_eq!(msg.name(), "fullstate");
    assert_eq!(msg.to_string(), text, "formatting back");
    let ServerMessage::FullState(fs) = msg else {
        panic!("not a fullstate: {msg:?}")
    };
    assert_eq!(FullState::parse(text.as_bytes()).as_ref(), Ok(&*fs));
    *fs
}

fn check_counts(
    got: &CommandCounts,
    kick_dash_turn_catch_move_neck_view_say: [u32; 8],
    change_focus: Option<u32>,
) {
    let k = kick_dash_turn_catch_move_neck_view_say;
    let expected = CommandCounts {
        kick: k[0],
        dash: k[1],
        turn: k[2],
        catch: k[3],
        moves: k[4],
        turn_neck: k[5],
        change_view: k[6],
        say: k[7],
        change_focus,
    };
    assert_eq!(*got, expected, "counts");
}

fn check_arm(got: &ArmState, movable: u32, expires: u32, dist_m: f64, dir_deg: f64, count: u32) {
    assert_eq!(got.movable_cycles, movable, "arm movable");
    assert_eq!(got.expires_cycles, expires, "arm expires");
    assert_eq!(got.target_dist_m, dist_m, "arm target distance");
    assert_eq!(got.target_dir_deg, dir_deg, "arm target direction");
    assert_eq!(got.count, count, "arm count");
}

fn check_ball(got: &FullStateBall, pos: [f64; 2], vel: [f64; 2]) {
    assert_eq!([got.x_m, got.y_m], pos, "ball position");
    assert_eq!(
        [got.vx_m_per_cycle, got.vy_m_per_cycle],
        vel,
        "ball velocity"
    );
}

/// Identity, kinematics `[x, y, vx, vy, body, neck]` and stamina `[s, e, r, c]` of a player.
fn check_player(
    p: &FullStatePlayer,
    (side, unum, goalie, player_type): (Side, u32, bool, u32),
    kinematics: [f64; 6],
    stamina: [f64; 4],
) {
    let who = format!("{side} {unum}");
    assert_eq!(p.side, side, "{who} side");
    assert_eq!(p.unum, Unum::new(unum).unwrap(), "{who} unum");
    assert_eq!(p.goalie, goalie, "{who} goalie");
    assert_eq!(p.player_type, PlayerTypeId(player_type), "{who} type");
    assert_eq!(
        [
            p.x_m,
            p.y_m,
            p.vx_m_per_cycle,
            p.vy_m_per_cycle,
            p.body_dir_deg,
            p.neck_deg
        ],
        kinematics,
        "{who} x y vx vy body neck"
    );
    assert_eq!(
        [p.stamina, p.effort, p.recovery, p.stamina_capacity],
        stamina,
        "{who} stamina effort recovery capacity"
    );
}

fn check_extras(
    p: &FullStatePlayer,
    pointing: Option<ArmPointing>,
    focus_point: Option<FocusPoint>,
    action: Option<SeenAction>,
    card: Option<Card>,
) {
    assert_eq!(p.pointing, pointing, "{} {} pointing", p.side, p.unum);
    assert_eq!(
        p.focus_point, focus_point,
        "{} {} focus point",
        p.side, p.unum
    );
    assert_eq!(p.action, action, "{} {} t|k|f", p.side, p.unum);
    assert_eq!(p.card, card, "{} {} card", p.side, p.unum);
}

#[test]
fn v19_fullstate_parses_field_by_field_and_formats_back() {
    let fs = parse_exact(&sample_lines()[0]);
    assert_eq!(fs.cycle, 1523);
    assert_eq!(fs.play_mode, FullStatePlayMode::Mode(PlayMode::PlayOn));
    assert_eq!(fs.play_mode.play_mode(), PlayMode::PlayOn);
    assert_eq!(fs.view_quality, ViewQuality::High);
    assert_eq!(fs.view_width, ViewWidth::Normal);
    check_counts(&fs.counts, [12, 403, 98, 0, 1, 210, 3, 5], Some(0));
    check_arm(&fs.arm, 2, 17, 18.0278, -34.0, 1);
    // Received by a right-side player: its own (right) score comes first.
    assert_eq!((fs.our_score, fs.opp_score), (1, 0));
    check_ball(&fs.ball, [-48.9536, 1.71842], [1.26443, 0.513287]);
    assert_eq!(fs.players.len(), 2);

    let goalie = &fs.players[0];
    check_player(
        goalie,
        (Side::Left, 1, true, 0),
        [-49.8123, 1.20361, 0.00532, -3.41e-05, 11.3, 45.0],
        [7981.02, 1.0, 1.0, 127654.0],
    );
    check_extras(
        goalie,
        None,
        Some(FocusPoint {
            dist_m: 12.5,
            dir_deg: -20.0,
        }),
        Some(SeenAction::Kick),
        None,
    );

    let pointer = &fs.players[1];
    check_player(
        pointer,
        (Side::Right, 9, false, 3),
        [-21.4372, 8.91205, -0.312544, 0.0411207, 172.5, -30.0],
        [5123.44, 0.912, 1.0, 118432.0],
    );
    let arm = ArmPointing {
        dist_m: 18.0278,
        dir_rad: -0.593412,
    };
    check_extras(
        pointer,
        Some(arm),
        Some(FocusPoint::default()),
        None,
        Some(Card::Yellow),
    );
    // The player entry's radians and the own arm's whole degrees are the same direction.
    assert_eq!(arm.dir_deg().round(), fs.arm.target_dir_deg);
}

#[test]
fn v15_fullstate_with_a_goalie_catch_parses_and_formats_back() {
    let fs = parse_exact(&sample_lines()[1]);
    assert_eq!(fs.cycle, 812);
    assert_eq!(fs.play_mode, FullStatePlayMode::GoalieCatchBall(Side::Left));
    assert_eq!(fs.play_mode.play_mode(), PlayMode::FreeKick(Side::Left));
    assert_eq!(fs.view_width, ViewWidth::Wide);
    check_counts(&fs.counts, [3, 150, 40, 1, 0, 77, 2, 0], None);
    check_arm(&fs.arm, 0, 0, 0.0, 0.0, 0);
    assert_eq!((fs.our_score, fs.opp_score), (0, 2));
    check_ball(&fs.ball, [-50.1277, -3.31046], [0.0, 0.0]);
    assert_eq!(fs.players.len(), 2);
    check_player(
        &fs.players[0],
        (Side::Left, 1, true, 0),
        [-50.3, -3.4, 0.0, 0.0, -45.0, 0.0],
        [8000.0, 1.0, 1.0, 125040.0],
    );
    check_extras(&fs.players[0], None, None, None, None);
    check_player(
        &fs.players[1],
        (Side::Right, 11, false, 5),
        [-38.6125, -2.53819, 0.0531072, -0.0123077, -166.967, 12.0],
        [4870.65, 0.85, 0.983, 99834.1],
    );
    check_extras(&fs.players[1], None, None, Some(SeenAction::Tackle), None);
}

/// The parse error of a variant of the v19 sample, which must exist.
fn check_rejected(variant: &str, why: &str) -> ParseError {
    let err = match ServerMessage::parse(variant.as_bytes()) {
        Ok(m) => panic!("{why}: parsed as {m:?}\n  in: {variant}"),
        Err(e) => e,
    };
    assert!(FullState::parse(variant.as_bytes()).is_err(), "{why}");
    assert!(!err.to_string().is_empty());
    err
}

fn expected_of(err: &ParseError) -> &'static str {
    match err {
        ParseError::Unexpected { expected, .. } => expected,
        other => panic!("not a grammar error: {other:?}"),
    }
}

#[test]
fn malformed_fullstates_are_errors_that_name_the_problem() {
    let good = sample_lines()[0].clone();

    let no_score = good.replace(" (score 1 0)", "");
    let err = check_rejected(&no_score, "missing score");
    assert!(expected_of(&err).contains("(score OWN OPP)"), "{err}");

    let no_arm = good.replace(
        " (arm (movable 2) (expires 17) (target 18.0278 -34) (count 1))",
        "",
    );
    let err = check_rejected(&no_arm, "missing arm");
    assert!(expected_of(&err).contains("(arm ..)"), "{err}");

    let bad_number = good.replace("-49.8123", "-49.8x23");
    let err = check_rejected(&bad_number, "bad number");
    assert_eq!(expected_of(&err), "a player x", "{err}");

    let bad_count = good.replace("(count 12 403", "(count 12 -403");
    let err = check_rejected(&bad_count, "negative count");
    assert_eq!(expected_of(&err), "a dash count", "{err}");

    let bad_mode = good.replace("play_on", "play_off");
    let err = check_rejected(&bad_mode, "unknown play mode");
    assert_eq!(expected_of(&err), "a play mode name", "{err}");

    let half_arm = good.replace(" 18.0278 -0.593412 (focus", " 18.0278 (focus");
    let err = check_rejected(&half_arm, "arm distance without direction");
    assert_eq!(expected_of(&err), "an arm direction (radians)", "{err}");

    let no_stamina = good.replace(" (stamina 7981.02 1 1 127654)", "");
    check_rejected(&no_stamina, "missing stamina");

    let three_stamina = good.replace("(stamina 7981.02 1 1 127654)", "(stamina 7981.02 1 1)");
    check_rejected(&three_stamina, "stamina without capacity");

    let bad_unum = good.replace("(p r 9 3)", "(p r 12 3)");
    let err = check_rejected(&bad_unum, "uniform number 12");
    assert_eq!(expected_of(&err), "a uniform number 1..=11", "{err}");

    let bad_flag = good.replace(" k)", " x)");
    check_rejected(&bad_flag, "unknown flag");

    let card_before_action = good.replace(" y))", " y k))");
    check_rejected(&card_before_action, "card before action");

    let player_first = good.replace(" ((b) -48.9536 1.71842 1.26443 0.513287)", "");
    let err = check_rejected(&player_first, "no ball");
    assert_eq!(expected_of(&err), "`b` (the ball comes first)", "{err}");

    check_rejected("(fullstate 3 (pmode play_on))", "header only");
    check_rejected(&format!("{good})"), "extra close");

    // Every prefix is an error (never a panic, never a shorter valid message).
    for cut in 0..good.len() {
        assert!(
            ServerMessage::parse(&good.as_bytes()[..cut]).is_err(),
            "cut at {cut}"
        );
    }
    assert!(ServerMessage::parse(good.as_bytes()).is_ok());
}
