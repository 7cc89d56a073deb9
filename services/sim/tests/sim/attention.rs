//! `say` and `attentionto` as rcssserver counts them, and what sense_body makes of them.

use crate::common::id;
use touchline_sim::vision::body::write_sense_body;
use touchline_sim::vision::{glue, Protocol};
use touchline_sim::world::{Role, World, WorldConfig};
use touchline_sim::Side;

fn three_players() -> World {
    let mut w = World::new(WorldConfig::noiseless());
    for (side, unum) in [(Side::Left, 1), (Side::Left, 2), (Side::Right, 1)] {
        w.add_player(id(side, unum), Role::FieldPlayer).unwrap();
    }
    w
}

/// The `(say N) ... (focus ...)` part of player `unum`'s sense_body.
#[track_caller]
fn check_body(w: &World, unum: u8, say: &str, focus: &str) {
    let body = glue::body_state(w, id(Side::Left, unum), Protocol::V19).unwrap();
    let mut text = String::new();
    write_sense_body(&mut text, &body);
    assert!(text.contains(say), "{say} not in {text}");
    assert!(text.contains(focus), "{focus} not in {text}");
}

#[test]
fn check_says_count_unless_longer_than_say_msg_size() {
    let mut w = three_players();
    let me = id(Side::Left, 1);
    assert!(w.note_say(me, 10, 10).unwrap());
    assert!(!w.note_say(me, 11, 10).unwrap());
    assert!(w.note_say(me, 0, 10).unwrap());
    assert_eq!(w.player(me).unwrap().counts.say, 2);
    check_body(&w, 1, "(say 2)", "(focus (target none) (count 0))");
}

#[test]
fn check_attention_to_oneself_or_nobody_is_refused_uncounted() {
    let mut w = three_players();
    let me = id(Side::Left, 1);
    assert!(!w.attention_to(me, Some((Side::Left, 1))).unwrap());
    assert!(!w.attention_to(me, Some((Side::Left, 5))).unwrap());
    assert!(!w.attention_to(me, Some((Side::Right, 2))).unwrap());
    let p = w.player(me).unwrap();
    assert_eq!(
        (p.attention, p.attention_count, p.counts.attention_to),
        (None, 0, 0)
    );
    check_body(&w, 1, "(say 0)", "(focus (target none) (count 0))");
}

#[test]
fn check_attention_on_off_and_a_reconnection() {
    let mut w = three_players();
    let me = id(Side::Left, 1);
    assert!(w.attention_to(me, Some((Side::Left, 2))).unwrap());
    check_body(&w, 1, "(say 0)", "(focus (target l 2) (count 1))");
    assert!(w.attention_to(me, Some((Side::Right, 1))).unwrap());
    check_body(&w, 1, "(say 0)", "(focus (target r 1) (count 2))");
    // Off counts even when nobody was attended to.
    assert!(w.attention_to(me, None).unwrap());
    assert!(w.attention_to(me, None).unwrap());
    check_body(&w, 1, "(say 0)", "(focus (target none) (count 4))");
    assert!(w.attention_to(me, Some((Side::Left, 2))).unwrap());
    w.reconnect(me).unwrap();
    let p = w.player(me).unwrap();
    assert_eq!(
        (p.attention, p.attention_count, p.counts.attention_to),
        (None, 0, 5)
    );
    check_body(&w, 1, "(say 0)", "(focus (target none) (count 0))");
    // The other players are untouched.
    check_body(&w, 2, "(say 0)", "(focus (target none) (count 0))");
}
