//! A small reader of the two sensor messages the world model needs (`see`, `sense_body`) from
//! their rcssserver text, into [`crate::sense`] types.
//!
//! The protocol crate owns the full codec; this reader covers exactly the grammar of
//! rcssserver reference §6.4 and §7 so that the agent can be driven from raw server text (the
//! same path on the embedded and the real server) and tested on the captured samples.

use crate::sense::{BodySense, SeenKind, SeenObject, Sight};

/// Why a sensor message could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TextError {
    /// The parentheses do not balance or the text is empty.
    #[error("sensor message: unbalanced parentheses in `{0}`")]
    Unbalanced(String),
    /// The message is not the expected one.
    #[error("sensor message: expected `({expected} ...`, got `{got}`")]
    WrongHead {
        /// The message name that was expected.
        expected: &'static str,
        /// The start of what was received.
        got: String,
    },
    /// A value that should be a number is not.
    #[error("sensor message: `{0}` expects a number")]
    NotANumber(String),
    /// A see object has a shape the grammar does not allow.
    #[error("see object `{0}`: unexpected shape")]
    BadObject(String),
}

#[derive(Debug, Clone, PartialEq)]
enum Sexp {
    Atom(String),
    List(Vec<Sexp>),
}

impl Sexp {
    fn atom(&self) -> Option<&str> {
        match self {
            Sexp::Atom(a) => Some(a),
            Sexp::List(_) => None,
        }
    }

    fn list(&self) -> Option<&[Sexp]> {
        match self {
            Sexp::List(l) => Some(l),
            Sexp::Atom(_) => None,
        }
    }

    fn render(&self) -> String {
        match self {
            Sexp::Atom(a) => a.clone(),
            Sexp::List(l) => {
                let inner: Vec<String> = l.iter().map(Sexp::render).collect();
                format!("({})", inner.join(" "))
            }
        }
    }
}

fn parse_sexp(text: &str) -> Result<Sexp, TextError> {
    let unbalanced = || TextError::Unbalanced(text.chars().take(60).collect());
    let mut stack: Vec<Vec<Sexp>> = Vec::new();
    let mut done: Option<Sexp> = None;
    let mut chars = text.trim_end_matches('\0').char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        match c {
            '(' => stack.push(Vec::new()),
            ')' => {
                let l = stack.pop().ok_or_else(unbalanced)?;
                match stack.last_mut() {
                    Some(parent) => parent.push(Sexp::List(l)),
                    None => {
                        done = Some(Sexp::List(l));
                        break;
                    }
                }
            }
            c if c.is_whitespace() => {}
            '"' => {
                let mut end = i + 1;
                for (j, d) in chars.by_ref() {
                    end = j;
                    if d == '"' {
                        break;
                    }
                }
                let atom = text.get(i..=end).ok_or_else(unbalanced)?.to_string();
                stack
                    .last_mut()
                    .ok_or_else(unbalanced)?
                    .push(Sexp::Atom(atom));
            }
            _ => {
                let mut end = i + c.len_utf8();
                while let Some(&(j, d)) = chars.peek() {
                    if d == '(' || d == ')' || d.is_whitespace() {
                        break;
                    }
                    end = j + d.len_utf8();
                    chars.next();
                }
                let atom = text[i..end].to_string();
                stack
                    .last_mut()
                    .ok_or_else(unbalanced)?
                    .push(Sexp::Atom(atom));
            }
        }
    }
    done.ok_or_else(unbalanced)
}

fn num(s: &Sexp) -> Result<f64, TextError> {
    let a = s.atom().ok_or_else(|| TextError::NotANumber(s.render()))?;
    a.parse::<f64>()
        .map_err(|_| TextError::NotANumber(a.to_string()))
}

fn head<'a>(msg: &'a Sexp, expected: &'static str) -> Result<&'a [Sexp], TextError> {
    let l = msg.list().unwrap_or(&[]);
    match l.first().and_then(Sexp::atom) {
        Some(h) if h == expected => Ok(l),
        _ => Err(TextError::WrongHead {
            expected,
            got: msg.render().chars().take(40).collect(),
        }),
    }
}

/// Reads a `(see TIME OBJECT...)` message (protocol v7..v19).
pub fn parse_see(text: &str) -> Result<Sight, TextError> {
    let msg = parse_sexp(text)?;
    let l = head(&msg, "see")?;
    let time = l.get(1).map(num).transpose()?.unwrap_or(0.0);
    let mut objects = Vec::with_capacity(l.len().saturating_sub(2));
    for obj in l.iter().skip(2) {
        objects.push(parse_object(obj)?);
    }
    Ok(Sight {
        time: time.max(0.0) as u32,
        objects,
    })
}

fn parse_object(obj: &Sexp) -> Result<SeenObject, TextError> {
    let bad = || TextError::BadObject(obj.render());
    let parts = obj.list().ok_or_else(bad)?;
    let name = parts.first().and_then(Sexp::list).ok_or_else(bad)?;
    let name_atoms: Vec<&str> = name.iter().filter_map(Sexp::atom).collect();
    let kind = match name_atoms.first().copied() {
        Some("f") | Some("g") => SeenKind::Landmark(name_atoms.join(" ")),
        Some("F") | Some("G") => SeenKind::UnnamedLandmark,
        Some("b") | Some("B") => SeenKind::Ball,
        Some("p") | Some("P") => SeenKind::Player {
            team: name_atoms.get(1).map(|t| t.trim_matches('"').to_string()),
            unum: name_atoms.get(2).and_then(|u| u.parse().ok()),
            goalie: name_atoms.get(3) == Some(&"goalie"),
        },
        Some("l") => SeenKind::Line(
            name_atoms
                .get(1)
                .and_then(|s| s.chars().next())
                .ok_or_else(bad)?,
        ),
        _ => return Err(bad()),
    };
    let mut values = Vec::with_capacity(7);
    for v in &parts[1..] {
        match v.atom() {
            Some("t") | Some("k") => {}
            _ => values.push(num(v)?),
        }
    }
    let is_player = matches!(kind, SeenKind::Player { .. });
    let mut o = SeenObject {
        kind,
        dist_m: None,
        dir_deg: 0.0,
        dist_chg: None,
        dir_chg_deg: None,
        body_dir_deg: None,
        head_dir_deg: None,
    };
    match values.len() {
        1 => o.dir_deg = values[0],
        2 | 3 => {
            // Three numbers only occur for a player whose arm points: DIST DIR POINTDIR.
            o.dist_m = Some(values[0]);
            o.dir_deg = values[1];
        }
        4 | 5 => {
            o.dist_m = Some(values[0]);
            o.dir_deg = values[1];
            o.dist_chg = Some(values[2]);
            o.dir_chg_deg = Some(values[3]);
        }
        6 | 7 if is_player => {
            o.dist_m = Some(values[0]);
            o.dir_deg = values[1];
            o.dist_chg = Some(values[2]);
            o.dir_chg_deg = Some(values[3]);
            o.body_dir_deg = Some(values[4]);
            o.head_dir_deg = Some(values[5]);
        }
        _ => return Err(bad()),
    }
    Ok(o)
}

/// Reads a `(sense_body TIME (NAME VALUE...)...)` message (protocol v13..v19).
pub fn parse_sense_body(text: &str) -> Result<BodySense, TextError> {
    let msg = parse_sexp(text)?;
    let l = head(&msg, "sense_body")?;
    let mut b = BodySense {
        time: l.get(1).map(num).transpose()?.unwrap_or(0.0).max(0.0) as u32,
        ..BodySense::default()
    };
    for item in l.iter().skip(2) {
        let Some(parts) = item.list() else { continue };
        let Some(key) = parts.first().and_then(Sexp::atom) else {
            continue;
        };
        let first = || parts.get(1).map(num).transpose();
        match key {
            "speed" => {
                b.speed_per_cycle = first()?.unwrap_or(0.0);
                b.speed_dir_deg = parts.get(2).map(num).transpose()?.unwrap_or(0.0);
            }
            "head_angle" => b.head_angle_deg = first()?.unwrap_or(0.0),
            "stamina" => b.stamina = first()?.unwrap_or(0.0),
            "kick" => b.kick_count = first()?.unwrap_or(0.0) as u32,
            "dash" => b.dash_count = first()?.unwrap_or(0.0) as u32,
            "turn" => b.turn_count = first()?.unwrap_or(0.0) as u32,
            "collision" => b.collided = parts.get(1).and_then(Sexp::atom) != Some("none"),
            _ => {}
        }
    }
    Ok(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_players_lines_and_close_objects() {
        let s = parse_see(
            r#"(see 3 ((p "Opp" 1 goalie) 14.9 -2 0 0 150 150) ((p "Opp") 44.7 5) ((p) 60.3 1) ((B) 1.2 170) ((l b) 58 -30) ((F) 2 -120))"#,
        )
        .unwrap();
        assert_eq!(s.time, 3);
        assert_eq!(
            s.objects[0].kind,
            SeenKind::Player {
                team: Some("Opp".into()),
                unum: Some(1),
                goalie: true
            }
        );
        assert_eq!(s.objects[0].body_dir_deg, Some(150.0));
        assert_eq!(
            s.objects[2].kind,
            SeenKind::Player {
                team: None,
                unum: None,
                goalie: false
            }
        );
        assert_eq!(s.objects[3].kind, SeenKind::Ball);
        assert_eq!(s.objects[4].kind, SeenKind::Line('b'));
        assert_eq!(s.objects[5].kind, SeenKind::UnnamedLandmark);
        assert!(parse_see("(see 3 ((b) 1 2").is_err());
        assert!(parse_see("(sense_body 3)").is_err());
    }

    #[test]
    fn reads_sense_body_v19() {
        let b = parse_sense_body("(sense_body 12 (view_mode high normal) (stamina 7945 1 130600) (speed 0.24 -3) (head_angle 0) (kick 0) (dash 1) (turn 2) (collision (ball)))").unwrap();
        assert_eq!(b.time, 12);
        assert_eq!(b.speed_per_cycle, 0.24);
        assert_eq!(b.speed_dir_deg, -3.0);
        assert_eq!(b.stamina, 7945.0);
        assert_eq!((b.dash_count, b.turn_count), (1, 2));
        assert!(b.collided);
    }
}
