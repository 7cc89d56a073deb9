//! Export speed: a 6,000-cycle session to `.rrd`, against reading the same MCAP file alone
//! (the baseline), measured in the same run.
//!
//! The session is the store's synthetic one-against-four, padded to a full match's 22
//! players (ground truth, and the padded players in view added to each `see`), so the
//! export draws what a match would. Run: `cargo bench -p touchline-viewer --bench export`.

use std::time::{Duration, Instant};
use touchline_store::schema::{PlayerState, Side, Vec2};
use touchline_store::synthetic::SyntheticSession;
use touchline_store::{ReadMode, SessionMeta};
use touchline_viewer::{export, SessionView, ViewOptions, ViewerTarget};

const CYCLES: u32 = 6_000;
const PASSES: usize = 7;

/// Pads a synthetic 1v4 record to 11 v 11 (deterministic positions) and adds the padded
/// players inside a 90° cone to the `see` text, as the synthetic generator would.
fn pad_to_match(record: &mut touchline_store::CycleRecord) {
    let Some(world) = record.world.as_mut() else {
        return;
    };
    let me = world.players[0].clone();
    let cycle = f64::from(record.cycle);
    for (side, first) in [(Side::Left, 2u8), (Side::Right, 5u8)] {
        for unum in first..=11 {
            let k = f64::from(unum) + if side == Side::Left { 0.0 } else { 20.0 };
            let x = 45.0 * (k * 0.37 + cycle * 0.002).sin();
            let y = 30.0 * (k * 0.91 + cycle * 0.003).cos();
            world.players.push(PlayerState {
                side,
                unum,
                goalie: false,
                pos_m: Vec2 { x, y },
                vel_m_per_cycle: Vec2::default(),
                body_dir_deg: 0.0,
                neck_dir_deg: 0.0,
                stamina: 8000.0,
            });
        }
    }
    let mut extra = String::new();
    for p in &world.players[5..] {
        let (dx, dy) = (p.pos_m.x - me.pos_m.x, p.pos_m.y - me.pos_m.y);
        let mut a = dy.atan2(dx).to_degrees() - me.body_dir_deg;
        while a > 180.0 {
            a -= 360.0;
        }
        while a <= -180.0 {
            a += 360.0;
        }
        if a.abs() <= 45.0 {
            let team = if p.side == Side::Left {
                "Touchline"
            } else {
                "opponents"
            };
            let d = (dx.hypot(dy) * 10.0).round() / 10.0;
            extra.push_str(&format!(" ((p \"{team}\" {}) {d} {})", p.unum, a.round()));
        }
    }
    if let Some(see) = record.percept.messages.first_mut() {
        if see.ends_with(')') {
            see.pop();
            see.push_str(&extra);
            see.push(')');
        }
    }
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn main() {
    let dir = tempfile::tempdir().expect("temp dir");
    let store = touchline_store::blocking::Store::open(dir.path().join("data")).expect("store");
    let mut meta = SessionMeta::new(
        touchline_store::schema::SessionKind::Synthetic,
        "synthetic-match",
        1,
    );
    meta.policy = Some("synthetic-rules".into());
    let mut recorder = store.begin_session(meta).expect("session");
    let mut session = SyntheticSession::new(1);
    for _ in 0..CYCLES {
        let mut record = session.next_cycle();
        pad_to_match(&mut record);
        recorder.record_cycle(&record).expect("record");
        if let Some(summary) = session.episode_over() {
            recorder.end_episode(summary).expect("episode");
        }
    }
    let row = recorder.finish(None).expect("finish");
    store.close();
    let mcap = row.mcap_path.clone();
    let mcap_bytes = std::fs::metadata(&mcap).map(|m| m.len()).unwrap_or(0);
    let rrd = dir.path().join("match.rrd");
    let options = ViewOptions::default();

    let (mut read, mut send, mut total) = (Vec::new(), Vec::new(), Vec::new());
    let mut rows = 0;
    for _ in 0..PASSES {
        let t0 = Instant::now();
        let view = SessionView::read(&mcap, ReadMode::Strict).expect("read");
        let t1 = Instant::now();
        let summary = export(&view, &options, &ViewerTarget::File(rrd.clone())).expect("export");
        let t2 = Instant::now();
        rows = summary.rows.values().sum::<usize>();
        read.push(t1 - t0);
        send.push(t2 - t1);
        total.push(t2 - t0);
    }
    let rrd_bytes = std::fs::metadata(&rrd).map(|m| m.len()).unwrap_or(0);
    let (read, send, total) = (median(read), median(send), median(total));
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!("export bench: {CYCLES} cycles, 22 players, median of {PASSES} passes");
    println!(
        "  mcap {mcap_bytes} bytes -> rrd {rrd_bytes} bytes, {rows} rows on the cycle timeline"
    );
    println!(
        "  {:<44} {:>9.1} ms",
        "baseline: read the MCAP (SessionView::read)",
        ms(read)
    );
    println!(
        "  {:<44} {:>9.1} ms",
        "export the read session to .rrd",
        ms(send)
    );
    println!(
        "  {:<44} {:>9.1} ms",
        "read + export (touchline export-rrd)",
        ms(total)
    );
    println!(
        "  export / read = {:.2}x; read + export = {:.2}x the read; target < 1000 ms: {}",
        send.as_secs_f64() / read.as_secs_f64(),
        total.as_secs_f64() / read.as_secs_f64(),
        if total < Duration::from_secs(1) {
            "met"
        } else {
            "MISSED"
        }
    );
}
