//! The `(fullstate T ...)` message rcssserver sends, after `sense_body`, to each player of a
//! side started with `server::fullstate_l` / `fullstate_r`: the true ball and players, without
//! noise, in the v19 layout for protocol 18+ clients and the v15 one for older ones
//! (rcssserver's `FullStateSenderPlayerV18` / `V13`; the protocol crate writes the text). This
//! server speaks protocols 14 to 19 only, so rcssserver's older layouts never arise.

use touchline_protocol as proto;
use touchline_sim as sim;
use touchline_sim::vision::{self, body::BodyState};

/// Which sides get a full state, from the server's parameter values (rcssserver's
/// `fullstate_l`, `fullstate_r`: 0 or 1).
pub(crate) fn sides_from_params(params: &super::ParamOverrides) -> [bool; 2] {
    let on = |name: &str| params.server_number(name).is_some_and(|v| v != 0.0);
    [on("fullstate_l"), on("fullstate_r")]
}

/// The full state player `receiver` gets this cycle; `body` is its `sense_body` state (its own
/// counts, arm and view mode).
pub(crate) fn full_state(
    world: &sim::World,
    receiver: sim::PlayerId,
    protocol: vision::Protocol,
    body: &BodyState,
) -> Option<proto::FullState> {
    let v18 = protocol.synch_see();
    let play_mode = proto::PlayMode::from_wire(world.play_mode().name().as_bytes())?;
    // rcssserver names a free kick whose goalie holds the ball `goalie_catch_ball_SIDE`.
    let full_mode = match (play_mode, world.ball_holder()) {
        (proto::PlayMode::FreeKick(side), Some(_)) => {
            proto::FullStatePlayMode::GoalieCatchBall(side)
        }
        (mode, _) => proto::FullStatePlayMode::Mode(mode),
    };
    let score = world.score();
    let (ours, theirs) = match receiver.side {
        sim::Side::Left => (score.left, score.right),
        sim::Side::Right => (score.right, score.left),
    };
    let c = &body.counts;
    let ball = world.ball();
    let players = world
        .players()
        .iter()
        .filter_map(|p| {
            Some(proto::FullStatePlayer {
                side: crate::datagram::proto_side(p.id.side),
                unum: proto::Unum::new(u32::from(p.id.unum.get()))?,
                goalie: p.is_goalie(),
                player_type: proto::PlayerTypeId(p.ptype.id),
                x_m: p.pos.x,
                y_m: p.pos.y,
                vx_m_per_cycle: p.vel.x,
                vy_m_per_cycle: p.vel.y,
                body_dir_deg: p.body_dir_deg,
                neck_deg: p.neck_dir_deg,
                pointing: p.point_to.map(|t| {
                    let (dx, dy) = (t.x - p.pos.x, t.y - p.pos.y);
                    let head_rad = (p.body_dir_deg + p.neck_dir_deg).to_radians();
                    let dir = dy.atan2(dx) - head_rad;
                    proto::ArmPointing {
                        dist_m: dx.hypot(dy),
                        dir_rad: dir.sin().atan2(dir.cos()),
                    }
                }),
                focus_point: v18.then_some(proto::FocusPoint {
                    dist_m: p.focus_dist_m,
                    dir_deg: p.focus_dir_deg,
                }),
                stamina: p.stamina,
                effort: p.effort,
                recovery: p.recovery,
                stamina_capacity: p.capacity,
                action: if p.flags.tackle {
                    Some(proto::SeenAction::Tackle)
                } else if p.flags.kick {
                    Some(proto::SeenAction::Kick)
                } else {
                    None
                },
                card: None,
            })
        })
        .collect();
    Some(proto::FullState {
        cycle: world.time(),
        play_mode: full_mode,
        view_quality: match body.view_quality {
            sim::ViewQuality::High => proto::ViewQuality::High,
            sim::ViewQuality::Low => proto::ViewQuality::Low,
        },
        view_width: match body.view_width {
            sim::ViewWidth::Narrow => proto::ViewWidth::Narrow,
            sim::ViewWidth::Normal => proto::ViewWidth::Normal,
            sim::ViewWidth::Wide => proto::ViewWidth::Wide,
        },
        counts: proto::CommandCounts {
            kick: c.kick,
            dash: c.dash,
            turn: c.turn,
            say: c.say,
            turn_neck: c.turn_neck,
            catch: c.catch,
            moves: c.moves,
            change_view: c.change_view,
            change_focus: v18.then_some(c.change_focus),
        },
        arm: proto::ArmState {
            movable_cycles: body.arm.movable_cycles,
            expires_cycles: body.arm.expires_cycles,
            target_dist_m: body.arm.target_dist_m,
            target_dir_deg: f64::from(body.arm.target_dir_deg),
            count: body.arm.count,
        },
        our_score: ours,
        opp_score: theirs,
        ball: proto::FullStateBall {
            x_m: ball.pos.x,
            y_m: ball.pos.y,
            vx_m_per_cycle: ball.vel.x,
            vy_m_per_cycle: ball.vel.y,
        },
        players,
    })
}
