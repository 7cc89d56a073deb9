//! The `.rcg` game log against a real one: rcssserver 19's own log of a short game
//! (`tests/data/v19/demo_game.rcg`, copied from `shared/reference/samples/`, written by the
//! reference run with `game_log_version 6`) reads, and every line written back is the
//! server's line byte for byte; damaged logs are refused naming the line.

use crate::data;
use touchline_protocol::{parse_rcg, write_rcg, RcgLine, RcgPlayer, Side, STATE_STAND};

fn check_counts(lines: &[RcgLine], shows: usize, modes: usize, teams: usize, msgs: usize) {
    let count = |f: fn(&RcgLine) -> bool| lines.iter().filter(|l| f(l)).count();
    assert_eq!(count(|l| matches!(l, RcgLine::Show(_))), shows);
    assert_eq!(count(|l| matches!(l, RcgLine::PlayMode { .. })), modes);
    assert_eq!(count(|l| matches!(l, RcgLine::Team { .. })), teams);
    assert_eq!(count(|l| matches!(l, RcgLine::Msg { .. })), msgs);
}

#[test]
fn check_rcssservers_own_log_reads_and_writes_back_byte_for_byte() {
    let text = data("v19/demo_game.rcg");
    let lines = parse_rcg(&text).unwrap();
    assert_eq!(lines[0], RcgLine::Header(6));
    check_counts(&lines, 218, 5, 2, 1);
    let RcgLine::Show(first) = lines
        .iter()
        .find(|l| matches!(l, RcgLine::Show(_)))
        .unwrap()
    else {
        unreachable!()
    };
    assert_eq!(first.time, 1);
    assert_eq!(first.players.len(), 22);
    let l1 = first.players[0];
    assert_eq!((l1.side, l1.unum, l1.state), (Side::Left, 1, STATE_STAND));
    assert_eq!(
        (l1.x_m, l1.y_m, l1.body_deg, l1.view_width_deg),
        (-3.0, -37.0, 90.356, 120.0)
    );
    // A player not in the game is parked where the server parks it.
    let r4 = first.players[14];
    assert_eq!(r4.state, 0);
    assert_eq!(
        (r4.x_m, r4.y_m),
        RcgPlayer::absent(Side::Right, 4).position()
    );
    let written = write_rcg(&lines);
    for (k, (ours, theirs)) in written.lines().zip(text.lines()).enumerate() {
        assert_eq!(ours, theirs.trim_end(), "line {}", k + 1);
    }
    assert_eq!(
        written.lines().count(),
        text.lines().filter(|l| !l.trim().is_empty()).count()
    );
    let RcgLine::Team {
        score_left,
        score_right,
        left,
        right,
        ..
    } = lines.last().unwrap()
    else {
        panic!("the log ends with its team line");
    };
    assert_eq!(
        (left.as_str(), right.as_str(), *score_left, *score_right),
        ("TestTeam", "null", 0, 0)
    );
}

fn check_refused(text: &str, line: usize, says: &str) {
    let err = parse_rcg(text).unwrap_err();
    assert_eq!(err.line, line, "{err}");
    assert!(err.to_string().contains(says), "{err}");
}

#[test]
fn check_damaged_logs_are_refused_by_line() {
    check_refused("", 1, "empty file");
    check_refused("ULG5\n", 1, "only version 6");
    check_refused("(show 1 ((b) 0 0 0 0))\n", 1, "expected the header `ULG6`");
    check_refused(
        "ULG6\n(playmode 3 play_on)\n(show 4 ((b) 0 0 0\n",
        3,
        "unbalanced",
    );
    check_refused("ULG6\n(show 4 ((b) 0 x 0 0))\n", 2, "`x` is not a number");
    check_refused(
        "ULG6\n(show 4 ((l 12) 0 0x1 0 0 0 0 0 0))\n",
        2,
        "expected 1..=11",
    );
    check_refused(
        "ULG6\n(show 4 ((l 2) 0 0x1 0 0 0 0 0 0))\n",
        2,
        "without the ball",
    );
    check_refused("ULG6\n(frobnicate 1)\n", 2, "unknown line");
    check_refused("ULG6\n(team 1 A B one 0)\n", 2, "the left score");
    // Every cut of the real log either reads (a cut at a line end) or names the cut line.
    let text = data("v19/demo_game.rcg");
    for cut in (0..text.len()).step_by(7919) {
        let Some(head) = text.get(..cut) else {
            continue;
        };
        match parse_rcg(head) {
            Ok(lines) => assert!(!lines.is_empty()),
            Err(e) => assert_eq!(e.line, head.lines().count().max(1), "cut at {cut}: {e}"),
        }
    }
}

/// A player attending to another carries rcssserver's `(f SIDE UNUM)` between its stamina
/// and its counts (`DispSenderLoggerV4::sendShow`), and reads and writes back unchanged.
#[test]
fn check_an_attention_focus_reads_and_writes_back() {
    let line = "(show 5 ((b) 0 0 0 0) ((l 1) 0 0x1 -10 5 0 0 30 0 (v h 90) (fp 0 0) \
                (s 8000 1 1 130600) (f l 2) (c 0 0 0 0 0 0 0 2 0 0 1 0)) ((l 2) 0 0x1 -20 5 \
                0 0 0 0 (v h 90) (fp 0 0) (s 8000 1 1 130600) (c 0 0 0 0 0 0 0 0 0 0 0 0)))";
    let Ok(RcgLine::Show(show)) = touchline_protocol::parse_rcg_line(line) else {
        panic!("not a show: {line}");
    };
    let (l1, l2) = (show.players[0], show.players[1]);
    assert_eq!(
        (l1.attention, l1.counts[7], l1.counts[10]),
        (Some((Side::Left, 2)), 2, 1)
    );
    assert_eq!((l2.attention, l2.counts[7], l2.counts[10]), (None, 0, 0));
    assert_eq!(RcgLine::Show(show).to_string(), line);
}
