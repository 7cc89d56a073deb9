//! Test fixtures shared by the subcommands' unit tests: the embedded simulator served over UDP.

use std::net::UdpSocket;
use touchline_net::{Server, ServerConfig, ServerHandle, Timing};

/// The embedded simulator served in synch mode on ephemeral loopback ports.
pub fn synch_server() -> ServerHandle {
    synch_server_with(&[])
}

/// [`synch_server`] started with rcssserver's `server::NAME=VALUE` options `options`
/// (`("fullstate_l", "1")`).
pub fn synch_server_with(options: &[(&str, &str)]) -> ServerHandle {
    Server::from_sockets(
        UdpSocket::bind("127.0.0.1:0").expect("player socket"),
        UdpSocket::bind("127.0.0.1:0").expect("trainer socket"),
        ServerConfig {
            timing: Timing::Synch,
            params: touchline_net::ParamOverrides::server_options(options),
            ..ServerConfig::default()
        },
    )
    .spawn()
    .expect("serving the simulator")
}
