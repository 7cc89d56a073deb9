//! Format-then-parse is the identity for every command and message type.

use crate::strategies::*;
use proptest::prelude::*;
use touchline_protocol::{split_commands, PlayerCommand, See, ServerMessage, TrainerCommand};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn player_commands_round_trip(cmd in player_command()) {
        let text = cmd.to_string();
        prop_assert_eq!(PlayerCommand::parse(text.as_bytes()), Ok(cmd.clone()), "{}", text);
        prop_assert_eq!(PlayerCommand::parse(&cmd.to_datagram()), Ok(cmd));
    }

    #[test]
    fn trainer_commands_round_trip(cmd in trainer_command()) {
        let text = cmd.to_string();
        prop_assert_eq!(TrainerCommand::parse(text.as_bytes()), Ok(cmd.clone()), "{}", text);
        prop_assert_eq!(TrainerCommand::parse(&cmd.to_datagram()), Ok(cmd));
    }

    #[test]
    fn server_messages_round_trip(msg in server_message()) {
        let text = msg.to_string();
        prop_assert_eq!(ServerMessage::parse(text.as_bytes()), Ok(msg.clone()), "{}", text);
        let head = format!("({}", msg.name());
        prop_assert!(text.starts_with(&head), "{} vs {}", head, text);
        prop_assert_eq!(ServerMessage::parse(&msg.to_datagram()), Ok(msg));
    }

    #[test]
    fn sees_round_trip_through_the_fast_path(see in see()) {
        let text = see.to_string();
        let mut reused = See::default();
        reused.parse_into(text.as_bytes()).unwrap();
        prop_assert_eq!(reused, see);
    }

    #[test]
    fn concatenated_commands_split_back(cmds in proptest::collection::vec(player_command(), 1..5)) {
        let datagram: String = cmds.iter().map(|c| c.to_string()).collect();
        let parts: Vec<&[u8]> = split_commands(datagram.as_bytes()).map(|r| r.unwrap()).collect();
        prop_assert_eq!(parts.len(), cmds.len());
        let parsed: Vec<PlayerCommand> = PlayerCommand::parse_datagram(datagram.as_bytes())
            .into_iter()
            .map(|r| r.unwrap())
            .collect();
        prop_assert_eq!(parsed, cmds);
    }
}

/// HELIOS base sends `(ear (off opp))` with its `(clang (ver 7 8))`: rcssserver takes both
/// without a reply, so the codec must read the ear command and the one after it.
#[test]
fn check_ear_commands_read_as_rcssserver_takes_them() {
    use touchline_protocol::AttentionTeam;
    let parsed = PlayerCommand::parse_datagram(b"(ear (off opp))(clang (ver 7 8))");
    assert_eq!(
        parsed,
        vec![
            Ok(PlayerCommand::Ear {
                on: false,
                team: Some(AttentionTeam::Opp),
                complete: None
            }),
            Ok(PlayerCommand::Clang {
                min_ver: 7,
                max_ver: 8
            }),
        ]
    );
    assert_eq!(
        PlayerCommand::parse(b"(ear (on our complete))"),
        Ok(PlayerCommand::Ear {
            on: true,
            team: Some(AttentionTeam::Our),
            complete: Some(true)
        })
    );
    assert!(PlayerCommand::parse(b"(ear (maybe))").is_err());
}

/// rcssserver's grammar takes any integer after the team and `left`/`right` for `l`/`r`:
/// a number that names nobody is the server's to refuse, not a malformed command.
#[test]
fn check_attentionto_reads_as_rcssservers_grammar_takes_it() {
    use touchline_protocol::AttentionTeam;
    let read = |text: &[u8]| PlayerCommand::parse(text);
    assert_eq!(
        read(b"(attentionto l 12)"),
        Ok(PlayerCommand::AttentionTo(Some((AttentionTeam::Left, 12))))
    );
    assert_eq!(
        read(b"(attentionto right -3)"),
        Ok(PlayerCommand::AttentionTo(Some((AttentionTeam::Right, -3))))
    );
    assert_eq!(
        read(b"(attentionto opp +4)"),
        Ok(PlayerCommand::AttentionTo(Some((AttentionTeam::Opp, 4))))
    );
    assert_eq!(
        read(b"(attentionto off)"),
        Ok(PlayerCommand::AttentionTo(None))
    );
    assert!(read(b"(attentionto l 2.5)").is_err());
    assert!(read(b"(attentionto l)").is_err());
}
