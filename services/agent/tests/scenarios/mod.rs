//! Scenario-level behaviour on the embedded simulator: the demonstrator scores in `find-ball`,
//! the zone team beats the static team, placements are reproducible from the seed.

use touchline_agent::demonstrator::{Demonstrator, DemonstratorConfig};
use touchline_agent::runner::{run_episode, Controller, EpisodeResult, EpisodeSpec, NoObserver};
use touchline_agent::scenario::ScenarioKind;

#[test]
fn demonstrator_scores_in_find_ball() {
    let mut goals = 0;
    let mut results = Vec::new();
    for seed in 1..=50u64 {
        let mut demo = Demonstrator::new(DemonstratorConfig {
            seed,
            ..DemonstratorConfig::default()
        });
        let spec = EpisodeSpec::new(ScenarioKind::FindBall, seed);
        let out = run_episode(&spec, Controller::Agent(&mut demo), None, &mut NoObserver).unwrap();
        if out.result == EpisodeResult::Goal {
            goals += 1;
        }
        results.push((seed, out.result, out.cycles));
    }
    eprintln!("{results:?}");
    assert!(goals >= 45, "{goals}/50 goals: {results:?}");
}
