//! Player commands and their immediate effects, as the server applies them when it parses
//! them (turn, turn_neck, kick, catch, move, tackle); a dash is queued for the next step.
//!
//! Every command uses the state of the previous step (rcssserver.md 5.4, sim-script.md 2).

use crate::geom::{norm_deg, rint, Vec2};
use crate::ids::{PlayerId, Side};
use crate::params::ServerParams;
use crate::playmode::PlayMode;
use crate::world::{DashOrder, LegDash, Role, ViewQuality, ViewWidth, World, WorldError};

/// A player command, with the arguments as sent to the server.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// `(dash POWER [DIR])`: power clamped to [0, 100] in v19, direction relative to the body.
    Dash {
        /// Dash power.
        power: f64,
        /// Dash direction relative to the body, degrees.
        dir_deg: f64,
    },
    /// `(dash (l POWER DIR) (r POWER DIR))`: the v19 two-leg form, each leg on its own.
    DashLegs {
        /// Left leg power.
        left_power: f64,
        /// Left leg direction relative to the body, degrees.
        left_dir_deg: f64,
        /// Right leg power.
        right_power: f64,
        /// Right leg direction relative to the body, degrees.
        right_dir_deg: f64,
    },
    /// `(turn MOMENT)`.
    Turn {
        /// Turn moment, degrees (clockwise on screen when positive).
        moment_deg: f64,
    },
    /// `(turn_neck MOMENT)`: may go with a main command, at most one per cycle.
    TurnNeck {
        /// Neck moment, degrees.
        moment_deg: f64,
    },
    /// `(kick POWER DIR)`.
    Kick {
        /// Kick power in [-100, 100].
        power: f64,
        /// Kick direction relative to the body, degrees.
        dir_deg: f64,
    },
    /// `(catch DIR)` (goalie only).
    Catch {
        /// Catch direction relative to the body, degrees in [-90, 90].
        dir_deg: f64,
    },
    /// `(move X Y)` in the player's own coordinates (mirrored for the right side).
    Move {
        /// x in own coordinates, metres.
        x: f64,
        /// y in own coordinates, metres.
        y: f64,
    },
    /// `(tackle DIR)`: the v12+ tackle with a direction relative to the body.
    Tackle {
        /// Tackle direction relative to the body, degrees.
        dir_deg: f64,
    },
    /// `(change_view WIDTH [QUALITY])`.
    ChangeView {
        /// New width.
        width: ViewWidth,
        /// New quality.
        quality: ViewQuality,
    },
    /// `(change_focus DIST DIR)` (v18+): moves the focus point.
    ChangeFocus {
        /// Change of the focus distance, metres.
        dist_m: f64,
        /// Change of the focus direction, degrees.
        dir_deg: f64,
    },
    /// `(pointto DIST DIR)`: points the arm at a spot relative to the head.
    PointTo {
        /// Distance of the spot, metres.
        dist_m: f64,
        /// Direction of the spot relative to the head, degrees.
        dir_deg: f64,
    },
    /// `(pointto off)`.
    PointToOff,
}

impl Command {
    /// Whether the server counts this as the cycle's main command (only the first runs).
    pub fn is_main(&self) -> bool {
        matches!(
            self,
            Command::Dash { .. }
                | Command::DashLegs { .. }
                | Command::Turn { .. }
                | Command::Kick { .. }
                | Command::Catch { .. }
                | Command::Move { .. }
                | Command::Tackle { .. }
        )
    }
}

/// What became of a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommandOutcome {
    /// Executed (which includes kicks and catches that failed: they use up the cycle).
    Executed,
    /// Silently ignored: a second main command, a move outside the allowed modes, a frozen
    /// tackler, ...
    Ignored,
    /// A goalie's third move after its catch: the server answers `(error too_many_moves)`.
    TooManyMoves,
}

impl World {
    /// Applies one command of `id`, as the server does when it parses it in the think window
    /// before the next step.
    pub fn apply_command(
        &mut self,
        id: PlayerId,
        command: &Command,
    ) -> Result<CommandOutcome, WorldError> {
        let i = self.require(id)?;
        self.clear_stale_flags();
        if command.is_main()
            && (self.players[i].command_done || self.players[i].tackle_cycles_left > 0)
        {
            return Ok(CommandOutcome::Ignored);
        }
        Ok(match *command {
            Command::Dash { power, dir_deg } => {
                let leg = leg_dash(&self.params, power, dir_deg);
                self.queue_dash(
                    i,
                    DashOrder {
                        left: leg,
                        right: leg,
                    },
                )
            }
            Command::DashLegs {
                left_power,
                left_dir_deg,
                right_power,
                right_dir_deg,
            } => {
                let left = leg_dash(&self.params, left_power, left_dir_deg);
                let right = leg_dash(&self.params, right_power, right_dir_deg);
                self.queue_dash(i, DashOrder { left, right })
            }
            Command::Turn { moment_deg } => self.turn(i, moment_deg),
            Command::TurnNeck { moment_deg } => self.turn_neck(i, moment_deg),
            Command::Kick { power, dir_deg } => self.kick(i, power, dir_deg),
            Command::Catch { dir_deg } => self.catch(i, dir_deg),
            Command::Move { x, y } => self.player_move(i, x, y),
            Command::Tackle { dir_deg } => self.tackle(i, dir_deg),
            Command::ChangeView { width, quality } => {
                let p = &mut self.players[i];
                p.view_width = width;
                p.view_quality = quality;
                p.counts.change_view += 1;
                CommandOutcome::Executed
            }
            Command::ChangeFocus { dist_m, dir_deg } => self.change_focus(i, dist_m, dir_deg),
            Command::PointTo { dist_m, dir_deg } => {
                let p = &mut self.players[i];
                let head = p.body_dir_deg + p.neck_dir_deg;
                p.point_to = Some(p.pos + Vec2::polar_deg(dist_m, head + dir_deg));
                p.counts.point_to += 1;
                CommandOutcome::Executed
            }
            Command::PointToOff => {
                self.players[i].point_to = None;
                CommandOutcome::Executed
            }
        })
    }

    fn queue_dash(&mut self, i: usize, order: DashOrder) -> CommandOutcome {
        let p = &mut self.players[i];
        p.dash = Some(order);
        p.counts.dash += 1;
        p.command_done = true;
        CommandOutcome::Executed
    }

    fn turn(&mut self, i: usize, moment_deg: f64) -> CommandOutcome {
        let rand = self.noise.player_rand;
        let factor = if rand > 0.0 {
            1.0 + self.rng.turn.uniform(-rand, rand)
        } else {
            1.0
        };
        let moment = moment_deg.clamp(self.params.min_moment, self.params.max_moment);
        let inertia = self.players[i].ptype.inertia_moment;
        let p = &mut self.players[i];
        // The speed is the post-decay speed of the previous step (sim-script.md 6.8).
        p.pending_body_deg =
            norm_deg(p.body_dir_deg + factor * moment / (1.0 + inertia * p.vel.length()));
        p.counts.turn += 1;
        p.command_done = true;
        CommandOutcome::Executed
    }

    fn turn_neck(&mut self, i: usize, moment_deg: f64) -> CommandOutcome {
        let prm = &self.params;
        let p = &mut self.players[i];
        if p.turn_neck_done {
            return CommandOutcome::Ignored;
        }
        let moment = moment_deg.clamp(prm.min_neck_moment, prm.max_neck_moment);
        p.pending_neck_deg = (p.neck_dir_deg + moment).clamp(prm.min_neck_ang, prm.max_neck_ang);
        p.counts.turn_neck += 1;
        p.turn_neck_done = true;
        CommandOutcome::Executed
    }

    fn kick(&mut self, i: usize, power: f64, dir_deg: f64) -> CommandOutcome {
        let prm = &self.params;
        let power = power.clamp(prm.min_power, prm.max_power);
        let dir = dir_deg.clamp(prm.min_moment, prm.max_moment);
        let p = &mut self.players[i];
        p.command_done = true;
        p.flags.kick = true;
        let kickable = p.ptype.kickable_area(prm);
        let from_hands = self.ball_catcher == Some(i);
        let rel = self.ball.pos - p.pos;
        if self.mode.forbids_kick() || (!from_hands && rel.length() > kickable) {
            p.flags.kick_fault = true;
            return CommandOutcome::Executed;
        }
        // A kick from the goalie's hands counts as a perfect ball position (sim-script 6.4).
        let (dir_diff_deg, dist_ball) = if from_hands {
            (0.0, 0.0)
        } else {
            (
                norm_deg(rel.dir_deg() - p.body_dir_deg).abs(),
                rel.length() - p.ptype.player_size - prm.ball_size,
            )
        };
        let margin = p.ptype.kickable_margin;
        let eff_power = power
            * p.ptype.kick_power_rate
            * (1.0 - 0.25 * dir_diff_deg / 180.0 - 0.25 * dist_ball / margin);
        let mut accel = Vec2::polar_deg(eff_power, p.body_dir_deg + dir);
        let kick_rand = p.ptype.kick_rand * self.noise.kick_rand_factor;
        if kick_rand > 0.0 {
            let pos_rate = 0.5 + 0.25 * (dir_diff_deg / 180.0 + dist_ball / margin);
            let speed_rate =
                0.5 + 0.5 * (self.ball.vel.length() / (prm.ball_speed_max * prm.ball_decay));
            let max_rand = kick_rand * (power / prm.max_power) * (pos_rate + speed_rate);
            let r = self.rng.kick.uniform(0.0, max_rand);
            let th = self
                .rng
                .kick
                .uniform(-std::f64::consts::PI, std::f64::consts::PI);
            accel += Vec2::polar(r, th);
        }
        p.counts.kick += 1;
        let id = p.id;
        self.ball.accel += accel;
        self.ball_catcher = None;
        self.on_ball_kicked(id);
        CommandOutcome::Executed
    }

    fn catch(&mut self, i: usize, dir_deg: f64) -> CommandOutcome {
        let prm = &self.params;
        let p = &mut self.players[i];
        p.command_done = true;
        p.flags.catch = true;
        if p.role != Role::Goalie
            || p.catch_ban_cycles > 0
            || (self.mode != PlayMode::PlayOn && !self.mode.is_penalty_shootout())
        {
            p.flags.catch_fault = true;
            return CommandOutcome::Executed;
        }
        p.catch_ban_cycles = prm.catch_ban_cycle;
        p.counts.catch += 1;
        p.goalie_moves_since_catch = 0;
        let stretch = p.ptype.catchable_area_l_stretch;
        let delta = prm.catchable_area_l * (stretch - 1.0);
        let l_max = prm.catchable_area_l + delta;
        let l_min = prm.catchable_area_l - delta;
        let catch_dir = p.body_dir_deg + dir_deg.clamp(prm.min_catch_angle, prm.max_catch_angle);
        let rel = (self.ball.pos - p.pos).rotated(-catch_dir.to_radians());
        let half_w = prm.catchable_area_w / 2.0;
        let in_rect = |l: f64| rel.x >= 0.0 && rel.x <= l && rel.y.abs() <= half_w;
        if !in_rect(l_max) {
            p.flags.catch_fault = true;
            return CommandOutcome::Executed;
        }
        let prob = if in_rect(l_min) {
            self.noise.catch_probability
        } else {
            let q = self.noise.catch_probability;
            (q - q * ((rel.x - l_min) / (l_max - l_min))).clamp(0.0, 1.0)
        };
        let success = prob >= 1.0 || (prob > 0.0 && self.rng.catch.chance(prob));
        if success {
            // The goalie jumps so that it touches the ball, facing it; both stop.
            let to_ball = self.ball.pos - p.pos;
            let step = to_ball.with_length(to_ball.length() - prm.ball_size - p.ptype.player_size);
            p.pos += step;
            p.pending_body_deg = step.dir_deg();
            p.vel = Vec2::ZERO;
            // The server flags a ball collision in the catch step: after the jump the centres
            // are ball_size + player_size apart minus rounding (sim-script.md 6.4).
            let touch = prm.ball_size + p.ptype.player_size;
            if p.pos.dist(self.ball.pos) < touch {
                p.flags.ball_collision = true;
            }
            let id = p.id;
            self.ball.vel = Vec2::ZERO;
            self.ball.accel = Vec2::ZERO;
            self.ball_catcher = Some(i);
            self.on_ball_caught(id);
        } else {
            p.flags.catch_fault = true;
            // A failed catch inside the area punches the ball back along the catch direction.
            let a = catch_dir.to_radians();
            let mut v = self.ball.vel.rotated(-a);
            v.x = -v.x;
            let v = v.rotated(a);
            self.ball.accel += v - self.ball.vel;
        }
        CommandOutcome::Executed
    }

    fn player_move(&mut self, i: usize, x: f64, y: f64) -> CommandOutcome {
        let s = self.players[i].id.side.sign();
        let target = Vec2::new(x * s, y * s);
        match self.mode {
            PlayMode::BeforeKickOff | PlayMode::AfterGoal(_) => {
                let p = &mut self.players[i];
                p.pos = target;
                p.command_done = true;
                p.counts.moves += 1;
                self.resolve_collisions();
                CommandOutcome::Executed
            }
            PlayMode::FreeKick(_) if self.ball_catcher == Some(i) => {
                let max_moves = self.params.goalie_max_moves;
                let p = &mut self.players[i];
                p.command_done = true;
                p.counts.moves += 1;
                if p.goalie_moves_since_catch < max_moves {
                    p.pos = target;
                    p.goalie_moves_since_catch += 1;
                    CommandOutcome::Executed
                } else {
                    CommandOutcome::TooManyMoves
                }
            }
            // In any other mode the move is dropped without using up the main command.
            _ => CommandOutcome::Ignored,
        }
    }

    fn tackle(&mut self, i: usize, dir_deg: f64) -> CommandOutcome {
        let prm = &self.params;
        let p = &mut self.players[i];
        p.command_done = true;
        p.tackle_cycles_left = prm.tackle_cycles;
        p.counts.tackle += 1;
        let rel = (self.ball.pos - p.pos).rotated(-p.body_dir_deg.to_radians());
        let reach = if rel.x > 0.0 {
            prm.tackle_dist
        } else {
            prm.tackle_back_dist
        };
        if reach.abs() <= 1e-5 {
            p.flags.tackle_fault = true;
            return CommandOutcome::Executed;
        }
        let fail_prob = (rel.x.abs() / reach).powf(prm.tackle_exponent)
            + (rel.y.abs() / prm.tackle_width).powf(prm.tackle_exponent);
        if fail_prob >= 1.0 || !self.rng.tackle.chance(1.0 - fail_prob) {
            p.flags.tackle = true;
            p.flags.tackle_fault = true;
            return CommandOutcome::Executed;
        }
        p.flags.tackle = true;
        if self.mode.forbids_kick() {
            return CommandOutcome::Executed;
        }
        let angle = dir_deg.clamp(prm.min_moment, prm.max_moment);
        let mut eff_power = (prm.max_back_tackle_power
            + (prm.max_tackle_power - prm.max_back_tackle_power) * (1.0 - angle.abs() / 180.0))
            * prm.tackle_power_rate;
        eff_power *= 1.0 - 0.5 * (rel.dir_deg().abs() / 180.0);
        let mut accel = Vec2::polar_deg(eff_power, angle + p.body_dir_deg);
        let rand = p.ptype.kick_rand * self.noise.tackle_rand_factor;
        if rand > 0.0 {
            let pos_rate = 0.5 + 0.5 * (1.0 - fail_prob);
            let speed_rate =
                0.5 + 0.5 * (self.ball.vel.length() / (prm.ball_speed_max * prm.ball_decay));
            let max_rand = rand * (pos_rate + speed_rate);
            let r = self.rng.tackle.uniform(0.0, max_rand);
            let th = self
                .rng
                .tackle
                .uniform(-std::f64::consts::PI, std::f64::consts::PI);
            accel += Vec2::polar(r, th);
        }
        let id = p.id;
        self.ball.accel += accel;
        self.ball_catcher = None;
        self.on_ball_kicked(id);
        CommandOutcome::Executed
    }

    fn change_focus(&mut self, i: usize, dist_m: f64, dir_deg: f64) -> CommandOutcome {
        let p = &mut self.players[i];
        // The focus direction stays inside the synch_see view cone (v18+ only command).
        let half = match p.view_width {
            ViewWidth::Narrow => 30.0,
            ViewWidth::Normal => 60.0,
            ViewWidth::Wide => 90.0,
        };
        p.focus_dist_m = (p.focus_dist_m + dist_m).clamp(0.0, 40.0);
        let dir = norm_deg(p.focus_dir_deg + dir_deg);
        p.focus_dir_deg = if dir.abs() < half {
            dir
        } else if norm_deg(-half - dir).abs() < norm_deg(half - dir).abs() {
            -half
        } else {
            half
        };
        p.counts.change_focus += 1;
        CommandOutcome::Executed
    }

    /// Dashes queued in the think window become accelerations (first part of the step).
    ///
    /// v19 dashes with two legs. Each leg asks for half of its power in stamina; when the
    /// stamina runs out the shares are scaled down, and the right share is computed from the
    /// already scaled left one, so the legs push unequally and the body turns
    /// (sim-script.md 6.1).
    pub(crate) fn apply_dashes(&mut self) {
        let prm = &self.params;
        let rand = self.noise.player_rand;
        for p in &mut self.players {
            let Some(DashOrder { left, right }) = p.dash.take() else {
                continue;
            };
            let pt = &p.ptype;
            let need = |leg: LegDash| {
                if leg.power < 0.0 {
                    -leg.power
                } else {
                    leg.power * 0.5
                }
            };
            let (need_l, need_r) = (need(left), need(right));
            if need_l + need_r < 1e-5 {
                continue;
            }
            let consumed = (need_l + need_r).min(p.stamina + pt.extra_stamina);
            let cons_l = consumed * need_l / (need_l + need_r);
            let cons_r = consumed * need_r / (cons_l + need_r);
            let slowness = if p.pos.y < 0.0 {
                match p.id.side {
                    Side::Left => prm.slowness_on_top_for_left_team,
                    Side::Right => prm.slowness_on_top_for_right_team,
                }
            } else {
                1.0
            };
            let leg_accel = |leg: LegDash, cons: f64| {
                let raw = if leg.power < 0.0 { -cons } else { cons * 2.0 };
                let power = raw.clamp(prm.min_dash_power, prm.max_dash_power);
                let abs_dir = leg.dir_deg.abs();
                let dir_rate = if abs_dir > 90.0 {
                    prm.back_dash_rate
                        - (prm.back_dash_rate - prm.side_dash_rate)
                            * (1.0 - (abs_dir - 90.0) / 90.0)
                } else {
                    prm.side_dash_rate + (1.0 - prm.side_dash_rate) * (1.0 - abs_dir / 90.0)
                }
                .clamp(0.0, 1.0);
                let mag = (p.effort * power * dir_rate * pt.dash_power_rate).abs() / slowness;
                let a = Vec2::polar_deg(mag, p.body_dir_deg + leg.dir_deg);
                if power < 0.0 {
                    -a
                } else {
                    a
                }
            };
            let vel_l = p.vel + leg_accel(left, cons_l);
            let vel_r = p.vel + leg_accel(right, cons_r);
            // The new velocity is the mean of what each leg alone would give.
            let new_vel = Vec2::new((vel_r.x + vel_l.x) / 2.0, (vel_r.y + vel_l.y) / 2.0);
            p.accel += new_vel - p.vel;
            // Unequal legs turn the body: omega = (v_left - v_right) . body / (2 size), with
            // the same noise factor as a turn.
            let body = Vec2::polar_deg(1.0, p.body_dir_deg);
            let omega_rad = (vel_l.dot(body) - vel_r.dot(body)) / (2.0 * pt.player_size);
            if omega_rad != 0.0 {
                let factor = if rand > 0.0 {
                    1.0 + self.rng.turn.uniform(-rand, rand)
                } else {
                    1.0
                };
                p.pending_body_deg = norm_deg(p.body_dir_deg + (factor * omega_rad).to_degrees());
            }
            p.stamina = (p.stamina - consumed).max(0.0);
        }
    }
}

/// One leg's dash as the server registers it: power clamped to the dash range, direction
/// clamped to +-180 and rounded to `dash_angle_step` (rint).
fn leg_dash(prm: &ServerParams, power: f64, dir_deg: f64) -> LegDash {
    let power = power.clamp(prm.min_dash_power, prm.max_dash_power);
    let mut dir = dir_deg.clamp(prm.min_dash_angle, prm.max_dash_angle);
    if prm.dash_angle_step >= 1e-10 {
        dir = prm.dash_angle_step * rint(dir / prm.dash_angle_step);
    }
    LegDash {
        power,
        dir_deg: dir,
    }
}
