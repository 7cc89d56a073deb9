//! Plays seeded matches and trials of the demonstrator (or an idle striker) against the
//! scenario opponents and prints the figures that say whether the match is the paper's: score,
//! share of cycles in play_on, kick-offs taken, the striker's stamina, its possessions and
//! shots, where and after what it lost the ball, what the goals came from, and (for a rule file)
//! how often it did what the demonstrator would have done on the same percept.
//!
//! `cargo run --release -p touchline-agent --example balance -- [demonstrator|idle|rules:FILE] [MATCHES] [FIRST_SEED] [DELAY]`
//!
//! `DRIB=M_PER_CYCLE` and `RUN=POWER` override the zone team's dribble speed and run power;
//! `TRACE=STEP` prints every second cycle of the 400 steps from that step (`TRACELEN=N` steps).

use touchline_agent::geometry::Vec2Ext;

use touchline_agent::demonstrator::{Demonstrator, DemonstratorConfig};
use touchline_agent::geometry::Side;
use touchline_agent::policy::{IdlePolicy, Policy};
use touchline_agent::runner::{run_episode, Controller, CycleObserver, CycleRecord, EpisodeSpec};
use touchline_agent::scenario::ScenarioKind;
use touchline_agent::team::{four_zone_formation, StaticTeam, ZoneConfig, ZoneTeam};
use touchline_sim::PlayMode;

#[derive(Default)]
struct Tally {
    cycles: u64,
    play_on: u64,
    kick_off_own: u64,
    low_stamina: u64,
    kick_offs: u64,
    kick_offs_taken: u64,
    last_mode: Option<PlayMode>,
    actions: std::collections::BTreeMap<String, u64>,
    first_low: Option<u32>,
    trace: Option<u32>,
    /// Steps the trace prints (`TRACELEN`, default 400).
    trace_len: u32,
    goal_trace: bool,
    ring: std::collections::VecDeque<String>,
    /// Who touched the ball last (within kickable distance), and where possession began.
    owner: Option<Side>,
    zone_poss: Option<(u32, f64, f64)>,
    prev_against: u32,
    /// Per zone goal: (ball x where the zone side won it, striker's distance to the ball then,
    /// cycles from then to the goal).
    zone_goals: Vec<(f64, f64, u32)>,
    /// Actions while the ball is within the striker's kickable distance (play on).
    at_ball: std::collections::BTreeMap<String, u64>,
    /// Times the striker won the ball (became its last toucher).
    possessions: u64,
    /// kick99s at a kickable ball: (distance to the goal centre, step).
    shots: Vec<(f64, u32)>,
    /// Steps at which the striker scored.
    goal_steps: Vec<u32>,
    prev_for: u32,
    /// The latest reason the striker acted on at a kickable ball.
    last_at_ball: String,
    /// Losses: (reason at the ball before the other side touched it, 20 m band of ball x) -> n.
    losses: std::collections::BTreeMap<(String, i32), u32>,
    /// kick60s at a kickable ball: (distance to the goal centre, step).
    kicks60: Vec<(f64, u32)>,
    /// (what the demonstrator would do now and why, what was done) -> cycles.
    compare: std::collections::BTreeMap<(String, String), u64>,
    /// Our possessions: (ball x when won, furthest ball x before the other side touched it).
    runs: Vec<(f64, f64)>,
}

impl CycleObserver for Tally {
    fn cycle(&mut self, r: &CycleRecord<'_>) {
        self.cycles += 1;
        let ball = r.truth.ball_pos;
        let me = r.truth.player(Side::Left, 1).map(|p| p.pos);
        if let Some(p) = r
            .truth
            .players
            .iter()
            .find(|p| p.pos.norm_dist(ball) < 1.085)
        {
            if self.owner != Some(p.side) {
                if self.owner == Some(Side::Left) && p.side == Side::Right {
                    let band = ((ball.x + 52.5) / 21.0).floor() as i32;
                    *self
                        .losses
                        .entry((self.last_at_ball.clone(), band))
                        .or_default() += 1;
                }
                self.owner = Some(p.side);
                if p.side == Side::Left {
                    self.possessions += 1;
                    self.runs.push((ball.x, ball.x));
                }
                if p.side == Side::Right {
                    let d = me.map_or(0.0, |m| m.norm_dist(ball));
                    self.zone_poss = Some((r.step, ball.x, d));
                }
            }
        }
        if self.owner == Some(Side::Left) {
            if let Some(run) = self.runs.last_mut() {
                run.1 = run.1.max(ball.x);
            }
        }
        if r.goals_for > self.prev_for {
            self.prev_for = r.goals_for;
            self.goal_steps.push(r.step);
        }
        if let (Some(a), Some(m), PlayMode::PlayOn) = (r.agent, me, r.play_mode) {
            if m.norm_dist(ball) < 1.085 {
                let act = format!("{:?}", a.decision.action);
                self.last_at_ball = a
                    .decision
                    .explanation
                    .as_ref()
                    .map_or(String::new(), |e| e.text.clone());
                if matches!(a.decision.action, touchline_agent::action::Action::Kick60) {
                    self.kicks60.push((
                        touchline_agent::geometry::Vec2::new(52.5, 0.0).norm_dist(ball),
                        r.step,
                    ));
                }
                if a.decision.action == touchline_agent::action::Action::Kick99 {
                    self.shots.push((
                        touchline_agent::geometry::Vec2::new(52.5, 0.0).norm_dist(ball),
                        r.step,
                    ));
                }
                let near = touchline_agent::geometry::Vec2::new(52.5, 0.0).norm_dist(ball) < 30.0;
                *self
                    .at_ball
                    .entry(format!("{}{act}", if near { "near:" } else { "" }))
                    .or_default() += 1;
            }
        }
        if r.goals_against > self.prev_against {
            self.prev_against = r.goals_against;
            if self.goal_trace {
                println!("---- zone goal");
                for l in self.ring.iter().step_by(2) {
                    println!("{l}");
                }
            }
            if let Some((t, x, d)) = self.zone_poss {
                self.zone_goals.push((x, d, r.step - t));
            }
            self.owner = None;
        }
        if r.play_mode == PlayMode::PlayOn {
            self.play_on += 1;
        }
        if matches!(r.play_mode, PlayMode::KickOff(touchline_sim::Side::Left)) {
            self.kick_off_own += 1;
        }
        if let Some(p) = r.truth.player(Side::Left, 1) {
            if p.stamina < 2500.0 {
                self.low_stamina += 1;
                self.first_low.get_or_insert(r.time);
            }
        }
        let in_window = self.trace.is_some_and(|t| {
            r.step.is_multiple_of(2) && r.step >= t && r.step < t + self.trace_len
        });
        if in_window || self.goal_trace {
            let b = r.truth.ball_pos;
            let me = r
                .truth
                .player(Side::Left, 1)
                .map(|p| (p.pos.x, p.pos.y, p.stamina))
                .unwrap_or_default();
            let act = r
                .agent
                .map(|a| {
                    format!(
                        "{:?} {}",
                        a.decision.action,
                        a.decision
                            .explanation
                            .as_ref()
                            .map_or("", |e| e.text.as_str())
                    )
                })
                .unwrap_or_default();
            let opp: Vec<String> = r
                .truth
                .players
                .iter()
                .filter(|p| p.side == Side::Right)
                .map(|p| format!("{}:({:.0},{:.0})", p.unum, p.pos.x, p.pos.y))
                .collect();
            let pa = r.agent.map(|a| {
                let x = &a.percept.attributes;
                format!(
                    "[v{} d{:.1} a{:.0} ang{:.0} age{} see{}]",
                    x.valid_ball,
                    x.distance_ball_m,
                    x.angle_ball_deg,
                    x.angle_deg,
                    x.mem_ball_age_cycles,
                    u8::from(a.see_text.is_some())
                )
            });
            let line = format!(
                "{} t{} {:?} {}-{} ball ({:.1},{:.1}) me ({:.1},{:.1}) st {:.0} {} | {}",
                pa.unwrap_or_default(),
                r.time,
                r.play_mode,
                r.goals_for,
                r.goals_against,
                b.x,
                b.y,
                me.0,
                me.1,
                me.2,
                act,
                opp.join(" ")
            );
            if in_window {
                println!("{line}");
            }
            self.ring.push_back(line);
            if self.ring.len() > 120 {
                self.ring.pop_front();
            }
        }
        if let (Some(a), PlayMode::PlayOn) = (r.agent, r.play_mode) {
            let (want, why) = Demonstrator::intent(&a.percept.attributes);
            *self
                .compare
                .entry((
                    format!("{why} => {want:?}"),
                    format!("{:?}", a.decision.action),
                ))
                .or_default() += 1;
        }
        if let Some(a) = r.agent {
            *self
                .actions
                .entry(format!("{:?}", a.decision.action))
                .or_default() += 1;
        }
        if Some(r.play_mode) != self.last_mode {
            if let Some(PlayMode::KickOff(_)) = self.last_mode {
                if r.play_mode == PlayMode::PlayOn {
                    self.kick_offs_taken += 1;
                }
            }
            if let PlayMode::KickOff(_) = r.play_mode {
                self.kick_offs += 1;
            }
            self.last_mode = Some(r.play_mode);
        }
    }
}

/// Cycles a demonstrator reason came up, cycles the policy did the same, and what it did else.
type Agreement = (u64, u64, Vec<(String, u64)>);

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let policy_name = args.get(1).map_or("demonstrator", String::as_str);
    let matches: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(6);
    let first: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    let delay: u32 = args
        .get(4)
        .and_then(|s| s.parse().ok())
        .unwrap_or(DemonstratorConfig::default().reaction_delay_cycles);
    let rules = policy_name.strip_prefix("rules:").map(|path| {
        let text = std::fs::read_to_string(path).expect("reading the rule file");
        touchline_agent::rules::LearnedRules::from_text(&text).expect("loading the rule file")
    });
    let make = |seed: u64| -> Box<dyn Policy> {
        if let Some(r) = &rules {
            return Box::new(touchline_agent::policy::RuleSetPolicy::new(
                policy_name.to_string(),
                r.clone(),
            ));
        }
        match policy_name {
            "idle" => Box::new(IdlePolicy),
            _ => Box::new(Demonstrator::new(DemonstratorConfig {
                seed,
                reaction_delay_cycles: delay,
                ..DemonstratorConfig::default()
            })),
        }
    };
    let (mut gf, mut ga) = (0, 0);
    let mut all_compare: std::collections::BTreeMap<(String, String), u64> = Default::default();
    let mut all_losses: std::collections::BTreeMap<(String, i32), u32> = Default::default();
    for seed in first..first + matches {
        let mut policy = make(seed);
        let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
        let mut zc = ZoneConfig::default();
        if let Some(v) = env("DRIB") {
            zc.dribble_speed = v;
        }
        if let Some(v) = env("RUN") {
            zc.run_power = v;
        }
        let mut zone = ZoneTeam::new(Side::Right, four_zone_formation(), zc);
        let mut tally = Tally {
            trace: std::env::var("TRACE").ok().and_then(|v| v.parse().ok()),
            trace_len: std::env::var("TRACELEN")
                .ok()
                .and_then(|v| v.parse().ok())
                .unwrap_or(400),
            goal_trace: std::env::var_os("GOALTRACE").is_some(),
            ..Tally::default()
        };
        let spec = EpisodeSpec::new(ScenarioKind::Match, seed);
        let o = run_episode(
            &spec,
            Controller::Agent(policy.as_mut()),
            Some(&mut zone),
            &mut tally,
        )
        .expect("match");
        gf += o.goals_for;
        ga += o.goals_against;
        for (k, v) in std::mem::take(&mut tally.losses) {
            *all_losses.entry(k).or_default() += v;
        }
        for (k, v) in std::mem::take(&mut tally.compare) {
            *all_compare.entry(k).or_default() += v;
        }
        println!(
            "match seed {seed}: {}-{}  cycles {} play_on {:.0}% own-kick-off {:.0}% kick-offs {}/{} taken, stamina<2500 {:.0}%",
            o.goals_for,
            o.goals_against,
            tally.cycles,
            100.0 * tally.play_on as f64 / tally.cycles as f64,
            100.0 * tally.kick_off_own as f64 / tally.cycles as f64,
            tally.kick_offs_taken,
            tally.kick_offs,
            100.0 * tally.low_stamina as f64 / tally.cycles as f64,
        );
        let mut hist = [0u32; 5];
        for (x, _, _) in &tally.zone_goals {
            hist[(((x + 52.5) / 21.0).floor().clamp(0.0, 4.0)) as usize] += 1;
        }
        let mean_d = tally.zone_goals.iter().map(|g| g.1).sum::<f64>()
            / tally.zone_goals.len().max(1) as f64;
        let mean_t = tally.zone_goals.iter().map(|g| f64::from(g.2)).sum::<f64>()
            / tally.zone_goals.len().max(1) as f64;
        println!("   zone goals won at x (own goal -> theirs, 21 m bands) {hist:?}; striker {mean_d:.0} m from the ball then; {mean_t:.0} cycles to the goal");
        println!(
            "   first low stamina at {:?}; actions {:?}",
            tally.first_low, tally.actions
        );
        let scoring: Vec<String> = tally
            .shots
            .iter()
            .filter(|(_, t)| tally.goal_steps.iter().any(|g| *g >= *t && *g < t + 60))
            .map(|(d, _)| format!("{d:.0}"))
            .collect();
        let mut reach = [0u32; 6];
        for (_, x) in &tally.runs {
            reach[(((x + 52.5) / 20.0).floor().clamp(0.0, 5.0)) as usize] += 1;
        }
        let gain: f64 =
            tally.runs.iter().map(|(a, b)| b - a).sum::<f64>() / tally.runs.len().max(1) as f64;
        println!(
            "   possessions reach x (20 m bands from own goal) {reach:?}; mean gain {gain:.1} m"
        );
        let mut last_kick = Vec::new();
        for g in &tally.goal_steps {
            let k99 = tally.shots.iter().rfind(|(_, t)| t <= g);
            let k60 = tally.kicks60.iter().rfind(|(_, t)| t <= g);
            let k = match (k99, k60) {
                (Some(a), Some(b)) if b.1 > a.1 => format!("k60@{:.0}", b.0),
                (Some(a), _) => format!("k99@{:.0}", a.0),
                (None, Some(b)) => format!("k60@{:.0}", b.0),
                _ => "-".into(),
            };
            last_kick.push(k);
        }
        println!("   goals after {last_kick:?}");
        let mut bands = [0u32; 5];
        for (d, _) in &tally.shots {
            bands[((d / 10.0) as usize).min(4)] += 1;
        }
        println!(
            "   possessions {}; at the ball {:?}; kick99 by goal distance (10 m bands) {bands:?}; scoring shots from {scoring:?}",
            tally.possessions, tally.at_ball
        );
    }
    println!("matches: {gf}-{ga}");
    for ((why, band), n) in &all_losses {
        println!("  lost after `{why}` in band {band} (21 m bands from own goal): {n}");
    }
    let mut by_why: std::collections::BTreeMap<String, Agreement> = Default::default();
    for ((why, did), n) in &all_compare {
        let e = by_why.entry(why.clone()).or_default();
        e.0 += n;
        if why.ends_with(&format!("=> {did}")) {
            e.1 += n;
        } else {
            e.2.push((did.clone(), *n));
        }
    }
    for (why, (n, agree, other)) in by_why {
        println!(
            "  {why}: {n} cycles, {:.0}% agree; else {other:?}",
            100.0 * agree as f64 / n as f64
        );
    }
    for scenario in [ScenarioKind::FindBall, ScenarioKind::DribbleStatic] {
        let mut goals = 0;
        let mut fails = Vec::new();
        let n = 50;
        for seed in first..first + n {
            let mut policy = make(seed);
            let spec = EpisodeSpec::new(scenario, seed);
            let mut tt = Tally {
                trace: (std::env::var("TRIALTRACE")
                    .ok()
                    .and_then(|v| v.parse::<u64>().ok())
                    == Some(seed))
                .then_some(0),
                trace_len: 400,
                ..Tally::default()
            };
            let o = if scenario == ScenarioKind::DribbleStatic {
                let mut t = StaticTeam::new(Side::Right);
                run_episode(
                    &spec,
                    Controller::Agent(policy.as_mut()),
                    Some(&mut t),
                    &mut tt,
                )
            } else {
                run_episode(&spec, Controller::Agent(policy.as_mut()), None, &mut tt)
            }
            .expect("trial");
            if o.result.name() == "goal" {
                goals += 1;
            } else {
                fails.push(format!("{seed}:{}", o.result.name()));
            }
        }
        println!("{scenario}: {goals}/{n} goals; not: {}", fails.join(" "));
    }
}
