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
