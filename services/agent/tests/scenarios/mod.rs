//! Scenario-level behaviour on the embedded simulator (server noise on): the demonstrator
//! scores in `find-ball`, the zone team beats the static team, placements and whole episodes
//! are reproducible from the seed, and the text and structured perception paths agree.

use touchline_agent::demonstrator::{Demonstrator, DemonstratorConfig};
use touchline_agent::geometry::Side;
use touchline_agent::runner::{
    run_episode, Controller, CycleObserver, CycleRecord, EpisodeOutcome, EpisodeResult,
    EpisodeSpec, NoObserver, PerceptionPath,
};
use touchline_agent::scenario::{place, OwnTeam, ScenarioKind};
use touchline_agent::team::{four_zone_formation, StaticTeam, ZoneConfig, ZoneTeam};

fn demonstrator(seed: u64) -> Demonstrator {
    Demonstrator::new(DemonstratorConfig {
        seed,
        ..DemonstratorConfig::default()
    })
}

/// The cycle budget within which the demonstrator must score in `find-ball`.
const FIND_BALL_BUDGET_CYCLES: u32 = 1000;

#[test]
fn demonstrator_scores_in_find_ball_on_at_least_90_percent_of_50_seeds() {
    let mut goals = 0;
    let mut misses = Vec::new();
    for seed in 1..=50u64 {
        let mut demo = demonstrator(seed);
        let spec = EpisodeSpec {
            max_cycles: Some(FIND_BALL_BUDGET_CYCLES),
            ..EpisodeSpec::new(ScenarioKind::FindBall, seed)
        };
        let out = run_episode(&spec, Controller::Agent(&mut demo), None, &mut NoObserver).unwrap();
        if out.result == EpisodeResult::Goal && out.cycles <= FIND_BALL_BUDGET_CYCLES {
            goals += 1;
        } else {
            misses.push((seed, out));
        }
    }
    assert!(goals >= 45, "{goals}/50 goals; misses: {misses:?}");
}

fn match_outcome(own: &mut ZoneTeam, opp: &mut StaticTeam, seed: u64) -> EpisodeOutcome {
    let spec = EpisodeSpec::new(ScenarioKind::Match, seed);
    run_episode(&spec, Controller::Team(own), Some(opp), &mut NoObserver).unwrap()
}

#[test]
fn zone_team_beats_static_team() {
    for seed in [1, 2] {
        let mut zone = ZoneTeam::new(Side::Left, four_zone_formation(), ZoneConfig::default());
        let mut stat = StaticTeam::new(Side::Right);
        let out = match_outcome(&mut zone, &mut stat, seed);
        assert_eq!(out.result, EpisodeResult::FullTime);
        assert!(
            out.goals_for > out.goals_against && out.goals_for >= 3,
            "seed {seed}: {out:?}"
        );
    }
}

#[test]
fn placement_is_reproducible_from_the_seed() {
    for kind in ScenarioKind::ALL {
        let a = place(kind, 42, OwnTeam::Striker);
        assert_eq!(a, place(kind, 42, OwnTeam::Striker));
        assert_ne!(a.own, place(kind, 43, OwnTeam::Striker).own);
    }
    let d = place(ScenarioKind::DribbleStatic, 7, OwnTeam::Striker);
    assert_eq!(d.opponents.len(), 11);
    // Every static opponent starts near the goal the striker attacks (x > 15, server frame).
    assert!(d.opponents.iter().all(|o| o.pos_server.x >= 15.0));
    let m = place(ScenarioKind::Match, 7, OwnTeam::Striker);
    assert_eq!(m.opponents.len(), 4);
    assert_eq!(m.opponents.iter().filter(|o| o.goalie).count(), 1);
}

/// Records every action and attribute vector of the controlled player.
#[derive(Default)]
struct Trace {
    rows: Vec<(u32, String, [f64; 25])>,
}

impl CycleObserver for Trace {
    fn cycle(&mut self, r: &CycleRecord<'_>) {
        if let Some(a) = r.agent {
            self.rows.push((
                r.step,
                a.decision.action.to_string(),
                a.percept.attributes.values(),
            ));
        }
    }
}

fn trace(seed: u64, perception: PerceptionPath) -> (EpisodeOutcome, Trace) {
    let mut demo = demonstrator(seed);
    let mut opp = StaticTeam::new(Side::Right);
    let spec = EpisodeSpec {
        perception,
        ..EpisodeSpec::new(ScenarioKind::DribbleStatic, seed)
    };
    let mut t = Trace::default();
    let out = run_episode(&spec, Controller::Agent(&mut demo), Some(&mut opp), &mut t).unwrap();
    (out, t)
}

#[test]
fn an_episode_is_reproducible_and_both_perception_paths_agree() {
    let (out_a, a) = trace(5, PerceptionPath::Text);
    let (out_b, b) = trace(5, PerceptionPath::Text);
    assert_eq!(out_a, out_b);
    assert_eq!(a.rows, b.rows);
    let (out_s, s) = trace(5, PerceptionPath::Structured);
    assert_eq!(out_a, out_s);
    assert_eq!(a.rows, s.rows);
    assert!(a.rows.len() > 50);
}
