//! The rule-set policy on Weka's own PART output for the paper-sized data sets: the files load
//! against the agent's attribute frame, play episodes, and every decision names the rule that
//! fired.

use touchline_agent::policy::RuleSetPolicy;
use touchline_agent::rules::LearnedRules;
use touchline_agent::runner::{
    run_episode, Controller, CycleObserver, CycleRecord, EpisodeResult, EpisodeSpec,
};
use touchline_agent::scenario::ScenarioKind;

fn load(file: &str) -> LearnedRules {
    let path = format!("{}/tests/data/{file}", env!("CARGO_MANIFEST_DIR"));
    LearnedRules::from_text(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[derive(Default)]
struct Fired {
    cycles: usize,
    with_rule: usize,
    max_index: usize,
}

impl CycleObserver for Fired {
    fn cycle(&mut self, r: &CycleRecord<'_>) {
        let Some(a) = r.agent else { return };
        self.cycles += 1;
        if let Some(i) = a.decision.explanation.as_ref().and_then(|e| e.rule_index) {
            self.with_rule += 1;
            self.max_index = self.max_index.max(i);
        }
    }
}

#[test]
fn weka_rule_files_load_and_play_with_the_fired_rule_reported() {
    let rules = load("robosoccer_5370.default.rules.txt");
    assert_eq!(rules.len(), 100);
    assert!(!load("robosoccer_24594.M10C0.1.rules.txt").is_empty());
    let mut fired = Fired::default();
    let mut goals = 0;
    for seed in 1..=5u64 {
        let mut policy = RuleSetPolicy::new("rules:robosoccer_5370", rules.clone());
        let spec = EpisodeSpec {
            max_cycles: Some(400),
            ..EpisodeSpec::new(ScenarioKind::FindBall, seed)
        };
        let out = run_episode(&spec, Controller::Agent(&mut policy), None, &mut fired).unwrap();
        goals += usize::from(out.result == EpisodeResult::Goal);
    }
    eprintln!(
        "rules:robosoccer_5370 on find-ball: {goals}/5 goals, {} cycles, highest rule fired {}",
        fired.cycles, fired.max_index
    );
    // The list ends with a default rule, so some rule fires every cycle.
    assert_eq!(fired.with_rule, fired.cycles);
    assert!(fired.max_index > 0);
}
