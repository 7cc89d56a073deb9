//! The parameter messages sent after an init, as the real rcssserver 19 sent them in the
//! reference captures (`data/`, copied from `shared/reference/samples/`): `server_param`,
//! `player_param` and the 18 `player_type`s, in the v19 layout for protocol 18+ clients and
//! the v15 layout (fewer parameters) for older ones.
//!
//! The heterogeneous types are generated from `player::random_seed` as rcssserver generates
//! them (`touchline_sim::hetero`) and printed in the capture's layout; the captures' own types
//! check the generator (the tests below).

const SERVER_PARAM_V19: &str = include_str!("../../data/server_param_v19.txt");
const PLAYER_PARAM_V19: &str = include_str!("../../data/player_param_v19.txt");
const PLAYER_TYPES_V19: &str = include_str!("../../data/player_types_v19.txt");
const SERVER_PARAM_V15: &str = include_str!("../../data/server_param_v15.txt");
const PLAYER_PARAM_V15: &str = include_str!("../../data/player_param_v15.txt");
const PLAYER_TYPES_V15: &str = include_str!("../../data/player_types_v15.txt");
/// The `player::random_seed` of the v19 capture (its `player_param` names it).
const REFERENCE_SEED_V19: i64 = 1_797_058_921;

use touchline_sim as sim;

/// Parameter values a server was started with, by rcssserver's names (`server::half_time=300`
/// is `("half_time", "300")`), as they are written in the parameter messages.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ParamOverrides {
    /// `server::NAME=VALUE`.
    pub server: Vec<(String, String)>,
    /// `player::NAME=VALUE`.
    pub player: Vec<(String, String)>,
}

impl ParamOverrides {
    /// `server::NAME=VALUE` options only, as (name, value) pairs.
    pub fn server_options(options: &[(&str, &str)]) -> ParamOverrides {
        ParamOverrides {
            server: options
                .iter()
                .map(|(n, v)| (n.to_string(), v.to_string()))
                .collect(),
            player: Vec::new(),
        }
    }

    /// The number `server::NAME` was started with, if it was given one.
    pub(crate) fn server_number(&self, name: &str) -> Option<f64> {
        self.server
            .iter()
            .find(|(n, _)| n == name)
            .and_then(|(_, v)| v.parse::<f64>().ok())
    }

    /// `text` with each `(NAME OLD)` of `values` replaced by `(NAME NEW)`.
    fn apply(&self, text: &str, values: &[(String, String)]) -> String {
        let mut out = text.to_string();
        for (name, value) in values {
            let key = format!("({name} ");
            if let Some(start) = out.find(&key) {
                let from = start + key.len();
                if let Some(len) = out[from..].find(')') {
                    out.replace_range(from..from + len, value);
                }
            }
        }
        out
    }

    /// Every parameter name of rcssserver 19's `server_param` and `player_param` messages,
    /// with its value in the reference run (what `server::NAME=VALUE` may name).
    pub fn known() -> ParamOverrides {
        let pairs = |text: &str| -> Vec<(String, String)> {
            let body = text.trim();
            let body = body.strip_suffix(')').unwrap_or(body);
            body.split('(')
                .skip(2)
                .filter_map(|item| {
                    let item = item.trim().trim_end_matches(')');
                    let (name, value) = item.split_once(' ')?;
                    Some((name.to_string(), value.to_string()))
                })
                .collect()
        };
        ParamOverrides {
            server: pairs(SERVER_PARAM_V19),
            player: pairs(PLAYER_PARAM_V19),
        }
    }
}

/// The parameter messages, in the order the real server sends them.
#[derive(Debug, Clone)]
pub(crate) struct ParamTexts {
    /// `server_param`, `player_param`, then `player_type` 0..17, each one datagram's text.
    pub(crate) messages: Vec<String>,
}

impl ParamTexts {
    /// The messages for a client of protocol `v18_plus` or older, with `synch_mode` as this
    /// server runs, and the reference run's player types (its seed, the default ranges).
    pub(crate) fn new(v18_plus: bool, synch: bool) -> Self {
        let types = default_types(REFERENCE_SEED_V19);
        let overrides = ParamOverrides {
            server: Vec::new(),
            player: vec![("random_seed".to_string(), REFERENCE_SEED_V19.to_string())],
        };
        Self::with_overrides(v18_plus, synch, &overrides, &types)
    }

    /// The messages with `overrides` written over the captured values, so clients read the
    /// values the server was started with (`server::NAME=VALUE`), and `types` as the
    /// `player_type`s.
    pub(crate) fn with_overrides(
        v18_plus: bool,
        synch: bool,
        overrides: &ParamOverrides,
        types: &[sim::PlayerType],
    ) -> Self {
        let (server, player, captured_types) = if v18_plus {
            (SERVER_PARAM_V19, PLAYER_PARAM_V19, PLAYER_TYPES_V19)
        } else {
            (SERVER_PARAM_V15, PLAYER_PARAM_V15, PLAYER_TYPES_V15)
        };
        // The captures come from a synch-mode run.
        let server = if synch {
            server.trim().to_string()
        } else {
            server.trim().replace("(synch_mode 1)", "(synch_mode 0)")
        };
        let server = overrides.apply(&server, &overrides.server);
        let player = overrides.apply(player.trim(), &overrides.player);
        let mut messages = vec![server, player];
        messages.extend(player_type_texts(captured_types, types));
        Self { messages }
    }
}

/// rcssserver 19's types for `seed` with the default ranges and parameters.
fn default_types(seed: i64) -> Vec<sim::PlayerType> {
    let hetero = sim::hetero::HeteroParams {
        random_seed: seed,
        ..sim::hetero::HeteroParams::default()
    };
    sim::hetero::generate(
        &sim::PlayerType::default_type(),
        &sim::ServerParams::v19(),
        &hetero,
    )
}

/// The `(player_type ...)` texts of `generated`, in the layout of `captured` (the reference
/// run's types of that protocol): the generated values of the 14 drawn parameters, then the
/// observation parameters every type shares, as type 0 of the capture has them.
fn player_type_texts(captured: &str, generated: &[sim::PlayerType]) -> Vec<String> {
    let first = captured
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty())
        .unwrap_or("");
    let marker = "(catchable_area_l_stretch ";
    let shared = first
        .find(marker)
        .and_then(|at| first[at..].find(')').map(|end| &first[at + end + 1..]))
        .unwrap_or(")");
    generated
        .iter()
        .map(|t| {
            let mut out = format!("(player_type (id {})", t.id);
            for (name, value) in [
                ("player_speed_max", t.player_speed_max),
                ("stamina_inc_max", t.stamina_inc_max),
                ("player_decay", t.player_decay),
                ("inertia_moment", t.inertia_moment),
                ("dash_power_rate", t.dash_power_rate),
                ("player_size", t.player_size),
                ("kickable_margin", t.kickable_margin),
                ("kick_rand", t.kick_rand),
                ("extra_stamina", t.extra_stamina),
                ("effort_max", t.effort_max),
                ("effort_min", t.effort_min),
                ("kick_power_rate", t.kick_power_rate),
                ("foul_detect_probability", t.foul_detect_probability),
                ("catchable_area_l_stretch", t.catchable_area_l_stretch),
            ] {
                out.push('(');
                out.push_str(name);
                out.push(' ');
                sim::quantize::write_g6(&mut out, value);
                out.push(')');
            }
            out.push_str(shared);
            out
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_protocol::ServerMessage;

    fn check_generated_types_match_capture(captured: &str, seed: i64) {
        let types = default_types(seed);
        let want: Vec<&str> = captured
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect();
        let got = player_type_texts(captured, &types);
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(&want) {
            assert_eq!(g, w);
        }
    }

    #[test]
    fn generated_types_are_the_real_servers_for_its_seed() {
        // Each capture's player_param names the seed its types were drawn from.
        for (params, types) in [
            (PLAYER_PARAM_V19, PLAYER_TYPES_V19),
            (PLAYER_PARAM_V15, PLAYER_TYPES_V15),
        ] {
            let seed: i64 = params
                .split("(random_seed ")
                .nth(1)
                .and_then(|s| s.split(')').next())
                .and_then(|s| s.parse().ok())
                .unwrap();
            check_generated_types_match_capture(types, seed);
        }
    }

    #[test]
    fn every_parameter_message_parses_and_types_are_numbered() {
        for v18 in [false, true] {
            for synch in [false, true] {
                let t = ParamTexts::new(v18, synch);
                assert_eq!(t.messages.len(), 20);
                for (i, m) in t.messages.iter().enumerate() {
                    let parsed = ServerMessage::parse(m.as_bytes()).unwrap();
                    if i >= 2 {
                        let ServerMessage::PlayerType(pt) = parsed else {
                            panic!("message {i} is not a player_type: {m}")
                        };
                        assert_eq!(pt.id as usize, i - 2);
                    }
                }
                let want = if synch {
                    "(synch_mode 1)"
                } else {
                    "(synch_mode 0)"
                };
                assert!(t.messages[0].contains(want));
            }
        }
    }
}
