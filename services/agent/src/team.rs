//! Opponent teams, played from ground truth (the simulator's state, not a percept): static
//! players that only kick the ball away, and the zone-defence team of the paper's §3.4.
//!
//! Using ground truth keeps the opponents cheap and exactly reproducible; they are the
//! environment, not the thing being learned. Their commands are ordinary player commands, so
//! the simulator applies to them the same physics and noise as to the controlled player.

use crate::geometry::Vec2Ext;

use crate::action::Command;
use crate::geometry::{norm_deg, AttackFrame, Side, Vec2};
use crate::scenario::ScenarioKind;

/// Ground truth of one player, server frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlayerTruth {
    /// Its side.
    pub side: Side,
    /// Its uniform number.
    pub unum: u8,
    /// True for a goalie.
    pub goalie: bool,
    /// Position, metres.
    pub pos: Vec2,
    /// Velocity after decay, metres per cycle.
    pub vel: Vec2,
    /// Global body direction, degrees.
    pub body_deg: f64,
    /// Neck angle relative to the body, degrees.
    pub neck_deg: f64,
    /// Stamina.
    pub stamina: f64,
}

/// Ground truth of the field after a step, server frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FieldTruth {
    /// The cycle.
    pub time: u32,
    /// Ball position, metres.
    pub ball_pos: Vec2,
    /// Ball velocity after decay, metres per cycle.
    pub ball_vel: Vec2,
    /// Every player on the field.
    pub players: Vec<PlayerTruth>,
}

impl FieldTruth {
    /// The player `side`/`unum`, if on the field.
    pub fn player(&self, side: Side, unum: u8) -> Option<&PlayerTruth> {
        self.players
            .iter()
            .find(|p| p.side == side && p.unum == unum)
    }
}

/// Physical constants the team policies plan with (type 0, rcssserver reference §3.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Physics {
    /// Kickable distance between centres, metres (player_size + ball_size + kickable_margin).
    pub kickable_m: f64,
    /// player_size + ball_size, metres.
    pub touch_m: f64,
    /// kickable_margin, metres.
    pub kickable_margin_m: f64,
    /// kick_power_rate.
    pub kick_power_rate: f64,
    /// ball_decay.
    pub ball_decay: f64,
    /// inertia_moment.
    pub inertia_moment: f64,
}

impl Default for Physics {
    /// rcssserver's defaults for player type 0, from the simulator's parameters.
    fn default() -> Self {
        let params = touchline_sim::ServerParams::default();
        let t = touchline_sim::PlayerType::default_type();
        Self {
            kickable_m: t.kickable_area(&params),
            touch_m: t.player_size + params.ball_size,
            kickable_margin_m: t.kickable_margin,
            kick_power_rate: t.kick_power_rate,
            ball_decay: params.ball_decay,
            inertia_moment: t.inertia_moment,
        }
    }
}

/// A team played from ground truth: one optional command per own player per cycle.
pub trait TeamPolicy {
    /// The name on the command line (`static`, `zone`).
    fn name(&self) -> String;
    /// The side it plays.
    fn side(&self) -> Side;
    /// Commands for this cycle, as `(unum, command)`.
    fn decide(&mut self, truth: &FieldTruth) -> Vec<(u8, Command)>;
}

/// The scenarios' opponent teams, as one place builds them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TeamKind {
    /// Static players that only kick the ball away (`dribble-static`'s opponents).
    Static,
    /// The zone defence of §3.4 (`match`'s opponents).
    Zone,
}

impl TeamKind {
    /// The team `scenario` plays against: none in `find-ball`.
    pub fn of_scenario(scenario: ScenarioKind) -> Option<TeamKind> {
        match scenario {
            ScenarioKind::FindBall => None,
            ScenarioKind::DribbleStatic => Some(TeamKind::Static),
            ScenarioKind::Match => Some(TeamKind::Zone),
        }
    }

    /// The scenario whose trainer placement puts this team's players on the field.
    pub fn scenario(self) -> ScenarioKind {
        match self {
            TeamKind::Static => ScenarioKind::DribbleStatic,
            TeamKind::Zone => ScenarioKind::Match,
        }
    }

    /// The policy, playing `side`.
    pub fn policy(self, side: Side) -> Box<dyn TeamPolicy> {
        match self {
            TeamKind::Static => Box::new(StaticTeam::new(side)),
            TeamKind::Zone => Box::new(ZoneTeam::new(
                side,
                four_zone_formation(),
                ZoneConfig::default(),
            )),
        }
    }
}

/// A kick that gives the ball a velocity of `speed` along global `dir_deg`, if kickable.
fn kick_towards(
    me: &PlayerTruth,
    ball: Vec2,
    phys: &Physics,
    dir_deg: f64,
    speed: f64,
) -> Option<Command> {
    let dist = me.pos.norm_dist(ball);
    if dist > phys.kickable_m - 0.02 {
        return None;
    }
    let ball_dir_diff = norm_deg((ball - me.pos).angle_deg() - me.body_deg).abs();
    let dist_ball = (dist - phys.touch_m).max(0.0);
    // Effective kick power rate (rcssserver reference §5.4).
    let rate = phys.kick_power_rate
        * (1.0 - 0.25 * ball_dir_diff / 180.0 - 0.25 * dist_ball / phys.kickable_margin_m);
    let power = (speed / rate.max(1e-6)).clamp(0.0, 100.0);
    Some(Command::Kick {
        power,
        dir_deg: norm_deg(dir_deg - me.body_deg),
    })
}

/// A kick that leaves the ball moving at `speed` along global `dir_deg`: the kick's
/// acceleration adds to the velocity the ball already has (rcssserver reference §5.4), so a
/// dribble touch that ignored it would speed the ball up touch after touch.
fn kick_to_velocity(
    me: &PlayerTruth,
    ball: Vec2,
    ball_vel: Vec2,
    phys: &Physics,
    dir_deg: f64,
    speed: f64,
) -> Option<Command> {
    let accel = Vec2::polar_deg(speed, dir_deg) - ball_vel;
    kick_towards(me, ball, phys, accel.angle_deg(), accel.norm())
}

/// Turn towards `target`, or dash at it once facing it; `None` when within `tol_m`.
fn go_to(
    me: &PlayerTruth,
    target: Vec2,
    tol_m: f64,
    max_power: f64,
    phys: &Physics,
) -> Option<Command> {
    let to = target - me.pos;
    let d = to.norm();
    if d <= tol_m {
        return None;
    }
    let diff = norm_deg(to.angle_deg() - me.body_deg);
    // A wider tolerance when far, so the player does not zig-zag on the turn noise.
    let tol_deg = if d > 5.0 { 12.0 } else { 25.0 };
    if diff.abs() > tol_deg {
        let speed = me.vel.norm();
        Some(Command::Turn {
            moment_deg: (diff * (1.0 + phys.inertia_moment * speed)).clamp(-180.0, 180.0),
        })
    } else {
        Some(Command::Dash {
            power: (d * 60.0).clamp(20.0, max_power),
        })
    }
}

/// Static players: never move, and kick the ball towards the goal they attack (away from the
/// goal they stand in front of) whenever it comes within kicking distance.
#[derive(Debug, Clone)]
pub struct StaticTeam {
    side: Side,
    phys: Physics,
}

impl StaticTeam {
    /// A static team on `side`.
    pub fn new(side: Side) -> Self {
        Self {
            side,
            phys: Physics::default(),
        }
    }
}

impl TeamPolicy for StaticTeam {
    fn name(&self) -> String {
        "static".to_string()
    }
    fn side(&self) -> Side {
        self.side
    }
    fn decide(&mut self, truth: &FieldTruth) -> Vec<(u8, Command)> {
        let away = AttackFrame::new(self.side).angle_to_server(0.0);
        truth
            .players
            .iter()
            .filter(|p| p.side == self.side)
            .filter_map(|p| {
                kick_towards(p, truth.ball_pos, &self.phys, away, 2.7).map(|c| (p.unum, c))
            })
            .collect()
    }
}

/// An axis-aligned rectangle in a team's attack frame, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Smallest x.
    pub x_min: f64,
    /// Largest x.
    pub x_max: f64,
    /// Smallest y.
    pub y_min: f64,
    /// Largest y.
    pub y_max: f64,
}

impl Rect {
    /// A rectangle from its x and y ranges.
    pub const fn new(x_min: f64, x_max: f64, y_min: f64, y_max: f64) -> Self {
        Self {
            x_min,
            x_max,
            y_min,
            y_max,
        }
    }

    /// True when `p` is inside (borders included).
    pub fn contains(&self, p: Vec2) -> bool {
        (self.x_min..=self.x_max).contains(&p.x) && (self.y_min..=self.y_max).contains(&p.y)
    }

    /// The nearest point of the rectangle to `p`.
    pub fn clamp(&self, p: Vec2) -> Vec2 {
        Vec2::new(
            p.x.clamp(self.x_min, self.x_max),
            p.y.clamp(self.y_min, self.y_max),
        )
    }

    /// The centre.
    pub fn centre(&self) -> Vec2 {
        Vec2::new(
            (self.x_min + self.x_max) / 2.0,
            (self.y_min + self.y_max) / 2.0,
        )
    }
}

/// One zone-team player's place: its home position and zone, in the team's attack frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZoneSlot {
    /// Uniform number.
    pub unum: u8,
    /// True for the goalie.
    pub goalie: bool,
    /// Where it stands in the formation when it is the leader's reference, metres.
    pub home: Vec2,
    /// The zone it keeps to.
    pub zone: Rect,
}

/// The four-player zone defence of the match scenario (goalie and three defenders), attack
/// frame of its own side: its own goal at x = -52.5.
pub fn four_zone_formation() -> Vec<ZoneSlot> {
    vec![
        ZoneSlot {
            unum: 1,
            goalie: true,
            home: Vec2::new(-50.0, 0.0),
            zone: Rect::new(-52.5, -36.0, -20.16, 20.16),
        },
        ZoneSlot {
            unum: 2,
            goalie: false,
            home: Vec2::new(-33.0, 14.0),
            zone: Rect::new(-50.0, -5.0, 3.0, 34.0),
        },
        ZoneSlot {
            unum: 3,
            goalie: false,
            home: Vec2::new(-37.0, 0.0),
            zone: Rect::new(-50.0, -5.0, -15.0, 15.0),
        },
        ZoneSlot {
            unum: 4,
            goalie: false,
            home: Vec2::new(-33.0, -14.0),
            zone: Rect::new(-50.0, -5.0, -34.0, -3.0),
        },
    ]
}

/// Tunables of the zone team.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZoneConfig {
    /// The goalie goes for the ball within this distance (the paper's 15 units).
    pub goalie_reach_m: f64,
    /// The leader shoots from this distance to the attacked goal's centre.
    pub shoot_dist_m: f64,
    /// Ball speed after a dribble touch, metres per cycle (the touch allows for the speed
    /// the ball still has). At 0.4 a striker running at its sustainable pace catches the
    /// dribbler: the team is "challenging but beatable" (§4.2).
    pub dribble_speed: f64,
    /// A teammate is available for a pass when no opponent is within this distance of it or
    /// of the passing line.
    pub pass_free_m: f64,
    /// Dash power of the field players (the goalie always runs at 100). Below 100 the
    /// striker, who runs at 99, can catch a dribbler: the paper's opponents were
    /// "challenging but beatable".
    pub run_power: f64,
    /// Dribble in the clearest direction near the goal direction instead of straight at the
    /// goal (a much stronger team; off by default, which plays at the paper's level).
    pub dribble_around_opponents: bool,
    /// A field player goes for a ball the other side plays only within this distance of its
    /// zone (the field players' counterpart of the goalie's reach).
    pub zone_reach_m: f64,
    /// A ball that has lain still this many cycles is fetched wherever it is: a zone team
    /// takes a ball nobody plays (an idle opponent concedes).
    pub loose_ball_cycles: u32,
}

impl Default for ZoneConfig {
    fn default() -> Self {
        Self {
            goalie_reach_m: 15.0,
            shoot_dist_m: 22.0,
            dribble_speed: 0.4,
            pass_free_m: 3.0,
            dribble_around_opponents: false,
            run_power: 70.0,
            zone_reach_m: 5.0,
            loose_ball_cycles: 20,
        }
    }
}

/// The zone-defence team (§3.4): each player has a zone; the field player closest to the ball
/// is the leader and goes for it, the others keep the formation relative to the leader inside
/// their zones; a leader outside its zone passes to an available teammate, otherwise dribbles
/// towards the goal and shoots; the goalie stays in its zone, goes for the ball when it is
/// within 15 m and kicks it towards the opposite goal.
#[derive(Debug, Clone)]
pub struct ZoneTeam {
    side: Side,
    frame: AttackFrame,
    slots: Vec<ZoneSlot>,
    cfg: ZoneConfig,
    phys: Physics,
    /// Cycles the ball has lain still (below 0.05 m/cycle).
    still_cycles: u32,
    /// True when one of this team touched the ball last.
    ours: bool,
    /// The cycle of the latest decision: time going back means a new episode, which starts
    /// with no memory of the last one.
    last_time: u32,
}

impl ZoneTeam {
    /// A zone team on `side` with the given formation.
    pub fn new(side: Side, slots: Vec<ZoneSlot>, cfg: ZoneConfig) -> Self {
        Self {
            side,
            frame: AttackFrame::new(side),
            slots,
            cfg,
            phys: Physics::default(),
            still_cycles: 0,
            ours: false,
            last_time: 0,
        }
    }

    /// The formation.
    pub fn slots(&self) -> &[ZoneSlot] {
        &self.slots
    }

    /// The leader: the field player closest to the ball (ties to the lower number).
    pub fn leader(&self, truth: &FieldTruth) -> Option<u8> {
        truth
            .players
            .iter()
            .filter(|p| p.side == self.side && !self.slot(p.unum).is_some_and(|s| s.goalie))
            .min_by(|a, b| {
                a.pos
                    .norm_dist(truth.ball_pos)
                    .total_cmp(&b.pos.norm_dist(truth.ball_pos))
                    .then(a.unum.cmp(&b.unum))
            })
            .map(|p| p.unum)
    }

    fn slot(&self, unum: u8) -> Option<&ZoneSlot> {
        self.slots.iter().find(|s| s.unum == unum)
    }

    /// Where the ball will be in about the time it takes `me` to get there.
    fn intercept_point(&self, me: &PlayerTruth, truth: &FieldTruth) -> Vec2 {
        let d = me.pos.norm_dist(truth.ball_pos);
        let cycles = (d / 1.0).min(20.0);
        let travel = (1.0 - self.phys.ball_decay.powf(cycles)) / (1.0 - self.phys.ball_decay);
        truth.ball_pos + truth.ball_vel * travel
    }

    fn opponents(&self, truth: &FieldTruth) -> Vec<Vec2> {
        truth
            .players
            .iter()
            .filter(|p| p.side != self.side)
            .map(|p| p.pos)
            .collect()
    }

    /// The point of the attacked goal mouth farthest from every opponent's path.
    fn shot_target(&self, ball: Vec2, opponents: &[Vec2]) -> Vec2 {
        let goal = crate::geometry::attacked_goal_server(self.side);
        [-5.5, -3.0, 0.0, 3.0, 5.5]
            .into_iter()
            .map(|y| Vec2::new(goal.x, y))
            .max_by(|a, b| {
                clearance(ball, *a, opponents).total_cmp(&clearance(ball, *b, opponents))
            })
            .unwrap_or(goal)
    }

    /// The dribble direction (global degrees) closest to the goal direction whose next
    /// 10 m are clear of opponents and stay on the pitch.
    fn dribble_dir(&self, ball: Vec2, opponents: &[Vec2]) -> f64 {
        let to_goal = (crate::geometry::attacked_goal_server(self.side) - ball).angle_deg();
        let mut best = (f64::NEG_INFINITY, to_goal);
        for dev in [0.0, 20.0, -20.0, 40.0, -40.0, 60.0, -60.0] {
            let dir = norm_deg(to_goal + dev);
            let end = ball + Vec2::polar_deg(10.0, dir);
            if end.y.abs() > 32.0 {
                continue;
            }
            let score = clearance(ball, end, opponents).min(5.0) - 0.03 * f64::abs(dev);
            if score > best.0 {
                best = (score, dir);
            }
        }
        best.1
    }

    fn with_ball(&self, me: &PlayerTruth, slot: &ZoneSlot, truth: &FieldTruth) -> Option<Command> {
        let goal = crate::geometry::attacked_goal_server(self.side);
        let ball = truth.ball_pos;
        let opponents = self.opponents(truth);
        if slot.goalie || ball.norm_dist(goal) <= self.cfg.shoot_dist_m {
            let aim = self.shot_target(ball, &opponents);
            return kick_towards(me, ball, &self.phys, (aim - ball).angle_deg(), 2.7);
        }
        let in_zone = slot.zone.contains(self.frame.point_from_server(me.pos));
        if !in_zone {
            if let Some(mate) = self.available_mate(me, truth) {
                let d = ball.norm_dist(mate);
                // Arrive at about 0.5 m/cycle: v0 = v_end + d (1 - decay).
                let speed = (0.5 + d * (1.0 - self.phys.ball_decay)).min(2.7);
                return kick_towards(me, ball, &self.phys, (mate - ball).angle_deg(), speed);
            }
        }
        let dir = if self.cfg.dribble_around_opponents {
            self.dribble_dir(ball, &opponents)
        } else {
            (goal - ball).angle_deg()
        };
        kick_to_velocity(
            me,
            ball,
            truth.ball_vel,
            &self.phys,
            dir,
            self.cfg.dribble_speed,
        )
    }

    /// The free teammate furthest up the field, if any; only teammates level with the ball
    /// or ahead of it count, so the team does not pass backwards in circles.
    fn available_mate(&self, me: &PlayerTruth, truth: &FieldTruth) -> Option<Vec2> {
        let opponents = self.opponents(truth);
        let ball_x = self.frame.point_from_server(truth.ball_pos).x;
        truth
            .players
            .iter()
            .filter(|p| p.side == self.side && p.unum != me.unum)
            .filter(|p| !self.slot(p.unum).is_some_and(|s| s.goalie))
            .filter(|p| (4.0..=30.0).contains(&p.pos.norm_dist(me.pos)))
            .filter(|p| self.frame.point_from_server(p.pos).x >= ball_x - 2.0)
            .filter(|p| {
                opponents
                    .iter()
                    .all(|o| seg_dist(me.pos, p.pos, *o) > self.cfg.pass_free_m)
            })
            .max_by(|a, b| {
                let ax = self.frame.point_from_server(a.pos).x;
                let bx = self.frame.point_from_server(b.pos).x;
                ax.total_cmp(&bx)
            })
            .map(|p| p.pos)
    }

    fn decide_one(
        &self,
        me: &PlayerTruth,
        slot: &ZoneSlot,
        leader: Option<u8>,
        truth: &FieldTruth,
    ) -> Option<Command> {
        let ball = truth.ball_pos;
        if me.pos.norm_dist(ball) <= self.phys.kickable_m - 0.02 {
            return self.with_ball(me, slot, truth);
        }
        if slot.goalie {
            // It stays within its zone (§3.4): it goes for a ball within reach that is in
            // the zone, not after its own clearance up the field.
            let in_zone = slot.zone.contains(self.frame.point_from_server(ball));
            if in_zone && me.pos.norm_dist(ball) <= self.cfg.goalie_reach_m {
                return go_to(me, self.intercept_point(me, truth), 0.3, 100.0, &self.phys);
            }
            // Stay between the ball and the goal centre, inside the zone.
            let own_goal = self.frame.point_to_server(Vec2::new(-52.5, 0.0));
            let guard = own_goal + (ball - own_goal) * (2.5 / ball.norm_dist(own_goal).max(2.5));
            let target = self
                .frame
                .point_to_server(slot.zone.clamp(self.frame.point_from_server(guard)));
            return go_to(me, target, 1.0, 100.0, &self.phys)
                .or_else(|| face(me, ball, &self.phys));
        }
        if leader == Some(me.unum) {
            let p = self.cfg.run_power;
            // A zone player defends its zone: out of it, it goes for the ball only while its
            // team has the ball (it carries it on towards the goal, §3.4) or the ball lies
            // still, played by nobody; else it waits at the zone's edge nearest the ball.
            let m = self.cfg.zone_reach_m;
            let z = slot.zone;
            let reach = Rect::new(z.x_min - m, z.x_max + m, z.y_min - m, z.y_max + m);
            let loose = self.still_cycles >= self.cfg.loose_ball_cycles;
            let ball_zone = self.frame.point_from_server(ball);
            if !self.ours
                && !loose
                && !reach.contains(ball_zone)
                && !z.contains(self.frame.point_from_server(me.pos))
            {
                let edge = self.frame.point_to_server(z.clamp(ball_zone));
                return go_to(me, edge, 1.0, p, &self.phys).or_else(|| face(me, ball, &self.phys));
            }
            return go_to(me, self.intercept_point(me, truth), 0.3, p, &self.phys);
        }
        let target = match leader.and_then(|u| truth.player(self.side, u).zip(self.slot(u))) {
            Some((lp, ls)) => {
                let lead = self.frame.point_from_server(lp.pos);
                slot.zone.clamp(lead + (slot.home - ls.home))
            }
            None => slot.home,
        };
        let target = self.frame.point_to_server(target);
        go_to(me, target, 1.5, self.cfg.run_power, &self.phys)
            .or_else(|| face(me, ball, &self.phys))
    }
}

/// Turn to face `p` if more than 20 degrees off.
fn face(me: &PlayerTruth, p: Vec2, phys: &Physics) -> Option<Command> {
    let diff = norm_deg((p - me.pos).angle_deg() - me.body_deg);
    (diff.abs() > 20.0).then(|| Command::Turn {
        moment_deg: (diff * (1.0 + phys.inertia_moment * me.vel.norm())).clamp(-180.0, 180.0),
    })
}

/// The smallest distance of any of `points` to the segment `a`-`b` (infinite if none).
fn clearance(a: Vec2, b: Vec2, points: &[Vec2]) -> f64 {
    points
        .iter()
        .map(|p| seg_dist(a, b, *p))
        .fold(f64::INFINITY, f64::min)
}

/// Distance from `p` to the segment `a`-`b`.
fn seg_dist(a: Vec2, b: Vec2, p: Vec2) -> f64 {
    let ab = b - a;
    let len2 = ab.dot(ab);
    if len2 == 0.0 {
        return p.norm_dist(a);
    }
    let t = ((p - a).dot(ab) / len2).clamp(0.0, 1.0);
    p.norm_dist(a + ab * t)
}

impl TeamPolicy for ZoneTeam {
    fn name(&self) -> String {
        "zone".to_string()
    }
    fn side(&self) -> Side {
        self.side
    }
    fn decide(&mut self, truth: &FieldTruth) -> Vec<(u8, Command)> {
        if truth.time < self.last_time {
            self.still_cycles = 0;
            self.ours = false;
        }
        self.last_time = truth.time;
        if truth.ball_vel.norm() < 0.05 {
            self.still_cycles += 1;
        } else {
            self.still_cycles = 0;
        }
        if let Some(p) = truth
            .players
            .iter()
            .find(|p| p.pos.norm_dist(truth.ball_pos) <= self.phys.kickable_m)
        {
            self.ours = p.side == self.side;
        }
        let leader = self.leader(truth);
        truth
            .players
            .iter()
            .filter(|p| p.side == self.side)
            .filter_map(|p| {
                let slot = self.slot(p.unum)?;
                self.decide_one(p, slot, leader, truth).map(|c| (p.unum, c))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn player(side: Side, unum: u8, x: f64, y: f64, body_deg: f64) -> PlayerTruth {
        PlayerTruth {
            side,
            unum,
            goalie: false,
            pos: Vec2::new(x, y),
            vel: Vec2::default(),
            body_deg,
            neck_deg: 0.0,
            stamina: 8000.0,
        }
    }

    #[test]
    fn static_player_kicks_only_a_close_ball_towards_its_attack() {
        let mut team = StaticTeam::new(Side::Right);
        let far = FieldTruth {
            ball_pos: Vec2::new(10.0, 0.0),
            players: vec![player(Side::Right, 1, 30.0, 0.0, 180.0)],
            ..FieldTruth::default()
        };
        assert!(team.decide(&far).is_empty());
        let close = FieldTruth {
            ball_pos: Vec2::new(29.4, 0.0),
            ..far
        };
        let cmds = team.decide(&close);
        // Right side attacks -x: global 180 is its body direction, so the kick dir is 0.
        match cmds.as_slice() {
            [(1, Command::Kick { power, dir_deg })] => {
                assert_eq!(*dir_deg, 0.0);
                assert_eq!(*power, 100.0);
            }
            other => panic!("unexpected {other:?}"),
        }
    }

    #[test]
    fn zone_leader_is_the_field_player_closest_to_the_ball() {
        let team = ZoneTeam::new(Side::Right, four_zone_formation(), ZoneConfig::default());
        let mut g = player(Side::Right, 1, 20.0, 0.0, 180.0);
        g.goalie = true;
        let truth = FieldTruth {
            ball_pos: Vec2::new(20.0, 1.0),
            players: vec![
                g,
                player(Side::Right, 2, 30.0, 10.0, 180.0),
                player(Side::Right, 3, 25.0, 0.0, 180.0),
                player(Side::Right, 4, 35.0, -10.0, 180.0),
            ],
            ..FieldTruth::default()
        };
        assert_eq!(team.leader(&truth), Some(3));
    }

    fn zone_truth(ball: Vec2, ball_vel: Vec2, players: Vec<PlayerTruth>) -> FieldTruth {
        FieldTruth {
            ball_pos: ball,
            ball_vel,
            players,
            ..FieldTruth::default()
        }
    }

    fn command_of(cmds: &[(u8, Command)], unum: u8) -> Option<Command> {
        cmds.iter().find(|(u, _)| *u == unum).map(|(_, c)| *c)
    }

    #[test]
    fn the_goalie_does_not_follow_the_ball_out_of_its_zone() {
        let mut team = ZoneTeam::new(Side::Right, four_zone_formation(), ZoneConfig::default());
        // The right side's goalie zone is server x in [36, 52.5]; it faces the field (-x).
        let mut g = player(Side::Right, 1, 45.0, 0.0, 180.0);
        g.goalie = true;
        let striker = player(Side::Left, 9, 10.0, 0.0, 0.0);
        // A ball 5 m in front of it, in its zone: it runs at it.
        let inside = zone_truth(Vec2::new(40.0, 0.0), Vec2::default(), vec![g, striker]);
        match command_of(&team.decide(&inside), 1) {
            Some(Command::Dash { power }) => assert_eq!(power, 100.0),
            other => panic!("goalie should run at a ball in its zone, got {other:?}"),
        }
        // A ball 13.5 m in front of it (within its 15 m reach) but out of its zone: it goes
        // back to guard its goal (a turn towards it), never a dash towards the ball.
        let outside = zone_truth(Vec2::new(31.5, 0.0), Vec2::default(), vec![g, striker]);
        let c = command_of(&team.decide(&outside), 1);
        assert!(
            matches!(c, Some(Command::Turn { .. })),
            "goalie should turn back to its goal, got {c:?}"
        );
    }

    #[test]
    fn a_field_player_out_of_its_zone_holds_while_the_other_side_plays_the_ball() {
        let cfg = ZoneConfig::default();
        let mut team = ZoneTeam::new(Side::Right, four_zone_formation(), cfg);
        // Player 3 (zone x in [5, 50] server for the right side) stands at x = 0, outside its
        // zone; the ball is at x = -20 with the striker on it, moving.
        let me = player(Side::Right, 3, 0.0, 0.0, 180.0);
        let striker = player(Side::Left, 9, -20.5, 0.0, 0.0);
        let moving = Vec2::new(0.5, 0.0);
        let touch = zone_truth(Vec2::new(-20.0, 0.0), moving, vec![me, striker]);
        // The striker is at the ball: the other side has it. Player 3 goes back to its zone's
        // edge (server x = 5, behind it): it turns round rather than dash towards the ball.
        let c = command_of(&team.decide(&touch), 3);
        assert!(
            matches!(c, Some(Command::Turn { .. })),
            "expected a turn back to the zone, got {c:?}"
        );
        // The ball then lies still for loose_ball_cycles with nobody near: it fetches it.
        let mut still = touch.clone();
        still.ball_vel = Vec2::default();
        still.players[1].pos = Vec2::new(-40.0, 20.0);
        let mut last = None;
        for t in 0..=cfg.loose_ball_cycles {
            still.time = 100 + t;
            last = command_of(&team.decide(&still), 3);
        }
        assert!(
            matches!(last, Some(Command::Dash { .. })),
            "expected a run at the loose ball, got {last:?}"
        );
        // A new episode (time back to 0) starts with no memory of the still ball.
        still.time = 0;
        let c = command_of(&team.decide(&still), 3);
        assert!(
            matches!(c, Some(Command::Turn { .. })),
            "a new episode should not remember the still ball, got {c:?}"
        );
    }

    #[test]
    fn a_dribble_touch_leaves_the_ball_at_the_dribble_speed_whatever_it_had() {
        let cfg = ZoneConfig::default();
        let phys = Physics::default();
        let me = player(Side::Right, 3, 0.0, 0.0, 180.0);
        let ball = Vec2::new(-0.6, 0.0);
        for incoming in [Vec2::default(), Vec2::new(-0.3, 0.0), Vec2::new(0.2, 0.1)] {
            let Some(Command::Kick { power, dir_deg }) =
                kick_to_velocity(&me, ball, incoming, &phys, 180.0, cfg.dribble_speed)
            else {
                panic!("the ball is kickable");
            };
            let dist_ball = 0.6 - phys.touch_m;
            let rate = phys.kick_power_rate * (1.0 - 0.25 * dist_ball / phys.kickable_margin_m);
            let accel = Vec2::polar_deg(power * rate, norm_deg(me.body_deg + dir_deg));
            let after = incoming + accel;
            assert!(
                (after.norm() - cfg.dribble_speed).abs() < 1e-9,
                "{incoming:?} -> {after:?}"
            );
            assert!((norm_deg(after.angle_deg() - 180.0)).abs() < 1e-6);
        }
    }
}
