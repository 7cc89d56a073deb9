//! Simulated cycles per second: physics for one player alone and one against four, and one
//! against four with vision computed for all five players every cycle.
//!
//! Each benchmark iteration runs `CYCLES` cycles (built-in behaviours choose the commands,
//! referee on, the server's noise); divan reports the throughput in cycles per second. The
//! `baseline` is a trivial loop of one RNG draw per cycle, measured in the same run.

use touchline_sim::episode::{decide, episode_world, EpisodeConfig};
use touchline_sim::rng::SimRng;
use touchline_sim::vision::schedule::{sees_in_cycle, SeeSchedule};
use touchline_sim::vision::{glue, Detail, Draws, Percept, PlayerView, Protocol, Scene, Vision};
use touchline_sim::{Command, PlayMode, PlayerId, World};

const CYCLES: u32 = 1000;

fn main() {
    divan::main();
}

fn world(opponents: u8) -> World {
    episode_world(&EpisodeConfig {
        seed: 11,
        opponents,
        ..EpisodeConfig::default()
    })
}

/// One cycle: every player's command, then the step; a goal restarts from `template`.
fn cycle(w: &mut World, template: &World, commands: &mut Vec<(PlayerId, Command)>) {
    commands.clear();
    for p in w.players() {
        if let Some(c) = decide(w, p) {
            commands.push((p.id, c));
        }
    }
    for (id, c) in commands.iter() {
        let _ = w.apply_command(*id, c);
    }
    w.step();
    if matches!(w.play_mode(), PlayMode::AfterGoal(_) | PlayMode::TimeOver) {
        *w = template.clone();
    }
}

#[divan::bench]
fn baseline(bencher: divan::Bencher) {
    let mut rng = SimRng::new(1);
    bencher
        .counter(divan::counter::ItemsCount::new(CYCLES))
        .bench_local(|| {
            let mut acc = 0u64;
            for _ in 0..CYCLES {
                acc ^= rng.next_u64();
            }
            divan::black_box(acc)
        });
}

fn physics(bencher: divan::Bencher, opponents: u8) {
    let template = world(opponents);
    let mut w = template.clone();
    let mut commands = Vec::with_capacity(12);
    bencher
        .counter(divan::counter::ItemsCount::new(CYCLES))
        .bench_local(|| {
            for _ in 0..CYCLES {
                cycle(&mut w, &template, &mut commands);
            }
            divan::black_box(w.ball().pos)
        });
}

#[divan::bench]
fn physics_one_alone(bencher: divan::Bencher) {
    physics(bencher, 0);
}

#[divan::bench]
fn physics_one_against_four(bencher: divan::Bencher) {
    physics(bencher, 4);
}

/// Whether every player sees every cycle, or only in the cycles the server sends a see.
#[derive(Clone, Copy, PartialEq)]
enum SeeWhen {
    EveryCycle,
    Scheduled,
}

fn with_vision(bencher: divan::Bencher, opponents: u8, when: SeeWhen) {
    let template = world(opponents);
    let mut w = template.clone();
    let mut commands = Vec::with_capacity(12);
    let vision = Vision::default();
    let mut rng = SimRng::new(99);
    let mut views: Vec<PlayerView> = Vec::with_capacity(22);
    let mut percepts: Vec<Percept> = (0..w.players().len()).map(|_| Percept::default()).collect();
    let mut ids: Vec<PlayerId> = w.player_ids().collect();
    bencher
        .counter(divan::counter::ItemsCount::new(CYCLES))
        .bench_local(|| {
            for _ in 0..CYCLES {
                cycle(&mut w, &template, &mut commands);
                glue::fill_players(&w, &mut views);
                let scene = Scene {
                    ball: Some(glue::ball_view(&w)),
                    players: &views,
                };
                ids.clear();
                ids.extend(w.player_ids());
                for (id, out) in ids.iter().zip(percepts.iter_mut()) {
                    if let Some(obs) = glue::observer(&w, *id, Protocol::V19) {
                        let schedule =
                            SeeSchedule::new(Protocol::V19, obs.view_width, obs.view_quality);
                        if when == SeeWhen::Scheduled
                            && sees_in_cycle(u64::from(w.time()), &schedule).is_empty()
                        {
                            continue;
                        }
                        vision.see(
                            &obs,
                            &scene,
                            Detail::Full,
                            &mut Draws::Random(&mut rng),
                            out,
                        );
                    }
                }
            }
            divan::black_box(percepts[0].object_count())
        });
}

#[divan::bench]
fn vision_one_alone(bencher: divan::Bencher) {
    with_vision(bencher, 0, SeeWhen::EveryCycle);
}

#[divan::bench]
fn vision_one_against_four(bencher: divan::Bencher) {
    with_vision(bencher, 4, SeeWhen::EveryCycle);
}

/// v19 clients with normal view get a see every 2nd cycle, as on the real server.
#[divan::bench]
fn vision_one_against_four_scheduled(bencher: divan::Bencher) {
    with_vision(bencher, 4, SeeWhen::Scheduled);
}
