//! Test fixtures shared by the subcommands' unit tests: the embedded simulator served over UDP.

use std::net::UdpSocket;
use touchline_net::{Server, ServerConfig, ServerHandle, Timing};

/// The embedded simulator served in synch mode on ephemeral loopback ports.
pub fn synch_server() -> ServerHandle {
    Server::from_sockets(
        UdpSocket::bind("127.0.0.1:0").expect("player socket"),
        UdpSocket::bind("127.0.0.1:0").expect("trainer socket"),
        ServerConfig {
            timing: Timing::Synch,
            ..ServerConfig::default()
        },
    )
    .spawn()
    .expect("serving the simulator")
}
