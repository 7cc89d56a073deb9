//! The penalty shoot-out of a game still drawn after extra time, as rcssserver 19's
//! `PenaltyRef` runs it (`src/referee.cpp`): one goal of the field chosen at random, the
//! sides taking turns from a spot `pen_dist_x` from the centre, each kick a setup (the
//! referee places players still out of position when it ends, `pen_coach_moves_players`),
//! a ready phase, the kick and `pen_taken_wait` cycles for the ball to go in; five kicks each,
//! then sudden death up to `pen_max_extra_kicks` more, then a draw.

use crate::field::{
    ball_in_penalty_area, CENTER_CIRCLE_R, GOAL_POST_RADIUS, PENALTY_AREA_WIDTH, PITCH_LENGTH,
    PITCH_WIDTH,
};
use crate::geom::Vec2;
use crate::ids::{PlayerId, Side};
use crate::playmode::PlayMode;
use crate::referee::RefereeEvent;
use crate::world::World;
use std::collections::BTreeSet;

/// The shoot-out's parameters (`pen_*` in `server_param`).
#[derive(Debug, Clone, PartialEq)]
pub struct PenaltyParams {
    /// `penalty_shoot_outs`: whether a drawn game goes to penalties at all.
    pub penalty_shoot_outs: bool,
    /// `pen_dist_x`: the kicks start `PITCH_LENGTH / 2 - pen_dist_x` from the centre, towards
    /// the goal (42.5: 10 m out, 42.5 m from the goal line; rcssserver's placement).
    pub pen_dist_x: f64,
    /// `pen_max_goalie_dist_x`: how far in front of its line the keeper may wait.
    pub pen_max_goalie_dist_x: f64,
    /// `pen_nr_kicks`: kicks per side before sudden death.
    pub pen_nr_kicks: u32,
    /// `pen_max_extra_kicks`: sudden-death kicks per side at most.
    pub pen_max_extra_kicks: u32,
    /// `pen_setup_wait`, `pen_ready_wait`, `pen_taken_wait`, `pen_before_setup_wait`: the
    /// phases' lengths in cycles.
    pub pen_setup_wait: u32,
    /// See [`PenaltyParams::pen_setup_wait`].
    pub pen_ready_wait: u32,
    /// See [`PenaltyParams::pen_setup_wait`].
    pub pen_taken_wait: u32,
    /// See [`PenaltyParams::pen_setup_wait`].
    pub pen_before_setup_wait: u32,
}

impl Default for PenaltyParams {
    /// rcssserver 19's defaults.
    fn default() -> Self {
        Self {
            penalty_shoot_outs: true,
            pen_dist_x: 42.5,
            pen_max_goalie_dist_x: 14.0,
            pen_nr_kicks: 5,
            pen_max_extra_kicks: 5,
            pen_setup_wait: 70,
            pen_ready_wait: 10,
            pen_taken_wait: 150,
            pen_before_setup_wait: 10,
        }
    }
}

/// Penalties scored and missed by each side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PenaltyScore {
    /// Left scored.
    pub left_scored: u32,
    /// Left missed.
    pub left_missed: u32,
    /// Right scored.
    pub right_scored: u32,
    /// Right missed.
    pub right_missed: u32,
}

impl PenaltyScore {
    fn scored(&self, side: Side) -> u32 {
        match side {
            Side::Left => self.left_scored,
            Side::Right => self.right_scored,
        }
    }
}

/// The shoot-out in progress.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Shootout {
    /// Whose goal the kicks go at (rcssserver's `M_pen_side`).
    goal_side: Side,
    /// Who kicks now.
    taker_side: Side,
    timer: u32,
    taken: u32,
    /// Who has kicked, per side (cleared once all eleven have).
    kicked: [BTreeSet<u8>; 2],
    last_taker: Option<PlayerId>,
    over: bool,
    pub(crate) score: PenaltyScore,
}

fn index(side: Side) -> usize {
    match side {
        Side::Left => 0,
        Side::Right => 1,
    }
}

fn nearest_on_circle(centre: Vec2, radius: f64, p: Vec2) -> Vec2 {
    let d = p - centre;
    if d.length() < 1e-9 {
        return centre + Vec2::new(radius, 0.0);
    }
    centre + d.with_length(radius)
}

/// Where a field player outside the centre circle goes: its nearest point inside it.
fn into_centre_circle(p: &crate::world::Player) -> Option<Vec2> {
    let r = CENTER_CIRCLE_R - p.ptype.player_size;
    (p.pos.length() > r).then(|| nearest_on_circle(Vec2::ZERO, r, p.pos))
}

impl World {
    /// The shoot-out's score, once one has begun.
    pub fn penalty_score(&self) -> Option<PenaltyScore> {
        self.shootout.as_ref().map(|s| s.score)
    }

    /// `TimeRef` leaves a drawn game to the shoot-out when penalties are on: whether it does.
    pub(crate) fn penalties_due(&self) -> bool {
        self.params.penalty.penalty_shoot_outs && self.score.left == self.score.right
    }

    /// `PenaltyRef::startPenaltyShootout`: the goal and the first taker drawn, the defending
    /// keeper brought near that goal, the first setup.
    pub(crate) fn start_shootout(&mut self) {
        if self.shootout.is_some() || self.mode == PlayMode::BeforeKickOff {
            return;
        }
        let goal_side = if self.rng.referee.chance(0.5) {
            Side::Left
        } else {
            Side::Right
        };
        self.ball_catcher = None;
        self.events.push(RefereeEvent::Call(match goal_side {
            Side::Left => "penalty_onfield_l",
            Side::Right => "penalty_onfield_r",
        }));
        // The setup below switches sides first: this draw is who does not kick first.
        let taker_side = if self.rng.referee.chance(0.5) {
            Side::Left
        } else {
            Side::Right
        };
        let keeper_spot = Vec2::new(-goal_side.sign() * (PITCH_LENGTH / 2.0 - 10.0), 10.0);
        for p in self
            .players
            .iter_mut()
            .filter(|p| p.id.side == goal_side.opponent() && p.is_goalie())
        {
            p.pos = keeper_spot;
            p.vel = Vec2::ZERO;
        }
        self.shootout = Some(Shootout {
            goal_side,
            taker_side,
            timer: 0,
            taken: 0,
            kicked: [BTreeSet::new(), BTreeSet::new()],
            last_taker: None,
            over: false,
            score: PenaltyScore::default(),
        });
        self.penalty_init();
    }

    fn shootout_mode(&mut self, mode: PlayMode) {
        let p = &self.params.penalty;
        let timer = match mode {
            PlayMode::PenaltySetup(_) => Some(p.pen_setup_wait),
            PlayMode::PenaltyReady(_) => Some(p.pen_ready_wait),
            PlayMode::PenaltyTaken(_) => Some(p.pen_taken_wait),
            PlayMode::PenaltyMiss(_) | PlayMode::PenaltyScore(_) => Some(p.pen_before_setup_wait),
            _ => None,
        };
        if let Some(s) = self.shootout.as_mut() {
            if !matches!(mode, PlayMode::PenaltyTaken(_)) {
                s.last_taker = None;
            }
            if let Some(t) = timer {
                s.timer = t;
            }
        }
        self.announce_mode(mode);
    }

    fn freeze_ball(&mut self) {
        self.ball.vel = Vec2::ZERO;
        self.ball.accel = Vec2::ZERO;
    }

    /// The other side's turn: its setup, the ball on the spot.
    fn penalty_init(&mut self) {
        let Some(s) = self.shootout.as_mut() else {
            return;
        };
        s.taker_side = s.taker_side.opponent();
        let (taker, goal) = (s.taker_side, s.goal_side);
        self.ball.pos = Vec2::new(
            -goal.sign() * (PITCH_LENGTH / 2.0 - self.params.penalty.pen_dist_x),
            0.0,
        );
        self.freeze_ball();
        self.ball_catcher = None;
        self.shootout_mode(PlayMode::PenaltySetup(taker));
    }

    fn penalty_score_for(&mut self, side: Side) {
        self.shootout_mode(PlayMode::PenaltyScore(side));
        if let Some(s) = self.shootout.as_mut() {
            match side {
                Side::Left => s.score.left_scored += 1,
                Side::Right => s.score.right_scored += 1,
            }
            s.taken += 1;
        }
        self.penalty_check_score();
    }

    fn penalty_miss(&mut self, side: Side) {
        self.shootout_mode(PlayMode::PenaltyMiss(side));
        if let Some(s) = self.shootout.as_mut() {
            s.taken += 1;
            match side {
                Side::Left => s.score.left_missed += 1,
                Side::Right => s.score.right_missed += 1,
            }
        }
        self.penalty_check_score();
    }

    /// A foul by `side`: a miss if it is the taker's, a goal for the taker otherwise.
    fn penalty_foul(&mut self, side: Side) {
        self.events.push(RefereeEvent::Call(match side {
            Side::Left => "penalty_foul_l",
            Side::Right => "penalty_foul_r",
        }));
        let Some(taker) = self.shootout.as_ref().map(|s| s.taker_side) else {
            return;
        };
        if side == taker {
            self.penalty_miss(taker);
        } else {
            self.penalty_score_for(side.opponent());
        }
    }

    /// `PenaltyRef::penalty_check_score`: a winner once the other cannot catch up, after the
    /// five kicks each the first pair that differs, a draw after the extra kicks.
    fn penalty_check_score(&mut self) {
        let p = &self.params.penalty;
        let (nr, extra) = (p.pen_nr_kicks, p.pen_max_extra_kicks);
        let Some(s) = self.shootout.as_mut() else {
            return;
        };
        let (l, r) = (s.score.scored(Side::Left), s.score.scored(Side::Right));
        let call = if s.taken > 2 * (nr + extra) {
            Some("penalty_draw")
        } else if s.taken > 2 * nr {
            (s.taken % 2 == 0 && l != r).then_some(if l > r {
                "penalty_winner_l"
            } else {
                "penalty_winner_r"
            })
        } else {
            let left_kicks = i64::from(nr) - i64::from(s.taken / 2);
            let mut max_l = i64::from(l) + left_kicks;
            let mut max_r = i64::from(r) + left_kicks;
            if s.taken % 2 == 1 {
                match s.taker_side {
                    Side::Left => max_l -= 1,
                    Side::Right => max_r -= 1,
                }
            }
            if max_l < i64::from(r) {
                Some("penalty_winner_r")
            } else if max_r < i64::from(l) {
                Some("penalty_winner_l")
            } else {
                None
            }
        };
        if let Some(c) = call {
            s.over = true;
            self.events.push(RefereeEvent::Call(c));
        }
    }

    /// `PenaltyRef::penalty_check_players`: whether `side` stands where the phase wants it.
    fn penalty_players_ok(&self, side: Side) -> bool {
        let Some(s) = self.shootout.as_ref() else {
            return true;
        };
        let mode = self.mode;
        if matches!(mode, PlayMode::PenaltyMiss(_) | PlayMode::PenaltyScore(_)) {
            return true;
        }
        let setup = matches!(mode, PlayMode::PenaltySetup(_));
        let taken = matches!(mode, PlayMode::PenaltyTaken(_));
        let mut outside = 0;
        let mut outside_player = None;
        let mut goalie = None;
        for p in self.players.iter().filter(|p| p.id.side == side) {
            if p.is_goalie() {
                goalie = Some(p);
                continue;
            }
            if p.pos.length() > CENTER_CIRCLE_R - p.ptype.player_size {
                outside += 1;
                outside_player = Some(p);
            }
        }
        let Some(goalie) = goalie else {
            return false;
        };
        let mut ok = true;
        if side == s.taker_side {
            if outside == 0 {
                if setup && goalie.pos.dist(self.ball.pos) <= 2.0 {
                    outside_player = Some(goalie);
                }
            } else if goalie.pos.x.abs() < PITCH_LENGTH / 2.0 - 1.5
                || goalie.pos.y.abs() < PENALTY_AREA_WIDTH / 2.0 - 1.5
                || outside > 1
            {
                // The keeper waits off the pitch; only the taker is out of the circle.
                ok = false;
            } else if setup {
                if let Some(o) = outside_player {
                    ok = o.pos.dist(self.ball.pos) <= 2.0;
                }
            }
        } else {
            if !taken
                && (goalie.pos.x.abs()
                    < PITCH_LENGTH / 2.0 - self.params.penalty.pen_max_goalie_dist_x
                    || goalie.pos.y.abs() > self.params.goal_width / 2.0)
            {
                ok = false;
            }
            if outside != 0 {
                ok = false;
            }
        }
        if ok && setup && side == s.taker_side {
            if let Some(o) = outside_player {
                if s.kicked[index(side)].contains(&o.id.unum.get()) {
                    ok = false;
                }
            }
        }
        ok
    }

    /// `PenaltyRef::getCandidateTaker`: the nearest field player who has not kicked, else the
    /// keeper.
    fn candidate_taker(&self) -> Option<PlayerId> {
        let s = self.shootout.as_ref()?;
        let kicked = &s.kicked[index(s.taker_side)];
        let mut goalie = None;
        let mut best: Option<(f64, PlayerId)> = None;
        for p in self.players.iter().filter(|p| p.id.side == s.taker_side) {
            if kicked.contains(&p.id.unum.get()) {
                continue;
            }
            if p.is_goalie() {
                goalie = Some(p.id);
                continue;
            }
            let d = p.pos.dist(self.ball.pos);
            if best.is_none_or(|(b, _)| d < b) {
                best = Some((d, p.id));
            }
        }
        best.map(|(_, id)| id).or(goalie)
    }

    /// `PenaltyRef::penalty_place_all_players`: `side`'s players moved where they belong.
    fn penalty_place(&mut self, side: Side) {
        let Some(s) = self.shootout.as_ref() else {
            return;
        };
        let (goal, taker_side) = (s.goal_side, s.taker_side);
        let taken = matches!(self.mode, PlayMode::PenaltyTaken(_));
        let ball = self.ball.pos;
        if side == taker_side {
            let taker = s.last_taker.or_else(|| self.candidate_taker());
            let wait_x = -goal.sign() * (PITCH_LENGTH / 2.0 + 2.0);
            for p in self.players.iter_mut().filter(|p| p.id.side == side) {
                let to = if Some(p.id) == taker {
                    (!taken && p.pos.dist(ball) > 2.0).then(|| nearest_on_circle(ball, 2.0, p.pos))
                } else if p.is_goalie() {
                    let spot = Vec2::new(wait_x, if p.pos.y > 0.0 { 25.0 } else { -25.0 });
                    (p.pos.dist(spot) > 2.0).then(|| nearest_on_circle(spot, 2.0, p.pos))
                } else {
                    into_centre_circle(p)
                };
                if let Some(to) = to {
                    p.pos = to;
                    p.vel = Vec2::ZERO;
                }
            }
        } else {
            let line =
                -goal.sign() * (PITCH_LENGTH / 2.0 - self.params.penalty.pen_max_goalie_dist_x);
            for p in self.players.iter_mut().filter(|p| p.id.side == side) {
                let to = if p.is_goalie() {
                    let in_front = match goal {
                        Side::Left => p.pos.x - line > 0.0,
                        Side::Right => p.pos.x - line < 0.0,
                    };
                    (!taken && in_front).then(|| Vec2::new(line + goal.sign() * -1.5, 0.0))
                } else {
                    into_centre_circle(p)
                };
                if let Some(to) = to {
                    p.pos = to;
                    p.vel = Vec2::ZERO;
                }
            }
        }
    }

    /// The referee places the side or sides out of position; both are right afterwards.
    fn penalty_place_wrong(&mut self, ok_l: bool, ok_r: bool) -> (bool, bool) {
        if !ok_l {
            self.penalty_place(Side::Left);
        }
        if !ok_r {
            self.penalty_place(Side::Right);
        }
        (true, true)
    }

    /// `Referee::crossGoalLine` for the shoot-out's goal.
    fn crossed_goal_line(&self, before: Vec2) -> bool {
        let Some(s) = self.shootout.as_ref() else {
            return false;
        };
        let now = self.ball.pos;
        let line = PITCH_LENGTH / 2.0 + self.params.ball_size;
        if before.x == now.x || now.x.abs() <= line || before.x.abs() > line {
            return false;
        }
        if s.goal_side.sign() * now.x >= 0.0 {
            return false;
        }
        let post = self.params.goal_width / 2.0 + GOAL_POST_RADIUS;
        if before.y.abs() > post && before.x.abs() > PITCH_LENGTH / 2.0 {
            return false;
        }
        let gradient = (now.y - before.y) / (now.x - before.x);
        let offset = before.y - gradient * before.x;
        let x = line * -s.goal_side.sign();
        (gradient * x + offset).abs() <= post
    }

    /// One step of `PenaltyRef::analyseImpl`. Returns whether the shoot-out is on (the other
    /// referees stay out of it).
    pub(crate) fn penalty_analyse(&mut self, ball_before: Vec2) -> bool {
        if !self.mode.is_penalty_shootout() {
            return false;
        }
        if self.shootout.as_ref().is_some_and(|s| s.over) {
            self.shootout_mode(PlayMode::TimeOver);
            return true;
        }
        let mut ok_l = self.penalty_players_ok(Side::Left);
        let mut ok_r = self.penalty_players_ok(Side::Right);
        if matches!(
            self.mode,
            PlayMode::PenaltyReady(_) | PlayMode::PenaltyTaken(_)
        ) {
            (ok_l, ok_r) = self.penalty_place_wrong(ok_l, ok_r);
        }
        let timer = self.shootout.as_ref().map_or(0, |s| s.timer);
        if timer == 0 {
            self.penalty_timeout(ok_l, ok_r);
        } else {
            if let Some(s) = self.shootout.as_mut() {
                s.timer -= 1;
            }
            self.penalty_timer(ok_l, ok_r, ball_before);
        }
        true
    }

    fn penalty_timeout(&mut self, mut ok_l: bool, mut ok_r: bool) {
        let mode = self.mode;
        if let PlayMode::PenaltySetup(_) = mode {
            (ok_l, ok_r) = self.penalty_place_wrong(ok_l, ok_r);
        }
        let taker = self.shootout.as_ref().map_or(Side::Left, |s| s.taker_side);
        match mode {
            PlayMode::PenaltyMiss(_) | PlayMode::PenaltyScore(_) => self.penalty_init(),
            _ if ok_l && ok_r => match mode {
                PlayMode::PenaltySetup(s) => self.shootout_mode(PlayMode::PenaltyReady(s)),
                PlayMode::PenaltyTaken(s) | PlayMode::PenaltyReady(s) => self.penalty_miss(s),
                _ => {}
            },
            _ => {
                let wrong_taker = if taker == Side::Left { !ok_l } else { !ok_r };
                self.penalty_foul(if wrong_taker { taker } else { taker.opponent() });
            }
        }
    }

    fn penalty_timer(&mut self, ok_l: bool, ok_r: bool, ball_before: Vec2) {
        let mode = self.mode;
        if matches!(mode, PlayMode::PenaltyMiss(_) | PlayMode::PenaltyScore(_)) {
            self.freeze_ball();
            return;
        }
        if ok_l && ok_r {
            let b = self.ball.pos;
            if self.crossed_goal_line(ball_before) {
                if let PlayMode::PenaltyTaken(s) = mode {
                    self.penalty_score_for(s);
                }
                self.freeze_ball();
            } else if b.x.abs() > PITCH_LENGTH / 2.0 + self.params.ball_size
                || b.y.abs() > PITCH_WIDTH / 2.0 + self.params.ball_size
            {
                self.freeze_ball();
                if let PlayMode::PenaltyTaken(s) = mode {
                    self.penalty_miss(s);
                }
            }
        }
        // With the referee placing players, a wrong position in ready or taken was mended
        // above; fouls by position only come at a setup's end.
    }

    /// `PenaltyRef::kickTaken`, after a kick or tackle moved the ball in a shoot-out mode.
    pub(crate) fn penalty_kick(&mut self, by: PlayerId) {
        let Some(s) = self.shootout.as_ref() else {
            return;
        };
        let mode = self.mode;
        let taker = s.taker_side;
        let kicker_is_goalie = self
            .index_of(by)
            .is_some_and(|i| self.players[i].is_goalie());
        if self.ball_catcher.is_some() {
            // kicked and caught in the same step: nothing to judge
        } else if matches!(mode, PlayMode::PenaltySetup(_)) {
            self.penalty_foul(by.side);
        } else if matches!(mode, PlayMode::PenaltyReady(_) | PlayMode::PenaltyTaken(_)) {
            let already = matches!(mode, PlayMode::PenaltyReady(_))
                && by.side == taker
                && s.kicked[index(taker)].contains(&by.unum.get());
            // A second kick by a player who has had one, or by a teammate of the taker.
            let wrong_taker = s.last_taker.is_some_and(|l| l.side == taker && l != by);
            if already || wrong_taker {
                self.penalty_foul(taker);
            } else if by.side != taker && !kicker_is_goalie {
                self.penalty_foul(taker.opponent());
            } else if let Some(s) = self.shootout.as_mut() {
                s.last_taker = Some(by);
            }
        }
        match self.mode {
            PlayMode::PenaltyReady(side) => {
                if let Some(s) = self.shootout.as_mut() {
                    let set = &mut s.kicked[index(side)];
                    set.insert(by.unum.get());
                    if set.len() == 11 {
                        set.clear();
                    }
                }
                self.shootout_mode(PlayMode::PenaltyTaken(side));
            }
            PlayMode::PenaltyTaken(_) => {}
            // A kick that was not allowed does not move the ball.
            _ => self.freeze_ball(),
        }
    }

    /// `PenaltyRef::ballCaught`: a keeper's catch in a shoot-out mode.
    pub(crate) fn penalty_catch(&mut self, by: PlayerId) {
        let Some(s) = self.shootout.as_ref() else {
            return;
        };
        let (taker, goal) = (s.taker_side, s.goal_side);
        match self.mode {
            PlayMode::PenaltyTaken(_) => {
                if by.side == taker {
                    self.penalty_foul(taker);
                } else if !ball_in_penalty_area(self.ball.pos, -goal.sign(), self.params.ball_size)
                {
                    self.penalty_foul(taker.opponent());
                } else {
                    self.penalty_miss(taker);
                }
            }
            PlayMode::PenaltyReady(_) => self.penalty_foul(by.side),
            _ => {}
        }
        self.freeze_ball();
    }
}
