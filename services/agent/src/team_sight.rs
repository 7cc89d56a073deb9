//! A team's picture of the field from its own players' senses: one [`WorldModel`] per player
//! fed with that player's `sense_body` and `see`, and the ball and the opponents those players
//! saw, assembled into the [`FieldTruth`] estimate a [`crate::team::TeamPolicy`] decides on.
//! It lets the scenarios' opponents play on a server that sends no full state (a competition's
//! configuration), at the price of what the players' eyes miss.
//!
//! What the team policies read, and where it comes from here:
//! - each own player's position and body direction: its self-localisation (the landmarks it
//!   saw, dead-reckoned between sees); its velocity: `sense_body`'s speed and direction; its
//!   neck angle and stamina: `sense_body`. A player not localised yet is left out (the
//!   policies give no command to a player they do not see in the truth).
//! - the ball: the freshest sighting among the players, the closest of the freshest (the
//!   error of a seen position grows with the distance, and a player's own sighting of a ball
//!   at its feet is exact relative to its own pose, which is what a kick needs). Its velocity:
//!   from the sighting's `dist_chg`/`dir_chg` (rcssserver's `calcVel` inverted) when sent,
//!   else from the previous estimate's position; with no sighting the last estimate is moved
//!   on with the ball's decay.
//! - the opponents (shot targets, free passing lanes, who touched the ball last): every
//!   player seen who is not a teammate, matched across sightings by uniform number or
//!   nearness, kept for a while where last seen.

use crate::action::Command;
use crate::geometry::{norm_deg, Side, Vec2, Vec2Ext};
use crate::sense::{BodySense, SeenKind, SeenObject, Sight};
use crate::team::{FieldTruth, PlayerTruth};
use crate::world::{WorldConfig, WorldModel};

/// One player of the team, as the estimator knows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SightPlayer {
    /// Its uniform number.
    pub unum: u8,
    /// True for the goalie.
    pub goalie: bool,
}

/// Who the team is and the constants the estimate moves things on with.
#[derive(Debug, Clone, PartialEq)]
pub struct TeamSightConfig {
    /// The side the team plays.
    pub side: Side,
    /// Its team name, to tell teammates from opponents in a `see`.
    pub team_name: String,
    /// Its players.
    pub players: Vec<SightPlayer>,
    /// `ball_decay` (rcssserver's default 0.94).
    pub ball_decay: f64,
    /// An opponent not seen for this many cycles is forgotten.
    pub opponent_memory_cycles: u32,
}

impl TeamSightConfig {
    /// The team `team_name` on `side` with `players`, rcssserver's default ball decay, and
    /// opponents remembered for 50 cycles (5 s: long enough to keep the striker while the
    /// players look elsewhere, short enough that a stale spot does not block a pass for long).
    pub fn new(side: Side, team_name: impl Into<String>, players: Vec<SightPlayer>) -> Self {
        Self {
            side,
            team_name: team_name.into(),
            players,
            ball_decay: touchline_sim::ServerParams::default().ball_decay,
            opponent_memory_cycles: 50,
        }
    }
}

/// The team's estimate of the ball.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallEstimate {
    /// The cycle the estimate describes.
    pub time: u32,
    /// Position, server frame, metres.
    pub pos_server: Vec2,
    /// Velocity after decay, server frame, metres per cycle.
    pub vel_server: Vec2,
    /// The cycle of the sighting it comes from.
    pub seen_time: u32,
    /// Who saw it then.
    pub seen_by: u8,
    /// From how far, metres.
    pub seen_dist_m: f64,
}

/// One sighting of the ball, in server coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
struct BallSighting {
    time: u32,
    by: u8,
    dist_m: f64,
    pos_server: Vec2,
    vel_server: Option<Vec2>,
}

/// One opponent the team remembers.
#[derive(Debug, Clone, Copy, PartialEq)]
struct OpponentEstimate {
    unum: Option<u8>,
    goalie: bool,
    pos_server: Vec2,
    body_server_deg: f64,
    seen_time: u32,
}

/// One sighting of an opponent, in server coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
struct OpponentSighting {
    unum: Option<u8>,
    goalie: bool,
    pos_server: Vec2,
    body_server_deg: Option<f64>,
}

/// An anonymous sighting within this distance of a remembered opponent is taken to be it.
const OPPONENT_MATCH_M: f64 = 4.0;
/// A `(P)` felt this close to a teammate's own estimate is that teammate.
const TEAMMATE_MATCH_M: f64 = 1.5;
/// The ball's velocity is taken from two positions at most this many cycles apart (further
/// apart, a kick in between is likely and the difference says little).
const VEL_FROM_POSITIONS_MAX_CYCLES: u32 = 3;

#[derive(Debug, Clone)]
struct Mate {
    player: SightPlayer,
    model: WorldModel,
    /// The latest `sense_body` not yet taken into the model.
    pending_body: Option<BodySense>,
    /// The latest `see` not yet taken into the model.
    pending_sight: Option<Sight>,
    /// The latest `sense_body` taken.
    body: Option<BodySense>,
    /// Own velocity after decay, server frame, from that `sense_body`.
    vel_server: Vec2,
}

/// The team's estimate of the field from its players' own messages.
#[derive(Debug, Clone)]
pub struct TeamSight {
    cfg: TeamSightConfig,
    mates: Vec<Mate>,
    ball: Option<BallEstimate>,
    opponents: Vec<OpponentEstimate>,
    time: u32,
}

impl TeamSight {
    /// Nothing seen yet: no player localised, no ball.
    pub fn new(cfg: TeamSightConfig) -> Self {
        let mates = cfg
            .players
            .iter()
            .map(|p| Mate {
                player: *p,
                model: WorldModel::new(WorldConfig::new(cfg.side, cfg.team_name.clone())),
                pending_body: None,
                pending_sight: None,
                body: None,
                vel_server: Vec2::default(),
            })
            .collect();
        Self {
            cfg,
            mates,
            ball: None,
            opponents: Vec::new(),
            time: 0,
        }
    }

    /// Player `unum`'s `sense_body`; one of another number is ignored.
    pub fn sense_body(&mut self, unum: u8, body: BodySense) {
        if let Some(m) = self.mate_mut(unum) {
            m.pending_body = Some(body);
        }
    }

    /// Player `unum`'s `see`; one of another number is ignored.
    pub fn see(&mut self, unum: u8, sight: Sight) {
        if let Some(m) = self.mate_mut(unum) {
            m.pending_sight = Some(sight);
        }
    }

    /// The commands sent after the latest [`TeamSight::estimate`], so that each player's
    /// dead reckoning accounts for its turn before its next see.
    pub fn note_commands(&mut self, commands: &[(u8, Command)]) {
        for m in &mut self.mates {
            let c = commands
                .iter()
                .find(|(u, _)| *u == m.player.unum)
                .map(|(_, c)| c);
            m.model.note_command(c);
        }
    }

    /// True once player `unum` has localised from a see.
    pub fn localised(&self, unum: u8) -> bool {
        self.mates
            .iter()
            .any(|m| m.player.unum == unum && m.model.localised())
    }

    /// The latest ball estimate, once any player has seen the ball.
    pub fn ball(&self) -> Option<&BallEstimate> {
        self.ball.as_ref()
    }

    /// Takes in the messages received since the last call and returns the field as the team
    /// sees it now.
    pub fn estimate(&mut self) -> FieldTruth {
        let mut balls = Vec::new();
        let mut seen_opponents = Vec::new();
        for k in 0..self.mates.len() {
            self.take_messages(k, &mut balls, &mut seen_opponents);
        }
        self.time = self
            .mates
            .iter()
            .filter_map(|m| m.body.as_ref().map(|b| b.time))
            .max()
            .unwrap_or(self.time);
        self.update_ball(&balls);
        self.update_opponents(&seen_opponents);
        self.truth()
    }

    fn mate_mut(&mut self, unum: u8) -> Option<&mut Mate> {
        self.mates.iter_mut().find(|m| m.player.unum == unum)
    }

    /// Feeds mate `k`'s pending messages to its model and collects what it saw.
    fn take_messages(
        &mut self,
        k: usize,
        balls: &mut Vec<BallSighting>,
        seen_opponents: &mut Vec<OpponentSighting>,
    ) {
        let Some(m) = self.mates.get_mut(k) else {
            return;
        };
        let Some(body) = m.pending_body.take() else {
            return;
        };
        // A see of this cycle, or of the one before (v15 in synch mode sends some after the
        // cycle's think): older ones describe a field that has moved on.
        let sight = m
            .pending_sight
            .take()
            .filter(|s| s.time <= body.time && s.time + 1 >= body.time);
        m.model.update(&body, sight.as_ref());
        let head_deg = m.model.body_server_deg() + body.head_angle_deg;
        m.vel_server = Vec2::polar_deg(body.speed_per_cycle, head_deg + body.speed_dir_deg);
        m.body = Some(body);
        let (Some(sight), true) = (sight, m.model.localised()) else {
            return;
        };
        let eye = Eye {
            pos_server: m.model.pos_server(),
            head_deg,
            vel_server: m.vel_server,
        };
        let by = m.player.unum;
        for o in &sight.objects {
            let Some(dist_m) = o.dist_m else { continue };
            match &o.kind {
                SeenKind::Ball => balls.push(BallSighting {
                    time: sight.time,
                    by,
                    dist_m,
                    pos_server: eye.point(dist_m, o.dir_deg),
                    vel_server: eye.velocity(o, dist_m),
                }),
                SeenKind::Player { team, unum, goalie }
                    if team.as_deref() != Some(self.cfg.team_name.as_str()) =>
                {
                    seen_opponents.push(OpponentSighting {
                        unum: if team.is_some() { *unum } else { None },
                        goalie: *goalie,
                        pos_server: eye.point(dist_m, o.dir_deg),
                        body_server_deg: o.body_dir_deg.map(|b| norm_deg(eye.head_deg + b)),
                    });
                }
                _ => {}
            }
        }
    }

    fn update_ball(&mut self, sightings: &[BallSighting]) {
        let best = sightings.iter().min_by(|a, b| {
            b.time
                .cmp(&a.time)
                .then(a.dist_m.total_cmp(&b.dist_m))
                .then(a.by.cmp(&b.by))
        });
        let decay = self.cfg.ball_decay;
        // A late see (v15's after the think) may be older than what another player saw since.
        let best = best.filter(|s| self.ball.is_none_or(|p| s.time >= p.seen_time));
        let mut est = match (best, self.ball) {
            (Some(s), prev) => {
                let vel = s.vel_server.unwrap_or_else(|| match prev {
                    Some(p)
                        if p.seen_time < s.time
                            && s.time - p.seen_time <= VEL_FROM_POSITIONS_MAX_CYCLES =>
                    {
                        // The ball moved `v (1 + d + .. + d^(n-1))` in n cycles from a
                        // velocity `v` after decay at the earlier sighting; it is `v d^n` now.
                        let n = s.time - p.seen_time;
                        let travel: f64 = (0..n).map(|i| decay.powi(i as i32)).sum();
                        let v0 = (s.pos_server - p.pos_server) * (1.0 / travel);
                        v0 * decay.powi(n as i32)
                    }
                    _ => Vec2::default(),
                });
                BallEstimate {
                    time: s.time,
                    pos_server: s.pos_server,
                    vel_server: vel,
                    seen_time: s.time,
                    seen_by: s.by,
                    seen_dist_m: s.dist_m,
                }
            }
            (None, Some(prev)) => prev,
            (None, None) => return,
        };
        // Moved on to now: the sighting may be a cycle old, the estimate many.
        while est.time < self.time {
            est.pos_server += est.vel_server;
            est.vel_server *= decay;
            est.time += 1;
        }
        self.ball = Some(est);
    }

    fn update_opponents(&mut self, sightings: &[OpponentSighting]) {
        let time = self.time;
        let mates: Vec<Vec2> = self
            .mates
            .iter()
            .filter(|m| m.model.localised())
            .map(|m| m.model.pos_server())
            .collect();
        let mut updated = vec![false; self.opponents.len()];
        for s in sightings {
            // An unnamed `(P)` near a teammate's own estimate is that teammate.
            if s.unum.is_none()
                && mates
                    .iter()
                    .any(|p| p.norm_dist(s.pos_server) < TEAMMATE_MATCH_M)
            {
                continue;
            }
            let by_unum = s
                .unum
                .and_then(|u| self.opponents.iter().position(|o| o.unum == Some(u)));
            let slot = by_unum.or_else(|| {
                self.opponents
                    .iter()
                    .enumerate()
                    .filter(|(i, o)| {
                        !updated.get(*i).copied().unwrap_or(true)
                            && (s.unum.is_none() || o.unum.is_none())
                            && o.pos_server.norm_dist(s.pos_server) < OPPONENT_MATCH_M
                    })
                    .min_by(|a, b| {
                        a.1.pos_server
                            .norm_dist(s.pos_server)
                            .total_cmp(&b.1.pos_server.norm_dist(s.pos_server))
                    })
                    .map(|(i, _)| i)
            });
            let old = slot.and_then(|i| self.opponents.get(i).copied());
            let est = OpponentEstimate {
                unum: s.unum.or(old.and_then(|o| o.unum)),
                goalie: s.goalie || old.is_some_and(|o| o.goalie),
                pos_server: s.pos_server,
                body_server_deg: s
                    .body_server_deg
                    .or(old.map(|o| o.body_server_deg))
                    .unwrap_or(0.0),
                seen_time: time,
            };
            match slot {
                Some(i) => {
                    self.opponents[i] = est;
                    updated[i] = true;
                }
                None => {
                    self.opponents.push(est);
                    updated.push(true);
                }
            }
        }
        let keep = self.cfg.opponent_memory_cycles;
        self.opponents
            .retain(|o| time.saturating_sub(o.seen_time) <= keep);
    }

    fn truth(&self) -> FieldTruth {
        let (ball_pos, ball_vel) = self.ball.map_or((Vec2::default(), Vec2::default()), |b| {
            (b.pos_server, b.vel_server)
        });
        let own = self
            .mates
            .iter()
            .filter(|m| m.model.localised())
            .filter_map(|m| {
                let body = m.body.as_ref()?;
                Some(PlayerTruth {
                    side: self.cfg.side,
                    unum: m.player.unum,
                    goalie: m.player.goalie,
                    pos: m.model.pos_server(),
                    vel: m.vel_server,
                    body_deg: m.model.body_server_deg(),
                    neck_deg: body.head_angle_deg,
                    stamina: body.stamina,
                })
            });
        let opponents = self.opponents.iter().map(|o| PlayerTruth {
            side: self.cfg.side.opponent(),
            // Unknown numbers are 0, which no player has.
            unum: o.unum.unwrap_or(0),
            goalie: o.goalie,
            pos: o.pos_server,
            vel: Vec2::default(),
            body_deg: o.body_server_deg,
            neck_deg: 0.0,
            stamina: 0.0,
        });
        FieldTruth {
            time: self.time,
            ball_pos,
            ball_vel,
            players: own.chain(opponents).collect(),
        }
    }
}

/// The observer of a sighting: where it stands, where its head points, how it moves.
struct Eye {
    pos_server: Vec2,
    head_deg: f64,
    vel_server: Vec2,
}

impl Eye {
    /// The point seen at `dist_m` along `dir_deg` (relative to the head, server sense).
    fn point(&self, dist_m: f64, dir_deg: f64) -> Vec2 {
        self.pos_server + Vec2::polar_deg(dist_m, self.head_deg + dir_deg)
    }

    /// The seen object's velocity from its `dist_chg`/`dir_chg`, when sent: rcssserver's
    /// `calcVel` gives the relative velocity's radial part as `dist_chg` and its tangential
    /// part over the distance, in degrees, as `dir_chg`; the observer's own velocity added
    /// back gives the object's.
    fn velocity(&self, o: &SeenObject, dist_m: f64) -> Option<Vec2> {
        let (dist_chg, dir_chg_deg) = (o.dist_chg?, o.dir_chg_deg?);
        let dir = self.head_deg + o.dir_deg;
        let radial = Vec2::polar_deg(dist_chg, dir);
        let tangential = Vec2::polar_deg(dir_chg_deg.to_radians() * dist_m, dir + 90.0);
        Some(radial + tangential + self.vel_server)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEAM: &str = "Opponents";

    fn sight_player(unum: u8) -> SightPlayer {
        SightPlayer {
            unum,
            goalie: unum == 1,
        }
    }

    fn team(players: &[u8]) -> TeamSight {
        TeamSight::new(TeamSightConfig::new(
            Side::Right,
            TEAM,
            players.iter().map(|u| sight_player(*u)).collect(),
        ))
    }

    fn body(time: u32, neck_deg: f64) -> BodySense {
        BodySense {
            time,
            head_angle_deg: neck_deg,
            stamina: 7000.0,
            ..BodySense::default()
        }
    }

    fn object(kind: SeenKind, from: Vec2, head_deg: f64, at: Vec2) -> SeenObject {
        let rel = at - from;
        SeenObject {
            kind,
            dist_m: Some(rel.norm()),
            dir_deg: norm_deg(rel.angle_deg() - head_deg),
            dist_chg: None,
            dir_chg_deg: None,
            body_dir_deg: None,
            head_dir_deg: None,
        }
    }

    /// What a player at `pos` with its head along `head_deg` sees of three landmarks, exact
    /// (no quantisation), plus `extra`.
    fn sight(time: u32, pos: Vec2, head_deg: f64, extra: Vec<SeenObject>) -> Sight {
        let landmarks = [
            Vec2::new(52.5, 0.0),
            Vec2::new(0.0, -34.0),
            Vec2::new(0.0, 34.0),
        ];
        let mut objects: Vec<SeenObject> = landmarks
            .iter()
            .map(|f| {
                object(
                    SeenKind::Landmark {
                        pos_server: *f,
                        goal: None,
                    },
                    pos,
                    head_deg,
                    *f,
                )
            })
            .collect();
        objects.extend(extra);
        Sight { time, objects }
    }

    fn check_close(what: &str, got: Vec2, want: Vec2, tol_m: f64) {
        assert!(
            got.norm_dist(want) < tol_m,
            "{what}: got {got:?}, want {want:?}"
        );
    }

    fn check_ball_seen_from(pos: Vec2, body_deg: f64, neck_deg: f64, ball: Vec2) {
        let mut t = team(&[2]);
        let head = body_deg + neck_deg;
        let seen = object(SeenKind::Ball, pos, head, ball);
        t.sense_body(2, body(5, neck_deg));
        t.see(2, sight(5, pos, head, vec![seen]));
        let truth = t.estimate();
        let me = truth.player(Side::Right, 2).expect("localised");
        check_close("own position", me.pos, pos, 1e-6);
        assert!((norm_deg(me.body_deg - body_deg)).abs() < 1e-6, "{me:?}");
        assert_eq!(me.neck_deg, neck_deg);
        assert_eq!(me.stamina, 7000.0);
        check_close("ball", truth.ball_pos, ball, 1e-6);
        assert_eq!(truth.ball_vel, Vec2::default());
        assert_eq!(truth.time, 5);
    }

    #[test]
    fn a_ball_seen_from_a_known_pose_is_placed_in_server_coordinates() {
        check_ball_seen_from(Vec2::new(30.0, 10.0), 180.0, 0.0, Vec2::new(20.0, 12.0));
        check_ball_seen_from(Vec2::new(-10.0, -5.0), 30.0, -45.0, Vec2::new(-3.0, -9.0));
        check_ball_seen_from(Vec2::new(45.0, 0.0), -90.0, 60.0, Vec2::new(45.5, 0.5));
    }

    #[test]
    fn the_ball_velocity_comes_from_dist_chg_and_dir_chg() {
        let mut t = team(&[3]);
        let (pos, body_deg) = (Vec2::new(20.0, 5.0), 150.0);
        let ball = Vec2::new(12.0, 9.0);
        let ball_vel = Vec2::new(-0.8, 0.3);
        // The player itself moves at 0.2 m/cycle along its body (speed dir 0 from the head).
        let own_vel = Vec2::polar_deg(0.2, body_deg);
        // rcssserver's calcVel, unquantised.
        let rel = ball - pos;
        let dist = rel.norm();
        let (ex, ey) = (rel.x / dist, rel.y / dist);
        let (vx, vy) = (ball_vel.x - own_vel.x, ball_vel.y - own_vel.y);
        let mut seen = object(SeenKind::Ball, pos, body_deg, ball);
        seen.dist_chg = Some(vx * ex + vy * ey);
        seen.dir_chg_deg = Some(((vy * ex - vx * ey) / dist).to_degrees());
        let mut b = body(8, 0.0);
        b.speed_per_cycle = 0.2;
        t.sense_body(3, b);
        t.see(3, sight(8, pos, body_deg, vec![seen]));
        let truth = t.estimate();
        check_close("ball velocity", truth.ball_vel, ball_vel, 1e-9);
        let me = truth.player(Side::Right, 3).expect("localised");
        check_close("own velocity", me.vel, own_vel, 1e-9);
    }

    #[test]
    fn an_unseen_ball_moves_on_with_its_decay() {
        let mut t = team(&[2]);
        let pos = Vec2::new(30.0, 0.0);
        let ball = Vec2::new(25.0, 0.0);
        // Seen at cycle 10 without a velocity, then at 11 one metre further: 1 m/cycle before
        // decay, 0.94 after.
        t.sense_body(2, body(10, 0.0));
        t.see(
            2,
            sight(
                10,
                pos,
                180.0,
                vec![object(SeenKind::Ball, pos, 180.0, ball)],
            ),
        );
        t.estimate();
        let ball_11 = Vec2::new(24.0, 0.0);
        t.sense_body(2, body(11, 0.0));
        t.see(
            2,
            sight(
                11,
                pos,
                180.0,
                vec![object(SeenKind::Ball, pos, 180.0, ball_11)],
            ),
        );
        let truth = t.estimate();
        check_close("ball at 11", truth.ball_pos, ball_11, 1e-6);
        check_close(
            "velocity at 11",
            truth.ball_vel,
            Vec2::new(-0.94, 0.0),
            1e-6,
        );
        // Cycles 12 and 13 without a see: moved on twice.
        t.sense_body(2, body(12, 0.0));
        t.estimate();
        t.sense_body(2, body(13, 0.0));
        let truth = t.estimate();
        let want_x = 24.0 - 0.94 - 0.94 * 0.94;
        check_close("ball at 13", truth.ball_pos, Vec2::new(want_x, 0.0), 1e-6);
        check_close(
            "velocity at 13",
            truth.ball_vel,
            Vec2::new(-0.94 * 0.94 * 0.94, 0.0),
            1e-6,
        );
        let b = t.ball().expect("seen");
        assert_eq!((b.time, b.seen_time, b.seen_by), (13, 11, 2));
    }

    #[test]
    fn the_closest_of_the_freshest_sightings_places_the_ball() {
        let mut t = team(&[2, 3]);
        let ball = Vec2::new(10.0, 0.0);
        let (near, far) = (Vec2::new(12.0, 0.0), Vec2::new(30.0, 0.0));
        // Player 3 saw it close, but a cycle ago; player 2 sees it from far this cycle.
        t.sense_body(3, body(19, 0.0));
        t.see(
            3,
            sight(
                19,
                near,
                180.0,
                vec![object(SeenKind::Ball, near, 180.0, ball)],
            ),
        );
        t.estimate();
        let now = Vec2::new(9.5, 0.0);
        t.sense_body(2, body(20, 0.0));
        t.see(
            2,
            sight(
                20,
                far,
                180.0,
                vec![object(SeenKind::Ball, far, 180.0, now)],
            ),
        );
        t.sense_body(3, body(20, 0.0));
        let truth = t.estimate();
        check_close("ball", truth.ball_pos, now, 1e-6);
        assert_eq!(t.ball().map(|b| b.seen_by), Some(2));
        // Both see it in the same cycle: the nearer one counts.
        let (a, b) = (Vec2::new(9.0, 1.0), Vec2::new(9.2, 1.0));
        t.sense_body(2, body(21, 0.0));
        t.see(
            2,
            sight(21, far, 180.0, vec![object(SeenKind::Ball, far, 180.0, b)]),
        );
        t.sense_body(3, body(21, 0.0));
        t.see(
            3,
            sight(
                21,
                near,
                180.0,
                vec![object(SeenKind::Ball, near, 180.0, a)],
            ),
        );
        let truth = t.estimate();
        check_close("ball", truth.ball_pos, a, 1e-6);
        assert_eq!(t.ball().map(|b| b.seen_by), Some(3));
    }

    #[test]
    fn opponents_seen_are_in_the_truth_and_teammates_are_not_counted_twice() {
        let mut t = team(&[1, 2]);
        let (g, p2) = (Vec2::new(50.0, 0.0), Vec2::new(30.0, 5.0));
        let striker = Vec2::new(20.0, 2.0);
        let player = |team: Option<&str>, unum: Option<u8>| SeenKind::Player {
            team: team.map(str::to_string),
            unum,
            goalie: false,
        };
        t.sense_body(1, body(4, 0.0));
        t.see(
            1,
            sight(
                4,
                g,
                180.0,
                vec![
                    object(player(Some("Touchline"), Some(9)), g, 180.0, striker),
                    object(player(Some(TEAM), Some(2)), g, 180.0, p2),
                ],
            ),
        );
        t.sense_body(2, body(4, 0.0));
        t.see(
            2,
            sight(
                4,
                p2,
                180.0,
                vec![object(player(None, None), p2, 180.0, Vec2::new(50.5, 0.5))],
            ),
        );
        let truth = t.estimate();
        assert_eq!(truth.players.len(), 3, "{truth:?}");
        let s = truth.player(Side::Left, 9).expect("the striker");
        check_close("striker", s.pos, striker, 1e-6);
        assert!(truth.player(Side::Right, 1).is_some_and(|p| p.goalie));
        // Forgotten once unseen for more than opponent_memory_cycles.
        for time in 5..=54 {
            t.sense_body(1, body(time, 0.0));
            t.estimate();
        }
        assert!(t.estimate().player(Side::Left, 9).is_some());
        t.sense_body(1, body(55, 0.0));
        assert!(t.estimate().player(Side::Left, 9).is_none());
    }

    #[test]
    fn a_player_not_localised_is_left_out() {
        let mut t = team(&[2, 3]);
        t.sense_body(2, body(1, 0.0));
        t.sense_body(3, body(1, 0.0));
        let pos = Vec2::new(10.0, 10.0);
        t.see(3, sight(1, pos, 0.0, Vec::new()));
        let truth = t.estimate();
        assert!(!t.localised(2));
        assert!(t.localised(3));
        let unums: Vec<u8> = truth.players.iter().map(|p| p.unum).collect();
        assert_eq!(unums, [3]);
        assert!(t.ball().is_none());
    }
}
