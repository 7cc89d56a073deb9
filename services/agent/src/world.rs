//! The controlled player's world model, built only from what it receives (`sense_body` every
//! cycle, `see` when the server sends one): self-localisation from the visible landmarks, the
//! latest sight of ball, opponents and the opponent goal, and a memory of where each object was
//! last seen. It produces the [`Percept`] a policy decides on.
//!
//! Localisation: every named landmark of a see gives a point `r_i = polar(dist_i, dir_i)` in
//! the head frame and its known global position `f_i`. The pose (position `p`, head direction
//! `θ`) minimising `Σ w_i |f_i - (p + R(θ) r_i)|²` has a closed form (2D weighted Procrustes):
//! `θ = atan2(Σ w r'×f', Σ w r'·f')` over centred points, `p = f̄ - R(θ) r̄`. Both the
//! distance quantisation (~0.5 % for landmarks) and the 1° direction rounding give errors
//! proportional to the distance, so `w_i = 1 / dist_i²`. The body direction is `θ - neck`.
//! With a single landmark the head direction is carried over from dead reckoning. Between sees
//! the pose is dead-reckoned from `sense_body` (speed and its direction) and the turns sent.

use crate::geometry::Vec2Ext;

use crate::action::{ActionContext, Command};
use crate::attributes::{Attributes, MEM_AGE_NEVER};
use crate::geometry::{norm_deg, rel_dir_from_server, AttackFrame, Side, Vec2};
use crate::sense::{BodySense, SeenKind, Sight};

/// Who the controlled player is and the constants of its player type.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldConfig {
    /// The side the player plays on (fixes the attack frame and the opponent goal).
    pub side: Side,
    /// Its own team name, to tell teammates from opponents. Players seen without a team name
    /// (only v<18 hides it, beyond 40 m) count as opponents: in the paper's scenarios the
    /// controlled player has no teammates.
    pub team_name: String,
    /// Inertia moment of the player type (type 0: 5.0).
    pub inertia_moment: f64,
    /// Velocity decay of the player type (type 0: 0.4).
    pub player_decay: f64,
}

impl WorldConfig {
    /// A default-type (type 0) player of `team_name` on `side`.
    pub fn new(side: Side, team_name: impl Into<String>) -> Self {
        Self {
            side,
            team_name: team_name.into(),
            inertia_moment: 5.0,
            player_decay: 0.4,
        }
    }
}

/// What a policy decides on: one cycle's attributes and the state the actions need.
#[derive(Debug, Clone, PartialEq)]
pub struct Percept {
    /// The server cycle.
    pub cycle: u32,
    /// Table 2 attributes and memory attributes.
    pub attributes: Attributes,
    /// True when a `see` arrived this cycle.
    pub saw_this_cycle: bool,
    /// True once the player has localised at least once.
    pub localised: bool,
    /// What [`crate::action::to_command`] needs.
    pub action_context: ActionContext,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Rel {
    dist_m: f64,
    /// Relative to the head, server sense (positive right).
    dir_server_deg: f64,
    pos_server: Vec2,
}

#[derive(Debug, Clone, Default, PartialEq)]
struct LatestSight {
    cycle: u32,
    ball: Option<Rel>,
    goal: Option<Rel>,
    opponents: Vec<Rel>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Memory {
    unum: Option<u8>,
    pos_server: Vec2,
    seen_cycle: u32,
}

/// Opponents not seen for this many cycles are forgotten.
const OPPONENT_MEMORY_CYCLES: u32 = 600;
/// An anonymous sighting within this distance of a remembered opponent is taken to be it.
const OPPONENT_MATCH_M: f64 = 4.0;

/// The agent's belief about itself and the field.
#[derive(Debug, Clone)]
pub struct WorldModel {
    cfg: WorldConfig,
    frame: AttackFrame,
    attacked_goal: Side,
    cycle: u32,
    pos_server: Vec2,
    body_server_deg: f64,
    neck_deg: f64,
    speed_per_cycle: f64,
    stamina: f64,
    /// Own velocity after decay (server frame), from the latest sense_body.
    vel_server: Vec2,
    localised: bool,
    pending_turn_deg: f64,
    latest: Option<LatestSight>,
    ball_mem: Option<Memory>,
    opponent_mem: Vec<Memory>,
}

impl WorldModel {
    /// An empty model: nothing seen yet, pose unknown.
    pub fn new(cfg: WorldConfig) -> Self {
        let frame = AttackFrame::new(cfg.side);
        Self {
            attacked_goal: cfg.side.opponent(),
            cfg,
            frame,
            cycle: 0,
            pos_server: Vec2::default(),
            body_server_deg: 0.0,
            neck_deg: 0.0,
            speed_per_cycle: 0.0,
            stamina: 0.0,
            vel_server: Vec2::default(),
            localised: false,
            pending_turn_deg: 0.0,
            latest: None,
            ball_mem: None,
            opponent_mem: Vec::new(),
        }
    }

    /// The configuration the model was built with.
    pub fn config(&self) -> &WorldConfig {
        &self.cfg
    }

    /// Forgets everything (a new episode, or the trainer moved the player).
    pub fn reset(&mut self) {
        *self = WorldModel::new(self.cfg.clone());
    }

    /// Estimated own position, server frame, metres.
    pub fn pos_server(&self) -> Vec2 {
        self.pos_server
    }

    /// Estimated own body direction, server frame, degrees.
    pub fn body_server_deg(&self) -> f64 {
        self.body_server_deg
    }

    /// True once a see with landmarks has fixed the pose.
    pub fn localised(&self) -> bool {
        self.localised
    }

    /// Tells the model which command was sent after the latest update, so that dead
    /// reckoning can account for the turn before the next see.
    pub fn note_command(&mut self, command: Option<&Command>) {
        self.pending_turn_deg = match command {
            Some(Command::Turn { moment_deg }) => {
                moment_deg.clamp(-180.0, 180.0)
                    / (1.0 + self.cfg.inertia_moment * self.speed_per_cycle)
            }
            _ => 0.0,
        };
    }

    /// Takes one cycle's messages: `sense_body` (every cycle) and the `see` of the same cycle
    /// if one arrived.
    pub fn update(&mut self, body: &BodySense, sight: Option<&Sight>) {
        if self.localised {
            self.body_server_deg = norm_deg(self.body_server_deg + self.pending_turn_deg);
            // sense_body's speed is after decay; the step moved the player by the pre-decay
            // velocity, along the reported direction relative to the (new) head.
            let head = self.body_server_deg + body.head_angle_deg;
            let vel = Vec2::polar_deg(body.speed_per_cycle, head + body.speed_dir_deg);
            // After a collision the reported velocity is the reversed tenth of the real one
            // (rcssserver §5.5) and says nothing about the step: assume the player moved as
            // in the previous step.
            let moved = if body.collided {
                self.vel_server * (1.0 / self.cfg.player_decay)
            } else {
                vel * (1.0 / self.cfg.player_decay)
            };
            self.pos_server += moved;
            self.vel_server = vel;
        }
        self.pending_turn_deg = 0.0;
        self.cycle = body.time;
        self.neck_deg = body.head_angle_deg;
        self.speed_per_cycle = body.speed_per_cycle;
        self.stamina = body.stamina;
        if let Some(sight) = sight {
            self.take_sight(sight);
        }
    }

    fn localise(&mut self, sight: &Sight) {
        // One allocation per sight (pushing into an empty vector grew it four times).
        let mut pts: Vec<(Vec2, Vec2, f64)> = Vec::with_capacity(sight.objects.len());
        for o in &sight.objects {
            let (SeenKind::Landmark { pos_server, .. }, Some(d)) = (&o.kind, o.dist_m) else {
                continue;
            };
            // Variance of a landmark's relative position: ~1 % of the distance (log
            // quantisation and 1° direction rounding) plus the final 0.1 m rounding.
            pts.push((
                Vec2::polar_deg(d, o.dir_deg),
                *pos_server,
                1.0 / (d * d + 25.0),
            ));
        }
        match pts.len() {
            0 => {}
            1 => {
                if self.localised {
                    let (r, f, _) = pts[0];
                    let head = self.body_server_deg + self.neck_deg;
                    self.pos_server = f - r.rotated_deg(head);
                }
            }
            _ => {
                let w_sum: f64 = pts.iter().map(|p| p.2).sum();
                let rc = pts.iter().fold(Vec2::default(), |a, p| a + p.0 * p.2) * (1.0 / w_sum);
                let fc = pts.iter().fold(Vec2::default(), |a, p| a + p.1 * p.2) * (1.0 / w_sum);
                let (mut s_dot, mut s_cross) = (0.0, 0.0);
                for (r, f, w) in &pts {
                    let (r, f) = (*r - rc, *f - fc);
                    s_dot += w * r.dot(f);
                    s_cross += w * r.cross(f);
                }
                let head = s_cross.atan2(s_dot).to_degrees();
                self.pos_server = fc - rc.rotated_deg(head);
                self.body_server_deg = norm_deg(head - self.neck_deg);
                self.localised = true;
            }
        }
    }

    fn take_sight(&mut self, sight: &Sight) {
        self.localise(sight);
        let head = self.body_server_deg + self.neck_deg;
        let at = |d: f64, dir: f64| Rel {
            dist_m: d,
            dir_server_deg: dir,
            pos_server: self.pos_server + Vec2::polar_deg(d, head + dir),
        };
        let mut latest = LatestSight {
            cycle: self.cycle,
            ..LatestSight::default()
        };
        let mut sighted_opponents: Vec<(Option<u8>, Rel)> = Vec::new();
        for o in &sight.objects {
            let Some(d) = o.dist_m else { continue };
            match &o.kind {
                SeenKind::Ball => latest.ball = Some(at(d, o.dir_deg)),
                SeenKind::Landmark {
                    goal: Some(owner), ..
                } if *owner == self.attacked_goal => latest.goal = Some(at(d, o.dir_deg)),
                SeenKind::Player { team, unum, .. }
                    if team.as_deref() != Some(self.cfg.team_name.as_str()) =>
                {
                    let rel = at(d, o.dir_deg);
                    latest.opponents.push(rel);
                    sighted_opponents.push((*unum, rel));
                }
                _ => {}
            }
        }
        latest
            .opponents
            .sort_by(|a, b| a.dist_m.total_cmp(&b.dist_m));
        if let Some(b) = latest.ball {
            self.ball_mem = Some(Memory {
                unum: None,
                pos_server: b.pos_server,
                seen_cycle: self.cycle,
            });
        }
        self.remember_opponents(&sighted_opponents);
        self.latest = Some(latest);
    }

    fn remember_opponents(&mut self, sighted: &[(Option<u8>, Rel)]) {
        let cycle = self.cycle;
        let mut updated = vec![false; self.opponent_mem.len()];
        for (unum, rel) in sighted {
            let by_unum =
                unum.and_then(|u| self.opponent_mem.iter().position(|m| m.unum == Some(u)));
            let slot = by_unum.or_else(|| {
                self.opponent_mem
                    .iter()
                    .enumerate()
                    .filter(|(i, m)| {
                        !updated.get(*i).copied().unwrap_or(true)
                            && (unum.is_none() || m.unum.is_none())
                            && m.pos_server.norm_dist(rel.pos_server) < OPPONENT_MATCH_M
                    })
                    .min_by(|a, b| {
                        a.1.pos_server
                            .norm_dist(rel.pos_server)
                            .total_cmp(&b.1.pos_server.norm_dist(rel.pos_server))
                    })
                    .map(|(i, _)| i)
            });
            let mem = Memory {
                unum: unum.or_else(|| slot.and_then(|i| self.opponent_mem[i].unum)),
                pos_server: rel.pos_server,
                seen_cycle: cycle,
            };
            match slot {
                Some(i) => {
                    self.opponent_mem[i] = mem;
                    updated[i] = true;
                }
                None => {
                    self.opponent_mem.push(mem);
                    updated.push(true);
                }
            }
        }
        self.opponent_mem
            .retain(|m| cycle.saturating_sub(m.seen_cycle) <= OPPONENT_MEMORY_CYCLES);
    }

    /// (distance, attack-sense relative angle) of a global point from the current pose.
    fn relative(&self, p: Vec2) -> (f64, f64) {
        let head = self.body_server_deg + self.neck_deg;
        let d = p - self.pos_server;
        (
            d.norm(),
            rel_dir_from_server(norm_deg(d.angle_deg() - head)),
        )
    }

    /// Raw values when seen this cycle, else re-derived from where it was seen.
    fn rel_now(&self, r: &Rel, fresh: bool) -> (f64, f64) {
        if fresh {
            (r.dist_m, rel_dir_from_server(r.dir_server_deg))
        } else {
            self.relative(r.pos_server)
        }
    }

    /// The percept of the current cycle.
    pub fn percept(&self) -> Percept {
        let mut a = Attributes::default();
        let me = self.frame.point_from_server(self.pos_server);
        a.x_m = me.x;
        a.y_m = me.y;
        let head = norm_deg(self.body_server_deg + self.neck_deg);
        a.angle_deg = self.frame.angle_from_server(head);
        let latest = self.latest.as_ref();
        let fresh = latest.is_some_and(|l| l.cycle == self.cycle);
        let mut saw_goal_dir = None;
        if let Some(l) = latest {
            if let Some(b) = &l.ball {
                (a.distance_ball_m, a.angle_ball_deg) = self.rel_now(b, fresh);
                a.valid_ball = 1.0;
            }
            if let Some(o) = l.opponents.first() {
                (a.distance_opposite1_m, a.angle_opposite1_deg) = self.rel_now(o, fresh);
                a.valid_opposite1 = 1.0;
            }
            if let Some(o) = l.opponents.get(1) {
                (a.distance_opposite2_m, a.angle_opposite2_deg) = self.rel_now(o, fresh);
                a.valid_opposite2 = 1.0;
            }
            if let Some(g) = &l.goal {
                (a.distance_opponent_goal_m, a.angle_opponent_goal_deg) = self.rel_now(g, fresh);
                a.valid_opponent_goal = 1.0;
                if fresh {
                    saw_goal_dir = Some(g.dir_server_deg);
                }
            }
        }
        let goal = crate::geometry::attacked_goal_server(self.cfg.side);
        // The goal does not move: a player who knows where it stands knows where the goal is
        // (the paper's view draws objects out of sight where they were seen), so an unseen
        // goal is placed from the self-localised pose; `Valid_Opponent_Goal` stays 0.
        if a.valid_opponent_goal == 0.0 && self.localised {
            (a.distance_opponent_goal_m, a.angle_opponent_goal_deg) = self.relative(goal);
        }
        a.mem_ball_age_cycles = MEM_AGE_NEVER;
        if let Some(m) = &self.ball_mem {
            let p = self.frame.point_from_server(m.pos_server);
            (a.mem_ball_x_m, a.mem_ball_y_m) = (p.x, p.y);
            a.mem_ball_age_cycles = age(self.cycle, m.seen_cycle);
            if a.valid_ball == 0.0 {
                (a.distance_ball_m, a.angle_ball_deg) = self.relative(m.pos_server);
            }
        }
        // Distances once per memory, not twice per comparison (the same stable order).
        let mut by_dist: Vec<(f64, &Memory)> = self
            .opponent_mem
            .iter()
            .map(|m| (m.pos_server.norm_dist(self.pos_server), m))
            .collect();
        by_dist.sort_by(|x, y| x.0.total_cmp(&y.0));
        let opps: Vec<&Memory> = by_dist.into_iter().map(|(_, m)| m).collect();
        a.mem_opposite1_age_cycles = MEM_AGE_NEVER;
        a.mem_opposite2_age_cycles = MEM_AGE_NEVER;
        if let Some(m) = opps.first() {
            let p = self.frame.point_from_server(m.pos_server);
            (a.mem_opposite1_x_m, a.mem_opposite1_y_m) = (p.x, p.y);
            a.mem_opposite1_age_cycles = age(self.cycle, m.seen_cycle);
        }
        if let Some(m) = opps.get(1) {
            let p = self.frame.point_from_server(m.pos_server);
            (a.mem_opposite2_x_m, a.mem_opposite2_y_m) = (p.x, p.y);
            a.mem_opposite2_age_cycles = age(self.cycle, m.seen_cycle);
        }
        a.stamina = self.stamina;
        let goal_dir_from_body_deg = match saw_goal_dir {
            Some(dir) => norm_deg(dir + self.neck_deg),
            None => norm_deg((goal - self.pos_server).angle_deg() - self.body_server_deg),
        };
        Percept {
            cycle: self.cycle,
            attributes: a,
            saw_this_cycle: fresh,
            localised: self.localised,
            action_context: ActionContext {
                speed_per_cycle: self.speed_per_cycle,
                inertia_moment: self.cfg.inertia_moment,
                neck_deg: self.neck_deg,
                goal_dir_from_body_deg,
            },
        }
    }
}

fn age(now: u32, seen: u32) -> f64 {
    f64::from(now.saturating_sub(seen)).min(MEM_AGE_NEVER)
}
