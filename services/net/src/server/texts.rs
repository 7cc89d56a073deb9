//! The parameter messages sent after an init, as the real rcssserver 19 sent them in the
//! reference captures (`data/`, copied from `shared/reference/samples/`): `server_param`,
//! `player_param` and the 18 `player_type`s, in the v19 layout for protocol 18+ clients and
//! the v15 layout (fewer parameters) for older ones.
//!
//! The heterogeneous types 1..17 are the reference run's; the simulator plays every player as
//! type 0, which is also what the real server does when play starts by `(change_mode play_on)`
//! rather than a kick-off at time 0 (reference §3.4).

const SERVER_PARAM_V19: &str = include_str!("../../data/server_param_v19.txt");
const PLAYER_PARAM_V19: &str = include_str!("../../data/player_param_v19.txt");
const PLAYER_TYPES_V19: &str = include_str!("../../data/player_types_v19.txt");
const SERVER_PARAM_V15: &str = include_str!("../../data/server_param_v15.txt");
const PLAYER_PARAM_V15: &str = include_str!("../../data/player_param_v15.txt");
const PLAYER_TYPES_V15: &str = include_str!("../../data/player_types_v15.txt");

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
    /// server runs.
    pub(crate) fn new(v18_plus: bool, synch: bool) -> Self {
        Self::with_overrides(v18_plus, synch, &ParamOverrides::default())
    }

    /// [`ParamTexts::new`] with `overrides` written over the captured values, so clients read
    /// the values the server was started with (`server::NAME=VALUE`).
    pub(crate) fn with_overrides(v18_plus: bool, synch: bool, overrides: &ParamOverrides) -> Self {
        let (server, player, types) = if v18_plus {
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
        messages.extend(
            types
                .lines()
                .map(str::trim)
                .filter(|l| !l.is_empty())
                .map(str::to_string),
        );
        Self { messages }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_protocol::ServerMessage;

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
