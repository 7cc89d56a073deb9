//! The online coaches (`server::olcoach_port`, one per team) and the heterogeneous player
//! types they assign, with rcssserver 19's replies (`OnlineCoach::parse_command`,
//! `Team::substitute`, `Team::assignPlayerTypes`; transcript `data/olcoach_transcript_v19.txt`).

use super::{send_to, side_index, Game};
use crate::server::{Port, Spawner};
use std::collections::BTreeMap;
use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use touchline_protocol as proto;
use touchline_sim as sim;

/// `say_coach_cnt_max`: free-form messages a coach may say per half.
const FREEFORM_COUNT_MAX: i64 = 128;
/// `freeform_wait_period` and `freeform_send_period`: in play_on a coach may say free-form
/// text for 20 cycles of every 600.
const FREEFORM_WAIT_PERIOD: u32 = 600;
const FREEFORM_SEND_PERIOD: u32 = 20;
/// `clang_mess_delay`: cycles a message waits in play_on before the players hear it.
const CLANG_MESS_DELAY: u32 = 50;
/// The coach-language version a free-form message belongs to.
const FREEFORM_CLANG_VERSION: u32 = 7;

/// A connected online coach.
pub(crate) struct CoachConn {
    pub(crate) socket: Arc<UdpSocket>,
    pub(crate) peer: SocketAddr,
    pub(crate) eye: bool,
    pub(crate) done: bool,
    freeform_said: i64,
    freeform_allowed: i64,
    /// Said, not yet heard: (time said, message).
    queue: Vec<(u32, String)>,
}

/// A team's type counters as rcssserver keeps them: key -1 counts players never
/// substituted, `used` counts a type's uses after the first kick-off, `subs` the
/// substitutions made after it.
#[derive(Debug, Clone, Default)]
pub(crate) struct TypeBook {
    count: BTreeMap<i64, i64>,
    used: BTreeMap<i64, i64>,
    subs: u32,
}

impl TypeBook {
    pub(crate) fn player_joined(&mut self) {
        *self.count.entry(-1).or_default() += 1;
    }
    fn count(&self, t: i64) -> i64 {
        self.count.get(&t).copied().unwrap_or(0)
    }
    fn used(&self, t: i64) -> i64 {
        self.used.get(&t).copied().unwrap_or(0)
    }
}

impl Game {
    /// The coach of `side`, when one is connected.
    fn coach(&self, side: sim::Side) -> Option<&CoachConn> {
        self.olcoaches[side_index(side)].as_ref()
    }

    /// `(init TEAM ...)` on the public online-coach port.
    pub(crate) fn handle_olcoach_main(
        &mut self,
        from: SocketAddr,
        bytes: &[u8],
        spawner: &mut Spawner,
    ) {
        let Some(main) = self.main_olcoach.clone() else {
            return;
        };
        let text = crate::datagram::text_of(bytes);
        let Some(first) = proto::split_commands(text).next() else {
            return;
        };
        let cmd = first.and_then(proto::OnlineCoachCommand::parse);
        let (team, version) = match cmd {
            Ok(proto::OnlineCoachCommand::Init { team, version, .. }) => (team, version),
            Ok(_) => return self.send_error(&main, from, proto::ServerError::IllegalCommandForm),
            Err(e) => return self.reply_error(&main, from, &e),
        };
        let version = version.map_or(5.0, |v| v.0);
        let side = match self.teams {
            [Some(l), _] if l == team => sim::Side::Left,
            [_, Some(r)] if r == team => sim::Side::Right,
            _ => return send_to(&main, from, "(error no_such_team)"),
        };
        if let Some(c) = self.coach(side) {
            if c.peer != from {
                return send_to(&main, from, "(error already_have_coach)");
            }
        }
        // Versions before the coach language (7) are not spoken here.
        if !(7.0..=super::MAX_VERSION + 0.999).contains(&version) {
            return send_to(&main, from, "(error illegal_client_version)");
        }
        let socket = match self.coach(side) {
            Some(c) => Arc::clone(&c.socket),
            None => match spawner.open(Port::OnlineCoach(side_index(side))) {
                Ok(s) => s,
                Err(e) => {
                    tracing::warn!(error = %e, "cannot open an online coach socket");
                    return;
                }
            },
        };
        tracing::info!(%from, %team, side = ?side, version, "online coach connected");
        send_to(&socket, from, &format!("(init {} ok)", side.letter()));
        for m in &self.param_texts[usize::from(version >= 18.0)] {
            send_to(&socket, from, m);
        }
        for p in self
            .players
            .iter()
            .filter(|p| p.connected && p.id.side == side)
        {
            if let Some((lo, hi)) = p.clang {
                let unum = p.id.unum.get();
                send_to(
                    &socket,
                    from,
                    &format!("(clang (ver (p \"{team}\" {unum}) {lo} {hi}))"),
                );
            }
        }
        self.olcoaches[side_index(side)] = Some(CoachConn {
            socket,
            peer: from,
            eye: false,
            done: false,
            freeform_said: 0,
            freeform_allowed: FREEFORM_COUNT_MAX,
            queue: Vec::new(),
        });
    }

    /// A datagram on the dedicated socket of `side`'s coach.
    pub(crate) fn handle_olcoach(&mut self, side_i: usize, from: SocketAddr, bytes: &[u8]) {
        let Some(c) = self.olcoaches[side_i].as_ref().filter(|c| c.peer == from) else {
            return;
        };
        let socket = Arc::clone(&c.socket);
        let side = if side_i == 0 {
            sim::Side::Left
        } else {
            sim::Side::Right
        };
        if let Some(team) = self.teams[side_i].filter(|_| self.text_logging()) {
            self.log_received(&format!("{team}_Coach"), bytes);
        }
        let text = crate::datagram::text_of(bytes);
        for part in proto::split_commands(text) {
            match part.and_then(proto::OnlineCoachCommand::parse) {
                Ok(cmd) => self.olcoach_command(side, &socket, from, &cmd),
                Err(proto::ParseError::UnknownCommand { .. }) => {
                    send_to(&socket, from, "(error unknown_command)")
                }
                Err(_) => send_to(&socket, from, "(error illegal_command_form)"),
            }
        }
    }

    fn olcoach_command(
        &mut self,
        side: sim::Side,
        socket: &UdpSocket,
        from: SocketAddr,
        cmd: &proto::OnlineCoachCommand,
    ) {
        use proto::OnlineCoachCommand as C;
        let i = side_index(side);
        match cmd {
            C::Init { .. } => send_to(socket, from, "(error illegal_command_form)"),
            C::CheckBall => {
                let text = format!(
                    "(ok check_ball {} {})",
                    self.world.time(),
                    self.ball_place()
                );
                send_to(socket, from, &text);
            }
            C::Look => send_to(socket, from, &format!("(ok look{})", self.global_body())),
            C::TeamNames => {
                let (left, right) = (self.teams[0], self.teams[1]);
                let reply = proto::ServerMessage::Ok(proto::OkReply::TeamNames { left, right });
                send_to(socket, from, &format!("{reply}\n"));
            }
            C::Eye(on) => {
                if let Some(c) = self.olcoaches[i].as_mut() {
                    c.eye = *on;
                }
                let word = if *on { "on" } else { "off" };
                send_to(socket, from, &format!("(ok eye {word})"));
            }
            C::SayFreeform(text) => {
                let can = self.can_say_freeform();
                let time = self.world.time();
                let Some(c) = self.olcoaches[i].as_mut() else {
                    return;
                };
                if !can {
                    send_to(socket, from, "(error cannot_say_freeform_while_playon)");
                } else if c.freeform_said < c.freeform_allowed || c.freeform_allowed < 0 {
                    c.freeform_said += 1;
                    c.queue.push((time, format!("(freeform \"{text}\")")));
                    send_to(socket, from, "(ok say)");
                } else {
                    send_to(socket, from, "(error said_too_many_freeform_messages)");
                }
            }
            // The coach language beyond free-form text (info, advice, define, ...) is not
            // parsed here: refused as an unparsable message, as rcssserver refuses bad ones.
            C::SayClang(_) => send_to(socket, from, "(error could_not_parse_say)"),
            C::ChangePlayerType { unum, player_type } => {
                let t = player_type.0;
                let unum = u8::try_from(*unum).unwrap_or(u8::MAX);
                match self.coach_substitution_check(side, unum, t) {
                    Ok(()) => {
                        self.substitute(side, unum, t);
                        send_to(socket, from, &format!("(ok change_player_type {unum} {t})"));
                    }
                    Err(reply) => send_to(socket, from, reply),
                }
            }
            // rcssserver answers `(ok compression N)` and then sends zlib data; compression
            // is not offered here.
            C::Compression(_) => send_to(socket, from, "(warning compression_unsupported)"),
            C::TeamGraphic { x, y } => send_to(socket, from, &format!("(ok team_graphic {x} {y})")),
            C::Done => {
                if let Some(c) = self.olcoaches[i].as_mut() {
                    c.done = true;
                }
            }
            C::Bye => {
                tracing::info!(side = ?side, "online coach left");
                self.olcoaches[i] = None;
            }
        }
    }

    /// `in_field`, `goal_l`, `goal_r` or `out_of_field` for `check_ball`.
    pub(crate) fn ball_place(&self) -> &'static str {
        let b = self.world.ball().pos;
        if b.x.abs() <= 52.5 && b.y.abs() <= 34.0 {
            "in_field"
        } else if b.x < -52.5 && b.y.abs() <= super::GOAL_HALF_WIDTH_M {
            "goal_l"
        } else if b.x > 52.5 && b.y.abs() <= super::GOAL_HALF_WIDTH_M {
            "goal_r"
        } else {
            "out_of_field"
        }
    }

    /// `OnlineCoach::canSendFreeform`.
    fn can_say_freeform(&self) -> bool {
        if self.world.play_mode() != sim::PlayMode::PlayOn {
            return true;
        }
        let period = self.world.time().saturating_sub(self.last_play_on_start);
        period > FREEFORM_WAIT_PERIOD && period % FREEFORM_WAIT_PERIOD < FREEFORM_SEND_PERIOD
    }

    /// The end of regular and extra time, when substitutions stop (penalties follow).
    fn time_up_cycles(&self) -> u32 {
        let p = self.world.params();
        p.half_time_cycles() * p.nr_normal_halfs + p.extra_half_time_cycles() * p.nr_extra_halfs
    }

    /// `OnlineCoach::change_player_type`'s checks, in its order.
    fn coach_substitution_check(
        &self,
        side: sim::Side,
        unum: u8,
        t: u32,
    ) -> Result<(), &'static str> {
        let hp = &self.config.hetero;
        let book = &self.type_books[side_index(side)];
        if self.world.play_mode() == sim::PlayMode::PlayOn {
            return Err("(warning cannot_sub_while_playon)");
        }
        if self.world.params().half_time_cycles() > 0 && self.world.time() >= self.time_up_cycles()
        {
            return Err("(warning cannot_sub_while_penalty_shootouts)");
        }
        if book.subs >= hp.subs_max {
            return Err("(warning no_subs_left)");
        }
        if t >= hp.player_types {
            return Err("(error out_of_range_player_type)");
        }
        let free_default = t == 0 && hp.allow_mult_default_type;
        let used = book.used(i64::from(t));
        if used > 0 && !free_default && used >= i64::from(hp.pt_max) {
            return Err("(warning no_left_of_that_type)");
        }
        let Some(player) = self
            .world
            .players()
            .iter()
            .find(|p| p.id.side == side && p.id.unum.get() == unum)
        else {
            return Err("(warning no_such_player)");
        };
        if !free_default
            && book.count(i64::from(t)) >= i64::from(hp.pt_max)
            && !(player.substituted && player.ptype.id == t)
        {
            return Err("(warning max_of_that_type_on_field)");
        }
        Ok(())
    }

    /// `Stadium::substitute`: the type change, the team's counters, and the news to both
    /// teams' players and coaches.
    pub(crate) fn substitute(&mut self, side: sim::Side, unum: u8, t: u32) {
        let Some(id) = self.world.find(side, unum) else {
            return;
        };
        let old = self.world.player(id).map_or(-1, |p| {
            if p.substituted {
                i64::from(p.ptype.id)
            } else {
                -1
            }
        });
        let after_kick_off = self.world.time() > 0;
        let book = &mut self.type_books[side_index(side)];
        // Team::substitute leaves everything as it was when its counters disagree; the
        // news still goes out (Stadium::substitute broadcasts either way).
        if book.count(old) > 0 && self.world.substitute(id, t).is_ok() {
            *book.count.entry(old).or_default() -= 1;
            *book.count.entry(i64::from(t)).or_default() += 1;
            if after_kick_off {
                book.subs += 1;
                *book.used.entry(i64::from(t)).or_default() += 1;
            }
        }
        self.broadcast_substitution(side, unum, t);
    }

    fn broadcast_substitution(&self, side: sim::Side, unum: u8, t: u32) {
        let allies = format!("(change_player_type {unum} {t})");
        let enemies = format!("(change_player_type {unum})");
        for p in self.players.iter().filter(|p| p.connected) {
            let text = if p.id.side == side { &allies } else { &enemies };
            send_to(&p.socket, p.peer, text);
        }
        for (i, c) in self.olcoaches.iter().enumerate() {
            if let Some(c) = c {
                let text = if i == side_index(side) {
                    &allies
                } else {
                    &enemies
                };
                send_to(&c.socket, c.peer, text);
            }
        }
    }

    /// The first kick-off's type assignment (`Stadium::assignPlayerTypes`), both teams.
    pub(crate) fn assign_player_types(&mut self) {
        let params = self.world.params();
        let halves = (params.nr_normal_halfs, params.nr_extra_halfs);
        for side in [sim::Side::Left, sim::Side::Right] {
            let slots: Vec<sim::hetero::TeamSlot> = self
                .world
                .players()
                .iter()
                .filter(|p| p.id.side == side)
                .map(|p| sim::hetero::TeamSlot {
                    unum: p.id.unum.get(),
                    goalie: p.is_goalie(),
                    substituted: p.substituted.then_some(p.ptype.id),
                })
                .collect();
            let assignment = sim::hetero::assign_at_kick_off(&slots, &self.config.hetero, halves);
            let book = &mut self.type_books[side_index(side)];
            book.count = assignment.counts.clone();
            book.used = assignment.counts;
            for (unum, t) in assignment.changes {
                if let Some(id) = self.world.find(side, unum) {
                    if self.world.substitute(id, t).is_ok() {
                        self.broadcast_substitution(side, unum, t);
                    }
                }
            }
        }
    }

    /// Each step: the coaches' queued messages the players hear now (all of them outside
    /// play_on, those `clang_mess_delay` cycles old in it).
    pub(crate) fn deliver_coach_messages(&mut self) {
        let time = self.world.time();
        let play_on = self.world.play_mode() == sim::PlayMode::PlayOn;
        for i in 0..2 {
            let Some(c) = self.olcoaches[i].as_mut() else {
                continue;
            };
            let (due, keep): (Vec<_>, Vec<_>) = c
                .queue
                .drain(..)
                .partition(|(said, _)| !play_on || time.saturating_sub(*said) >= CLANG_MESS_DELAY);
            c.queue = keep;
            let speaker = if i == 0 {
                "online_coach_left"
            } else {
                "online_coach_right"
            };
            let side = if i == 0 {
                sim::Side::Left
            } else {
                sim::Side::Right
            };
            // A coach speaks to its own team only.
            for (_, msg) in due {
                for p in self
                    .players
                    .iter()
                    .filter(|p| p.connected && p.id.side == side)
                {
                    let understood = p
                        .clang
                        .is_some_and(|(lo, hi)| (lo..=hi).contains(&FREEFORM_CLANG_VERSION));
                    let body = if understood {
                        msg.as_str()
                    } else {
                        "(unsupported_clang)"
                    };
                    send_to(
                        &p.socket,
                        p.peer,
                        &format!("(hear {time} {speaker} {body})"),
                    );
                }
            }
        }
    }

    /// After a half: each coach may say another `say_coach_cnt_max` free-form messages.
    pub(crate) fn award_freeform_counts(&mut self) {
        for c in self.olcoaches.iter_mut().flatten() {
            if c.freeform_allowed > 0 {
                c.freeform_allowed += FREEFORM_COUNT_MAX;
            }
        }
    }

    /// A player's `(clang (ver MIN MAX))`: acknowledged, and told to its team's coach.
    pub(crate) fn player_clang(&mut self, i: usize, min_ver: u32, max_ver: u32) {
        let p = &mut self.players[i];
        p.clang = Some((min_ver, max_ver));
        send_to(
            &p.socket,
            p.peer,
            &format!("(ok clang (ver {min_ver} {max_ver}))"),
        );
        let (side, unum, team) = (p.id.side, p.id.unum.get(), p.team);
        if let Some(c) = self.coach(side) {
            send_to(
                &c.socket,
                c.peer,
                &format!("(clang (ver (p \"{team}\" {unum}) {min_ver} {max_ver}))"),
            );
        }
    }

    /// The referee's news to the coaches, as the players hear it.
    pub(crate) fn coaches_hear(&self, text: &str) {
        for c in self.olcoaches.iter().flatten() {
            send_to(&c.socket, c.peer, text);
        }
    }

    /// `see_global` to every coach with its eye on; their `done`s are due again.
    pub(crate) fn send_coach_sensors(&mut self, global: &str) {
        for c in self.olcoaches.iter_mut().flatten() {
            c.done = false;
            if c.eye {
                send_to(&c.socket, c.peer, global);
            }
        }
    }

    /// `(think)` to every coach with eye on (synch mode).
    pub(crate) fn send_coach_think(&self) {
        for c in self.olcoaches.iter().flatten().filter(|c| c.eye) {
            send_to(&c.socket, c.peer, "(think)");
        }
    }

    /// Whether every coach synch mode waits for has answered `(done)`.
    pub(crate) fn coaches_done(&self) -> bool {
        self.olcoaches.iter().flatten().all(|c| !c.eye || c.done)
    }
}
