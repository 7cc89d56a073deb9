//! A seeded demonstration episode: one chaser against a goalie and defenders, referee on.
//!
//! The players are simple built-in behaviours that read the true world state (no vision):
//! field players run to the ball and kick it towards the opponents' goal, goalies guard their
//! goal, catch when they can and clear the ball. The episode ends at the first goal, at time
//! up or at a cycle limit.

use crate::command::Command;
use crate::geom::{norm_deg, Vec2};
use crate::ids::{PlayerId, Side};
use crate::params::NoiseConfig;
use crate::playmode::PlayMode;
use crate::world::{Player, RefereeMode, Role, Score, World, WorldConfig};
use std::fmt;

/// How an episode is set up.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeConfig {
    /// Seed of every random source.
    pub seed: u64,
    /// Steps after which the episode stops if no goal was scored.
    pub max_steps: u32,
    /// Right-side opponents (0..=11): a goalie first, then defenders.
    pub opponents: u8,
    /// Noise (the server's by default).
    pub noise: NoiseConfig,
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            max_steps: 3000,
            opponents: 2,
            noise: NoiseConfig::server(),
        }
    }
}

/// What an episode ended with.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeSummary {
    /// The seed.
    pub seed: u64,
    /// Server time at the end.
    pub cycles: u32,
    /// Steps simulated (time plus stoppage steps).
    pub steps: u32,
    /// Play mode at the end.
    pub play_mode: PlayMode,
    /// Final score.
    pub score: Score,
    /// Final ball position.
    pub ball_pos: Vec2,
    /// Kicks that accelerated the ball, all players together.
    pub kicks: u32,
}

impl fmt::Display for EpisodeSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "seed       {}", self.seed)?;
        writeln!(f, "cycles     {} ({} steps)", self.cycles, self.steps)?;
        writeln!(f, "play_mode  {}", self.play_mode)?;
        writeln!(
            f,
            "score      {}-{} (left-right)",
            self.score.left, self.score.right
        )?;
        writeln!(f, "kicks      {}", self.kicks)?;
        write!(
            f,
            "ball       ({:.3}, {:.3})",
            self.ball_pos.x, self.ball_pos.y
        )
    }
}

/// The world of an episode at kick-off: the chaser l1 near the centre, the opponents in their
/// half.
pub fn episode_world(config: &EpisodeConfig) -> World {
    let mut world = World::new(WorldConfig {
        noise: config.noise.clone(),
        seed: config.seed,
        referee: RefereeMode::On,
        ..WorldConfig::default()
    });
    let spots = [
        Vec2::new(50.0, 0.0),
        Vec2::new(30.0, -8.0),
        Vec2::new(30.0, 8.0),
        Vec2::new(20.0, 0.0),
        Vec2::new(40.0, -20.0),
        Vec2::new(40.0, 20.0),
        Vec2::new(15.0, -20.0),
        Vec2::new(15.0, 20.0),
        Vec2::new(25.0, -30.0),
        Vec2::new(25.0, 30.0),
        Vec2::new(45.0, 0.0),
    ];
    let chaser = PlayerId::new(Side::Left, 1);
    if let Some(id) = chaser {
        let _ = world.add_player(id, Role::FieldPlayer);
        let _ = world.trainer_move_player(id, Vec2::new(-0.5, 0.0), Some(0.0), None);
    }
    for (k, spot) in spots
        .iter()
        .take(usize::from(config.opponents.min(11)))
        .enumerate()
    {
        let role = if k == 0 {
            Role::Goalie
        } else {
            Role::FieldPlayer
        };
        if let Some(id) = PlayerId::new(Side::Right, k as u8 + 1) {
            let _ = world.add_player(id, role);
            let _ = world.trainer_move_player(id, *spot, Some(180.0), None);
        }
    }
    world.trainer_start();
    world
}

/// Runs an episode to its first goal, time up or `max_steps`.
pub fn run_episode(config: &EpisodeConfig) -> EpisodeSummary {
    let mut world = episode_world(config);
    let mut steps = 0;
    let mut commands: Vec<(PlayerId, Command)> = Vec::with_capacity(12);
    while steps < config.max_steps {
        if world.play_mode() == PlayMode::BeforeKickOff {
            // The second half's kick-off (nobody kicks off automatically on the server).
            world.trainer_start();
        }
        commands.clear();
        for p in world.players() {
            if let Some(c) = decide(&world, p) {
                commands.push((p.id, c));
            }
        }
        for (id, c) in &commands {
            let _ = world.apply_command(*id, c);
        }
        world.step();
        steps += 1;
        if matches!(
            world.play_mode(),
            PlayMode::AfterGoal(_) | PlayMode::TimeOver
        ) {
            break;
        }
    }
    EpisodeSummary {
        seed: config.seed,
        cycles: world.time(),
        steps,
        play_mode: world.play_mode(),
        score: world.score(),
        ball_pos: world.ball().pos,
        kicks: world.players().iter().map(|p| p.counts.kick).sum(),
    }
}

/// The built-in behaviour of one player.
pub fn decide(world: &World, me: &Player) -> Option<Command> {
    let ball = world.ball();
    let attack_x = 52.5 * me.id.side.sign();
    let opp_goal = Vec2::new(attack_x, 0.0);
    let own_goal = Vec2::new(-attack_x, 0.0);
    let kickable = world.player_type().kickable_area(world.params());
    let to_ball = ball.pos - me.pos;
    let mode = world.play_mode();
    if matches!(
        mode,
        PlayMode::AfterGoal(_) | PlayMode::TimeOver | PlayMode::BeforeKickOff
    ) {
        return None;
    }
    // A set play of the other side: wait.
    if mode != PlayMode::PlayOn && mode.side().is_some_and(|s| s != me.id.side) {
        return None;
    }
    if me.is_goalie() {
        if world.ball_holder() == Some(me.id) {
            let target = Vec2::new(0.0, if me.pos.y < 0.0 { -25.0 } else { 25.0 });
            return Some(kick_towards(me, target, 100.0));
        }
        let ball_dir = norm_deg(to_ball.dir_deg() - me.body_dir_deg);
        if mode == PlayMode::PlayOn
            && to_ball.length() < world.params().catchable_area_l
            && ball_dir.abs() <= 90.0
            && me.catch_ban_cycles == 0
        {
            return Some(Command::Catch { dir_deg: ball_dir });
        }
        if to_ball.length() <= kickable {
            return Some(kick_towards(me, opp_goal, 100.0));
        }
        // Guard a point between the goal centre and the ball.
        let guard = own_goal + (ball.pos - own_goal).with_length(2.0);
        return Some(go_to(me, guard, 0.5));
    }
    if to_ball.length() <= kickable {
        let dist_goal = me.pos.dist(opp_goal);
        return Some(if dist_goal < 22.0 {
            kick_towards(me, opp_goal, 100.0)
        } else {
            kick_towards(me, opp_goal, 35.0)
        });
    }
    Some(go_to(me, ball.pos + ball.vel, 0.0))
}

fn kick_towards(me: &Player, target: Vec2, power: f64) -> Command {
    let dir = norm_deg((target - me.pos).dir_deg() - me.body_dir_deg);
    Command::Kick {
        power,
        dir_deg: dir,
    }
}

fn go_to(me: &Player, target: Vec2, tolerance_m: f64) -> Command {
    let d = target - me.pos;
    if d.length() <= tolerance_m {
        return Command::Turn {
            moment_deg: norm_deg(-me.body_dir_deg + me.id.side.sign().min(0.0) * 180.0),
        };
    }
    let dir = norm_deg(d.dir_deg() - me.body_dir_deg);
    if dir.abs() > 12.0 {
        Command::Turn { moment_deg: dir }
    } else {
        Command::Dash {
            power: 100.0,
            dir_deg: 0.0,
        }
    }
}
