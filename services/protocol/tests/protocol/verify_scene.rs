//! The verification scenes of the reference (§6.4, `samples/verify_see_v*.txt`): a player at
//! (-10, 5) facing 30 deg, ball at (0, 8), opponent `Opp 1` at (3, 12) facing 180, all at
//! rest. The parsed see must give exactly the numbers the reference's formulas predict
//! (and `verify_report.txt` says the real server matched them to the digit).

use crate::data;
use touchline_protocol::{
    Landmark, Line, ObjectName, See, SeenChange, SeenFacing, SeenPlayer, SeenValues, TeamName, Unum,
};

const EPS: f64 = 1e-10;
const SELF_X: f64 = -10.0;
const SELF_Y: f64 = 5.0;
const HEAD_DEG: f64 = 30.0;

/// `Q(v, q) = rint(v / q) * q` with C `rint` (round half to even).
fn quantize(v: f64, q: f64) -> f64 {
    (v / q).round_ties_even() * q
}

/// The reference's distance formula: `Q(exp(Q(ln(d + EPS), q)), 0.1)`, printed with 6
/// significant digits as the server does, then read back.
fn predicted_dist(d: f64, q: f64) -> f64 {
    let v = quantize(quantize((d + EPS).ln(), q).exp(), 0.1);
    format!("{v:.1}").parse().unwrap()
}

fn norm_deg(mut a: f64) -> f64 {
    while a > 180.0 {
        a -= 360.0;
    }
    while a <= -180.0 {
        a += 360.0;
    }
    a
}

/// (distance, direction relative to the head) of a global point.
fn polar_from_self(x: f64, y: f64) -> (f64, f64) {
    let (dx, dy) = (x - SELF_X, y - SELF_Y);
    let d = (dx * dx + dy * dy).sqrt();
    let a = norm_deg(dy.atan2(dx).to_degrees() - HEAD_DEG);
    (d, a)
}

fn parse_scene(rel: &str) -> See {
    let text = data(rel);
    let line = text.lines().find(|l| l.starts_with("(see")).unwrap();
    See::parse(line.as_bytes()).unwrap()
}

fn check_scene(rel: &str, cycle: u32, cone_deg: f64, n_objects: usize) {
    let see = parse_scene(rel);
    assert_eq!(see.cycle, cycle);
    assert_eq!(see.objects.len(), n_objects, "{rel}");

    // Landmarks: the set in the cone and every distance and direction.
    let predicted: Vec<(Landmark, f64, f64)> = Landmark::ALL
        .iter()
        .filter_map(|&l| {
            let (x, y) = l.pos_m();
            let (d, a) = polar_from_self(x, y);
            (a.abs() < cone_deg / 2.0 && d < 125.096)
                .then(|| (l, predicted_dist(d, 0.01), a.round_ties_even()))
        })
        .collect();
    let seen: Vec<(Landmark, f64, f64)> = see
        .landmarks()
        .map(|(l, v)| (l, v.dist_m.unwrap(), v.dir_deg))
        .collect();
    assert_eq!(seen, predicted, "{rel}: landmarks");

    // Change info of a landmark: present below 20 m, always 0 0 for an observer at rest.
    for (l, v) in see.landmarks() {
        if v.dist_m.unwrap() < 20.0 {
            assert_eq!(
                v.change,
                Some(SeenChange {
                    dist_chg_m: 0.0,
                    dir_chg_deg: 0.0
                }),
                "{l:?}"
            );
        }
    }

    // The ball at rest, 10 m away: 10 -13 0 0.
    let (d, a) = polar_from_self(0.0, 8.0);
    let ball = see.ball().unwrap();
    assert_eq!(ball.dist_m, Some(predicted_dist(d, 0.1)));
    assert_eq!(ball.dist_m, Some(10.0));
    assert_eq!(ball.dir_deg, a.round_ties_even());
    assert_eq!(
        ball.change,
        Some(SeenChange {
            dist_chg_m: 0.0,
            dir_chg_deg: 0.0
        })
    );

    // The opponent at 14.9 m: full name, body and head 180 - 30 = 150 relative to our head.
    let (p, v) = see.players().next().unwrap();
    assert_eq!(
        *p,
        SeenPlayer {
            team: TeamName::new("Opp"),
            unum: Unum::new(1),
            goalie: false
        }
    );
    let (d, a) = polar_from_self(3.0, 12.0);
    assert_eq!(v.dist_m, Some(predicted_dist(d, 0.1)));
    assert_eq!(v.dist_m, Some(14.9));
    assert_eq!(v.dir_deg, a.round_ties_even());
    assert_eq!(
        v.facing,
        Some(SeenFacing {
            body_dir_deg: 150.0,
            head_dir_deg: 150.0
        })
    );
    assert_eq!(
        see.players().count(),
        1,
        "the teammate at (-45,-30) is behind"
    );

    // The bottom line: the sight ray (30 deg) meets y = 34 after 29 / sin(30 deg) = 58 m, at
    // s = 60 deg from the line's normal, reported as s - 90 = -30.
    let last = see.objects.last().unwrap();
    assert_eq!(last.name, ObjectName::Line(Line::Bottom));
    let s_rad = (90.0 - HEAD_DEG).to_radians();
    let along = (34.0 - SELF_Y) / s_rad.cos();
    assert_eq!(
        last.values,
        SeenValues::at(
            predicted_dist(along, 0.01),
            (s_rad.to_degrees() - 90.0).round_ties_even()
        )
    );
    assert_eq!(last.values, SeenValues::at(58.0, -30.0));
}

#[test]
fn v19_scene_matches_the_reference() {
    // 120 deg cone under synch_see; 25 objects.
    check_scene("verify_see_v19.txt", 8, 120.0, 25);
}

#[test]
fn v15_scene_matches_the_reference() {
    // 90 deg cone; 21 objects.
    check_scene("verify_see_v15.txt", 420, 90.0, 21);
}
