//! Builds the vision inputs from the simulator's [`World`]: observers, the scene's players,
//! the `sense_body` state, and the vision parameters from [`ServerParams`].
//!
//! Everything here copies plain fields; the vision itself never looks at [`World`].

use super::body::{ArmState, BodyState, Collisions, CommandCounts};
use super::{BallView, Observer, PlayerView, Protocol, VisionParams};
use crate::ids::PlayerId;
use crate::params::ServerParams;
use crate::quantize::{normalize_angle_rad, rad_to_deg_trunc, DEG2RAD};
use crate::world::{Player, World};

impl VisionParams {
    /// The v19 defaults with the configurable values of `params` (visible angle and distance,
    /// the quantisation steps).
    pub fn from_server_params(params: &ServerParams) -> Self {
        Self {
            visible_angle_deg: params.visible_angle,
            visible_distance_m: params.visible_distance,
            quantize_step: params.quantize_step,
            quantize_step_l: params.quantize_step_l,
            ..Self::default()
        }
    }
}

/// The vision's view of a simulated player.
pub fn player_view(p: &Player) -> PlayerView {
    PlayerView {
        side: p.id.side,
        unum: p.id.unum.get(),
        goalie: p.is_goalie(),
        pos_m: p.pos,
        vel_per_cycle: p.vel,
        body_dir_deg: p.body_dir_deg,
        neck_dir_deg: p.neck_dir_deg,
        arm_target_m: p.point_to,
        tackling: p.tackle_cycles_left > 0,
        kicked: p.flags.kick,
    }
}

/// Refills `out` with every player of `world` (reuse the vector across cycles).
pub fn fill_players(world: &World, out: &mut Vec<PlayerView>) {
    out.clear();
    out.extend(world.players().iter().map(player_view));
}

/// The ball of `world`.
pub fn ball_view(world: &World) -> BallView {
    let b = world.ball();
    BallView {
        pos_m: b.pos,
        vel_per_cycle: b.vel,
    }
}

/// The observer for player `id` of `world` at the current cycle, if that player exists.
pub fn observer(world: &World, id: PlayerId, protocol: Protocol) -> Option<Observer> {
    let p = world.player(id)?;
    Some(Observer {
        side: id.side,
        unum: id.unum.get(),
        time: world.time(),
        pos_m: p.pos,
        vel_per_cycle: p.vel,
        body_dir_deg: p.body_dir_deg,
        neck_dir_deg: p.neck_dir_deg,
        view_width: p.view_width,
        view_quality: p.view_quality,
        protocol,
        focus_dist_m: p.focus_dist_m,
        focus_dir_deg: p.focus_dir_deg,
    })
}

/// The `sense_body` state of player `id` of `world`, if that player exists.
///
/// The world keeps no arm timers (movable/expires) and no fouls or cards, so those are
/// reported as zero / none.
pub fn body_state(world: &World, id: PlayerId, protocol: Protocol) -> Option<BodyState> {
    let p = world.player(id)?;
    let c = &p.counts;
    let arm = match p.point_to {
        Some(target) => {
            let dx = target.x - p.pos.x;
            let dy = target.y - p.pos.y;
            let head_rad = (p.body_dir_deg + p.neck_dir_deg) * DEG2RAD;
            ArmState {
                target_dist_m: (dx * dx + dy * dy).sqrt(),
                target_dir_deg: rad_to_deg_trunc(normalize_angle_rad(dy.atan2(dx) - head_rad)),
                count: c.point_to,
                ..ArmState::default()
            }
        }
        None => ArmState {
            count: c.point_to,
            ..ArmState::default()
        },
    };
    let mut body = BodyState::new(world.time(), protocol);
    body.view_quality = p.view_quality;
    body.view_width = p.view_width;
    body.stamina = p.stamina;
    body.effort = p.effort;
    body.stamina_capacity = p.capacity;
    body.vel_per_cycle = p.vel;
    body.body_dir_deg = p.body_dir_deg;
    body.neck_dir_deg = p.neck_dir_deg;
    body.counts = CommandCounts {
        kick: c.kick,
        dash: c.dash,
        turn: c.turn,
        say: c.say,
        turn_neck: c.turn_neck,
        catch: c.catch,
        moves: c.moves,
        change_view: c.change_view,
        change_focus: c.change_focus,
    };
    body.arm = arm;
    body.tackle_expires_cycles = p.tackle_cycles_left;
    body.tackle_count = c.tackle;
    body.collision = Collisions {
        ball: p.flags.ball_collision,
        player: p.flags.player_collision,
        post: p.flags.post_collision,
    };
    body.focus_target = p.attention.map(|t| (t.side, t.unum.get()));
    body.focus_count = p.attention_count;
    body.focus_dist_m = p.focus_dist_m;
    body.focus_dir_deg = p.focus_dir_deg;
    Some(body)
}
