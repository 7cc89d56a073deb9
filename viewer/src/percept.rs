//! What the controlled agent perceived, in the field frame: the recorded `see` and
//! `sense_body` texts parsed with `touchline-protocol`, placed from the observer's pose, with
//! a probability-circle radius each, and the last-seen memory that draws ghosts.

use crate::geometry::{
    distance_m, polar_to_field, probability_radius_m, FieldPoint, BALL_RADIUS_M, PLAYER_RADIUS_M,
    QUANTIZE_STEP,
};
use std::collections::BTreeMap;
use touchline_protocol::{ObjectName, See, SenseBody, ServerMessage};
use touchline_store::schema::{ControlledPlayer, Percept, PlayerState, WorldState};

/// What kind of object a percept entry is, for its colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ObjectClass {
    /// The ball.
    Ball,
    /// A player of the controlled agent's team.
    Teammate,
    /// A player of the other team.
    Opponent,
    /// A player whose team the agent could not tell.
    UnknownPlayer,
}

impl ObjectClass {
    /// Every class, in drawing order.
    pub const ALL: [ObjectClass; 4] = [
        ObjectClass::Ball,
        ObjectClass::Opponent,
        ObjectClass::Teammate,
        ObjectClass::UnknownPlayer,
    ];

    /// The last entity path segment of this class under `percept/`.
    pub fn entity_name(self) -> &'static str {
        match self {
            ObjectClass::Ball => "ball",
            ObjectClass::Teammate => "teammates",
            ObjectClass::Opponent => "opponents",
            ObjectClass::UnknownPlayer => "unknown",
        }
    }

    /// The radius of the object itself, metres.
    pub fn object_radius_m(self) -> f64 {
        match self {
            ObjectClass::Ball => BALL_RADIUS_M,
            _ => PLAYER_RADIUS_M,
        }
    }
}

/// An object the agent can recognise again in a later `see` (ghosts are kept per key).
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ObjectKey {
    /// The ball.
    Ball,
    /// A player seen with its team name and uniform number.
    Player {
        /// The team name as seen.
        team: String,
        /// The uniform number as seen.
        unum: u8,
    },
}

/// One perceived object, placed in the field frame.
#[derive(Debug, Clone, PartialEq)]
pub struct PerceivedObject {
    /// Ball, teammate, opponent or unknown player.
    pub class: ObjectClass,
    /// How to recognise it later; `None` for players seen without a number.
    pub key: Option<ObjectKey>,
    /// The printed distance, metres.
    pub dist_m: f64,
    /// The printed direction relative to the head, degrees.
    pub dir_deg: f64,
    /// Where the printed values put it, from the observer's pose.
    pub pos: FieldPoint,
    /// The probability circle's radius, metres.
    pub radius_m: f64,
    /// A short label (`b`, `O3`, `T2`, `O?`).
    pub label: String,
}

/// Where the observer stood and looked when it received a `see`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObserverPose {
    /// Position, field frame, metres.
    pub pos: FieldPoint,
    /// Body direction, field frame, degrees.
    pub body_dir_deg: f64,
    /// Head direction (body + neck), field frame, degrees.
    pub head_dir_deg: f64,
}

/// The parsed server messages of one recorded percept.
#[derive(Debug, Clone, Default)]
pub struct ParsedPercept {
    /// The last `see` of the cycle, if any.
    pub see: Option<See>,
    /// The last `sense_body` of the cycle, if any.
    pub sense_body: Option<SenseBody>,
    /// Messages that did not parse (kept for the log), as `(index, error)`.
    pub errors: Vec<(usize, String)>,
}

/// Parses the raw messages of a percept; unknown or broken messages are reported, not fatal.
pub fn parse_percept(percept: &Percept) -> ParsedPercept {
    let mut parsed = ParsedPercept::default();
    for (index, text) in percept.messages.iter().enumerate() {
        let head = text.trim_start();
        if !(head.starts_with("(see ") || head.starts_with("(sense_body ")) {
            continue;
        }
        match ServerMessage::parse(text.as_bytes()) {
            Ok(ServerMessage::See(see)) => parsed.see = Some(see),
            Ok(ServerMessage::SenseBody(body)) => parsed.sense_body = Some(*body),
            Ok(_) => {}
            Err(e) => parsed.errors.push((index, e.to_string())),
        }
    }
    parsed
}

/// The controlled player's ground truth in `world`.
pub fn controlled_state(world: &WorldState, controlled: ControlledPlayer) -> Option<&PlayerState> {
    world
        .players
        .iter()
        .find(|p| p.side == controlled.side && p.unum == controlled.unum)
}

/// The observer's pose: its ground truth when recorded (so that the circles show the
/// perception error alone), else its own estimate (attributes `X`, `Y`, `Angle`, and the
/// neck angle of `sense_body`).
pub fn observer_pose(
    world: Option<&WorldState>,
    controlled: ControlledPlayer,
    percept: &Percept,
    sense_body: Option<&SenseBody>,
) -> Option<ObserverPose> {
    if let Some(me) = world.and_then(|w| controlled_state(w, controlled)) {
        return Some(ObserverPose {
            pos: [me.pos_m.x, me.pos_m.y],
            body_dir_deg: me.body_dir_deg,
            head_dir_deg: me.body_dir_deg + me.neck_dir_deg,
        });
    }
    let get = |name: &str| percept.attributes.get(name).copied();
    let (x, y, body) = (get("X")?, get("Y")?, get("Angle")?);
    let neck = sense_body.map_or(0.0, |b| b.head_angle_deg);
    Some(ObserverPose {
        pos: [x, y],
        body_dir_deg: body,
        head_dir_deg: body + neck,
    })
}

/// Tells teammates from opponents by the team name a `see` shows.
///
/// The recorded format does not store team names, so the own team comes from the options,
/// else is learnt once per name from the ground truth (the side of the true player nearest
/// to where the first sighting of that name puts it), else the name stays unknown.
#[derive(Debug, Clone, Default)]
pub struct TeamResolver {
    own_team: Option<String>,
    learnt: BTreeMap<String, bool>,
}

impl TeamResolver {
    /// A resolver that knows the own team's name, if given.
    pub fn new(own_team: Option<String>) -> TeamResolver {
        TeamResolver {
            own_team,
            learnt: BTreeMap::new(),
        }
    }

    /// The class of a player seen with team `team` at `pos`.
    fn classify(
        &mut self,
        team: &str,
        pos: FieldPoint,
        truth: Option<(&WorldState, ControlledPlayer)>,
    ) -> ObjectClass {
        let class = |own: bool| {
            if own {
                ObjectClass::Teammate
            } else {
                ObjectClass::Opponent
            }
        };
        if let Some(own) = &self.own_team {
            return class(own == team);
        }
        if let Some(own) = self.learnt.get(team) {
            return class(*own);
        }
        let Some((world, controlled)) = truth else {
            return ObjectClass::UnknownPlayer;
        };
        let nearest = world
            .players
            .iter()
            .filter(|p| !(p.side == controlled.side && p.unum == controlled.unum))
            .min_by(|a, b| {
                let da = distance_m([a.pos_m.x, a.pos_m.y], pos);
                let db = distance_m([b.pos_m.x, b.pos_m.y], pos);
                da.total_cmp(&db)
            });
        match nearest {
            Some(p) => {
                let own = p.side == controlled.side;
                self.learnt.insert(team.to_string(), own);
                class(own)
            }
            None => ObjectClass::UnknownPlayer,
        }
    }
}

fn side_letter(class: ObjectClass) -> &'static str {
    match class {
        ObjectClass::Ball => "b",
        ObjectClass::Teammate => "T",
        ObjectClass::Opponent => "O",
        ObjectClass::UnknownPlayer => "P",
    }
}

/// Places every ball and player of `see` (with a distance) in the field frame.
pub fn perceive(
    see: &See,
    pose: &ObserverPose,
    teams: &mut TeamResolver,
    truth: Option<(&WorldState, ControlledPlayer)>,
) -> Vec<PerceivedObject> {
    let mut out = Vec::new();
    for object in &see.objects {
        let Some(dist_m) = object.values.dist_m else {
            continue;
        };
        let dir_deg = object.values.dir_deg;
        let pos = polar_to_field(pose.pos, pose.head_dir_deg, dist_m, dir_deg);
        let (class, key, label) = match &object.name {
            ObjectName::Ball | ObjectName::CloseBall => {
                (ObjectClass::Ball, Some(ObjectKey::Ball), "b".to_string())
            }
            ObjectName::Player(p) => {
                let class = match &p.team {
                    Some(team) => teams.classify(team.as_str(), pos, truth),
                    None => ObjectClass::UnknownPlayer,
                };
                let key = match (&p.team, p.unum) {
                    (Some(team), Some(unum)) => Some(ObjectKey::Player {
                        team: team.as_str().to_string(),
                        unum: unum.get(),
                    }),
                    _ => None,
                };
                let number = p.unum.map_or("?".to_string(), |u| u.get().to_string());
                (class, key, format!("{}{number}", side_letter(class)))
            }
            ObjectName::ClosePlayer => (ObjectClass::UnknownPlayer, None, "P?".to_string()),
            _ => continue,
        };
        out.push(PerceivedObject {
            class,
            key,
            dist_m,
            dir_deg,
            pos,
            radius_m: probability_radius_m(dist_m, QUANTIZE_STEP, class.object_radius_m()),
            label,
        });
    }
    out
}

/// Where an object not in the latest `see` was last seen.
#[derive(Debug, Clone, PartialEq)]
pub struct Ghost {
    /// Its key.
    pub key: ObjectKey,
    /// Its class when last seen.
    pub class: ObjectClass,
    /// Its position when last seen.
    pub pos: FieldPoint,
    /// Its probability circle's radius when last seen, metres.
    pub radius_m: f64,
    /// Its label when last seen.
    pub label: String,
    /// Cycles since that sighting.
    pub cycles_since: u32,
}

#[derive(Debug, Clone)]
struct Sighting {
    class: ObjectClass,
    pos: FieldPoint,
    radius_m: f64,
    label: String,
    cycle: u32,
}

/// The last sighting of every recognisable object.
#[derive(Debug, Clone, Default)]
pub struct GhostMemory {
    last: BTreeMap<ObjectKey, Sighting>,
    latest_see_cycle: Option<u32>,
}

impl GhostMemory {
    /// Records the objects of a `see` received in `cycle`.
    pub fn observe(&mut self, cycle: u32, seen: &[PerceivedObject]) {
        self.latest_see_cycle = Some(cycle);
        for object in seen {
            if let Some(key) = &object.key {
                self.last.insert(
                    key.clone(),
                    Sighting {
                        class: object.class,
                        pos: object.pos,
                        radius_m: object.radius_m,
                        label: object.label.clone(),
                        cycle,
                    },
                );
            }
        }
    }

    /// The objects missing from the latest `see`, as of `cycle`, seen at most
    /// `max_age_cycles` ago, in key order.
    pub fn ghosts(&self, cycle: u32, max_age_cycles: u32) -> Vec<Ghost> {
        let Some(latest) = self.latest_see_cycle else {
            return Vec::new();
        };
        self.last
            .iter()
            .filter(|(_, s)| s.cycle < latest)
            .filter_map(|(key, s)| {
                let cycles_since = cycle.saturating_sub(s.cycle);
                (cycles_since <= max_age_cycles).then(|| Ghost {
                    key: key.clone(),
                    class: s.class,
                    pos: s.pos,
                    radius_m: s.radius_m,
                    label: s.label.clone(),
                    cycles_since,
                })
            })
            .collect()
    }
}
