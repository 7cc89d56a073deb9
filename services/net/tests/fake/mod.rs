//! A scripted stand-in server for the client's bad-input tests: it answers the init from a
//! dedicated socket, then plays synch-mode cycles from the captured v19 messages with garbage
//! mixed in, or goes silent.

use std::net::{SocketAddr, UdpSocket};
use std::thread::JoinHandle;
use std::time::Duration;

const SENSE_BODY_V19: &str = include_str!("../data/sense_body_v19.txt");
const SEE_V19: &str = include_str!("../data/see_v19.txt");

pub enum Script {
    /// `cycles` synch cycles, each with an unknown message and a truncated see.
    Garbage { cycles: u32 },
    /// Answer the init, then never speak again.
    GoSilent,
}

#[derive(Debug, Default)]
pub struct Report {
    /// `(done)`s received.
    pub dones: u32,
    /// Every datagram after the init reached the dedicated socket, none the public one.
    pub all_on_dedicated_port: bool,
}

pub struct FakeServer {
    addr: SocketAddr,
    thread: JoinHandle<Report>,
}

fn send(s: &UdpSocket, to: SocketAddr, text: &str) {
    let mut b = text.as_bytes().to_vec();
    b.push(0);
    s.send_to(&b, to).unwrap();
}

fn recv(s: &UdpSocket) -> Option<(String, SocketAddr)> {
    let mut buf = vec![0u8; 9000];
    let (n, from) = s.recv_from(&mut buf).ok()?;
    let end = buf[..n].iter().position(|&b| b == 0).unwrap_or(n);
    Some((String::from_utf8_lossy(&buf[..end]).into_owned(), from))
}

impl FakeServer {
    pub fn start(script: Script) -> Self {
        let public = UdpSocket::bind("127.0.0.1:0").unwrap();
        public
            .set_read_timeout(Some(Duration::from_secs(3)))
            .unwrap();
        let addr = public.local_addr().unwrap();
        let thread = std::thread::spawn(move || {
            let mut report = Report::default();
            let Some((init, client)) = recv(&public) else {
                return report;
            };
            assert!(init.starts_with("(init Touchline"), "{init}");
            let dedicated = UdpSocket::bind("127.0.0.1:0").unwrap();
            dedicated
                .set_read_timeout(Some(Duration::from_secs(3)))
                .unwrap();
            send(&dedicated, client, "(init l 1 before_kick_off)");
            let Script::Garbage { cycles } = script else {
                // Stay silent until the client gives up (its timeout is shorter than ours).
                let _ = recv(&dedicated);
                return report;
            };
            send(&dedicated, client, "(ok synch_see)");
            report.all_on_dedicated_port = true;
            for cycle in 0..cycles {
                let body = SENSE_BODY_V19.trim().replacen(
                    "(sense_body 0",
                    &format!("(sense_body {cycle}"),
                    1,
                );
                let see = SEE_V19
                    .trim()
                    .replacen("(see 0", &format!("(see {cycle}"), 1);
                send(&dedicated, client, "(fullstate 3 (pmode play_on))");
                send(&dedicated, client, &body);
                send(&dedicated, client, &see[..see.len() / 2]);
                send(&dedicated, client, "(think)");
                loop {
                    public.set_nonblocking(true).unwrap();
                    if recv(&public).is_some() {
                        report.all_on_dedicated_port = false;
                    }
                    public.set_nonblocking(false).unwrap();
                    let Some((text, _)) = recv(&dedicated) else {
                        return report;
                    };
                    if text.contains("(done)") {
                        report.dones += 1;
                        break;
                    }
                }
            }
            // The client's bye.
            let _ = recv(&dedicated);
            report
        });
        Self { addr, thread }
    }

    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    pub fn finish(self) -> Report {
        self.thread.join().unwrap()
    }
}
