//! Heterogeneous player types as rcssserver 19 generates them (`HeteroPlayer`): the
//! `player_param` trade-off ranges, a Mersenne twister seeded with `player::random_seed`, and
//! the per-team assignment at the first kick-off (reference §3.4).
//!
//! The draws reproduce the real server's numbers exactly for a given seed: rcssserver draws
//! each delta with `std::uniform_real_distribution<double>` over `std::mt19937`, which
//! libstdc++ computes from two 32-bit outputs (`generate_canonical`), and skips the draw when a
//! range is empty.

use crate::params::{PlayerType, ServerParams};
use std::collections::BTreeMap;

/// The `player_param` values that shape the types, named as rcssserver names them.
#[derive(Debug, Clone, PartialEq)]
pub struct HeteroParams {
    /// `player_types`: how many types, type 0 included.
    pub player_types: u32,
    /// `pt_max`: how many players of a team may have one non-default type.
    pub pt_max: u32,
    /// `subs_max`: substitutions a coach may make in a game.
    pub subs_max: u32,
    /// `allow_mult_default_type`: any number of type-0 players, and no assignment at kick-off.
    pub allow_mult_default_type: bool,
    /// `random_seed`: the types' seed (negative: the server picks one).
    pub random_seed: i64,
    /// `player_speed_max_delta_min` / `_max`.
    pub player_speed_max_delta: (f64, f64),
    /// `stamina_inc_max_delta_factor`.
    pub stamina_inc_max_delta_factor: f64,
    /// `player_decay_delta_min` / `_max`.
    pub player_decay_delta: (f64, f64),
    /// `inertia_moment_delta_factor`.
    pub inertia_moment_delta_factor: f64,
    /// `dash_power_rate_delta_min` / `_max`.
    pub dash_power_rate_delta: (f64, f64),
    /// `player_size_delta_factor`.
    pub player_size_delta_factor: f64,
    /// `new_dash_power_rate_delta_min` / `_max`.
    pub new_dash_power_rate_delta: (f64, f64),
    /// `new_stamina_inc_max_delta_factor`.
    pub new_stamina_inc_max_delta_factor: f64,
    /// `kickable_margin_delta_min` / `_max`.
    pub kickable_margin_delta: (f64, f64),
    /// `kick_rand_delta_factor`.
    pub kick_rand_delta_factor: f64,
    /// `extra_stamina_delta_min` / `_max`.
    pub extra_stamina_delta: (f64, f64),
    /// `effort_max_delta_factor`.
    pub effort_max_delta_factor: f64,
    /// `effort_min_delta_factor`.
    pub effort_min_delta_factor: f64,
    /// `kick_power_rate_delta_min` / `_max`.
    pub kick_power_rate_delta: (f64, f64),
    /// `foul_detect_probability_delta_factor`.
    pub foul_detect_probability_delta_factor: f64,
    /// `catchable_area_l_stretch_min` / `_max`.
    pub catchable_area_l_stretch: (f64, f64),
}

impl Default for HeteroParams {
    /// rcssserver 19's `player_param` defaults, with seed 0.
    fn default() -> Self {
        Self {
            player_types: 18,
            pt_max: 1,
            subs_max: 3,
            allow_mult_default_type: false,
            random_seed: 0,
            player_speed_max_delta: (0.0, 0.0),
            stamina_inc_max_delta_factor: 0.0,
            player_decay_delta: (-0.1, 0.1),
            inertia_moment_delta_factor: 25.0,
            dash_power_rate_delta: (0.0, 0.0),
            player_size_delta_factor: -100.0,
            new_dash_power_rate_delta: (-0.0012, 0.0008),
            new_stamina_inc_max_delta_factor: -6000.0,
            kickable_margin_delta: (-0.1, 0.1),
            kick_rand_delta_factor: 1.0,
            extra_stamina_delta: (0.0, 50.0),
            effort_max_delta_factor: -0.004,
            effort_min_delta_factor: -0.004,
            kick_power_rate_delta: (0.0, 0.0),
            foul_detect_probability_delta_factor: 0.0,
            catchable_area_l_stretch: (1.0, 1.3),
        }
    }
}

impl HeteroParams {
    /// Sets the parameter rcssserver calls `name` (`player::NAME=VALUE`). `Ok(false)` when it
    /// is not one of these; an error for a count that is not a whole number.
    pub fn set_by_name(&mut self, name: &str, value: f64) -> Result<bool, String> {
        if !value.is_finite() {
            return Err(format!("{name} takes a finite number, not {value}"));
        }
        let whole = |v: f64| -> Result<u32, String> {
            if v >= 0.0 && v.fract() == 0.0 && v <= f64::from(u32::MAX) {
                Ok(v as u32)
            } else {
                Err(format!("{name} takes a whole number of 0 or more, not {v}"))
            }
        };
        match name {
            "player_types" => {
                let n = whole(value)?;
                if n == 0 {
                    return Err("player_types takes at least 1 (type 0)".to_string());
                }
                self.player_types = n;
            }
            "pt_max" => self.pt_max = whole(value)?,
            "subs_max" => self.subs_max = whole(value)?,
            "allow_mult_default_type" => self.allow_mult_default_type = value != 0.0,
            "random_seed" => {
                if value.fract() != 0.0 || value.abs() > f64::from(i32::MAX) + 1.0 {
                    return Err(format!("random_seed takes a whole number, not {value}"));
                }
                self.random_seed = value as i64;
            }
            "player_speed_max_delta_min" => self.player_speed_max_delta.0 = value,
            "player_speed_max_delta_max" => self.player_speed_max_delta.1 = value,
            "stamina_inc_max_delta_factor" => self.stamina_inc_max_delta_factor = value,
            "player_decay_delta_min" => self.player_decay_delta.0 = value,
            "player_decay_delta_max" => self.player_decay_delta.1 = value,
            "inertia_moment_delta_factor" => self.inertia_moment_delta_factor = value,
            "dash_power_rate_delta_min" => self.dash_power_rate_delta.0 = value,
            "dash_power_rate_delta_max" => self.dash_power_rate_delta.1 = value,
            "player_size_delta_factor" => self.player_size_delta_factor = value,
            "new_dash_power_rate_delta_min" => self.new_dash_power_rate_delta.0 = value,
            "new_dash_power_rate_delta_max" => self.new_dash_power_rate_delta.1 = value,
            "new_stamina_inc_max_delta_factor" => self.new_stamina_inc_max_delta_factor = value,
            "kickable_margin_delta_min" => self.kickable_margin_delta.0 = value,
            "kickable_margin_delta_max" => self.kickable_margin_delta.1 = value,
            "kick_rand_delta_factor" => self.kick_rand_delta_factor = value,
            "extra_stamina_delta_min" => self.extra_stamina_delta.0 = value,
            "extra_stamina_delta_max" => self.extra_stamina_delta.1 = value,
            "effort_max_delta_factor" => self.effort_max_delta_factor = value,
            "effort_min_delta_factor" => self.effort_min_delta_factor = value,
            "kick_power_rate_delta_min" => self.kick_power_rate_delta.0 = value,
            "kick_power_rate_delta_max" => self.kick_power_rate_delta.1 = value,
            "foul_detect_probability_delta_factor" => {
                self.foul_detect_probability_delta_factor = value
            }
            "catchable_area_l_stretch_min" => self.catchable_area_l_stretch.0 = value,
            "catchable_area_l_stretch_max" => self.catchable_area_l_stretch.1 = value,
            _ => return Ok(false),
        }
        Ok(true)
    }
}

/// The 32-bit Mersenne twister (MT19937) with the standard seeding, as `std::mt19937`.
#[derive(Debug, Clone)]
pub struct Mt19937 {
    state: [u32; 624],
    index: usize,
}

impl Mt19937 {
    /// The generator `std::mt19937(seed)` starts as.
    pub fn new(seed: u32) -> Self {
        let mut state = [0u32; 624];
        state[0] = seed;
        for i in 1..624 {
            let prev = state[i - 1];
            state[i] = 1_812_433_253u32
                .wrapping_mul(prev ^ (prev >> 30))
                .wrapping_add(i as u32);
        }
        Self { state, index: 624 }
    }

    /// The next 32-bit output.
    pub fn next_u32(&mut self) -> u32 {
        if self.index >= 624 {
            self.twist();
        }
        let mut y = self.state[self.index];
        self.index += 1;
        y ^= y >> 11;
        y ^= (y << 7) & 0x9d2c_5680;
        y ^= (y << 15) & 0xefc6_0000;
        y ^ (y >> 18)
    }

    fn twist(&mut self) {
        for i in 0..624 {
            let y = (self.state[i] & 0x8000_0000) | (self.state[(i + 1) % 624] & 0x7fff_ffff);
            let mut next = self.state[(i + 397) % 624] ^ (y >> 1);
            if y & 1 != 0 {
                next ^= 0x9908_b0df;
            }
            self.state[i] = next;
        }
        self.index = 0;
    }

    /// `std::uniform_real_distribution<double>(low, high)` as libstdc++ draws it: a
    /// 53-bit `generate_canonical` from two outputs, scaled.
    pub fn uniform(&mut self, low: f64, high: f64) -> f64 {
        let lo = f64::from(self.next_u32());
        let hi = f64::from(self.next_u32());
        let two32 = 4_294_967_296.0;
        let mut canonical = (lo + hi * two32) / (two32 * two32);
        if canonical >= 1.0 {
            canonical = 1.0 - f64::EPSILON / 2.0;
        }
        canonical * (high - low) + low
    }
}

/// rcssserver's `EPS`, the tolerance of the speed check.
const EPS: f64 = 1.0e-10;
/// `player_speed_max_min`: the slowest real top speed a type may have.
const PLAYER_SPEED_MAX_MIN: f64 = 0.75;
/// rcssserver gives up after this many draws and uses the default type.
const MAX_TRIAL: u32 = 1000;

/// One delta of `HeteroPlayer::delta`: the low end, without a draw, for an empty range.
fn delta(rng: &mut Mt19937, range: (f64, f64)) -> f64 {
    let (mut lo, mut hi) = range;
    if lo == hi {
        return lo;
    }
    if lo > hi {
        std::mem::swap(&mut lo, &mut hi);
    }
    rng.uniform(lo, hi)
}

/// One non-default type, drawn until its real top speed is reachable (`HeteroPlayer()`).
fn draw_type(
    rng: &mut Mt19937,
    id: u32,
    base: &PlayerType,
    params: &ServerParams,
    hp: &HeteroParams,
) -> PlayerType {
    for _ in 0..MAX_TRIAL {
        let mut t = PlayerType { id, ..base.clone() };
        let d = delta(rng, hp.player_speed_max_delta);
        t.player_speed_max = base.player_speed_max + d;
        if t.player_speed_max <= 0.0 {
            continue;
        }
        t.stamina_inc_max = base.stamina_inc_max + d * hp.stamina_inc_max_delta_factor;
        if t.stamina_inc_max <= 0.0 {
            continue;
        }
        let d = delta(rng, hp.player_decay_delta);
        t.player_decay = base.player_decay + d;
        if t.player_decay <= 0.0 {
            continue;
        }
        t.inertia_moment = base.inertia_moment + d * hp.inertia_moment_delta_factor;
        if t.inertia_moment < 0.0 {
            continue;
        }
        let d = delta(rng, hp.dash_power_rate_delta);
        t.dash_power_rate = base.dash_power_rate + d;
        if t.dash_power_rate <= 0.0 {
            continue;
        }
        t.player_size = base.player_size + d * hp.player_size_delta_factor;
        if t.player_size <= 0.0 {
            continue;
        }
        let d = delta(rng, hp.new_dash_power_rate_delta);
        t.dash_power_rate = base.dash_power_rate + d;
        if t.dash_power_rate <= 0.0 {
            continue;
        }
        t.stamina_inc_max = base.stamina_inc_max + d * hp.new_stamina_inc_max_delta_factor;
        if t.stamina_inc_max <= 0.0 {
            continue;
        }
        let d = delta(rng, hp.kickable_margin_delta);
        t.kickable_margin = base.kickable_margin + d;
        if t.kickable_margin <= 0.0 {
            continue;
        }
        t.kick_rand = base.kick_rand + d * hp.kick_rand_delta_factor;
        if t.kick_rand < 0.0 {
            continue;
        }
        let d = delta(rng, hp.extra_stamina_delta);
        t.extra_stamina = base.extra_stamina + d;
        if t.extra_stamina < 0.0 {
            continue;
        }
        t.effort_max = params.effort_init + d * hp.effort_max_delta_factor;
        t.effort_min = base.effort_min + d * hp.effort_min_delta_factor;
        if t.effort_max <= 0.0 || t.effort_min <= 0.0 {
            continue;
        }
        let d = delta(rng, hp.kick_power_rate_delta);
        t.kick_power_rate = base.kick_power_rate + d;
        t.foul_detect_probability =
            base.foul_detect_probability + d * hp.foul_detect_probability_delta_factor;
        t.catchable_area_l_stretch = delta(rng, hp.catchable_area_l_stretch);
        let real_speed_max =
            (params.max_power * t.dash_power_rate * t.effort_max) / (1.0 - t.player_decay);
        if PLAYER_SPEED_MAX_MIN - EPS < real_speed_max && real_speed_max < t.player_speed_max + EPS
        {
            return t;
        }
    }
    PlayerType { id, ..base.clone() }
}

/// The types `0..player_types` rcssserver generates from `hp.random_seed`: type 0 is `base`,
/// the others drawn in id order from one stream.
pub fn generate(base: &PlayerType, params: &ServerParams, hp: &HeteroParams) -> Vec<PlayerType> {
    // rcssserver seeds the engine with the int seed, converted to the engine's word.
    let mut rng = Mt19937::new(hp.random_seed as i32 as u32);
    let mut types = vec![PlayerType {
        id: 0,
        ..base.clone()
    }];
    for id in 1..hp.player_types {
        types.push(draw_type(&mut rng, id, base, params, hp));
    }
    types
}

/// A team's players at the first kick-off as `Team::assignPlayerTypes` sees them: unum,
/// goalie, and the type a coach substituted in (None: never substituted).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TeamSlot {
    /// Uniform number.
    pub unum: u8,
    /// Whether the player is the goalie.
    pub goalie: bool,
    /// The type a coach chose for it before the kick-off.
    pub substituted: Option<u32>,
}

/// What `Team::assignPlayerTypes` does at the first kick-off.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct KickOffAssignment {
    /// (unum, type) for each player whose type changes.
    pub changes: Vec<(u8, u32)>,
    /// Players per type afterwards (key -1: never substituted), the team's counters from now.
    pub counts: BTreeMap<i64, i64>,
}

/// The types `Team::assignPlayerTypes` gives a team at the first kick-off: the goalie first,
/// then in order, each player without a coach's type (or with one used more than `pt_max`
/// times) takes the lowest type still free. No change when `allow_mult_default_type` is on
/// or the game has no halves (`halves` = normal, extra).
pub fn assign_at_kick_off(
    slots: &[TeamSlot],
    hp: &HeteroParams,
    halves: (u32, u32),
) -> KickOffAssignment {
    let mut counts: BTreeMap<i64, i64> = (-1..i64::from(hp.player_types)).map(|t| (t, 0)).collect();
    let key = |t: Option<u32>| t.map_or(-1, i64::from);
    for s in slots {
        *counts.entry(key(s.substituted)).or_default() += 1;
    }
    let mut out = KickOffAssignment {
        changes: Vec::new(),
        counts,
    };
    if hp.allow_mult_default_type || halves == (0, 0) {
        return out;
    }
    let pt_max = i64::from(hp.pt_max);
    let mut order: Vec<&TeamSlot> = slots.iter().filter(|s| s.goalie).collect();
    order.extend(slots.iter().filter(|s| !s.goalie));
    for s in order {
        let old = key(s.substituted);
        if old >= 0 && out.counts.get(&old).copied().unwrap_or(0) <= pt_max {
            continue;
        }
        let current = s.substituted.unwrap_or(0);
        let free = (0..hp.player_types)
            .find(|&t| out.counts.get(&i64::from(t)).copied().unwrap_or(0) < pt_max);
        if let Some(t) = free {
            *out.counts.entry(i64::from(t)).or_default() += 1;
            *out.counts.entry(old).or_default() -= 1;
            if current != t {
                out.changes.push((s.unum, t));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mt19937_matches_the_standard_sequence() {
        // The C++ standard requires the 10000th output of a default-seeded mt19937 (5489).
        let mut rng = Mt19937::new(5489);
        let mut v = 0;
        for _ in 0..10_000 {
            v = rng.next_u32();
        }
        assert_eq!(v, 4_123_659_995);
    }

    #[test]
    fn a_goalie_and_ten_players_get_types_zero_to_ten() {
        let slots: Vec<TeamSlot> = (1..=11)
            .map(|u| TeamSlot {
                unum: u,
                goalie: u == 1,
                substituted: None,
            })
            .collect();
        let changes = assign_at_kick_off(&slots, &HeteroParams::default(), (2, 2)).changes;
        // The goalie keeps type 0 (no message); 2..11 take 1..10.
        let want: Vec<(u8, u32)> = (2..=11).map(|u| (u, u32::from(u) - 1)).collect();
        assert_eq!(changes, want);
    }

    #[test]
    fn a_coach_choice_is_kept_and_skipped_by_the_others() {
        let mut slots: Vec<TeamSlot> = (1..=3)
            .map(|u| TeamSlot {
                unum: u,
                goalie: false,
                substituted: None,
            })
            .collect();
        slots[2].substituted = Some(1);
        let changes = assign_at_kick_off(&slots, &HeteroParams::default(), (2, 2)).changes;
        assert_eq!(changes, vec![(2, 2)]);
        let mult = HeteroParams {
            allow_mult_default_type: true,
            ..HeteroParams::default()
        };
        assert!(assign_at_kick_off(&slots, &mult, (2, 2)).changes.is_empty());
    }
}
