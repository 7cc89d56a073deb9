//! Scripted cycle streams with hand-computed flaw windows: each detector's window, its
//! rule counts, thresholds, and what ends a stretch.

use std::collections::BTreeMap;
use touchline_agent::action::Action;
use touchline_agent::geometry::Vec2;
use touchline_flaws::{
    CycleInput, Flaw, FlawConfig, FlawKind, LiveDetectors, RuleCount, RuleRef, Truth,
};

/// One scripted cycle.
#[derive(Clone)]
pub struct Step {
    pub cycle: u32,
    pub play_on: bool,
    pub action: Action,
    pub rule: Option<u32>,
    pub pos: (f64, f64),
    pub ball_dist_m: f64,
    pub near_m: Option<f64>,
    pub attrs: BTreeMap<String, f64>,
}

/// A step at cycle `cycle` doing `action`, alone, ball 5 m away, percept `Angle = 0`.
pub fn step(cycle: u32, action: Action) -> Step {
    Step {
        cycle,
        play_on: true,
        action,
        rule: None,
        pos: (0.0, 0.0),
        ball_dist_m: 5.0,
        near_m: None,
        attrs: BTreeMap::from([("Angle".to_string(), 0.0), ("X".to_string(), 0.0)]),
    }
}

pub fn rule(version: u32, index: u32, fired: u32) -> RuleCount {
    RuleCount {
        rule: RuleRef {
            rule_set_version: version,
            rule_index: index,
        },
        fired,
    }
}

fn input(s: &Step) -> CycleInput<'_> {
    CycleInput {
        cycle: s.cycle,
        play_on: s.play_on,
        action: s.action,
        rule: s.rule.map(|i| RuleRef {
            rule_set_version: 1,
            rule_index: i,
        }),
        truth: Some(Truth {
            self_pos_m: Vec2::new(s.pos.0, s.pos.1),
            ball_dist_m: s.ball_dist_m,
            nearest_player_dist_m: s.near_m,
        }),
        percept: &s.attrs,
    }
}

/// Every flaw of the stream, pushed cycle by cycle then finished.
pub fn detect(config: &FlawConfig, steps: &[Step]) -> Vec<Flaw> {
    let mut d = LiveDetectors::new(config.clone());
    let mut out = Vec::new();
    for s in steps {
        out.extend(d.push(&input(s)));
    }
    out.extend(d.finish());
    out
}

fn windows(flaws: &[Flaw]) -> Vec<(FlawKind, u32, u32)> {
    flaws
        .iter()
        .map(|f| (f.kind, f.first_cycle, f.last_cycle))
        .collect()
}

fn check(steps: &[Step], expected: &[(FlawKind, u32, u32)]) -> Vec<Flaw> {
    let flaws = detect(&FlawConfig::default(), steps);
    assert_eq!(windows(&flaws), expected, "{flaws:#?}");
    flaws
}

/// `n` cycles from `first` doing `action`, with `f` adjusting each step.
fn run(first: u32, n: u32, action: Action, f: impl Fn(u32, &mut Step)) -> Vec<Step> {
    (first..first + n)
        .map(|c| {
            let mut s = step(c, action);
            f(c, &mut s);
            s
        })
        .collect()
}

fn set_angle(s: &mut Step, angle: f64) {
    s.attrs.insert("Angle".into(), angle);
}

#[test]
fn kick_forever_window_and_rules() {
    // Dashing towards the ball (percept changes), then 7 kicks at a ball 5 m away over an
    // unchanging percept, rule 2 five times then rule 3, then a dash.
    let mut steps = run(0, 3, Action::Dash99, |c, s| set_angle(s, f64::from(c)));
    steps.extend(run(3, 7, Action::Kick60, |c, s| {
        s.rule = Some(if c < 8 { 2 } else { 3 })
    }));
    steps.extend(run(10, 2, Action::Dash99, |c, s| {
        set_angle(s, f64::from(c))
    }));
    let flaws = check(&steps, &[(FlawKind::KickForever, 3, 9)]);
    assert_eq!(flaws[0].rules, vec![rule(1, 2, 5), rule(1, 3, 2)]);
}

#[test]
fn kick_forever_needs_the_threshold_and_an_unkickable_ball() {
    let four = run(0, 4, Action::Kick99, |_, _| {});
    check(&four, &[]);
    // Five kicks, but at cycle 2 the ball is kickable (1.0 m <= 1.085 m): two stretches of
    // two, none long enough.
    let broken = run(0, 5, Action::Kick99, |c, s| {
        if c == 2 {
            s.ball_dist_m = 1.0;
        }
    });
    check(&broken, &[]);
    let five = run(0, 5, Action::Kick99, |_, _| {});
    check(&five, &[(FlawKind::KickForever, 0, 4)]);
}

#[test]
fn detection_fires_when_the_threshold_is_crossed() {
    let steps = run(0, 8, Action::Kick60, |_, _| {});
    let mut d = LiveDetectors::new(FlawConfig::default());
    let mut crossed = Vec::new();
    for s in &steps {
        assert!(d.push(&input(s)).is_empty());
        crossed.extend(
            d.detected()
                .iter()
                .map(|x| (x.kind, x.first_cycle, x.cycle)),
        );
    }
    assert_eq!(crossed, vec![(FlawKind::KickForever, 0, 4)]);
    assert_eq!(windows(&d.finish()), vec![(FlawKind::KickForever, 0, 7)]);
}

#[test]
fn turn_cycle_is_a_full_net_circle_from_first_to_last_turn() {
    // 36 turns of 10° = 360° at cycles 5..=40 with an idle cycle (22) inside and two idle
    // cycles after; the window runs from the first to the last turn and counts the idle
    // cycle's rule, not the trailing ones'.
    let mut steps = run(0, 5, Action::Dash99, |c, s| set_angle(s, f64::from(c)));
    let mut c = 5;
    let mut turns = 0;
    while turns < 36 {
        let mut s = step(c, Action::Turn10);
        set_angle(&mut s, f64::from(c * 10));
        s.rule = Some(4);
        if c == 22 {
            s.action = Action::None;
            s.rule = Some(9);
        } else {
            turns += 1;
        }
        steps.push(s);
        c += 1;
    }
    assert_eq!(c, 42);
    steps.extend(run(42, 2, Action::None, |_, s| s.rule = Some(9)));
    let flaws = check(&steps, &[(FlawKind::TurnCycle, 5, 41)]);
    assert_eq!(flaws[0].rules, vec![rule(1, 4, 36), rule(1, 9, 1)]);

    // 35 turns are not a circle; nor is any amount of left-right dithering.
    check(
        &run(0, 35, Action::Turn10, |c, s| set_angle(s, f64::from(c))),
        &[],
    );
    let dither = run(0, 100, Action::Turn10, |c, s| {
        if c % 2 == 1 {
            s.action = Action::TurnMinus10;
        }
        set_angle(s, f64::from(c % 2));
    });
    check(&dither, &[]);
    // Right turns count as well as left ones.
    check(
        &run(0, 40, Action::TurnMinus10, |c, s| {
            set_angle(s, f64::from(c))
        }),
        &[(FlawKind::TurnCycle, 0, 39)],
    );
}

#[test]
fn turn_cycle_ends_when_the_player_is_carried_away() {
    // Pushed 0.1 m a cycle: beyond 2 m from the start after 21 cycles, so no stretch ever
    // accumulates 36 turns.
    let carried = run(0, 60, Action::Turn10, |c, s| {
        s.pos = (0.1 * f64::from(c), 0.0);
        set_angle(s, f64::from(c));
    });
    check(&carried, &[]);
}

#[test]
fn collision_stuck_window() {
    // Running free for 3 cycles, then 12 dashes in contact (0.6 m) while jittering 0.05 m,
    // then the contact ends.
    let mut steps = run(0, 3, Action::Dash99, |c, s| {
        s.pos = (f64::from(c), 0.0);
        set_angle(s, f64::from(c));
    });
    steps.extend(run(3, 12, Action::Dash60, |c, s| {
        s.pos = (3.0 + 0.05 * f64::from(c % 2), 0.0);
        s.near_m = Some(0.6);
        s.rule = Some(7);
        set_angle(s, f64::from(c % 2));
    }));
    steps.extend(run(15, 3, Action::Dash99, |c, s| {
        s.pos = (f64::from(c), 0.0);
        set_angle(s, f64::from(c));
    }));
    let flaws = check(&steps, &[(FlawKind::CollisionStuck, 3, 14)]);
    assert_eq!(flaws[0].rules, vec![rule(1, 7, 12)]);

    // Sliding along the opponent at 0.1 m a cycle: more than 0.5 m from the anchor every 6
    // cycles, so no stretch reaches 10.
    let sliding = run(0, 40, Action::Dash99, |c, s| {
        s.pos = (0.1 * f64::from(c), 0.0);
        s.near_m = Some(0.6);
        set_angle(s, f64::from(c));
    });
    check(&sliding, &[]);
    // Nine cycles are not enough; 0.9 m apart is not contact.
    check(
        &run(0, 9, Action::Dash99, |c, s| {
            s.near_m = Some(0.6);
            set_angle(s, f64::from(c));
        }),
        &[],
    );
    check(
        &run(0, 30, Action::Dash99, |c, s| {
            s.near_m = Some(0.9);
            set_angle(s, f64::from(c));
        }),
        &[],
    );
}

#[test]
fn no_effect_window_and_what_changes_the_percept() {
    // Twelve dashes over an unchanging percept (not in contact), then the percept changes.
    let mut steps = run(0, 12, Action::Dash99, |_, s| s.rule = Some(1));
    steps.extend(run(12, 3, Action::Dash99, |c, s| {
        set_angle(s, f64::from(c))
    }));
    let flaws = check(&steps, &[(FlawKind::NoEffect, 0, 11)]);
    assert_eq!(flaws[0].rules, vec![rule(1, 1, 12)]);

    // A change below the tolerance (0.05) is no change; one of 0.1 (the see quantum) is.
    let small = run(0, 10, Action::Dash60, |c, s| {
        set_angle(s, 0.01 * f64::from(c % 2))
    });
    check(&small, &[(FlawKind::NoEffect, 0, 9)]);
    let quantum = run(0, 10, Action::Dash60, |c, s| {
        set_angle(s, 0.1 * f64::from(c % 2))
    });
    check(&quantum, &[]);
    // An attribute outside the compared set (Mem_Ball_Age grows every cycle) does not count.
    let aging = run(0, 10, Action::Dash60, |c, s| {
        s.attrs.insert("Mem_Ball_Age".into(), f64::from(c));
    });
    check(&aging, &[(FlawKind::NoEffect, 0, 9)]);
    // Idling is not repeating an action.
    check(&run(0, 50, Action::None, |_, _| {}), &[]);
    // Alternating actions over the same percept are not the same action repeated.
    let alternating = run(0, 20, Action::Dash60, |c, s| {
        if c % 2 == 1 {
            s.action = Action::Dash99;
        }
    });
    check(&alternating, &[]);
}

#[test]
fn gaps_and_stopped_play_end_every_stretch() {
    // Kicks at cycles 0..=3 and 10..=13: the gap splits them into two short stretches.
    let mut steps = run(0, 4, Action::Kick60, |_, _| {});
    steps.extend(run(10, 4, Action::Kick60, |_, _| {}));
    check(&steps, &[]);
    // Cycle 4 is not play_on.
    let stopped = run(0, 9, Action::Kick60, |c, s| s.play_on = c != 4);
    check(&stopped, &[]);
    // finish() between two halves of a stretch splits it too.
    let mut d = LiveDetectors::new(FlawConfig::default());
    for s in &run(0, 4, Action::Kick60, |_, _| {}) {
        d.push(&input(s));
    }
    assert!(d.finish().is_empty());
    for s in &run(4, 4, Action::Kick60, |_, _| {}) {
        d.push(&input(s));
    }
    assert!(d.finish().is_empty());
}

#[test]
fn thresholds_come_from_the_config() {
    let steps = run(0, 8, Action::Kick60, |_, _| {});
    let strict = FlawConfig {
        kick_min_cycles: 9,
        ..FlawConfig::default()
    };
    assert!(detect(&strict, &steps).is_empty());
    let loose = FlawConfig {
        kick_min_cycles: 2,
        ..FlawConfig::default()
    };
    assert_eq!(
        windows(&detect(&loose, &steps)),
        vec![(FlawKind::KickForever, 0, 7)]
    );
}
