//! The referee of a one-against-many game: kick-off, goals, balls out, set plays, drop balls,
//! half time and time up (rcssserver.md section 10).
//!
//! With [`RefereeMode::Off`] only the play-mode changes caused by players remain: a catch gives
//! the goalie's team a free kick, and a kick in a set play restarts play (the server does this
//! even with the referee removed; the goalie's moves after a catch rely on it).

use crate::field::{
    ball_in_penalty_area, CENTER_CIRCLE_R, GOAL_AREA_LENGTH, GOAL_AREA_WIDTH, GOAL_POST_RADIUS,
    PITCH_LENGTH, PITCH_MARGIN, PITCH_WIDTH,
};
use crate::geom::Vec2;
use crate::ids::{PlayerId, Side};
use crate::playmode::PlayMode;
use crate::world::{RefereeMode, World};

/// Cycles the after-goal pause lasts: the kick-off comes in the 51st step after the goal.
const AFTER_GOAL_CYCLES: u32 = 50;
/// A ball in play that stays this close to a spot (metres, `ball_stuck_area`) for
/// `drop_ball_time` cycles is dropped there.
const BALL_STUCK_AREA_M: f64 = 3.0;
/// Cycles a foul-like stopped mode lasts before the free kick.
const FOUL_PAUSE_CYCLES: u32 = 30;

/// What the referee announced, as the server's `(hear T referee ...)` text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RefereeEvent {
    /// The play mode changed (announced by its name).
    Mode(PlayMode),
    /// `side` scored its `count`-th goal: `goal_l_1`.
    Goal {
        /// The scoring side.
        side: Side,
        /// That side's goals so far.
        count: u32,
    },
    /// The first half ended: `half_time`.
    HalfTime,
    /// The game ended: `time_up`.
    TimeUp,
    /// A drawn game goes into (another) extra half: `time_extended`.
    TimeExtended,
    /// A call of the penalty shoot-out (`penalty_onfield_l`, `penalty_foul_r`,
    /// `penalty_winner_l`, `penalty_draw`).
    Call(&'static str),
}

impl RefereeEvent {
    /// The message text, e.g. `goal_l_1`, `kick_in_r`, `time_up`.
    pub fn message(&self) -> String {
        match self {
            RefereeEvent::Mode(m) => m.name(),
            RefereeEvent::Goal { side, count } => format!("goal_{}_{count}", side.letter()),
            RefereeEvent::HalfTime => "half_time".to_string(),
            RefereeEvent::TimeUp => "time_up".to_string(),
            RefereeEvent::TimeExtended => "time_extended".to_string(),
            RefereeEvent::Call(c) => (*c).to_string(),
        }
    }
}

/// Referee memory: who touched the ball last and how long the mode has lasted.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct RefereeState {
    pub(crate) last_touch: Option<PlayerId>,
    pub(crate) mode_cycles: u32,
    /// Where the ball was when it last moved more than 3 m, and the cycles since.
    pub(crate) stuck_spot: Option<Vec2>,
    pub(crate) stuck_cycles: u32,
}

impl World {
    pub(crate) fn announce_mode(&mut self, mode: PlayMode) {
        if self.mode != mode {
            self.set_mode(mode);
            self.events.push(RefereeEvent::Mode(mode));
        }
    }

    pub(crate) fn on_ball_kicked(&mut self, by: PlayerId) {
        self.referee.last_touch = Some(by);
        if self.mode.is_penalty_shootout() {
            self.penalty_kick(by);
        } else if self.mode.is_set_play() || self.mode == PlayMode::DropBall {
            self.announce_mode(PlayMode::PlayOn);
        }
    }

    pub(crate) fn on_ball_caught(&mut self, by: PlayerId) {
        self.referee.last_touch = Some(by);
        let ball = self.ball.pos;
        if self.mode.is_penalty_shootout() {
            self.penalty_catch(by);
        } else if self.referee_mode == RefereeMode::On
            && !ball_in_penalty_area(ball, -by.side.sign(), self.params.ball_size)
        {
            self.announce_mode(PlayMode::CatchFault(by.side));
        } else {
            self.announce_mode(PlayMode::FreeKick(by.side));
        }
    }

    /// The referee's judgement at the end of a step's movement.
    pub(crate) fn referee_analyse(&mut self, ball_before: Vec2) {
        self.referee.mode_cycles = self.referee.mode_cycles.saturating_add(1);
        if self.referee_mode == RefereeMode::Off {
            return;
        }
        self.keep_players_in_area();
        if self.penalty_analyse(ball_before) {
            return;
        }
        if self.judge_held_ball() {
            return;
        }
        if matches!(self.mode, PlayMode::KickOff(_)) {
            // rcssserver's offside referee, with `forbid_kick_off_offside` on (the default),
            // does this every cycle of a kick-off.
            self.place_players_in_their_field();
        }
        match self.mode {
            PlayMode::PlayOn => self.judge_ball(ball_before),
            PlayMode::AfterGoal(scorer) if self.referee.mode_cycles > AFTER_GOAL_CYCLES => {
                self.reset_for_kick_off();
                self.announce_mode(PlayMode::KickOff(scorer.opponent()));
                self.place_players_in_their_field();
            }
            PlayMode::BeforeKickOff => self.place_players_in_their_field(),
            m if m.is_set_play() || matches!(m, PlayMode::GoalKick(_)) => self.set_play(m),
            PlayMode::Offside(s)
            | PlayMode::CatchFault(s)
            | PlayMode::BackPass(s)
            | PlayMode::FreeKickFault(s)
            | PlayMode::FoulCharge(s)
            | PlayMode::FoulPush(s)
            | PlayMode::IllegalDefense(s)
                if self.referee.mode_cycles >= FOUL_PAUSE_CYCLES =>
            {
                self.ball_catcher = None;
                self.ball.vel = Vec2::ZERO;
                self.announce_mode(PlayMode::FreeKick(s.opponent()));
            }
            _ => {}
        }
        self.judge_time();
    }

    /// A goalie holding the ball outside its own penalty area commits a catch fault; the
    /// ball is put down where it is. Returns whether it did.
    fn judge_held_ball(&mut self) -> bool {
        let Some(i) = self.ball_catcher else {
            return false;
        };
        if matches!(self.mode, PlayMode::AfterGoal(_) | PlayMode::TimeOver) {
            return false;
        }
        let side = self.players[i].id.side;
        if ball_in_penalty_area(self.ball.pos, -side.sign(), self.params.ball_size) {
            return false;
        }
        let spot = self.ball.pos;
        self.place_ball_for_set_play(Vec2::new(
            spot.x.clamp(-PITCH_LENGTH / 2.0, PITCH_LENGTH / 2.0),
            spot.y.clamp(-PITCH_WIDTH / 2.0, PITCH_WIDTH / 2.0),
        ));
        self.announce_mode(PlayMode::CatchFault(side));
        true
    }

    /// rcssserver's `TimeRef::analyse`: half time after each normal half; at the end of the
    /// normal halves a decided game is over and a drawn one goes into extra time
    /// (`time_extended`, `nr_extra_halfs` halves of `extra_half_time`, played to the end
    /// whatever the score, `golden_goal` off); after the last one a drawn game goes to the
    /// penalty shoot-out (`penalty_shoot_outs`, `crate::penalty`), any other is over.
    fn judge_time(&mut self) {
        let half = self.params.half_time_cycles();
        if half == 0 || self.time == 0 {
            return;
        }
        if matches!(self.mode, PlayMode::TimeOver | PlayMode::BeforeKickOff) {
            return;
        }
        let normal = half * self.params.nr_normal_halfs;
        let extra = self.params.extra_half_time_cycles();
        let maximum = normal + extra * self.params.nr_extra_halfs;
        if self.time >= maximum {
            if self.penalties_due() {
                self.start_shootout();
                // rcssserver's PenaltyRef starts it and judges its first cycle in one call.
                let ball = self.ball.pos;
                self.penalty_analyse(ball);
            } else {
                self.announce_mode(PlayMode::TimeOver);
                self.events.push(RefereeEvent::TimeUp);
            }
        } else if self.time >= normal {
            if !(self.time - normal).is_multiple_of(extra.max(1)) {
                return;
            }
            if self.time == normal && self.score.left != self.score.right {
                self.announce_mode(PlayMode::TimeOver);
                self.events.push(RefereeEvent::TimeUp);
            } else {
                self.events.push(RefereeEvent::TimeExtended);
                self.reset_for_kick_off();
                self.announce_mode(PlayMode::BeforeKickOff);
                self.place_players_in_their_field();
            }
        } else if self.time.is_multiple_of(half) {
            self.events.push(RefereeEvent::HalfTime);
            self.reset_for_kick_off();
            self.announce_mode(PlayMode::BeforeKickOff);
            self.place_players_in_their_field();
        }
    }

    /// The side that kicks off the half starting at `time`, if a half (normal or extra)
    /// starts there: left, then alternating, counting extra halves on from the normal ones.
    pub(crate) fn half_starting_at(&self, time: u32) -> Option<Side> {
        let half = self.params.half_time_cycles().max(1);
        let normal = half * self.params.nr_normal_halfs;
        let extra = self.params.extra_half_time_cycles();
        let index = if time < normal {
            time.is_multiple_of(half).then_some(time / half)
        } else if extra > 0
            && time < normal + extra * self.params.nr_extra_halfs
            && (time - normal).is_multiple_of(extra)
        {
            Some(self.params.nr_normal_halfs + (time - normal) / extra)
        } else {
            None
        }?;
        Some(if index.is_multiple_of(2) {
            Side::Left
        } else {
            Side::Right
        })
    }

    /// Goals, and balls over the goal lines or touchlines, in play_on.
    fn judge_ball(&mut self, before: Vec2) {
        let bs = self.params.ball_size;
        let goal_line = PITCH_LENGTH / 2.0 + bs;
        let touch_line = PITCH_WIDTH / 2.0 + bs;
        let now = self.ball.pos;
        if now.x.abs() > goal_line {
            let sign = now.x.signum();
            // Where the path crossed the goal line decides goal or not.
            // A goal needs the path of this step to cross the goal line within the posts.
            let crossed = before.x.abs() <= goal_line && now.x != before.x;
            let y_cross = if crossed {
                let t = (goal_line * sign - before.x) / (now.x - before.x);
                before.y + t * (now.y - before.y)
            } else {
                now.y
            };
            let attacker = if sign > 0.0 { Side::Left } else { Side::Right };
            let holder_side = self.ball_catcher.map(|i| self.players[i].id.side);
            if crossed
                && holder_side.is_none_or(|s| s == attacker.opponent())
                && y_cross.abs() <= self.params.goal_width / 2.0 + GOAL_POST_RADIUS
            {
                let count = match attacker {
                    Side::Left => {
                        self.score.left += 1;
                        self.score.left
                    }
                    Side::Right => {
                        self.score.right += 1;
                        self.score.right
                    }
                };
                self.events.push(RefereeEvent::Goal {
                    side: attacker,
                    count,
                });
                self.referee.last_touch = None;
                // The ball is stopped where it is.
                self.place_ball_for_set_play(now);
                self.announce_mode(PlayMode::AfterGoal(attacker));
                return;
            }
            let defender = attacker.opponent();
            if self.ball_catcher.is_some() {
                // A goalie carried the ball over a goal line: left to the catch rules.
                return;
            }
            let ysign = if now.y > 0.0 { 1.0 } else { -1.0 };
            let touched_by_defender = self.referee.last_touch.map(|p| p.side) == Some(defender);
            if touched_by_defender {
                let m = self.params.ckick_margin;
                self.place_ball_for_set_play(Vec2::new(
                    sign * (PITCH_LENGTH / 2.0 - m),
                    ysign * (PITCH_WIDTH / 2.0 - m),
                ));
                self.announce_mode(PlayMode::CornerKick(attacker));
            } else {
                self.place_ball_for_set_play(Vec2::new(
                    sign * (PITCH_LENGTH / 2.0 - GOAL_AREA_LENGTH),
                    ysign * GOAL_AREA_WIDTH / 2.0,
                ));
                self.announce_mode(PlayMode::GoalKick(defender));
            }
            return;
        }
        if now.y.abs() > touch_line {
            // Kick-in where the ball is, truncated to the pitch.
            let spot = Vec2::new(
                now.x.clamp(-PITCH_LENGTH / 2.0, PITCH_LENGTH / 2.0),
                now.y.clamp(-PITCH_WIDTH / 2.0, PITCH_WIDTH / 2.0),
            );
            self.place_ball_for_set_play(spot);
            match self.referee.last_touch {
                Some(p) => self.announce_mode(PlayMode::KickIn(p.side.opponent())),
                None => self.drop_ball(),
            }
            return;
        }
        self.judge_ball_stuck();
    }

    /// A ball that stays within 3 m of a spot for `drop_ball_time` cycles is dropped there.
    fn judge_ball_stuck(&mut self) {
        let now = self.ball.pos;
        match self.referee.stuck_spot {
            Some(spot) if spot.dist(now) <= BALL_STUCK_AREA_M => {
                self.referee.stuck_cycles += 1;
                if self.referee.stuck_cycles >= self.params.drop_ball_time {
                    self.referee.stuck_spot = None;
                    self.referee.stuck_cycles = 0;
                    self.place_ball_for_set_play(now);
                    self.drop_ball();
                }
            }
            _ => {
                self.referee.stuck_spot = Some(now);
                self.referee.stuck_cycles = 0;
            }
        }
    }

    fn drop_ball(&mut self) {
        self.announce_mode(PlayMode::DropBall);
        self.announce_mode(PlayMode::PlayOn);
    }

    fn place_ball_for_set_play(&mut self, spot: Vec2) {
        self.ball_catcher = None;
        self.ball.pos = spot;
        self.ball.vel = Vec2::ZERO;
        self.ball.accel = Vec2::ZERO;
    }

    fn set_play(&mut self, mode: PlayMode) {
        let Some(kicker) = mode.side() else {
            return;
        };
        let moving = self.ball.vel.length() > 0.0 && self.ball_catcher.is_none();
        if let PlayMode::GoalKick(_) = mode {
            let bs = self.params.ball_size;
            let in_area = ball_in_penalty_area(self.ball.pos, 1.0, bs)
                || ball_in_penalty_area(self.ball.pos, -1.0, bs);
            if !in_area {
                self.announce_mode(PlayMode::PlayOn);
                return;
            }
        } else if moving {
            self.announce_mode(PlayMode::PlayOn);
            return;
        }
        if self.referee.mode_cycles >= self.params.drop_ball_time && self.ball_catcher.is_none() {
            self.drop_ball();
            return;
        }
        // Defenders keep 9.15 m from the ball.
        let ball = self.ball.pos;
        for p in &mut self.players {
            if p.id.side == kicker {
                continue;
            }
            let d = p.pos - ball;
            if d.length() < CENTER_CIRCLE_R {
                let away = if d.length() > 0.0 {
                    d.with_length(1.0)
                } else {
                    Vec2::new(-kicker.sign(), 0.0)
                };
                p.pos = ball + away * CENTER_CIRCLE_R;
            }
        }
    }

    /// Every player is kept inside the pitch plus its 5 m margin.
    fn keep_players_in_area(&mut self) {
        let max_x = PITCH_LENGTH / 2.0 + PITCH_MARGIN;
        let max_y = PITCH_WIDTH / 2.0 + PITCH_MARGIN;
        for p in &mut self.players {
            p.pos.x = p.pos.x.clamp(-max_x, max_x);
            p.pos.y = p.pos.y.clamp(-max_y, max_y);
        }
    }

    /// The side that kicks off: the kick-off's own, or in before_kick_off the side the next
    /// `(start)` gives it to (left in even halves, right in odd ones).
    fn kick_off_side(&self) -> Side {
        match self.mode {
            PlayMode::KickOff(s) => s,
            _ => self.half_starting_at(self.time).unwrap_or(Side::Left),
        }
    }

    /// rcssserver's `Referee::placePlayersInTheirField` (`src/referee.cpp`, 19.0.0): a player
    /// standing in the opponents' half is moved back. In a kick-off mode, with
    /// `forbid_kick_off_offside` (on by default), it goes straight back over the halfway line
    /// to x = -player_size (left) or +player_size (right), keeping its y and velocity, so a
    /// kicker that ran past the ball is still next to it; otherwise (before_kick_off) to a
    /// random spot of its own half. A player of the side that does not kick off is then moved
    /// out of the centre circle to `KICK_OFF_CLEAR_DISTANCE + player_size` (9.45 m).
    fn place_players_in_their_field(&mut self) {
        let kick_off_mode = matches!(self.mode, PlayMode::KickOff(_));
        let kicker = self.kick_off_side();
        let size = self.player_type().player_size;
        for i in 0..self.players.len() {
            let side = self.players[i].id.side;
            let s = side.sign();
            let pos = self.players[i].pos;
            if pos.x * s > 0.0 {
                self.players[i].pos = if kick_off_mode {
                    Vec2::new(-s * size, pos.y)
                } else {
                    let x = self.rng.referee.uniform(0.0, PITCH_LENGTH / 2.0);
                    let y = self
                        .rng
                        .referee
                        .uniform(-PITCH_WIDTH / 2.0, PITCH_WIDTH / 2.0);
                    Vec2::new(-s * x, y)
                };
            }
            if side != kicker {
                let clear = CENTER_CIRCLE_R + size;
                let p = self.players[i].pos;
                if p.length() < clear {
                    // The nearest point of the circle's edge (rcssserver's CArea::nearestEdge);
                    // a player exactly on the spot goes back towards its own goal.
                    let dir = if p.length() > 0.0 {
                        p.with_length(1.0)
                    } else {
                        Vec2::new(-s, 0.0)
                    };
                    self.players[i].pos = dir * clear;
                }
            }
        }
    }

    /// Ball to the centre spot at rest, every player at rest (after a goal or at half time).
    fn reset_for_kick_off(&mut self) {
        self.place_ball_for_set_play(Vec2::ZERO);
        self.referee.last_touch = None;
        for p in &mut self.players {
            p.vel = Vec2::ZERO;
        }
    }
}
