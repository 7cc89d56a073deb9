//! The detectors' thresholds: one serde struct, loadable from TOML or JSON by the binary, with
//! defaults justified in `ARCHITECTURE.md`, section `services/flaws` (rcssserver's type-0
//! player parameters).

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// The Table 2 attributes the learned rules read (the paper's percept): `no-effect` compares
/// these, so a change the rules cannot perceive does not count as a change (§4.1).
pub use touchline_agent::attributes::TABLE2_ATTRIBUTES;

/// Thresholds of every detector. Unknown fields are refused so that a misspelt threshold is
/// an error rather than silently the default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FlawConfig {
    /// Ball-to-player centre distance up to which the ball is kickable, metres
    /// (`player_size + ball_size + kickable_margin` = 0.3 + 0.085 + 0.7).
    pub kickable_dist_m: f64,
    /// `kick-forever`: this many consecutive kicks at an unkickable ball make a flaw.
    pub kick_min_cycles: u32,
    /// `turn-cycle`: accumulated net body turn that makes a loop, degrees.
    pub turn_min_deg: f64,
    /// `turn-cycle`: a turning stretch ends when the player is this far from where it began,
    /// metres (something other than its own turning moved it).
    pub turn_max_displacement_m: f64,
    /// `collision-stuck`: player centres this close count as in contact, metres
    /// (touching is `2 * player_size` = 0.6).
    pub contact_dist_m: f64,
    /// `collision-stuck`: a dashing stretch in contact ends when the player is this far from
    /// where it began, metres.
    pub collision_max_displacement_m: f64,
    /// `collision-stuck`: this many consecutive dashes in contact without getting away make
    /// a flaw.
    pub collision_min_cycles: u32,
    /// `no-effect`: this many consecutive cycles of the same action over an unchanged
    /// percept make a flaw.
    pub no_effect_min_cycles: u32,
    /// `no-effect`: two values of an attribute closer than this are the same (metres or
    /// degrees; below the `see` quantum of 0.1 m and 1°, so any perceived change counts).
    pub no_effect_tolerance: f64,
    /// `no-effect`: the percept attributes compared; absent ones are skipped.
    pub no_effect_attributes: Vec<String>,
}

impl Default for FlawConfig {
    fn default() -> Self {
        FlawConfig {
            kickable_dist_m: touchline_sim::PlayerType::default_type()
                .kickable_area(&touchline_sim::ServerParams::default()),
            kick_min_cycles: 5,
            turn_min_deg: 360.0,
            turn_max_displacement_m: 2.0,
            contact_dist_m: 0.8,
            collision_max_displacement_m: 0.5,
            collision_min_cycles: 10,
            no_effect_min_cycles: 10,
            no_effect_tolerance: 0.05,
            no_effect_attributes: TABLE2_ATTRIBUTES.iter().map(|s| s.to_string()).collect(),
        }
    }
}

/// A threshold that makes no sense.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("flaw config: `{field}` is {value}, expected {expected}")]
pub struct ConfigError {
    /// The offending field.
    pub field: &'static str,
    /// Its value, as text.
    pub value: String,
    /// What it must be.
    pub expected: &'static str,
}

impl FlawConfig {
    /// Checks every threshold; the detectors assume a valid config.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let positive = [
            ("kickable_dist_m", self.kickable_dist_m),
            ("turn_min_deg", self.turn_min_deg),
            ("turn_max_displacement_m", self.turn_max_displacement_m),
            ("contact_dist_m", self.contact_dist_m),
            (
                "collision_max_displacement_m",
                self.collision_max_displacement_m,
            ),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(ConfigError {
                    field,
                    value: value.to_string(),
                    expected: "a finite number above 0",
                });
            }
        }
        if !(self.no_effect_tolerance.is_finite() && self.no_effect_tolerance >= 0.0) {
            return Err(ConfigError {
                field: "no_effect_tolerance",
                value: self.no_effect_tolerance.to_string(),
                expected: "a finite number of at least 0",
            });
        }
        let counts = [
            ("kick_min_cycles", self.kick_min_cycles),
            ("collision_min_cycles", self.collision_min_cycles),
            ("no_effect_min_cycles", self.no_effect_min_cycles),
        ];
        for (field, value) in counts {
            if value == 0 {
                return Err(ConfigError {
                    field,
                    value: value.to_string(),
                    expected: "at least 1 cycle",
                });
            }
        }
        Ok(())
    }

    /// Parses and validates a JSON config (missing fields take their defaults).
    pub fn from_json(text: &str) -> Result<FlawConfig, ConfigTextError> {
        let config: FlawConfig = serde_json::from_str(text).map_err(ConfigTextError::Json)?;
        config.validate().map_err(ConfigTextError::Invalid)?;
        Ok(config)
    }

    /// The first 16 hex digits of the sha256 of the canonical JSON: stored with every flaw
    /// so that one can tell which thresholds found it.
    pub fn content_hash(&self) -> String {
        let json = serde_json::to_string(self).unwrap_or_default();
        let digest = Sha256::digest(json.as_bytes());
        digest.iter().take(8).map(|b| format!("{b:02x}")).collect()
    }
}

/// A config text that did not load.
#[derive(Debug, thiserror::Error)]
pub enum ConfigTextError {
    /// Not JSON of a [`FlawConfig`].
    #[error("flaw config json: {0}")]
    Json(serde_json::Error),
    /// Parsed but a threshold is out of range.
    #[error(transparent)]
    Invalid(ConfigError),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_partial_json_keeps_the_rest() {
        FlawConfig::default().validate().unwrap();
        let c = FlawConfig::from_json(r#"{"kick_min_cycles": 3}"#).unwrap();
        assert_eq!(c.kick_min_cycles, 3);
        assert_eq!(c.turn_min_deg, 360.0);
        assert_ne!(c.content_hash(), FlawConfig::default().content_hash());
        assert_eq!(FlawConfig::default().content_hash().len(), 16);
        let err = FlawConfig::from_json(r#"{"kick_min_cycle": 3}"#).unwrap_err();
        assert!(err.to_string().contains("kick_min_cycle"), "{err}");
        let err = FlawConfig::from_json(r#"{"contact_dist_m": -1}"#).unwrap_err();
        assert_eq!(
            err.to_string(),
            "flaw config: `contact_dist_m` is -1, expected a finite number above 0"
        );
    }
}
