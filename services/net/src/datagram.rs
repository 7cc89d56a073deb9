//! What client and server share: the receive buffer size, NUL handling, a reader thread that
//! turns a blocking socket into channel events, and the crate's one protocol ↔ simulator side
//! conversion.

use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::sync::Arc;
use std::time::Duration;

/// rcssserver's maximum message size (reference §4.3); one more byte for the terminator.
pub const MAX_DATAGRAM: usize = 8192 + 1;

/// How often a reader thread looks at its stop flag.
const READ_POLL: Duration = Duration::from_millis(20);

/// The text of a datagram without the NUL terminator (and anything after it) and without
/// trailing whitespace (the real server ends a few replies with `\n`).
pub fn text_of(bytes: &[u8]) -> &[u8] {
    let end = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
    let mut t = &bytes[..end];
    while let [rest @ .., last] = t {
        if last.is_ascii_whitespace() {
            t = rest;
        } else {
            break;
        }
    }
    t
}

/// Lossy UTF-8 of a datagram's text, for logs.
pub fn show(bytes: &[u8]) -> String {
    String::from_utf8_lossy(text_of(bytes)).into_owned()
}

/// One received datagram, tagged with the socket it came in on.
#[derive(Debug)]
pub struct Received<T> {
    /// Which socket.
    pub port: T,
    /// Sender address.
    pub from: SocketAddr,
    /// The bytes as received.
    pub bytes: Vec<u8>,
}

/// Spawns a thread that reads `socket` until `stop` is set, sending every datagram through
/// `tx` wrapped by `wrap`. Ends by itself when the receiving side is gone.
pub fn spawn_reader<T, E, F>(
    socket: Arc<UdpSocket>,
    port: T,
    tx: Sender<E>,
    stop: Arc<AtomicBool>,
    wrap: F,
) -> std::io::Result<std::thread::JoinHandle<()>>
where
    T: Copy + Send + 'static,
    E: Send + 'static,
    F: Fn(Received<T>) -> E + Send + 'static,
{
    socket.set_read_timeout(Some(READ_POLL))?;
    std::thread::Builder::new()
        .name("touchline-net-reader".to_string())
        .spawn(move || {
            let mut buf = vec![0u8; MAX_DATAGRAM];
            while !stop.load(Ordering::Relaxed) {
                match socket.recv_from(&mut buf) {
                    Ok((n, from)) => {
                        let event = wrap(Received {
                            port,
                            from,
                            bytes: buf[..n].to_vec(),
                        });
                        if tx.send(event).is_err() {
                            return;
                        }
                    }
                    Err(e)
                        if matches!(
                            e.kind(),
                            std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                        ) => {}
                    // ICMP port-unreachable from a vanished peer shows up as a receive error
                    // on some systems; it concerns one peer, not this socket.
                    Err(e) => tracing::debug!(error = %e, "udp receive error"),
                }
            }
        })
}

/// The protocol's side of a simulator (and agent) side: the crate's one conversion of the pair.
pub(crate) fn proto_side(side: touchline_sim::Side) -> touchline_protocol::Side {
    match side {
        touchline_sim::Side::Left => touchline_protocol::Side::Left,
        touchline_sim::Side::Right => touchline_protocol::Side::Right,
    }
}

/// The simulator's (and agent's) side of a protocol side.
pub(crate) fn sim_side(side: touchline_protocol::Side) -> touchline_sim::Side {
    match side {
        touchline_protocol::Side::Left => touchline_sim::Side::Left,
        touchline_protocol::Side::Right => touchline_sim::Side::Right,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_strips_terminator_and_newline() {
        assert_eq!(text_of(b"(ok recover)\n\0"), b"(ok recover)");
        assert_eq!(text_of(b"(think)\0junk"), b"(think)");
        assert_eq!(text_of(b"(think)"), b"(think)");
        assert_eq!(text_of(b""), b"");
    }
}
