//! One UDP conversation with a server: send the first datagram to the public port, then follow
//! the port the server answers from (rcssserver replies from a dedicated port per client and
//! enforces it for v8+ clients, reference §4.3).

use super::ClientError;
use crate::datagram::MAX_DATAGRAM;
use std::net::{IpAddr, Ipv4Addr, Ipv6Addr, SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

/// A client socket and the server address it currently talks to.
pub(crate) struct Link {
    socket: UdpSocket,
    /// The public port the first datagram went to.
    public: SocketAddr,
    /// The dedicated port, once the server answered.
    peer: Option<SocketAddr>,
    buf: Vec<u8>,
}

impl Link {
    /// A socket on an ephemeral port of the same address family as `server`.
    pub(crate) fn open(server: SocketAddr) -> Result<Link, ClientError> {
        let any = match server.ip() {
            IpAddr::V4(_) => IpAddr::V4(Ipv4Addr::UNSPECIFIED),
            IpAddr::V6(_) => IpAddr::V6(Ipv6Addr::UNSPECIFIED),
        };
        let socket =
            UdpSocket::bind(SocketAddr::new(any, 0)).map_err(|source| ClientError::Io {
                what: format!("binding a UDP socket to talk to {server}"),
                source,
            })?;
        Ok(Link {
            socket,
            public: server,
            peer: None,
            buf: vec![0u8; MAX_DATAGRAM],
        })
    }

    /// A second handle on the same socket and server port (for a receiving thread).
    pub(crate) fn try_clone(&self) -> Result<Link, ClientError> {
        Ok(Link {
            socket: self.socket.try_clone().map_err(|source| ClientError::Io {
                what: "cloning a UDP socket".to_string(),
                source,
            })?,
            public: self.public,
            peer: self.peer,
            buf: vec![0u8; MAX_DATAGRAM],
        })
    }

    /// Where datagrams go now: the dedicated port once known, else the public port.
    pub(crate) fn target(&self) -> SocketAddr {
        self.peer.unwrap_or(self.public)
    }

    /// Sends `text` with the NUL terminator v8+ clients must add.
    pub(crate) fn send(&self, text: &str) -> Result<(), ClientError> {
        let mut bytes = Vec::with_capacity(text.len() + 1);
        bytes.extend_from_slice(text.as_bytes());
        bytes.push(0);
        let to = self.target();
        tracing::trace!(%to, text, "send");
        self.socket
            .send_to(&bytes, to)
            .map(|_| ())
            .map_err(|source| ClientError::Io {
                what: format!("sending `{text}` to {to}"),
                source,
            })
    }

    /// The next datagram from the server within `timeout`, or `None` when none came.
    /// The first answer fixes the dedicated port; datagrams from other hosts are dropped.
    pub(crate) fn recv(&mut self, timeout: Duration) -> Result<Option<Vec<u8>>, ClientError> {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            // A zero read timeout means "block forever" to the OS: keep at least 1 ms.
            let t = left.max(Duration::from_millis(1));
            self.socket
                .set_read_timeout(Some(t))
                .map_err(|source| ClientError::Io {
                    what: "setting the read timeout".to_string(),
                    source,
                })?;
            match self.socket.recv_from(&mut self.buf) {
                Ok((n, from)) => {
                    let expected = match self.peer {
                        Some(p) => from == p,
                        None => from.ip() == self.public.ip() || self.public.ip().is_unspecified(),
                    };
                    if !expected {
                        tracing::debug!(%from, "dropped a datagram from an unknown sender");
                        continue;
                    }
                    if self.peer.is_none() {
                        tracing::debug!(public = %self.public, dedicated = %from, "server answered");
                        self.peer = Some(from);
                    }
                    return Ok(Some(self.buf[..n].to_vec()));
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    continue
                }
                // ICMP port unreachable (no server yet) surfaces here on Linux: keep waiting
                // until the timeout decides.
                Err(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => {
                    std::thread::sleep(Duration::from_millis(5).min(left));
                    continue;
                }
                Err(source) => {
                    return Err(ClientError::Io {
                        what: format!("receiving from {}", self.target()),
                        source,
                    })
                }
            }
        }
    }
}
