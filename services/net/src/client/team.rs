//! A team of clients: the players of a ground-truth team policy (the static 11, the zone
//! team) each connect to an rcssserver-protocol server as an ordinary player, and the policy
//! decides their commands from the full state the server sends them
//! (`server::fullstate_l` / `fullstate_r`), which is what a client of that server can know
//! without noise.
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
use touchline_agent::wire::to_player_command;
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
    /// Server messages that could not be parsed and were skipped.
    pub skipped: u32,
    /// The latest server time.
    pub last_time: u32,
    /// Goals for and against, from the latest full state's score.
    pub score: (u32, u32),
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
    /// Set once the first full state arrived (the server sends the team what it decides on).
    full_state_seen: Arc<AtomicBool>,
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
            full_state_seen: Arc::new(AtomicBool::new(false)),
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

    /// Whether [`TeamClient::play`] has received a full state yet: until then the team cannot
    /// decide (a server started without `server::fullstate_*` for its side sends none, and
    /// `play` ends with an error saying so).
    pub fn has_full_state(&self) -> bool {
        self.full_state_seen.load(Ordering::SeqCst)
    }

    /// The flag [`TeamClient::has_full_state`] reads, for a thread that does not hold the
    /// client while it plays.
    pub fn full_state_flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.full_state_seen)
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
            skipped: 0,
            last_time: 0,
            score: (0, 0),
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
            let out = self.receive_loop(policy.as_mut(), &rx, &mut summary, stop);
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

/// A player that got this many `sense_body`s and no full state is on a server that sends
/// none.
const NO_FULL_STATE_LIMIT: u32 = 20;

/// When the team decides: once per server cycle, also in the stopped modes where the cycle
/// number stands still. In synch mode on the cycle's first `(think)` (every player's full state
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

impl TeamClient {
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
            let left = self
                .cfg
                .silence_timeout
                .saturating_sub(last_message.elapsed());
            if left.is_zero() {
                tracing::info!(
                    last_time = summary.last_time,
                    "team: the server went silent; the team leaves"
                );
                return Ok(());
            }
            let (i, bytes) = match rx.recv_timeout(left.min(Duration::from_millis(100))) {
                Ok(Incoming::Datagram(i, bytes)) => (i, bytes),
                Ok(Incoming::Failed(e)) => return Err(e),
                Err(mpsc::RecvTimeoutError::Timeout) => continue,
                Err(mpsc::RecvTimeoutError::Disconnected) => return Ok(()),
            };
            last_message = Instant::now();
            let msg = match proto::ServerMessage::parse(text_of(&bytes)) {
                Ok(m) => m,
                Err(e) => {
                    summary.skipped += 1;
                    tracing::debug!(text = %show(&bytes), error = %e, "team: skipped a server message");
                    continue;
                }
            };
            match msg {
                proto::ServerMessage::FullState(full) => {
                    summary.full_states += 1;
                    self.full_state_seen.store(true, Ordering::SeqCst);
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
        if full.cycle == 0
            && full.play_mode == proto::FullStatePlayMode::Mode(proto::PlayMode::BeforeKickOff)
        {
            // The connecting phase: nothing is placed yet and the embedded runner's team has
            // not started; a command now would move players (and draw the server's noise) a
            // number of times that depends on how long the others take to connect.
            return Ok(());
        }
        summary.score = (full.our_score, full.opp_score);
        summary.cycles += 1;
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
}
