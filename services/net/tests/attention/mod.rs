//! `say` and `attentionto` on our server over real UDP: counted as rcssserver counts them,
//! shown in the player's sense_body, the monitors' `show` and the `.rcg`.

use crate::raw::RawClient;
use std::net::UdpSocket;
use touchline_net::{GameLogConfig, Server, ServerConfig, Timing};
use touchline_protocol::{parse_rcg, parse_rcg_line, RcgLine, RcgPlayer, Side};

/// A shown player's attention target and its say and attentionto counts.
#[track_caller]
fn check_shown(p: &RcgPlayer, attention: Option<(Side, u8)>, say: u32, attentionto: u32) {
    assert_eq!(
        (p.attention, p.counts[7], p.counts[10]),
        (attention, say, attentionto),
        "{p:?}"
    );
}

/// Player l 1 says twice (a third, longer than `say_msg_size`, is not sent and not
/// counted), attends to itself, to an unknown team and to nobody (all refused silently,
/// uncounted: the next reply is the sense_body), then to l 2: its next sense_body has `(say 2)` and
/// `(focus (target l 2) (count 1))`, and the monitor's show and the `.rcg` `(f l 2)` and
/// the counts (c ... 2 ... 1 ...).
#[test]
fn check_say_and_attentionto_reach_sense_body_the_monitor_and_the_rcg() {
    let logs = tempfile::tempdir().unwrap();
    let config = ServerConfig {
        timing: Timing::Manual,
        game_log: Some(GameLogConfig {
            dir: logs.path().to_path_buf(),
            fixed_name: Some("focus".to_string()),
            text_log: false,
        }),
        ..ServerConfig::default()
    };
    let server = Server::from_sockets(
        UdpSocket::bind("127.0.0.1:0").unwrap(),
        UdpSocket::bind("127.0.0.1:0").unwrap(),
        config,
    )
    .spawn()
    .unwrap();
    let mut mon = RawClient::new(server.player_addr());
    mon.send("(dispinit version 5)");
    mon.recv_until("(show 0 ");
    let mut me = RawClient::new(server.player_addr());
    me.send("(init Alpha (version 19))");
    assert!(me.recv().starts_with("(init l 1 "));
    me.recv_until("(ok synch_see)");
    let mut mate = RawClient::new(server.player_addr());
    mate.send("(init Alpha (version 19))");
    assert!(mate.recv().starts_with("(init l 2 "));
    mate.recv_until("(ok synch_see)");
    for cmd in [
        "(say \"hello\")",
        "(say \"0123456789a\")",
        "(say \"hi there\")",
        "(attentionto our 1)",
        "(attentionto Gamma 2)",
        "(attentionto opp 1)",
        "(attentionto l 12)",
        "(attentionto l 2)",
    ] {
        me.send(cmd);
    }
    // The explicit sense_body answers after the commands before it on the same port.
    me.send("(sense_body)");
    let asked = me.recv();
    assert!(asked.starts_with("(sense_body 0 "), "{asked}");
    assert!(asked.contains(" (say 2) "), "{asked}");
    assert!(
        asked.contains(" (focus (target l 2) (count 1)) "),
        "{asked}"
    );
    server.tick();
    let sensed = me.recv_until("(sense_body 0 ");
    assert!(sensed.contains(" (say 2) "), "{sensed}");
    assert!(
        sensed.contains(" (focus (target l 2) (count 1)) "),
        "{sensed}"
    );
    // The monitor's show after that step: l 1 attends to l 2, l 2 to nobody.
    let show = mon.recv_until("(show 0 ");
    assert!(
        show.contains(" (f l 2) (c 0 0 0 0 0 0 0 2 0 0 1 0))"),
        "{show}"
    );
    let as_rcg = show.replacen(" (pm 1) (tm Alpha null 0 0)", "", 1);
    let Ok(RcgLine::Show(s)) = parse_rcg_line(&as_rcg) else {
        panic!("not an rcg show: {as_rcg}");
    };
    check_shown(&s.players[0], Some((Side::Left, 2)), 2, 1);
    check_shown(&s.players[1], None, 0, 0);
    // Off counts too; a kick-off and a logged step later the .rcg has it.
    me.send("(attentionto off)");
    me.send("(attentionto r 1)");
    me.send("(attentionto l 2)");
    me.send("(sense_body)");
    let asked = me.recv_until("(sense_body ");
    assert!(
        asked.contains(" (focus (target l 2) (count 3)) "),
        "{asked}"
    );
    mon.send("(dispstart)");
    // The start and the ticks race through the server's one channel: step until the
    // monitor shows the kick-off, then once more.
    let kicked_off = (0..20).any(|_| {
        server.tick();
        mon.recv_until("(show ").contains(" (pm 4) ")
    });
    assert!(kicked_off, "the monitor saw kick_off_l");
    server.tick();
    mon.recv_until("(show ");
    server.shutdown().unwrap();
    let text = std::fs::read_to_string(logs.path().join("focus.rcg")).unwrap();
    let line = text
        .lines()
        .rfind(|l| l.starts_with("(show "))
        .unwrap_or_else(|| panic!("no show in {text:.500}"));
    assert!(
        line.contains(" (f l 2) (c 0 0 0 0 0 0 0 2 0 0 3 0))"),
        "{line}"
    );
    let lines = parse_rcg(&text).unwrap();
    let Some(RcgLine::Show(shown)) = lines.iter().rfind(|l| matches!(l, RcgLine::Show(_))) else {
        panic!("no show in {text:.500}");
    };
    check_shown(&shown.players[0], Some((Side::Left, 2)), 2, 3);
    check_shown(&shown.players[1], None, 0, 0);
}
