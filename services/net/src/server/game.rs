//! The game thread's state: the simulator's `World`, the connected players and the trainer,
//! and what each incoming datagram does (reference §8, §9), with the real server's replies.

#[path = "coach.rs"]
mod coach;

use super::texts::ParamTexts;
use super::{Port, ServerConfig, ServerStats, Spawner, Truth, TruthPlayer};
use crate::datagram::{show, text_of, Received};
use std::fmt::Write as _;
use std::net::{SocketAddr, UdpSocket};
use std::sync::{Arc, Mutex};
use touchline_protocol as proto;
use touchline_sim as sim;
use touchline_sim::rng::SimRng;
use touchline_sim::vision::{self, schedule, text as see_text};

/// Protocol versions this server speaks: the sim prints v14..v17 sees and sense_bodies in
/// the v15 layout and v18+ in the v19 layout.
const MIN_VERSION: f64 = 14.0;
pub(crate) const MAX_VERSION: f64 = 19.0;

/// Half width of the goal mouth (`goal_width / 2`).
pub(crate) const GOAL_HALF_WIDTH_M: f64 = 7.01;

struct PlayerConn {
    id: sim::PlayerId,
    team: proto::TeamName,
    socket: Arc<UdpSocket>,
    peer: SocketAddr,
    protocol: vision::Protocol,
    clock: schedule::SeeClock,
    view: vision::Percept,
    /// Its vision noise (`vision::draws_rng`), restarted when the game starts.
    draws: SimRng,
    /// Sees of this cycle due after `(think)` (v<18 in synch mode), sent by `send_late_sees`.
    late_sees: usize,
    done: bool,
    connected: bool,
    /// The coach-language versions it understands (`(clang (ver MIN MAX))`).
    clang: Option<(u32, u32)>,
}

struct TrainerConn {
    socket: Arc<UdpSocket>,
    peer: SocketAddr,
    eye: bool,
    ear: bool,
    done: bool,
}

pub(crate) struct Game {
    pub(crate) config: ServerConfig,
    pub(crate) stats: ServerStats,
    world: sim::World,
    vision: vision::Vision,
    /// The game has left the connecting phase (`before_kick_off` at time 0).
    started: bool,
    /// The step the players' visual clocks count from: 0, then the step that started the
    /// game, so that a seeded game sees on the same cycles however long the connecting took.
    sensor_origin: u64,
    /// Synch mode: the think window's player commands, applied at the step in the players'
    /// order (rcssserver applies them as they arrive; the order they arrive in is not
    /// seeded, and the turn and kick noise is drawn in it).
    deferred: Vec<(usize, sim::Command)>,
    main_player: Arc<UdpSocket>,
    main_trainer: Arc<UdpSocket>,
    players: Vec<PlayerConn>,
    trainer: Option<TrainerConn>,
    teams: [Option<proto::TeamName>; 2],
    truth: Arc<Mutex<Truth>>,
    scene_players: Vec<vision::PlayerView>,
    text: String,
    /// The world's events generation and how many of its events were announced.
    announced: (u64, usize),
    /// `server::auto_mode`: the kick-off and the end of the game without a trainer.
    auto: Option<AutoMode>,
    /// The game is over (auto mode, `game_over_wait` cycles after `time_over`): the server
    /// stops, as rcssserver exits.
    pub(crate) game_over: bool,
    /// The `.rcg` being written (`server::game_logging`).
    game_log: Option<super::gamelog::GameLog>,
    /// `server::fullstate_l`, `fullstate_r`: the sides whose players get a full state.
    fullstate: [bool; 2],
    /// Monitors (`dispinit`), in connection order; a departed one stays, disconnected.
    monitors: Vec<super::monitor::MonitorConn>,
    /// The parameter messages after an init: `[older than v18, v18+]`.
    param_texts: [Vec<String>; 2],
    /// The public online-coach port (`server::olcoach_port`), when there is one.
    main_olcoach: Option<Arc<UdpSocket>>,
    /// The online coaches, `[left, right]`.
    olcoaches: [Option<coach::CoachConn>; 2],
    /// Each team's type counters.
    type_books: [coach::TypeBook; 2],
    /// When play_on last began (free-form windows).
    last_play_on_start: u32,
    /// `server::say_msg_size`: a longer player say is neither sent nor counted.
    say_msg_size_chars: usize,
}

/// rcssserver's auto mode (`Stadium::checkAutoMode`): the waits, in cycles, as configured and
/// as left.
#[derive(Debug, Clone, Copy)]
struct AutoMode {
    kick_off_wait: u32,
    connect_wait: u32,
    game_over_wait: u32,
    left: (u32, u32, u32),
}

impl AutoMode {
    /// From the server's parameter values (`auto_mode`, `kick_off_wait`, `connect_wait`,
    /// `game_over_wait`), when `auto_mode` is on.
    fn from_params(params: &super::ParamOverrides) -> Option<AutoMode> {
        let value = |name: &str, default: u32| -> u32 {
            params
                .server_number(name)
                .filter(|v| *v >= 0.0)
                .map_or(default, |v| v as u32)
        };
        if value("auto_mode", 0) == 0 {
            return None;
        }
        let waits = (
            value("kick_off_wait", 100),
            value("connect_wait", 300),
            value("game_over_wait", 100),
        );
        Some(AutoMode {
            kick_off_wait: waits.0,
            connect_wait: waits.1,
            game_over_wait: waits.2,
            left: waits,
        })
    }
}

fn side_index(side: sim::Side) -> usize {
    match side {
        sim::Side::Left => 0,
        sim::Side::Right => 1,
    }
}

fn send_to(socket: &UdpSocket, peer: SocketAddr, text: &str) {
    let mut bytes = Vec::with_capacity(text.len() + 1);
    bytes.extend_from_slice(text.as_bytes());
    bytes.push(0);
    tracing::trace!(%peer, text, "send");
    if let Err(e) = socket.send_to(&bytes, peer) {
        tracing::debug!(%peer, error = %e, "udp send failed");
    }
}

/// Rounds to 6 significant digits, as C++ streams print the trainer's `look` positions.
fn sig6(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return 0.0;
    }
    format!("{v:.5e}").parse().unwrap_or(v)
}

fn sim_mode(mode: proto::PlayMode) -> Option<sim::PlayMode> {
    sim::PlayMode::from_name(&mode.to_string())
}

fn sim_command(cmd: &proto::PlayerCommand, quality: sim::ViewQuality) -> Option<sim::Command> {
    use proto::PlayerCommand as P;
    Some(match *cmd {
        P::Dash { power, dir_deg } => sim::Command::Dash {
            power,
            dir_deg: dir_deg.unwrap_or(0.0),
        },
        P::Turn { moment_deg } => sim::Command::Turn { moment_deg },
        P::TurnNeck { angle_deg } => sim::Command::TurnNeck {
            moment_deg: angle_deg,
        },
        P::Kick { power, dir_deg } => sim::Command::Kick { power, dir_deg },
        P::Catch { dir_deg } => sim::Command::Catch { dir_deg },
        P::Move { x_m, y_m } => sim::Command::Move { x: x_m, y: y_m },
        P::Tackle { dir_deg, .. } => sim::Command::Tackle { dir_deg },
        P::ChangeView { width, quality: q } => sim::Command::ChangeView {
            width: match width {
                proto::ViewWidth::Narrow => sim::ViewWidth::Narrow,
                proto::ViewWidth::Normal => sim::ViewWidth::Normal,
                proto::ViewWidth::Wide => sim::ViewWidth::Wide,
            },
            quality: match q {
                Some(proto::ViewQuality::High) => sim::ViewQuality::High,
                Some(proto::ViewQuality::Low) => sim::ViewQuality::Low,
                None => quality,
            },
        },
        P::ChangeFocus { dist_m, dir_deg } => sim::Command::ChangeFocus { dist_m, dir_deg },
        P::PointTo(proto::PointTo::At { dist_m, dir_deg }) => {
            sim::Command::PointTo { dist_m, dir_deg }
        }
        P::PointTo(proto::PointTo::Off) => sim::Command::PointToOff,
        _ => return None,
    })
}

impl Game {
    pub(crate) fn new(
        config: ServerConfig,
        main_player: Arc<UdpSocket>,
        main_trainer: Arc<UdpSocket>,
        main_olcoach: Option<Arc<UdpSocket>>,
        truth: Arc<Mutex<Truth>>,
    ) -> Self {
        let mut world = sim::World::new(config.world.clone());
        let types = sim::hetero::generate(world.player_type(), world.params(), &config.hetero);
        world.set_player_types(types.clone());
        // The player_param names the seed the types came from, as rcssserver's does.
        let mut overrides = config.params.clone();
        overrides.player.retain(|(n, _)| n != "random_seed");
        overrides.player.push((
            "random_seed".to_string(),
            config.hetero.random_seed.to_string(),
        ));
        let param_texts = [false, true].map(|v18| {
            ParamTexts::with_overrides(v18, config.timing.is_synch(), &overrides, &types).messages
        });
        let vision = vision::Vision::new(vision::VisionParams::from_server_params(world.params()));
        let auto = AutoMode::from_params(&config.params);
        let fullstate = super::fullstate::sides_from_params(&config.params);
        let say_msg_size_chars = config
            .params
            .server_number("say_msg_size")
            .filter(|v| *v >= 0.0)
            .map_or(10, |v| v as usize);
        let game_log = config.game_log.as_ref().and_then(|c| {
            super::gamelog::GameLog::create(c, &param_texts[1])
                .map_err(|e| tracing::error!(dir = %c.dir.display(), error = %e, "no game log: cannot create it"))
                .ok()
        });
        let g = Self {
            param_texts,
            main_olcoach,
            olcoaches: [None, None],
            type_books: Default::default(),
            last_play_on_start: 0,
            say_msg_size_chars,
            auto,
            game_log,
            fullstate,
            monitors: Vec::new(),
            game_over: false,
            config,
            stats: ServerStats::default(),
            announced: (0, 0),
            world,
            vision,
            started: false,
            sensor_origin: 0,
            deferred: Vec::new(),
            main_player,
            main_trainer,
            players: Vec::new(),
            trainer: None,
            teams: [None, None],
            truth,
            scene_players: Vec::new(),
            text: String::with_capacity(4096),
        };
        g.publish_truth();
        g
    }

    pub(crate) fn time(&self) -> u32 {
        self.world.time()
    }

    pub(crate) fn in_before_kick_off(&self) -> bool {
        self.world.play_mode() == sim::PlayMode::BeforeKickOff
    }

    /// Whether the game has ended (`time_over`).
    pub(crate) fn is_over(&self) -> bool {
        self.world.play_mode() == sim::PlayMode::TimeOver
    }

    /// Whether synch mode has anyone whose `(done)` it waits for.
    pub(crate) fn anyone_to_wait_for(&self) -> bool {
        self.players.iter().any(|p| p.connected)
            || self.trainer.as_ref().is_some_and(|t| t.eye)
            || self.olcoaches.iter().flatten().any(|c| c.eye)
    }

    pub(crate) fn all_done(&self) -> bool {
        self.players.iter().all(|p| !p.connected || p.done)
            && self.trainer.as_ref().is_none_or(|t| !t.eye || t.done)
            && self.coaches_done()
    }

    fn publish_truth(&self) {
        let t = Truth {
            time: self.world.time(),
            steps: self.stats.steps,
            play_mode: self.world.play_mode().name(),
            ball_m: self.world.ball().pos,
            players: self
                .world
                .players()
                .iter()
                .map(|p| TruthPlayer {
                    side: p.id.side,
                    unum: p.id.unum.get(),
                    pos_m: p.pos,
                    body_dir_deg: p.body_dir_deg,
                })
                .collect(),
        };
        if let Ok(mut g) = self.truth.lock() {
            *g = t;
        }
    }

    /// One simulation step.
    pub(crate) fn step(&mut self) {
        let starting = !self.started && !self.in_before_kick_off();
        let mut deferred = std::mem::take(&mut self.deferred);
        // Stable: one player's commands keep the order it sent them in.
        deferred.sort_by_key(|(i, _)| *i);
        for (i, c) in &deferred {
            self.apply_player_command(*i, c);
        }
        self.deferred = deferred;
        self.deferred.clear();
        self.world.step();
        self.stats.steps += 1;
        if starting {
            self.start_sensors();
        }
        self.announce_new();
        self.deliver_coach_messages();
        self.check_auto_mode();
        // One show for the log and the monitors (the log writes none before the kick-off).
        let logged = self.game_log.is_some() && !self.in_before_kick_off();
        let watched = self.monitors.iter().any(|m| m.connected);
        if logged || watched {
            let show = self.show();
            if watched {
                self.send_monitors(&show);
            }
            if let Some(log) = self.game_log.as_mut() {
                log.step(&self.world, &self.teams, show);
            }
        }
        self.publish_truth();
    }

    /// The game leaves the connecting phase: every player's visual clock and vision noise
    /// start afresh, as the embedded runner's do when it places an episode, so that the
    /// first cycle after the placement is everyone's first see.
    fn start_sensors(&mut self) {
        self.started = true;
        self.sensor_origin = self.stats.steps;
        let seed = self.config.world.seed;
        for p in &mut self.players {
            let (width, quality) = self
                .world
                .player(p.id)
                .map_or((sim::ViewWidth::Normal, sim::ViewQuality::High), |w| {
                    (w.view_width, w.view_quality)
                });
            p.clock =
                schedule::SeeClock::new(&schedule::SeeSchedule::new(p.protocol, width, quality));
            p.draws = vision::draws_rng(seed, p.id.side, p.id.unum.get());
        }
    }

    /// The step number the visual clocks run on.
    fn sensor_step(&self) -> u64 {
        self.stats.steps - self.sensor_origin
    }

    /// Applies one of player `i`'s body commands to the world now.
    fn apply_player_command(&mut self, i: usize, c: &sim::Command) {
        let Some(p) = self.players.get(i) else {
            return;
        };
        let (id, socket, peer) = (p.id, Arc::clone(&p.socket), p.peer);
        let outcome = self.with_events(|w| w.apply_command(id, c));
        if let Ok(sim::CommandOutcome::TooManyMoves) = outcome {
            self.send_error(&socket, peer, proto::ServerError::TooManyMoves);
        }
    }

    /// The current cycle's `.rcg` show (protocol 18+ players see 120° with a normal view).
    fn show(&self) -> proto::RcgShow {
        let players = &self.players;
        super::gamelog::show_of(&self.world, |id| {
            players.iter().any(|p| p.id == id && p.protocol.synch_see())
        })
    }

    /// This cycle's monitor `show` (of `show`) to every connected monitor.
    fn send_monitors(&self, show: &proto::RcgShow) {
        let (left, right) = super::gamelog::team_names(&self.teams);
        let score = self.world.score();
        let text = super::monitor::monitor_show(
            show,
            &self.world.play_mode().name(),
            (&left, &right),
            (score.left, score.right),
            super::gamelog::penalties_of(&self.world),
        );
        for m in self.monitors.iter().filter(|m| m.connected) {
            send_to(&m.socket, m.peer, &text);
        }
    }

    /// A monitor's `dispinit`: a dedicated port, the parameter messages, the play mode, the
    /// score and the current `show` (rcssserver's `Monitor::sendInit` and first display).
    fn connect_monitor(
        &mut self,
        from: SocketAddr,
        init: super::monitor::DispInit,
        spawner: &mut Spawner,
    ) {
        if init != super::monitor::DispInit::Text {
            // rcssserver's binary versions 1 and 2 and its JSON monitors are not spoken here.
            self.stats.errors_sent += 1;
            send_to(&self.main_player, from, "(error illegal_client_version)");
            return;
        }
        // The same monitor again (a lost reply, a restart) keeps its port; a departed one's
        // port is reused; past the cap a new one is refused as rcssserver refuses one past
        // `max_monitors`, so that no sender can open sockets without end.
        let again = self
            .monitors
            .iter()
            .position(|m| m.peer == from)
            .or_else(|| self.monitors.iter().position(|m| !m.connected));
        let (index, socket) = match again {
            Some(i) => (i, Arc::clone(&self.monitors[i].socket)),
            None if self.monitors.len() >= super::monitor::MAX_MONITORS => {
                self.stats.errors_sent += 1;
                send_to(&self.main_player, from, "(error no_more_monitor)");
                return;
            }
            None => match spawner.open(Port::Monitor(self.monitors.len())) {
                Ok(s) => (self.monitors.len(), s),
                Err(e) => {
                    tracing::warn!(error = %e, "cannot open a monitor socket");
                    return;
                }
            },
        };
        tracing::info!(%from, "monitor connected");
        for m in &self.param_texts[1] {
            send_to(&socket, from, m);
        }
        let time = self.world.time();
        let (left, right) = super::gamelog::team_names(&self.teams);
        let score = self.world.score();
        let mode = proto::RcgLine::PlayMode {
            time,
            mode: self.world.play_mode().name(),
        };
        let team = proto::RcgLine::Team {
            time,
            left,
            right,
            score_left: score.left,
            score_right: score.right,
            penalties: super::gamelog::penalties_of(&self.world),
        };
        send_to(&socket, from, &mode.to_string());
        send_to(&socket, from, &team.to_string());
        let conn = super::monitor::MonitorConn {
            socket,
            peer: from,
            connected: true,
        };
        match self.monitors.get_mut(index) {
            Some(m) => *m = conn,
            None => self.monitors.push(conn),
        }
        self.send_monitors(&self.show());
    }

    /// A datagram on monitor `i`'s port: `(dispstart)` kicks off as the trainer's `start`
    /// does, `(dispbye)` leaves; the other monitor commands (`dispfoul`, `dispplayer`,
    /// `dispdiscard`) are not modelled and only logged.
    fn handle_monitor(&mut self, i: usize, from: SocketAddr, bytes: &[u8]) {
        if self
            .monitors
            .get(i)
            .is_none_or(|m| m.peer != from || !m.connected)
        {
            return;
        }
        let text = String::from_utf8_lossy(text_of(bytes)).trim().to_string();
        match text.as_str() {
            "(dispstart)" => {
                self.with_events(|w| w.trainer_start());
            }
            "(dispbye)" => {
                if let Some(m) = self.monitors.get_mut(i) {
                    m.connected = false;
                }
                tracing::info!(%from, "monitor left");
            }
            other => tracing::debug!(%from, text = other, "monitor command not modelled: ignored"),
        }
    }

    /// Finishes the game log, if one is written (when the server stops).
    pub(crate) fn close_log(&mut self) {
        if let Some(log) = self.game_log.take() {
            let now_ms = jiff::Timestamp::now().as_millisecond();
            log.finish(&super::gamelog::rcg_stamp(now_ms));
        }
    }

    /// rcssserver's `Stadium::checkAutoMode`, after every step: in `before_kick_off` before
    /// the end of the last extra half, the kick-off comes once `kick_off_wait` cycles have passed with
    /// all 22 players connected (or after time 0), or `connect_wait` cycles without; in
    /// `time_over`, the game is over after `game_over_wait` cycles.
    fn check_auto_mode(&mut self) {
        let Some(mut auto) = self.auto else { return };
        let params = self.world.params();
        // Kick-offs are due until the end of the last extra half.
        let last = params
            .half_time_cycles()
            .saturating_mul(params.nr_normal_halfs)
            .saturating_add(
                params
                    .extra_half_time_cycles()
                    .saturating_mul(params.nr_extra_halfs),
            );
        let mode = self.world.play_mode();
        if mode == sim::PlayMode::BeforeKickOff && self.world.time() < last {
            let connected = self.players.iter().filter(|p| p.connected).count();
            if connected == 22 || self.world.time() > 0 {
                auto.left.0 = auto.left.0.saturating_sub(1);
            } else {
                auto.left.1 = auto.left.1.saturating_sub(1);
            }
            if auto.left.0 == 0 || auto.left.1 == 0 {
                self.kick_off();
            }
        } else {
            auto.left.0 = auto.kick_off_wait;
            auto.left.1 = auto.connect_wait;
        }
        if mode == sim::PlayMode::TimeOver {
            auto.left.2 = auto.left.2.saturating_sub(1);
            if auto.left.2 == 0 {
                tracing::info!(
                    time = self.world.time(),
                    "game over: the server stops (auto mode)"
                );
                self.game_over = true;
            }
        } else {
            auto.left.2 = auto.game_over_wait;
        }
        self.auto = Some(auto);
    }

    /// The kick-off of a half (trainer `(start)`, auto mode); at time 0 the heterogeneous
    /// types are handed out first, as rcssserver's `Stadium::_start` does.
    fn kick_off(&mut self) -> bool {
        let at_start = self.world.time() == 0 && self.in_before_kick_off();
        if at_start {
            self.assign_player_types();
        }
        self.with_events(|w| w.trainer_start())
    }

    /// `(hear T referee MSG)` to every player and online coach, `(hear referee T MSG)` to a
    /// trainer with ear on.
    fn announce(&mut self, event: &sim::RefereeEvent) {
        let msg = event.message();
        let t = self.world.time();
        let to_players = format!("(hear {t} referee {msg})");
        for p in self.players.iter().filter(|p| p.connected) {
            send_to(&p.socket, p.peer, &to_players);
        }
        self.coaches_hear(&to_players);
        if self.text_logging() {
            if let Some(log) = self.game_log.as_mut() {
                log.text_line(&self.world, &format!("(referee {msg})"));
            }
        }
        match event {
            sim::RefereeEvent::Mode(sim::PlayMode::PlayOn) => self.last_play_on_start = t,
            sim::RefereeEvent::HalfTime | sim::RefereeEvent::TimeExtended => {
                self.award_freeform_counts()
            }
            _ => {}
        }
        if let Some(tr) = self.trainer.as_ref().filter(|t| t.ear) {
            send_to(&tr.socket, tr.peer, &format!("(hear referee {t} {msg})"));
        }
    }

    /// Runs `f` on the world and announces the referee events it added.
    fn with_events<R>(&mut self, f: impl FnOnce(&mut sim::World) -> R) -> R {
        let r = f(&mut self.world);
        self.announce_new();
        r
    }

    /// Announces the world's events not announced yet, each once: a step that follows a
    /// trainer's `change_mode` in the same think window still lists it (rcssserver sends each
    /// change once; trainer_transcript_v19.txt).
    fn announce_new(&mut self) {
        let generation = self.world.events_generation();
        let from = if generation == self.announced.0 {
            self.announced.1
        } else {
            0
        };
        let events = self.world.events();
        let new: Vec<sim::RefereeEvent> = events.get(from..).unwrap_or_default().to_vec();
        self.announced = (generation, events.len());
        for e in &new {
            self.announce(e);
        }
    }

    /// sense_body to every player, the sees of this cycle (`synch`: only those before
    /// `(think)`), see_global to a trainer with eye on.
    pub(crate) fn send_sensors(&mut self, synch: bool) {
        let step = self.sensor_step();
        let names_l = self.teams[0]
            .map(|t| t.as_str().to_string())
            .unwrap_or_default();
        let names_r = self.teams[1]
            .map(|t| t.as_str().to_string())
            .unwrap_or_default();
        vision::glue::fill_players(&self.world, &mut self.scene_players);
        for i in 0..self.players.len() {
            let p = &mut self.players[i];
            if !p.connected {
                continue;
            }
            p.done = false;
            let Some(body) = vision::glue::body_state(&self.world, p.id, p.protocol) else {
                continue;
            };
            self.text.clear();
            vision::body::write_sense_body(&mut self.text, &body);
            send_to(&p.socket, p.peer, &self.text);
            if self.fullstate[side_index(p.id.side)] {
                if let Some(full) =
                    super::fullstate::full_state(&self.world, p.id, p.protocol, &body)
                {
                    send_to(&p.socket, p.peer, &full.to_string());
                }
            }
            let Some(me) = self.world.player(p.id) else {
                continue;
            };
            let slots = p
                .clock
                .advance(step, p.protocol, me.view_width, me.view_quality);
            let now = if synch {
                slots.before_think()
            } else {
                slots.count()
            };
            p.late_sees = slots.count() - now;
            if now > 0 {
                self.see_one(i, &names_l, &names_r);
                let p = &self.players[i];
                send_to(&p.socket, p.peer, &self.text);
            }
        }
        if let Some(tr) = self.trainer.as_mut() {
            tr.done = false;
        }
        let trainer_eye = self.trainer.as_ref().is_some_and(|t| t.eye);
        let coach_eye = self.olcoaches.iter().flatten().any(|c| c.eye);
        if trainer_eye || coach_eye {
            let text = format!("(see_global{})", self.global_body());
            if let Some(tr) = self.trainer.as_ref().filter(|t| t.eye) {
                send_to(&tr.socket, tr.peer, &text);
            }
            self.send_coach_sensors(&text);
        } else {
            self.send_coach_sensors("");
        }
    }

    /// Prints player `i`'s see of the current state into `self.text`.
    fn see_one(&mut self, i: usize, left: &str, right: &str) {
        let p = &mut self.players[i];
        self.text.clear();
        let Some(obs) = vision::glue::observer(&self.world, p.id, p.protocol) else {
            return;
        };
        let scene = vision::Scene {
            ball: Some(vision::glue::ball_view(&self.world)),
            players: &self.scene_players,
        };
        let mut draws = vision::Draws::Random(&mut p.draws);
        self.vision
            .see(&obs, &scene, vision::Detail::Full, &mut draws, &mut p.view);
        see_text::write_see(
            &mut self.text,
            &p.view,
            &see_text::TeamNames { left, right },
        );
    }

    /// `(think)` to every player and to a trainer with eye on.
    pub(crate) fn send_think(&mut self) {
        for p in self.players.iter().filter(|p| p.connected) {
            send_to(&p.socket, p.peer, "(think)");
        }
        if let Some(tr) = self.trainer.as_ref().filter(|t| t.eye) {
            send_to(&tr.socket, tr.peer, "(think)");
        }
        self.send_coach_think();
    }

    /// The v<18 sees of this cycle that the server's visual clock sends after `(think)`.
    pub(crate) fn send_late_sees(&mut self) {
        let names_l = self.teams[0]
            .map(|t| t.as_str().to_string())
            .unwrap_or_default();
        let names_r = self.teams[1]
            .map(|t| t.as_str().to_string())
            .unwrap_or_default();
        for i in 0..self.players.len() {
            if !self.players[i].connected || self.players[i].late_sees == 0 {
                continue;
            }
            self.players[i].late_sees = 0;
            self.see_one(i, &names_l, &names_r);
            let p = &self.players[i];
            send_to(&p.socket, p.peer, &self.text);
        }
    }

    pub(crate) fn handle_datagram(&mut self, d: Received<Port>, spawner: &mut Spawner) {
        self.stats.datagrams += 1;
        tracing::trace!(port = ?d.port, from = %d.from, text = %show(&d.bytes), "received");
        match d.port {
            Port::PlayerMain => self.handle_player_main(d.from, &d.bytes, spawner),
            Port::TrainerMain => self.handle_trainer_main(d.from, &d.bytes, spawner),
            Port::Player(i) => self.handle_player(i, d.from, &d.bytes),
            Port::Trainer => {
                if self.trainer.as_ref().is_some_and(|t| t.peer == d.from) {
                    let socket = self.trainer.as_ref().map(|t| Arc::clone(&t.socket));
                    if let Some(s) = socket {
                        self.handle_trainer_commands(&s, d.from, &d.bytes, spawner);
                    }
                }
            }
            Port::Monitor(i) => self.handle_monitor(i, d.from, &d.bytes),
            Port::OnlineCoachMain => self.handle_olcoach_main(d.from, &d.bytes, spawner),
            Port::OnlineCoach(side) => self.handle_olcoach(side, d.from, &d.bytes),
        }
    }

    fn reply_error(&mut self, socket: &UdpSocket, peer: SocketAddr, err: &proto::ParseError) {
        self.stats.errors_sent += 1;
        let reply = err.server_reply().to_string();
        tracing::debug!(%peer, error = %err, reply, "rejected a datagram");
        send_to(socket, peer, &reply);
    }

    fn send_error(&mut self, socket: &UdpSocket, peer: SocketAddr, e: proto::ServerError) {
        self.stats.errors_sent += 1;
        send_to(socket, peer, &proto::ServerMessage::Error(e).to_string());
    }

    /// `(init ...)` / `(reconnect ...)` on the public player port.
    fn handle_player_main(&mut self, from: SocketAddr, bytes: &[u8], spawner: &mut Spawner) {
        let main = Arc::clone(&self.main_player);
        if let Some(init) = super::monitor::parse_dispinit(&String::from_utf8_lossy(text_of(bytes)))
        {
            self.connect_monitor(from, init, spawner);
            return;
        }
        let cmds = proto::PlayerCommand::parse_datagram(text_of(bytes));
        let Some(first) = cmds.into_iter().next() else {
            return;
        };
        match first {
            Err(e) => self.reply_error(&main, from, &e),
            Ok(proto::PlayerCommand::Init(init)) => self.connect_player(from, init, spawner),
            Ok(proto::PlayerCommand::Reconnect { team, unum }) => {
                self.reconnect_player(from, team, unum)
            }
            // Everything but init and reconnect must go to the dedicated port (v8+).
            Ok(_) => self.send_error(&main, from, proto::ServerError::IllegalCommandForm),
        }
    }

    fn connect_player(&mut self, from: SocketAddr, init: proto::PlayerInit, spawner: &mut Spawner) {
        let main = Arc::clone(&self.main_player);
        // A client that repeats its init (a lost reply) gets the same answer again.
        if let Some(i) = self
            .players
            .iter()
            .position(|p| p.connected && p.peer == from)
        {
            self.send_init_messages(i);
            return;
        }
        let version = init.version.map_or(3.0, |v| v.0);
        if !(MIN_VERSION..=MAX_VERSION + 0.999).contains(&version) {
            return self.send_error(
                &main,
                from,
                proto::ServerError::NoMorePlayerOrGoalieOrIllegalClientVersion,
            );
        }
        let side = match self.teams {
            [Some(l), _] if l == init.team => sim::Side::Left,
            [_, Some(r)] if r == init.team => sim::Side::Right,
            [None, _] => sim::Side::Left,
            [_, None] => sim::Side::Right,
            _ => return self.send_error(&main, from, proto::ServerError::NoMoreTeam),
        };
        let taken = |u: u8| self.world.find(side, u).is_some();
        let goalie_taken = self
            .world
            .players()
            .iter()
            .any(|p| p.id.side == side && p.is_goalie());
        let Some(unum) = (1..=11u8).find(|&u| !taken(u)) else {
            return self.send_error(
                &main,
                from,
                proto::ServerError::NoMorePlayerOrGoalieOrIllegalClientVersion,
            );
        };
        if init.goalie && goalie_taken {
            return self.send_error(
                &main,
                from,
                proto::ServerError::NoMorePlayerOrGoalieOrIllegalClientVersion,
            );
        }
        let Some(id) = sim::PlayerId::new(side, unum) else {
            return;
        };
        let role = if init.goalie {
            sim::Role::Goalie
        } else {
            sim::Role::FieldPlayer
        };
        let index = self.players.len();
        let socket = match spawner.open(Port::Player(index)) {
            Ok(s) => s,
            Err(e) => {
                tracing::warn!(error = %e, "cannot open a dedicated player socket");
                return;
            }
        };
        if self.world.add_player(id, role).is_err() {
            return;
        }
        self.teams[side_index(side)] = Some(init.team);
        let protocol = if version >= 18.0 {
            vision::Protocol::V19
        } else {
            vision::Protocol::V15
        };
        let schedule =
            schedule::SeeSchedule::new(protocol, sim::ViewWidth::Normal, sim::ViewQuality::High);
        // The clock is built for step 0; wind it to the first step this player sees, so that
        // the pattern keeps the captures' phase (v19: even steps; v15: a see before think at
        // steps ≡ 0 and after think at steps ≡ 1 (mod 3)). It repeats every 6 steps.
        let mut clock = schedule::SeeClock::new(&schedule);
        let first = self.sensor_step() + 1;
        for c in first - first % 6..first {
            clock.advance(c, protocol, sim::ViewWidth::Normal, sim::ViewQuality::High);
        }
        self.players.push(PlayerConn {
            id,
            team: init.team,
            socket,
            peer: from,
            protocol,
            clock,
            view: vision::Percept::default(),
            draws: vision::draws_rng(self.config.world.seed, side, unum),
            late_sees: 0,
            // Not asked to think yet: a player joining during a think window is not waited
            // for until the next cycle's `(think)`.
            done: true,
            connected: true,
            clang: None,
        });
        self.type_books[side_index(side)].player_joined();
        self.stats.players_connected += 1;
        tracing::info!(%from, team = %init.team, side = ?side, unum, version, "player connected");
        self.send_init_messages(index);
        self.publish_truth();
    }

    fn send_init_messages(&mut self, i: usize) {
        let p = &self.players[i];
        let side = p.id.side.letter();
        let unum = p.id.unum.get();
        let mode = self.world.play_mode().name();
        send_to(&p.socket, p.peer, &format!("(init {side} {unum} {mode})"));
        let v18 = p.protocol.synch_see();
        for m in &self.param_texts[usize::from(v18)] {
            send_to(&p.socket, p.peer, m);
        }
        if v18 {
            send_to(&p.socket, p.peer, "(ok synch_see)");
        }
    }

    fn reconnect_player(&mut self, from: SocketAddr, team: proto::TeamName, unum: proto::Unum) {
        let main = Arc::clone(&self.main_player);
        let found = self
            .players
            .iter()
            .position(|p| p.team == team && p.id.unum.get() == unum.get());
        match found {
            Some(i) if self.world.play_mode() != sim::PlayMode::PlayOn => {
                let mode = self.world.play_mode().name();
                let p = &mut self.players[i];
                p.peer = from;
                p.connected = true;
                let id = p.id;
                let side = p.id.side.letter();
                send_to(&p.socket, p.peer, &format!("(reconnect {side} {mode})"));
                // The reconnection's new audio sender forgets the attention.
                let _ = self.world.reconnect(id);
            }
            _ => self.send_error(&main, from, proto::ServerError::ReconnectFailed),
        }
    }

    /// A datagram on player `i`'s dedicated port: every command parses, or nothing happens
    /// and the first failure gets the real server's `(error ...)`.
    fn handle_player(&mut self, i: usize, from: SocketAddr, bytes: &[u8]) {
        let Some(p) = self.players.get(i) else { return };
        if p.peer != from || !p.connected {
            return;
        }
        let socket = Arc::clone(&p.socket);
        if bytes.last() != Some(&0) {
            send_to(
                &socket,
                from,
                &proto::ServerMessage::Warning(proto::ServerWarning::MessageNotNullTerminated)
                    .to_string(),
            );
        }
        if self.text_logging() {
            let who = format!("{}_{}", p.team, p.id.unum.get());
            self.log_received(&who, bytes);
        }
        let mut cmds = Vec::new();
        for r in proto::PlayerCommand::parse_datagram(text_of(bytes)) {
            match r {
                Ok(c) => cmds.push(c),
                Err(e) => return self.reply_error(&socket, from, &e),
            }
        }
        for c in &cmds {
            self.player_command(i, c);
        }
    }

    /// Whether a text log is written (`server::text_logging`).
    pub(crate) fn text_logging(&self) -> bool {
        self.game_log.as_ref().is_some_and(|l| l.has_text_log())
    }

    /// The text log's `Recv WHO: COMMAND` line for each command of a datagram.
    pub(crate) fn log_received(&mut self, who: &str, bytes: &[u8]) {
        if !self.text_logging() {
            return;
        }
        let Some(log) = self.game_log.as_mut() else {
            return;
        };
        for part in proto::split_commands(text_of(bytes)).flatten() {
            let text = String::from_utf8_lossy(part);
            log.text_line(&self.world, &format!("Recv {who}: {}", text.trim()));
        }
    }

    fn player_command(&mut self, i: usize, cmd: &proto::PlayerCommand) {
        use proto::PlayerCommand as P;
        let (id, socket, peer) = {
            let p = &self.players[i];
            (p.id, Arc::clone(&p.socket), p.peer)
        };
        match cmd {
            P::Done => self.players[i].done = true,
            P::Bye => {
                self.players[i].connected = false;
                tracing::info!(player = %id, "player left");
            }
            P::SenseBody => {
                if let Some(body) =
                    vision::glue::body_state(&self.world, id, self.players[i].protocol)
                {
                    self.text.clear();
                    vision::body::write_sense_body(&mut self.text, &body);
                    send_to(&socket, peer, &self.text);
                }
            }
            P::Score => {
                let s = self.world.score();
                let (our, opp) = match id.side {
                    sim::Side::Left => (s.left, s.right),
                    sim::Side::Right => (s.right, s.left),
                };
                send_to(
                    &socket,
                    peer,
                    &format!("(score {} {our} {opp})", self.world.time()),
                );
            }
            P::SynchSee => send_to(&socket, peer, "(ok synch_see)"),
            P::Say(text) => {
                // Counted at once: rcssserver counts a say as it reads it, in synch mode too.
                let _ = self
                    .world
                    .note_say(id, text.as_str().len(), self.say_msg_size_chars);
            }
            P::AttentionTo(target) => {
                let target = match target {
                    None => None,
                    // rcssserver ignores a team it does not know, without an answer.
                    Some((team, unum)) => {
                        let side = self.attention_side(id.side, team);
                        match (side, u8::try_from(*unum)) {
                            (Some(side), Ok(unum)) => Some((side, unum)),
                            _ => return,
                        }
                    }
                };
                // A refused target is ignored silently, as rcssserver does.
                let _ = self.world.attention_to(id, target);
            }
            P::Clang { min_ver, max_ver } => self.player_clang(i, *min_ver, *max_ver),
            P::Compression(_) => send_to(
                &socket,
                peer,
                &proto::ServerMessage::Warning(proto::ServerWarning::CompressionUnsupported)
                    .to_string(),
            ),
            P::ChangeView { quality, .. }
                if self.players[i].protocol.synch_see()
                    && *quality == Some(proto::ViewQuality::Low) =>
            {
                // Low quality is refused under synch_see (reference §6.1).
            }
            _ => {
                let quality = self
                    .world
                    .player(id)
                    .map_or(sim::ViewQuality::High, |p| p.view_quality);
                let Some(c) = sim_command(cmd, quality) else {
                    // gaussian_see, ear, init...: accepted, not modelled.
                    return;
                };
                let immediate =
                    !self.config.timing.is_synch() || matches!(c, sim::Command::Move { .. });
                if immediate {
                    self.apply_player_command(i, &c);
                } else {
                    self.deferred.push((i, c));
                }
            }
        }
    }

    /// The side an `attentionto` from a player of `own` names (rcssserver's
    /// `Player::attentionto`: `our`, `opp`, `l`, `r`, else the left team's name, then the
    /// right's); `None` for a name no team has.
    fn attention_side(&self, own: sim::Side, team: &proto::AttentionTeam) -> Option<sim::Side> {
        use proto::AttentionTeam as A;
        Some(match team {
            A::Our => own,
            A::Opp => match own {
                sim::Side::Left => sim::Side::Right,
                sim::Side::Right => sim::Side::Left,
            },
            A::Left => sim::Side::Left,
            A::Right => sim::Side::Right,
            A::Named(name) if self.teams[0].as_ref() == Some(name) => sim::Side::Left,
            A::Named(name) if self.teams[1].as_ref() == Some(name) => sim::Side::Right,
            A::Named(_) => return None,
        })
    }

    /// The public trainer port: `(init ...)` opens the trainer's dedicated port; anything
    /// else is taken as a command answered from the public port (as the real server does).
    fn handle_trainer_main(&mut self, from: SocketAddr, bytes: &[u8], spawner: &mut Spawner) {
        let main = Arc::clone(&self.main_trainer);
        self.handle_trainer_commands(&main, from, bytes, spawner);
    }

    fn handle_trainer_commands(
        &mut self,
        socket: &Arc<UdpSocket>,
        from: SocketAddr,
        bytes: &[u8],
        spawner: &mut Spawner,
    ) {
        self.log_received("Coach", bytes);
        let mut cmds = Vec::new();
        for r in proto::TrainerCommand::parse_datagram(text_of(bytes)) {
            match r {
                Ok(c) => cmds.push(c),
                Err(e) => return self.reply_error(socket, from, &e),
            }
        }
        for c in cmds {
            self.trainer_command(socket, from, &c, spawner);
        }
    }

    fn trainer_command(
        &mut self,
        socket: &Arc<UdpSocket>,
        from: SocketAddr,
        cmd: &proto::TrainerCommand,
        spawner: &mut Spawner,
    ) {
        use proto::OkReply as Ok;
        use proto::TrainerCommand as T;
        let ok = |reply: proto::OkReply| {
            send_to(socket, from, &proto::ServerMessage::Ok(reply).to_string());
        };
        // rcssserver ends these two replies with a newline (its trainer writes them with
        // `std::endl`; trainer_transcript_v19.txt), the others without.
        let ok_line = |reply: proto::OkReply| {
            let text = format!("{}\n", proto::ServerMessage::Ok(reply));
            send_to(socket, from, &text);
        };
        match cmd {
            T::Init { version } => self.connect_trainer(from, *version, spawner),
            T::Move(m) => {
                self.trainer_move(m);
                ok(Ok::Move);
            }
            T::ChangeMode(mode) => match sim_mode(*mode) {
                Some(m) => {
                    self.with_events(|w| w.trainer_change_mode(m));
                    self.publish_truth();
                    ok(Ok::ChangeMode);
                }
                None => self.send_error(socket, from, proto::ServerError::IllegalMode),
            },
            T::Start => {
                self.kick_off();
                ok(Ok::Start);
            }
            T::Recover => {
                self.world.trainer_recover();
                ok_line(Ok::Recover);
            }
            T::Look => {
                let text = format!("(ok look{})", self.global_body());
                send_to(socket, from, &text);
            }
            T::Eye(on) => {
                if let Some(t) = self.trainer.as_mut() {
                    t.eye = *on;
                }
                ok(Ok::Eye(*on));
            }
            T::Ear(on) => {
                if let Some(t) = self.trainer.as_mut() {
                    t.ear = *on;
                }
                ok(Ok::Ear(*on));
            }
            T::CheckBall => {
                let b = self.world.ball().pos;
                let location = if b.x.abs() <= 52.5 && b.y.abs() <= 34.0 {
                    proto::BallLocation::InField
                } else if b.x < -52.5 && b.y.abs() <= GOAL_HALF_WIDTH_M {
                    proto::BallLocation::GoalLeft
                } else if b.x > 52.5 && b.y.abs() <= GOAL_HALF_WIDTH_M {
                    proto::BallLocation::GoalRight
                } else {
                    proto::BallLocation::OutOfField
                };
                let cycle = self.world.time();
                ok(Ok::CheckBall { cycle, location });
            }
            T::TeamNames => {
                let (left, right) = (self.teams[0], self.teams[1]);
                ok_line(Ok::TeamNames { left, right });
            }
            T::Say(text) => {
                let t = self.world.time();
                let heard = format!("(hear {t} referee \"{text}\")");
                for p in self.players.iter().filter(|p| p.connected) {
                    send_to(&p.socket, p.peer, &heard);
                }
                ok(Ok::Say);
            }
            // Coach::change_player_type: no limits for the trainer.
            T::ChangePlayerType {
                team,
                unum,
                player_type,
            } => {
                let side = match self.teams {
                    [Some(l), _] if l == *team => Some(sim::Side::Left),
                    [_, Some(r)] if r == *team => Some(sim::Side::Right),
                    _ => None,
                };
                let (u, t) = (unum.get(), player_type.0);
                match side {
                    None => send_to(socket, from, "(warning no_team_found)"),
                    Some(_) if t >= self.config.hetero.player_types => {
                        send_to(socket, from, "(error out_of_range_player_type)")
                    }
                    Some(s) if self.world.find(s, u).is_none() => {
                        send_to(socket, from, "(warning no_such_player)")
                    }
                    Some(s) => {
                        self.substitute(s, u, t);
                        let reply = format!("(ok change_player_type {team} {u} {t})");
                        send_to(socket, from, &reply);
                    }
                }
            }
            T::Done => {
                if let Some(t) = self.trainer.as_mut() {
                    t.done = true;
                }
            }
            T::Bye => {
                if self.trainer.as_ref().is_some_and(|t| t.peer == from) {
                    self.trainer = None;
                }
            }
        }
    }

    fn connect_trainer(
        &mut self,
        from: SocketAddr,
        version: Option<proto::ProtocolVersion>,
        spawner: &mut Spawner,
    ) {
        let socket = match &self.trainer {
            Some(t) if t.peer == from => Arc::clone(&t.socket),
            _ => match spawner.open(Port::Trainer) {
                Ok(s) => s,
                Err(e) => {
                    tracing::warn!(error = %e, "cannot open the trainer socket");
                    return;
                }
            },
        };
        // Only one trainer: a new one replaces the old (a restarted client).
        self.trainer = Some(TrainerConn {
            socket: Arc::clone(&socket),
            peer: from,
            eye: false,
            ear: false,
            done: false,
        });
        tracing::info!(%from, "trainer connected");
        send_to(&socket, from, "(init ok)");
        let v18 = version.is_none_or(|v| v.0 >= 18.0);
        for m in &self.param_texts[usize::from(v18)] {
            send_to(&socket, from, m);
        }
    }

    fn trainer_move(&mut self, m: &proto::TrainerMove) {
        let pos = sim::Vec2::new(m.x_m, m.y_m);
        let (body, vel) = match m.extra {
            proto::MoveExtra::None => (None, None),
            proto::MoveExtra::Dir { dir_deg } => (Some(dir_deg), None),
            proto::MoveExtra::DirVel {
                dir_deg,
                vx_m_per_cycle,
                vy_m_per_cycle,
            } => (
                Some(dir_deg),
                Some(sim::Vec2::new(vx_m_per_cycle, vy_m_per_cycle)),
            ),
        };
        match m.target {
            proto::MoveTarget::Ball => {
                self.world
                    .trainer_move_ball(pos, vel.unwrap_or(sim::Vec2::ZERO));
            }
            proto::MoveTarget::Player { team, unum } => {
                let side = if self.teams[0] == Some(team) {
                    Some(sim::Side::Left)
                } else if self.teams[1] == Some(team) {
                    Some(sim::Side::Right)
                } else {
                    None
                };
                // An unknown player still gets `(ok move)`, as on the real server.
                if let Some(id) = side.and_then(|s| self.world.find(s, unum.get())) {
                    let _ = self.world.trainer_move_player(id, pos, body, vel);
                }
            }
        }
        self.publish_truth();
    }

    /// ` T ((g r) 52.5 0) ((g l) -52.5 0) ((b) X Y VX VY) ((p "TEAM" N [goalie]) ...)` of
    /// `look` and `see_global`.
    fn global_body(&self) -> String {
        let mut s = String::with_capacity(256);
        let b = self.world.ball();
        let _ = write!(
            s,
            " {} ((g r) 52.5 0) ((g l) -52.5 0) ((b) {} {} {} {})",
            self.world.time(),
            proto::Num(sig6(b.pos.x)),
            proto::Num(sig6(b.pos.y)),
            proto::Num(sig6(b.vel.x)),
            proto::Num(sig6(b.vel.y)),
        );
        for p in self.world.players() {
            let Some(team) = self.teams[side_index(p.id.side)] else {
                continue;
            };
            let goalie = if p.is_goalie() { " goalie" } else { "" };
            let _ = write!(
                s,
                " ((p \"{team}\" {}{goalie}) {} {} {} {} {} {})",
                p.id.unum.get(),
                proto::Num(sig6(p.pos.x)),
                proto::Num(sig6(p.pos.y)),
                proto::Num(sig6(p.vel.x)),
                proto::Num(sig6(p.vel.y)),
                p.body_dir_deg.round(),
                p.neck_dir_deg.round(),
            );
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn six_significant_digits() {
        assert_eq!(sig6(23.107_612_3), 23.1076);
        assert_eq!(sig6(-0.347_922_4), -0.347922);
        assert_eq!(sig6(0.0), 0.0);
        assert_eq!(sig6(-36.93), -36.93);
    }

    #[test]
    fn play_modes_map_by_name() {
        assert_eq!(
            sim_mode(proto::PlayMode::PlayOn),
            Some(sim::PlayMode::PlayOn)
        );
        let fk = proto::PlayMode::from_wire(b"free_kick_l").unwrap();
        assert_eq!(
            sim_mode(fk).map(|m| m.name()),
            Some("free_kick_l".to_string())
        );
    }
}
