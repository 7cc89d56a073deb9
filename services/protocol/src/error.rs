//! The codec's error type: every failure names the offending input and what was expected.

/// Why a message or command could not be parsed.
///
/// Parsing never panics; any byte string gives either a value or one of these.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ParseError {
    /// The input did not match the grammar at `offset`.
    #[error("byte {offset}: expected {expected}, got `{excerpt}`")]
    Unexpected {
        /// Byte offset into the parsed message where the problem starts.
        offset: usize,
        /// What the grammar wanted there.
        expected: &'static str,
        /// Up to 40 bytes of the input from `offset` (lossy UTF-8), or `end of input`.
        excerpt: String,
    },
    /// A well-formed server message whose head word this codec does not know.
    #[error("unknown server message `{name}`")]
    UnknownMessage {
        /// The head word, e.g. of a message a newer server added.
        name: String,
    },
    /// A trainer `change_mode` naming no known play mode (the real server answers
    /// `(error illegal_mode)`).
    #[error("unknown play mode `{name}`")]
    UnknownPlayMode {
        /// The word given as the play mode.
        name: String,
    },
    /// A player `init` / `reconnect` whose team name breaks the server's rule (the real
    /// server answers `(error illegal_teamname)`).
    #[error("illegal team name `{name}`: expected 1 to 15 of [-+_a-zA-Z0-9]")]
    IllegalTeamName {
        /// The name given.
        name: String,
    },
    /// A well-formed client command whose head word this codec does not know
    /// (the real server answers `(error unknown_command)`).
    #[error("unknown command `{name}`")]
    UnknownCommand {
        /// The head word, e.g. `jump`.
        name: String,
    },
}

impl ParseError {
    /// The reply the real rcssserver sends to a client whose command failed this way:
    /// `unknown_command` for an unknown head word, `illegal_mode` for an unknown play mode,
    /// `illegal_teamname` for a bad team name at init, `illegal_command_form` otherwise.
    pub fn server_reply(&self) -> crate::ServerMessage {
        match self {
            ParseError::UnknownCommand { .. } => {
                crate::ServerMessage::Error(crate::ServerError::UnknownCommand)
            }
            ParseError::IllegalTeamName { .. } => {
                crate::ServerMessage::Error(crate::ServerError::IllegalTeamname)
            }
            ParseError::UnknownPlayMode { .. } => {
                crate::ServerMessage::Error(crate::ServerError::IllegalMode)
            }
            _ => crate::ServerMessage::Error(crate::ServerError::IllegalCommandForm),
        }
    }
}
