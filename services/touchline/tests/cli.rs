//! The `touchline` binary as people script it: exact output lines of the main commands, and
//! bad input that must name the input and the problem. (Being an integration test of this
//! package, it also makes `cargo test --workspace` build `target/<profile>/touchline`, which
//! the daemon's end-to-end tests in `tests/` start as a child process.)
#![allow(clippy::unwrap_used)]

use std::path::Path;
use std::process::{Command, Output};

fn touchline(args: &[&str]) -> Output {
    touchline_in(Path::new("."), args)
}

/// `touchline` run from `dir`, so that relative paths in its arguments are recorded as given.
fn touchline_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_touchline"))
        .args(args)
        .current_dir(dir)
        .env_remove("TOUCHLINE_DATA_DIR")
        .output()
        .unwrap()
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The command fails with exit code 1 and its error line contains every `needle`.
fn check_fails_saying(out: &Output, needles: &[&str]) {
    assert_eq!(out.status.code(), Some(1), "stderr: {}", stderr(out));
    let err = stderr(out);
    for needle in needles {
        assert!(err.contains(needle), "{needle:?} not in stderr: {err}");
    }
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn check_sim_episode_is_seeded_and_repeatable() {
    let first = touchline(&["sim", "episode", "--seed", "1"]);
    assert!(first.status.success(), "stderr: {}", stderr(&first));
    let again = touchline(&["sim", "episode", "--seed", "1"]);
    assert_eq!(stdout(&first), stdout(&again));
    let text = stdout(&first);
    assert_eq!(text.lines().next(), Some("seed       1"), "{text}");
    assert!(text.contains("play_mode  goal_l"), "{text}");
    let other = touchline(&["sim", "episode", "--seed", "2"]);
    assert_ne!(stdout(&first), stdout(&other));
}

#[test]
fn check_a_reader_closing_stdout_early_ends_it_quietly() {
    use std::io::{BufRead, BufReader};
    let dir = tempfile::tempdir().unwrap();
    // 3,000 cycles of CSV (~600 KB): far more than a pipe holds, so the writer meets the
    // closed pipe after the reader leaves.
    let script = write(
        dir.path(),
        "long.script",
        "place ball 10 10\nplace l 1 0 0 0\nrun 3000\n",
    );
    let mut child = Command::new(env!("CARGO_BIN_EXE_touchline"))
        .args(["sim", "script", &script])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert!(first.starts_with("cycle,object,"), "{first}");
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(141), "stderr: {}", stderr(&out));
    assert!(!stderr(&out).contains("panicked"), "{}", stderr(&out));
}

#[test]
fn check_sim_script_prints_the_csv_and_rejects_a_bad_line() {
    let dir = tempfile::tempdir().unwrap();
    let good = write(
        dir.path(),
        "dash.script",
        "noise off\nplace ball 10 10\nplace l 1 0 0 0\nat 1 l 1 dash 100\nrun 2\n",
    );
    let out = touchline(&["sim", "script", &good]);
    assert!(out.status.success(), "stderr: {}", stderr(&out));
    let text = stdout(&out);
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("cycle,object,x,y,vx,vy,body_deg,neck_deg,stamina")
    );
    // A dash 100 from rest: acceleration 100 x dash_power_rate 0.006 = 0.6 m/cycle moves the
    // player 0.6 m, then the speed decays by player_decay 0.4 to 0.24; the next cycle 0.096.
    let l1: Vec<&str> = text.lines().filter(|l| l.contains(",l1,")).collect();
    assert_eq!(
        l1,
        [
            "1,l1,0.6000000000,0.0000000000,0.2400000000,0.0000000000,0.0000000000,0.0000000000,7945.0000000000",
            "2,l1,0.8400000000,0.0000000000,0.0960000000,0.0000000000,0.0000000000,0.0000000000,7990.0000000000",
        ],
        "{text}"
    );

    let bad = write(
        dir.path(),
        "bad.script",
        "noise off\nplace l 1 0 0 0\nat 1 l 1 dash lots\nrun 2\n",
    );
    let out = touchline(&["sim", "script", &bad]);
    check_fails_saying(&out, &["bad.script", "line 3"]);
    assert!(stdout(&out).is_empty(), "nothing is simulated");
}

#[test]
fn check_train_names_the_line_of_a_bad_arff() {
    let dir = tempfile::tempdir().unwrap();
    let arff = write(
        dir.path(),
        "bad.arff",
        "@relation r\n@attribute x numeric\n@attribute class {a,b}\n@data\n1,a\nnope,b\n",
    );
    let out = touchline(&["train", "--arff", &arff, "--no-cv"]);
    check_fails_saying(&out, &["bad.arff", "line 6"]);
}

#[test]
fn check_unbounded_inputs_are_refused_naming_the_input() {
    let dir = tempfile::tempdir().unwrap();
    // An endless file is read only up to the cap, then refused with its name and the limit.
    let out = touchline(&["run", "find-ball", "--policy", "rules:/dev/zero"]);
    check_fails_saying(&out, &["rule set /dev/zero", "larger than 64 MiB"]);
    // Thousands of threads: clap refuses the value (exit 2) and says the range.
    let arff = write(
        dir.path(),
        "ok.arff",
        "@relation r\n@attribute x numeric\n@attribute class {a,b}\n@data\n1,a\n2,b\n",
    );
    let out = touchline(&["train", "--arff", &arff, "--threads", "5000", "--no-cv"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("1..=64"), "{}", stderr(&out));
    // Weights that would poison PART's counts, and a data set with nothing in it.
    for (weight, name) in [("NaN", "nan.arff"), ("-1", "neg.arff")] {
        let arff = write(
            dir.path(),
            name,
            &format!("@relation r\n@attribute x numeric\n@attribute class {{a,b}}\n@data\n1,a,{{{weight}}}\n"),
        );
        let out = touchline(&["train", "--arff", &arff, "--no-cv"]);
        check_fails_saying(&out, &[name, "line 5", "instance weight", weight]);
    }
    let empty = write(
        dir.path(),
        "empty.arff",
        "@relation r\n@attribute x numeric\n@attribute class {a,b}\n@data\n",
    );
    let out = touchline(&["train", "--arff", &empty, "--no-cv"]);
    check_fails_saying(&out, &["empty.arff", "no instances"]);
}

#[test]
fn check_an_error_says_its_cause_once() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let out = touchline(&[
        "dataset",
        "import",
        "/nonexistent/traces.arff",
        "--data-dir",
        &data.to_string_lossy(),
    ]);
    check_fails_saying(&out, &["/nonexistent/traces.arff", "os error 2"]);
    assert_eq!(
        stderr(&out).matches("os error 2").count(),
        1,
        "{}",
        stderr(&out)
    );
}

#[test]
fn check_serve_refuses_a_public_bind_without_a_token() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let out = touchline(&[
        "serve",
        "--bind",
        "0.0.0.0:0",
        "--data-dir",
        &data.to_string_lossy(),
    ]);
    check_fails_saying(&out, &["--token-file"]);
}

#[test]
fn check_serve_refuses_a_data_dir_it_cannot_serve_before_saying_it_listens() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("not-a-dir");
    std::fs::write(&file, "x").unwrap();
    let out = touchline(&[
        "serve",
        "--bind",
        "127.0.0.1:0",
        "--data-dir",
        &file.to_string_lossy(),
    ]);
    assert_ne!(out.status.code(), Some(0));
    assert!(
        !stdout(&out).contains("listening"),
        "announced before failing: {}",
        stdout(&out)
    );
    assert!(stderr(&out).contains("not-a-dir"), "{}", stderr(&out));
}

/// A catalogue the daemon's user can read but not write (the tests run as root, for whom no
/// file is read-only: the daemon runs here as `nobody`, through `setpriv`): refused before it
/// says it listens, naming the file (it used to serve, `/health` `ok`, every write a 500).
#[test]
fn check_serve_refuses_a_catalogue_it_can_read_but_not_write() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let made = touchline(&[
        "sessions",
        "record-synthetic",
        "--cycles",
        "20",
        "--data-dir",
        &data.to_string_lossy(),
    ]);
    assert!(made.status.success(), "stderr: {}", stderr(&made));
    let mode =
        |p: &Path, m: u32| std::fs::set_permissions(p, std::fs::Permissions::from_mode(m)).unwrap();
    for d in [dir.path(), data.as_path(), data.join("mcap").as_path()] {
        mode(d, 0o777);
    }
    let catalogue = data.join("touchline.sqlite");
    mode(&catalogue, 0o644);
    for side in ["-wal", "-shm"] {
        let _ = std::fs::remove_file(data.join(format!("touchline.sqlite{side}")));
    }
    let out = Command::new("setpriv")
        .args(["--reuid=65534", "--regid=65534", "--clear-groups"])
        .arg(env!("CARGO_BIN_EXE_touchline"))
        .args(["serve", "--bind", "127.0.0.1:0", "--data-dir"])
        .arg(&data)
        .env_remove("TOUCHLINE_DATA_DIR")
        .output()
        .expect("setpriv (util-linux) to run the daemon as another user");
    assert_eq!(out.status.code(), Some(1), "stderr: {}", stderr(&out));
    assert!(
        !stdout(&out).contains("listening"),
        "announced before failing: {}",
        stdout(&out)
    );
    // Refused at the first write it tries: the writability probe, or the migrations when the
    // last writer's WAL had not been checkpointed into the file yet.
    let err = stderr(&out);
    assert!(
        err.contains(&catalogue.display().to_string()) && err.contains("readonly database"),
        "{err}"
    );
}

#[test]
fn check_sessions_of_an_empty_store_and_an_unknown_id() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let data = data.to_string_lossy();
    let out = touchline(&["sessions", "--data-dir", &data, "list", "--format", "json"]);
    assert!(out.status.success(), "stderr: {}", stderr(&out));
    assert_eq!(stdout(&out).trim(), "[]");
    let out = touchline(&["sessions", "--data-dir", &data, "show", "999"]);
    check_fails_saying(&out, &["999"]);
}

#[test]
fn check_data_dir_is_taken_before_or_after_any_subcommand() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let data = data.to_string_lossy();
    // Given before the subcommand, to a command that records.
    let out = touchline(&[
        "--data-dir",
        &data,
        "run",
        "find-ball",
        "--policy",
        "demonstrator",
        "--episodes",
        "1",
        "--seed",
        "3",
        "--record",
    ]);
    assert!(out.status.success(), "stderr: {}", stderr(&out));
    let count = |args: &[&str]| -> usize {
        let out = touchline(args);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
        let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
        v.as_array().unwrap().len()
    };
    let json = ["--format", "json"];
    let before = ["--data-dir", &data, "sessions", "list", json[0], json[1]];
    let middle = ["sessions", "--data-dir", &data, "list", json[0], json[1]];
    let after = ["sessions", "list", "--data-dir", &data, json[0], json[1]];
    for args in [&before[..], &middle[..], &after[..]] {
        assert_eq!(count(args), 1, "{args:?}");
    }
    // The same for `flaws` (a flag between `flaws` and its subcommand too): session 1's flaws
    // are listed from the data directory that holds it, whatever the flag's position.
    for args in [
        vec!["--data-dir", &*data, "flaws", "list", "--session", "1"],
        vec!["flaws", "--data-dir", &*data, "list", "--session", "1"],
        vec!["flaws", "list", "--session", "1", "--data-dir", &*data],
    ] {
        let out = touchline(&args);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    }
    // A data directory elsewhere is a different (empty) store: the flag is not ignored.
    let other = dir.path().join("other");
    let other = other.to_string_lossy();
    assert_eq!(
        count(&["sessions", "list", "--data-dir", &other, json[0], json[1]]),
        0
    );
    // The flag after the subcommand wins over the one before it.
    assert_eq!(
        count(&[
            "--data-dir",
            &other,
            "sessions",
            "list",
            "--data-dir",
            &data,
            json[0],
            json[1]
        ]),
        1
    );
}

#[test]
fn check_run_prints_episodes_and_records_each_as_a_session() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let data = data.to_string_lossy();
    let args = [
        "run",
        "find-ball",
        "--policy",
        "demonstrator",
        "--episodes",
        "2",
        "--seed",
        "3",
    ];
    let plain = touchline(&args);
    assert!(plain.status.success(), "stderr: {}", stderr(&plain));
    let plain_text = stdout(&plain);
    let last = plain_text.lines().last().unwrap();
    assert!(
        last.starts_with("total: episodes=2 cycles="),
        "{plain_text}"
    );

    let mut recorded_args = args.to_vec();
    recorded_args.extend(["--record", "--data-dir", &data]);
    let recorded = touchline(&recorded_args);
    assert!(recorded.status.success(), "stderr: {}", stderr(&recorded));
    let recorded_text = stdout(&recorded);
    // The same seeds play the same episodes, recorded or not.
    let episode_lines = |t: &str| -> Vec<String> {
        t.lines()
            .filter(|l| l.starts_with("episode "))
            .map(|l| l.split(" session=").next().unwrap().to_string())
            .collect()
    };
    assert_eq!(episode_lines(&plain_text), episode_lines(&recorded_text));
    assert_eq!(episode_lines(&plain_text).len(), 2);

    let list = touchline(&["sessions", "--data-dir", &data, "list", "--format", "json"]);
    assert!(list.status.success(), "stderr: {}", stderr(&list));
    let sessions: serde_json::Value = serde_json::from_str(&stdout(&list)).unwrap();
    let sessions = sessions.as_array().unwrap();
    assert_eq!(sessions.len(), 2, "{sessions:?}");
    for s in sessions {
        // The demonstrator's sessions are synthetic demonstrations, never `agent` or `human`.
        assert_eq!(s["kind"], "synthetic", "{s}");
        assert_eq!(s["status"], "complete", "{s}");
        assert_eq!(s["scenario"], "find-ball", "{s}");
    }
}

#[test]
fn check_train_prints_weka_text_then_the_cv_lines() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../learner/tests/data");
    let arff = data.join("arff/iris.arff");
    let golden = std::fs::read_to_string(data.join("golden/iris.default.rules.txt")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let saved = dir.path().join("iris.rules.txt");
    let out = touchline(&[
        "train",
        "--arff",
        &arff.to_string_lossy(),
        "--out",
        &saved.to_string_lossy(),
    ]);
    assert!(out.status.success(), "stderr: {}", stderr(&out));
    let text = stdout(&out);
    // Weka 3.6.14's PART toString, byte for byte, then the cross-validation.
    assert!(text.starts_with(golden.trim_end()), "{text}");
    assert!(text.contains("\ncv_accuracy=94.0000\n"), "{text}");
    assert!(text.contains(" 49  1  0 |  a = Iris-setosa"), "{text}");
    assert!(text.contains("  0  5 45 |  c = Iris-virginica"), "{text}");
    assert_eq!(std::fs::read_to_string(&saved).unwrap(), golden);
}

#[test]
fn check_a_match_exports_as_an_rcssserver_game_log() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let data = data.to_string_lossy();
    let run = touchline(&[
        "run",
        "match",
        "--seed",
        "3",
        "--record",
        "--quiet",
        "--data-dir",
        &data,
    ]);
    assert!(run.status.success(), "stderr: {}", stderr(&run));
    let line = stdout(&run);
    let episode = line.lines().find(|l| l.starts_with("episode 1 ")).unwrap();
    let goals = |key: &str| -> u32 {
        episode
            .split_whitespace()
            .find_map(|w| w.strip_prefix(key))
            .unwrap()
            .parse()
            .unwrap()
    };
    let cycles: usize = goals("cycles=") as usize;
    let rcg = dir.path().join("s1.rcg");
    let rcg_s = rcg.to_string_lossy();
    let out = touchline(&[
        "sessions",
        "export",
        "1",
        "--format",
        "rcg",
        "-o",
        &rcg_s,
        "--data-dir",
        &data,
    ]);
    assert!(out.status.success(), "stderr: {}", stderr(&out));
    assert!(
        stdout(&out).starts_with(&format!(
            "exported session 1 to {rcg_s} as an rcssserver game log ({cycles} cycles, "
        )),
        "{}",
        stdout(&out)
    );
    let text = std::fs::read_to_string(&rcg).unwrap();
    let lines = touchline_protocol::parse_rcg(&text).unwrap();
    use touchline_protocol::RcgLine;
    assert_eq!(lines[0], RcgLine::Header(6));
    // The header as rcssserver 19 writes it: server_param, player_param, 18 player types.
    let params = lines
        .iter()
        .filter(|l| matches!(l, RcgLine::Params(_)))
        .count();
    assert_eq!(params, 20);
    let shows: Vec<_> = lines
        .iter()
        .filter_map(|l| match l {
            RcgLine::Show(s) => Some(s),
            _ => None,
        })
        .collect();
    assert_eq!(shows.len(), cycles);
    for s in &shows {
        assert_eq!(s.players.len(), 22, "cycle {}", s.time);
    }
    // The striker and the zone team's four are in the game, the goalie flagged; the other
    // 17 are parked off the pitch as rcssserver parks them.
    let in_game = shows[0].players.iter().filter(|p| p.state != 0).count();
    assert_eq!(in_game, 5);
    let goalie = shows[0]
        .players
        .iter()
        .find(|p| p.state & touchline_protocol::STATE_GOALIE != 0)
        .unwrap();
    assert_eq!(
        (goalie.side, goalie.unum),
        (touchline_protocol::Side::Right, 1)
    );
    // The score, ended at full time, and the striker's commands counted.
    let Some(RcgLine::Team {
        left,
        right,
        score_left,
        score_right,
        ..
    }) = lines.last()
    else {
        panic!("the log ends with its team line");
    };
    assert_eq!((left.as_str(), right.as_str()), ("Touchline", "Opponents"));
    assert_eq!(
        (*score_left, *score_right),
        (goals("goals_for="), goals("goals_against="))
    );
    assert!(lines
        .iter()
        .any(|l| matches!(l, RcgLine::PlayMode { mode, .. } if mode == "time_over")));
    let striker = shows.last().unwrap().players[0];
    let commands: u32 = striker.counts.iter().sum();
    assert!(commands > 1000, "{:?}", striker.counts);
    assert!(striker.counts[0] > 0 && striker.counts[1] > 0 && striker.counts[2] > 0);
    // Imported back with `--player all`: one session per player in the game (the striker and
    // the zone team's four), each with the match's ground truth and score.
    let out = touchline(&[
        "sessions",
        "import",
        &rcg_s,
        "--player",
        "all",
        "--data-dir",
        &data,
    ]);
    assert!(out.status.success(), "stderr: {}", stderr(&out));
    let players: Vec<String> = stdout(&out)
        .lines()
        .map(|l| {
            l.split(" commands of ")
                .nth(1)
                .unwrap()
                .split(',')
                .next()
                .unwrap()
                .to_string()
        })
        .collect();
    assert_eq!(players, ["l:1", "r:1", "r:2", "r:3", "r:4"]);
    let score = format!("score {}-{})", goals("goals_for="), goals("goals_against="));
    assert!(
        stdout(&out).lines().next().unwrap().ends_with(&score),
        "{}",
        stdout(&out)
    );
    // An unknown session is refused, naming it.
    let bad = touchline(&[
        "sessions",
        "export",
        "7",
        "--format",
        "rcg",
        "-o",
        &rcg_s,
        "--data-dir",
        &data,
    ]);
    check_fails_saying(&bad, &["7"]);
}

/// A child process killed when the test lets go of it, pass or fail.
struct Killed(std::process::Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// `touchline sim serve ARGS` running, and the line it starts with (`serving the embedded
/// simulator: players ADDR trainer ADDR ...`).
fn spawn_sim_serve(args: &[&str]) -> (Killed, String) {
    use std::io::{BufRead, BufReader};
    let mut child = Killed(
        Command::new(env!("CARGO_BIN_EXE_touchline"))
            .args(["sim", "serve"])
            .args(args)
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let mut line = String::new();
    BufReader::new(child.0.stderr.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    (child, line)
}

/// The word after `key` in `line` (an address in sim serve's first line).
fn word_after(line: &str, key: &str) -> String {
    line.split_whitespace()
        .skip_while(|w| *w != key)
        .nth(1)
        .unwrap()
        .to_string()
}

#[test]
fn check_sim_serve_takes_rcssservers_options_and_tells_its_clients() {
    let (_child, line) = spawn_sim_serve(&[
        "server::port=0",
        "server::coach_port=0",
        "server::synch_mode=true",
        "server::half_time=30",
        "server::game_logging=false",
        "player::pt_max=1",
    ]);
    assert!(line.contains("(synch mode)"), "{line}");
    let player = word_after(&line, "players");
    let sock = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    sock.set_read_timeout(Some(std::time::Duration::from_secs(10)))
        .unwrap();
    sock.send_to(b"(init Script (version 19))\0", &player)
        .unwrap();
    let mut got = Vec::new();
    let mut buf = [0u8; 16384];
    while got.len() < 3 {
        let (n, _) = sock.recv_from(&mut buf).unwrap();
        got.push(
            String::from_utf8_lossy(&buf[..n])
                .trim_end_matches('\0')
                .to_string(),
        );
    }
    assert!(got[0].starts_with("(init l 1 "), "{}", got[0]);
    assert!(got[1].starts_with("(server_param "), "{}", got[1]);
    for expected in ["(half_time 30)", "(synch_mode 1)", "(game_logging 0)"] {
        assert!(got[1].contains(expected), "{expected} not in {}", got[1]);
    }
    assert!(got[2].contains("(pt_max 1)"), "{}", got[2]);
    // An option rcssserver does not have stops it before anything listens.
    let bad = touchline(&["sim", "serve", "server::colour=3"]);
    check_fails_saying(&bad, &["server::colour=3", "no server parameter `colour`"]);
    let bad = touchline(&["sim", "serve", "server::pen_coach_moves_players=false"]);
    check_fails_saying(&bad, &["does not model server::pen_coach_moves_players"]);
}

/// rcssserver 19's own log of a short game and its text log (the reference run, kept in the
/// protocol crate's test data).
fn reference_game(ext: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../protocol/tests/data/v19")
        .join(format!("demo_game.{ext}"))
        .to_string_lossy()
        .into_owned()
}

#[test]
fn check_a_real_game_log_imports_and_exports_to_rcg_and_rrd() {
    use touchline_protocol::{parse_rcg, RcgLine};
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let data = data.to_string_lossy();
    let (rcg, rcl) = (reference_game("rcg"), reference_game("rcl"));
    let out = touchline(&[
        "sessions",
        "import",
        &rcg,
        "--rcl",
        &rcl,
        "--data-dir",
        &data,
    ]);
    assert!(out.status.success(), "stderr: {}", stderr(&out));
    assert_eq!(
        stdout(&out).trim(),
        format!("imported {rcg} as session 1 (kind imported, TestTeam vs null, 218 cycles, 289 commands of l:1, score 0-0)")
    );
    let list = touchline(&[
        "sessions",
        "list",
        "--kind",
        "imported",
        "--format",
        "json",
        "--data-dir",
        &data,
    ]);
    let rows: serde_json::Value = serde_json::from_str(&stdout(&list)).unwrap();
    assert_eq!(rows[0]["kind"], "imported", "{rows}");
    assert_eq!(rows[0]["cycles"], 218, "{rows}");
    // Exported back as a game log, every show holds the original's ball and players.
    let back = dir.path().join("back.rcg");
    let back_s = back.to_string_lossy();
    let out = touchline(&[
        "sessions",
        "export",
        "1",
        "--format",
        "rcg",
        "-o",
        &back_s,
        "--data-dir",
        &data,
    ]);
    assert!(out.status.success(), "stderr: {}", stderr(&out));
    let shows = |text: &str| -> Vec<touchline_protocol::RcgShow> {
        parse_rcg(text)
            .unwrap()
            .into_iter()
            .filter_map(|l| match l {
                RcgLine::Show(s) => Some(s),
                _ => None,
            })
            .collect()
    };
    let back_text = std::fs::read_to_string(&back).unwrap();
    let teams = parse_rcg(&back_text)
        .unwrap()
        .into_iter()
        .rev()
        .find_map(|l| match l {
            RcgLine::Team { left, right, .. } => Some((left, right)),
            _ => None,
        });
    assert_eq!(teams, Some(("TestTeam".to_string(), "null".to_string())));
    let original = shows(&std::fs::read_to_string(&rcg).unwrap());
    let exported = shows(&std::fs::read_to_string(&back).unwrap());
    assert_eq!(original.len(), exported.len());
    for (a, b) in original.iter().zip(&exported) {
        assert_eq!(a.ball, b.ball);
        for (p, q) in a.players.iter().zip(&b.players) {
            assert_eq!(
                (p.side, p.unum, p.state != 0),
                (q.side, q.unum, q.state != 0)
            );
            if p.state != 0 {
                assert_eq!(
                    (p.x_m, p.y_m, p.body_deg, p.stamina),
                    (q.x_m, q.y_m, q.body_deg, q.stamina)
                );
            }
        }
    }
    // The player's commands from the .rcl give the server's own counts, which the original
    // log carries, at its last cycle in the game: every dash and turn; one kick more (the
    // server counts a kick only when the ball was kickable).
    let last = original
        .iter()
        .rposition(|s| s.players[0].state != 0)
        .unwrap();
    let (a, b) = (
        original[last].players[0].counts,
        exported[last].players[0].counts,
    );
    assert_eq!((a[1], a[2]), (b[1], b[2]), "original {a:?}, imported {b:?}");
    assert_eq!((a[0], b[0]), (1, 2), "original {a:?}, imported {b:?}");
    // The stuck-loop detectors run over it, and it becomes a recording rerun verifies.
    let out = touchline(&["flaws", "rescan", "--session", "1", "--data-dir", &data]);
    assert!(out.status.success(), "stderr: {}", stderr(&out));
    let rrd = dir.path().join("s1.rrd");
    let rrd_s = rrd.to_string_lossy();
    let out = touchline(&["export-rrd", "1", "--output", &rrd_s, "--data-dir", &data]);
    assert!(out.status.success(), "stderr: {}", stderr(&out));
    let verify = Command::new("rerun")
        .args(["rrd", "verify", &rrd_s])
        .output()
        .expect("`rerun` on PATH (the README's test command installs it)");
    assert!(
        verify.status.success(),
        "{}",
        String::from_utf8_lossy(&verify.stderr)
    );
    // Damaged input is refused naming the file and the line; nothing is stored.
    let cut = dir.path().join("cut.rcg");
    let text = std::fs::read_to_string(&rcg).unwrap();
    std::fs::write(&cut, &text[..text.len() / 2]).unwrap();
    let cut_s = cut.to_string_lossy();
    let out = touchline(&["sessions", "import", &cut_s, "--data-dir", &data]);
    check_fails_saying(&out, &[&format!("importing {cut_s}"), "rcg line "]);
    let out = touchline(&[
        "sessions",
        "import",
        &rcg,
        "--player",
        "x:3",
        "--data-dir",
        &data,
    ]);
    check_fails_saying(&out, &["--player `x:3`", "SIDE:UNUM"]);
    let list = touchline(&["sessions", "list", "--format", "json", "--data-dir", &data]);
    let rows: serde_json::Value = serde_json::from_str(&stdout(&list)).unwrap();
    assert_eq!(rows.as_array().unwrap().len(), 1, "{rows}");
}

#[test]
fn check_agent_record_over_udp_runs_the_flaw_detectors() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let data = data.to_string_lossy();
    // A rule set that kicks whatever happens: at a ball out of reach, the paper's kicking
    // forever.
    let rules = write(
        dir.path(),
        "kick.txt",
        "PART decision list\n------------------\n\n: kick60 (3.0)\n\nNumber of Rules  : \t1\n",
    );
    let (_server, line) = spawn_sim_serve(&["--synch", "server::port=0", "server::coach_port=0"]);
    let (players, trainer) = (word_after(&line, "players"), word_after(&line, "trainer"));
    let out = touchline(&[
        "agent",
        "--server",
        &players,
        "--trainer",
        &trainer,
        "--policy",
        &format!("rules:{rules}"),
        "--scenario",
        "find-ball",
        "--episode-cycles",
        "150",
        "--cycles",
        "150",
        "--record",
        "--data-dir",
        &data,
    ]);
    assert!(out.status.success(), "stderr: {}", stderr(&out));
    let text = stdout(&out);
    let id = text
        .lines()
        .find_map(|l| l.strip_prefix("recorded session "))
        .unwrap()
        .to_string();
    assert!(
        text.contains(&format!("flaws session={id} count=")),
        "{text}"
    );
    let flaws = touchline(&["flaws", "list", "--session", &id, "--data-dir", &data]);
    let list: serde_json::Value = serde_json::from_str(&stdout(&flaws)).unwrap();
    // Without ground truth the kicks at nothing are judged by their effect on the percept:
    // a `no-effect` loop over the whole episode, blamed on the one rule.
    let f = &list[0];
    assert_eq!(f["kind"], "no-effect", "{list}");
    assert_eq!(
        (f["first_cycle"].as_u64(), f["last_cycle"].as_u64()),
        (Some(1), Some(150)),
        "{list}"
    );
    assert_eq!(f["rules"][0]["rule_index"], 0, "{list}");
    assert!(
        text.contains(&format!("flaws session={id} count=1")),
        "{text}"
    );
}

/// `sim serve --record`: two clients of two teams play a short game in auto mode; when the
/// server ends it, the game is one session of every player's ground truth, the first left
/// player's commands as its actions and the other client's as `command` events, with the
/// game and text logs kept.
#[test]
fn check_sim_serve_records_the_game_as_a_session_when_it_ends() {
    use std::io::{BufRead, BufReader};
    let data = tempfile::tempdir().unwrap();
    let data_dir = data.path().to_string_lossy().into_owned();
    let mut child = Command::new(env!("CARGO_BIN_EXE_touchline"))
        .args(["sim", "serve", "--record", "--data-dir", &data_dir])
        .args([
            "server::port=0",
            "server::coach_port=0",
            "server::olcoach_port=0",
            "server::synch_mode=true",
            "server::auto_mode=true",
            "server::half_time=2",
            "server::nr_extra_halfs=0",
            "server::penalty_shoot_outs=false",
            "server::connect_wait=5",
            "server::kick_off_wait=3",
            "server::game_over_wait=3",
        ])
        .env_remove("TOUCHLINE_DATA_DIR")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    let mut err = BufReader::new(child.stderr.take().unwrap());
    err.read_line(&mut line).unwrap();
    // The rest of stderr is read on, so the server's last lines find an open pipe.
    let rest = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut err, &mut s);
        s
    });
    let player: std::net::SocketAddr = word_after(&line, "players").parse().unwrap();
    let clients: Vec<std::net::UdpSocket> = ["TeamA", "TeamB"]
        .iter()
        .map(|team| {
            let s = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
            s.set_read_timeout(Some(std::time::Duration::from_millis(500)))
                .unwrap();
            s.send_to(format!("(init {team} (version 19))\0").as_bytes(), player)
                .unwrap();
            s
        })
        .collect();
    // Each client answers every (think): TeamA turns, TeamB dashes; until the server stops.
    let mut peers = [None, None];
    let mut buf = [0u8; 16384];
    let mut silent = [false, false];
    while !(silent[0] && silent[1]) {
        for (i, s) in clients.iter().enumerate() {
            match s.recv_from(&mut buf) {
                Ok((n, from)) => {
                    silent[i] = false;
                    let peer = *peers[i].get_or_insert(from);
                    if &buf[..n.min(7)] == b"(think)" {
                        let cmd = if i == 0 { "(turn 10)" } else { "(dash 30)" };
                        s.send_to(format!("{cmd}\0").as_bytes(), peer).unwrap();
                        s.send_to(b"(done)\0", peer).unwrap();
                    }
                }
                Err(_) => silent[i] = true,
            }
        }
    }
    let out = child.wait_with_output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let err = rest.join().unwrap();
    assert!(out.status.success(), "{text}{err}");
    assert!(
        text.contains("recorded the game TeamA vs TeamB as session 1 ("),
        "{text}"
    );
    assert!(text.contains("recorded session 1"), "{text}");
    assert!(text.contains("flaws session=1 count="), "{text}");
    // 40 cycles of play (two halves of 20), each a show line: 41 cycles at least.
    let cycles: usize = text
        .split("session 1 (")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap();
    assert!((41..=50).contains(&cycles), "{cycles} cycles: {text}");
    let jsonl = data.path().join("s1.jsonl");
    let export = touchline(&[
        "sessions",
        "export",
        "1",
        "-o",
        &jsonl.to_string_lossy(),
        "--format",
        "jsonl",
        "--data-dir",
        &data_dir,
    ]);
    assert!(export.status.success(), "{}", stderr(&export));
    let messages = std::fs::read_to_string(&jsonl).unwrap();
    let commands = messages
        .lines()
        .filter(|l| l.contains("\"kind\":\"command\""))
        .count();
    let dashes = messages
        .lines()
        .filter(|l| l.contains("TeamB_1: (dash 30)"))
        .count();
    assert!(
        dashes >= 38,
        "{dashes} dashes of TeamB_1 among {commands} command events"
    );
    assert!(
        !messages.lines().any(|l| l.contains("TeamA_1: (turn 10)")),
        "the recorded player's own commands are its actions, not events"
    );
    assert!(
        messages.contains("(turn 10)"),
        "TeamA_1's turns as its actions"
    );
}

/// `flaws escape-eval --format json`: one object per variant with the table's columns, counts
/// as integers and the rate as a number.
#[test]
fn check_escape_eval_json_has_typed_fields() {
    let out = touchline(&[
        "flaws",
        "escape-eval",
        "--policy",
        "demonstrator",
        "--scenario",
        "dribble-static",
        "--episodes",
        "1",
        "--seed",
        "1",
        "--format",
        "json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["variant"], "without");
    assert_eq!(rows[1]["variant"], "with-escape");
    for r in rows {
        assert_eq!(r["episodes"].as_u64(), Some(1), "{r}");
        assert!(r["cycles"].as_u64().is_some_and(|c| c > 0), "{r}");
        assert!(r["flaws_per_1000_cycles"].is_f64(), "{r}");
        assert!(r["kick-forever"].as_u64().is_some(), "{r}");
    }
}

/// The SHA-256 of a session's messages as `sessions export --format jsonl` writes them, with
/// the wall-clock fields (`started_at_ms`, `ended_at_ms`) and the server's address (an
/// ephemeral port) taken out: what a seed determines.
fn session_digest(dir: &Path, id: &str) -> String {
    use sha2::{Digest, Sha256};
    let out_path = format!("session-{id}.jsonl");
    let export = touchline_in(
        dir,
        &[
            "sessions",
            "--data-dir",
            "data",
            "export",
            id,
            "--format",
            "jsonl",
            "-o",
            &out_path,
        ],
    );
    assert!(export.status.success(), "stderr: {}", stderr(&export));
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(map) => {
                map.remove("started_at_ms");
                map.remove("ended_at_ms");
                map.remove("address");
                map.values_mut().for_each(strip);
            }
            serde_json::Value::Array(items) => items.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let text = std::fs::read_to_string(dir.join(&out_path)).unwrap();
    let mut hasher = Sha256::new();
    for line in text.lines() {
        let mut v: serde_json::Value = serde_json::from_str(line).unwrap();
        strip(&mut v);
        hasher.update(v.to_string().as_bytes());
        hasher.update(b"\n");
    }
    format!("{:x}", hasher.finalize())
}

/// What a seed records does not change when the code that plays and records it is reshaped:
/// each recording path's messages hash to the digest in `tests/data/session_digests.txt`
/// (written when the paths were last known good; a deliberate change of what is recorded
/// rewrites it, and says so in its commit).
#[test]
fn check_seeded_sessions_record_the_same_messages_as_before() {
    let dir = tempfile::tempdir().unwrap();
    // Relative paths, run from the temporary folder: the policy's file name is recorded.
    std::fs::copy(
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../agent/tests/data/robosoccer_5370.default.rules.txt"
        ),
        dir.path().join("rules.txt"),
    )
    .unwrap();
    let rules_policy = "rules:rules.txt";
    let runs: [(&str, Vec<&str>); 4] = [
        (
            "run-match-demonstrator-seed3",
            vec!["run", "match", "--seed", "3"],
        ),
        (
            "run-find-ball-rules-seed5",
            vec!["run", "find-ball", "--seed", "5", "--policy", rules_policy],
        ),
        (
            "run-dribble-static-rules-seed2",
            vec![
                "run",
                "dribble-static",
                "--seed",
                "2",
                "--policy",
                rules_policy,
            ],
        ),
        (
            "synthetic-seed7",
            vec![
                "sessions",
                "record-synthetic",
                "--seed",
                "7",
                "--cycles",
                "400",
            ],
        ),
    ];
    let mut got = String::new();
    for (i, (name, args)) in runs.iter().enumerate() {
        let mut args = args.clone();
        if args[0] == "run" {
            args.push("--record");
        }
        args.extend(["--data-dir", "data"]);
        let out = touchline_in(dir.path(), &args);
        assert!(out.status.success(), "{name}: stderr: {}", stderr(&out));
        let id = (i + 1).to_string();
        got.push_str(&format!("{name} {}\n", session_digest(dir.path(), &id)));
    }
    // Over UDP, on `sim serve` in synch mode: the agent's own recorder and flaw detectors.
    let (_server, line) = spawn_sim_serve(&["--synch", "server::port=0", "server::coach_port=0"]);
    let (players, trainer) = (word_after(&line, "players"), word_after(&line, "trainer"));
    let out = touchline_in(
        dir.path(),
        &[
            "agent",
            "--server",
            &players,
            "--trainer",
            &trainer,
            "--policy",
            rules_policy,
            "--scenario",
            "find-ball",
            "--episode-cycles",
            "150",
            "--cycles",
            "300",
            "--record",
            "--data-dir",
            "data",
        ],
    );
    assert!(out.status.success(), "agent: stderr: {}", stderr(&out));
    let id = (runs.len() + 1).to_string();
    got.push_str(&format!(
        "agent-udp-find-ball-rules {}\n",
        session_digest(dir.path(), &id)
    ));

    let expected_path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/session_digests.txt"
    );
    let expected = std::fs::read_to_string(expected_path).unwrap_or_default();
    assert_eq!(got, expected, "new digests:\n{got}");
}

/// `touchline worker` with nothing queued: it says who it is and, idle, exits 0 with what it
/// did; bad thread counts and leases are refused by clap (exit 2) with their range.
#[test]
fn check_worker_with_nothing_queued_exits_once_idle_and_refuses_bad_flags() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let data = data.to_string_lossy();
    let out = touchline(&[
        "--data-dir",
        &data,
        "worker",
        "--threads",
        "1",
        "--idle-exit-secs",
        "0",
    ]);
    assert!(out.status.success(), "stderr: {}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains(": 1 thread(s), lease 30 s, catalogue "),
        "{err}"
    );
    assert!(
        err.contains("stopped: 0 episode(s) played, 0 given back, 0 failed"),
        "{err}"
    );
    for (flag, value, range) in [
        ("--threads", "0", "1..=64"),
        ("--lease-secs", "0", "1..=86400"),
    ] {
        let out = touchline(&["worker", flag, value, "--data-dir", &data]);
        assert_eq!(out.status.code(), Some(2), "stderr: {}", stderr(&out));
        assert!(stderr(&out).contains(range), "{flag}: {}", stderr(&out));
    }
    // The spelling, `touchline worker --catalogue URL`: the catalogue and MCAP folder
    // named after the subcommand, the catalogue told in the first line.
    let shared = dir.path().join("shared.sqlite");
    let catalogue = format!("sqlite:{}", shared.display());
    let mcap = dir.path().join("shared-mcap");
    let out = touchline(&[
        "worker",
        "--catalogue",
        &catalogue,
        "--mcap-dir",
        &mcap.to_string_lossy(),
        "--threads",
        "1",
        "--idle-exit-secs",
        "0",
    ]);
    assert!(out.status.success(), "stderr: {}", stderr(&out));
    assert!(
        stderr(&out).contains(&format!("catalogue {}", shared.display())),
        "{}",
        stderr(&out)
    );
    assert!(shared.exists() && mcap.is_dir());
    check_fails_saying(
        &touchline(&[
            "worker",
            "--catalogue",
            "mysql://db/x",
            "--idle-exit-secs",
            "0",
        ]),
        &["mysql://db/x"],
    );
}

/// A summary recording (`run --record --summary`, what evaluation episodes record by default)
/// files the same session, episode rows and flaws as a full recording of the same seed, with
/// no cycle in its file; rescanning every session keeps its flaws, asking for it names why.
#[test]
fn check_a_summary_recording_keeps_episodes_and_flaws_without_cycles() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../flaws/tests/data/short-sighted.part"
        ),
        dir.path().join("rules.txt"),
    )
    .unwrap();
    let play = |extra: &[&str]| {
        let mut args = vec![
            "run",
            "dribble-static",
            "--seed",
            "4",
            "--episodes",
            "3",
            "--policy",
            "rules:rules.txt",
            "--record",
            "--data-dir",
            "data",
        ];
        args.extend(extra);
        let out = touchline_in(dir.path(), &args);
        assert!(out.status.success(), "stderr: {}", stderr(&out));
        stdout(&out)
    };
    let stats = |kind: &str| -> serde_json::Value {
        let out = touchline_in(
            dir.path(),
            &[
                "flaws",
                "--data-dir",
                "data",
                "stats",
                "--by",
                kind,
                "--format",
                "json",
            ],
        );
        assert!(out.status.success(), "stderr: {}", stderr(&out));
        serde_json::from_str(&stdout(&out)).unwrap()
    };
    let full = play(&[]);
    let full_stats = stats("kind");
    let summary = play(&["--summary"]);
    let episodes = |t: &str| -> Vec<String> {
        t.lines()
            .filter(|l| l.starts_with("episode "))
            .map(|l| l.split(" session=").next().unwrap().to_string())
            .collect()
    };
    assert_eq!(episodes(&full), episodes(&summary));
    assert_eq!(episodes(&full).len(), 3);
    let show = |id: &str| -> serde_json::Value {
        let out = touchline_in(
            dir.path(),
            &[
                "sessions",
                "--data-dir",
                "data",
                "show",
                id,
                "--format",
                "json",
            ],
        );
        assert!(out.status.success(), "stderr: {}", stderr(&out));
        serde_json::from_str(&stdout(&out)).unwrap()
    };
    // Sessions 1-3 are full, 4-6 summaries of the same seeds.
    for (f, s) in [("1", "4"), ("2", "5"), ("3", "6")] {
        let (full, summary) = (show(f), show(s));
        for key in ["cycles", "result", "goals_for", "goals_against", "status"] {
            assert_eq!(full[0][key], summary[0][key], "{key}: {full} {summary}");
        }
        let strip = |v: &serde_json::Value| -> Vec<serde_json::Value> {
            let mut eps = v[0]["episodes"].as_array().unwrap().clone();
            for e in &mut eps {
                e.as_object_mut().unwrap().remove("session_id");
            }
            eps
        };
        assert_eq!(strip(&full), strip(&summary));
        assert!(full[0]["cycles"].as_u64().unwrap() > 50, "{full}");
    }
    // The summaries count as the full recordings do: every figure doubles.
    let by_kind = stats("kind");
    let rows = |v: &serde_json::Value| v.as_array().unwrap().clone();
    assert_eq!(rows(&by_kind).len(), 4, "{by_kind}");
    let mut flaws = 0;
    for (one, both) in rows(&full_stats).iter().zip(rows(&by_kind).iter()) {
        assert_eq!(one["key"], both["key"]);
        for key in ["flaws", "cycles", "trials", "trials_with_flaw"] {
            let (a, b) = (one[key].as_u64().unwrap(), both[key].as_u64().unwrap());
            assert_eq!(2 * a, b, "{key}: {one} {both}");
        }
        flaws += one["flaws"].as_u64().unwrap();
    }
    assert!(
        flaws > 0,
        "the short-sighted rules kick at balls out of reach: {full_stats}"
    );
    // The summary's file: its description and its episode end, no cycle.
    let export = touchline_in(
        dir.path(),
        &[
            "sessions",
            "--data-dir",
            "data",
            "export",
            "4",
            "--format",
            "jsonl",
            "-o",
            "s.jsonl",
        ],
    );
    assert!(export.status.success(), "stderr: {}", stderr(&export));
    let text = std::fs::read_to_string(dir.path().join("s.jsonl")).unwrap();
    let topics: Vec<String> = text
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            v["topic"].as_str().unwrap_or("?").to_string()
        })
        .collect();
    assert_eq!(topics, ["/session", "/episode"], "{text}");
    let rescan = touchline_in(
        dir.path(),
        &["flaws", "--data-dir", "data", "rescan", "--all"],
    );
    assert!(rescan.status.success(), "stderr: {}", stderr(&rescan));
    let rescan_text = stdout(&rescan);
    assert!(
        rescan_text.contains("session 4: recorded as a summary, its flaws kept"),
        "{rescan_text}"
    );
    assert_eq!(by_kind, stats("kind"), "rescanning changed the totals");
    check_fails_saying(
        &touchline_in(
            dir.path(),
            &["flaws", "--data-dir", "data", "rescan", "--session", "5"],
        ),
        &[
            "session 5 was recorded as a summary",
            "play it again from its seed",
        ],
    );
}

/// The episode line `touchline run` prints for its one episode.
fn episode_line(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .find(|l| l.starts_with("episode 1 "))
        .unwrap_or_default()
        .to_string()
}

/// `touchline run SCENARIO --seed S` and the same with `--server` on `touchline sim serve
/// --synch --seed S` are the same run (issue 36): the same episode, to the cycle and the goal,
/// with the scenario's opponents connected as clients on the right.
/// With `noise`, the embedded run takes `--noise-seed` and the server that seed.
fn check_run_on_sim_serve_is_the_embedded_run(
    scenario: &str,
    seed: &str,
    noise: Option<&str>,
    policy: &str,
) {
    let mut args = vec!["run", scenario, "--seed", seed, "--policy", policy];
    if let Some(k) = noise {
        args.extend(["--noise-seed", k]);
    }
    let embedded = touchline(&args);
    assert!(embedded.status.success(), "stderr: {}", stderr(&embedded));
    let (_server, line) = spawn_sim_serve(&[
        "--synch",
        "--seed",
        noise.unwrap_or(seed),
        "server::port=0",
        "server::coach_port=0",
        "server::fullstate_r=1",
    ]);
    let (players, trainer) = (word_after(&line, "players"), word_after(&line, "trainer"));
    let udp = touchline(&[
        "run",
        scenario,
        "--seed",
        seed,
        "--policy",
        policy,
        "--server",
        &players,
        "--trainer",
        &trainer,
    ]);
    assert!(udp.status.success(), "stderr: {}", stderr(&udp));
    let want = episode_line(&embedded);
    assert!(want.contains(&format!("seed={seed} ")), "{want}");
    assert_eq!(
        episode_line(&udp),
        want,
        "{scenario} seed {seed} with {policy}"
    );
}

#[test]
fn check_run_on_sim_serve_gives_the_embedded_runs_episode() {
    check_run_on_sim_serve_is_the_embedded_run("dribble-static", "7700", None, "demonstrator");
    check_run_on_sim_serve_is_the_embedded_run("find-ball", "7702", Some("11"), "demonstrator");
}
