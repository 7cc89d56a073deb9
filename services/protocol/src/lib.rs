//! Pure codec for the rcssserver text protocol (versions 15 and 19): parsing what a server
//! sends and formatting what a client or trainer sends, and the other way round for an
//! embedded server. No sockets, no I/O, never panics on input.
//!
//! Both directions, both roles:
//!
//! | direction | type | parse | format |
//! |---|---|---|---|
//! | server -> player / trainer | [`ServerMessage`] (and the fast [`See::parse_into`]) | client | embedded server |
//! | player -> server | [`PlayerCommand`] | embedded server | client |
//! | trainer -> server | [`TrainerCommand`] | embedded server | client |
//!
//! Every value formats with [`std::fmt::Display`] (`to_string()`), and `to_datagram()` adds
//! the NUL terminator rcssserver uses. Numbers are written as the shortest decimal that reads
//! back to the same `f64` ([`Num`]), so format-then-parse is the identity.
//!
//! ```
//! use touchline_protocol::{PlayerCommand, ServerMessage, ObjectName};
//!
//! let msg = ServerMessage::parse(b"(see 8 ((b) 10 -13 0 0) ((p \"Opp\" 1) 14.9 -2 0 0 150 150))\0").unwrap();
//! let ServerMessage::See(see) = msg else { unreachable!() };
//! assert_eq!(see.ball().unwrap().dist_m, Some(10.0));
//! assert!(matches!(see.objects[1].name, ObjectName::Player(_)));
//!
//! let dash = PlayerCommand::Dash { power: 100.0, dir_deg: Some(30.0) };
//! assert_eq!(dash.to_string(), "(dash 100 30)");
//! assert_eq!(PlayerCommand::parse(b"(dash 100 30)").unwrap(), dash);
//! ```

mod command;
mod error;
mod fullstate;
mod global;
mod hear;
mod landmark;
mod lexer;
mod message;
mod params;
mod rcg;
mod see;
mod sense_body;
mod types;

pub use command::{
    split_commands, AttentionTeam, MoveExtra, MoveTarget, OnlineCoachCommand, PlayerCommand,
    PlayerInit, PointTo, SplitCommands, TrainerCommand, TrainerMove,
};
pub use error::ParseError;
pub use fullstate::{ArmPointing, FullState, FullStateBall, FullStatePlayMode, FullStatePlayer};
pub use global::{GlobalObject, GlobalPlayer, GlobalView};
pub use hear::{Hear, HearLayout, Heard, RefereeMessage, Speaker};
pub use landmark::{Landmark, Line, LANDMARK_COUNT};
pub use lexer::Num;
pub use message::{BallLocation, OkReply, ServerError, ServerMessage, ServerWarning};
pub use params::{ParamList, ParamValue, PlayerParams, PlayerType, ServerParams};
pub use rcg::{
    parse_rcg, parse_rcg_line, write_rcg, RcgBall, RcgError, RcgLine, RcgPlayer, RcgShow,
    RCG_HEADER, STATE_GOALIE, STATE_KICK, STATE_STAND,
};
pub use see::{
    ObjectName, See, SeenAction, SeenChange, SeenFacing, SeenObject, SeenPlayer, SeenValues,
};
pub use sense_body::{
    ArmState, AttentionState, Collisions, CommandCounts, FocusPoint, FoulState, SenseBody,
    TackleState,
};
pub use types::{
    Card, PlayMode, PlayerTypeId, ProtocolVersion, SayText, Side, TeamName, Unum, ViewQuality,
    ViewWidth, TEAM_NAME_MAX_LEN,
};
