//! A team of clients: the players of a ground-truth team policy (the static 11, the zone
//! team) each connect to an rcssserver-protocol server as an ordinary player, and the policy
//! decides their commands either from the full state the server sends them
//! (`server::fullstate_l` / `fullstate_r`, [`TeamPerception::FullState`]), which is what a
//! client of that server can know without noise, or from each player's own `sense_body` and
//! `see` ([`TeamPerception::See`], through `touchline_agent::team_sight`), which any server
//! sends, a competition's included.
//!
//! One receiving thread per player feeds one channel; the policy decides once per server
//! cycle ([`Pace`]), and each player's command goes out on its own port. In synch mode every
//! player answers its `(think)` with `(done)` after its command.

use super::link::Link;
use super::{handshake, ClientError};
use crate::datagram::{show, text_of};
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};
use touchline_agent::geometry::{Side, Vec2};
use touchline_agent::scenario::PlacedPlayer;
use touchline_agent::team::{FieldTruth, PlayerTruth, TeamPolicy};
use touchline_agent::team_sight::{SightPlayer, TeamSight, TeamSightConfig};
use touchline_agent::wire::{body_from_sense_body, sight_from_see, to_player_command};
use touchline_protocol as proto;

/// How a team connects and plays.
#[derive(Debug, Clone, PartialEq)]
pub struct TeamConfig {
    /// The server's player port.
    pub server: SocketAddr,
    /// Team name (the trainer places players by it: the scenarios' opponents are
    /// `Opponents`).
    pub team: proto::TeamName,
    /// Protocol version sent at init.
    pub version: proto::ProtocolVersion,
    /// The side the team must get (the server gives the first team to connect the left);
    /// `None` takes whichever it gets.
    pub side: Option<Side>,
    /// The players, in uniform-number order, with whether each is the goalie and where it
    /// stands before the kick-off (its own frame: own goal at x = -52.5, as `(move X Y)`).
    pub players: Vec<TeamPlayer>,
    /// With no message for this long the server is taken for gone: the team leaves.
    pub silence_timeout: Duration,
    /// What the team decides from.
    pub perception: TeamPerception,
}

/// What a team client decides from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TeamPerception {
    /// The server's full state (`server::fullstate_l` / `fullstate_r` must be on for the
    /// team's side): exact, and what the embedded runner's opponents decide on.
    #[default]
    FullState,
    /// Each player's own `sense_body` and `see`: the team's estimate of the field, on any
    /// server.
    See,
}

/// One player of a team client.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TeamPlayer {
    /// The uniform number the policy knows it by (the server must give the same).
    pub unum: u8,
    /// Connect as the goalie.
    pub goalie: bool,
    /// Where it moves to before the kick-off, in its own side's frame.
    pub home_own: Vec2,
}

impl TeamPlayer {
    /// The players of a scenario's opponents as the trainer places them (server frame, the
    /// opponents on the right), at the same spots in their own frame.
    pub fn from_placement(placed: &[PlacedPlayer]) -> Vec<TeamPlayer> {
        let mut out: Vec<TeamPlayer> = placed
            .iter()
            .map(|p| TeamPlayer {
                unum: p.unum,
                goalie: p.goalie,
                home_own: Vec2::new(-p.pos_server.x, -p.pos_server.y),
            })
            .collect();
        out.sort_by_key(|p| p.unum);
        out
    }
}

/// What a team client did.
#[derive(Debug, Clone, PartialEq)]
pub struct TeamSummary {
    /// The side the server gave.
    pub side: Side,
    /// Uniform numbers connected.
    pub unums: Vec<u8>,
    /// Server cycles decided (one decision for the whole team each).
    pub cycles: u32,
    /// Commands sent, all players together.
    pub commands: u32,
    /// Full states received, all players together.
    pub full_states: u32,
    /// Sees received, all players together.
    pub sees: u32,
    /// Server messages that could not be parsed and were skipped.
    pub skipped: u32,
    /// The latest server time.
    pub last_time: u32,
    /// Goals for and against: the latest full state's score, or the referee's goals heard.
    pub score: (u32, u32),
    /// The ball position of the latest decision, server frame: the full state's, or the
    /// team's estimate from its players' sights (`None` before any decision, or before any
    /// player saw the ball).
    pub ball_pos_server: Option<Vec2>,
}

/// The ground truth a full state carries, in the policies' terms (server frame).
pub fn truth_of(full: &proto::FullState) -> FieldTruth {
    FieldTruth {
        time: full.cycle,
        ball_pos: Vec2::new(full.ball.x_m, full.ball.y_m),
        ball_vel: Vec2::new(full.ball.vx_m_per_cycle, full.ball.vy_m_per_cycle),
        players: full
            .players
            .iter()
            .map(|p| PlayerTruth {
                side: crate::datagram::sim_side(p.side),
                unum: p.unum.get(),
                goalie: p.goalie,
                pos: Vec2::new(p.x_m, p.y_m),
                vel: Vec2::new(p.vx_m_per_cycle, p.vy_m_per_cycle),
                body_deg: p.body_dir_deg,
                neck_deg: p.neck_deg,
                stamina: p.stamina,
            })
            .collect(),
    }
}

/// A connected team: its players' ports, on the side the server gave.
pub struct TeamClient {
    cfg: TeamConfig,
    links: Vec<Link>,
    side: Side,
    /// Set once the team can decide: the first full state arrived (full state), or every
    /// player's first `sense_body` (see).
    ready: Arc<AtomicBool>,
}

impl TeamClient {
    /// Connects every player of `cfg` in order (the server numbers them as they come) and
    /// moves each to its spot.
    pub fn connect(cfg: &TeamConfig) -> Result<TeamClient, ClientError> {
        if cfg.players.is_empty() {
            return Err(ClientError::Unplayable {
                what: "a team client".to_string(),
                why: "no players to connect".to_string(),
            });
        }
        let mut team = TeamClient {
            cfg: cfg.clone(),
            links: Vec::with_capacity(cfg.players.len()),
            side: Side::Left,
            ready: Arc::new(AtomicBool::new(false)),
        };
        for (k, p) in cfg.players.iter().enumerate() {
            let mut link = Link::open(cfg.server)?;
            let init = proto::PlayerCommand::Init(proto::PlayerInit {
                team: cfg.team,
                version: Some(cfg.version),
                goalie: p.goalie,
            });
            let (got_side, unum) = handshake(
                &mut link,
                &init.to_string(),
                cfg.server,
                cfg.silence_timeout,
            )?;
            // Pushed first, so that a refusal below still says bye for it.
            team.links.push(link);
            if let Some(want) = cfg.side.filter(|w| *w != got_side) {
                return Err(ClientError::Unplayable {
                    what: format!("team {} on side {}", cfg.team.as_str(), want.letter()),
                    why: format!(
                        "the server gave side {} (the first team to connect plays left)",
                        got_side.letter()
                    ),
                });
            }
            if (k > 0 && got_side != team.side) || unum.get() != p.unum {
                return Err(ClientError::Unplayable {
                    what: format!("team {} player {}", cfg.team.as_str(), p.unum),
                    why: format!(
                        "the server gave {} {} (is another client of team {} connected?)",
                        got_side.letter(),
                        unum.get(),
                        cfg.team.as_str()
                    ),
                });
            }
            team.side = got_side;
            let home = p.home_own;
            if let Some(link) = team.links.last() {
                link.send(&format!(
                    "(move {} {})",
                    proto::Num(home.x),
                    proto::Num(home.y)
                ))?;
            }
        }
        tracing::info!(team = cfg.team.as_str(), side = ?team.side, players = team.links.len(), "team connected");
        Ok(team)
    }

    /// The side the server gave.
    pub fn side(&self) -> Side {
        self.side
    }

    /// Whether [`TeamClient::play`] has what it decides from yet: with full state, a full
    /// state (a server started without `server::fullstate_*` for its side sends none, and
    /// `play` ends with an error saying so); with see, every player's first `sense_body`.
    pub fn is_ready(&self) -> bool {
        self.ready.load(Ordering::SeqCst)
    }

    /// The flag [`TeamClient::is_ready`] reads, for a thread that does not hold the client
    /// while it plays.
    pub fn ready_flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.ready)
    }

    /// Plays `policy` until the server goes silent for the configured timeout or `stop` is
    /// set.
    pub fn play(
        &self,
        mut policy: Box<dyn TeamPolicy>,
        stop: &AtomicBool,
    ) -> Result<TeamSummary, ClientError> {
        let mut summary = TeamSummary {
            side: self.side,
            unums: self.cfg.players.iter().map(|p| p.unum).collect(),
            cycles: 0,
            commands: 0,
            full_states: 0,
            sees: 0,
            skipped: 0,
            last_time: 0,
            score: (0, 0),
            ball_pos_server: None,
        };
        let (tx, rx) = mpsc::channel();
        let done = AtomicBool::new(false);
        // Cloned before any reader starts: a failure then leaves no thread behind.
        let readers = self
            .links
            .iter()
            .map(Link::try_clone)
            .collect::<Result<Vec<_>, _>>()?;
        std::thread::scope(|scope| -> Result<(), ClientError> {
            for (i, mut reader) in readers.into_iter().enumerate() {
                let tx = tx.clone();
                let done = &done;
                scope.spawn(move || {
                    while !done.load(Ordering::Relaxed) {
                        let item = match reader.recv(Duration::from_millis(50)) {
                            Ok(Some(bytes)) => Incoming::Datagram(i, bytes),
                            Ok(None) => continue,
                            Err(e) => Incoming::Failed(e),
                        };
                        let failed = matches!(item, Incoming::Failed(_));
                        // The receiving loop has ended when the channel is closed.
                        if tx.send(item).is_err() || failed {
                            return;
                        }
                    }
                });
            }
            drop(tx);
            let out = match self.cfg.perception {
                TeamPerception::FullState => {
                    self.receive_loop(policy.as_mut(), &rx, &mut summary, stop)
                }
                TeamPerception::See => {
                    self.receive_sights(policy.as_mut(), &rx, &mut summary, stop)
                }
            };
            done.store(true, Ordering::Relaxed);
            out
        })?;
        Ok(summary)
    }
}

impl Drop for TeamClient {
    fn drop(&mut self) {
        for link in &self.links {
            // The server may be gone already: a lost bye changes nothing.
            if let Err(e) = link.send(&proto::PlayerCommand::Bye.to_string()) {
                tracing::debug!(error = %e, "team: bye not sent");
            }
        }
    }
}

/// Connects `cfg.players`, plays `make(side)`'s policy until the server goes silent or
/// `stop` is set, and says `(bye)` for every player.
pub fn run_team(
    cfg: &TeamConfig,
    make: &dyn Fn(Side) -> Box<dyn TeamPolicy>,
    stop: &AtomicBool,
) -> Result<TeamSummary, ClientError> {
    let team = TeamClient::connect(cfg)?;
    team.play(make(team.side()), stop)
}

/// Whether the game is still in its connecting phase (`before_kick_off` at time 0): nothing
/// is placed yet and the embedded runner's team has not started; a command now would move
/// players (and draw the server's noise) a number of times that depends on how long the
/// others take to connect, so the team sends none.
fn connecting(time: u32, mode: proto::PlayMode) -> bool {
    time == 0 && mode == proto::PlayMode::BeforeKickOff
}

/// A player that got this many `sense_body`s and no full state is on a server that sends
/// none.
const NO_FULL_STATE_LIMIT: u32 = 20;

/// When the team decides: once per server cycle, also in the stopped modes where the cycle
/// number stands still. With see, in real time, once every player's `sense_body` of a new
/// cycle came, or half a cycle after the first of them ([`Pace::on_sense_body`]); in synch
/// mode the receiving loop holds the `(done)`s of the round that the first `think` opened
/// until every player's `think` came (each player's `see` comes before its `think`), or half a
/// cycle. In synch mode on the cycle's first `(think)` (every player's full state
/// of the cycle came before its own `think`, and no state of the next cycle can come before
/// every `(done)` of this one), so each player's command goes out before its `(done)`; a
/// player's second `think` before the round is complete starts the next cycle (a lost datagram,
/// or the states buffered while the others connected). In real time (no `think` yet) on the
/// first full state of a new cycle number, or the first one half a cycle after the last
/// decision (the server sends a cycle's messages in one burst, 100 ms apart).
struct Pace {
    synch: bool,
    decided: bool,
    answered: Vec<bool>,
    last: Option<(u32, Instant)>,
    /// See, real time: who sent the open round's `sense_body`.
    bodies: Vec<bool>,
    /// See, real time: the open round's cycle and first `sense_body`.
    round: Option<(u32, Instant)>,
}

/// Real time: a full state this long after the last decision belongs to a new cycle.
const HALF_CYCLE: Duration = Duration::from_millis(50);

impl Pace {
    fn new(players: usize) -> Pace {
        Pace {
            synch: false,
            decided: false,
            answered: vec![false; players],
            last: None,
            bodies: vec![false; players],
            round: None,
        }
    }

    /// See, real time: player `i`'s `sense_body` of `cycle` arrived at `now`: whether to
    /// decide once it is taken in.
    fn on_sense_body(&mut self, i: usize, cycle: u32, now: Instant) -> bool {
        if self.synch {
            return false;
        }
        match self.round {
            None => {
                // A late one of the cycle just decided (its deadline left it out).
                let late = self
                    .last
                    .is_some_and(|(c, at)| c == cycle && now.duration_since(at) < HALF_CYCLE);
                if late {
                    return false;
                }
                self.round = Some((cycle, now));
                self.bodies.iter_mut().for_each(|b| *b = false);
            }
            Some(_) if self.bodies.get(i).copied().unwrap_or(false) => {
                // Its next cycle's, before the round was decided (the deadline fell between
                // two reads): decide now, late but once, and the new round starts with it.
                self.last = Some((cycle, now));
                self.round = Some((cycle, now));
                self.bodies.iter_mut().for_each(|b| *b = false);
                if let Some(b) = self.bodies.get_mut(i) {
                    *b = true;
                }
                return true;
            }
            Some(_) => {}
        }
        if let Some(b) = self.bodies.get_mut(i) {
            *b = true;
        }
        if self.bodies.iter().all(|b| *b) {
            self.close_round(now);
            return true;
        }
        false
    }

    /// See, real time: whether the open round's half cycle is over at `now` (then it is
    /// decided).
    fn on_idle(&mut self, now: Instant) -> bool {
        if self.synch {
            // A round opened before the first think: synch mode decides on thinks.
            self.round = None;
            return false;
        }
        let due = self
            .round
            .is_some_and(|(_, since)| now.duration_since(since) >= HALF_CYCLE);
        if due {
            self.close_round(now);
        }
        due
    }

    /// When [`Pace::on_idle`] will next decide.
    fn deadline(&self) -> Option<Instant> {
        self.round.map(|(_, since)| since + HALF_CYCLE)
    }

    fn close_round(&mut self, now: Instant) {
        if let Some((cycle, _)) = self.round.take() {
            self.last = Some((cycle, now));
        }
    }

    /// A full state of `cycle` arrived at `now`: whether to decide on it.
    fn on_full_state(&mut self, cycle: u32, now: Instant) -> bool {
        if self.synch {
            return false;
        }
        let due = self
            .last
            .is_none_or(|(c, at)| c != cycle || now.duration_since(at) >= HALF_CYCLE);
        if due {
            self.last = Some((cycle, now));
        }
        due
    }

    /// Player `i`'s `(think)` arrived: whether to decide before its `(done)`.
    fn on_think(&mut self, i: usize) -> bool {
        self.synch = true;
        if self.answered.get(i).copied().unwrap_or(false) {
            self.answered.iter_mut().for_each(|a| *a = false);
            self.decided = false;
        }
        let due = !self.decided;
        self.decided = true;
        if let Some(a) = self.answered.get_mut(i) {
            *a = true;
        }
        if self.answered.iter().all(|a| *a) {
            self.answered.iter_mut().for_each(|a| *a = false);
            self.decided = false;
        }
        due
    }
}

/// What a receiving thread passes on.
enum Incoming {
    Datagram(usize, Vec<u8>),
    Failed(ClientError),
}

/// What the receiving loops get next.
enum Next {
    /// Player `.0`'s message.
    Message(usize, proto::ServerMessage),
    /// Nothing within the wait (or a message that could not be read).
    Idle,
    /// The server went silent, or the readers stopped: the team leaves.
    Over,
}

/// The `(done)`s of a synch round held until the team decided (see).
struct Hold {
    since: Instant,
    players: Vec<usize>,
}

impl TeamClient {
    /// The next server message, waiting at most `wait`; the silence timeout counts from
    /// `last_message`.
    fn next_message(
        &self,
        rx: &mpsc::Receiver<Incoming>,
        last_message: &mut Instant,
        summary: &mut TeamSummary,
        wait: Duration,
    ) -> Result<Next, ClientError> {
        let left = self
            .cfg
            .silence_timeout
            .saturating_sub(last_message.elapsed());
        if left.is_zero() {
            tracing::info!(
                last_time = summary.last_time,
                "team: the server went silent; the team leaves"
            );
            return Ok(Next::Over);
        }
        let (i, bytes) = match rx.recv_timeout(left.min(wait)) {
            Ok(Incoming::Datagram(i, bytes)) => (i, bytes),
            Ok(Incoming::Failed(e)) => return Err(e),
            Err(mpsc::RecvTimeoutError::Timeout) => return Ok(Next::Idle),
            Err(mpsc::RecvTimeoutError::Disconnected) => return Ok(Next::Over),
        };
        *last_message = Instant::now();
        match proto::ServerMessage::parse(text_of(&bytes)) {
            Ok(m) => Ok(Next::Message(i, m)),
            Err(e) => {
                summary.skipped += 1;
                tracing::debug!(text = %show(&bytes), error = %e, "team: skipped a server message");
                Ok(Next::Idle)
            }
        }
    }

    fn receive_loop(
        &self,
        policy: &mut dyn TeamPolicy,
        rx: &mpsc::Receiver<Incoming>,
        summary: &mut TeamSummary,
        stop: &AtomicBool,
    ) -> Result<(), ClientError> {
        let mut last_message = Instant::now();
        let mut bodies_without_full_state = 0u32;
        let mut pace = Pace::new(self.links.len());
        let mut latest: Option<Box<proto::FullState>> = None;
        while !stop.load(Ordering::Relaxed) {
            let (i, msg) = match self.next_message(
                rx,
                &mut last_message,
                summary,
                Duration::from_millis(100),
            )? {
                Next::Message(i, msg) => (i, msg),
                Next::Idle => continue,
                Next::Over => return Ok(()),
            };
            match msg {
                proto::ServerMessage::FullState(full) => {
                    summary.full_states += 1;
                    self.ready.store(true, Ordering::SeqCst);
                    summary.last_time = full.cycle;
                    let due = pace.on_full_state(full.cycle, Instant::now());
                    latest = Some(full);
                    if due {
                        self.decide(policy, latest.as_deref(), summary)?;
                    }
                }
                proto::ServerMessage::SenseBody(sb) => {
                    summary.last_time = sb.cycle;
                    if i == 0 && summary.full_states == 0 {
                        bodies_without_full_state += 1;
                        if bodies_without_full_state >= NO_FULL_STATE_LIMIT {
                            return Err(ClientError::Unplayable {
                            what: format!("team {} at {}", self.cfg.team.as_str(), self.cfg.server),
                            why: format!(
                                "{NO_FULL_STATE_LIMIT} sense_body messages and no full state: the team decides from the full state, start the server with server::fullstate_{}=1",
                                summary.side.letter()
                            ),
                        });
                        }
                    }
                }
                proto::ServerMessage::Think => {
                    if pace.on_think(i) {
                        self.decide(policy, latest.as_deref(), summary)?;
                    }
                    self.links[i].send("(done)")?;
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// One decision of the whole team on `full`, each player's command on its own port.
    fn decide(
        &self,
        policy: &mut dyn TeamPolicy,
        full: Option<&proto::FullState>,
        summary: &mut TeamSummary,
    ) -> Result<(), ClientError> {
        let Some(full) = full else {
            return Ok(());
        };
        if matches!(full.play_mode, proto::FullStatePlayMode::Mode(m) if connecting(full.cycle, m))
        {
            return Ok(());
        }
        summary.score = (full.our_score, full.opp_score);
        summary.cycles += 1;
        summary.ball_pos_server = Some(Vec2::new(full.ball.x_m, full.ball.y_m));
        for (unum, command) in policy.decide(&truth_of(full)) {
            let Some(k) = self.cfg.players.iter().position(|p| p.unum == unum) else {
                continue;
            };
            // The protocol's shortest round-trip numbers: the server applies exactly the
            // command decided, as the embedded runner does.
            self.links[k].send(&to_player_command(&command).to_string())?;
            summary.commands += 1;
        }
        Ok(())
    }
}

impl TeamClient {
    /// [`TeamClient::receive_loop`] from the players' own `sense_body` and `see`.
    fn receive_sights(
        &self,
        policy: &mut dyn TeamPolicy,
        rx: &mpsc::Receiver<Incoming>,
        summary: &mut TeamSummary,
        stop: &AtomicBool,
    ) -> Result<(), ClientError> {
        let players: Vec<SightPlayer> = self
            .cfg
            .players
            .iter()
            .map(|p| SightPlayer {
                unum: p.unum,
                goalie: p.goalie,
            })
            .collect();
        let mut sight = TeamSight::new(TeamSightConfig::new(
            self.side,
            self.cfg.team.as_str(),
            players,
        ));
        let mut seen = SeenSoFar {
            bodies: vec![false; self.links.len()],
            // The init reply's mode on a server that just started; a team that joins later
            // hears the changes, and its time is past 0 anyway.
            play_mode: proto::PlayMode::BeforeKickOff,
            time: 0,
        };
        let mut last_message = Instant::now();
        let mut pace = Pace::new(self.links.len());
        let mut hold: Option<Hold> = None;
        while !stop.load(Ordering::Relaxed) {
            let now = Instant::now();
            let deadline = pace
                .deadline()
                .into_iter()
                .chain(hold.as_ref().map(|h| h.since + HALF_CYCLE))
                .min();
            let wait = deadline.map_or(Duration::from_millis(100), |d| {
                d.saturating_duration_since(now)
                    .min(Duration::from_millis(100))
            });
            let next = self.next_message(rx, &mut last_message, summary, wait)?;
            let now = Instant::now();
            // Checked after every message too: a steady stream of them never lets the wait
            // run out.
            if pace.on_idle(now) {
                self.decide_from_sight(policy, &mut sight, &seen, summary)?;
            }
            if hold
                .as_ref()
                .is_some_and(|h| now.duration_since(h.since) >= HALF_CYCLE)
            {
                self.release(policy, &mut sight, &seen, summary, &mut hold)?;
            }
            let (i, msg) = match next {
                Next::Message(i, msg) => (i, msg),
                Next::Idle => continue,
                Next::Over => return Ok(()),
            };
            let Some(unum) = self.cfg.players.get(i).map(|p| p.unum) else {
                continue;
            };
            match msg {
                proto::ServerMessage::SenseBody(sb) => {
                    summary.last_time = sb.cycle;
                    seen.time = seen.time.max(sb.cycle);
                    sight.sense_body(unum, body_from_sense_body(&sb));
                    if let Some(b) = seen.bodies.get_mut(i) {
                        *b = true;
                    }
                    if seen.bodies.iter().all(|b| *b) {
                        self.ready.store(true, Ordering::SeqCst);
                    }
                    if pace.on_sense_body(i, sb.cycle, now) {
                        self.decide_from_sight(policy, &mut sight, &seen, summary)?;
                    }
                }
                proto::ServerMessage::See(see) => {
                    summary.sees += 1;
                    sight.see(unum, sight_from_see(&see));
                }
                proto::ServerMessage::Think => {
                    if pace.on_think(i) {
                        // The first think of a new round: one held from a round that never
                        // completed (a lost datagram) is decided and answered first.
                        self.release(policy, &mut sight, &seen, summary, &mut hold)?;
                        hold = Some(Hold {
                            since: now,
                            players: vec![i],
                        });
                    } else if let Some(h) = hold.as_mut() {
                        h.players.push(i);
                    } else {
                        // A think after the round was decided at its half cycle.
                        self.links[i].send("(done)")?;
                    }
                    if hold
                        .as_ref()
                        .is_some_and(|h| h.players.len() >= self.links.len())
                    {
                        self.release(policy, &mut sight, &seen, summary, &mut hold)?;
                    }
                }
                proto::ServerMessage::Hear(h) => {
                    if let (proto::Speaker::Referee, proto::Heard::Referee(r)) =
                        (&h.sender, &h.message)
                    {
                        match *r {
                            proto::RefereeMessage::PlayMode(m) => seen.play_mode = m,
                            // Every player hears it: the score is set, not counted.
                            proto::RefereeMessage::Goal { side, score } => {
                                if side == crate::datagram::proto_side(self.side) {
                                    summary.score.0 = score;
                                } else {
                                    summary.score.1 = score;
                                }
                            }
                            _ => {}
                        }
                    }
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// Decides the held round, then answers its `think`s.
    fn release(
        &self,
        policy: &mut dyn TeamPolicy,
        sight: &mut TeamSight,
        seen: &SeenSoFar,
        summary: &mut TeamSummary,
        hold: &mut Option<Hold>,
    ) -> Result<(), ClientError> {
        let Some(h) = hold.take() else {
            return Ok(());
        };
        self.decide_from_sight(policy, sight, seen, summary)?;
        for i in h.players {
            self.links[i].send("(done)")?;
        }
        Ok(())
    }

    /// One decision of the whole team on its estimate of the field.
    fn decide_from_sight(
        &self,
        policy: &mut dyn TeamPolicy,
        sight: &mut TeamSight,
        seen: &SeenSoFar,
        summary: &mut TeamSummary,
    ) -> Result<(), ClientError> {
        // Taken in also while connecting: the players localise from their first sees.
        let truth = sight.estimate();
        if connecting(seen.time, seen.play_mode) {
            return Ok(());
        }
        summary.cycles += 1;
        summary.ball_pos_server = sight.ball().map(|b| b.pos_server);
        let commands = policy.decide(&truth);
        sight.note_commands(&commands);
        for (unum, command) in commands {
            let Some(k) = self.cfg.players.iter().position(|p| p.unum == unum) else {
                continue;
            };
            self.links[k].send(&to_player_command(&command).to_string())?;
            summary.commands += 1;
        }
        Ok(())
    }
}

/// What the see loop knows beside the players' senses.
struct SeenSoFar {
    /// Who has sent a `sense_body` yet.
    bodies: Vec<bool>,
    /// The latest play mode the referee announced.
    play_mode: proto::PlayMode,
    /// The latest server time.
    time: u32,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn synch_decides_on_each_cycles_first_think() {
        let mut p = Pace::new(3);
        // Player 0 connected first: one think of an earlier cycle is still buffered.
        assert!(p.on_think(0));
        // Its second think starts the next cycle, which the others then join.
        assert!(p.on_think(0));
        assert!(!p.on_think(2));
        assert!(!p.on_think(1));
        // The round is complete: the next think, whoever's, is a new cycle.
        assert!(p.on_think(1));
        assert!(!p.on_think(0));
        assert!(!p.on_think(2));
        // Full states never decide in synch mode.
        assert!(!p.on_full_state(7, Instant::now()));
    }

    #[test]
    fn real_time_decides_once_per_cycle_also_when_the_time_stands_still() {
        let mut p = Pace::new(2);
        let t0 = Instant::now();
        let ms = |n: u64| t0 + Duration::from_millis(n);
        assert!(p.on_full_state(10, ms(0)));
        assert!(!p.on_full_state(10, ms(1)));
        assert!(p.on_full_state(11, ms(100)));
        assert!(!p.on_full_state(11, ms(101)));
        // A stopped mode: the same cycle number, 100 ms later.
        assert!(p.on_full_state(11, ms(200)));
        assert!(!p.on_full_state(11, ms(201)));
    }

    #[test]
    fn real_time_sights_decide_once_every_body_came_or_half_a_cycle_after_the_first() {
        let mut p = Pace::new(3);
        let t0 = Instant::now();
        let ms = |n: u64| t0 + Duration::from_millis(n);
        // Every body of cycle 10: decided on the last.
        assert!(!p.on_sense_body(0, 10, ms(0)));
        assert!(!p.on_sense_body(2, 10, ms(1)));
        assert_eq!(p.deadline(), Some(ms(50)));
        assert!(p.on_sense_body(1, 10, ms(2)));
        assert_eq!(p.deadline(), None);
        assert!(!p.on_idle(ms(60)));
        // Cycle 11: player 1's body is lost; decided half a cycle after the first.
        assert!(!p.on_sense_body(1, 11, ms(100)));
        assert!(!p.on_sense_body(0, 11, ms(101)));
        assert!(!p.on_idle(ms(149)));
        assert!(p.on_idle(ms(150)));
        // It comes late: nothing more for cycle 11.
        assert!(!p.on_sense_body(2, 11, ms(155)));
        // A stopped mode: cycle 11 again, 100 ms later, is a new round.
        assert!(!p.on_sense_body(0, 11, ms(200)));
        assert!(!p.on_sense_body(1, 11, ms(201)));
        // The loop missed the deadline and player 0's next body comes: decided then, once.
        assert!(p.on_sense_body(0, 12, ms(300)));
        assert!(!p.on_sense_body(1, 12, ms(301)));
        assert!(p.on_sense_body(2, 12, ms(302)));
        // Synch mode: bodies never decide.
        assert!(p.on_think(0));
        assert!(!p.on_sense_body(1, 13, ms(400)));
        assert!(!p.on_idle(ms(500)));
    }
}
