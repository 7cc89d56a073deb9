//! Table 2 attributes computed from the captured `verify_see_v19.txt` / `verify_see_v15.txt`
//! scenes, against values worked out by hand from the scene description.

use touchline_agent::geometry::Side;
use touchline_agent::sense::BodySense;
use touchline_agent::wire::parse_see;
use touchline_agent::world::{WorldConfig, WorldModel};

fn see_line(file: &str) -> String {
    let path = format!("{}/tests/data/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    text.lines()
        .find(|l| l.starts_with("(see"))
        .unwrap()
        .to_string()
}

/// The scene: player Verif 1 (left side) at (-10, 5) server frame, body 30, neck 0; ball at
/// (0, 8); opponent Opp 1 at (3, 12). In the attack frame (left side: y and angles flip sign)
/// the player is at (-10, -5) facing -30 degrees; the ball is seen at server dir -13 (to the
/// right of... no: server negative = to the left), so Angle_Ball = +13.
fn check_scene(file: &str) {
    let sight = parse_see(&see_line(file)).unwrap();
    let mut w = WorldModel::new(WorldConfig::new(Side::Left, "Verif"));
    let body = BodySense {
        time: sight.time,
        ..BodySense::default()
    };
    w.update(&body, Some(&sight));
    let p = w.percept();
    let a = p.attributes;
    assert!(p.localised && p.saw_this_cycle);
    // Pose from the landmarks: quantisation keeps it within a few centimetres here.
    eprintln!(
        "{file}: pos err {:.3} {:.3} angle {:.3}",
        a.x_m + 10.0,
        a.y_m + 5.0,
        a.angle_deg + 30.0
    );
    assert!((a.x_m - -10.0).abs() < 0.2, "X = {}", a.x_m);
    assert!((a.y_m - -5.0).abs() < 0.2, "Y = {}", a.y_m);
    assert!((a.angle_deg - -30.0).abs() < 0.5, "Angle = {}", a.angle_deg);
    // Raw relative values, sign flipped into the counter-clockwise sense.
    assert_eq!(a.distance_ball_m, 10.0);
    assert_eq!(a.angle_ball_deg, 13.0);
    assert_eq!(a.valid_ball, 1.0);
    assert_eq!(
        (
            a.distance_opposite1_m,
            a.angle_opposite1_deg,
            a.valid_opposite1
        ),
        (14.9, 2.0, 1.0)
    );
    assert_eq!(
        (
            a.distance_opposite2_m,
            a.angle_opposite2_deg,
            a.valid_opposite2
        ),
        (0.0, 0.0, 0.0)
    );
    assert_eq!(
        (
            a.angle_opponent_goal_deg,
            a.distance_opponent_goal_m,
            a.valid_opponent_goal
        ),
        (35.0, 62.8, 1.0)
    );
    eprintln!("{file}: {a:?}");
}

#[test]
fn attributes_of_the_v19_scene() {
    check_scene("verify_see_v19.txt");
}

#[test]
fn attributes_of_the_v15_scene() {
    check_scene("verify_see_v15.txt");
}
