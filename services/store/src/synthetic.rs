//! Synthetic one-against-four sessions for tests, demonstrations and benchmarks.
//!
//! Not real play and not the simulator: a seeded toy world with crude kinematics whose only
//! job is to produce records shaped like real ones (raw `see`/`sense_body` text of the real
//! size, the 14 Table 2 attributes, memory attributes, ground truth, rules). Sessions made from
//! it are always of kind `synthetic`.

use crate::schema::{
    Action, ActionLabel, BallState, CycleRecord, Outcome, Percept, PlayEvent, PlayEventKind,
    PlayerState, RuleFired, Side, Vec2, WorldState,
};
use crate::{EpisodeSummary, RuleSetVersion};
use std::collections::BTreeMap;
use std::fmt::Write as _;

pub use touchline_schema::TABLE2_ATTRIBUTES;

/// Half the normal view cone of rcssserver (view width 90°), degrees.
const HALF_VIEW_DEG: f64 = 45.0;
/// Cycles after which a synthetic trial times out.
const TRIAL_CYCLES: u32 = 300;
/// Flags whose polar coordinates fill the synthetic `see` message (a real one shows ~30).
const FLAGS: [(&str, f64, f64); 28] = [
    ("f c", 0.0, 0.0),
    ("f c t", 0.0, -34.0),
    ("f c b", 0.0, 34.0),
    ("f r t", 52.5, -34.0),
    ("f r b", 52.5, 34.0),
    ("f g r b", 52.5, 7.01),
    ("g r", 52.5, 0.0),
    ("f g r t", 52.5, -7.01),
    ("f p r b", 36.0, 20.16),
    ("f p r c", 36.0, 0.0),
    ("f p r t", 36.0, -20.16),
    ("f t r 10", 10.0, -39.0),
    ("f t r 20", 20.0, -39.0),
    ("f t r 30", 30.0, -39.0),
    ("f t r 40", 40.0, -39.0),
    ("f t r 50", 50.0, -39.0),
    ("f b 0", 0.0, 39.0),
    ("f b r 10", 10.0, 39.0),
    ("f b r 20", 20.0, 39.0),
    ("f b r 30", 30.0, 39.0),
    ("f b r 40", 40.0, 39.0),
    ("f b r 50", 50.0, 39.0),
    ("f r 0", 57.5, 0.0),
    ("f r t 10", 57.5, -10.0),
    ("f r t 20", 57.5, -20.0),
    ("f r t 30", 57.5, -30.0),
    ("f r b 10", 57.5, 10.0),
    ("f r b 20", 57.5, 20.0),
];

/// The synthetic policy's rules, as PART would print them (the first reads a memory attribute).
const RULES: [(&str, ActionLabel); 6] = [
    ("Cycles_Since_Ball_Seen > 0: turn10", ActionLabel::Turn10),
    (
        "Distance_Ball <= 0.7 AND Valid_Opponent_Goal > 0: kick99",
        ActionLabel::Kick99,
    ),
    ("Distance_Ball <= 0.7: kick60", ActionLabel::Kick60),
    ("Angle_Ball > 10: turn10", ActionLabel::Turn10),
    ("Angle_Ball <= -10: turnminus10", ActionLabel::TurnMinus10),
    ("Distance_Ball > 5: dash99", ActionLabel::Dash99),
];
/// The default rule (index 6) when none of [`RULES`] matches.
const DEFAULT_RULE: &str = ": dash60";

/// splitmix64: a tiny, well-mixed seeded generator (Steele, Lea & Flood 2014).
#[derive(Debug, Clone)]
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * unit
    }
}

fn normalize_deg(mut a: f64) -> f64 {
    while a > 180.0 {
        a -= 360.0;
    }
    while a <= -180.0 {
        a += 360.0;
    }
    a
}

/// Rounds as rcssserver's quantised `see` values look (one decimal).
fn round1(v: f64) -> f64 {
    (v * 10.0).round() / 10.0
}

/// A seeded synthetic one-against-four session: call [`SyntheticSession::next_cycle`] for
/// every cycle, and end an episode whenever [`SyntheticSession::episode_over`] says so.
#[derive(Debug, Clone)]
pub struct SyntheticSession {
    rng: SplitMix64,
    cycle: u32,
    episode_cycles: u32,
    world: WorldState,
    last_ball_seen: Option<(f64, f64)>,
    cycles_since_ball_seen: f64,
    last_label: ActionLabel,
    pending_over: Option<EpisodeSummary>,
    events: Vec<PlayEvent>,
}

impl SyntheticSession {
    /// A session whose every value follows from `seed`.
    pub fn new(seed: u64) -> SyntheticSession {
        let mut session = SyntheticSession {
            rng: SplitMix64(seed),
            cycle: 0,
            episode_cycles: 0,
            world: WorldState {
                cycle: 0,
                play_mode: "play_on".into(),
                score_left: 0,
                score_right: 0,
                ball: BallState::default(),
                players: Vec::new(),
            },
            last_ball_seen: None,
            cycles_since_ball_seen: 0.0,
            last_label: ActionLabel::None,
            pending_over: None,
            events: Vec::new(),
        };
        session.reset_trial();
        session
    }

    fn reset_trial(&mut self) {
        let rng = &mut self.rng;
        let mut players = vec![PlayerState {
            side: Side::Left,
            unum: 1,
            goalie: false,
            pos_m: Vec2 {
                x: rng.range(-10.0, 10.0),
                y: rng.range(-20.0, 20.0),
            },
            vel_m_per_cycle: Vec2::default(),
            body_dir_deg: rng.range(-180.0, 180.0),
            neck_dir_deg: 0.0,
            stamina: 8000.0,
        }];
        for unum in 1..=4u8 {
            let (x_lo, x_hi) = if unum == 1 {
                (48.0, 51.0)
            } else {
                (15.0, 40.0)
            };
            players.push(PlayerState {
                side: Side::Right,
                unum,
                goalie: unum == 1,
                pos_m: Vec2 {
                    x: rng.range(x_lo, x_hi),
                    y: rng.range(-15.0, 15.0),
                },
                vel_m_per_cycle: Vec2::default(),
                body_dir_deg: 180.0,
                neck_dir_deg: 0.0,
                stamina: 8000.0,
            });
        }
        self.world.ball = BallState {
            pos_m: Vec2 {
                x: rng.range(0.0, 20.0),
                y: rng.range(-15.0, 15.0),
            },
            vel_m_per_cycle: Vec2::default(),
        };
        self.world.players = players;
        self.episode_cycles = 0;
        self.events.push(PlayEvent {
            cycle: self.cycle,
            kind: PlayEventKind::PlayMode,
            text: "play_on".into(),
        });
    }

    /// Set after the last [`SyntheticSession::next_cycle`] finished an episode; taking it
    /// clears it.
    pub fn episode_over(&mut self) -> Option<EpisodeSummary> {
        self.pending_over.take()
    }

    /// Polar coordinates (distance m, angle deg relative to the agent's view line) of a point.
    fn polar(&self, to: Vec2) -> (f64, f64) {
        let me = &self.world.players[0];
        let (dx, dy) = (to.x - me.pos_m.x, to.y - me.pos_m.y);
        let dist = (dx * dx + dy * dy).sqrt();
        let dir = dy.atan2(dx).to_degrees();
        (dist, normalize_deg(dir - me.body_dir_deg - me.neck_dir_deg))
    }

    fn percept(&mut self) -> Percept {
        let me = self.world.players[0].clone();
        let cycle = self.cycle;
        let mut see = String::with_capacity(1024);
        let _ = write!(see, "(see {cycle}");
        for (name, x, y) in FLAGS {
            let (d, a) = self.polar(Vec2 { x, y });
            if a.abs() <= HALF_VIEW_DEG {
                let _ = write!(see, " (({name}) {} {})", round1(d), a.round());
            }
        }
        let (ball_d, ball_a) = self.polar(self.world.ball.pos_m);
        let ball_seen = ball_a.abs() <= HALF_VIEW_DEG;
        if ball_seen {
            let _ = write!(see, " ((b) {} {} 0 0)", round1(ball_d), ball_a.round());
            self.last_ball_seen = Some((ball_d, ball_a));
            self.cycles_since_ball_seen = 0.0;
        } else {
            self.cycles_since_ball_seen += 1.0;
        }
        let mut opponents: Vec<(f64, f64, bool)> = Vec::new();
        for p in &self.world.players[1..] {
            let (d, a) = self.polar(p.pos_m);
            let seen = a.abs() <= HALF_VIEW_DEG;
            if seen {
                let goalie = if p.goalie { " goalie" } else { "" };
                let _ = write!(
                    see,
                    " ((p \"opponents\" {}{goalie}) {} {} 0 0 180 0)",
                    p.unum,
                    round1(d),
                    a.round()
                );
            }
            opponents.push((d, a, seen));
        }
        see.push(')');
        opponents.sort_by(|a, b| a.0.total_cmp(&b.0));
        let speed = (me.vel_m_per_cycle.x.hypot(me.vel_m_per_cycle.y) * 100.0).round() / 100.0;
        let sense_body = format!(
            "(sense_body {cycle} (view_mode high normal) (stamina {} 1 130600) (speed {speed} 0) \
             (head_angle 0) (kick 0) (dash 0) (turn 0) (say 0) (turn_neck 0) (catch 0) (move 0) \
             (change_view 0) (change_focus 0) (arm (movable 0) (expires 0) (target 0 0) \
             (count 0)) (focus (target none) (count 0)) (tackle (expires 0) (count 0)) \
             (collision none) (foul (charged 0) (card none)) (focus_point 0 0))",
            me.stamina.round()
        );
        let (goal_d, goal_a) = self.polar(Vec2 { x: 52.5, y: 0.0 });
        let goal_seen = goal_a.abs() <= HALF_VIEW_DEG;
        let mut attributes = BTreeMap::new();
        let mut put = |name: &str, v: f64| {
            attributes.insert(name.to_string(), v);
        };
        put("X", (me.pos_m.x * 100.0).round() / 100.0);
        put("Y", (me.pos_m.y * 100.0).round() / 100.0);
        put("Angle", round1(me.body_dir_deg));
        let (bd, ba) = if ball_seen {
            (round1(ball_d), ball_a.round())
        } else {
            self.last_ball_seen
                .map_or((0.0, 0.0), |(d, a)| (round1(d), a.round()))
        };
        put("Angle_Ball", ba);
        put("Distance_Ball", bd);
        for (suffix, rank) in [("1", 0usize), ("2", 1)] {
            let (d, a, seen) = opponents.get(rank).copied().unwrap_or((0.0, 0.0, false));
            let (d, a) = if seen {
                (round1(d), a.round())
            } else {
                (0.0, 0.0)
            };
            put(&format!("Distance_Opposite{suffix}"), d);
            put(&format!("Angle_Opposite{suffix}"), a);
            put(
                &format!("Valid_Opposite{suffix}"),
                f64::from(u8::from(seen)),
            );
        }
        let (gd, ga) = if goal_seen {
            (round1(goal_d), goal_a.round())
        } else {
            (0.0, 0.0)
        };
        put("Angle_Opponent_goal", ga);
        put("Distance_Opponent_Goal", gd);
        put("Valid_Opponent_Goal", f64::from(u8::from(goal_seen)));
        let mut memory = BTreeMap::new();
        memory.insert(
            "Cycles_Since_Ball_Seen".to_string(),
            self.cycles_since_ball_seen,
        );
        memory.insert(
            "Last_Action_Kick".to_string(),
            f64::from(u8::from(matches!(
                self.last_label,
                ActionLabel::Kick60 | ActionLabel::Kick99
            ))),
        );
        Percept {
            cycle,
            messages: vec![see, sense_body],
            attributes,
            memory,
        }
    }

    fn choose(percept: &Percept) -> (usize, ActionLabel) {
        let get = |n: &str| percept.attributes.get(n).copied().unwrap_or(0.0);
        let unseen = percept
            .memory
            .get("Cycles_Since_Ball_Seen")
            .copied()
            .unwrap_or(0.0);
        let (dist, angle, goal) = (
            get("Distance_Ball"),
            get("Angle_Ball"),
            get("Valid_Opponent_Goal"),
        );
        let fires = [
            unseen > 0.0,
            dist <= 0.7 && goal > 0.0,
            dist <= 0.7,
            angle > 10.0,
            angle <= -10.0,
            dist > 5.0,
        ];
        match fires.iter().position(|f| *f) {
            Some(i) => (i, RULES[i].1),
            None => (RULES.len(), ActionLabel::Dash60),
        }
    }

    fn step(&mut self, label: ActionLabel) {
        let goal = Vec2 { x: 52.5, y: 0.0 };
        let me = &mut self.world.players[0];
        let body_rad = me.body_dir_deg.to_radians();
        match label {
            ActionLabel::Turn10 => me.body_dir_deg = normalize_deg(me.body_dir_deg + 10.0),
            ActionLabel::TurnMinus10 => me.body_dir_deg = normalize_deg(me.body_dir_deg - 10.0),
            ActionLabel::Dash60 | ActionLabel::Dash99 => {
                let power = if label == ActionLabel::Dash60 {
                    60.0
                } else {
                    99.0
                };
                // rcssserver: accel = power × dash_power_rate (0.006), speed capped near 1.05.
                me.vel_m_per_cycle.x += power * 0.006 * body_rad.cos();
                me.vel_m_per_cycle.y += power * 0.006 * body_rad.sin();
                me.stamina = (me.stamina - power).max(0.0);
            }
            ActionLabel::Kick60 | ActionLabel::Kick99 => {
                let ball = &mut self.world.ball;
                let dir = if label == ActionLabel::Kick99 {
                    (goal.y - ball.pos_m.y).atan2(goal.x - ball.pos_m.x)
                } else {
                    body_rad
                };
                let speed = if label == ActionLabel::Kick99 {
                    2.5
                } else {
                    1.6
                };
                ball.vel_m_per_cycle = Vec2 {
                    x: speed * dir.cos(),
                    y: speed * dir.sin(),
                };
            }
            ActionLabel::None => {}
        }
        me.stamina = (me.stamina + 45.0).min(8000.0);
        // Decays of rcssserver's defaults: player_decay 0.4, ball_decay 0.94.
        let ball = &mut self.world.ball;
        for p in &mut self.world.players {
            p.pos_m.x += p.vel_m_per_cycle.x;
            p.pos_m.y += p.vel_m_per_cycle.y;
            p.vel_m_per_cycle.x *= 0.4;
            p.vel_m_per_cycle.y *= 0.4;
        }
        ball.pos_m.x += ball.vel_m_per_cycle.x;
        ball.pos_m.y += ball.vel_m_per_cycle.y;
        ball.vel_m_per_cycle.x *= 0.94;
        ball.vel_m_per_cycle.y *= 0.94;
        let ball_pos = ball.pos_m;
        for p in &mut self.world.players[1..] {
            let (dx, dy) = (ball_pos.x - p.pos_m.x, ball_pos.y - p.pos_m.y);
            let d = dx.hypot(dy).max(1e-9);
            let pace = if p.goalie { 0.05 } else { 0.12 };
            p.vel_m_per_cycle = Vec2 {
                x: pace * dx / d,
                y: pace * dy / d,
            };
            p.body_dir_deg = dy.atan2(dx).to_degrees();
        }
    }

    /// The next cycle's record (ground truth before the action, percept, action, rule, events).
    pub fn next_cycle(&mut self) -> CycleRecord {
        self.world.cycle = self.cycle;
        let percept = self.percept();
        let (rule_index, label) = Self::choose(&percept);
        let rule_text = RULES
            .get(rule_index)
            .map_or(DEFAULT_RULE, |r| r.0)
            .to_string();
        let command = match label {
            ActionLabel::Kick60 => "(kick 60 0)".to_string(),
            ActionLabel::Kick99 => format!(
                "(kick 99 {})",
                percept
                    .attributes
                    .get("Angle_Opponent_goal")
                    .copied()
                    .unwrap_or(0.0)
            ),
            ActionLabel::Dash60 => "(dash 60)".to_string(),
            ActionLabel::Dash99 => "(dash 99)".to_string(),
            ActionLabel::Turn10 => "(turn 10)".to_string(),
            ActionLabel::TurnMinus10 => "(turn -10)".to_string(),
            ActionLabel::None => String::new(),
        };
        let record = CycleRecord {
            cycle: self.cycle,
            world: Some(self.world.clone()),
            action: Action {
                cycle: self.cycle,
                label,
                command,
            },
            rule: Some(RuleFired {
                cycle: self.cycle,
                rule_set_version: RuleSetVersion(0),
                rule_index: rule_index as u32,
                rule_text,
            }),
            percept,
            events: std::mem::take(&mut self.events),
        };
        self.last_label = label;
        self.step(label);
        self.cycle += 1;
        self.episode_cycles += 1;
        let ball = self.world.ball.pos_m;
        let outcome = if ball.x > 52.5 && ball.y.abs() < 7.01 {
            self.world.score_left += 1;
            Some((Outcome::Goal, 1))
        } else if ball.x.abs() > 52.5 || ball.y.abs() > 34.0 {
            Some((Outcome::BallLost, 0))
        } else if self.episode_cycles >= TRIAL_CYCLES {
            Some((Outcome::Timeout, 0))
        } else {
            None
        };
        if let Some((outcome, goals_for)) = outcome {
            self.pending_over = Some(EpisodeSummary {
                outcome,
                goals_for,
                goals_against: 0,
            });
            self.reset_trial();
        }
        record
    }
}

/// How [`record_synthetic`] records.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticRun {
    /// Seed of the generator (and the session's seed).
    pub seed: u64,
    /// Cycles to record; `None` records until the process is stopped.
    pub cycles: Option<u64>,
    /// Scenario name of the session.
    pub scenario: String,
    /// Tags of the session.
    pub tags: Vec<String>,
    /// Also flush every this many cycles (besides the recorder's once a second).
    pub flush_every_cycles: Option<u64>,
    /// Recorder settings.
    pub recorder: crate::RecorderConfig,
}

impl SyntheticRun {
    /// `cycles` cycles from `seed`, scenario `synthetic-1v4`, default recorder settings.
    pub fn new(seed: u64, cycles: Option<u64>) -> SyntheticRun {
        SyntheticRun {
            seed,
            cycles,
            scenario: "synthetic-1v4".into(),
            tags: Vec::new(),
            flush_every_cycles: None,
            recorder: crate::RecorderConfig::default(),
        }
    }
}

/// Records one synthetic session of kind `synthetic` (policy `synthetic-rules`), ending an
/// episode at every synthetic trial's end and a last one (timeout) at the end.
/// `on_flush(cycles)` is called after every flush made because of `flush_every_cycles`.
pub fn record_synthetic(
    store: &crate::blocking::Store,
    run: &SyntheticRun,
    mut on_flush: impl FnMut(u64),
) -> Result<crate::SessionRow, crate::StoreError> {
    let mut meta = crate::SessionMeta::new(
        crate::schema::SessionKind::Synthetic,
        run.scenario.clone(),
        run.seed,
    );
    meta.policy = Some("synthetic-rules".into());
    meta.rule_set_version = Some(RuleSetVersion(0));
    meta.tags = run.tags.clone();
    let mut recorder = store.begin_session_with(meta, run.recorder.clone())?;
    let mut session = SyntheticSession::new(run.seed);
    let mut recorded = 0u64;
    let mut in_episode = false;
    while run.cycles.is_none_or(|n| recorded < n) {
        let record = session.next_cycle();
        recorder.record_cycle(&record)?;
        recorded += 1;
        in_episode = true;
        if let Some(summary) = session.episode_over() {
            recorder.end_episode(summary)?;
            in_episode = false;
        }
        if run
            .flush_every_cycles
            .is_some_and(|k| k > 0 && recorded.is_multiple_of(k))
        {
            recorder.flush()?;
            on_flush(recorded);
        }
    }
    if in_episode {
        recorder.end_episode(EpisodeSummary {
            outcome: Outcome::Timeout,
            goals_for: 0,
            goals_against: 0,
        })?;
    }
    recorder.finish(None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_records() {
        let mut a = SyntheticSession::new(7);
        let mut b = SyntheticSession::new(7);
        for _ in 0..50 {
            assert_eq!(a.next_cycle(), b.next_cycle());
        }
        let mut c = SyntheticSession::new(8);
        assert_ne!(SyntheticSession::new(7).next_cycle(), c.next_cycle());
    }

    #[test]
    fn percept_has_the_table2_attributes() {
        let record = SyntheticSession::new(1).next_cycle();
        let names: Vec<&str> = record
            .percept
            .attributes
            .keys()
            .map(String::as_str)
            .collect();
        let mut expected: Vec<&str> = TABLE2_ATTRIBUTES.to_vec();
        expected.sort();
        assert_eq!(names, expected);
        assert_eq!(record.percept.messages.len(), 2);
    }
}
