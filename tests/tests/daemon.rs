//! The daemon end to end: started in-process on 127.0.0.1:0 in a temp dir (retrain through
//! the API, the registry, matches and flaw stats read back, live agent and human sessions, bad
//! input), and as a child process killed with `kill -9` in the middle of a job, whose restart
//! resumes the job without losing anything recorded.

// Test code: a failed step should stop the test with its backtrace, helpers included.
#![allow(clippy::unwrap_used)]

use futures_util::{SinkExt, StreamExt};
use serde_json::{json, Value};
use std::io::{BufRead, BufReader};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use tokio_tungstenite::tungstenite::client::IntoClientRequest;
use tokio_tungstenite::tungstenite::protocol::frame::coding::CloseCode;
use tokio_tungstenite::tungstenite::Message;
use touchline_app::demonstrations::{record_demonstrations, DemonstrationPlan};
use touchline_daemon::{Config, Listeners};
use touchline_store::schema::{ActionLabel, SessionKind};
use touchline_store::{
    read_percept_actions, testing, ReadMode, SessionFilter, SessionStatus, Store,
};

/// A generous bound for anything the tests wait for (debug builds on two busy cores).
const DEADLINE: Duration = Duration::from_secs(240);

pub(crate) struct Daemon {
    pub(crate) base: String,
    pub(crate) addr: SocketAddr,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    task: tokio::task::JoinHandle<Result<(), touchline_app::AppError>>,
}

impl Daemon {
    pub(crate) async fn start(config: Config) -> Daemon {
        let listeners = Listeners {
            http: tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap(),
        };
        let addr = listeners.http_addr().unwrap();
        let (tx, rx) = tokio::sync::oneshot::channel::<()>();
        let task = tokio::spawn(touchline_daemon::run(config, listeners, async {
            let _ = rx.await;
        }));
        Daemon {
            base: format!("http://{addr}"),
            addr,
            stop: Some(tx),
            task,
        }
    }

    pub(crate) async fn shutdown(mut self) {
        if let Some(tx) = self.stop.take() {
            let _ = tx.send(());
        }
        let result = tokio::time::timeout(DEADLINE, self.task)
            .await
            .unwrap()
            .unwrap();
        assert!(result.is_ok(), "{result:?}");
    }
}

/// Records synthetic demonstrations into `dir` (no daemon running).
pub(crate) async fn seed_sessions(dir: &Path, instances: u64) -> usize {
    let store = Store::open_at(&testing::location(dir)).await.unwrap();
    let s = store.clone();
    let handle = tokio::runtime::Handle::current();
    let plan = DemonstrationPlan {
        target_instances: instances,
        scenarios: vec![
            touchline_agent::scenario::ScenarioKind::FindBall,
            touchline_agent::scenario::ScenarioKind::DribbleStatic,
        ],
        trials_per_session: 2,
        first_seed: 500,
    };
    let summary =
        tokio::task::spawn_blocking(move || record_demonstrations(&s, &handle, &plan).unwrap())
            .await
            .unwrap();
    store.close().await;
    summary.sessions.len()
}

pub(crate) async fn get(client: &reqwest::Client, url: &str) -> (u16, Value) {
    let r = client.get(url).send().await.unwrap();
    let status = r.status().as_u16();
    let body = r.json::<Value>().await.unwrap_or(Value::Null);
    (status, body)
}

async fn wait_job(client: &reqwest::Client, base: &str, id: i64) -> Value {
    let start = Instant::now();
    loop {
        let (status, job) = get(client, &format!("{base}/api/jobs/{id}")).await;
        assert_eq!(status, 200, "{job}");
        let s = job["status"].as_str().unwrap_or("").to_string();
        if s == "succeeded" || s == "failed" || s == "cancelled" {
            return job;
        }
        assert!(start.elapsed() < DEADLINE, "job {id} still {s}: {job}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

fn retrain_params() -> Value {
    json!({
        "session_kind": "synthetic",
        "learner": { "cv_folds": 3 },
        "evaluation": { "matches": 0, "trials": 3, "threads": 2 },
    })
}

fn error_message(body: &Value) -> String {
    body["error"]["message"].as_str().unwrap_or("").to_string()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn retrain_registry_live_sessions_and_bad_input_through_the_api() {
    let dir = tempfile::tempdir().unwrap();
    let seeded = seed_sessions(dir.path(), 1500).await;
    assert!(seeded >= 1);
    let mut config = test_config(dir.path());
    config.limits.max_body_bytes = 4096;
    let daemon = Daemon::start(config).await;
    let base = daemon.base.clone();
    let client = reqwest::Client::new();

    let (status, health) = get(&client, &format!("{base}/health")).await;
    assert_eq!(status, 200);
    assert_eq!(health["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(health["store"]["status"], "ok");

    // Retrain on demand, through the API.
    let r = client
        .post(format!("{base}/api/jobs"))
        .json(&json!({ "kind": "retrain", "params": retrain_params() }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 201);
    let job: Value = r.json().await.unwrap();
    assert_eq!(job["status"], "queued");
    let job = wait_job(&client, &base, job["id"].as_i64().unwrap()).await;
    assert_eq!(job["status"], "succeeded", "{job}");
    assert_eq!(job["result"]["version"], 1);
    assert_eq!(job["result"]["promoted"], true);

    // The registry.
    let (_, list) = get(&client, &format!("{base}/api/rulesets")).await;
    assert_eq!(list["champion"], 1);
    assert_eq!(list["rule_sets"].as_array().unwrap().len(), 1);
    let (status, champ) = get(&client, &format!("{base}/api/rulesets/champion")).await;
    assert_eq!(status, 200);
    let rs = &champ["rule_set"];
    assert_eq!(rs["version"], 1);
    assert_eq!(rs["aliases"], json!(["champion"]));
    assert!(rs["instances"].as_u64().unwrap() >= 1500, "{rs}");
    assert!(rs["rule_count"].as_u64().unwrap() >= 1);
    let acc = rs["cv_accuracy"].as_f64().unwrap();
    assert!(acc > 0.3 && acc <= 1.0, "{acc}");
    assert_eq!(rs["content_hash"].as_str().unwrap().len(), 64);
    assert_eq!(rs["dataset_sessions"].as_array().unwrap().len(), seeded);
    assert!(champ["rules_text"]
        .as_str()
        .unwrap()
        .starts_with("PART decision list"));
    let text = client
        .get(format!("{base}/api/rulesets/1/text"))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert_eq!(text, champ["rules_text"].as_str().unwrap());

    // Its evaluation matches: fixed seeds 1..=3 in dribble-static, each a recorded session.
    let (_, matches) = get(&client, &format!("{base}/api/rulesets/1/matches")).await;
    let matches = matches["matches"].as_array().unwrap().clone();
    let mut seeds: Vec<u64> = matches
        .iter()
        .map(|m| m["seed"].as_u64().unwrap())
        .collect();
    seeds.sort();
    assert_eq!(seeds, vec![1, 2, 3]);
    for m in &matches {
        assert_eq!(m["scenario"], "dribble-static");
        let gd = m["goals_for"].as_f64().unwrap() - m["goals_against"].as_f64().unwrap();
        assert_eq!(m["score"].as_f64().unwrap(), gd);
        let sid = m["session_id"].as_i64().unwrap();
        let (status, s) = get(&client, &format!("{base}/api/sessions/{sid}")).await;
        assert_eq!(status, 200);
        assert_eq!(s["session"]["kind"], "agent");
        assert_eq!(s["session"]["rule_set_version"], 1);
        assert_eq!(s["session"]["status"], "complete");
        assert_eq!(
            s["session"]["cycles"].as_u64().unwrap(),
            m["cycles"].as_u64().unwrap()
        );
    }
    let eval_id = job["result"]["evaluation"].as_i64().unwrap();
    let (_, eval) = get(&client, &format!("{base}/api/evaluations/{eval_id}")).await;
    assert_eq!(eval["evaluation"]["status"], "complete");
    assert_eq!(eval["evaluation"]["summary"]["decision"], "promote");
    assert_eq!(eval["matches"].as_array().unwrap().len(), 3);

    // Flaw stats by version hold version 1 with its evaluation cycles.
    let (status, stats) = get(
        &client,
        &format!("{base}/api/flaws/stats?by=version&session_kind=agent"),
    )
    .await;
    assert_eq!(status, 200, "{stats}");
    let v1 = stats["stats"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["key"] == 1)
        .cloned()
        .unwrap_or_else(|| panic!("no version 1 in {stats}"));
    let cycles: u64 = matches.iter().map(|m| m["cycles"].as_u64().unwrap()).sum();
    assert_eq!(v1["cycles"].as_u64().unwrap(), cycles);
    let flaws: u64 = matches.iter().map(|m| m["flaws"].as_u64().unwrap()).sum();
    assert_eq!(v1["flaws"].as_u64().unwrap(), flaws);

    // Sessions: filters, paging, MCAP download.
    let (_, agent) = get(&client, &format!("{base}/api/sessions?kind=agent&limit=2")).await;
    assert_eq!(agent["sessions"].as_array().unwrap().len(), 2);
    let (_, page2) = get(
        &client,
        &format!("{base}/api/sessions?kind=agent&limit=2&offset=2"),
    )
    .await;
    assert_eq!(page2["sessions"].as_array().unwrap().len(), 1);
    let sid = matches[0]["session_id"].as_i64().unwrap();
    let bytes = client
        .get(format!("{base}/api/sessions/{sid}/mcap"))
        .send()
        .await
        .unwrap()
        .bytes()
        .await
        .unwrap();
    assert!(bytes.starts_with(b"\x89MCAP0\r\n"));

    // A second retrain on the same data trains the same rules: no new version, not promoted.
    let r = client
        .post(format!("{base}/api/jobs"))
        .json(&json!({ "kind": "retrain", "params": retrain_params() }))
        .send()
        .await
        .unwrap();
    let job2: Value = r.json().await.unwrap();
    let job2 = wait_job(&client, &base, job2["id"].as_i64().unwrap()).await;
    assert_eq!(job2["status"], "succeeded", "{job2}");
    assert_eq!(job2["result"]["version"], 1);
    assert_eq!(job2["result"]["reused_version"], true);
    assert_eq!(job2["result"]["episodes_played"], 0);
    let (_, d) = get(&client, &format!("{base}/api/rulesets/1/diff/champion")).await;
    assert_eq!(
        (d["added"].as_u64(), d["removed"].as_u64()),
        (Some(0), Some(0))
    );

    bad_input(&client, &base).await;
    live_agent_session(&client, &base).await;
    human_session(&client, &daemon.addr, &base, dir.path()).await;
    misbehaving_sockets(&client, &daemon.addr, &base).await;
    flawed_human_session(&client, &daemon.addr, &base, dir.path()).await;
    origin_policy(&client, &daemon.addr, &base).await;
    missing_and_damaged_recordings(&client, &base, dir.path()).await;

    daemon.shutdown().await;
    // After a clean shutdown nothing is left recording.
    let store = Store::open_at(&testing::location(dir.path()))
        .await
        .unwrap();
    let all = store.sessions(&SessionFilter::default()).await.unwrap();
    assert!(
        all.iter().all(|s| s.status == SessionStatus::Complete),
        "{all:?}"
    );
    store.close().await;
}

/// A recording deleted behind the daemon's back is 410 wherever it is asked for, a damaged
/// one 422, and neither answer shows a path or the operating system's words.
async fn missing_and_damaged_recordings(client: &reqwest::Client, base: &str, dir: &Path) {
    let file = |id: u32| dir.join("mcap").join(format!("session-{id:06}.mcap"));
    std::fs::remove_file(file(1)).unwrap();
    std::fs::write(file(2), b"not an mcap file at all").unwrap();
    let dir_text = dir.display().to_string();
    for (url, code, says) in [
        ("/api/sessions/1/mcap", 410, "session 1's recording is missing: its file was deleted or moved"),
        ("/api/pages/sessions/1/actions", 410, "session 1's recording is missing: its file was deleted or moved"),
        ("/api/pages/sessions/2/actions", 422, "session 2's recording is damaged and cannot be read (the daemon's log has the details)"),
    ] {
        let (status, body) = get(client, &format!("{base}{url}")).await;
        assert_eq!(status, code, "{url}: {body}");
        assert_eq!(error_message(&body), says, "{url}");
        assert!(!body.to_string().contains(&dir_text), "{url} shows a path: {body}");
        assert!(!body.to_string().contains("os error"), "{url}: {body}");
    }
    // The raw bytes of a damaged file are still the user's to download.
    let r = client
        .get(format!("{base}/api/sessions/2/mcap"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 200);
    // A store that answers reads but cannot record is degraded in /health, saying why, and
    // ok again once it can.
    let mcap = dir.join("mcap");
    let aside = dir.join("mcap-aside");
    std::fs::rename(&mcap, &aside).unwrap();
    let (status, health) = get(client, &format!("{base}/health")).await;
    assert_eq!(status, 200, "{health}");
    assert_eq!(health["status"], "degraded", "{health}");
    assert_eq!(health["store"]["status"], "degraded", "{health}");
    assert!(
        health["store"]["problem"]
            .as_str()
            .is_some_and(|p| p.contains("mcap is not writable")),
        "{health}"
    );
    std::fs::rename(&aside, &mcap).unwrap();
    let (_, health) = get(client, &format!("{base}/health")).await;
    assert_eq!(health["store"]["status"], "ok", "{health}");
    assert_eq!(health["store"]["problem"], Value::Null, "{health}");
}

/// Without a token, another site's page can neither write (its `Origin` is refused) nor read
/// through a rebound name (its `Host` is refused); the daemon's own pages and clients that
/// send no `Origin` work as before.
async fn origin_policy(client: &reqwest::Client, addr: &SocketAddr, base: &str) {
    let stop = |origin: Option<String>, host: Option<&str>| {
        let mut r = client.post(format!("{base}/api/live/999999/stop"));
        if let Some(o) = origin {
            r = r.header("origin", o);
        }
        if let Some(h) = host {
            r = r.header("host", h);
        }
        r.send()
    };
    // Another site's form: 403, naming the origin.
    let r = stop(Some("http://evil.example".into()), None)
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 403);
    let body: Value = r.json().await.unwrap();
    assert_eq!(body["error"]["code"], "forbidden");
    assert!(
        error_message(&body).contains("`http://evil.example`"),
        "{body}"
    );
    // `Origin: null` (a sandboxed frame, a file) is not the daemon's page either.
    let r = stop(Some("null".into()), None).await.unwrap();
    assert_eq!(r.status().as_u16(), 403);
    // The daemon's own page (under either loopback name) and the CLI get through to the
    // endpoint, which says there is no such live session.
    for origin in [
        Some(format!("http://{addr}")),
        Some(format!("http://localhost:{}", addr.port())),
        None,
    ] {
        let r = stop(origin.clone(), None).await.unwrap();
        assert_eq!(r.status().as_u16(), 404, "{origin:?}");
    }
    // A WebSocket from another site is refused before the upgrade: nothing is recorded.
    let mut request = format!("ws://{addr}/api/live/human?scenario=find-ball")
        .into_client_request()
        .unwrap();
    request
        .headers_mut()
        .insert("origin", "http://evil.example".parse().unwrap());
    match tokio_tungstenite::connect_async(request).await {
        Err(tokio_tungstenite::tungstenite::Error::Http(response)) => {
            assert_eq!(response.status().as_u16(), 403)
        }
        other => panic!("a cross-origin WebSocket was not refused: {other:?}"),
    }
    // DNS rebinding: a page at evil.example rebound to 127.0.0.1 sends its own name.
    let r = client
        .get(format!("{base}/api/sessions"))
        .header("host", "evil.example")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 403);
    let body: Value = r.json().await.unwrap();
    assert!(error_message(&body).contains("`evil.example`"), "{body}");
    let r = stop(None, Some("evil.example:7878")).await.unwrap();
    assert_eq!(r.status().as_u16(), 403);
    let r = client
        .get(format!("{base}/api/sessions"))
        .header("host", format!("localhost:{}", addr.port()))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 200);
}

async fn bad_input(client: &reqwest::Client, base: &str) {
    let post = |body: &'static str| {
        client
            .post(format!("{base}/api/jobs"))
            .header("content-type", "application/json")
            .body(body)
            .send()
    };
    let r = post("{\"kind\": ").await.unwrap();
    assert_eq!(r.status().as_u16(), 400);
    let body: Value = r.json().await.unwrap();
    assert_eq!(body["error"]["code"], "bad_request");
    assert!(error_message(&body).contains("EOF"), "{body}");
    let r = post("{\"kind\": \"retrain\", \"colour\": 1}")
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 422);
    let body: Value = r.json().await.unwrap();
    assert!(
        error_message(&body).contains("unknown field `colour`"),
        "{body}"
    );
    let r = post("{\"kind\": \"dance\"}").await.unwrap();
    assert_eq!(r.status().as_u16(), 400);
    let body: Value = r.json().await.unwrap();
    assert_eq!(error_message(&body), "job kind `dance`: expected retrain");
    let r = post("{\"kind\": \"retrain\", \"params\": {\"learner\": {\"confidence\": 2}}}")
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 400);
    let big = format!(
        "{{\"kind\": \"retrain\", \"params\": {{\"x\": \"{}\"}}}}",
        "a".repeat(10_000)
    );
    let r = client
        .post(format!("{base}/api/jobs"))
        .header("content-type", "application/json")
        .body(big)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 413);
    let r = client
        .post(format!("{base}/api/jobs"))
        .body("{}")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 415);

    for (url, code, message) in [
        ("/api/jobs/999", 404, "unknown job 999"),
        ("/api/sessions/999", 404, "unknown session 999"),
        (
            "/api/sessions/abc",
            400,
            "session id `abc`: expected a positive integer",
        ),
        (
            "/api/sessions/+1",
            400,
            "session id `+1`: expected a positive integer",
        ),
        (
            "/api/rulesets/0x10",
            400,
            "rule set `0x10`: expected a version number (1, 2, ...) or an alias such as `champion` (a letter, then letters, digits, `-` or `_`)",
        ),
        (
            "/api/sessions?since=2025-02-30",
            400,
            "time `2025-02-30`: expected Unix milliseconds, YYYY-MM-DD or YYYY-MM-DDTHH:MM:SSZ",
        ),
        ("/api/rulesets/7", 404, "unknown rule set version 7"),
        ("/api/rulesets/best", 404, "unknown rule set alias `best`"),
        ("/api/evaluations/5", 404, "unknown evaluation 5"),
        (
            "/api/sessions?kind=robot",
            400,
            "bad session kind `robot`: expected one of human, agent, synthetic, imported",
        ),
        ("/api/sessions?limit=0", 400, "limit 0: expected 1..=500"),
        (
            "/api/flaws/stats?by=colour",
            400,
            "by `colour`: expected version, scenario, kind or rule",
        ),
        ("/api/nothing", 404, "no such endpoint (see docs/api.md)"),
    ] {
        let (status, body) = get(client, &format!("{base}{url}")).await;
        assert_eq!(status, code, "{url}: {body}");
        assert_eq!(error_message(&body), message, "{url}");
    }
    let r = client
        .post(format!("{base}/api/jobs/999/cancel"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 404);
    let r = client
        .post(format!("{base}/api/live/agent"))
        .json(&json!({ "scenario": "penalty" }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 400);
    let body: Value = r.json().await.unwrap();
    assert_eq!(
        error_message(&body),
        "unknown scenario `penalty`: expected find-ball, dribble-static or match"
    );
}

async fn wait_session_complete(client: &reqwest::Client, base: &str, id: i64) -> Value {
    let start = Instant::now();
    loop {
        let (_, s) = get(client, &format!("{base}/api/sessions/{id}")).await;
        if s["session"]["status"] == "complete" && s["live"] == false {
            return s;
        }
        assert!(
            start.elapsed() < DEADLINE,
            "session {id} never completed: {s}"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

async fn live_agent_session(client: &reqwest::Client, base: &str) {
    let r = client
        .post(format!("{base}/api/live/agent"))
        .json(&json!({ "rule_set": "champion", "scenario": "find-ball", "seed": 7 }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 202);
    let info: Value = r.json().await.unwrap();
    assert_eq!(info["rule_set_version"], 1);
    let id = info["session_id"].as_i64().unwrap();
    let s = wait_session_complete(client, base, id).await;
    assert_eq!(s["session"]["kind"], "agent");
    assert_eq!(s["session"]["scenario"], "find-ball");
    assert_eq!(s["session"]["seed"], 7);
    assert_eq!(s["episodes"].as_array().unwrap().len(), 1);
}

async fn human_session(client: &reqwest::Client, addr: &SocketAddr, base: &str, dir: &Path) {
    let url =
        format!("ws://{addr}/api/live/human?scenario=find-ball&seed=3&cycle_ms=100&episodes=1");
    let (mut ws, _) = tokio_tungstenite::connect_async(url).await.unwrap();
    let hello: Value = match ws.next().await.unwrap().unwrap() {
        Message::Text(t) => serde_json::from_str(t.as_str()).unwrap(),
        other => panic!("expected hello, got {other:?}"),
    };
    assert_eq!(hello["type"], "hello");
    assert_eq!(hello["cycle_ms"], 100);
    let id = hello["session_id"].as_i64().unwrap();
    // Answer every percept of cycles 5..=15 with an action (well inside the 100 ms window), then leave.
    let mut sent = Vec::new();
    let mut applied_seen = Vec::new();
    loop {
        let v = next_percept(&mut ws).await;
        let cycle = v["cycle"].as_u64().unwrap();
        applied_seen.push((cycle, v["applied"].as_str().unwrap_or("").to_string()));
        if (5..=15).contains(&cycle) {
            let action = if cycle.is_multiple_of(2) {
                "dash99"
            } else {
                "turn10"
            };
            send_action(&mut ws, action).await;
            sent.push((cycle, action));
        }
        if cycle >= 20 {
            break;
        }
    }
    ws.close(None).await.unwrap();
    let s = wait_session_complete(client, base, id).await;
    assert_eq!(s["session"]["kind"], "human");
    assert_eq!(s["session"]["policy"], "human");
    assert!(s["session"]["cycles"].as_u64().unwrap() >= 21);
    // An action received during cycle t is applied (and recorded) at cycle t + 1.
    let path = PathBuf::from(s["session"]["mcap_path"].as_str().unwrap());
    let path = if path.is_absolute() {
        path
    } else {
        dir.join(path)
    };
    let pairs = read_percept_actions(&path, ReadMode::Strict).unwrap();
    for (cycle, action) in &sent {
        let next = pairs
            .iter()
            .find(|p| u64::from(p.action.cycle) == cycle + 1)
            .unwrap();
        assert_eq!(
            next.action.label,
            ActionLabel::parse(action).unwrap(),
            "cycle {}",
            cycle + 1
        );
    }
    let before = pairs.iter().find(|p| p.action.cycle == 5).unwrap();
    assert_eq!(before.action.label, ActionLabel::None);
    // The percept of cycle t + 1 reports the action applied with it.
    for (cycle, action) in &sent {
        if let Some((_, applied)) = applied_seen.iter().find(|(c, _)| *c == cycle + 1) {
            assert_eq!(applied, action, "cycle {}", cycle + 1);
        }
    }
}

/// A live session's WebSocket, client side.
type Ws =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// The next `percept` message of a human session (hello and other messages skipped).
async fn next_percept(ws: &mut Ws) -> Value {
    loop {
        let Message::Text(t) = ws.next().await.unwrap().unwrap() else {
            continue;
        };
        let v: Value = serde_json::from_str(t.as_str()).unwrap();
        if v["type"] == "percept" {
            return v;
        }
    }
}

/// Sends one discrete action.
async fn send_action(ws: &mut Ws, action: &str) {
    ws.send(Message::Text(
        json!({ "action": action }).to_string().into(),
    ))
    .await
    .unwrap();
}

async fn expect_close(ws: &mut Ws) -> (CloseCode, String) {
    let start = Instant::now();
    loop {
        assert!(start.elapsed() < DEADLINE, "the socket was never closed");
        match ws.next().await {
            Some(Ok(Message::Close(Some(frame)))) => {
                return (frame.code, frame.reason.as_str().to_string())
            }
            Some(Ok(_)) => continue,
            other => panic!("expected a close frame, got {other:?}"),
        }
    }
}

async fn misbehaving_sockets(client: &reqwest::Client, addr: &SocketAddr, base: &str) {
    // A live agent session plays a whole match meanwhile: the bad sockets must not touch it.
    let r = client
        .post(format!("{base}/api/live/agent"))
        .json(&json!({ "scenario": "match", "seed": 5, "episodes": 20 }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 202);
    let bystander = r.json::<Value>().await.unwrap()["session_id"]
        .as_i64()
        .unwrap();
    // Garbage.
    let url = format!("ws://{addr}/api/live/human?cycle_ms=50");
    let (mut ws, _) = tokio_tungstenite::connect_async(&url).await.unwrap();
    ws.send(Message::Text("kick it!".into())).await.unwrap();
    let (code, reason) = expect_close(&mut ws).await;
    assert_eq!(code, CloseCode::Invalid);
    assert!(
        reason.starts_with("bad message: expected {\"action\": ACTION}"),
        "{reason}"
    );
    // Flood: more than 4 messages in one cycle (a slow one, 2 s).
    let url = format!("ws://{addr}/api/live/human?cycle_ms=2000");
    let (mut ws, _) = tokio_tungstenite::connect_async(&url).await.unwrap();
    for _ in 0..10 {
        if ws
            .send(Message::Text(
                json!({"action": "dash60"}).to_string().into(),
            ))
            .await
            .is_err()
        {
            break;
        }
    }
    let (code, reason) = expect_close(&mut ws).await;
    assert_eq!(code, CloseCode::Policy);
    assert_eq!(reason, "flood: more than 4 messages in one cycle");
    // Oversized: a message over `max_message_bytes` (1024).
    let url = format!("ws://{addr}/api/live/human?cycle_ms=50");
    let (mut ws, _) = tokio_tungstenite::connect_async(&url).await.unwrap();
    let big = json!({ "action": "x".repeat(2000) }).to_string();
    ws.send(Message::Text(big.into())).await.unwrap();
    let (code, reason) = expect_close(&mut ws).await;
    assert_eq!(code, CloseCode::Size);
    assert_eq!(reason, "message too large: at most 1024 bytes");
    // A bad request before the upgrade is a plain 400, an unknown parameter too.
    let (status, body) = get(client, &format!("{base}/api/live/human?cycle_ms=1")).await;
    assert_eq!(status, 400, "{body}");
    let (status, body) = get(client, &format!("{base}/api/live/human?colour=red")).await;
    assert_eq!(status, 400, "{body}");
    assert!(error_message(&body).contains("colour"), "{body}");
    // Invalid UTF-8 in a text frame: a close frame that says so (1007), not a dropped line.
    let url = format!("ws://{addr}/api/live/human?cycle_ms=50");
    let (mut ws, _) = tokio_tungstenite::connect_async(&url).await.unwrap();
    use tokio_tungstenite::tungstenite::protocol::frame::coding::{Data, OpCode};
    use tokio_tungstenite::tungstenite::protocol::frame::Frame;
    ws.send(Message::Frame(Frame::message(
        vec![b'{', 0xff, 0xfe, b'}'],
        OpCode::Data(Data::Text),
        true,
    )))
    .await
    .unwrap();
    let (code, reason) = expect_close(&mut ws).await;
    assert_eq!(code, CloseCode::Invalid, "{reason}");
    assert!(reason.starts_with("protocol error: "), "{reason}");
    // The client closes first: the daemon answers its close frame (a clean close, not 1006).
    let (mut ws, _) = tokio_tungstenite::connect_async(&url).await.unwrap();
    let _ = next_percept(&mut ws).await;
    ws.send(Message::Close(None)).await.unwrap();
    let start = Instant::now();
    loop {
        assert!(start.elapsed() < DEADLINE, "the close was never answered");
        match ws.next().await {
            Some(Ok(Message::Close(_))) | None => break,
            Some(Ok(_)) => continue,
            Some(Err(e)) => panic!("the close was not answered cleanly: {e}"),
        }
    }
    // The daemon is still fine, and so is the other session, still playing.
    let (status, _) = get(client, &format!("{base}/health")).await;
    assert_eq!(status, 200);
    let (_, live) = get(client, &format!("{base}/api/live")).await;
    assert!(
        live["live"]
            .as_array()
            .unwrap()
            .iter()
            .any(|l| l["session_id"] == bystander),
        "{live}"
    );
    let r = client
        .post(format!("{base}/api/live/{bystander}/stop"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 202);
    let s = wait_session_complete(client, base, bystander).await;
    assert!(s["session"]["cycles"].as_u64().unwrap() > 0, "{s}");
    // The aborted sessions were finished, not left recording.
    let start = Instant::now();
    loop {
        let (_, humans) = get(client, &format!("{base}/api/sessions?kind=human")).await;
        let humans = humans["sessions"].as_array().unwrap().clone();
        if humans.len() == 6 && humans.iter().all(|s| s["status"] == "complete") {
            break;
        }
        assert!(start.elapsed() < DEADLINE, "{humans:?}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

/// A human who kicks at a ball out of reach for eleven cycles: the detectors run while the
/// session records, and its flaw shows in the API's and the CLI's flaw stats.
async fn flawed_human_session(client: &reqwest::Client, addr: &SocketAddr, base: &str, dir: &Path) {
    let (_, before) = get(
        client,
        &format!("{base}/api/flaws/stats?by=kind&session_kind=human"),
    )
    .await;
    let kick_forever = |stats: &Value| -> Value {
        stats["stats"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["key"] == "kick-forever")
            .cloned()
            .unwrap_or_else(|| panic!("no kick-forever row in {stats}"))
    };
    assert_eq!(kick_forever(&before)["flaws"], 0, "{before}");
    let url =
        format!("ws://{addr}/api/live/human?scenario=find-ball&seed=3&cycle_ms=100&episodes=1");
    let (mut ws, _) = tokio_tungstenite::connect_async(url).await.unwrap();
    let mut id = None;
    loop {
        let Message::Text(t) = ws.next().await.unwrap().unwrap() else {
            continue;
        };
        let v: Value = serde_json::from_str(t.as_str()).unwrap();
        if v["type"] == "hello" {
            id = v["session_id"].as_i64();
            continue;
        }
        if v["type"] != "percept" {
            continue;
        }
        let cycle = v["cycle"].as_u64().unwrap();
        // Kicks sent during cycles 5..=15 are applied at 6..=16; the player never moves, and
        // find-ball puts the ball metres away.
        if (5..=15).contains(&cycle) {
            send_action(&mut ws, "kick99").await;
        }
        if cycle >= 25 {
            break;
        }
    }
    ws.close(None).await.unwrap();
    let id = id.unwrap();
    wait_session_complete(client, base, id).await;
    let (status, after) = get(
        client,
        &format!("{base}/api/flaws/stats?by=kind&session_kind=human"),
    )
    .await;
    assert_eq!(status, 200, "{after}");
    let row = kick_forever(&after);
    assert_eq!(row["flaws"], 1, "{after}");
    assert_eq!(row["trials_with_flaw"], 1, "{after}");
    for other in after["stats"].as_array().unwrap() {
        if other["key"] != "kick-forever" {
            assert_eq!(other["flaws"], 0, "{after}");
        }
    }
    // The stored window is exactly the kicking cycles.
    let store = Store::open_at(&testing::location(dir)).await.unwrap();
    let flaws = store.flaws(touchline_store::SessionId(id)).await.unwrap();
    store.close().await;
    let windows: Vec<(String, u32, u32)> = flaws
        .iter()
        .map(|f| (f.kind.clone(), f.first_cycle, f.last_cycle))
        .collect();
    assert_eq!(windows, vec![("kick-forever".to_string(), 6, 16)]);
    // The CLI reads the same numbers from the daemon's data directory while it runs.
    let out = touchline_command(dir)
        .args([
            "flaws",
            "stats",
            "--by",
            "kind",
            "--format",
            "json",
            "--session-kind",
            "human",
            "--data-dir",
        ])
        .arg(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let cli: Value = serde_json::from_slice(&out.stdout).unwrap();
    let cli_row = cli
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["kind"] == "kick-forever")
        .cloned()
        .unwrap();
    for field in ["flaws", "cycles", "trials", "trials_with_flaw"] {
        assert_eq!(cli_row[field], row[field], "{field}: {cli} vs {after}");
    }
    let per_1000 = cli_row["flaws_per_1000_cycles"].as_f64().unwrap();
    assert!(
        (per_1000 - row["flaws_per_1000_cycles"].as_f64().unwrap()).abs() < 1e-3,
        "{cli} vs {after}"
    );
}

/// Reads from `stream` until the server closes it (EOF or reset); how long that took.
async fn closed_after(stream: &mut tokio::net::TcpStream) -> Duration {
    use tokio::io::AsyncReadExt;
    let limit = Duration::from_secs(20);
    let started = Instant::now();
    let mut buf = [0u8; 256];
    loop {
        match tokio::time::timeout(limit, stream.read(&mut buf)).await {
            Ok(Ok(0)) | Ok(Err(_)) => return started.elapsed(),
            Ok(Ok(_)) => continue,
            Err(_) => panic!("the daemon kept a silent connection open past {limit:?}"),
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn half_open_connections_are_closed_and_capped() {
    use tokio::io::AsyncWriteExt;
    let dir = tempfile::tempdir().unwrap();
    let mut config = test_config(dir.path());
    config.limits.max_connections = 3;
    config.limits.header_timeout_s = 2;
    let daemon = Daemon::start(config).await;
    // Three clients that never finish their headers hold the three connections.
    let mut half_open = Vec::new();
    for _ in 0..3 {
        let mut s = tokio::net::TcpStream::connect(daemon.addr).await.unwrap();
        s.write_all(b"GET /hea").await.unwrap();
        half_open.push(s);
    }
    let client = reqwest::Client::new();
    let mut fourth = tokio::net::TcpStream::connect(daemon.addr).await.unwrap();
    // Past the cap: closed at once, long before any timeout.
    let waited = closed_after(&mut fourth).await;
    assert!(
        waited < Duration::from_secs(2),
        "the fourth connection waited {waited:?}"
    );
    // The silent ones are closed by the header timeout (2 s), not before.
    for s in &mut half_open {
        let waited = closed_after(s).await;
        assert!(waited < Duration::from_secs(10), "{waited:?}");
    }
    // The slots are free again: a real request is served.
    let (status, _) = get(&client, &format!("{}/health", daemon.base)).await;
    assert_eq!(status, 200);
    daemon.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_token_guards_write_endpoints_and_configs_are_validated() {
    let dir = tempfile::tempdir().unwrap();
    let token_file = dir.path().join("token");
    std::fs::write(&token_file, "s3cret/token+01=23456789\n").unwrap();
    let args = touchline_daemon::ServeArgs {
        bind: Some("0.0.0.0:0".into()),
        data_dir: Some(dir.path().join("data")),
        ..Default::default()
    };
    let err = Config::from_args(&args, None).unwrap_err().to_string();
    assert!(
        err.starts_with("refusing to listen on 0.0.0.0:0 without an API token"),
        "{err}"
    );
    let cron_file = dir.path().join("bad.toml");
    std::fs::write(&cron_file, "[schedule]\nnightly = \"0 25 * * *\"\n").unwrap();
    let err = Config::from_args(
        &touchline_daemon::ServeArgs {
            config_file: Some(cron_file.clone()),
            ..Default::default()
        },
        None,
    )
    .unwrap_err()
    .to_string();
    assert_eq!(
        err,
        format!(
            "--config {}: [schedule] nightly: cron expression `0 25 * * *`: hour field `25`: 25 is outside 0..=23",
            cron_file.display()
        )
    );
    let config = Config::from_args(
        &touchline_daemon::ServeArgs {
            bind: Some("127.0.0.1:0".into()),
            data_dir: Some(dir.path().join("data")),
            token_file: Some(token_file),
            ..Default::default()
        },
        None,
    )
    .unwrap();
    let daemon = Daemon::start(config).await;
    let base = daemon.base.clone();
    let client = reqwest::Client::new();
    let (status, _) = get(&client, &format!("{base}/api/jobs")).await;
    assert_eq!(status, 200);
    let r = client
        .post(format!("{base}/api/jobs"))
        .json(&json!({ "kind": "retrain" }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 401);
    let r = client
        .post(format!("{base}/api/jobs"))
        .bearer_auth("s3cret/token+01=23456789")
        .json(&json!({ "kind": "retrain", "params": { "session_kind": "human" } }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 201);
    let job: Value = r.json().await.unwrap();
    // With a token the token decides, whatever the page's origin or the name used.
    let r = client
        .get(format!("{base}/api/jobs"))
        .header("host", "touchline.lab.example")
        .header("origin", "http://evil.example")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 200);
    let r = client
        .post(format!("{base}/api/live/999999/stop"))
        .header("origin", "http://evil.example")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 401);
    // The human session's WebSocket takes the token in the query, as a browser escapes it
    // (`/`, `+`, `=`): past the token check, a plain GET is told it is not a WebSocket (400);
    // a wrong or unescaped-and-mangled token is 401.
    for (query, want) in [
        ("token=s3cret%2Ftoken%2B01%3D23456789", 400),
        ("token=s3cret/token%2B01=23456789", 400),
        ("token=s3cret/token+01=23456789", 401),
        ("token=wrong", 401),
    ] {
        let r = client
            .get(format!("{base}/api/live/human?{query}"))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status().as_u16(), want, "{query}");
    }
    // No human sessions: the job fails with a clear reason.
    let job = wait_job(&client, &base, job["id"].as_i64().unwrap()).await;
    assert_eq!(job["status"], "failed");
    assert!(
        job["error"]
            .as_str()
            .unwrap()
            .starts_with("only 0 instances in 0 human session(s)"),
        "{job}"
    );
    // A second daemon on the same data directory refuses.
    let second = touchline_daemon::open_data_dir(&test_config(&dir.path().join("data"))).await;
    assert!(matches!(second, Err(touchline_app::AppError::Conflict(_))));
    daemon.shutdown().await;
}

/// The daemon's config for `dir` on the catalogue the tests run on (SQLite, or a database of
/// its own on `TOUCHLINE_TEST_POSTGRES`'s server).
fn test_config(dir: &Path) -> Config {
    let mut config = Config::for_data_dir(dir);
    config.catalogue = testing::catalogue(dir);
    config
}

/// The `touchline` binary, told (through its environment, as a password would be) the
/// catalogue of the store in `dir` when the tests run on PostgreSQL.
pub(crate) fn touchline_command(dir: &Path) -> Command {
    let mut command = Command::new(touchline_binary());
    if let Some(catalogue) = testing::catalogue(dir) {
        command.env(touchline_daemon::config::CATALOGUE_ENV, catalogue.url());
    }
    command
}

/// The `touchline` binary next to this test executable (`target/<profile>/touchline`).
pub(crate) fn touchline_binary() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let profile_dir = exe.parent().and_then(Path::parent).unwrap();
    let bin = profile_dir.join("touchline");
    assert!(
        bin.exists(),
        "{} is missing: build it with `cargo build -p touchline` (cargo test --workspace does)",
        bin.display()
    );
    bin
}

/// A child process killed and reaped when the test lets go of it, pass or fail, so that a
/// failing assertion never leaves a daemon or a viewer running.
pub(crate) struct Reaped(pub(crate) Child);

impl std::ops::Deref for Reaped {
    type Target = Child;
    fn deref(&self) -> &Child {
        &self.0
    }
}

impl std::ops::DerefMut for Reaped {
    fn deref_mut(&mut self) -> &mut Child {
        &mut self.0
    }
}

impl Drop for Reaped {
    fn drop(&mut self) {
        // Already exited (the test waited for it): kill fails harmlessly and wait returns
        // the stored status.
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn spawn_serve(dir: &Path) -> (Reaped, String) {
    spawn_serve_with(dir, "")
}

/// `touchline serve` on `dir` with `extra` appended to its config file.
fn spawn_serve_with(dir: &Path, extra: &str) -> (Reaped, String) {
    // The nightly retrain is off: a test running across 03:00 UTC must not get a retrain it
    // did not ask for.
    std::fs::create_dir_all(dir).unwrap();
    let config = dir.join("serve-test.toml");
    std::fs::write(&config, format!("[schedule]\nnightly = \"off\"\n{extra}")).unwrap();
    let mut child = Reaped(
        touchline_command(dir)
            .args(["serve", "--bind", "127.0.0.1:0", "--config"])
            .arg(&config)
            .arg("--data-dir")
            .arg(dir)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .unwrap(),
    );
    let stdout = child.stdout.take().unwrap();
    let mut line = String::new();
    BufReader::new(stdout).read_line(&mut line).unwrap();
    let url = line
        .split_whitespace()
        .find(|w| w.starts_with("http://"))
        .unwrap_or_else(|| panic!("no address in `{line}`"))
        .to_string();
    (child, url)
}

/// Queues a retrain of the synthetic sessions with no CV and `trials` evaluation trials on one
/// thread (quick enough for a test to kill the daemon in the middle of it); its job id.
async fn queue_quick_retrain(client: &reqwest::Client, base: &str, trials: u32) -> i64 {
    let params = json!({
        "session_kind": "synthetic",
        "learner": { "cv_folds": 0 },
        "evaluation": { "matches": 0, "trials": trials, "threads": 1 },
    });
    let r = client
        .post(format!("{base}/api/jobs"))
        .json(&json!({ "kind": "retrain", "params": params }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 201);
    r.json::<Value>().await.unwrap()["id"].as_i64().unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn kill_9_in_the_middle_of_a_job_then_the_restart_resumes_it() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    seed_sessions(&data, 1500).await;
    let client = reqwest::Client::new();
    let (mut child, base) = spawn_serve(&data);
    let job_id = queue_quick_retrain(&client, &base, 8).await;
    // Wait until some evaluation episodes are stored, then kill -9 the daemon.
    let start = Instant::now();
    let before = loop {
        let (_, m) = get(&client, &format!("{base}/api/matches?rule_set=1")).await;
        let n = m["matches"].as_array().map_or(0, |a| a.len());
        if n >= 2 {
            break m["matches"].as_array().unwrap().clone();
        }
        assert!(
            start.elapsed() < DEADLINE,
            "no evaluation episodes stored: {m}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    child.kill().unwrap();
    child.wait().unwrap();
    let store = Store::open_at(&testing::location(&data)).await.unwrap();
    let sessions_before = store.sessions(&SessionFilter::default()).await.unwrap();
    store.close().await;
    assert!(
        before.len() < 8,
        "the job finished before the kill: {before:?}"
    );

    let (mut child, base) = spawn_serve(&data);
    let job = wait_job(&client, &base, job_id).await;
    assert_eq!(job["status"], "succeeded", "{job}");
    assert_eq!(job["attempts"], 2);
    assert_eq!(job["result"]["version"], 1);
    // Every episode exactly once, and the ones stored before the kill unchanged.
    let (_, after) = get(&client, &format!("{base}/api/matches?rule_set=1")).await;
    let after = after["matches"].as_array().unwrap().clone();
    let mut seeds: Vec<u64> = after.iter().map(|m| m["seed"].as_u64().unwrap()).collect();
    seeds.sort();
    assert_eq!(seeds, (1..=8).collect::<Vec<u64>>());
    for m in &before {
        assert!(after.contains(m), "{m} changed or vanished");
    }
    // Nothing recorded is lost: every session that existed is still there, complete ones
    // unchanged, the one cut short by the kill marked interrupted (readable to its last chunk).
    let (_, all) = get(&client, &format!("{base}/api/sessions?limit=500")).await;
    let all = all["sessions"].as_array().unwrap().clone();
    for s in &sessions_before {
        let now = all
            .iter()
            .find(|a| a["id"] == s.id.0)
            .unwrap_or_else(|| panic!("session {} lost", s.id));
        match s.status {
            SessionStatus::Complete => {
                assert_eq!(now["status"], "complete");
                assert_eq!(now["cycles"].as_u64().unwrap(), s.cycles);
            }
            _ => assert_eq!(now["status"], "interrupted", "{now}"),
        }
    }
    let synthetic = all
        .iter()
        .filter(|s| s["kind"] == SessionKind::Synthetic.as_str())
        .count();
    assert_eq!(
        synthetic,
        sessions_before
            .iter()
            .filter(|s| s.kind == SessionKind::Synthetic)
            .count()
    );
    // SIGTERM: a clean exit, with the live agent session finished rather than interrupted.
    let r = client
        .post(format!("{base}/api/live/agent"))
        .json(&json!({ "scenario": "match", "seed": 2 }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 202);
    let live = r.json::<Value>().await.unwrap()["session_id"]
        .as_i64()
        .unwrap();
    let term = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(term.success());
    let status = child.wait().unwrap();
    assert!(status.success(), "{status:?}");
    let store = Store::open_at(&testing::location(&data)).await.unwrap();
    let s = store
        .session(touchline_store::SessionId(live))
        .await
        .unwrap();
    assert_eq!(s.status, SessionStatus::Complete);
    assert_eq!(s.result, Some(touchline_store::schema::Outcome::Aborted));
    store.close().await;
}

/// Rows of an `.rrd` entity's data chunks, from `rerun rrd print`'s `Chunk(..) with N rows
/// (..) - /entity - data columns: [..]` lines.
fn rrd_rows(rrd: &Path, entity: &str) -> usize {
    let out = Command::new("rerun")
        .args(["rrd", "print"])
        .arg(rrd)
        .output()
        .expect("`rerun` on PATH: pip install rerun-sdk==0.36.3");
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "rerun rrd print {}: {text}",
        rrd.display()
    );
    text.lines()
        .filter(|l| l.starts_with("Chunk(") && l.contains(&format!(" - /{entity} - ")))
        .filter(|l| l.contains("StateChange:state"))
        .filter_map(|l| {
            l.split_once(" with ")?
                .1
                .split_once(" rows")?
                .0
                .trim()
                .parse::<usize>()
                .ok()
        })
        .sum()
}

fn rrd_verify(rrd: &Path) {
    let out = Command::new("rerun")
        .args(["rrd", "verify"])
        .arg(rrd)
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && text.contains("1 file verified without error"),
        "rerun rrd verify {}: {text}",
        rrd.display()
    );
}

/// Starts `rerun --serve-grpc --save FILE` on a free loopback port: a real rerun gRPC
/// endpoint that writes what it receives; returns it and its SDK URL once it accepts.
fn spawn_rerun_sink(save: &Path) -> (Reaped, String) {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let child = Reaped(
        Command::new("rerun")
            .args([
                "--serve-grpc",
                "--bind",
                "127.0.0.1",
                "--port",
                &port.to_string(),
                "--save",
            ])
            .arg(save)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("`rerun` on PATH: pip install rerun-sdk==0.36.3"),
    );
    let start = Instant::now();
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(start.elapsed() < DEADLINE, "rerun never listened on {port}");
        std::thread::sleep(Duration::from_millis(50));
    }
    (child, format!("rerun+http://127.0.0.1:{port}/proxy"))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_live_human_session_followed_into_a_rerun_viewer_and_downloaded_as_rrd() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let client = reqwest::Client::new();
    let (mut daemon, base) = spawn_serve(&data);
    let saved = dir.path().join("viewer-received.rrd");
    let (mut sink, url) = spawn_rerun_sink(&saved);
    let addr = base.trim_start_matches("http://");
    let ws_url =
        format!("ws://{addr}/api/live/human?scenario=find-ball&seed=5&cycle_ms=20&episodes=1");
    let (mut ws, _) = tokio_tungstenite::connect_async(ws_url).await.unwrap();
    let hello: Value = match ws.next().await.unwrap().unwrap() {
        Message::Text(t) => serde_json::from_str(t.as_str()).unwrap(),
        other => panic!("expected hello, got {other:?}"),
    };
    let id = hello["session_id"].as_i64().unwrap();
    // Ask the daemon to stream the session while it is being played.
    let r = client
        .post(format!("{base}/api/sessions/{id}/view"))
        .json(&json!({ "url": url }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 202);
    let stream: Value = r.json().await.unwrap();
    assert_eq!(stream["session_id"], id);
    assert_eq!(stream["url"], url.as_str());
    let n = stream["stream_id"].as_u64().unwrap();
    // Play 150 cycles of 20 ms (3 s: the recorder flushes every second, so the stream sends
    // several parts while the session records).
    loop {
        let cycle = next_percept(&mut ws).await["cycle"].as_u64().unwrap();
        let action = if cycle.is_multiple_of(3) {
            "dash60"
        } else {
            "turn10"
        };
        send_action(&mut ws, action).await;
        if cycle >= 150 {
            break;
        }
    }
    ws.close(None).await.unwrap();
    let session = wait_session_complete(&client, &base, id).await;
    let cycles = session["session"]["cycles"].as_u64().unwrap();
    assert!(cycles > 150, "{session}");
    let start = Instant::now();
    let done = loop {
        let (status, s) = get(&client, &format!("{base}/api/viewer/streams/{n}")).await;
        assert_eq!(status, 200, "{s}");
        if s["state"] != "streaming" {
            break s;
        }
        assert!(start.elapsed() < DEADLINE, "the stream never ended: {s}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    assert_eq!(done["state"], "done", "{done}");
    assert_eq!(done["sent"]["cycles"].as_u64(), Some(cycles), "{done}");
    assert!(
        done["sent"]["parts"].as_u64().unwrap() >= 2,
        "the session was sent in one part, not followed: {done}"
    );
    let (_, list) = get(&client, &format!("{base}/api/viewer/streams")).await;
    assert_eq!(list["streams"].as_array().unwrap().len(), 1);
    // What the viewer received: one action per cycle, every part together.
    let int = Command::new("kill")
        .args(["-INT", &sink.id().to_string()])
        .status()
        .unwrap();
    assert!(int.success());
    sink.wait().unwrap();
    assert_eq!(rrd_rows(&saved, "timeline/action") as u64, cycles);
    // The stored session as a downloaded .rrd.
    let r = client
        .get(format!("{base}/api/sessions/{id}/rrd"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 200);
    assert_eq!(
        r.headers()["content-disposition"],
        format!("attachment; filename=\"session-{id:06}.rrd\"").as_str()
    );
    let rrd = dir.path().join("download.rrd");
    std::fs::write(&rrd, r.bytes().await.unwrap()).unwrap();
    rrd_verify(&rrd);
    assert_eq!(rrd_rows(&rrd, "timeline/action") as u64, cycles);
    // Bad requests: clear answers, nothing started.
    for (method_url, body, status, says) in [
        (
            format!("{base}/api/sessions/{id}/view"),
            json!({ "url": "http://x/proxy" }),
            400,
            "expected rerun://",
        ),
        (
            format!("{base}/api/sessions/999/view"),
            json!({}),
            404,
            "unknown session 999",
        ),
        (
            format!("{base}/api/sessions/{id}/view"),
            json!({ "uri": url }),
            422,
            "uri",
        ),
    ] {
        let r = client.post(&method_url).json(&body).send().await.unwrap();
        assert_eq!(r.status().as_u16(), status, "{method_url} {body}");
        let v: Value = r.json().await.unwrap();
        assert!(error_message(&v).contains(says), "{method_url}: {v}");
    }
    let (status, v) = get(&client, &format!("{base}/api/sessions/999/rrd")).await;
    assert_eq!(
        (status, error_message(&v).contains("unknown session 999")),
        (404, true),
        "{v}"
    );
    let (status, _) = get(&client, &format!("{base}/api/viewer/streams/7")).await;
    assert_eq!(status, 404);
    let (_, list) = get(&client, &format!("{base}/api/viewer/streams")).await;
    assert_eq!(list["streams"].as_array().unwrap().len(), 1);
    // A viewer nobody listens for: the stream fails at once and says where it looked (it
    // used to stay `streaming` with nothing sent, and SIGTERM then never ended the daemon).
    let nobody = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let dead = format!("rerun+http://{}/proxy", nobody.local_addr().unwrap());
    drop(nobody);
    let n = start_view_stream(&client, &base, id, &dead).await;
    let start = Instant::now();
    let failed = loop {
        let (_, s) = get(&client, &format!("{base}/api/viewer/streams/{n}")).await;
        if s["state"] != "streaming" {
            break s;
        }
        assert!(
            start.elapsed() < DEADLINE,
            "the stream to nobody never ended: {s}"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    assert_eq!(failed["state"], "failed", "{failed}");
    assert!(
        failed["error"]
            .as_str()
            .is_some_and(|e| e.starts_with("no rerun viewer at 127.0.0.1:")),
        "{failed}"
    );
    let term = Command::new("kill")
        .args(["-TERM", &daemon.id().to_string()])
        .status()
        .unwrap();
    assert!(term.success());
    assert!(daemon.wait().unwrap().success());
}

/// Each firing of the nightly schedule either queues a retrain or records, as a finished job,
/// that it skipped and why: nothing to learn from yet, a retrain already pending, or no new
/// session since the last retrain.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_nightly_with_nothing_new_records_that_it_skipped_and_why() {
    use touchline_app::registry::{JobStatus, Registry};
    use touchline_app::settings::{RetrainConfig, SessionKindName};
    use touchline_daemon::jobs::{nightly_firing, JobSignals};
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let defaults = RetrainConfig {
        session_kind: SessionKindName::Synthetic,
        ..RetrainConfig::default()
    };
    let signals = JobSignals::default();
    let registry = Registry::new(Store::open_at(&testing::location(&data)).await.unwrap());
    let newest = |registry: &Registry| {
        let registry = registry.clone();
        async move {
            let jobs = registry
                .jobs(
                    None,
                    touchline_app::registry::Page {
                        limit: 10,
                        offset: 0,
                    },
                )
                .await
                .unwrap();
            let j = jobs.into_iter().next().unwrap();
            (j.id, j.status, j.message.unwrap_or_default())
        }
    };
    nightly_firing(&registry, &defaults, &signals).await;
    let (_, status, message) = newest(&registry).await;
    assert_eq!(
        (status, message.as_str()),
        (
            JobStatus::Succeeded,
            "skipped: no synthetic sessions to learn from"
        )
    );
    registry.store().clone().close().await;
    drop(registry);
    seed_sessions(&data, 200).await;
    let registry = Registry::new(Store::open_at(&testing::location(&data)).await.unwrap());
    nightly_firing(&registry, &defaults, &signals).await;
    let (queued, status, _) = newest(&registry).await;
    assert_eq!(status, JobStatus::Queued);
    // Fired again while that one waits: skipped, naming why.
    nightly_firing(&registry, &defaults, &signals).await;
    let (_, status, message) = newest(&registry).await;
    assert_eq!(
        (status, message.as_str()),
        (
            JobStatus::Succeeded,
            "skipped: a retrain is already queued or running"
        )
    );
    // Once it has run, a firing with no session since skips and names that retrain.
    registry
        .finish_job(queued, JobStatus::Succeeded, "done", None, None)
        .await
        .unwrap();
    nightly_firing(&registry, &defaults, &signals).await;
    let (_, status, message) = newest(&registry).await;
    assert_eq!(status, JobStatus::Succeeded);
    let want = format!("skipped: no new synthetic sessions since retrain job {queued} (queued ");
    assert!(message.starts_with(&want), "{message}");
    assert!(message.ends_with("Z)"), "{message}");
}

/// A human client for the load-and-fault test: answers every percept with an action and
/// keeps the last cycle it was shown, until the socket dies with the daemon.
async fn human_client(
    addr: String,
    seed: u64,
    seen: std::sync::Arc<std::sync::Mutex<Vec<(i64, u64)>>>,
    slot: usize,
) {
    let url = format!(
        "ws://{addr}/api/live/human?scenario=find-ball&seed={seed}&cycle_ms=20&episodes=1000"
    );
    let Ok((mut ws, _)) = tokio_tungstenite::connect_async(url).await else {
        return;
    };
    let mut id = None;
    let actions = ["dash60", "turn10", "dash99", "kick60"];
    let mut k = 0usize;
    while let Some(Ok(m)) = ws.next().await {
        let Message::Text(t) = m else { continue };
        let Ok(v) = serde_json::from_str::<Value>(t.as_str()) else {
            continue;
        };
        if v["type"] == "hello" {
            id = v["session_id"].as_i64();
            if let Some(id) = id {
                seen.lock().unwrap()[slot] = (id, 0);
            }
        } else if v["type"] == "percept" {
            if let (Some(id), Some(c)) = (id, v["cycle"].as_u64()) {
                seen.lock().unwrap()[slot] = (id, c);
            }
            k += 1;
            let msg = json!({ "action": actions[k % actions.len()] }).to_string();
            if ws.send(Message::Text(msg.into())).await.is_err() {
                return;
            }
        }
    }
}

/// The load-and-fault test: live agent and human sessions and a retrain job while the daemon
/// is killed with SIGKILL at seeded moments, again and again; after the last restart every
/// completed session is unchanged, every cut one is interrupted and repairs to a strictly
/// readable file, the flaw totals are exactly the stored flaws, and the job has finished
/// with every evaluation episode once. Prints the figures `services/daemon/BENCH.md` quotes.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn load_and_fault_live_sessions_and_a_job_survive_repeated_kill_9() {
    const KILLS: u64 = 3;
    const AGENTS: u64 = 2;
    const HUMANS: usize = 2;
    // Every kill may land in the job: one attempt more than the kills, and the clean stops
    // between them (SIGTERM) must not count.
    const JOBS: &str = "[jobs]\nmax_attempts = 4\n";
    let stop = |child: &mut Reaped| {
        let term = Command::new("kill")
            .args(["-TERM", &child.id().to_string()])
            .status()
            .unwrap();
        assert!(term.success());
        assert!(child.wait().unwrap().success());
    };
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    seed_sessions(&data, 1500).await;
    // A registered rule set for the agent sessions: Weka's own PART list for the paper's
    // 5,370 instances.
    {
        let store = Store::open_at(&testing::location(&data)).await.unwrap();
        let registry = touchline_app::registry::Registry::new(store.clone());
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../services/learner/tests/data/golden/robosoccer_5370.default.rules.txt");
        let rules = touchline_agent::rules::LearnedRules::from_text(
            &std::fs::read_to_string(&path).unwrap(),
        )
        .unwrap();
        registry
            .register_rule_file(rules.rule_set(), "robosoccer_5370.default.rules.txt")
            .await
            .unwrap();
        store.close().await;
    }
    let client = reqwest::Client::new();
    // A fixed LCG: the kill moments are the same every run.
    let mut state = 19u64;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        state >> 33
    };
    let mut job_id = None;
    // (session, cycles) of every session complete after some kill: later kills must not touch it.
    let mut complete: Vec<(i64, u64)> = Vec::new();
    // Per kill, the cycles a human client was shown that its interrupted session lacks.
    let mut lost: Vec<u64> = Vec::new();
    let mut started = 0usize;
    for round in 0..KILLS {
        let (mut child, base) = spawn_serve_with(&data, JOBS);
        if round == 0 {
            job_id = Some(queue_quick_retrain(&client, &base, 12).await);
        }
        for a in 0..AGENTS {
            let r = client
                .post(format!("{base}/api/live/agent"))
                .json(&json!({ "rule_set": "1", "scenario": "dribble-static", "seed": round * 10 + a + 1, "episodes": 100 }))
                .send()
                .await
                .unwrap();
            assert_eq!(r.status().as_u16(), 202, "{:?}", r.text().await);
            started += 1;
        }
        let addr = base.trim_start_matches("http://").to_string();
        let seen = std::sync::Arc::new(std::sync::Mutex::new(vec![(0i64, 0u64); HUMANS]));
        let clients: Vec<_> = (0..HUMANS)
            .map(|h| {
                tokio::spawn(human_client(
                    addr.clone(),
                    round * 10 + h as u64 + 1,
                    seen.clone(),
                    h,
                ))
            })
            .collect();
        started += HUMANS;
        // The kill comes at a seeded moment while everything is running: real time is what
        // is under test here.
        let wait_ms = 600 + next() % 1200;
        tokio::time::sleep(Duration::from_millis(wait_ms)).await;
        child.kill().unwrap();
        child.wait().unwrap();
        for c in clients {
            let _ = tokio::time::timeout(DEADLINE, c).await;
        }
        // What the store holds now (opened without a daemon: the restart marks the cut ones).
        let store = Store::open_at(&testing::location(&data)).await.unwrap();
        for s in store.sessions(&SessionFilter::default()).await.unwrap() {
            if s.status == SessionStatus::Complete && !complete.iter().any(|(id, _)| *id == s.id.0)
            {
                complete.push((s.id.0, s.cycles));
            }
        }
        store.close().await;
        let shown = seen.lock().unwrap().clone();
        // The next start marks the cut sessions interrupted, counting what is readable.
        let (mut child, base) = spawn_serve_with(&data, JOBS);
        for (id, cycle) in shown {
            if id == 0 {
                continue;
            }
            let (status, s) = get(&client, &format!("{base}/api/sessions/{id}")).await;
            assert_eq!(status, 200, "{s}");
            assert_eq!(s["session"]["status"], "interrupted", "{s}");
            let stored = s["session"]["cycles"].as_u64().unwrap();
            // The client saw cycle `cycle`; the file keeps every cycle up to its last flush.
            lost.push((cycle + 1).saturating_sub(stored));
        }
        stop(&mut child);
    }

    // The last start: the job resumes and finishes; nothing is left recording.
    let (mut child, base) = spawn_serve_with(&data, JOBS);
    let job = wait_job(&client, &base, job_id.unwrap()).await;
    assert_eq!(job["status"], "succeeded", "{job}");
    let attempts = job["attempts"].as_u64().unwrap();
    assert!(attempts <= KILLS + 1, "{job}");
    let (_, m) = get(
        &client,
        &format!("{base}/api/matches?rule_set={}", job["result"]["version"]),
    )
    .await;
    let mut seeds: Vec<u64> = m["matches"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["seed"].as_u64().unwrap())
        .collect();
    seeds.sort();
    assert_eq!(
        seeds,
        (1..=12).collect::<Vec<u64>>(),
        "every evaluation episode exactly once"
    );
    stop(&mut child);

    let store = Store::open_at(&testing::location(&data)).await.unwrap();
    let sessions = store.sessions(&SessionFilter::default()).await.unwrap();
    let mut interrupted = 0;
    for s in &sessions {
        assert!(
            matches!(
                s.status,
                SessionStatus::Complete | SessionStatus::Interrupted
            ),
            "session {} left {:?}",
            s.id,
            s.status
        );
        if let Some((_, cycles)) = complete.iter().find(|(id, _)| *id == s.id.0) {
            assert_eq!(
                s.status,
                SessionStatus::Complete,
                "session {} changed",
                s.id
            );
            assert_eq!(s.cycles, *cycles, "session {} changed", s.id);
        }
        if s.status == SessionStatus::Interrupted {
            interrupted += 1;
            let report = store.repair_session(s.id).await.unwrap();
            let pairs = read_percept_actions(&report.path, ReadMode::Strict).unwrap();
            assert!(pairs.len() as u64 <= report.cycles + 1, "session {}", s.id);
        }
    }
    assert!(
        interrupted >= KILLS as usize,
        "{interrupted} interrupted sessions after {KILLS} kills"
    );
    // The flaw totals are the stored flaws, each once, whichever way they are grouped.
    let mut stored_flaws = 0u64;
    for s in &sessions {
        stored_flaws += store.flaws(s.id).await.unwrap().len() as u64;
    }
    for by in [
        touchline_store::flaws::FlawGroupBy::Version,
        touchline_store::flaws::FlawGroupBy::Kind,
        touchline_store::flaws::FlawGroupBy::Scenario,
    ] {
        let rows = store
            .flaw_stats(&touchline_store::flaws::FlawStatsQuery {
                by,
                session_kind: None,
            })
            .await
            .unwrap();
        let total: u64 = rows.iter().map(|r| r.flaws).sum();
        assert_eq!(total, stored_flaws, "flaw totals by {by:?}");
    }
    store.close().await;
    let max_lost = lost.iter().copied().max().unwrap_or(0);
    eprintln!(
        "load-and-fault: {started} live sessions ({} sessions in the store), {KILLS} kills, {interrupted} interrupted and repaired, job attempts {attempts}, {stored_flaws} flaws, human cycles lost per cut session {lost:?} (max {max_lost} at 20 ms a cycle)",
        sessions.len()
    );
    // The recorder flushes at least once a second: at 20 ms a cycle a kill loses at most
    // about 50 cycles of a human session.
    assert!(max_lost <= 60, "{lost:?}");
}

/// `POST /api/sessions/{id}/view` to the viewer at `url`, accepted (202); the stream's number.
async fn start_view_stream(client: &reqwest::Client, base: &str, id: i64, url: &str) -> u64 {
    let r = client
        .post(format!("{base}/api/sessions/{id}/view"))
        .json(&json!({ "url": url }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 202);
    r.json::<Value>().await.unwrap()["stream_id"]
        .as_u64()
        .unwrap()
}

/// Waits for `child` to exit, at most `bound`; None if it is still running then.
fn wait_at_most(child: &mut Reaped, bound: Duration) -> Option<std::process::ExitStatus> {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return Some(status);
        }
        if start.elapsed() > bound {
            return None;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// SIGTERM during a live human session whose rerun viewer was killed mid-stream: the daemon
/// exits 0 within its bound and the session is `complete` (before, the catalogue was closed
/// while the human session was still finishing its episode, and it was found `interrupted`).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigterm_finishes_a_live_human_session_whose_viewer_died_mid_stream() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let client = reqwest::Client::new();
    let (mut daemon, base) = spawn_serve(&data);
    let (mut sink, url) = spawn_rerun_sink(&dir.path().join("viewer-received.rrd"));
    let addr = base.trim_start_matches("http://");
    let ws_url =
        format!("ws://{addr}/api/live/human?scenario=find-ball&seed=5&cycle_ms=20&episodes=5");
    let (mut ws, _) = tokio_tungstenite::connect_async(ws_url).await.unwrap();
    let Message::Text(hello) = ws.next().await.unwrap().unwrap() else {
        panic!("expected hello");
    };
    let id = serde_json::from_str::<Value>(hello.as_str()).unwrap()["session_id"]
        .as_i64()
        .unwrap();
    let n = start_view_stream(&client, &base, id, &url).await;
    // Play until the stream has sent a part, then kill the viewer and play on.
    let start = Instant::now();
    loop {
        let cycle = next_percept(&mut ws).await["cycle"].as_u64().unwrap();
        send_action(&mut ws, "turn10").await;
        if cycle.is_multiple_of(25) {
            let (_, s) = get(&client, &format!("{base}/api/viewer/streams/{n}")).await;
            if s["sent"]["parts"].as_u64().unwrap_or(0) >= 1 {
                break;
            }
        }
        assert!(start.elapsed() < DEADLINE, "the stream never sent a part");
    }
    sink.kill().unwrap();
    sink.wait().unwrap();
    for _ in 0..100 {
        next_percept(&mut ws).await;
        send_action(&mut ws, "dash60").await;
    }
    let term = Command::new("kill")
        .args(["-TERM", &daemon.id().to_string()])
        .status()
        .unwrap();
    assert!(term.success());
    // The stated bound: live sessions and the job get 10 s each, viewer streams 5 s.
    let status = wait_at_most(&mut daemon, Duration::from_secs(40));
    assert!(
        status.is_some_and(|s| s.success()),
        "the daemon did not exit within 40 s of SIGTERM: {status:?}"
    );
    let store = Store::open_at(&testing::location(&data)).await.unwrap();
    let s = store.session(touchline_store::SessionId(id)).await.unwrap();
    assert_eq!(s.status, SessionStatus::Complete);
    store.close().await;
}

/// `touchline …` on `data`, succeeding; its stdout.
fn cli(data: &Path, args: &[&str]) -> Vec<u8> {
    let out = touchline_command(data)
        .args(args)
        .arg("--data-dir")
        .arg(data)
        .env_remove("TOUCHLINE_DATA_DIR")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "touchline {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// `touchline …` on `data`, its stdout parsed as JSON.
fn cli_json(data: &Path, args: &[&str]) -> Value {
    serde_json::from_slice(&cli(data, args)).unwrap()
}

/// The command line's `--format json` and the HTTP API print the same object for the same
/// session and the same flaw-stats group.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_cli_and_the_api_print_the_same_json_for_each_entity() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let rules = dir.path().join("kick.txt");
    // Kicking whatever happens: flaws to group.
    std::fs::write(
        &rules,
        "PART decision list\n------------------\n\n: kick60 (3.0)\n\nNumber of Rules  : \t1\n",
    )
    .unwrap();
    let policy = format!("rules:{}", rules.display());
    cli(&data, &["sessions", "record-synthetic", "--cycles", "50"]);
    cli(
        &data,
        &[
            "--quiet",
            "run",
            "find-ball",
            "--seed",
            "4",
            "--episodes",
            "2",
            "--record",
            "--policy",
            &policy,
        ],
    );
    let list = cli_json(&data, &["sessions", "list", "--format", "json"]);
    let shown = cli_json(&data, &["sessions", "show", "3", "--format", "json"]);
    let groups = ["version", "scenario", "kind", "rule"];
    let stats: Vec<Value> = groups
        .iter()
        .map(|by| cli_json(&data, &["flaws", "stats", "--by", by, "--format", "json"]))
        .collect();

    let (_daemon, base) = spawn_serve(&data);
    let client = reqwest::Client::new();
    let get = |path: String| {
        let client = client.clone();
        async move {
            let r = client.get(path).send().await.unwrap();
            assert!(r.status().is_success(), "{}", r.status());
            r.json::<Value>().await.unwrap()
        }
    };
    let api_list = get(format!("{base}/api/sessions")).await;
    assert_eq!(list.as_array().unwrap().len(), 3, "{list}");
    assert_eq!(api_list["sessions"], list);
    let api_one = get(format!("{base}/api/sessions/3")).await;
    let mut cli_one = shown[0].clone();
    let episodes = cli_one.as_object_mut().unwrap().remove("episodes").unwrap();
    assert_eq!(api_one["session"], cli_one);
    assert_eq!(api_one["episodes"], episodes);
    assert_eq!(cli_one["server"]["mode"], "embedded", "{cli_one}");
    assert_eq!(cli_one["server_mode"], "embedded", "{cli_one}");
    for (by, cli) in groups.iter().zip(&stats) {
        let api = get(format!("{base}/api/flaws/stats?by={by}")).await;
        assert_eq!(api["stats"], *cli, "by {by}");
        assert!(!cli.as_array().unwrap().is_empty(), "by {by}: no groups");
    }
    // The rule group names its rule both ways.
    let rule = &stats[3][0];
    assert_eq!(rule["key"]["rule_index"], 0, "{rule}");
    assert_eq!(rule["rule_index"], 0, "{rule}");
}
