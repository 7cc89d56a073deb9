//! The trainer (offline coach) connection: `(init (version V))` to the trainer port, then
//! one command at a time, each waiting for its `(ok ...)` or `(error ...)` (reference §9).

use super::link::Link;
use super::ClientError;
use crate::datagram::{show, text_of};
use std::net::SocketAddr;
use std::time::{Duration, Instant};
use touchline_agent::geometry::Side;
use touchline_agent::scenario::{Placement, OPPONENT_TEAM};
use touchline_protocol as proto;

/// A connected trainer.
pub(crate) struct TrainerLink {
    link: Link,
    timeout: Duration,
}

impl TrainerLink {
    /// Connects and switches the eye off (with the eye on, a synch-mode server would wait for
    /// the trainer's `(done)` every cycle).
    pub(crate) fn connect(
        addr: SocketAddr,
        version: proto::ProtocolVersion,
        timeout: Duration,
    ) -> Result<TrainerLink, ClientError> {
        let mut t = TrainerLink {
            link: Link::open(addr)?,
            timeout,
        };
        let init = proto::TrainerCommand::Init {
            version: Some(version),
        };
        t.link.send(&init.to_string())?;
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let Some(bytes) = t.link.recv(left)? else {
                return Err(ClientError::Silent {
                    what: format!("the trainer port {addr} (no answer to `{init}`)"),
                    secs: timeout.as_secs_f64(),
                });
            };
            match proto::ServerMessage::parse(text_of(&bytes)) {
                Ok(proto::ServerMessage::InitOk) => break,
                Ok(proto::ServerMessage::Error(e)) => {
                    return Err(ClientError::Refused {
                        what: format!("trainer init at {addr}"),
                        reply: format!("(error {e})"),
                    })
                }
                _ => {}
            }
        }
        tracing::info!(%addr, dedicated = %t.link.target(), "trainer connected");
        t.command(&proto::TrainerCommand::Eye(false))?;
        Ok(t)
    }

    /// Sends one command and waits for its acknowledgement, skipping everything else the
    /// trainer receives meanwhile (parameters, hears).
    pub(crate) fn command(
        &mut self,
        cmd: &proto::TrainerCommand,
    ) -> Result<proto::OkReply, ClientError> {
        let text = cmd.to_string();
        self.link.send(&text)?;
        let deadline = Instant::now() + self.timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let Some(bytes) = self.link.recv(left)? else {
                return Err(ClientError::Silent {
                    what: format!("the trainer (no reply to `{text}`)"),
                    secs: self.timeout.as_secs_f64(),
                });
            };
            match proto::ServerMessage::parse(text_of(&bytes)) {
                Ok(proto::ServerMessage::Ok(ok)) => return Ok(ok),
                Ok(proto::ServerMessage::Error(e)) => {
                    return Err(ClientError::Refused {
                        what: format!("trainer command `{text}`"),
                        reply: format!("(error {e})"),
                    })
                }
                Ok(_) => {}
                Err(e) => tracing::debug!(text = %show(&bytes), error = %e, "trainer: skipped"),
            }
        }
    }

    /// Places everything for an episode, as reference §9's recipe: `play_on` first (the
    /// referee relocates players in before_kick_off), then every player with body direction
    /// and zero velocity, the ball at rest, and full stamina.
    ///
    /// The placement is for a striker on the left; on the right everything is mirrored
    /// through the centre spot. The striker's slot goes to our `team`/`unum`.
    pub(crate) fn place(
        &mut self,
        placement: &Placement,
        team: proto::TeamName,
        side: Side,
        unum: proto::Unum,
    ) -> Result<(), ClientError> {
        let mirror = |x: f64, y: f64, body: f64| match side {
            Side::Left => (x, y, body),
            Side::Right => (-x, -y, touchline_agent::geometry::norm_deg(body + 180.0)),
        };
        // A trial starts in play_on; a match with the striker's kick-off once everything is
        // placed (as the embedded runner's trainer does).
        if !placement.kick_off {
            self.command(&proto::TrainerCommand::ChangeMode(proto::PlayMode::PlayOn))?;
        }
        let opponents = proto::TeamName::new(OPPONENT_TEAM);
        let own = placement.own.first().map(|p| (team, unum, p));
        let others = placement
            .opponents
            .iter()
            .filter_map(|p| Some((opponents?, proto::Unum::new(u32::from(p.unum))?, p)));
        for (team, unum, p) in own.into_iter().chain(others) {
            let (x, y, body) = mirror(p.pos_server.x, p.pos_server.y, p.body_server_deg);
            self.command(&proto::TrainerCommand::Move(proto::TrainerMove {
                target: proto::MoveTarget::Player { team, unum },
                x_m: x,
                y_m: y,
                extra: proto::MoveExtra::DirVel {
                    dir_deg: body,
                    vx_m_per_cycle: 0.0,
                    vy_m_per_cycle: 0.0,
                },
            }))?;
        }
        let (bx, by, _) = mirror(placement.ball_server.x, placement.ball_server.y, 0.0);
        self.command(&proto::TrainerCommand::Move(proto::TrainerMove {
            target: proto::MoveTarget::Ball,
            x_m: bx,
            y_m: by,
            extra: proto::MoveExtra::DirVel {
                dir_deg: 0.0,
                vx_m_per_cycle: 0.0,
                vy_m_per_cycle: 0.0,
            },
        }))?;
        self.command(&proto::TrainerCommand::Recover)?;
        if placement.kick_off {
            // `(change_mode kick_off_X)`, not `(start)`: rcssserver's start also gives every
            // player a random heterogeneous type at the first kick-off
            // (`Team::assignPlayerTypes`, as `allow_mult_default_type` is false), where the
            // embedded match plays everyone as the default type.
            self.command(&proto::TrainerCommand::ChangeMode(
                proto::PlayMode::KickOff(crate::datagram::proto_side(side)),
            ))?;
        }
        Ok(())
    }

    /// Says goodbye (best effort).
    pub(crate) fn bye(&self) {
        let _ = self.link.send(&proto::TrainerCommand::Bye.to_string());
    }
}
