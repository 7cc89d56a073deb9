//! Every message captured from rcssserver 19 (protocol 15 and 19 clients) parses, and the
//! ones the codec writes in the server's own layout format back byte for byte.

use crate::data;
use touchline_protocol::{
    BallLocation, GlobalObject, Heard, OkReply, ParamValue, PlayMode, PlayerCommand,
    RefereeMessage, ServerError, ServerMessage, Side, Speaker, TeamName, TrainerCommand, Unum,
};

fn parse_ok(text: &str) -> ServerMessage {
    ServerMessage::parse(text.as_bytes()).unwrap_or_else(|e| panic!("{e}\n  in: {text}"))
}

/// Parses and checks that formatting gives the same text back.
fn check_exact(text: &str) -> ServerMessage {
    let msg = parse_ok(text);
    assert_eq!(msg.to_string(), text, "formatting back");
    msg
}

#[test]
fn single_message_files_parse_and_format_back() {
    for v in ["v15", "v19"] {
        let init = check_exact(data(&format!("{v}/init_{v}.txt")).trim());
        assert_eq!(
            init,
            ServerMessage::Init {
                side: Side::Left,
                unum: Unum::new(1).unwrap(),
                play_mode: PlayMode::BeforeKickOff
            }
        );
        let hear = check_exact(data(&format!("{v}/hear_{v}.txt")).trim());
        let ServerMessage::Hear(h) = hear else {
            panic!("not a hear")
        };
        assert_eq!(h.sender, Speaker::Referee);
        assert_eq!(
            h.message,
            Heard::Referee(RefereeMessage::PlayMode(PlayMode::PlayOn))
        );
        let ServerMessage::See(see) = check_exact(data(&format!("{v}/see_{v}.txt")).trim()) else {
            panic!("not a see")
        };
        assert_eq!(see.cycle, 0);
        let ServerMessage::SenseBody(sb) =
            check_exact(data(&format!("{v}/sense_body_{v}.txt")).trim())
        else {
            panic!("not a sense_body")
        };
        assert_eq!(sb.stamina, 8000.0);
        assert_eq!(sb.stamina_capacity, Some(130600.0));
        assert_eq!(sb.counts.change_focus.is_some(), v == "v19");
        assert_eq!(sb.focus_point.is_some(), v == "v19");

        let ServerMessage::PlayerParam(pp) =
            parse_ok(data(&format!("{v}/player_param_{v}.txt")).trim())
        else {
            panic!("not a player_param")
        };
        assert_eq!(pp.player_types, 18);
        assert_eq!(pp.pt_max, 1);
        assert!(pp.unknown.0.is_empty(), "{:?}", pp.unknown);

        for (i, line) in data(&format!("{v}/player_types_{v}.txt"))
            .lines()
            .enumerate()
        {
            let ServerMessage::PlayerType(pt) = parse_ok(line) else {
                panic!("not a player_type")
            };
            assert_eq!(pt.id, i as i64);
            assert!(pt.unknown.0.is_empty(), "{:?}", pt.unknown);
            if v == "v19" {
                assert_eq!(pt.to_string(), line);
            }
        }
    }
    check_exact(data("v19/server_param_v19.txt").trim());
    check_exact(data("v19/player_param_v19.txt").trim());
    check_exact(data("v19/player_type_v19.txt").trim());
    assert_eq!(
        check_exact(data("v19/ok_v19.txt").trim()),
        ServerMessage::Ok(OkReply::SynchSee)
    );
}

#[test]
fn server_params_are_typed_with_units() {
    let ServerMessage::ServerParam(sp) = parse_ok(data("v19/server_param_v19.txt").trim()) else {
        panic!("not a server_param")
    };
    assert!(
        sp.unknown.0.is_empty(),
        "every v19 parameter has a field: {:?}",
        sp.unknown
    );
    assert_eq!(sp.ball_size_m, 0.085);
    assert_eq!(sp.ball_decay, 0.94);
    assert_eq!(sp.ball_speed_max_m_per_cycle, 3.0);
    assert_eq!(sp.visible_angle_deg, 90.0);
    assert_eq!(sp.simulator_step_ms, 100);
    assert_eq!(sp.half_time_s, 300);
    assert_eq!(sp.min_dash_power, 0.0);
    assert!(sp.synch_mode);
    assert!(!sp.auto_mode);
    assert_eq!(sp.game_log_dir, "./logs");
    assert_eq!(sp.stamina_capacity, 130600.0);
    // The typed list keeps every value the server sent.
    assert_eq!(
        sp.to_list().get("quantize_step_l"),
        Some(&ParamValue::Number(0.01))
    );

    // v15 lacks a few v18+ parameters: they keep rcssserver 19's defaults.
    let ServerMessage::ServerParam(sp15) = parse_ok(data("v15/server_param_v15.txt").trim()) else {
        panic!("not a server_param")
    };
    assert!(sp15.unknown.0.is_empty());
    assert_eq!(sp15.dist_noise_rate, 0.0125);
    assert_eq!(sp15.coach_port, 6301);

    // Unknown parameters of a newer server are kept, not rejected.
    let newer = "(server_param (ball_size 0.1)(shiny_new_thing 3)(new_text \"a b\"))";
    let ServerMessage::ServerParam(sp) = parse_ok(newer) else {
        panic!("not a server_param")
    };
    assert_eq!(sp.ball_size_m, 0.1);
    assert_eq!(
        sp.unknown.0,
        vec![
            ("shiny_new_thing".to_string(), ParamValue::Number(3.0)),
            ("new_text".to_string(), ParamValue::Text("a b".into()))
        ]
    );
}

/// The transcript lines: `  0.155 < (message)` or `  0.155 > (command)`; the capture tool
/// cut long lines and marked them with ` ...`, those are not complete messages.
fn transcript(rel: &str) -> Vec<(char, String)> {
    data(rel)
        .lines()
        .filter_map(|l| {
            let l = l.trim();
            let (_, rest) = l.split_once(' ')?;
            let dir = rest.chars().next()?;
            let msg = rest.get(2..)?.to_string();
            (matches!(dir, '<' | '>') && !msg.ends_with(" ...")).then_some((dir, msg))
        })
        .collect()
}

#[test]
fn player_transcripts_parse_both_ways() {
    for (v, min_sees) in [("v15", 20), ("v19", 60)] {
        let lines = transcript(&format!("{v}/transcript_{v}.txt"));
        let mut sees = 0;
        let mut kinds = std::collections::BTreeSet::new();
        for (dir, msg) in &lines {
            if *dir == '<' {
                let m = parse_ok(msg);
                kinds.insert(format!("{:?}", std::mem::discriminant(&m)));
                if matches!(m, ServerMessage::See(_)) {
                    sees += 1;
                }
                if matches!(
                    m,
                    ServerMessage::See(_)
                        | ServerMessage::SenseBody(_)
                        | ServerMessage::Hear(_)
                        | ServerMessage::Think
                ) {
                    assert_eq!(&m.to_string(), msg, "formatting back");
                }
            } else {
                let c = PlayerCommand::parse(msg.as_bytes())
                    .unwrap_or_else(|e| panic!("{e}\n  in: {msg}"));
                // Commands format back exactly unless the client wrote `56.0` for 56.
                let again = PlayerCommand::parse(c.to_string().as_bytes()).unwrap();
                assert_eq!(again, c);
            }
        }
        assert!(sees >= min_sees, "{v}: {sees} sees");
        assert!(kinds.len() >= 5, "{v}: {kinds:?}");
    }
}

#[test]
fn trainer_transcripts_parse_both_ways() {
    for v in ["v15", "v19"] {
        let lines = transcript(&format!("{v}/trainer_transcript_{v}.txt"));
        assert!(lines.len() > 30);
        for (dir, msg) in &lines {
            if *dir == '<' {
                let m = parse_ok(msg);
                if !matches!(
                    m,
                    ServerMessage::ServerParam(_)
                        | ServerMessage::PlayerParam(_)
                        | ServerMessage::PlayerType(_)
                ) {
                    assert_eq!(&m.to_string(), msg);
                }
            } else {
                let parsed = TrainerCommand::parse(msg.as_bytes());
                // The commands the real server rejected are rejected with the same reply.
                if msg == "(move (ball) -36.93 22.24 0.5 -0.3)" {
                    let e = parsed.unwrap_err();
                    assert_eq!(e.server_reply().to_string(), "(error illegal_command_form)");
                } else if msg == "(change_mode no_such_mode)" {
                    let e = parsed.unwrap_err();
                    assert_eq!(e.server_reply().to_string(), "(error illegal_mode)");
                } else {
                    let c = parsed.unwrap_or_else(|e| panic!("{e}\n  in: {msg}"));
                    assert_eq!(&c.to_string(), msg);
                }
            }
        }
    }
}

/// `CMD -> ['REPLY', ...]` lines, with an optional `t=N ` prefix.
#[test]
fn trainer_replies_match_what_we_accept() {
    for file in [
        "v15/trainer_replies_v15.txt",
        "v19/trainer_replies_v19.txt",
        "v15/demo_stdout.txt",
    ] {
        let mut checked = 0;
        for line in data(file).lines() {
            let Some((cmd, replies)) = line.split_once(" -> ") else {
                continue;
            };
            let cmd = cmd.trim();
            let cmd = cmd
                .strip_prefix("t=")
                .map_or(cmd, |r| r.split_once(' ').map_or(r, |x| x.1))
                .trim();
            let replies: Vec<String> = replies
                .trim()
                .trim_start_matches('[')
                .trim_end_matches(']')
                .split("', '")
                .map(|r| r.trim_matches('\'').replace("\\n", ""))
                .collect();
            if cmd == "init" {
                assert_eq!(parse_ok(replies[0].trim()), ServerMessage::InitOk);
                continue;
            }
            let parsed = TrainerCommand::parse(cmd.as_bytes());
            let error_reply = replies.iter().find(|r| r.starts_with("(error"));
            match (&parsed, error_reply) {
                (Ok(_), None) => {}
                (Err(e), Some(r)) => assert_eq!(&e.server_reply().to_string(), r, "{cmd}"),
                _ => panic!("{cmd}: we give {parsed:?}, the server replied {replies:?}"),
            }
            for r in &replies {
                let m = parse_ok(r);
                assert_eq!(&m.to_string(), r);
            }
            checked += 1;
        }
        assert!(checked >= 12, "{file}: {checked}");
    }
    // Spot checks of typed replies.
    let ServerMessage::Ok(OkReply::Look(view)) = parse_ok("(ok look 17 ((g r) 52.5 0) ((g l) -52.5 0) ((b) -36.93 22.24 0 0) ((p \"TestTeam\" 1) 23.1076 -13.3524 -0.347922 0.198592 147 0))") else {
        panic!("not a look")
    };
    assert_eq!(view.cycle, 17);
    let GlobalObject::Player(p) = view.objects[3] else {
        panic!("not a player")
    };
    assert_eq!(p.team, TeamName::new("TestTeam").unwrap());
    assert_eq!(
        (p.x_m, p.y_m, p.vx_m_per_cycle, p.body_dir_deg),
        (23.1076, -13.3524, -0.347922, 147.0)
    );
    assert_eq!(
        parse_ok("(ok check_ball 8 in_field)"),
        ServerMessage::Ok(OkReply::CheckBall {
            cycle: 8,
            location: BallLocation::InField
        })
    );
    assert_eq!(
        parse_ok("(ok team_names (team l TestTeam))"),
        ServerMessage::Ok(OkReply::TeamNames {
            left: TeamName::new("TestTeam"),
            right: None
        })
    );
    assert_eq!(
        parse_ok("(error illegal_mode)"),
        ServerMessage::Error(ServerError::IllegalMode)
    );
}

/// `.rcl` lines `T,S<TAB>Recv TEAM_UNUM: CMD` / `Recv Coach: CMD` are what the real server
/// received from our reference clients: the embedded server must parse them all.
#[test]
fn server_logs_of_received_commands_parse() {
    for file in ["v19/demo_game.rcl", "verify_game.rcl"] {
        let (mut players, mut coach) = (0, 0);
        for line in data(file).lines() {
            let Some((_, rest)) = line.split_once('\t') else {
                continue;
            };
            let Some(rest) = rest.strip_prefix("Recv ") else {
                continue;
            };
            let Some((who, cmd)) = rest.split_once(": ") else {
                continue;
            };
            if who == "Coach" {
                let r = TrainerCommand::parse(cmd.as_bytes());
                if cmd == "(move (ball) -36.93 22.24 0.5 -0.3)"
                    || cmd == "(change_mode no_such_mode)"
                {
                    assert!(r.is_err());
                } else {
                    r.unwrap_or_else(|e| panic!("{e}\n  in: {cmd}"));
                }
                coach += 1;
            } else {
                for c in PlayerCommand::parse_datagram(cmd.as_bytes()) {
                    c.unwrap_or_else(|e| panic!("{e}\n  in: {cmd}"));
                }
                players += 1;
            }
        }
        assert!(players > 20 && coach > 3, "{file}: {players} {coach}");
    }
}

/// The `.rcg` game log header repeats the parameter messages in the same syntax.
#[test]
fn game_log_header_parameter_lines_parse() {
    let text = data("v19/demo_game_header.rcg");
    let mut types = 0;
    for line in text
        .lines()
        .filter(|l| l.starts_with("(server_param") || l.starts_with("(player_"))
    {
        match parse_ok(line) {
            ServerMessage::PlayerType(_) => {
                check_exact(line);
                types += 1;
            }
            ServerMessage::PlayerParam(_) => {
                check_exact(line);
            }
            // The log's server_param has two parameters players are not sent: kept as unknown.
            ServerMessage::ServerParam(sp) => {
                let names: Vec<&str> = sp.unknown.0.iter().map(|(n, _)| n.as_str()).collect();
                assert_eq!(names, ["coach_msg_file", "max_monitors"]);
                assert_eq!(
                    sp.unknown.get("max_monitors"),
                    Some(&ParamValue::Number(-1.0))
                );
            }
            other => panic!("unexpected {other:?}"),
        }
    }
    assert_eq!(types, 18);
}

#[test]
fn bad_client_commands_get_the_real_servers_error_replies() {
    let reply = |text: &str| {
        PlayerCommand::parse(text.as_bytes())
            .unwrap_err()
            .server_reply()
            .to_string()
    };
    assert_eq!(
        reply("(init bad!name (version 19))"),
        "(error illegal_teamname)"
    );
    assert_eq!(reply("(jump 3)"), "(error unknown_command)");
    assert_eq!(reply("(dash fast)"), "(error illegal_command_form)");
    assert_eq!(reply("(dash 100"), "(error illegal_command_form)");
    let e = PlayerCommand::parse(b"(kick 100 north)")
        .unwrap_err()
        .to_string();
    assert_eq!(e, "byte 10: expected a kick direction, got `north)`");
    assert!(PlayerCommand::Dash {
        power: 1.0,
        dir_deg: None
    }
    .is_main_command());
    assert!(!PlayerCommand::TurnNeck { angle_deg: 1.0 }.is_main_command());
}
