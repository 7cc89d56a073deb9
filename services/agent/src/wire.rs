//! Glue between the rcssserver text protocol (`touchline-protocol`) and the agent: parsed
//! `see` / `sense_body` messages into the world model's input, and the agent's commands into
//! protocol commands. This is the path used on a real server and, by default, on the embedded
//! one.

use crate::action::Command;
use crate::geometry::{Side, Vec2};
use crate::sense::{BodySense, SeenKind, SeenObject, Sight};
use touchline_protocol as proto;

/// A sensor message that could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WireError {
    /// The protocol parser rejected it.
    #[error("{what} message: {source}")]
    Parse {
        /// `see` or `sense_body`.
        what: &'static str,
        /// The parser's error.
        source: proto::ParseError,
    },
}

fn landmark_kind(l: proto::Landmark) -> SeenKind {
    let (x, y) = l.pos_m();
    let goal = if l == proto::Landmark::G_L {
        Some(Side::Left)
    } else if l == proto::Landmark::G_R {
        Some(Side::Right)
    } else {
        None
    };
    SeenKind::Landmark {
        pos_server: Vec2::new(x, y),
        goal,
    }
}

/// A parsed `see` as the world model's input.
pub fn sight_from_see(see: &proto::See) -> Sight {
    let mut sight = Sight {
        time: see.cycle,
        objects: Vec::with_capacity(see.objects.len()),
    };
    fill_sight(&mut sight, see);
    sight
}

/// [`sight_from_see`] into `out`, reusing its object vector (a match converts a see every
/// cycle or two).
pub fn fill_sight(out: &mut Sight, see: &proto::See) {
    out.time = see.cycle;
    out.objects.clear();
    out.objects.extend(see.objects.iter().map(|o| {
        let kind = match &o.name {
            proto::ObjectName::Landmark(l) => landmark_kind(*l),
            proto::ObjectName::CloseFlag | proto::ObjectName::CloseGoal => {
                SeenKind::UnnamedLandmark
            }
            proto::ObjectName::Ball | proto::ObjectName::CloseBall => SeenKind::Ball,
            proto::ObjectName::Player(p) => SeenKind::Player {
                team: p.team.map(|t| t.as_str().to_string()),
                unum: p.unum.map(|u| u.get()),
                goalie: p.goalie,
            },
            proto::ObjectName::ClosePlayer => SeenKind::Player {
                team: None,
                unum: None,
                goalie: false,
            },
            proto::ObjectName::Line(l) => SeenKind::Line(l.letter().chars().next().unwrap_or('l')),
        };
        let v = &o.values;
        SeenObject {
            kind,
            dist_m: v.dist_m,
            dir_deg: v.dir_deg,
            dist_chg: v.change.map(|c| c.dist_chg_m),
            dir_chg_deg: v.change.map(|c| c.dir_chg_deg),
            body_dir_deg: v.facing.map(|f| f.body_dir_deg),
            head_dir_deg: v.facing.map(|f| f.head_dir_deg),
        }
    }));
}

/// A parsed `sense_body` as the world model's input.
pub fn body_from_sense_body(sb: &proto::SenseBody) -> BodySense {
    BodySense {
        time: sb.cycle,
        speed_per_cycle: sb.speed_m_per_cycle,
        speed_dir_deg: sb.speed_dir_deg,
        head_angle_deg: sb.head_angle_deg,
        stamina: sb.stamina,
        kick_count: sb.counts.kick,
        dash_count: sb.counts.dash,
        turn_count: sb.counts.turn,
        collided: sb.collision.ball || sb.collision.player || sb.collision.post,
    }
}

/// Reads a `(see ...)` text (with or without the trailing NUL).
pub fn parse_see(text: &str) -> Result<Sight, WireError> {
    proto::See::parse(text.as_bytes())
        .map(|s| sight_from_see(&s))
        .map_err(|source| WireError::Parse {
            what: "see",
            source,
        })
}

/// [`parse_see`] through reused buffers: `see` holds the parsed message, `out` the sight.
pub fn parse_see_into(text: &str, see: &mut proto::See, out: &mut Sight) -> Result<(), WireError> {
    see.parse_into(text.as_bytes())
        .map_err(|source| WireError::Parse {
            what: "see",
            source,
        })?;
    fill_sight(out, see);
    Ok(())
}

/// Reads a `(sense_body ...)` text (with or without the trailing NUL).
pub fn parse_sense_body(text: &str) -> Result<BodySense, WireError> {
    proto::SenseBody::parse(text.as_bytes())
        .map(|b| body_from_sense_body(&b))
        .map_err(|source| WireError::Parse {
            what: "sense_body",
            source,
        })
}

/// The protocol command for an agent command.
pub fn to_player_command(c: &Command) -> proto::PlayerCommand {
    match *c {
        Command::Turn { moment_deg } => proto::PlayerCommand::Turn { moment_deg },
        Command::Dash { power } => proto::PlayerCommand::Dash {
            power,
            dir_deg: None,
        },
        Command::Kick { power, dir_deg } => proto::PlayerCommand::Kick { power, dir_deg },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_print_as_the_protocol_does() {
        let c = Command::Turn { moment_deg: -10.0 };
        assert_eq!(to_player_command(&c).to_string(), "(turn -10)");
        let k = Command::Kick {
            power: 99.0,
            dir_deg: -35.5,
        };
        assert_eq!(to_player_command(&k).to_string(), "(kick 99 -35.5)");
    }

    #[test]
    fn close_objects_and_goals_are_kept() {
        let s =
            parse_see("(see 3 ((g r) 62.8 -35) ((B) 1.2 170) ((P) 2 100) ((F) 2 -120))").unwrap();
        assert_eq!(
            s.objects[0].kind,
            SeenKind::Landmark {
                pos_server: Vec2::new(52.5, 0.0),
                goal: Some(Side::Right)
            }
        );
        assert_eq!(s.objects[1].kind, SeenKind::Ball);
        assert!(matches!(
            s.objects[2].kind,
            SeenKind::Player { team: None, .. }
        ));
        assert_eq!(s.objects[3].kind, SeenKind::UnnamedLandmark);
        assert!(parse_see("(see 3 ((b) 1 2").is_err());
    }
}
