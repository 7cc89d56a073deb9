//! No input makes a parser panic: arbitrary bytes and real messages with flipped, cut or
//! inserted bytes give a value or an error.

use crate::data;
use proptest::prelude::*;
use touchline_protocol::{
    split_commands, FullState, Hear, PlayerCommand, See, SenseBody, ServerMessage, ServerParams,
    TrainerCommand,
};

fn parse_everything(bytes: &[u8]) {
    let _ = ServerMessage::parse(bytes);
    let _ = See::parse(bytes);
    let _ = SenseBody::parse(bytes);
    let _ = Hear::parse(bytes);
    let _ = FullState::parse(bytes);
    let _ = ServerParams::parse(bytes);
    let _ = PlayerCommand::parse(bytes);
    let _ = TrainerCommand::parse(bytes);
    let _ = PlayerCommand::parse_datagram(bytes);
    let _ = TrainerCommand::parse_datagram(bytes);
    for part in split_commands(bytes).flatten() {
        let _ = PlayerCommand::parse(part);
    }
    // Errors render without panicking too.
    if let Err(e) = ServerMessage::parse(bytes) {
        let _ = e.to_string();
        let _ = e.server_reply().to_string();
    }
}

/// Real messages of every kind, from the samples.
fn corpus() -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    for f in [
        "v19/see_v19.txt",
        "v15/see_v15.txt",
        "v19/sense_body_v19.txt",
        "v15/sense_body_v15.txt",
        "v19/hear_v19.txt",
        "v19/init_v19.txt",
        "v19/ok_v19.txt",
        "v19/player_type_v19.txt",
        "v19/player_param_v19.txt",
        "v19/server_param_v19.txt",
    ] {
        out.push(data(f).trim().as_bytes().to_vec());
    }
    for l in data("fullstate_from_source.txt").lines() {
        if l.starts_with("(fullstate") {
            out.push(l.as_bytes().to_vec());
        }
    }
    for l in [
        "(ok look 9 ((g r) 52.5 0) ((g l) -52.5 0) ((b) -36.93 22.24 0 0) ((p \"TestTeam\" 1) 26.64 -15.68 0 0 111 0))",
        "(hear referee 12 free_kick_l)",
        "(error illegal_command_form)",
        "(init (version 19))",
        "(init TestTeam (version 19) (goalie))",
        "(move (player TestTeam 1) 26.64 -15.68 -1.6 0 0)",
        "(dash 100 30)(turn_neck 10)(done)",
        "(say \"hello\")",
        "(see 8 ((p \"Opp\" 1 goalie) 14.9 -2 0 0 150 150 20 t y) ((P) 1 2) ((l b) 58 -30))",
    ] {
        out.push(l.as_bytes().to_vec());
    }
    out
}

#[derive(Debug, Clone)]
enum Mutation {
    Flip(usize, u8),
    Truncate(usize),
    Insert(usize, u8),
    Delete(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Flip(i, b)),
        any::<usize>().prop_map(Mutation::Truncate),
        (
            any::<usize>(),
            prop_oneof![
                Just(b'('),
                Just(b')'),
                Just(b'"'),
                Just(b' '),
                Just(0u8),
                Just(b'-'),
                Just(b'.'),
                any::<u8>()
            ]
        )
            .prop_map(|(i, b)| Mutation::Insert(i, b)),
        any::<usize>().prop_map(Mutation::Delete),
    ]
}

fn apply(msg: &mut Vec<u8>, m: &Mutation) {
    let n = msg.len().max(1);
    match *m {
        Mutation::Flip(i, b) => {
            if !msg.is_empty() {
                msg[i % n] ^= b | 1;
            }
        }
        Mutation::Truncate(i) => msg.truncate(i % n),
        Mutation::Insert(i, b) => msg.insert(i % (msg.len() + 1), b),
        Mutation::Delete(i) => {
            if !msg.is_empty() {
                msg.remove(i % n);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        parse_everything(&bytes);
    }

    #[test]
    fn sexp_like_bytes_never_panic(s in "[()\" a-z0-9.\\-]{0,200}") {
        parse_everything(s.as_bytes());
    }

    #[test]
    fn mutated_real_messages_never_panic(
        which in any::<usize>(),
        mutations in proptest::collection::vec(mutation(), 1..6),
    ) {
        let corpus = corpus();
        let mut msg = corpus[which % corpus.len()].clone();
        for m in &mutations {
            apply(&mut msg, m);
        }
        parse_everything(&msg);
    }
}

#[test]
fn every_truncation_of_a_see_is_an_error() {
    let see = data("v19/see_v19.txt");
    let see = see.trim().as_bytes();
    for cut in 0..see.len() {
        assert!(See::parse(&see[..cut]).is_err(), "cut at {cut}");
        assert!(ServerMessage::parse(&see[..cut]).is_err(), "cut at {cut}");
    }
    assert!(See::parse(see).is_ok());
}
