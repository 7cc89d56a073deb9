//! Server parameters, the default player type and the noise switches (rcssserver 19 defaults).
//!
//! Values are those the v19 server sends in `(server_param ...)` and `(player_type (id 0) ...)`
//! (`shared/reference/samples/v19/server_param_v19.txt`, `player_type_v19.txt`). Only the
//! parameters the simulation uses are kept; the names are the server's.

/// The server parameters the simulation uses, named as in `(server_param ...)`.
#[derive(Debug, Clone, PartialEq)]
pub struct ServerParams {
    /// Ball radius in metres.
    pub ball_size: f64,
    /// Ball velocity multiplier per cycle.
    pub ball_decay: f64,
    /// Ball speed cap in metres per cycle.
    pub ball_speed_max: f64,
    /// Ball acceleration cap per cycle.
    pub ball_accel_max: f64,
    /// Player acceleration cap per cycle.
    pub player_accel_max: f64,
    /// Kick power range.
    pub max_power: f64,
    /// Kick power range (negative kicks the opposite way).
    pub min_power: f64,
    /// Dash power range, upper end.
    pub max_dash_power: f64,
    /// Dash power range, lower end (0 in v19: no negative dash).
    pub min_dash_power: f64,
    /// Dash direction range, upper end (degrees).
    pub max_dash_angle: f64,
    /// Dash direction range, lower end (degrees).
    pub min_dash_angle: f64,
    /// Dash directions are rounded to multiples of this (degrees; 0 = continuous).
    pub dash_angle_step: f64,
    /// Power factor of a 90 degree dash.
    pub side_dash_rate: f64,
    /// Power factor of a 180 degree dash.
    pub back_dash_rate: f64,
    /// Turn and kick direction range, upper end (degrees).
    pub max_moment: f64,
    /// Turn and kick direction range, lower end (degrees).
    pub min_moment: f64,
    /// turn_neck moment range, upper end (degrees).
    pub max_neck_moment: f64,
    /// turn_neck moment range, lower end (degrees).
    pub min_neck_moment: f64,
    /// Neck angle limit relative to the body, upper end (degrees).
    pub max_neck_ang: f64,
    /// Neck angle limit relative to the body, lower end (degrees).
    pub min_neck_ang: f64,
    /// Full stamina.
    pub stamina_max: f64,
    /// Total recoverable stamina per half (negative disables the capacity).
    pub stamina_capacity: f64,
    /// Recovery at the start of a half.
    pub recover_init: f64,
    /// Recovery decreases while stamina <= this fraction of `stamina_max`.
    pub recover_dec_thr: f64,
    /// Recovery decrement per cycle.
    pub recover_dec: f64,
    /// Recovery floor.
    pub recover_min: f64,
    /// Effort at the start of a half.
    pub effort_init: f64,
    /// Effort decreases while stamina <= this fraction of `stamina_max`.
    pub effort_dec_thr: f64,
    /// Effort decrement per cycle.
    pub effort_dec: f64,
    /// Effort increases while stamina >= this fraction of `stamina_max`.
    pub effort_inc_thr: f64,
    /// Effort increment per cycle.
    pub effort_inc: f64,
    /// Goalie catch rectangle length (metres).
    pub catchable_area_l: f64,
    /// Goalie catch rectangle width (metres).
    pub catchable_area_w: f64,
    /// Cycles after a catch attempt during which the goalie cannot catch again.
    pub catch_ban_cycle: u32,
    /// Moves a goalie may make in the free kick after its catch.
    pub goalie_max_moves: u32,
    /// Catch direction range, upper end (degrees).
    pub max_catch_angle: f64,
    /// Catch direction range, lower end (degrees).
    pub min_catch_angle: f64,
    /// Tackle reach in front of the body (metres).
    pub tackle_dist: f64,
    /// Tackle reach behind the body (metres; 0 = tackles backwards always fail).
    pub tackle_back_dist: f64,
    /// Tackle half-width (metres).
    pub tackle_width: f64,
    /// Exponent of the tackle failure probability.
    pub tackle_exponent: f64,
    /// Cycles a tackler is frozen.
    pub tackle_cycles: u32,
    /// Tackle power rate.
    pub tackle_power_rate: f64,
    /// Tackle power forwards.
    pub max_tackle_power: f64,
    /// Tackle power backwards.
    pub max_back_tackle_power: f64,
    /// Goal mouth width (metres); the posts stand at +-goal_width/2 + post radius.
    pub goal_width: f64,
    /// Slowness of dashes for left players in the top half (1 = none).
    pub slowness_on_top_for_left_team: f64,
    /// Slowness of dashes for right players in the top half (1 = none).
    pub slowness_on_top_for_right_team: f64,
    /// Base view cone width (degrees).
    pub visible_angle: f64,
    /// Objects this close are felt even outside the view cone (metres).
    pub visible_distance: f64,
    /// Log-distance quantisation step for ball and players.
    pub quantize_step: f64,
    /// Log-distance quantisation step for flags, goals and lines.
    pub quantize_step_l: f64,
    /// Length of a half in seconds (10 cycles per second).
    pub half_time_s: u32,
    /// Number of normal halves.
    pub nr_normal_halfs: u32,
    /// Extra halves a game drawn after the normal halves goes into.
    pub nr_extra_halfs: u32,
    /// Length of an extra half in seconds.
    pub extra_half_time_s: u32,
    /// The penalty shoot-out after a drawn extra time.
    pub penalty: crate::penalty::PenaltyParams,
    /// Unclaimed set plays become a drop ball after this many cycles.
    pub drop_ball_time: u32,
    /// Distance of a corner kick from the corner flag (metres).
    pub ckick_margin: f64,
}

impl Default for ServerParams {
    fn default() -> Self {
        Self::v19()
    }
}

impl ServerParams {
    /// The rcssserver 19 defaults.
    pub fn v19() -> Self {
        Self {
            ball_size: 0.085,
            ball_decay: 0.94,
            ball_speed_max: 3.0,
            ball_accel_max: 2.7,
            player_accel_max: 1.0,
            max_power: 100.0,
            min_power: -100.0,
            max_dash_power: 100.0,
            min_dash_power: 0.0,
            max_dash_angle: 180.0,
            min_dash_angle: -180.0,
            dash_angle_step: 1.0,
            side_dash_rate: 0.4,
            back_dash_rate: 0.7,
            max_moment: 180.0,
            min_moment: -180.0,
            max_neck_moment: 180.0,
            min_neck_moment: -180.0,
            max_neck_ang: 90.0,
            min_neck_ang: -90.0,
            stamina_max: 8000.0,
            stamina_capacity: 130600.0,
            recover_init: 1.0,
            recover_dec_thr: 0.3,
            recover_dec: 0.002,
            recover_min: 0.5,
            effort_init: 1.0,
            effort_dec_thr: 0.3,
            effort_dec: 0.005,
            effort_inc_thr: 0.6,
            effort_inc: 0.01,
            catchable_area_l: 1.2,
            catchable_area_w: 1.0,
            catch_ban_cycle: 5,
            goalie_max_moves: 2,
            max_catch_angle: 90.0,
            min_catch_angle: -90.0,
            tackle_dist: 2.0,
            tackle_back_dist: 0.0,
            tackle_width: 1.25,
            tackle_exponent: 6.0,
            tackle_cycles: 10,
            tackle_power_rate: 0.027,
            max_tackle_power: 100.0,
            max_back_tackle_power: 0.0,
            goal_width: 14.02,
            slowness_on_top_for_left_team: 1.0,
            slowness_on_top_for_right_team: 1.0,
            visible_angle: 90.0,
            visible_distance: 3.0,
            quantize_step: 0.1,
            quantize_step_l: 0.01,
            half_time_s: 300,
            nr_normal_halfs: 2,
            nr_extra_halfs: 2,
            extra_half_time_s: 100,
            penalty: crate::penalty::PenaltyParams::default(),
            drop_ball_time: 100,
            ckick_margin: 1.0,
        }
    }

    /// Cycles in one half (`half_time` seconds at 10 cycles per second).
    pub fn half_time_cycles(&self) -> u32 {
        self.half_time_s * 10
    }

    /// Cycles in one extra half.
    pub fn extra_half_time_cycles(&self) -> u32 {
        self.extra_half_time_s * 10
    }

    /// Sets the parameter rcssserver calls `name` (`server::NAME=VALUE` on its command line)
    /// to `value`. `Ok(false)` when the simulator does not model that parameter; an error
    /// when a whole-number parameter gets a fraction or a negative value.
    pub fn set_by_name(&mut self, name: &str, value: f64) -> Result<bool, String> {
        let whole = |v: f64| -> Result<u32, String> {
            if v >= 0.0 && v.fract() == 0.0 && v <= f64::from(u32::MAX) {
                Ok(v as u32)
            } else {
                Err(format!("{name} takes a whole number of 0 or more, not {v}"))
            }
        };
        if !value.is_finite() {
            return Err(format!("{name} takes a finite number, not {value}"));
        }
        match name {
            "ball_size" => self.ball_size = value,
            "ball_decay" => self.ball_decay = value,
            "ball_speed_max" => self.ball_speed_max = value,
            "ball_accel_max" => self.ball_accel_max = value,
            "player_accel_max" => self.player_accel_max = value,
            "maxpower" => self.max_power = value,
            "minpower" => self.min_power = value,
            "max_dash_power" => self.max_dash_power = value,
            "min_dash_power" => self.min_dash_power = value,
            "max_dash_angle" => self.max_dash_angle = value,
            "min_dash_angle" => self.min_dash_angle = value,
            "dash_angle_step" => self.dash_angle_step = value,
            "side_dash_rate" => self.side_dash_rate = value,
            "back_dash_rate" => self.back_dash_rate = value,
            "maxmoment" => self.max_moment = value,
            "minmoment" => self.min_moment = value,
            "maxneckmoment" => self.max_neck_moment = value,
            "minneckmoment" => self.min_neck_moment = value,
            "maxneckang" => self.max_neck_ang = value,
            "minneckang" => self.min_neck_ang = value,
            "stamina_max" => self.stamina_max = value,
            "stamina_capacity" => self.stamina_capacity = value,
            "recover_init" => self.recover_init = value,
            "recover_dec_thr" => self.recover_dec_thr = value,
            "recover_dec" => self.recover_dec = value,
            "recover_min" => self.recover_min = value,
            "effort_init" => self.effort_init = value,
            "effort_dec_thr" => self.effort_dec_thr = value,
            "effort_dec" => self.effort_dec = value,
            "effort_inc_thr" => self.effort_inc_thr = value,
            "effort_inc" => self.effort_inc = value,
            "catchable_area_l" => self.catchable_area_l = value,
            "catchable_area_w" => self.catchable_area_w = value,
            "catch_ban_cycle" => self.catch_ban_cycle = whole(value)?,
            "goalie_max_moves" => self.goalie_max_moves = whole(value)?,
            "max_catch_angle" => self.max_catch_angle = value,
            "min_catch_angle" => self.min_catch_angle = value,
            "tackle_dist" => self.tackle_dist = value,
            "tackle_back_dist" => self.tackle_back_dist = value,
            "tackle_width" => self.tackle_width = value,
            "tackle_exponent" => self.tackle_exponent = value,
            "tackle_cycles" => self.tackle_cycles = whole(value)?,
            "tackle_power_rate" => self.tackle_power_rate = value,
            "max_tackle_power" => self.max_tackle_power = value,
            "max_back_tackle_power" => self.max_back_tackle_power = value,
            "goal_width" => self.goal_width = value,
            "slowness_on_top_for_left_team" => self.slowness_on_top_for_left_team = value,
            "slowness_on_top_for_right_team" => self.slowness_on_top_for_right_team = value,
            "visible_angle" => self.visible_angle = value,
            "visible_distance" => self.visible_distance = value,
            "quantize_step" => self.quantize_step = value,
            "quantize_step_l" => self.quantize_step_l = value,
            "half_time" => self.half_time_s = whole(value)?,
            "nr_normal_halfs" => self.nr_normal_halfs = whole(value)?,
            "nr_extra_halfs" => self.nr_extra_halfs = whole(value)?,
            "extra_half_time" => self.extra_half_time_s = whole(value)?,
            "penalty_shoot_outs" => self.penalty.penalty_shoot_outs = value != 0.0,
            "pen_dist_x" => self.penalty.pen_dist_x = value,
            "pen_max_goalie_dist_x" => self.penalty.pen_max_goalie_dist_x = value,
            "pen_nr_kicks" => self.penalty.pen_nr_kicks = whole(value)?,
            "pen_max_extra_kicks" => self.penalty.pen_max_extra_kicks = whole(value)?,
            "pen_setup_wait" => self.penalty.pen_setup_wait = whole(value)?,
            "pen_ready_wait" => self.penalty.pen_ready_wait = whole(value)?,
            "pen_taken_wait" => self.penalty.pen_taken_wait = whole(value)?,
            "pen_before_setup_wait" => self.penalty.pen_before_setup_wait = whole(value)?,
            "drop_ball_time" => self.drop_ball_time = whole(value)?,
            "ckick_margin" => self.ckick_margin = value,
            _ => return Ok(false),
        }
        Ok(true)
    }
}

/// A heterogeneous player type; [`PlayerType::default_type`] is type 0.
#[derive(Debug, Clone, PartialEq)]
pub struct PlayerType {
    /// Type id (0 = default).
    pub id: u32,
    /// Speed cap in metres per cycle.
    pub player_speed_max: f64,
    /// Stamina recovered per cycle at recovery 1.
    pub stamina_inc_max: f64,
    /// Velocity multiplier per cycle.
    pub player_decay: f64,
    /// Turn inertia: a turn is divided by `1 + inertia_moment * speed`.
    pub inertia_moment: f64,
    /// Acceleration per unit of dash power.
    pub dash_power_rate: f64,
    /// Player radius in metres.
    pub player_size: f64,
    /// Kickable distance beyond the touching distance (metres).
    pub kickable_margin: f64,
    /// Kick noise factor.
    pub kick_rand: f64,
    /// Power available when the stamina is exhausted.
    pub extra_stamina: f64,
    /// Effort ceiling.
    pub effort_max: f64,
    /// Effort floor.
    pub effort_min: f64,
    /// Acceleration per unit of kick power.
    pub kick_power_rate: f64,
    /// Probability that a foul by this player is detected.
    pub foul_detect_probability: f64,
    /// Stretch of the goalie catch rectangle.
    pub catchable_area_l_stretch: f64,
}

impl Default for PlayerType {
    fn default() -> Self {
        Self::default_type()
    }
}

impl PlayerType {
    /// Player type 0 of rcssserver 19.
    pub fn default_type() -> Self {
        Self {
            id: 0,
            player_speed_max: 1.05,
            stamina_inc_max: 45.0,
            player_decay: 0.4,
            inertia_moment: 5.0,
            dash_power_rate: 0.006,
            player_size: 0.3,
            kickable_margin: 0.7,
            kick_rand: 0.1,
            extra_stamina: 50.0,
            effort_max: 1.0,
            effort_min: 0.6,
            kick_power_rate: 0.027,
            foul_detect_probability: 0.5,
            catchable_area_l_stretch: 1.0,
        }
    }

    /// Centre distance up to which the ball can be kicked (1.085 m for type 0).
    pub fn kickable_area(&self, params: &ServerParams) -> f64 {
        self.player_size + params.ball_size + self.kickable_margin
    }
}

/// Every random source of the simulation; [`NoiseConfig::off`] zeroes them all.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseConfig {
    /// Player movement and turn noise factor (`player_rand`, 0.1).
    pub player_rand: f64,
    /// Ball movement noise factor (`ball_rand`, 0.05).
    pub ball_rand: f64,
    /// Scales every player type's `kick_rand` (1 = the server's, 0 = exact kicks).
    pub kick_rand_factor: f64,
    /// Catch success probability inside the catch area (`catch_probability`, 1).
    pub catch_probability: f64,
    /// Tackle noise factor (`tackle_rand_factor`, 2).
    pub tackle_rand_factor: f64,
}

impl Default for NoiseConfig {
    fn default() -> Self {
        Self::server()
    }
}

impl NoiseConfig {
    /// The real server's noise (v19 defaults).
    pub fn server() -> Self {
        Self {
            player_rand: 0.1,
            ball_rand: 0.05,
            kick_rand_factor: 1.0,
            catch_probability: 1.0,
            tackle_rand_factor: 2.0,
        }
    }

    /// No randomness at all, like the reference runs of `sim-script.md`.
    pub fn off() -> Self {
        Self {
            player_rand: 0.0,
            ball_rand: 0.0,
            kick_rand_factor: 0.0,
            catch_probability: 1.0,
            tackle_rand_factor: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_parameters_are_set_by_rcssservers_names() {
        let mut p = ServerParams::v19();
        assert_eq!(p.set_by_name("half_time", 30.0), Ok(true));
        assert_eq!(p.half_time_cycles(), 300);
        assert_eq!(p.set_by_name("maxpower", 80.0), Ok(true));
        assert_eq!(p.max_power, 80.0);
        assert_eq!(p.set_by_name("ball_decay", 0.9), Ok(true));
        assert_eq!(p.ball_decay, 0.9);
        assert_eq!(p.set_by_name("game_logging", 0.0), Ok(false));
        assert!(p
            .set_by_name("half_time", 2.5)
            .unwrap_err()
            .contains("whole number"));
        assert!(p.set_by_name("ball_decay", f64::NAN).is_err());
    }
}
