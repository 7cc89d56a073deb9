//! The script format: parsing, errors naming the line, golden CSV snapshots.

use touchline_sim::script::{fmt10, parse, ScriptError, ScriptNoise, CSV_HEADER};
use touchline_sim::{Command, RefereeMode, Side};

const SCRIPTS: &[&str] = &[
    "dash_turn",
    "kick_collision",
    "catch",
    "exhaustion",
    "referee_goal",
    "noise_on",
];

fn data(name: &str) -> String {
    let path = format!("{}/tests/data/scripts/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("reading {path}: {e}"))
}

#[test]
fn golden_csv_snapshots() {
    for name in SCRIPTS {
        let script = parse(&data(&format!("{name}.txt"))).unwrap();
        let csv = script.csv();
        if std::env::var_os("TOUCHLINE_BLESS").is_some() {
            // Regenerate the snapshots: TOUCHLINE_BLESS=1 cargo test -p touchline-sim --test sim
            let path = format!(
                "{}/tests/data/scripts/{name}.csv",
                env!("CARGO_MANIFEST_DIR")
            );
            std::fs::write(&path, &csv).unwrap();
            continue;
        }
        let expected = data(&format!("{name}.csv"));
        if csv != expected {
            let first = csv
                .lines()
                .zip(expected.lines())
                .position(|(a, b)| a != b)
                .unwrap_or(0);
            panic!(
                "{name}: CSV differs from the golden file at line {}:\n got      {}\n expected {}",
                first + 1,
                csv.lines().nth(first).unwrap_or(""),
                expected.lines().nth(first).unwrap_or("")
            );
        }
    }
}

#[test]
fn first_rows_match_hand_computed_values() {
    let csv = parse(&data("dash_turn.txt")).unwrap().csv();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], CSV_HEADER);
    assert_eq!(
        lines[1],
        "1,ball,10.0000000000,0.0000000000,0.0000000000,0.0000000000,,,"
    );
    // Dash 100 from rest: +0.6 m, 0.24 m/cycle, 8000 - 100 + 45.
    assert_eq!(
        lines[2],
        "1,l1,0.6000000000,0.0000000000,0.2400000000,0.0000000000,0.0000000000,0.0000000000,7945.0000000000"
    );
    // Then 0.6 + 0.84 = 1.44, 0.336; and 2.376, 0.3744.
    assert_eq!(
        lines[4],
        "2,l1,1.4400000000,0.0000000000,0.3360000000,0.0000000000,0.0000000000,0.0000000000,7890.0000000000"
    );
    assert_eq!(
        lines[6],
        "3,l1,2.3760000000,0.0000000000,0.3744000000,0.0000000000,0.0000000000,0.0000000000,7835.0000000000"
    );
    // turn 90 at |v| = 0.3744: 90 / 2.872 = 31.3370473538.
    assert!(lines[8].contains(",31.3370473538,0.0000000000,7880.0000000000"));
    // Cycle 5: + 90 / (1 + 5 * 0.14976) and the neck clamped to 90.
    let body5 = 90.0 / 2.872 + 90.0 / (1.0 + 5.0 * 0.14976);
    assert!(lines[10].contains(&format!(",{},90.0000000000,", fmt10(body5))));

    // The ball kicked 0.6 m ahead with 100: 2.7 * (1 - 0.25 * 0.215 / 0.7) = 2.4926785714.
    let csv = parse(&data("kick_collision.txt")).unwrap().csv();
    let row1 = csv.lines().nth(1).unwrap();
    let eff = 2.7 * (1.0 - 0.25 * 0.215 / 0.7);
    assert_eq!(
        row1,
        format!(
            "1,ball,{},0.0000000000,{},0.0000000000,,,",
            fmt10(-9.4 + eff),
            fmt10(eff * 0.94)
        )
    );
}

#[test]
fn csv_numbers_have_ten_decimals_and_no_negative_zero() {
    assert_eq!(fmt10(-0.0), "0.0000000000");
    assert_eq!(fmt10(-1e-12), "0.0000000000");
    assert_eq!(fmt10(-1e-10), "-0.0000000001");
    assert_eq!(fmt10(2.5), "2.5000000000");
    let csv = parse(&data("kick_collision.txt")).unwrap().csv();
    assert!(!csv.contains("-0.0000000000"));
    for line in csv.lines().skip(1) {
        for field in line.split(',').skip(2).filter(|f| !f.is_empty()) {
            let decimals = field.split('.').nth(1).map_or(0, str::len);
            assert_eq!(decimals, 10, "field {field} of {line}");
        }
    }
}

#[test]
fn parses_every_line_kind() {
    let s = parse(
        "noise on 42\nreferee on\ngoalie r 1\nplace ball 1.5 -2 0.5 0\nplace l 1 -10 0 0\n\
         place r 1 40 0 180 # trailing comment\n   # full-line comment\n\n\
         at 1 l 1 dash 80 45\nat 1 l 1 turn_neck -20\nat 2 r 1 catch 0\nat 3 r 1 move -47 -2\n\
         at 3 l 1 kick -80 -20.5\nrun 10\n",
    )
    .unwrap();
    assert_eq!(s.noise, ScriptNoise::On { seed: 42 });
    assert_eq!(s.referee, RefereeMode::On);
    assert_eq!(s.goalies.len(), 1);
    assert_eq!(s.goalies[0].side, Side::Right);
    assert_eq!(s.placements.len(), 2);
    assert_eq!(s.ball_vel.x, 0.5);
    assert_eq!(s.cycles, 10);
    assert_eq!(
        s.actions.iter().map(|a| a.command).collect::<Vec<_>>(),
        vec![
            Command::Dash {
                power: 80.0,
                dir_deg: 45.0
            },
            Command::TurnNeck { moment_deg: -20.0 },
            Command::Catch { dir_deg: 0.0 },
            Command::Move { x: -47.0, y: -2.0 },
            Command::Kick {
                power: -80.0,
                dir_deg: -20.5
            },
        ]
    );
}

#[track_caller]
fn check_error(text: &str, expected: &str) {
    let err = parse(text).unwrap_err();
    assert_eq!(err.to_string(), expected);
}

#[test]
fn invalid_lines_are_errors_naming_the_line() {
    check_error(
        "noise off\nplace l 1 0 0\nrun 5\n",
        "script line 2: expected `place SIDE UNUM X Y BODY_DEG`, got `place l 1 0 0`",
    );
    check_error(
        "noise off\nplace l 1 0 0 0\nat 1 l 1 dash fast\nrun 5\n",
        "script line 3: expected `at CYCLE SIDE UNUM COMMAND` with COMMAND one of `dash POWER [DIR]`, `turn MOMENT`, `turn_neck MOMENT`, `kick POWER DIR`, `catch DIR`, `move X Y`, `tackle DIR`, `change_view WIDTH [QUALITY]`, `change_focus DIST DIR`, `pointto DIST DIR`, `pointto off`, got `at 1 l 1 dash fast`",
    );
    check_error(
        "noise maybe\nrun 1\n",
        "script line 1: expected `noise off` or `noise on SEED`, got `noise maybe`",
    );
    check_error(
        "place x 1 0 0 0\nrun 1\n",
        "script line 1: expected `place SIDE UNUM X Y BODY_DEG`, got `place x 1 0 0 0`",
    );
    check_error(
        "place l 12 0 0 0\nrun 1\n",
        "script line 1: expected `place SIDE UNUM X Y BODY_DEG`, got `place l 12 0 0 0`",
    );
    check_error(
        "place ball 1e3 0\nrun 1\n",
        "script line 1: expected `place ball X Y [VX VY]`, got `place ball 1e3 0`",
    );
    check_error(
        "place ball 1 0 2\nrun 1\n",
        "script line 1: expected `place ball X Y [VX VY]`, got `place ball 1 0 2`",
    );
    check_error(
        "jump l 1\n",
        "script line 1: expected `noise`, `referee`, `goalie`, `place`, `at` or `run`, got `jump l 1`",
    );
    check_error(
        "place l 1 0 0 0\n",
        "script: expected one `run CYCLES` line, found none",
    );
    check_error(
        "run 5\nrun 6\n",
        "script line 2: a second `run` line (the first is line 1)",
    );
    check_error(
        "run 0\n",
        "script line 1: expected `run CYCLES`, got `run 0`",
    );
    check_error(
        "place l 1 0 0 0\nplace l 3 0 0 0\nrun 5\n",
        "script line 2: player l3 is placed but l2 is not (unums of a side are 1..n without gaps)",
    );
    check_error(
        "place r 1 0 0 0\nrun 5\n",
        "script line 1: player r1 needs at least one left player (the left team connects first)",
    );
    check_error(
        "place l 1 0 0 0\nat 3 l 2 dash 100\nrun 5\n",
        "script line 2: player l2 is not placed (expected a `place l 2 X Y BODY_DEG` line)",
    );
    check_error(
        "place l 1 0 0 0\nat 6 l 1 dash 100\nrun 5\n",
        "script line 2: cycle 6 is after the last cycle 5 of `run`",
    );
    check_error(
        "place l 1 0 0 0\nat 0 l 1 dash 100\nrun 5\n",
        "script line 2: commands start at cycle 1 (cycle 0 is the placement)",
    );
    check_error(
        "place l 1 0 0 0\nplace l 1 1 1 0\nrun 5\n",
        "script line 2: player l1 is already placed on line 1",
    );
    let err = parse("place l 1 0 0 0\nat 1 l 1 turn\nrun 1\n").unwrap_err();
    assert!(matches!(err, ScriptError::Syntax { line: 2, .. }));
}

mod properties {
    use proptest::prelude::*;
    use touchline_sim::script::parse;

    fn token() -> impl Strategy<Value = String> {
        prop_oneof![
            Just("noise".to_string()),
            Just("off".to_string()),
            Just("on".to_string()),
            Just("place".to_string()),
            Just("ball".to_string()),
            Just("at".to_string()),
            Just("run".to_string()),
            Just("goalie".to_string()),
            Just("referee".to_string()),
            Just("l".to_string()),
            Just("r".to_string()),
            Just("dash".to_string()),
            Just("kick".to_string()),
            Just("#".to_string()),
            "-?[0-9]{1,3}(\\.[0-9]{1,2})?",
            "[ -~]{0,6}",
        ]
    }

    fn line() -> impl Strategy<Value = String> {
        proptest::collection::vec(token(), 0..7).prop_map(|t| t.join(" "))
    }

    proptest! {
        #[test]
        fn parse_never_panics_and_names_the_problem(lines in proptest::collection::vec(line(), 0..12)) {
            let text = lines.join("\n");
            if let Err(e) = parse(&text) {
                prop_assert!(e.to_string().starts_with("script"));
            }
        }

        #[test]
        fn generated_scripts_parse(
            n_left in 1u8..=11,
            n_right in 0u8..=11,
            cycles in 1u32..500,
            dashes in proptest::collection::vec((1u32..500, -100.0f64..100.0, -200.0f64..200.0), 0..20),
        ) {
            let mut text = String::from("noise off\nplace ball 0 0\n");
            for u in 1..=n_left {
                text.push_str(&format!("place l {u} -{u} 0 0\n"));
            }
            for u in 1..=n_right {
                text.push_str(&format!("place r {u} {u} 5 180\n"));
            }
            for (c, p, d) in &dashes {
                let c = 1 + (c - 1) % cycles;
                text.push_str(&format!("at {c} l 1 dash {p:.3} {d:.2}\n"));
            }
            text.push_str(&format!("run {cycles}\n"));
            let s = parse(&text).unwrap();
            prop_assert_eq!(s.placements.len(), usize::from(n_left + n_right));
            prop_assert_eq!(s.actions.len(), dashes.len());
            prop_assert_eq!(s.cycles, cycles);
        }
    }
}
