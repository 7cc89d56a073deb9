//! The embedded simulator served over the rcssserver protocol: a player port (6000), a
//! trainer port (port + 1), one dedicated socket per connected client (the server answers
//! from a new port, reference §4.3), real-time or synch-mode cycles (§4.1, §4.2).
//!
//! [`Server::from_sockets`] takes already bound sockets (tests bind `127.0.0.1:0`),
//! [`Server::spawn`] runs it on a thread and returns a [`ServerHandle`] with the addresses, a
//! shutdown, the manual clock of [`Timing::Manual`] and a ground-truth snapshot.
//!
//! Architecture: every socket has a reader thread that forwards datagrams into one channel;
//! the game thread alone owns the `World` and handles events in arrival order, so trainer and
//! player commands of one think window are applied in the order they arrived, as on the real
//! server.

mod fullstate;
mod game;
mod gamelog;
mod monitor;
mod texts;

pub use gamelog::{rcg_stamp, GameLogConfig};
pub use texts::ParamOverrides;

/// The `server_param`, `player_param` and 18 `player_type` lines of rcssserver 19 (protocol
/// 18+ layout, as the reference run sent them), in the order a `.rcg` game log's header holds
/// them.
pub fn param_lines_v19() -> Vec<String> {
    texts::ParamTexts::new(true, false).messages
}

use crate::datagram::{spawn_reader, Received};
use game::Game;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use touchline_sim as sim;

/// When the simulation steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Timing {
    /// Real-time mode: a step every `step` of wall-clock time (rcssserver `simulator_step`,
    /// 100 ms); commands take effect as they arrive.
    RealTime {
        /// Wall-clock time per cycle.
        step: Duration,
    },
    /// Real-time semantics, but the clock is the caller's: a step happens on every
    /// [`ServerHandle::tick`] (tests drive time without sleeping).
    Manual,
    /// Synch mode (`server::synch_mode`): step, sensors, `(think)`, then wait for every
    /// player's `(done)` (§4.2).
    Synch,
}

impl Timing {
    /// Real time with rcssserver's 100 ms cycle.
    pub const REAL_TIME: Timing = Timing::RealTime {
        step: Duration::from_millis(100),
    };

    fn is_synch(self) -> bool {
        matches!(self, Timing::Synch)
    }
}

/// How the server runs.
#[derive(Debug, Clone, PartialEq)]
pub struct ServerConfig {
    /// Real time, manual or synch.
    pub timing: Timing,
    /// The simulator's configuration (seed, noise, referee).
    pub world: sim::WorldConfig,
    /// Synch mode: how long the server waits for all `(done)`s before it moves on (rcssserver
    /// prints "Someone missed a cycle" after 1250 ms).
    pub think_timeout: Duration,
    /// Synch mode: the extra wait per cycle while the time is 0 (rcssserver sleeps 50 ms, a
    /// connecting phase of ~20 cycles/s).
    pub before_kick_off_pause: Duration,
    /// Parameter values written into the `server_param` / `player_param` messages.
    pub params: ParamOverrides,
    /// `server::game_logging`: where the `.rcg` game log goes.
    pub game_log: Option<GameLogConfig>,
    /// `player::` parameters of the heterogeneous types (count, ranges, seed, limits).
    pub hetero: sim::hetero::HeteroParams,
}

impl Default for ServerConfig {
    /// rcssserver's defaults with the referee on (the reference runs' `coach_w_referee`), the
    /// server's noise, seed 1.
    fn default() -> Self {
        Self {
            timing: Timing::REAL_TIME,
            world: sim::WorldConfig {
                seed: 1,
                referee: sim::RefereeMode::On,
                ..sim::WorldConfig::default()
            },
            think_timeout: Duration::from_millis(1250),
            before_kick_off_pause: Duration::from_millis(50),
            params: ParamOverrides::default(),
            game_log: None,
            hetero: sim::hetero::HeteroParams::default(),
        }
    }
}

/// Why the server could not start or stopped.
#[derive(Debug, thiserror::Error)]
pub enum ServerError {
    /// A socket could not be bound or configured.
    #[error("socket {what}: {source}")]
    Socket {
        /// Which socket and what was done to it.
        what: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The game thread panicked.
    #[error("the server thread panicked")]
    Panicked,
}

impl ServerError {
    fn socket(what: impl Into<String>) -> impl FnOnce(std::io::Error) -> ServerError {
        let what = what.into();
        move |source| ServerError::Socket { what, source }
    }
}

/// Counts of what the server did, returned at shutdown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ServerStats {
    /// Simulation steps run.
    pub steps: u64,
    /// Datagrams received on every socket.
    pub datagrams: u64,
    /// `(error ...)` replies sent.
    pub errors_sent: u64,
    /// Synch-mode cycles that ended by the think timeout rather than all `(done)`s.
    pub missed_cycles: u64,
    /// Players that connected.
    pub players_connected: u32,
}

/// One object of the ground-truth snapshot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthPlayer {
    /// `l` or `r`.
    pub side: sim::Side,
    /// Uniform number.
    pub unum: u8,
    /// Global position, metres.
    pub pos_m: sim::Vec2,
    /// Global body direction, degrees.
    pub body_dir_deg: f64,
}

/// The server's ground truth after the latest step or trainer action (for tests and logs).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Truth {
    /// Server time.
    pub time: u32,
    /// Steps run since start.
    pub steps: u64,
    /// The play mode's wire name.
    pub play_mode: String,
    /// Ball position, metres.
    pub ball_m: sim::Vec2,
    /// Every player.
    pub players: Vec<TruthPlayer>,
}

/// Which socket a datagram came in on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Port {
    /// The public player port (init, reconnect).
    PlayerMain,
    /// The public trainer port.
    TrainerMain,
    /// The dedicated socket of connected player `index`.
    Player(usize),
    /// The dedicated socket of the trainer.
    Trainer,
    /// The dedicated socket of monitor `index`.
    Monitor(usize),
    /// The public online-coach port.
    OnlineCoachMain,
    /// The dedicated socket of the online coach of side `index` (0 left, 1 right).
    OnlineCoach(usize),
}

/// What the game thread reacts to.
#[derive(Debug)]
pub(crate) enum Event {
    Datagram(Received<Port>),
    Tick,
    Shutdown,
}

/// What the game thread needs to open dedicated sockets.
pub(crate) struct Spawner {
    ip: std::net::IpAddr,
    tx: Sender<Event>,
    stop: Arc<AtomicBool>,
    readers: Vec<JoinHandle<()>>,
}

impl Spawner {
    /// Binds a new socket on the server's address (port chosen by the OS) and starts reading it.
    pub(crate) fn open(&mut self, port: Port) -> std::io::Result<Arc<UdpSocket>> {
        let socket = Arc::new(UdpSocket::bind(SocketAddr::new(self.ip, 0))?);
        self.start(Arc::clone(&socket), port)?;
        Ok(socket)
    }

    fn start(&mut self, socket: Arc<UdpSocket>, port: Port) -> std::io::Result<()> {
        let h = spawn_reader(
            socket,
            port,
            self.tx.clone(),
            Arc::clone(&self.stop),
            Event::Datagram,
        )?;
        self.readers.push(h);
        Ok(())
    }
}

/// A server ready to run on its two bound sockets.
pub struct Server {
    player: Arc<UdpSocket>,
    trainer: Arc<UdpSocket>,
    olcoach: Option<Arc<UdpSocket>>,
    config: ServerConfig,
}

impl Server {
    /// A server with its player and trainer ports where the caller says (rcssserver's
    /// `server::port` and `server::coach_port`).
    pub fn bind_ports(
        player_addr: SocketAddr,
        trainer_addr: SocketAddr,
        config: ServerConfig,
    ) -> Result<Server, ServerError> {
        let player = UdpSocket::bind(player_addr)
            .map_err(ServerError::socket(format!("bind {player_addr}")))?;
        let trainer = UdpSocket::bind(trainer_addr)
            .map_err(ServerError::socket(format!("bind {trainer_addr}")))?;
        Ok(Server::from_sockets(player, trainer, config))
    }

    /// Binds the player port at `addr` and the trainer port at `addr`'s port + 1 (port 0
    /// binds two ephemeral ports).
    pub fn bind(addr: SocketAddr, config: ServerConfig) -> Result<Server, ServerError> {
        let player = UdpSocket::bind(addr).map_err(ServerError::socket(format!("bind {addr}")))?;
        let mut trainer_addr = addr;
        if addr.port() != 0 {
            trainer_addr.set_port(addr.port().saturating_add(1));
        }
        let trainer = UdpSocket::bind(trainer_addr)
            .map_err(ServerError::socket(format!("bind {trainer_addr}")))?;
        Ok(Server::from_sockets(player, trainer, config))
    }

    /// A server on already bound sockets (the player port and the trainer port).
    pub fn from_sockets(player: UdpSocket, trainer: UdpSocket, config: ServerConfig) -> Server {
        Server {
            player: Arc::new(player),
            trainer: Arc::new(trainer),
            olcoach: None,
            config,
        }
    }

    /// Also serves online coaches (`server::olcoach_port`) on `socket`.
    pub fn with_online_coach(mut self, socket: UdpSocket) -> Server {
        self.olcoach = Some(Arc::new(socket));
        self
    }

    /// Runs the server on a new thread.
    pub fn spawn(self) -> Result<ServerHandle, ServerError> {
        let player_addr = self
            .player
            .local_addr()
            .map_err(ServerError::socket("player port address"))?;
        let trainer_addr = self
            .trainer
            .local_addr()
            .map_err(ServerError::socket("trainer port address"))?;
        let (tx, rx) = mpsc::channel();
        let stop = Arc::new(AtomicBool::new(false));
        let mut spawner = Spawner {
            ip: player_addr.ip(),
            tx: tx.clone(),
            stop: Arc::clone(&stop),
            readers: Vec::new(),
        };
        spawner
            .start(Arc::clone(&self.player), Port::PlayerMain)
            .map_err(ServerError::socket("player port reader"))?;
        spawner
            .start(Arc::clone(&self.trainer), Port::TrainerMain)
            .map_err(ServerError::socket("trainer port reader"))?;
        let olcoach_addr = match &self.olcoach {
            Some(s) => {
                spawner
                    .start(Arc::clone(s), Port::OnlineCoachMain)
                    .map_err(ServerError::socket("online coach port reader"))?;
                Some(
                    s.local_addr()
                        .map_err(ServerError::socket("online coach port address"))?,
                )
            }
            None => None,
        };
        let ticker = match self.config.timing {
            Timing::RealTime { step } => Some(spawn_ticker(step, tx.clone(), Arc::clone(&stop))),
            Timing::Manual | Timing::Synch => None,
        };
        let truth = Arc::new(Mutex::new(Truth::default()));
        let game = Game::new(
            self.config.clone(),
            Arc::clone(&self.player),
            Arc::clone(&self.trainer),
            self.olcoach.clone(),
            Arc::clone(&truth),
        );
        let thread_stop = Arc::clone(&stop);
        let thread = std::thread::Builder::new()
            .name("touchline-net-server".to_string())
            .spawn(move || {
                let stats = run_game(game, &rx, &mut spawner);
                thread_stop.store(true, Ordering::Relaxed);
                for r in spawner.readers.drain(..) {
                    let _ = r.join();
                }
                if let Some(t) = ticker {
                    let _ = t.join();
                }
                stats
            })
            .map_err(ServerError::socket("server thread"))?;
        tracing::info!(%player_addr, %trainer_addr, timing = ?self.config.timing, "serving");
        Ok(ServerHandle {
            tx,
            stop,
            thread: Some(thread),
            player_addr,
            trainer_addr,
            olcoach_addr,
            truth,
        })
    }
}

fn spawn_ticker(step: Duration, tx: Sender<Event>, stop: Arc<AtomicBool>) -> JoinHandle<()> {
    std::thread::spawn(move || {
        // Absolute deadlines, so the cycle length does not drift with the handling time.
        let mut next = Instant::now() + step;
        while !stop.load(Ordering::Relaxed) {
            let now = Instant::now();
            if now < next {
                std::thread::sleep((next - now).min(Duration::from_millis(20)));
                continue;
            }
            if tx.send(Event::Tick).is_err() {
                return;
            }
            next += step;
            if next + step < now {
                // Far behind (the machine stalled): skip the missed cycles instead of bursting.
                next = now + step;
            }
        }
    })
}

/// The game loop: real-time and manual mode react to ticks, synch mode drives itself.
fn run_game(mut game: Game, rx: &Receiver<Event>, spawner: &mut Spawner) -> ServerStats {
    if game.config.timing.is_synch() {
        run_synch(&mut game, rx, spawner);
    } else {
        while let Ok(ev) = rx.recv() {
            match ev {
                Event::Datagram(d) => game.handle_datagram(d, spawner),
                Event::Tick => {
                    game.step();
                    if game.game_over {
                        break;
                    }
                    game.send_sensors(false);
                    game.send_late_sees();
                }
                Event::Shutdown => break,
            }
        }
    }
    game.close_log();
    game.stats
}

fn run_synch(game: &mut Game, rx: &Receiver<Event>, spawner: &mut Spawner) {
    const IDLE_WAIT: Duration = Duration::from_millis(50);
    loop {
        // A shutdown is heard every cycle, also when nobody is there to answer a think.
        match rx.try_recv() {
            Ok(Event::Datagram(d)) => game.handle_datagram(d, spawner),
            Ok(Event::Shutdown) | Err(std::sync::mpsc::TryRecvError::Disconnected) => return,
            Ok(Event::Tick) | Err(std::sync::mpsc::TryRecvError::Empty) => {}
        }
        if !game.anyone_to_wait_for() && (game.in_before_kick_off() || game.is_over()) {
            // Nobody connected before a kick-off, or after the end: nothing to simulate, wait
            // for an init (once a game has begun it runs on, as rcssserver's does, to its end).
            match rx.recv_timeout(IDLE_WAIT) {
                Ok(Event::Datagram(d)) => game.handle_datagram(d, spawner),
                Ok(Event::Tick) | Err(RecvTimeoutError::Timeout) => {}
                Ok(Event::Shutdown) | Err(RecvTimeoutError::Disconnected) => return,
            }
            continue;
        }
        game.step();
        if game.game_over {
            return;
        }
        game.send_sensors(true);
        game.send_think();
        game.send_late_sees();
        let started = Instant::now();
        let deadline = started + game.config.think_timeout;
        // rcssserver's `doSendThink` sleeps while the time is 0 (the connecting phase), not
        // in the before_kick_off of a later half.
        let pause_end = if game.time() == 0 {
            started + game.config.before_kick_off_pause
        } else {
            started
        };
        loop {
            let now = Instant::now();
            if game.all_done() && now >= pause_end {
                break;
            }
            if now >= deadline {
                game.stats.missed_cycles += 1;
                tracing::warn!(
                    time = game.time(),
                    "someone missed a cycle: no (done) within the think timeout"
                );
                break;
            }
            let until = if game.all_done() { pause_end } else { deadline };
            match rx.recv_timeout(until.saturating_duration_since(now)) {
                Ok(Event::Datagram(d)) => game.handle_datagram(d, spawner),
                Ok(Event::Tick) | Err(RecvTimeoutError::Timeout) => {}
                Ok(Event::Shutdown) | Err(RecvTimeoutError::Disconnected) => return,
            }
        }
    }
}

/// A running server: its addresses, its clock (manual timing) and its shutdown.
pub struct ServerHandle {
    tx: Sender<Event>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<ServerStats>>,
    player_addr: SocketAddr,
    trainer_addr: SocketAddr,
    olcoach_addr: Option<SocketAddr>,
    truth: Arc<Mutex<Truth>>,
}

impl ServerHandle {
    /// The player port (clients send `(init ...)` here).
    pub fn player_addr(&self) -> SocketAddr {
        self.player_addr
    }

    /// The trainer port.
    pub fn trainer_addr(&self) -> SocketAddr {
        self.trainer_addr
    }

    /// The online coach port, when the server has one ([`Server::with_online_coach`]).
    pub fn online_coach_addr(&self) -> Option<SocketAddr> {
        self.olcoach_addr
    }

    /// [`Timing::Manual`]: run one step now (ignored by the other timings' loops).
    pub fn tick(&self) {
        let _ = self.tx.send(Event::Tick);
    }

    /// The ground truth after the latest step or trainer action.
    pub fn truth(&self) -> Truth {
        match self.truth.lock() {
            Ok(t) => t.clone(),
            Err(poisoned) => poisoned.into_inner().clone(),
        }
    }

    /// Stops the server and waits for its threads.
    pub fn shutdown(mut self) -> Result<ServerStats, ServerError> {
        self.stop_and_join()
    }

    /// Blocks until the server stops by itself: with `server::auto_mode`, `game_over_wait`
    /// cycles after `time_over`, as rcssserver exits; otherwise never (`touchline sim serve`
    /// runs until the process is interrupted).
    pub fn wait(mut self) -> Result<ServerStats, ServerError> {
        match self.thread.take() {
            Some(t) => t.join().map_err(|_| ServerError::Panicked),
            None => Ok(ServerStats::default()),
        }
    }

    fn stop_and_join(&mut self) -> Result<ServerStats, ServerError> {
        let _ = self.tx.send(Event::Shutdown);
        self.stop.store(true, Ordering::Relaxed);
        match self.thread.take() {
            Some(t) => t.join().map_err(|_| ServerError::Panicked),
            None => Ok(ServerStats::default()),
        }
    }
}

impl Drop for ServerHandle {
    fn drop(&mut self) {
        let _ = self.stop_and_join();
    }
}
