//! Fuzzing the daemon's parsers through its real socket: query strings, path ids and JSON bodies
//! on every route, and messages on a human session's WebSocket, drawn by proptest's seeded
//! runner (bounded: a fixed number of cases, the same ones every run). Each answer must be a
//! 2xx or a 4xx with the API's JSON error, never a 5xx or a dropped connection, and the daemon
//! must be healthy with its catalogue intact afterwards.

// Test code: a failed step should stop the test with its backtrace.
#![allow(clippy::unwrap_used)]

use crate::daemon::{seed_sessions, Daemon};
use futures_util::{SinkExt, StreamExt};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::TestRunner;
use serde_json::Value;
use std::time::Duration;
use tokio_tungstenite::tungstenite::Message;
use touchline_daemon::Config;

/// HTTP requests per run (each a fresh draw; the runner is deterministic, so every run sends
/// the same ones).
const HTTP_CASES: usize = 1500;
/// Human sessions opened and fed fuzzed messages.
const SOCKET_CASES: usize = 24;

/// One fuzzed request.
#[derive(Debug, Clone)]
struct Fuzzed {
    method: &'static str,
    path: String,
    query: String,
    content_type: Option<&'static str>,
    body: Vec<u8>,
}

/// Query keys the API knows, and some it does not.
const KEYS: &[&str] = &[
    "limit", "offset", "kind", "status", "scenario", "seed", "rule_set", "by", "group_by", "since",
    "until", "tag", "token", "cycle_ms", "episodes", "policy", "version", "kind[]", "", "LIMIT",
    "a b", "%ff",
];

/// A hostile value: numbers out of range, signs, floats, empty, unicode, broken
/// percent-encodings, long runs.
fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        "[0-9]{1,25}",
        "-[0-9]{1,6}",
        "[0-9]{1,3}\\.[0-9]{1,3}(e[0-9]{1,3})?",
        Just(String::new()),
        "(agent|human|synthetic|complete|interrupted|deleted|rule|scenario|kind|champion|latest|find-ball|match|dribble-static|retrain)[ A-Z_-]{0,2}",
        "%[0-9a-fA-Fg-z]{0,2}(%[0-9a-fA-F]{2}){0,3}",
        "\\PC{0,12}",
        "[a-z]{200,600}",
    ]
}

fn encode(s: &str) -> String {
    // Percent signs stay as drawn (a broken escape is part of the fuzz); everything else
    // outside the unreserved set is escaped so the URL reaches the daemon as drawn.
    let mut out = String::new();
    for b in s.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~%".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

fn query() -> impl Strategy<Value = String> {
    prop::collection::vec((prop::sample::select(KEYS), value(), any::<bool>()), 0..5).prop_map(
        |pairs| {
            pairs
                .iter()
                .map(|(k, v, bare)| {
                    if *bare {
                        encode(k)
                    } else {
                        format!("{}={}", encode(k), encode(v))
                    }
                })
                .collect::<Vec<_>>()
                .join("&")
        },
    )
}

/// A path id: in range, out of range, negative, a name, garbage.
fn segment() -> impl Strategy<Value = String> {
    prop_oneof![
        "[1-3]",
        "[0-9]{1,25}",
        "-[0-9]{1,4}",
        "(champion|latest|v1|1.0|0x1|1e2)",
        "[a-zA-Z._~-]{1,40}",
        "\\PC{1,6}",
    ]
    .prop_map(|s| encode(&s))
}

const GETS: &[&str] = &[
    "/health",
    "/api/sessions",
    "/api/sessions/{}",
    "/api/sessions/{}/mcap",
    "/api/sessions/{}/rrd",
    "/api/viewer/streams",
    "/api/viewer/streams/{}",
    "/api/live",
    "/api/flaws/stats",
    "/api/rulesets",
    "/api/rulesets/{}",
    "/api/rulesets/{}/text",
    "/api/rulesets/{}/matches",
    "/api/rulesets/{}/diff/{}",
    "/api/evaluations",
    "/api/evaluations/{}",
    "/api/matches",
    "/api/jobs",
    "/api/jobs/{}",
    "/api/nowhere/{}",
    "/sessions",
    "/play",
];

const WRITES: &[(&str, &str)] = &[
    ("POST", "/api/jobs"),
    ("POST", "/api/jobs/{}/cancel"),
    ("POST", "/api/live/agent"),
    ("POST", "/api/live/{}/stop"),
    ("POST", "/api/sessions/{}/view"),
    ("PUT", "/api/rulesets/aliases/{}"),
    ("DELETE", "/api/sessions/{}"),
    ("POST", "/health"),
];

/// JSON that looks like the API's bodies but is wrong in every way a client gets it wrong.
/// Never `"kind": "retrain"` exactly or a well-formed agent session, so the fuzz does not start
/// real work (those paths have their own tests).
fn json_value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        any::<i64>().prop_map(Value::from),
        any::<f64>()
            .prop_map(|f| serde_json::Number::from_f64(f).map_or(Value::Null, Value::Number)),
        value().prop_map(Value::String),
    ];
    leaf.prop_recursive(3, 24, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::Array),
            prop::collection::vec((prop::sample::select(BODY_KEYS), inner), 0..5).prop_map(|kv| {
                Value::Object(kv.into_iter().map(|(k, v)| (k.to_string(), v)).collect())
            }),
        ]
    })
}

const BODY_KEYS: &[&str] = &[
    "kind",
    "params",
    "scenario",
    "seed",
    "episodes",
    "cycle_ms",
    "policy",
    "rule_set",
    "version",
    "learner",
    "evaluation",
    "matches",
    "trials",
    "threads",
    "cv_folds",
    "session_kind",
    "viewer",
    "address",
    "x",
];

fn body() -> impl Strategy<Value = (Option<&'static str>, Vec<u8>)> {
    let content_type = prop_oneof![
        4 => Just(Some("application/json")),
        1 => Just(Some("text/plain")),
        1 => Just(None),
    ];
    let bytes = prop_oneof![
        4 => json_value().prop_map(|v| {
            let mut v = v;
            if v.get("kind").and_then(Value::as_str) == Some("retrain") {
                v["kind"] = Value::from("retrain?");
            }
            if v.get("scenario").is_some() {
                // A real scenario with a well-formed rest would start a live session.
                v["seed"] = Value::from("not a seed");
            }
            v.to_string().into_bytes()
        }),
        1 => "\\PC{0,40}".prop_map(String::into_bytes),
        1 => prop::collection::vec(any::<u8>(), 0..64),
        1 => "\\{\"kind\": ?(\"|[0-9]|\\[|\\{){0,3}".prop_map(String::into_bytes),
    ];
    (content_type, bytes)
}

fn fill(template: &str, ids: &[String]) -> String {
    let mut out = String::new();
    let mut parts = template.split("{}");
    let mut ids = ids.iter();
    if let Some(first) = parts.next() {
        out.push_str(first);
    }
    for p in parts {
        out.push_str(ids.next().map_or("1", |s| s.as_str()));
        out.push_str(p);
    }
    out
}

fn request() -> impl Strategy<Value = Fuzzed> {
    let get = (
        prop::sample::select(GETS),
        prop::collection::vec(segment(), 2),
        query(),
    )
        .prop_map(|(t, ids, query)| Fuzzed {
            method: "GET",
            path: fill(t, &ids),
            query,
            content_type: None,
            body: Vec::new(),
        });
    let write = (
        prop::sample::select(WRITES),
        prop::collection::vec(segment(), 1),
        query(),
        body(),
    )
        .prop_map(|((method, t), ids, query, (content_type, body))| Fuzzed {
            method,
            path: fill(t, &ids),
            query,
            content_type,
            body,
        });
    prop_oneof![3 => get, 2 => write]
}

fn draw<S: Strategy>(runner: &mut TestRunner, s: &S) -> S::Value {
    s.new_tree(runner).unwrap().current()
}

/// Checks one answer: a 2xx, or a 4xx carrying the API's error shape (status, code and a
/// message), or a page's HTML; never a 5xx but the 501 of the viewer routes (this in-process
/// daemon has no rerun bridge: `touchline serve` adds it).
fn check_answer(req: &Fuzzed, status: u16, content_type: &str, body: &[u8]) {
    let bridge = req.path.ends_with("/rrd") || req.path.ends_with("/view");
    assert!(
        status < 500 || (status == 501 && bridge),
        "{req:?} got {status}: {}",
        String::from_utf8_lossy(body)
    );
    if status >= 400 && !content_type.starts_with("text/html") {
        let v: Value = serde_json::from_slice(body).unwrap_or_else(|e| {
            panic!(
                "{req:?} got {status} without a JSON error ({e}): {}",
                String::from_utf8_lossy(body)
            )
        });
        assert_eq!(v["error"]["status"], status, "{req:?}: {v}");
        assert!(
            v["error"]["code"].as_str().is_some_and(|c| !c.is_empty()),
            "{req:?}: {v}"
        );
        assert!(
            v["error"]["message"]
                .as_str()
                .is_some_and(|m| !m.is_empty()),
            "{req:?}: {v}"
        );
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn fuzzed_queries_bodies_and_socket_messages_get_answers_never_a_crash() {
    let dir = tempfile::tempdir().unwrap();
    let sessions = seed_sessions(dir.path(), 300).await;
    assert!(sessions >= 1);
    let mut config = Config::for_data_dir(dir.path());
    config.limits.max_body_bytes = 4096;
    let daemon = Daemon::start(config).await;
    let client = reqwest::Client::builder()
        .timeout(Duration::from_secs(60))
        .build()
        .unwrap();
    let (_, before) = crate::daemon::get(&client, &format!("{}/api/sessions", daemon.base)).await;

    let mut runner = TestRunner::deterministic();
    let strategy = request();
    let mut statuses = std::collections::BTreeMap::<u16, usize>::new();
    for _ in 0..HTTP_CASES {
        let req = draw(&mut runner, &strategy);
        let url = if req.query.is_empty() {
            format!("{}{}", daemon.base, req.path)
        } else {
            format!("{}{}?{}", daemon.base, req.path, req.query)
        };
        let method = reqwest::Method::from_bytes(req.method.as_bytes()).unwrap();
        let mut rb = client.request(method, &url);
        if let Some(ct) = req.content_type {
            rb = rb.header("content-type", ct);
        }
        if !req.body.is_empty() {
            rb = rb.body(req.body.clone());
        }
        let r = rb
            .send()
            .await
            .unwrap_or_else(|e| panic!("{req:?}: no answer: {e}"));
        let status = r.status().as_u16();
        let ct = r
            .headers()
            .get("content-type")
            .and_then(|v| v.to_str().ok())
            .unwrap_or("")
            .to_string();
        let body = r.bytes().await.unwrap();
        check_answer(&req, status, &ct, &body);
        *statuses.entry(status).or_default() += 1;
    }
    // The fuzz reached past the parsers: some answers were refusals of each kind and some
    // were served.
    assert!(statuses.get(&400).is_some_and(|n| *n > 20), "{statuses:?}");
    assert!(statuses.get(&404).is_some_and(|n| *n > 5), "{statuses:?}");
    assert!(statuses.get(&200).is_some_and(|n| *n > 20), "{statuses:?}");

    // Human sessions fed fuzzed messages: each either plays on or is closed with a code that
    // names the problem (1003 binary, 1007 bad message, 1008 flood, 1009 too large).
    let message = prop_oneof![
        3 => json_value().prop_map(|v| Message::Text(v.to_string().into())),
        2 => "\\{\"action\": \"(kick60|kick99|dash60|dash99|turn10|turnminus10|none|KICK60|kick 60|)\"\\}"
            .prop_map(|s| Message::Text(s.into())),
        1 => "\\PC{0,30}".prop_map(|s| Message::Text(s.into())),
        1 => prop::collection::vec(any::<u8>(), 0..32).prop_map(|b| Message::Binary(b.into())),
        1 => "[a-z]{5000,6000}".prop_map(|s| Message::Text(s.into())),
    ];
    let mut closes = std::collections::BTreeMap::<u16, usize>::new();
    for k in 0..SOCKET_CASES {
        let url = format!(
            "ws://{}/api/live/human?scenario=find-ball&seed={}&cycle_ms=20&episodes=1",
            daemon.addr,
            k + 1
        );
        let (mut ws, _) = tokio_tungstenite::connect_async(url).await.unwrap();
        let mut closed = None;
        for _ in 0..6 {
            let m = draw(&mut runner, &message);
            if ws.send(m).await.is_err() {
                break;
            }
        }
        // Read until the server closes (a bad message) or 40 more messages came (it played on).
        let mut seen = 0;
        while seen < 40 {
            match tokio::time::timeout(Duration::from_secs(30), ws.next()).await {
                Ok(Some(Ok(Message::Close(frame)))) => {
                    closed = frame.map(|f| (u16::from(f.code), f.reason.to_string()));
                    break;
                }
                Ok(Some(Ok(_))) => seen += 1,
                Ok(Some(Err(_))) | Ok(None) => break,
                Err(_) => panic!("socket {k}: no message for 30 s"),
            }
        }
        match closed {
            Some((code, reason)) => {
                assert!(
                    [1000, 1003, 1007, 1008, 1009].contains(&code),
                    "socket {k}: closed with {code} {reason}"
                );
                assert!(
                    !reason.is_empty(),
                    "socket {k}: close {code} without a reason"
                );
                *closes.entry(code).or_default() += 1;
            }
            None => {
                let _ = ws.close(None).await;
                *closes.entry(0).or_default() += 1;
            }
        }
    }
    assert!(closes.get(&1007).is_some_and(|n| *n > 0), "{closes:?}");
    eprintln!("fuzz: HTTP statuses {statuses:?}; socket closes (0: played on) {closes:?}");

    // Still healthy, and nothing stored before was touched.
    let (status, health) = crate::daemon::get(&client, &format!("{}/health", daemon.base)).await;
    assert_eq!(status, 200, "{health}");
    assert_eq!(health["status"], "ok", "{health}");
    let (_, after) =
        crate::daemon::get(&client, &format!("{}/api/sessions?limit=500", daemon.base)).await;
    for s in before["sessions"].as_array().unwrap() {
        let now = after["sessions"]
            .as_array()
            .unwrap()
            .iter()
            .find(|a| a["id"] == s["id"])
            .unwrap_or_else(|| panic!("session {} lost", s["id"]));
        assert_eq!(now["status"], s["status"], "{now}");
        assert_eq!(now["cycles"], s["cycles"], "{now}");
    }
    daemon.shutdown().await;
}
