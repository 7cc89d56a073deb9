//! Self-localisation error of the world model against ground truth, with every server noise
//! source on (movement, turn and kick noise; see quantisation and change-info drops), over
//! whole demonstrator episodes: every cycle, including the ones between sees where the pose
//! is dead-reckoned.

use touchline_agent::geometry::Vec2Ext;

use touchline_agent::demonstrator::{Demonstrator, DemonstratorConfig};
use touchline_agent::geometry::{norm_deg, AttackFrame, Side, Vec2};
use touchline_agent::runner::{run_episode, Controller, CycleObserver, CycleRecord, EpisodeSpec};
use touchline_agent::scenario::ScenarioKind;
use touchline_agent::team::StaticTeam;

/// Largest position error in any cycle (measured 0.67 m, in a dead-reckoned cycle after a
/// collision: the world model cannot see a collision's push until the next see; 0.43 m before
/// the demonstrator ran goal-side of dribblers).
pub const MAX_POS_ERR_M: f64 = 0.8;
/// Largest position error in a cycle with a see (measured 0.21 m).
pub const MAX_POS_ERR_ON_SEE_M: f64 = 0.35;
/// Mean position error over all cycles (measured 0.057 m).
pub const MEAN_POS_ERR_M: f64 = 0.1;
/// Largest view-line direction error (measured 1.24 degrees).
pub const MAX_ANGLE_ERR_DEG: f64 = 2.0;

#[derive(Default)]
struct Errors {
    pos: Vec<f64>,
    pos_on_see: Vec<f64>,
    angle: Vec<f64>,
}

impl CycleObserver for Errors {
    fn cycle(&mut self, r: &CycleRecord<'_>) {
        let (Some(a), Some(me)) = (r.agent, r.truth.players.first()) else {
            return;
        };
        if !a.percept.localised {
            return;
        }
        let f = AttackFrame::new(Side::Left);
        let truth = f.point_from_server(me.pos);
        let est = Vec2::new(a.percept.attributes.x_m, a.percept.attributes.y_m);
        self.pos.push(truth.norm_dist(est));
        if a.percept.saw_this_cycle {
            self.pos_on_see.push(truth.norm_dist(est));
        }
        let da = norm_deg(f.angle_from_server(me.body_deg) - a.percept.attributes.angle_deg);
        self.angle.push(da.abs());
    }
}

#[test]
fn localisation_error_stays_within_the_stated_bounds_with_noise_on() {
    let mut e = Errors::default();
    for seed in 1..=6u64 {
        let mut demo = Demonstrator::new(DemonstratorConfig {
            seed,
            ..DemonstratorConfig::default()
        });
        let mut opp = StaticTeam::new(Side::Right);
        let spec = EpisodeSpec::new(ScenarioKind::DribbleStatic, seed);
        run_episode(&spec, Controller::Agent(&mut demo), Some(&mut opp), &mut e).unwrap();
    }
    let n = e.pos.len() as f64;
    let mean = e.pos.iter().sum::<f64>() / n;
    let max = e.pos.iter().cloned().fold(0.0, f64::max);
    let max_a = e.angle.iter().cloned().fold(0.0, f64::max);
    let max_see = e.pos_on_see.iter().cloned().fold(0.0, f64::max);
    let mut sorted = e.pos.clone();
    sorted.sort_by(f64::total_cmp);
    let p95 = sorted[(0.95 * n) as usize];
    eprintln!(
        "localisation over {n} cycles: mean {mean:.3} m, p95 {p95:.3} m, max {max:.3} m (on see cycles {max_see:.3} m), max angle {max_a:.2} deg"
    );
    assert!(n > 500.0);
    assert!(mean <= MEAN_POS_ERR_M, "mean {mean}");
    assert!(max <= MAX_POS_ERR_M, "max {max}");
    assert!(
        max_see <= MAX_POS_ERR_ON_SEE_M,
        "max on see cycles {max_see}"
    );
    assert!(max_a <= MAX_ANGLE_ERR_DEG, "max angle {max_a}");
}
