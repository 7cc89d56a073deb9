//! A hand-driven UDP client for poking the server: sends text, reads replies as text, and
//! follows the dedicated port like a real client.

use std::net::{SocketAddr, UdpSocket};
use std::time::Duration;

/// How long a test waits for a reply before failing.
const REPLY_TIMEOUT: Duration = Duration::from_secs(3);

pub struct RawClient {
    socket: UdpSocket,
    public: SocketAddr,
    peer: Option<SocketAddr>,
}

impl RawClient {
    pub fn new(server: SocketAddr) -> Self {
        let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
        socket.set_read_timeout(Some(REPLY_TIMEOUT)).unwrap();
        Self {
            socket,
            public: server,
            peer: None,
        }
    }

    /// The dedicated port the server answered from.
    pub fn peer(&self) -> SocketAddr {
        self.peer.expect("the server answered")
    }

    pub fn send(&self, text: &str) {
        let mut b = text.as_bytes().to_vec();
        b.push(0);
        self.socket
            .send_to(&b, self.peer.unwrap_or(self.public))
            .unwrap();
    }

    /// The next datagram as text, without the NUL terminator and trailing newline.
    pub fn recv(&mut self) -> String {
        self.recv_raw().trim_end().to_string()
    }

    /// The next datagram as sent: the text up to the NUL terminator, newline included.
    pub fn recv_raw(&mut self) -> String {
        let mut buf = vec![0u8; 9000];
        let (n, from) = self
            .socket
            .recv_from(&mut buf)
            .expect("a reply within the timeout");
        self.peer.get_or_insert(from);
        let end = buf[..n].iter().position(|&b| b == 0).unwrap_or(n);
        String::from_utf8_lossy(&buf[..end]).to_string()
    }

    /// The next datagram as text, or None when the server sends nothing within the timeout
    /// (it stopped).
    pub fn try_recv(&mut self) -> Option<String> {
        let mut buf = vec![0u8; 9000];
        let (n, from) = self.socket.recv_from(&mut buf).ok()?;
        self.peer.get_or_insert(from);
        let end = buf[..n].iter().position(|&b| b == 0).unwrap_or(n);
        Some(String::from_utf8_lossy(&buf[..end]).trim_end().to_string())
    }

    pub fn recv_n(&mut self, n: usize) -> Vec<String> {
        (0..n).map(|_| self.recv()).collect()
    }

    /// Skips datagrams until one starts with `prefix`, and returns it.
    pub fn recv_until(&mut self, prefix: &str) -> String {
        for _ in 0..1000 {
            let m = self.recv();
            if m.starts_with(prefix) {
                return m;
            }
        }
        panic!("no message starting with {prefix}");
    }

    /// Every datagram that arrives within `wait` of the previous one (or of the call), as
    /// sent (newline kept).
    pub fn drain(&mut self, wait: Duration) -> Vec<String> {
        self.socket.set_read_timeout(Some(wait)).unwrap();
        let mut out = Vec::new();
        let mut buf = vec![0u8; 9000];
        while let Ok((n, from)) = self.socket.recv_from(&mut buf) {
            self.peer.get_or_insert(from);
            let end = buf[..n].iter().position(|&b| b == 0).unwrap_or(n);
            out.push(String::from_utf8_lossy(&buf[..end]).to_string());
        }
        self.socket.set_read_timeout(Some(REPLY_TIMEOUT)).unwrap();
        out
    }
}
