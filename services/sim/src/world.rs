//! The world state (ball, players, time, play mode, score) and the trainer's controls.
//!
//! `World` holds only the current state: nothing accumulates per cycle, so memory does not grow
//! with the length of an episode. Players act through [`World::apply_command`], the server's
//! step is [`World::step`], and the trainer (offline coach) acts through the `trainer_*`
//! methods, all in the order the caller chooses (the synch-mode think window).

use crate::geom::{norm_deg, Vec2};
use crate::ids::{PlayerId, Side};
use crate::params::{NoiseConfig, PlayerType, ServerParams};
use crate::playmode::PlayMode;
use crate::referee::{RefereeEvent, RefereeState};
use crate::rng::SimRng;

/// Whether the referee judges goals, balls out, set plays and time (default off, as in the
/// reference script runs where the server ran with `coach=true`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RefereeMode {
    /// Goals, out of bounds, set plays, drop balls and time are judged.
    On,
    /// No referee judgement; the play mode changes only by the trainer and by the catch.
    #[default]
    Off,
}

/// Everything that configures a world: parameters, noise, seed and referee.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldConfig {
    /// Server parameters (v19 defaults).
    pub params: ServerParams,
    /// The player type of every player (type 0 by default).
    pub player_type: PlayerType,
    /// The noise sources.
    pub noise: NoiseConfig,
    /// Seed of every random stream.
    pub seed: u64,
    /// Referee on or off.
    pub referee: RefereeMode,
}

impl Default for WorldConfig {
    fn default() -> Self {
        Self {
            params: ServerParams::v19(),
            player_type: PlayerType::default_type(),
            noise: NoiseConfig::server(),
            seed: 0,
            referee: RefereeMode::Off,
        }
    }
}

impl WorldConfig {
    /// v19 defaults with every noise source off and the referee off (the reference setup).
    pub fn noiseless() -> Self {
        Self {
            noise: NoiseConfig::off(),
            ..Self::default()
        }
    }
}

/// Whether a player connected as its team's goalie.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Role {
    /// An ordinary player.
    #[default]
    FieldPlayer,
    /// The goalie: may catch, and may move twice in the free kick after its catch.
    Goalie,
}

/// View cone width (`change_view`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ViewWidth {
    /// 60 deg in synch_see (45 otherwise).
    Narrow,
    /// 120 deg in synch_see (90 otherwise), the default.
    #[default]
    Normal,
    /// 180 deg.
    Wide,
}

/// View quality (`change_view`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ViewQuality {
    /// Distances and change info are given, the default.
    #[default]
    High,
    /// Directions only (refused under synch_see by the server).
    Low,
}

/// The ball.
#[derive(Debug, Clone, PartialEq)]
pub struct Ball {
    /// Position, metres, global frame.
    pub pos: Vec2,
    /// Velocity after this cycle's decay, metres per cycle.
    pub vel: Vec2,
    pub(crate) accel: Vec2,
}

/// Per-cycle state flags of a player, as in the .rcg STATE bits (reset every cycle).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PlayerFlags {
    /// A kick was taken (0x2).
    pub kick: bool,
    /// The kick failed: ball out of reach or the mode forbids kicks (0x4).
    pub kick_fault: bool,
    /// A catch was attempted (0x10).
    pub catch: bool,
    /// The catch failed (0x20).
    pub catch_fault: bool,
    /// Collided with the ball this step (0x400).
    pub ball_collision: bool,
    /// Collided with another player this step (0x800).
    pub player_collision: bool,
    /// Hit a goal post this step (0x10000).
    pub post_collision: bool,
    /// A tackle was taken (0x1000).
    pub tackle: bool,
    /// The tackle failed (0x2000).
    pub tackle_fault: bool,
}

/// Cumulative counts of executed commands, as sense_body reports them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CommandCounts {
    /// Kicks that accelerated the ball.
    pub kick: u32,
    /// Dashes processed (even with zero power).
    pub dash: u32,
    /// Turns processed.
    pub turn: u32,
    /// Neck turns processed.
    pub turn_neck: u32,
    /// Catches attempted in a legal situation.
    pub catch: u32,
    /// Moves executed.
    pub moves: u32,
    /// View changes.
    pub change_view: u32,
    /// Focus changes.
    pub change_focus: u32,
    /// Tackles.
    pub tackle: u32,
    /// Arm pointings.
    pub point_to: u32,
    /// Says short enough to be sent (rcssserver's `M_say_count`).
    pub say: u32,
    /// Accepted `attentionto` commands, `off` included (rcssserver's `M_attentionto_count`,
    /// which the monitors show and a reconnection keeps).
    pub attention_to: u32,
}

/// One leg's part of a pending dash, already clamped and rounded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LegDash {
    pub(crate) power: f64,
    pub(crate) dir_deg: f64,
}

/// A pending dash, turned into an acceleration at the start of the next step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DashOrder {
    pub(crate) left: LegDash,
    pub(crate) right: LegDash,
}

/// A player and its body state.
#[derive(Debug, Clone, PartialEq)]
pub struct Player {
    /// Side and uniform number.
    pub id: PlayerId,
    /// Goalie or field player.
    pub role: Role,
    /// Position, metres, global frame.
    pub pos: Vec2,
    /// Velocity after this cycle's decay, metres per cycle.
    pub vel: Vec2,
    /// Global body direction, degrees in (-180, 180] (the committed angle).
    pub body_dir_deg: f64,
    /// Neck angle relative to the body, degrees in [-90, 90] (the committed angle).
    pub neck_dir_deg: f64,
    /// Stamina, 0..=stamina_max.
    pub stamina: f64,
    /// Effort (dash efficiency), effort_min..=effort_max.
    pub effort: f64,
    /// Recovery (stamina regain factor), recover_min..=1.
    pub recovery: f64,
    /// Stamina left to recover this half.
    pub capacity: f64,
    /// View cone width.
    pub view_width: ViewWidth,
    /// View quality.
    pub view_quality: ViewQuality,
    /// Focus distance of the v18+ focus point, metres in [0, 40].
    pub focus_dist_m: f64,
    /// Focus direction relative to the head, degrees.
    pub focus_dir_deg: f64,
    /// Global point the arm points at, while pointing.
    pub point_to: Option<Vec2>,
    /// Cycles the player remains frozen by its tackle.
    pub tackle_cycles_left: u32,
    /// Cycles before the goalie may attempt another catch.
    pub catch_ban_cycles: u32,
    /// State flags of the latest cycle.
    pub flags: PlayerFlags,
    /// Cumulative command counts.
    pub counts: CommandCounts,
    /// The player it attends to (`attentionto`), if any.
    pub attention: Option<PlayerId>,
    /// Accepted `attentionto` commands since the player last connected: sense_body's focus
    /// count, which rcssserver keeps in the audio sender a reconnection renews.
    pub attention_count: u32,
    /// Its heterogeneous type (type 0 until a coach or the first kick-off changes it).
    pub ptype: PlayerType,
    /// Whether a coach (or the kick-off assignment) has set its type (rcssserver's
    /// `substituted`).
    pub substituted: bool,
    pub(crate) accel: Vec2,
    pub(crate) pending_body_deg: f64,
    pub(crate) pending_neck_deg: f64,
    pub(crate) dash: Option<DashOrder>,
    pub(crate) command_done: bool,
    pub(crate) turn_neck_done: bool,
    pub(crate) goalie_moves_since_catch: u32,
}

impl Player {
    /// Whether this player is its team's goalie.
    pub fn is_goalie(&self) -> bool {
        self.role == Role::Goalie
    }

    /// Global head direction (body + neck), degrees in (-180, 180].
    pub fn head_dir_deg(&self) -> f64 {
        norm_deg(self.body_dir_deg + self.neck_dir_deg)
    }

    fn new(id: PlayerId, role: Role, params: &ServerParams, ptype: &PlayerType) -> Self {
        let s = id.side.sign();
        // Unplaced players wait off the pitch at (-3 * unum * s, -37), body 0 on both sides
        // (rcssserver's `look` shows a right player there at 0; olcoach_transcript_v19.txt).
        let body = 0.0;
        Self {
            id,
            role,
            pos: Vec2::new(-3.0 * f64::from(id.unum.get()) * s, -37.0),
            vel: Vec2::ZERO,
            body_dir_deg: body,
            neck_dir_deg: 0.0,
            stamina: params.stamina_max,
            effort: ptype.effort_max,
            recovery: params.recover_init,
            capacity: params.stamina_capacity,
            view_width: ViewWidth::Normal,
            view_quality: ViewQuality::High,
            focus_dist_m: 0.0,
            focus_dir_deg: 0.0,
            point_to: None,
            tackle_cycles_left: 0,
            catch_ban_cycles: 0,
            flags: PlayerFlags::default(),
            counts: CommandCounts::default(),
            attention: None,
            attention_count: 0,
            ptype: ptype.clone(),
            substituted: false,
            accel: Vec2::ZERO,
            pending_body_deg: body,
            pending_neck_deg: 0.0,
            dash: None,
            command_done: false,
            turn_neck_done: false,
            goalie_moves_since_catch: 0,
        }
    }

    pub(crate) fn recover(&mut self, params: &ServerParams) {
        self.stamina = params.stamina_max;
        self.effort = self.ptype.effort_max;
        self.recovery = params.recover_init;
        self.capacity = params.stamina_capacity;
    }
}

/// Goals scored by each side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Score {
    /// Goals of the left team.
    pub left: u32,
    /// Goals of the right team.
    pub right: u32,
}

impl Score {
    /// Goals of `side`.
    pub fn of(self, side: Side) -> u32 {
        match side {
            Side::Left => self.left,
            Side::Right => self.right,
        }
    }
}

/// Errors of the world API.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum WorldError {
    /// The player was added twice.
    #[error("player {0} is already on the field")]
    DuplicatePlayer(PlayerId),
    /// The player was never added.
    #[error("player {0} is not on the field")]
    UnknownPlayer(PlayerId),
    /// No player type has this id.
    #[error("no player type {0}")]
    UnknownPlayerType(u32),
}

/// Independent random streams, one per noise source, so that switching one off does not
/// shift the others.
#[derive(Debug, Clone)]
pub(crate) struct Rngs {
    pub(crate) movement: SimRng,
    pub(crate) turn: SimRng,
    pub(crate) kick: SimRng,
    pub(crate) catch: SimRng,
    pub(crate) tackle: SimRng,
    pub(crate) collision: SimRng,
    pub(crate) referee: SimRng,
}

impl Rngs {
    fn new(seed: u64) -> Self {
        let root = SimRng::new(seed);
        Self {
            movement: root.fork(1),
            turn: root.fork(2),
            kick: root.fork(3),
            catch: root.fork(4),
            tackle: root.fork(5),
            collision: root.fork(6),
            referee: root.fork(7),
        }
    }
}

/// The simulated world: ball, players, time, play mode, score.
///
/// ```
/// use touchline_sim::{Command, PlayMode, PlayerId, Role, Side, Vec2, World, WorldConfig};
///
/// let mut world = World::new(WorldConfig::noiseless());
/// let me = PlayerId::new(Side::Left, 1).unwrap();
/// world.add_player(me, Role::FieldPlayer).unwrap();
/// world.trainer_change_mode(PlayMode::PlayOn);
/// world.trainer_move_player(me, Vec2::new(-10.0, 0.0), Some(0.0), Some(Vec2::ZERO)).unwrap();
/// // The think window: commands as the server parses them, then the step.
/// world.apply_command(me, &Command::Dash { power: 100.0, dir_deg: 0.0 }).unwrap();
/// world.step();
/// let p = world.player(me).unwrap();
/// assert_eq!(world.time(), 1);
/// assert!((p.pos.x - -9.4).abs() < 1e-12 && (p.vel.x - 0.24).abs() < 1e-12);
/// assert_eq!(p.stamina, 7945.0);
/// ```
#[derive(Debug, Clone)]
pub struct World {
    pub(crate) params: ServerParams,
    pub(crate) ptype: PlayerType,
    /// The types a player may be given (index = id); `[ptype]` until set.
    pub(crate) types: Vec<PlayerType>,
    pub(crate) noise: NoiseConfig,
    pub(crate) referee_mode: RefereeMode,
    pub(crate) rng: Rngs,
    pub(crate) time: u32,
    pub(crate) stoppage: u32,
    pub(crate) mode: PlayMode,
    pub(crate) score: Score,
    pub(crate) ball: Ball,
    pub(crate) players: Vec<Player>,
    /// `index[side][unum - 1]` = position in `players`.
    index: [[Option<usize>; 11]; 2],
    pub(crate) ball_catcher: Option<usize>,
    pub(crate) referee: RefereeState,
    /// The flags of the last step are still shown; the next command or step clears them.
    pub(crate) flags_stale: bool,
    pub(crate) events: Vec<RefereeEvent>,
    /// The penalty shoot-out, once one has begun.
    pub(crate) shootout: Option<crate::penalty::Shootout>,
    /// How many times `events` was cleared: a listener that remembers the generation and
    /// how many events it has passed on knows which ones are new.
    pub(crate) events_generation: u64,
}

impl World {
    /// An empty world at time 0 in `before_kick_off`, the ball at rest on the centre spot.
    pub fn new(config: WorldConfig) -> Self {
        Self {
            rng: Rngs::new(config.seed),
            params: config.params,
            types: vec![config.player_type.clone()],
            ptype: config.player_type,
            noise: config.noise,
            referee_mode: config.referee,
            time: 0,
            stoppage: 0,
            mode: PlayMode::BeforeKickOff,
            score: Score::default(),
            ball: Ball {
                pos: Vec2::ZERO,
                vel: Vec2::ZERO,
                accel: Vec2::ZERO,
            },
            players: Vec::new(),
            index: [[None; 11]; 2],
            ball_catcher: None,
            referee: RefereeState::default(),
            flags_stale: false,
            events: Vec::new(),
            events_generation: 0,
            shootout: None,
        }
    }

    /// Connects a player; it waits off the pitch at (-3·unum·s, -37) until moved.
    pub fn add_player(&mut self, id: PlayerId, role: Role) -> Result<(), WorldError> {
        if self.index_of(id).is_some() {
            return Err(WorldError::DuplicatePlayer(id));
        }
        let player = Player::new(id, role, &self.params, &self.ptype);
        let at = self.players.partition_point(|p| p.id < id);
        self.players.insert(at, player);
        if let Some(c) = self.ball_catcher.as_mut() {
            if *c >= at {
                *c += 1;
            }
        }
        self.rebuild_index();
        Ok(())
    }

    fn rebuild_index(&mut self) {
        self.index = [[None; 11]; 2];
        for (i, p) in self.players.iter().enumerate() {
            self.index[p.id.side.index()][usize::from(p.id.unum.get() - 1)] = Some(i);
        }
    }

    pub(crate) fn index_of(&self, id: PlayerId) -> Option<usize> {
        self.index[id.side.index()][usize::from(id.unum.get() - 1)]
    }

    pub(crate) fn require(&self, id: PlayerId) -> Result<usize, WorldError> {
        self.index_of(id).ok_or(WorldError::UnknownPlayer(id))
    }

    /// The server parameters.
    pub fn params(&self) -> &ServerParams {
        &self.params
    }

    /// The default player type (type 0), which every player has until its type changes.
    pub fn player_type(&self) -> &PlayerType {
        &self.ptype
    }

    /// The heterogeneous types players may be given (`types[0]` is the default type):
    /// rcssserver's generated types, see [`crate::hetero::generate`].
    pub fn set_player_types(&mut self, types: Vec<PlayerType>) {
        if let Some(first) = types.first() {
            self.ptype = first.clone();
        }
        self.types = types;
    }

    /// The types players may be given; index = type id.
    pub fn player_types(&self) -> &[PlayerType] {
        &self.types
    }

    /// Gives player `id` type `type_id` (rcssserver's `Player::substitute`): the type's
    /// physics from now on, stamina, effort, recovery and capacity restored, cards and
    /// tackle state cleared.
    pub fn substitute(&mut self, id: PlayerId, type_id: u32) -> Result<(), WorldError> {
        let i = self.require(id)?;
        let ptype = self
            .types
            .get(type_id as usize)
            .cloned()
            .ok_or(WorldError::UnknownPlayerType(type_id))?;
        let params = &self.params;
        let p = &mut self.players[i];
        p.ptype = ptype;
        p.substituted = true;
        p.recover(params);
        p.tackle_cycles_left = 0;
        Ok(())
    }

    /// Player `id` said a message of `len_chars` characters (rcssserver's `Player::say`):
    /// counted when it is at most `say_msg_size_chars` long, as only such a message is sent.
    /// Returns whether it counted.
    pub fn note_say(
        &mut self,
        id: PlayerId,
        len_chars: usize,
        say_msg_size_chars: usize,
    ) -> Result<bool, WorldError> {
        let i = self.require(id)?;
        if len_chars > say_msg_size_chars {
            return Ok(false);
        }
        self.players[i].counts.say += 1;
        Ok(true)
    }

    /// Player `id`'s `(attentionto SIDE UNUM)` (`Some`) or `(attentionto off)` (`None`), as
    /// rcssserver's `Player::attentionto`: `off` always counts; a target that is the player
    /// itself or nobody on the field is refused silently and not counted. Returns whether it
    /// was accepted.
    pub fn attention_to(
        &mut self,
        id: PlayerId,
        target: Option<(Side, u8)>,
    ) -> Result<bool, WorldError> {
        let i = self.require(id)?;
        let target = match target {
            None => None,
            Some((side, unum)) => match self.find(side, unum) {
                Some(t) if t != id => Some(t),
                _ => return Ok(false),
            },
        };
        let p = &mut self.players[i];
        p.attention = target;
        p.attention_count += 1;
        p.counts.attention_to += 1;
        Ok(true)
    }

    /// Player `id` reconnected: rcssserver gives it a new audio sender, which forgets the
    /// attention target and its count (the monitors' attentionto count stays).
    pub fn reconnect(&mut self, id: PlayerId) -> Result<(), WorldError> {
        let i = self.require(id)?;
        let p = &mut self.players[i];
        p.attention = None;
        p.attention_count = 0;
        Ok(())
    }

    /// The noise configuration.
    pub fn noise(&self) -> &NoiseConfig {
        &self.noise
    }

    /// Referee on or off.
    pub fn referee_mode(&self) -> RefereeMode {
        self.referee_mode
    }

    /// The server time (cycle). It does not advance in `before_kick_off` and stopped modes.
    pub fn time(&self) -> u32 {
        self.time
    }

    /// Cycles spent in stopped modes since time last advanced.
    pub fn stoppage(&self) -> u32 {
        self.stoppage
    }

    /// The current play mode.
    pub fn play_mode(&self) -> PlayMode {
        self.mode
    }

    /// The score.
    pub fn score(&self) -> Score {
        self.score
    }

    /// The ball.
    pub fn ball(&self) -> &Ball {
        &self.ball
    }

    /// All players: left by unum, then right by unum.
    pub fn players(&self) -> &[Player] {
        &self.players
    }

    /// One player.
    pub fn player(&self, id: PlayerId) -> Option<&Player> {
        self.index_of(id).map(|i| &self.players[i])
    }

    /// The goalie holding the ball, if any.
    pub fn ball_holder(&self) -> Option<PlayerId> {
        self.ball_catcher.map(|i| self.players[i].id)
    }

    /// What the referee announced since the previous step: during the think window (a kick
    /// restarting play, a catch, the trainer's mode changes) and in the latest step. Cleared by
    /// the first command, trainer action or step after it.
    pub fn events(&self) -> &[RefereeEvent] {
        &self.events
    }

    /// Counts the clearings of [`World::events`]: while it stays the same, the list only
    /// grows, so a listener that remembers `(generation, length)` announces each event once
    /// (a step that follows a trainer action in the same think window keeps that action's
    /// events in the list, and they must not be announced again).
    pub fn events_generation(&self) -> u64 {
        self.events_generation
    }

    /// The flags and referee events of the last step stay readable until the next command,
    /// trainer action or step.
    pub(crate) fn clear_stale_flags(&mut self) {
        if self.flags_stale {
            for p in &mut self.players {
                p.flags = PlayerFlags::default();
            }
            self.events.clear();
            self.events_generation += 1;
            self.flags_stale = false;
        }
    }

    /// Trainer `(move (ball) X Y 0 VX VY)`: places the ball (global) with a velocity and
    /// releases a caught ball. No collision resolution (as on the server).
    pub fn trainer_move_ball(&mut self, pos: Vec2, vel: Vec2) {
        self.clear_stale_flags();
        self.ball.pos = pos;
        self.ball.vel = vel;
        self.ball.accel = Vec2::ZERO;
        self.ball_catcher = None;
    }

    /// Trainer `(move (player TEAM UNUM) X Y [BODY [VX VY]])`: places a player (global), and
    /// sets its body direction and velocity when given; collisions are resolved at once.
    pub fn trainer_move_player(
        &mut self,
        id: PlayerId,
        pos: Vec2,
        body_dir_deg: Option<f64>,
        vel: Option<Vec2>,
    ) -> Result<(), WorldError> {
        let i = self.require(id)?;
        self.clear_stale_flags();
        let p = &mut self.players[i];
        p.pos = pos;
        if let Some(body) = body_dir_deg {
            let body = norm_deg(body.clamp(-180.0, 180.0));
            p.body_dir_deg = body;
            p.pending_body_deg = body;
        }
        if let Some(v) = vel {
            p.vel = v;
        }
        self.resolve_collisions();
        Ok(())
    }

    /// Trainer `(change_mode NAME)`.
    pub fn trainer_change_mode(&mut self, mode: PlayMode) {
        self.clear_stale_flags();
        if self.mode != mode {
            self.set_mode(mode);
            self.events.push(RefereeEvent::Mode(mode));
        }
    }

    /// Trainer `(recover)`: stamina, effort, recovery and capacity of every player restored.
    pub fn trainer_recover(&mut self) {
        let params = &self.params;
        for p in &mut self.players {
            p.recover(params);
        }
    }

    /// Trainer `(start)`: kick-off for the left team, effective only at a half boundary in
    /// `before_kick_off`; stamina is restored as at every half start. Returns whether it did.
    pub fn trainer_start(&mut self) -> bool {
        if self.mode != PlayMode::BeforeKickOff {
            return false;
        }
        let Some(side) = self.half_starting_at(self.time) else {
            return false;
        };
        self.trainer_recover();
        self.trainer_change_mode(PlayMode::KickOff(side));
        true
    }

    pub(crate) fn set_mode(&mut self, mode: PlayMode) {
        if self.mode != mode {
            self.mode = mode;
            self.referee.mode_cycles = 0;
        }
    }

    /// The player's id at `side`/`unum`, if that player is on the field.
    pub fn find(&self, side: Side, unum: u8) -> Option<PlayerId> {
        let id = PlayerId::new(side, unum)?;
        self.index_of(id).map(|_| id)
    }

    /// Ids of all players, in the world's order.
    pub fn player_ids(&self) -> impl Iterator<Item = PlayerId> + '_ {
        self.players.iter().map(|p| p.id)
    }
}
