//! `server_param`, `player_param` and `player_type`: typed structs (wire names with units
//! added to the field names) plus a generic name -> value list for the parameters this codec
//! does not know, so newer servers' extra parameters are kept, not rejected.

use crate::error::ParseError;
use crate::lexer::{Cursor, Num};
use std::fmt;

/// One parameter value as sent: a number (booleans are `0`/`1`) or a quoted string.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    /// A number.
    Number(f64),
    /// A quoted string (without the quotes).
    Text(String),
}

impl fmt::Display for ParamValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamValue::Number(v) => write!(f, "{}", Num(*v)),
            ParamValue::Text(s) => write!(f, "\"{s}\""),
        }
    }
}

/// Parameters by wire name, in the order received.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ParamList(pub Vec<(String, ParamValue)>);

impl ParamList {
    /// The value of the first parameter called `name`.
    pub fn get(&self, name: &str) -> Option<&ParamValue> {
        self.0.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }
}

/// Reads one `(name value)` pair; `None` at the closing `)` of the message.
/// A parameter as read: its name, the byte offset of its value, and the value.
type Pair<'a> = (&'a [u8], usize, ParamValue);

fn read_pair<'a>(c: &mut Cursor<'a>) -> Result<Option<Pair<'a>>, ParseError> {
    if c.try_close() {
        return Ok(None);
    }
    c.open("`(name value)` or `)`")?;
    let name = c.atom("a parameter name")?;
    c.skip_ws();
    let at = c.pos();
    let value = if c.at_quote() {
        let q = c.quoted("a quoted string")?;
        ParamValue::Text(String::from_utf8_lossy(q).into_owned())
    } else {
        ParamValue::Number(c.number("a number or a quoted string")?)
    };
    c.close("`)` after a parameter value")?;
    Ok(Some((name, at, value)))
}

/// Conversion between a typed field and its wire value.
trait ParamField: Sized {
    const EXPECTED: &'static str;
    fn from_value(v: &ParamValue) -> Option<Self>;
    fn to_value(&self) -> ParamValue;
}

impl ParamField for f64 {
    const EXPECTED: &'static str = "a number for this parameter";
    fn from_value(v: &ParamValue) -> Option<Self> {
        match v {
            ParamValue::Number(x) => Some(*x),
            ParamValue::Text(_) => None,
        }
    }
    fn to_value(&self) -> ParamValue {
        ParamValue::Number(*self)
    }
}

impl ParamField for i64 {
    const EXPECTED: &'static str = "an integer for this parameter";
    fn from_value(v: &ParamValue) -> Option<Self> {
        match v {
            // Integers rcssserver sends are far below 2^53, so the f64 holds them exactly.
            ParamValue::Number(x) if x.fract() == 0.0 && x.abs() < 9.0e15 => Some(*x as i64),
            _ => None,
        }
    }
    fn to_value(&self) -> ParamValue {
        ParamValue::Number(*self as f64)
    }
}

impl ParamField for bool {
    const EXPECTED: &'static str = "0 or 1 for this parameter";
    fn from_value(v: &ParamValue) -> Option<Self> {
        match v {
            ParamValue::Number(x) => Some(*x != 0.0),
            ParamValue::Text(_) => None,
        }
    }
    fn to_value(&self) -> ParamValue {
        ParamValue::Number(if *self { 1.0 } else { 0.0 })
    }
}

impl ParamField for String {
    const EXPECTED: &'static str = "a quoted string for this parameter";
    fn from_value(v: &ParamValue) -> Option<Self> {
        match v {
            ParamValue::Text(s) => Some(s.clone()),
            ParamValue::Number(_) => None,
        }
    }
    fn to_value(&self) -> ParamValue {
        ParamValue::Text(self.clone())
    }
}

macro_rules! param_type {
    (real) => {
        f64
    };
    (int) => {
        i64
    };
    (flag) => {
        bool
    };
    (text) => {
        String
    };
}

macro_rules! param_default {
    (text, $d:expr) => {
        String::from($d)
    };
    ($k:ident, $d:expr) => {
        $d
    };
}

macro_rules! param_struct {
    (
        $(#[doc = $sdoc:literal])*
        $name:ident, $head:literal {
            $( $field:ident : $kind:ident = $default:expr, $wire:literal; )*
        }
    ) => {
        $(#[doc = $sdoc])*
        #[derive(Debug, Clone, PartialEq)]
        pub struct $name {
            $(
                #[doc = concat!("`", $wire, "` (default: rcssserver 19's value)")]
                pub $field: param_type!($kind),
            )*
            /// Parameters this codec has no field for, in the order received.
            pub unknown: ParamList,
        }

        impl Default for $name {
            /// rcssserver 19's defaults.
            fn default() -> Self {
                $name {
                    $( $field: param_default!($kind, $default), )*
                    unknown: ParamList::default(),
                }
            }
        }

        impl $name {
            /// Wire names of the typed fields, in the order they are written.
            pub const WIRE_NAMES: &'static [&'static str] = &[$($wire),*];

            /// Parses the whole message, e.g. `(server_param (audio_cut_dist 50)...)`.
            pub fn parse(input: &[u8]) -> Result<Self, ParseError> {
                let mut c = Cursor::new(input);
                c.open(concat!("`(", $head, "`"))?;
                c.keyword($head.as_bytes(), concat!("`", $head, "`"))?;
                let v = Self::read_body(&mut c)?;
                c.finish()?;
                Ok(v)
            }

            /// Reads the `(name value)...)` part after the head word. Parameters missing
            /// from the message keep their default.
            pub(crate) fn read_body(c: &mut Cursor<'_>) -> Result<Self, ParseError> {
                let mut out = Self::default();
                while let Some((name, at, value)) = read_pair(c)? {
                    match std::str::from_utf8(name).unwrap_or("") {
                        $(
                            $wire => {
                                out.$field = ParamField::from_value(&value).ok_or_else(|| {
                                    c.err_at(at, <param_type!($kind) as ParamField>::EXPECTED)
                                })?;
                            }
                        )*
                        _ => out
                            .unknown
                            .0
                            .push((String::from_utf8_lossy(name).into_owned(), value)),
                    }
                }
                Ok(out)
            }

            /// Every parameter as a name -> value list (typed fields first, then unknown ones).
            pub fn to_list(&self) -> ParamList {
                let mut list = vec![ $( ($wire.to_string(), ParamField::to_value(&self.$field)), )* ];
                list.extend(self.unknown.0.iter().cloned());
                ParamList(list)
            }
        }

        impl fmt::Display for $name {
            /// Writes the message the way rcssserver does: `(head (name value)(name value)...)`.
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(concat!("(", $head, " "))?;
                $( write!(f, "({} {})", $wire, ParamField::to_value(&self.$field))?; )*
                for (n, v) in &self.unknown.0 {
                    write!(f, "({n} {v})")?;
                }
                f.write_str(")")
            }
        }
    };
}

param_struct! {
    /// `(server_param ...)`: the server's configuration, sent once after init.
    /// Field names are the wire names with units added (`_m`, `_deg`, `_ms`, `_s`,
    /// `_cycles`, `_m_per_cycle`, `_m_per_cycle2`); dimensionless factors keep their name.
    ServerParams, "server_param" {
        audio_cut_dist_m: real = 50.0, "audio_cut_dist";
        auto_mode: flag = false, "auto_mode";
        back_dash_rate: real = 0.7, "back_dash_rate";
        back_passes: flag = true, "back_passes";
        ball_accel_max_m_per_cycle2: real = 2.7, "ball_accel_max";
        ball_decay: real = 0.94, "ball_decay";
        ball_rand: real = 0.05, "ball_rand";
        ball_size_m: real = 0.085, "ball_size";
        ball_speed_max_m_per_cycle: real = 3.0, "ball_speed_max";
        ball_stuck_area_m: real = 3.0, "ball_stuck_area";
        ball_weight: real = 0.2, "ball_weight";
        catch_ban_cycles: int = 5, "catch_ban_cycle";
        catch_probability: real = 1.0, "catch_probability";
        catchable_area_l_m: real = 1.2, "catchable_area_l";
        catchable_area_w_m: real = 1.0, "catchable_area_w";
        ckick_margin_m: real = 1.0, "ckick_margin";
        clang_advice_win: int = 1, "clang_advice_win";
        clang_define_win: int = 1, "clang_define_win";
        clang_del_win: int = 1, "clang_del_win";
        clang_info_win: int = 1, "clang_info_win";
        clang_mess_delay_cycles: int = 50, "clang_mess_delay";
        clang_mess_per_cycle: int = 1, "clang_mess_per_cycle";
        clang_meta_win: int = 1, "clang_meta_win";
        clang_rule_win: int = 1, "clang_rule_win";
        clang_win_size: int = 300, "clang_win_size";
        coach: flag = false, "coach";
        coach_port: int = 6301, "coach_port";
        coach_w_referee: flag = true, "coach_w_referee";
        connect_wait_cycles: int = 300, "connect_wait";
        control_radius_m: real = 2.0, "control_radius";
        dash_angle_step_deg: real = 1.0, "dash_angle_step";
        dash_power_rate: real = 0.006, "dash_power_rate";
        dist_noise_rate: real = 0.0125, "dist_noise_rate";
        drop_ball_time_cycles: int = 100, "drop_ball_time";
        effort_dec: real = 0.005, "effort_dec";
        effort_dec_thr: real = 0.3, "effort_dec_thr";
        effort_inc: real = 0.01, "effort_inc";
        effort_inc_thr: real = 0.6, "effort_inc_thr";
        effort_init: real = 1.0, "effort_init";
        effort_min: real = 0.6, "effort_min";
        extra_half_time_s: int = 100, "extra_half_time";
        extra_stamina: real = 50.0, "extra_stamina";
        fixed_teamname_l: text = "", "fixed_teamname_l";
        fixed_teamname_r: text = "", "fixed_teamname_r";
        focus_dist_noise_rate: real = 0.0125, "focus_dist_noise_rate";
        forbid_kick_off_offside: flag = true, "forbid_kick_off_offside";
        foul_cycles: int = 5, "foul_cycles";
        foul_detect_probability: real = 0.5, "foul_detect_probability";
        foul_exponent: real = 10.0, "foul_exponent";
        free_kick_faults: flag = true, "free_kick_faults";
        freeform_send_period_cycles: int = 20, "freeform_send_period";
        freeform_wait_period_cycles: int = 600, "freeform_wait_period";
        fullstate_l: flag = false, "fullstate_l";
        fullstate_r: flag = false, "fullstate_r";
        game_log_compression: int = 0, "game_log_compression";
        game_log_dated: flag = false, "game_log_dated";
        game_log_dir: text = "./logs", "game_log_dir";
        game_log_fixed: flag = true, "game_log_fixed";
        game_log_fixed_name: text = "rcssserver", "game_log_fixed_name";
        game_log_version: int = 6, "game_log_version";
        game_logging: flag = true, "game_logging";
        game_over_wait_cycles: int = 100, "game_over_wait";
        goal_width_m: real = 14.02, "goal_width";
        goalie_max_moves: int = 2, "goalie_max_moves";
        golden_goal: flag = false, "golden_goal";
        half_time_s: int = 300, "half_time";
        hear_decay: int = 1, "hear_decay";
        hear_inc: int = 1, "hear_inc";
        hear_max: int = 1, "hear_max";
        illegal_defense_dist_x_m: real = 16.5, "illegal_defense_dist_x";
        illegal_defense_duration_cycles: int = 20, "illegal_defense_duration";
        illegal_defense_number: int = 0, "illegal_defense_number";
        illegal_defense_width_m: real = 40.32, "illegal_defense_width";
        inertia_moment: real = 5.0, "inertia_moment";
        keepaway: flag = false, "keepaway";
        keepaway_length_m: real = 20.0, "keepaway_length";
        keepaway_log_dated: flag = true, "keepaway_log_dated";
        keepaway_log_dir: text = "./", "keepaway_log_dir";
        keepaway_log_fixed: flag = false, "keepaway_log_fixed";
        keepaway_log_fixed_name: text = "rcssserver", "keepaway_log_fixed_name";
        keepaway_logging: flag = false, "keepaway_logging";
        keepaway_start: int = -1, "keepaway_start";
        keepaway_width_m: real = 20.0, "keepaway_width";
        kick_off_wait_cycles: int = 100, "kick_off_wait";
        kick_power_rate: real = 0.027, "kick_power_rate";
        kick_rand: real = 0.1, "kick_rand";
        kick_rand_factor_l: real = 1.0, "kick_rand_factor_l";
        kick_rand_factor_r: real = 1.0, "kick_rand_factor_r";
        kickable_margin_m: real = 0.7, "kickable_margin";
        land_dist_noise_rate: real = 0.00125, "land_dist_noise_rate";
        land_focus_dist_noise_rate: real = 0.00125, "land_focus_dist_noise_rate";
        landmark_file: text = "~/.rcssserver-landmark.xml", "landmark_file";
        log_date_format: text = "%Y%m%d%H%M%S-", "log_date_format";
        log_times: flag = false, "log_times";
        max_back_tackle_power: real = 0.0, "max_back_tackle_power";
        max_catch_angle_deg: real = 90.0, "max_catch_angle";
        max_dash_angle_deg: real = 180.0, "max_dash_angle";
        max_dash_power: real = 100.0, "max_dash_power";
        max_goal_kicks: int = 3, "max_goal_kicks";
        max_tackle_power: real = 100.0, "max_tackle_power";
        maxmoment_deg: real = 180.0, "maxmoment";
        maxneckang_deg: real = 90.0, "maxneckang";
        maxneckmoment_deg: real = 180.0, "maxneckmoment";
        maxpower: real = 100.0, "maxpower";
        min_catch_angle_deg: real = -90.0, "min_catch_angle";
        min_dash_angle_deg: real = -180.0, "min_dash_angle";
        min_dash_power: real = 0.0, "min_dash_power";
        minmoment_deg: real = -180.0, "minmoment";
        minneckang_deg: real = -90.0, "minneckang";
        minneckmoment_deg: real = -180.0, "minneckmoment";
        minpower: real = -100.0, "minpower";
        nr_extra_halfs: int = 2, "nr_extra_halfs";
        nr_normal_halfs: int = 2, "nr_normal_halfs";
        offside_active_area_size_m: real = 2.5, "offside_active_area_size";
        offside_kick_margin_m: real = 9.15, "offside_kick_margin";
        olcoach_port: int = 6302, "olcoach_port";
        old_coach_hear: flag = false, "old_coach_hear";
        pen_allow_mult_kicks: flag = true, "pen_allow_mult_kicks";
        pen_before_setup_wait_cycles: int = 10, "pen_before_setup_wait";
        pen_coach_moves_players: flag = true, "pen_coach_moves_players";
        pen_dist_x_m: real = 42.5, "pen_dist_x";
        pen_max_extra_kicks: int = 5, "pen_max_extra_kicks";
        pen_max_goalie_dist_x_m: real = 14.0, "pen_max_goalie_dist_x";
        pen_nr_kicks: int = 5, "pen_nr_kicks";
        pen_random_winner: flag = false, "pen_random_winner";
        pen_ready_wait_cycles: int = 10, "pen_ready_wait";
        pen_setup_wait_cycles: int = 70, "pen_setup_wait";
        pen_taken_wait_cycles: int = 150, "pen_taken_wait";
        penalty_shoot_outs: flag = true, "penalty_shoot_outs";
        player_accel_max_m_per_cycle2: real = 1.0, "player_accel_max";
        player_decay: real = 0.4, "player_decay";
        player_rand: real = 0.1, "player_rand";
        player_size_m: real = 0.3, "player_size";
        player_speed_max_m_per_cycle: real = 1.05, "player_speed_max";
        player_speed_max_min_m_per_cycle: real = 0.75, "player_speed_max_min";
        player_weight: real = 60.0, "player_weight";
        point_to_ban_cycles: int = 5, "point_to_ban";
        point_to_duration_cycles: int = 20, "point_to_duration";
        port: int = 6300, "port";
        prand_factor_l: real = 1.0, "prand_factor_l";
        prand_factor_r: real = 1.0, "prand_factor_r";
        profile: flag = false, "profile";
        proper_goal_kicks: flag = false, "proper_goal_kicks";
        quantize_step: real = 0.1, "quantize_step";
        quantize_step_l: real = 0.01, "quantize_step_l";
        record_messages: flag = false, "record_messages";
        recover_dec: real = 0.002, "recover_dec";
        recover_dec_thr: real = 0.3, "recover_dec_thr";
        recover_init: real = 1.0, "recover_init";
        recover_min: real = 0.5, "recover_min";
        recv_step_ms: int = 10, "recv_step";
        red_card_probability: real = 0.0, "red_card_probability";
        say_coach_cnt_max: int = 128, "say_coach_cnt_max";
        say_coach_msg_size: int = 128, "say_coach_msg_size";
        say_msg_size: int = 10, "say_msg_size";
        send_comms: flag = false, "send_comms";
        send_step_ms: int = 150, "send_step";
        send_vi_step_ms: int = 100, "send_vi_step";
        sense_body_step_ms: int = 100, "sense_body_step";
        side_dash_rate: real = 0.4, "side_dash_rate";
        simulator_step_ms: int = 100, "simulator_step";
        slow_down_factor: int = 1, "slow_down_factor";
        slowness_on_top_for_left_team: real = 1.0, "slowness_on_top_for_left_team";
        slowness_on_top_for_right_team: real = 1.0, "slowness_on_top_for_right_team";
        stamina_capacity: real = 130600.0, "stamina_capacity";
        stamina_inc_max: real = 45.0, "stamina_inc_max";
        stamina_max: real = 8000.0, "stamina_max";
        start_goal_l: int = 0, "start_goal_l";
        start_goal_r: int = 0, "start_goal_r";
        stopped_ball_vel_m_per_cycle: real = 0.01, "stopped_ball_vel";
        synch_micro_sleep_us: int = 1, "synch_micro_sleep";
        synch_mode: flag = true, "synch_mode";
        synch_offset_ms: int = 60, "synch_offset";
        synch_see_offset_ms: int = 0, "synch_see_offset";
        tackle_back_dist_m: real = 0.0, "tackle_back_dist";
        tackle_cycles: int = 10, "tackle_cycles";
        tackle_dist_m: real = 2.0, "tackle_dist";
        tackle_exponent: real = 6.0, "tackle_exponent";
        tackle_power_rate: real = 0.027, "tackle_power_rate";
        tackle_rand_factor: real = 2.0, "tackle_rand_factor";
        tackle_width_m: real = 1.25, "tackle_width";
        team_actuator_noise: flag = false, "team_actuator_noise";
        team_l_start: text = "", "team_l_start";
        team_r_start: text = "", "team_r_start";
        text_log_compression: int = 0, "text_log_compression";
        text_log_dated: flag = false, "text_log_dated";
        text_log_dir: text = "./logs", "text_log_dir";
        text_log_fixed: flag = true, "text_log_fixed";
        text_log_fixed_name: text = "rcssserver", "text_log_fixed_name";
        text_logging: flag = true, "text_logging";
        use_offside: flag = true, "use_offside";
        verbose: int = 0, "verbose";
        visible_angle_deg: real = 90.0, "visible_angle";
        visible_distance_m: real = 3.0, "visible_distance";
        wind_ang_deg: real = 0.0, "wind_ang";
        wind_dir_deg: real = 0.0, "wind_dir";
        wind_force: real = 0.0, "wind_force";
        wind_none: flag = false, "wind_none";
        wind_rand: real = 0.0, "wind_rand";
        wind_random: flag = false, "wind_random";
    }
}

param_struct! {
    /// `(player_param ...)`: how heterogeneous player types are drawn.
    PlayerParams, "player_param" {
        allow_mult_default_type: flag = false, "allow_mult_default_type";
        catchable_area_l_stretch_max: real = 1.3, "catchable_area_l_stretch_max";
        catchable_area_l_stretch_min: real = 1.0, "catchable_area_l_stretch_min";
        dash_power_rate_delta_max: real = 0.0, "dash_power_rate_delta_max";
        dash_power_rate_delta_min: real = 0.0, "dash_power_rate_delta_min";
        effort_max_delta_factor: real = -0.004, "effort_max_delta_factor";
        effort_min_delta_factor: real = -0.004, "effort_min_delta_factor";
        extra_stamina_delta_max: real = 50.0, "extra_stamina_delta_max";
        extra_stamina_delta_min: real = 0.0, "extra_stamina_delta_min";
        foul_detect_probability_delta_factor: real = 0.0, "foul_detect_probability_delta_factor";
        inertia_moment_delta_factor: real = 25.0, "inertia_moment_delta_factor";
        kick_power_rate_delta_max: real = 0.0, "kick_power_rate_delta_max";
        kick_power_rate_delta_min: real = 0.0, "kick_power_rate_delta_min";
        kick_rand_delta_factor: real = 1.0, "kick_rand_delta_factor";
        kickable_margin_delta_max: real = 0.1, "kickable_margin_delta_max";
        kickable_margin_delta_min: real = -0.1, "kickable_margin_delta_min";
        new_dash_power_rate_delta_max: real = 0.0008, "new_dash_power_rate_delta_max";
        new_dash_power_rate_delta_min: real = -0.0012, "new_dash_power_rate_delta_min";
        new_stamina_inc_max_delta_factor: real = -6000.0, "new_stamina_inc_max_delta_factor";
        player_decay_delta_max: real = 0.1, "player_decay_delta_max";
        player_decay_delta_min: real = -0.1, "player_decay_delta_min";
        player_size_delta_factor: real = -100.0, "player_size_delta_factor";
        player_speed_max_delta_max: real = 0.0, "player_speed_max_delta_max";
        player_speed_max_delta_min: real = 0.0, "player_speed_max_delta_min";
        player_types: int = 18, "player_types";
        pt_max: int = 1, "pt_max";
        random_seed: int = -1, "random_seed";
        stamina_inc_max_delta_factor: real = 0.0, "stamina_inc_max_delta_factor";
        subs_max: int = 3, "subs_max";
    }
}

param_struct! {
    /// `(player_type (id N) ...)`: one heterogeneous player type (v18+ adds the
    /// observation-length and noise-rate fields; a v15 message leaves them at their defaults).
    PlayerType, "player_type" {
        id: int = 0, "id";
        player_speed_max_m_per_cycle: real = 1.05, "player_speed_max";
        stamina_inc_max: real = 45.0, "stamina_inc_max";
        player_decay: real = 0.4, "player_decay";
        inertia_moment: real = 5.0, "inertia_moment";
        dash_power_rate: real = 0.006, "dash_power_rate";
        player_size_m: real = 0.3, "player_size";
        kickable_margin_m: real = 0.7, "kickable_margin";
        kick_rand: real = 0.1, "kick_rand";
        extra_stamina: real = 50.0, "extra_stamina";
        effort_max: real = 1.0, "effort_max";
        effort_min: real = 0.6, "effort_min";
        kick_power_rate: real = 0.027, "kick_power_rate";
        foul_detect_probability: real = 0.5, "foul_detect_probability";
        catchable_area_l_stretch: real = 1.0, "catchable_area_l_stretch";
        unum_far_length_m: real = 20.0, "unum_far_length";
        unum_too_far_length_m: real = 40.0, "unum_too_far_length";
        team_far_length_m: real = 125.096, "team_far_length";
        team_too_far_length_m: real = 125.096, "team_too_far_length";
        player_max_observation_length_m: real = 125.096, "player_max_observation_length";
        ball_vel_far_length_m: real = 20.0, "ball_vel_far_length";
        ball_vel_too_far_length_m: real = 40.0, "ball_vel_too_far_length";
        ball_max_observation_length_m: real = 125.096, "ball_max_observation_length";
        flag_chg_far_length_m: real = 20.0, "flag_chg_far_length";
        flag_chg_too_far_length_m: real = 40.0, "flag_chg_too_far_length";
        flag_max_observation_length_m: real = 125.096, "flag_max_observation_length";
        dist_noise_rate: real = 0.0125, "dist_noise_rate";
        focus_dist_noise_rate: real = 0.0125, "focus_dist_noise_rate";
        land_dist_noise_rate: real = 0.00125, "land_dist_noise_rate";
        land_focus_dist_noise_rate: real = 0.00125, "land_focus_dist_noise_rate";
    }
}
