//! The simulation step in the server's order: queued dashes, movement (accelerate, cap, noise,
//! goal posts, move, decay), collisions, the held ball, the referee, stamina.
//!
//! rcssserver.md section 5 and sim-script.md sections 2 and 6 are the sources.

use crate::field::{goal_posts, GOAL_POST_RADIUS};
use crate::geom::Vec2;
use crate::playmode::{Motion, PlayMode};
use crate::rng::SimRng;
use crate::world::World;

/// Pushed-apart objects end this far beyond their half distance from the midpoint (the
/// server's EPS), so two objects end 2e-10 beyond touching (sim-script.md 6.3).
const COLLISION_EPS_M: f64 = 1e-10;
/// Collision passes per resolution.
const COLLISION_PASSES: usize = 10;

/// One moving object's parameters for the movement update.
struct Mover {
    accel_max: f64,
    speed_max: f64,
    rand: f64,
    decay: f64,
    radius: f64,
}

impl World {
    /// Runs one simulation step: the state after it is the server's `show T`.
    pub fn step(&mut self) {
        self.clear_stale_flags();
        self.apply_dashes();
        let motion = self.mode.motion();
        let mode_at_start = self.mode;
        let ball_before = self.ball.pos;
        match motion {
            Motion::Frozen => {
                for p in &mut self.players {
                    p.body_dir_deg = p.pending_body_deg;
                    p.neck_dir_deg = p.pending_neck_deg;
                    p.vel = Vec2::ZERO;
                    p.accel = Vec2::ZERO;
                }
                self.ball.vel = Vec2::ZERO;
                self.ball.accel = Vec2::ZERO;
            }
            Motion::Halted => {
                for p in &mut self.players {
                    p.accel = Vec2::ZERO;
                }
                self.ball.accel = Vec2::ZERO;
            }
            Motion::Stopped | Motion::Running => {
                if motion == Motion::Stopped {
                    // Stopped modes (after a goal, fouls...) release a caught ball.
                    self.ball_catcher = None;
                }
                self.move_objects();
                self.resolve_collisions();
                self.place_held_ball();
            }
        }
        match motion {
            Motion::Running => {
                self.time += 1;
                self.stoppage = 0;
            }
            Motion::Stopped | Motion::Frozen | Motion::Halted => self.stoppage += 1,
        }
        self.referee_analyse(ball_before);
        if motion == Motion::Stopped && self.mode != mode_at_start {
            self.time += 1;
            self.stoppage = 0;
        }
        self.update_stamina();
        for p in &mut self.players {
            p.command_done = false;
            p.turn_neck_done = false;
            p.catch_ban_cycles = p.catch_ban_cycles.saturating_sub(1);
            p.tackle_cycles_left = p.tackle_cycles_left.saturating_sub(1);
        }
        self.flags_stale = true;
    }

    fn move_objects(&mut self) {
        let posts = goal_posts(&self.params);
        let ball_mover = Mover {
            accel_max: self.params.ball_accel_max,
            speed_max: self.params.ball_speed_max,
            rand: self.noise.ball_rand,
            decay: self.params.ball_decay,
            radius: self.params.ball_size,
        };
        let (pos, vel, accel) = (self.ball.pos, self.ball.vel, self.ball.accel);
        let (pos, vel, _) = move_one(&ball_mover, pos, vel, accel, &posts, &mut self.rng.movement);
        self.ball.pos = pos;
        self.ball.vel = vel;
        self.ball.accel = Vec2::ZERO;
        for p in &mut self.players {
            let player_mover = Mover {
                accel_max: self.params.player_accel_max,
                speed_max: p.ptype.player_speed_max,
                rand: self.noise.player_rand,
                decay: p.ptype.player_decay,
                radius: p.ptype.player_size,
            };
            p.body_dir_deg = p.pending_body_deg;
            p.neck_dir_deg = p.pending_neck_deg;
            let (pos, vel, hit_post) = move_one(
                &player_mover,
                p.pos,
                p.vel,
                p.accel,
                &posts,
                &mut self.rng.movement,
            );
            p.pos = pos;
            p.vel = vel;
            p.accel = Vec2::ZERO;
            if hit_post {
                p.flags.post_collision = true;
            }
        }
    }

    /// Separates overlapping objects (up to 10 passes), then multiplies the velocity of every
    /// object that collided by -0.1. Positions only, no momentum transfer (sim-script.md 6.3).
    pub(crate) fn resolve_collisions(&mut self) {
        let ball_r = self.params.ball_size;
        // Every generated type has the default size (player_size_delta range 0); collisions
        // use one radius, as the types' sizes only differ with non-default player params.
        let player_r = self.ptype.player_size;
        let push_ball = self.mode == PlayMode::PlayOn;
        let n = self.players.len();
        let mut ball_collided = false;
        // Indices of collided players: a small bitset (at most 22 players).
        let mut collided: u32 = 0;
        let mut ball_hit: u32 = 0;
        let mut player_hit: u32 = 0;
        for _ in 0..COLLISION_PASSES {
            let mut sums = [Vec2::ZERO; 23];
            let mut counts = [0u32; 23];
            let mut any = false;
            let ball_pos = self.ball.pos;
            for (i, p) in self.players.iter().enumerate() {
                if self.ball_catcher == Some(i) {
                    continue;
                }
                let min_d = ball_r + player_r;
                if (p.pos - ball_pos).length_sq() < min_d * min_d {
                    any = true;
                    ball_collided = true;
                    collided |= 1 << i;
                    ball_hit |= 1 << i;
                    if push_ball {
                        let (b, q) = separate(ball_pos, p.pos, min_d, &mut self.rng.collision);
                        sums[0] += b;
                        counts[0] += 1;
                        sums[i + 1] += q;
                    } else {
                        // Outside play_on the ball stays and the player is put at the touching
                        // distance plus EPS from it.
                        let dir = separation_dir(p.pos, ball_pos, &mut self.rng.collision);
                        sums[i + 1] += ball_pos + dir * (min_d + COLLISION_EPS_M);
                    }
                    counts[i + 1] += 1;
                }
            }
            for i in 0..n {
                for j in (i + 1)..n {
                    let (a, b) = (self.players[i].pos, self.players[j].pos);
                    let min_d = 2.0 * player_r;
                    if (a - b).length_sq() < min_d * min_d {
                        any = true;
                        collided |= (1 << i) | (1 << j);
                        player_hit |= (1 << i) | (1 << j);
                        let (pa, pb) = separate(a, b, min_d, &mut self.rng.collision);
                        sums[i + 1] += pa;
                        counts[i + 1] += 1;
                        sums[j + 1] += pb;
                        counts[j + 1] += 1;
                    }
                }
            }
            if !any {
                break;
            }
            // An object in several collisions goes to the mean of the proposed positions.
            if counts[0] > 0 {
                let k = f64::from(counts[0]);
                self.ball.pos = Vec2::new(sums[0].x / k, sums[0].y / k);
            }
            for (i, p) in self.players.iter_mut().enumerate() {
                if counts[i + 1] > 0 {
                    let k = f64::from(counts[i + 1]);
                    p.pos = Vec2::new(sums[i + 1].x / k, sums[i + 1].y / k);
                }
            }
        }
        if ball_collided {
            self.ball.vel *= -0.1;
        }
        for (i, p) in self.players.iter_mut().enumerate() {
            if collided & (1 << i) != 0 {
                p.vel *= -0.1;
            }
            if ball_hit & (1 << i) != 0 {
                p.flags.ball_collision = true;
            }
            if player_hit & (1 << i) != 0 {
                p.flags.player_collision = true;
            }
        }
    }

    /// A held ball sits at the goalie's edge along its body direction.
    pub(crate) fn place_held_ball(&mut self) {
        if let Some(i) = self.ball_catcher {
            let g = &self.players[i];
            let r = g.ptype.player_size + self.params.ball_size;
            self.ball.pos = g.pos + Vec2::polar_deg(r, g.body_dir_deg);
            self.ball.vel = Vec2::ZERO;
            self.ball.accel = Vec2::ZERO;
        }
    }

    /// Stamina, effort, recovery and capacity after the movement (rcssserver.md 5.3; the
    /// thresholds are inclusive, sim-script.md 6.7).
    fn update_stamina(&mut self) {
        let prm = &self.params;
        let dec_thr = prm.recover_dec_thr * prm.stamina_max;
        let eff_dec_thr = prm.effort_dec_thr * prm.stamina_max;
        let eff_inc_thr = prm.effort_inc_thr * prm.stamina_max;
        for p in &mut self.players {
            let pt = &p.ptype;
            if p.stamina <= dec_thr && p.recovery > prm.recover_min {
                p.recovery = (p.recovery - prm.recover_dec).max(prm.recover_min);
            }
            if p.stamina <= eff_dec_thr && p.effort > pt.effort_min {
                p.effort = (p.effort - prm.effort_dec).max(pt.effort_min);
            }
            if p.stamina >= eff_inc_thr && p.effort < pt.effort_max {
                p.effort = (p.effort + prm.effort_inc).min(pt.effort_max);
            }
            let mut inc = (p.recovery * pt.stamina_inc_max).min(prm.stamina_max - p.stamina);
            if prm.stamina_capacity >= 0.0 {
                inc = inc.min(p.capacity);
                p.capacity = (p.capacity - inc).max(0.0);
            }
            p.stamina += inc;
        }
    }
}

/// Symmetric separation of two overlapping objects whose radii sum to `touch_m`: both end
/// `touch_m / 2 + EPS` from their midpoint (a random direction when the centres coincide);
/// if rounding still leaves them overlapping, both offsets grow by 0.01% (up to 10 times).
fn separate(a: Vec2, b: Vec2, touch_m: f64, rng: &mut SimRng) -> (Vec2, Vec2) {
    let mid = (a + b) * 0.5;
    let half = touch_m / 2.0 + COLLISION_EPS_M;
    let (mut to_a, mut to_b) =
        if (a - mid).length() < COLLISION_EPS_M && (b - mid).length() < COLLISION_EPS_M {
            let ang = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
            (
                Vec2::polar(half, ang),
                Vec2::polar(half, ang + std::f64::consts::PI),
            )
        } else {
            ((a - mid).with_length(half), (b - mid).with_length(half))
        };
    let touch2 = touch_m * touch_m;
    let mut tries = 0;
    while (mid + to_a - (mid + to_b)).length_sq() < touch2 && tries < 10 {
        to_a *= 1.0001;
        to_b *= 1.0001;
        tries += 1;
    }
    (mid + to_a, mid + to_b)
}

/// Unit vector from `b` towards `a`; a random one when the centres coincide.
fn separation_dir(a: Vec2, b: Vec2, rng: &mut SimRng) -> Vec2 {
    let d = a - b;
    let len = d.length();
    if len > 0.0 {
        d * (1.0 / len)
    } else {
        Vec2::polar(
            1.0,
            rng.uniform(-std::f64::consts::PI, std::f64::consts::PI),
        )
    }
}

/// The per-object movement update (rcssserver.md 5.1); returns the new position, the new
/// (decayed) velocity and whether a goal post was hit.
fn move_one(
    m: &Mover,
    pos: Vec2,
    mut vel: Vec2,
    accel: Vec2,
    posts: &[Vec2; 4],
    rng: &mut SimRng,
) -> (Vec2, Vec2, bool) {
    if accel.x != 0.0 || accel.y != 0.0 {
        let mut a = accel;
        if a.length() > m.accel_max {
            a = a.with_length(m.accel_max);
        }
        vel += a;
        if vel.length() > m.speed_max {
            vel = vel.with_length(m.speed_max);
        }
    }
    if m.rand > 0.0 {
        let speed = vel.length();
        if speed > 0.0 {
            let r = rng.uniform(0.0, m.rand * speed);
            let th = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
            vel += Vec2::polar(r, th);
        }
    }
    let (new_pos, new_vel, hit) = post_bounce(pos, vel, m.radius, posts);
    (new_pos, new_vel * m.decay, hit)
}

/// Moves `pos` by `vel`, bouncing elastically off the goal posts.
fn post_bounce(mut pos: Vec2, mut vel: Vec2, radius: f64, posts: &[Vec2; 4]) -> (Vec2, Vec2, bool) {
    let reach = GOAL_POST_RADIUS + radius;
    // Only objects near a goal mouth can touch a post.
    if pos.x.abs() < 50.0 && (pos + vel).x.abs() < 50.0 {
        return (pos + vel, vel, false);
    }
    let mut hit = false;
    let nearest = posts
        .iter()
        .copied()
        .min_by(|a, b| a.dist(pos).total_cmp(&b.dist(pos)))
        .unwrap_or(Vec2::ZERO);
    // Already overlapping: push out radially and mirror the velocity component towards it.
    let d = pos - nearest;
    if d.length() < reach {
        hit = true;
        let n = if d.length() > 0.0 {
            d * (1.0 / d.length())
        } else {
            Vec2::new(1.0, 0.0)
        };
        pos = nearest + n * reach;
        let vn = vel.dot(n);
        if vn < 0.0 {
            vel -= n * (2.0 * vn);
        }
    }
    // First contact along the path p -> p + v.
    let mut best: Option<(f64, Vec2)> = None;
    for &c in posts {
        if let Some(t) = segment_circle_hit(pos, vel, c, reach) {
            if best.is_none_or(|(bt, _)| t < bt) {
                best = Some((t, c));
            }
        }
    }
    match best {
        Some((t, c)) => {
            let contact = pos + vel * t;
            let n = (contact - c).with_length(1.0);
            let reflected = vel - n * (2.0 * vel.dot(n));
            (contact + reflected * (1.0 - t), reflected, true)
        }
        None => (pos + vel, vel, hit),
    }
}

/// The smallest t in [0, 1] where `p + t v` enters the circle (c, r), if it does.
fn segment_circle_hit(p: Vec2, v: Vec2, c: Vec2, r: f64) -> Option<f64> {
    let a = v.length_sq();
    if a == 0.0 {
        return None;
    }
    let f = p - c;
    let b = 2.0 * f.dot(v);
    let cc = f.length_sq() - r * r;
    if cc < 0.0 {
        return None;
    }
    let disc = b * b - 4.0 * a * cc;
    if disc < 0.0 {
        return None;
    }
    let t = (-b - disc.sqrt()) / (2.0 * a);
    (0.0..=1.0).contains(&t).then_some(t)
}

#[cfg(test)]
mod tests {
    use crate::episode::{decide, episode_world, EpisodeConfig};
    use crate::playmode::PlayMode;

    #[test]
    fn state_does_not_grow_with_episode_length() {
        let template = episode_world(&EpisodeConfig {
            seed: 3,
            opponents: 4,
            ..EpisodeConfig::default()
        });
        let mut w = template.clone();
        let players_cap = w.players.capacity();
        let mut max_events_cap = 0;
        for _ in 0..20_000 {
            let commands: Vec<_> = w
                .players()
                .iter()
                .filter_map(|p| decide(&w, p).map(|c| (p.id, c)))
                .collect();
            for (id, c) in commands {
                w.apply_command(id, &c).unwrap();
            }
            w.step();
            max_events_cap = max_events_cap.max(w.events.capacity());
            if matches!(w.play_mode(), PlayMode::AfterGoal(_) | PlayMode::TimeOver) {
                w = template.clone();
            }
        }
        assert_eq!(w.players.capacity(), players_cap);
        assert!(
            max_events_cap <= 8,
            "events capacity grew to {max_events_cap}"
        );
    }
}
