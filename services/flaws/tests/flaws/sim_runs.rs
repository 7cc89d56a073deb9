//! Scripted agents on the embedded simulator, judged by ground-truth detectors: exact windows
//! for an agent that kicks forever and one that spins, no false positives for the
//! demonstrator, and the escape mechanism on a rule set that kicks from too far.

use touchline_agent::action::Action;
use touchline_agent::demonstrator::{Demonstrator, DemonstratorConfig};
use touchline_agent::policy::{Decision, Policy, RuleSetPolicy};
use touchline_agent::rules::LearnedRules;
use touchline_agent::runner::EpisodeSpec;
use touchline_agent::scenario::ScenarioKind;
use touchline_agent::world::Percept;
use touchline_flaws::{
    compare_escape, judge_episode, EscapeConfig, FlawConfig, FlawKind, VariantSummary,
};

/// Does the same thing every cycle.
struct Always(Action);

impl Policy for Always {
    fn name(&self) -> String {
        format!("always-{}", self.0)
    }
    fn decide(&mut self, _p: &Percept) -> Decision {
        Decision::plain(self.0)
    }
}

fn windows(
    scenario: ScenarioKind,
    seed: u64,
    policy: &mut dyn Policy,
) -> Vec<(FlawKind, u32, u32)> {
    let spec = EpisodeSpec::new(scenario, seed);
    let (_, flaws) = judge_episode(&spec, policy, &FlawConfig::default()).unwrap();
    flaws
        .iter()
        .map(|f| (f.kind, f.first_cycle, f.last_cycle))
        .collect()
}

#[test]
fn an_agent_that_kicks_forever_is_one_flaw_over_the_whole_trial() {
    // find-ball places the ball at least metres away and the agent never moves: every cycle
    // from 1 (the first after the trainer's placement, as on a server) to the budget's last
    // (1000) kicks at an unkickable ball.
    for seed in 1..=3 {
        assert_eq!(
            windows(ScenarioKind::FindBall, seed, &mut Always(Action::Kick60)),
            vec![(FlawKind::KickForever, 1, 1000)],
            "seed {seed}"
        );
    }
}

#[test]
fn an_agent_that_spins_is_one_turn_cycle_over_the_whole_trial() {
    for seed in 1..=3 {
        assert_eq!(
            windows(ScenarioKind::FindBall, seed, &mut Always(Action::Turn10)),
            vec![(FlawKind::TurnCycle, 1, 1000)],
            "seed {seed}"
        );
    }
}

#[test]
fn the_demonstrator_shows_no_flaw_in_50_seeded_episodes_of_each_trial() {
    for scenario in [ScenarioKind::FindBall, ScenarioKind::DribbleStatic] {
        for seed in 1..=50 {
            let mut demo = Demonstrator::new(DemonstratorConfig {
                seed,
                ..DemonstratorConfig::default()
            });
            assert_eq!(
                windows(scenario, seed, &mut demo),
                vec![],
                "{scenario} seed {seed}"
            );
        }
    }
}

fn short_sighted() -> RuleSetPolicy<LearnedRules> {
    let text = include_str!("../data/short-sighted.part");
    RuleSetPolicy::new(
        "rules:short-sighted.part",
        LearnedRules::from_text(text).unwrap(),
    )
}

#[test]
fn a_rule_set_that_kicks_from_too_far_is_caught_with_its_rule() {
    // Rule 1 (`Distance_Ball <= 2: kick99`) fires while the ball is 1.085 to 2 m away.
    let spec = EpisodeSpec::new(ScenarioKind::FindBall, 4);
    let (_, flaws) = judge_episode(&spec, &mut short_sighted(), &FlawConfig::default()).unwrap();
    let kicks: Vec<_> = flaws
        .iter()
        .filter(|f| f.kind == FlawKind::KickForever)
        .collect();
    assert!(!kicks.is_empty(), "{flaws:?}");
    for f in kicks {
        let window = f.last_cycle - f.first_cycle + 1;
        assert_eq!(f.rules.len(), 1, "{f:?}");
        assert_eq!(f.rules[0].rule.rule_index, 1, "{f:?}");
        assert_eq!(f.rules[0].fired, window, "{f:?}");
    }
}

#[test]
fn the_escape_gets_the_short_sighted_rule_set_out_of_its_kicking_loop() {
    let comparison = compare_escape(
        ScenarioKind::FindBall,
        1,
        10,
        &mut |_| short_sighted(),
        &EscapeConfig::default(),
        &FlawConfig::default(),
    )
    .unwrap();
    let without = VariantSummary::of(&comparison.without);
    let with = VariantSummary::of(&comparison.with);
    let flawed_cycles = |eps: &[touchline_flaws::JudgedEpisode]| -> u32 {
        eps.iter()
            .flat_map(|e| &e.flaws)
            .map(|f| f.last_cycle - f.first_cycle + 1)
            .sum()
    };
    eprintln!(
        "without {without:?} ({} flawed cycles), with {with:?} ({} flawed cycles)",
        flawed_cycles(&comparison.without),
        flawed_cycles(&comparison.with)
    );
    // Same seeds, same placements.
    for (a, b) in comparison.without.iter().zip(&comparison.with) {
        assert_eq!(a.seed, b.seed);
    }
    assert_eq!(without.escapes, 0);
    assert!(with.escapes > 0);
    assert!(with.goals > without.goals, "{without:?} vs {with:?}");
    assert!(
        flawed_cycles(&comparison.with) < flawed_cycles(&comparison.without),
        "{without:?} vs {with:?}"
    );
}
