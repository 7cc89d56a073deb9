//! Hand-written JSON for the four per-cycle channels (`/world`, `/percept`, `/action`,
//! `/rule`): byte for byte what `serde_json` writes for the same values (a property test
//! compares the two), without serde's per-field calls and per-key escaping, since these
//! messages are most of what a session records.
//!
//! Keys are written as literals; strings are escaped as serde_json escapes them (`"`, `\`,
//! and control characters below 0x20); numbers use the formatters serde_json uses (`zmij`
//! for finite floats, `itoa` for integers), and a non-finite float becomes `null`, as there.

use crate::schema::{Action, Percept, PlayerState, RuleFired, Vec2, WorldState};
use std::collections::BTreeMap;

fn float(out: &mut Vec<u8>, value: f64) {
    if value.is_finite() {
        let mut buffer = zmij::Buffer::new();
        out.extend_from_slice(buffer.format_finite(value).as_bytes());
    } else {
        out.extend_from_slice(b"null");
    }
}

fn uint(out: &mut Vec<u8>, value: u64) {
    let mut buffer = itoa::Buffer::new();
    out.extend_from_slice(buffer.format(value).as_bytes());
}

/// Which bytes need an escape, and which: serde_json's table.
fn escape_of(byte: u8) -> Option<u8> {
    match byte {
        b'"' => Some(b'"'),
        b'\\' => Some(b'\\'),
        0x08 => Some(b'b'),
        0x09 => Some(b't'),
        0x0a => Some(b'n'),
        0x0c => Some(b'f'),
        0x0d => Some(b'r'),
        0x00..=0x1f => Some(b'u'),
        _ => None,
    }
}

/// A mask whose lowest set bit is the high bit of the first byte of `word` (little-endian)
/// that needs an escape (below 0x20, `"` or `\\`); zero when none does. The classic SWAR
/// tests: a borrow only runs upwards from a byte that matched, so the lowest bit is exact.
fn escape_mask(word: u64) -> u64 {
    const ONES: u64 = 0x0101_0101_0101_0101;
    const HIGHS: u64 = 0x8080_8080_8080_8080;
    let zero_byte = |x: u64| x.wrapping_sub(ONES) & !x & HIGHS;
    let below_space = word.wrapping_sub(ONES * 0x20) & !word & HIGHS;
    below_space
        | zero_byte(word ^ (ONES * u64::from(b'"')))
        | zero_byte(word ^ (ONES * u64::from(b'\\')))
}

fn string(out: &mut Vec<u8>, value: &str) {
    const HEX: &[u8; 16] = b"0123456789abcdef";
    out.push(b'"');
    let bytes = value.as_bytes();
    let mut run = 0;
    let mut i = 0;
    while i < bytes.len() {
        // Long raw server messages are scanned a word at a time, up to the next escape.
        if let Some(word) = bytes.get(i..i + 8) {
            let mut eight = [0u8; 8];
            eight.copy_from_slice(word);
            let mask = escape_mask(u64::from_le_bytes(eight));
            if mask == 0 {
                i += 8;
                continue;
            }
            i += (mask.trailing_zeros() / 8) as usize;
        }
        let byte = bytes[i];
        i += 1;
        let Some(escape) = escape_of(byte) else {
            continue;
        };
        out.extend_from_slice(bytes.get(run..i - 1).unwrap_or_default());
        run = i;
        if escape == b'u' {
            out.extend_from_slice(&[
                b'\\',
                b'u',
                b'0',
                b'0',
                HEX[usize::from(byte >> 4)],
                HEX[usize::from(byte & 0xf)],
            ]);
        } else {
            out.extend_from_slice(&[b'\\', escape]);
        }
    }
    out.extend_from_slice(bytes.get(run..).unwrap_or_default());
    out.push(b'"');
}

fn vec2(out: &mut Vec<u8>, v: Vec2) {
    out.extend_from_slice(b"{\"x\":");
    float(out, v.x);
    out.extend_from_slice(b",\"y\":");
    float(out, v.y);
    out.push(b'}');
}

fn player(out: &mut Vec<u8>, p: &PlayerState) {
    out.extend_from_slice(b"{\"side\":");
    string(out, p.side.as_str());
    out.extend_from_slice(b",\"unum\":");
    uint(out, u64::from(p.unum));
    out.extend_from_slice(if p.goalie {
        b",\"goalie\":true,\"pos_m\":"
    } else {
        b",\"goalie\":false,\"pos_m\":"
    });
    vec2(out, p.pos_m);
    out.extend_from_slice(b",\"vel_m_per_cycle\":");
    vec2(out, p.vel_m_per_cycle);
    out.extend_from_slice(b",\"body_dir_deg\":");
    float(out, p.body_dir_deg);
    out.extend_from_slice(b",\"neck_dir_deg\":");
    float(out, p.neck_dir_deg);
    out.extend_from_slice(b",\"stamina\":");
    float(out, p.stamina);
    out.push(b'}');
}

/// Appends `/world`'s message.
pub(crate) fn world(out: &mut Vec<u8>, w: &WorldState) {
    out.extend_from_slice(b"{\"cycle\":");
    uint(out, u64::from(w.cycle));
    out.extend_from_slice(b",\"play_mode\":");
    string(out, &w.play_mode);
    out.extend_from_slice(b",\"score_left\":");
    uint(out, u64::from(w.score_left));
    out.extend_from_slice(b",\"score_right\":");
    uint(out, u64::from(w.score_right));
    out.extend_from_slice(b",\"ball\":{\"pos_m\":");
    vec2(out, w.ball.pos_m);
    out.extend_from_slice(b",\"vel_m_per_cycle\":");
    vec2(out, w.ball.vel_m_per_cycle);
    out.extend_from_slice(b"},\"players\":[");
    for (i, p) in w.players.iter().enumerate() {
        if i > 0 {
            out.push(b',');
        }
        player(out, p);
    }
    out.extend_from_slice(b"]}");
}

fn number_map(out: &mut Vec<u8>, map: &BTreeMap<String, f64>) {
    out.push(b'{');
    for (i, (name, value)) in map.iter().enumerate() {
        if i > 0 {
            out.push(b',');
        }
        string(out, name);
        out.push(b':');
        float(out, *value);
    }
    out.push(b'}');
}

/// Appends `/percept`'s message.
pub(crate) fn percept(out: &mut Vec<u8>, p: &Percept) {
    out.extend_from_slice(b"{\"cycle\":");
    uint(out, u64::from(p.cycle));
    out.extend_from_slice(b",\"messages\":[");
    for (i, m) in p.messages.iter().enumerate() {
        if i > 0 {
            out.push(b',');
        }
        string(out, m);
    }
    out.extend_from_slice(b"],\"attributes\":");
    number_map(out, &p.attributes);
    out.extend_from_slice(b",\"memory\":");
    number_map(out, &p.memory);
    out.push(b'}');
}

/// Appends `/action`'s message.
pub(crate) fn action(out: &mut Vec<u8>, a: &Action) {
    out.extend_from_slice(b"{\"cycle\":");
    uint(out, u64::from(a.cycle));
    out.extend_from_slice(b",\"label\":");
    string(out, a.label.as_str());
    out.extend_from_slice(b",\"command\":");
    string(out, &a.command);
    out.push(b'}');
}

/// Appends `/rule`'s message.
pub(crate) fn rule(out: &mut Vec<u8>, r: &RuleFired) {
    out.extend_from_slice(b"{\"cycle\":");
    uint(out, u64::from(r.cycle));
    out.extend_from_slice(b",\"rule_set_version\":");
    uint(out, u64::from(r.rule_set_version.0));
    out.extend_from_slice(b",\"rule_index\":");
    uint(out, u64::from(r.rule_index));
    out.extend_from_slice(b",\"rule_text\":");
    string(out, &r.rule_text);
    out.push(b'}');
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schema::{ActionLabel, BallState, Side};
    use crate::RuleSetVersion;
    use proptest::prelude::*;

    fn check_same<T: serde::Serialize>(value: &T, write: fn(&mut Vec<u8>, &T)) {
        let mut ours = b"prefix".to_vec();
        write(&mut ours, value);
        let theirs = serde_json::to_vec(value).unwrap_or_default();
        assert_eq!(
            String::from_utf8_lossy(&ours[6..]),
            String::from_utf8_lossy(&theirs)
        );
    }

    fn any_float() -> impl Strategy<Value = f64> {
        prop_oneof![
            any::<f64>(),
            -60.0f64..60.0,
            Just(0.0),
            Just(-0.0),
            Just(1e-300),
            Just(f64::NAN),
            Just(f64::INFINITY),
        ]
    }

    fn any_text() -> impl Strategy<Value = String> {
        prop_oneof![
            any::<String>(),
            "[ -~\\t\\n\\r\\x00-\\x1f\"\\\\é⚽]{0,80}",
            Just("(see 12 ((f c) 14.7 -56 0 0) ((b) 3.3 10))".to_string()),
        ]
    }

    fn any_vec2() -> impl Strategy<Value = Vec2> {
        (any_float(), any_float()).prop_map(|(x, y)| Vec2 { x, y })
    }

    fn any_world() -> impl Strategy<Value = WorldState> {
        let player = (
            any::<bool>(),
            any::<u8>(),
            any::<bool>(),
            any_vec2(),
            any_vec2(),
            any_float(),
            any_float(),
            any_float(),
        )
            .prop_map(|(right, unum, goalie, pos_m, vel, body, neck, stamina)| {
                PlayerState {
                    side: if right { Side::Right } else { Side::Left },
                    unum,
                    goalie,
                    pos_m,
                    vel_m_per_cycle: vel,
                    body_dir_deg: body,
                    neck_dir_deg: neck,
                    stamina,
                }
            });
        (
            any::<u32>(),
            any_text(),
            any::<u32>(),
            any::<u32>(),
            any_vec2(),
            any_vec2(),
            proptest::collection::vec(player, 0..13),
        )
            .prop_map(|(cycle, play_mode, l, r, pos_m, vel, players)| WorldState {
                cycle,
                play_mode,
                score_left: l,
                score_right: r,
                ball: BallState {
                    pos_m,
                    vel_m_per_cycle: vel,
                },
                players,
            })
    }

    fn any_map() -> impl Strategy<Value = BTreeMap<String, f64>> {
        proptest::collection::btree_map(any_text(), any_float(), 0..18)
    }

    proptest! {
        #[test]
        fn prop_world_is_serde_json(w in any_world()) {
            check_same(&w, world);
        }

        #[test]
        fn prop_percept_is_serde_json(
            cycle in any::<u32>(),
            messages in proptest::collection::vec(any_text(), 0..4),
            attributes in any_map(),
            memory in any_map(),
        ) {
            check_same(&Percept { cycle, messages, attributes, memory }, percept);
        }

        #[test]
        fn prop_action_and_rule_are_serde_json(
            cycle in any::<u32>(),
            label in 0usize..7,
            command in any_text(),
            version in any::<u32>(),
            index in any::<u32>(),
            text in any_text(),
        ) {
            let label = [ActionLabel::None].into_iter().chain(ActionLabel::CLASSES).nth(label);
            let label = label.unwrap_or(ActionLabel::None);
            check_same(&Action { cycle, label, command }, action);
            check_same(
                &RuleFired {
                    cycle,
                    rule_set_version: RuleSetVersion(version),
                    rule_index: index,
                    rule_text: text,
                },
                rule,
            );
        }
    }
}
