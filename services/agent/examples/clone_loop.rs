//! The paper's loop in one process, for tuning the demonstrator: record demonstrations in the
//! paper's mix, pair each action with the percept LAG cycles before it, learn PART, and play the
//! clone in six matches against the zone team and 20 `dribble-static` trials.
//!
//! `cargo run --release -p touchline-agent --example clone_loop -- [INSTANCES] [LAG] [MIN_OBJ|U] [DELAY] [SEED]`
//!
//! Environment: `MATCHES=N` matches per row (default 6), `ERR=P` the slip rate,
//! `NO_EFFERENCE_COPY=1` pairs the lagged percept as recorded, `PLAYLAG=1` plays the clone on
//! the lagged percept (turned by its own turns since) instead of the current one, `SAVE=PATH`
//! writes each row's rules as JSON. The `MIN_OBJ` argument `all` learns the paper's three rows.
//!
//! The figures are indicative only: `touchline paper table3` is the protocol (the store's data
//! sets, the flaw detectors, Weka's options).

use touchline_agent::action::Action;
use touchline_agent::attributes::{NAMES, TABLE2_COUNT};
use touchline_agent::demonstrator::{Demonstrator, DemonstratorConfig};
use touchline_agent::geometry::Side;
use touchline_agent::policy::{Policy, RuleSetPolicy};
use touchline_agent::rules::LearnedRules;
use touchline_agent::runner::{run_episode, Controller, CycleObserver, CycleRecord, EpisodeSpec};
use touchline_agent::scenario::ScenarioKind;
use touchline_agent::team::{four_zone_formation, StaticTeam, ZoneConfig, ZoneTeam};
use touchline_learner::{
    cross_validate, learn, Attribute, CvConfig, Dataset, PartOptions, Pruning,
};
use touchline_sim::PlayMode;

/// Per step of one episode: the learner values, the action, whether the player could act.
#[derive(Default)]
struct Trace {
    rows: Vec<(touchline_agent::attributes::Attributes, Action, bool)>,
}

/// Plays `inner` on the percept `lag` cycles old, turned by its own turns since.
struct Delayed<P> {
    inner: P,
    lag: usize,
    seen: std::collections::VecDeque<touchline_agent::world::Percept>,
    turns: std::collections::VecDeque<f64>,
}

impl<P: Policy> Policy for Delayed<P> {
    fn name(&self) -> String {
        self.inner.name()
    }
    fn decide(&mut self, p: &touchline_agent::world::Percept) -> touchline_agent::policy::Decision {
        self.seen.push_back(p.clone());
        while self.seen.len() > self.lag + 1 {
            self.seen.pop_front();
        }
        let mut old = self.seen.front().cloned().unwrap_or_else(|| p.clone());
        old.attributes = old.attributes.turned(self.turns.iter().sum());
        old.action_context = p.action_context;
        let d = self.inner.decide(&old);
        self.turns.push_back(d.action.turn_ccw_deg());
        while self.turns.len() > self.lag {
            self.turns.pop_front();
        }
        d
    }
}

impl CycleObserver for Trace {
    fn cycle(&mut self, r: &CycleRecord<'_>) {
        if let Some(a) = r.agent {
            let can_act = match r.play_mode {
                PlayMode::PlayOn | PlayMode::DropBall => true,
                PlayMode::KickOff(s)
                | PlayMode::KickIn(s)
                | PlayMode::FreeKick(s)
                | PlayMode::CornerKick(s)
                | PlayMode::GoalKick(s)
                | PlayMode::IndirectFreeKick(s) => s == touchline_sim::Side::Left,
                _ => false,
            };
            self.rows
                .push((a.percept.attributes, a.decision.action, can_act));
        }
    }
}

fn labels() -> Vec<Action> {
    Action::ALL[..6].to_vec()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize, d: &str| args.get(i).cloned().unwrap_or_else(|| d.to_string());
    let instances: usize = arg(1, "24594").parse().expect("INSTANCES");
    // The demonstrator's delay is the natural lag (`paper table3` picks it by CV).
    let default_delay = DemonstratorConfig::default()
        .reaction_delay_cycles
        .to_string();
    let lag: usize = arg(2, &default_delay).parse().expect("LAG");
    let m = arg(3, "2");
    let delay: u32 = arg(4, &default_delay).parse().expect("DELAY");
    let seed: u64 = arg(5, "1").parse().expect("SEED");
    let options = if m == "U" {
        PartOptions {
            pruning: Pruning::Unpruned,
            ..PartOptions::default()
        }
    } else {
        PartOptions {
            min_obj: m.parse().unwrap_or(2),
            ..PartOptions::default()
        }
    };
    let mut attrs: Vec<Attribute> = NAMES[..TABLE2_COUNT]
        .iter()
        .map(|n| Attribute::numeric(*n))
        .collect();
    let names: Vec<&str> = labels().iter().map(|a| a.label()).collect();
    attrs.push(Attribute::nominal("action", &names));
    let mut data = Dataset::new("clone_loop", attrs).expect("header");
    let mix = [
        ScenarioKind::Match,
        ScenarioKind::DribbleStatic,
        ScenarioKind::FindBall,
    ];
    let correct = std::env::var_os("NO_EFFERENCE_COPY").is_none();
    let play_lag = std::env::var_os("PLAYLAG").is_some();
    let mut session = 0u64;
    'record: loop {
        let scenario = mix[(session % 3) as usize];
        let episodes = if scenario == ScenarioKind::Match {
            1
        } else {
            5
        };
        for e in 0..episodes {
            let s = 1_000_000 + 1000 * seed + session * 10 + e;
            let mut policy = Demonstrator::new(DemonstratorConfig {
                seed: s,
                reaction_delay_cycles: delay,
                error_rate: std::env::var("ERR")
                    .ok()
                    .and_then(|v| v.parse().ok())
                    .unwrap_or(DemonstratorConfig::default().error_rate),
            });
            let mut trace = Trace::default();
            let spec = EpisodeSpec::new(scenario, s);
            match scenario {
                ScenarioKind::Match => {
                    let mut zone =
                        ZoneTeam::new(Side::Right, four_zone_formation(), ZoneConfig::default());
                    run_episode(
                        &spec,
                        Controller::Agent(&mut policy),
                        Some(&mut zone),
                        &mut trace,
                    )
                }
                ScenarioKind::DribbleStatic => {
                    let mut t = StaticTeam::new(Side::Right);
                    run_episode(
                        &spec,
                        Controller::Agent(&mut policy),
                        Some(&mut t),
                        &mut trace,
                    )
                }
                _ => run_episode(&spec, Controller::Agent(&mut policy), None, &mut trace),
            }
            .expect("demonstration");
            for (k, (_, action, can_act)) in trace.rows.iter().enumerate() {
                if *action == Action::None || !*can_act || k < lag {
                    continue;
                }
                let turned: f64 = if correct {
                    trace.rows[k - lag..k]
                        .iter()
                        .map(|r| r.1.turn_ccw_deg())
                        .sum()
                } else {
                    0.0
                };
                let mut row =
                    trace.rows[k - lag].0.turned(turned).learner_values()[..TABLE2_COUNT].to_vec();
                let class = labels().iter().position(|a| a == action).expect("label");
                row.push(class as f64);
                data.push(&row, 1.0).expect("row");
                if data.len() >= instances {
                    break 'record;
                }
            }
        }
        session += 1;
    }
    let n_matches: u64 = std::env::var("MATCHES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(6);
    let rows: Vec<(usize, PartOptions)> = if m == "all" {
        vec![
            (
                16_124,
                PartOptions {
                    pruning: Pruning::Unpruned,
                    ..PartOptions::default()
                },
            ),
            (24_594, PartOptions::default()),
            (
                24_594,
                PartOptions {
                    min_obj: 40,
                    ..PartOptions::default()
                },
            ),
        ]
    } else {
        vec![(instances, options)]
    };
    let mut total = (0, 0);
    for (n, options) in rows {
        let rows_n: Vec<usize> = (0..n.min(data.len())).collect();
        let data = data.subset(&rows_n);
        let cv = cross_validate(&data, &options, CvConfig::default())
            .map(|r| format!("{:.2}%", r.accuracy_pct()))
            .unwrap_or_else(|e| e.to_string());
        let set = learn(&data, &options);
        let rules = LearnedRules::new(set).expect("rules");
        if let Ok(path) = std::env::var("SAVE") {
            std::fs::write(
                format!("{path}.{n}.{}.json", options.min_obj),
                rules.rule_set().to_json(),
            )
            .expect("saving the rules");
        }
        let (mut gf, mut ga) = (0, 0);
        let mut scores = Vec::new();
        for s in seed..seed + n_matches {
            let mut policy = Delayed {
                inner: RuleSetPolicy::new("clone".to_string(), rules.clone()),
                lag: if play_lag { lag } else { 0 },
                seen: Default::default(),
                turns: Default::default(),
            };
            let mut zone = ZoneTeam::new(Side::Right, four_zone_formation(), ZoneConfig::default());
            let o = run_episode(
                &EpisodeSpec::new(ScenarioKind::Match, s),
                Controller::Agent(&mut policy as &mut dyn Policy),
                Some(&mut zone),
                &mut touchline_agent::runner::NoObserver,
            )
            .expect("match");
            gf += o.goals_for;
            ga += o.goals_against;
            scores.push(format!("{}-{}", o.goals_for, o.goals_against));
        }
        total.0 += gf;
        total.1 += ga;
        let mut trials = 0;
        for s in seed..seed + 20 {
            let mut policy = Delayed {
                inner: RuleSetPolicy::new("clone".to_string(), rules.clone()),
                lag: if play_lag { lag } else { 0 },
                seen: Default::default(),
                turns: Default::default(),
            };
            let mut t = StaticTeam::new(Side::Right);
            let o = run_episode(
                &EpisodeSpec::new(ScenarioKind::DribbleStatic, s),
                Controller::Agent(&mut policy as &mut dyn Policy),
                Some(&mut t),
                &mut touchline_agent::runner::NoObserver,
            )
            .expect("trial");
            trials += u32::from(o.result.name() == "goal");
        }
        println!(
            "{n} {:?} sessions {} lag {lag} delay {delay}: rules {} cv {cv}; matches +{gf} -{ga} ({}); dribble-static {trials}/20",
            options.pruning,
            session + 1,
            rules.len(),
            scores.join(" ")
        );
    }
    println!("total +{} -{}", total.0, total.1);
}
