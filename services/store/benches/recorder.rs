//! Recorder throughput and bytes per cycle for a synthetic one-against-four session (raw
//! percept text included), with baselines measured in the same run:
//! - JSON serialisation alone (no writing), the encoding the store uses;
//! - protobuf wire encoding alone and recorded through the same MCAP writer settings
//!   (a hand-written encoder of the same fields, only to compare the two encodings);
//! - the synthetic generator alone versus generator plus recorder (the "match" ratio).
//!
//! Run: `cargo bench -p touchline-store --bench recorder`.

use std::collections::BTreeMap;
use touchline_store::schema::{CycleRecord, PlayerState, Vec2};
use touchline_store::synthetic::SyntheticSession;
use touchline_store::{RecorderConfig, SessionMeta};

const CYCLES: usize = 20_000;
const PASSES: usize = 3;

/// Minimal protobuf wire-format writer (varints, fixed64 doubles, length-delimited fields).
mod pb {
    pub fn varint(out: &mut Vec<u8>, mut v: u64) {
        while v >= 0x80 {
            out.push((v as u8) | 0x80);
            v >>= 7;
        }
        out.push(v as u8);
    }
    pub fn uint(out: &mut Vec<u8>, field: u32, v: u64) {
        varint(out, u64::from(field) << 3);
        varint(out, v);
    }
    pub fn double(out: &mut Vec<u8>, field: u32, v: f64) {
        varint(out, (u64::from(field) << 3) | 1);
        out.extend_from_slice(&v.to_le_bytes());
    }
    pub fn bytes(out: &mut Vec<u8>, field: u32, v: &[u8]) {
        varint(out, (u64::from(field) << 3) | 2);
        varint(out, v.len() as u64);
        out.extend_from_slice(v);
    }
}

fn pb_vec2(out: &mut Vec<u8>, scratch: &mut Vec<u8>, field: u32, v: Vec2) {
    scratch.clear();
    pb::double(scratch, 1, v.x);
    pb::double(scratch, 2, v.y);
    pb::bytes(out, field, scratch);
}

fn pb_player(out: &mut Vec<u8>, p: &PlayerState) {
    let mut s = Vec::with_capacity(96);
    let mut t = Vec::with_capacity(24);
    pb::uint(
        &mut s,
        1,
        u64::from(p.side == touchline_store::schema::Side::Right),
    );
    pb::uint(&mut s, 2, u64::from(p.unum));
    pb::uint(&mut s, 3, u64::from(p.goalie));
    pb_vec2(&mut s, &mut t, 4, p.pos_m);
    pb_vec2(&mut s, &mut t, 5, p.vel_m_per_cycle);
    pb::double(&mut s, 6, p.body_dir_deg);
    pb::double(&mut s, 7, p.neck_dir_deg);
    pb::double(&mut s, 8, p.stamina);
    pb::bytes(out, 6, &s);
}

fn pb_map(out: &mut Vec<u8>, field: u32, map: &BTreeMap<String, f64>) {
    let mut entry = Vec::with_capacity(40);
    for (k, v) in map {
        entry.clear();
        pb::bytes(&mut entry, 1, k.as_bytes());
        pb::double(&mut entry, 2, *v);
        pb::bytes(out, field, &entry);
    }
}

/// Encodes one cycle's messages as protobuf, one buffer per channel.
fn pb_encode(r: &CycleRecord, out: &mut [Vec<u8>; 4]) {
    for b in out.iter_mut() {
        b.clear();
    }
    let mut t = Vec::with_capacity(24);
    if let Some(w) = &r.world {
        let o = &mut out[0];
        pb::uint(o, 1, u64::from(w.cycle));
        pb::bytes(o, 2, w.play_mode.as_bytes());
        pb::uint(o, 3, u64::from(w.score_left));
        pb::uint(o, 4, u64::from(w.score_right));
        let mut ball = Vec::with_capacity(48);
        pb_vec2(&mut ball, &mut t, 1, w.ball.pos_m);
        pb_vec2(&mut ball, &mut t, 2, w.ball.vel_m_per_cycle);
        pb::bytes(o, 5, &ball);
        for p in &w.players {
            pb_player(o, p);
        }
    }
    let o = &mut out[1];
    pb::uint(o, 1, u64::from(r.percept.cycle));
    for m in &r.percept.messages {
        pb::bytes(o, 2, m.as_bytes());
    }
    pb_map(o, 3, &r.percept.attributes);
    pb_map(o, 4, &r.percept.memory);
    let o = &mut out[2];
    pb::uint(o, 1, u64::from(r.action.cycle));
    pb::uint(o, 2, r.action.label as u64);
    pb::bytes(o, 3, r.action.command.as_bytes());
    if let Some(rule) = &r.rule {
        let o = &mut out[3];
        pb::uint(o, 1, u64::from(rule.cycle));
        pb::uint(o, 2, u64::from(rule.rule_set_version.0));
        pb::uint(o, 3, u64::from(rule.rule_index));
        pb::bytes(o, 4, rule.rule_text.as_bytes());
    }
}

/// Encodes one cycle's messages as serde JSON, one buffer per channel (as `pb_encode`).
fn json_encode(r: &CycleRecord, out: &mut [Vec<u8>; 4]) {
    for b in out.iter_mut() {
        b.clear();
    }
    if let Some(w) = &r.world {
        let _ = serde_json::to_writer(&mut out[0], w);
    }
    let _ = serde_json::to_writer(&mut out[1], &r.percept);
    let _ = serde_json::to_writer(&mut out[2], &r.action);
    if let Some(rule) = &r.rule {
        let _ = serde_json::to_writer(&mut out[3], rule);
    }
}

/// Wall-clock and process CPU time since a start; CPU time is what "on one core" means on a
/// machine shared with other work (a loaded machine stretches wall time, not CPU time).
struct Clock {
    wall: std::time::Instant,
    cpu: f64,
}

fn process_cpu_secs() -> f64 {
    let t = rustix::time::clock_gettime(rustix::time::ClockId::ProcessCPUTime);
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

impl Clock {
    fn start() -> Clock {
        Clock {
            wall: std::time::Instant::now(),
            cpu: process_cpu_secs(),
        }
    }

    /// (cycles per wall second, cycles per CPU second).
    fn rates(&self, cycles: usize) -> (f64, f64) {
        let wall = self.wall.elapsed().as_secs_f64();
        let cpu = (process_cpu_secs() - self.cpu).max(1e-9);
        (cycles as f64 / wall, cycles as f64 / cpu)
    }
}

/// The best pass of each measure.
fn best(xs: Vec<(f64, f64)>) -> (f64, f64) {
    xs.into_iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        (f64::max(a, x), f64::max(b, y))
    })
}

fn main() {
    let mut gen = SyntheticSession::new(42);
    let records: Vec<CycleRecord> = (0..CYCLES).map(|_| gen.next_cycle()).collect();
    let raw_text: usize = records
        .iter()
        .map(|r| r.percept.messages.iter().map(String::len).sum::<usize>())
        .sum();
    println!(
        "touchline-store recorder bench: {CYCLES} synthetic one-against-four cycles, best of {PASSES}"
    );
    println!(
        "raw percept text: {:.0} bytes/cycle",
        raw_text as f64 / CYCLES as f64
    );

    // Baseline 1: JSON serialisation only.
    let mut json_bufs: [Vec<u8>; 4] = Default::default();
    let mut json_bytes = 0;
    let mut json_rates = Vec::new();
    for _ in 0..PASSES {
        json_bytes = 0;
        let t = Clock::start();
        for r in &records {
            json_encode(r, &mut json_bufs);
            json_bytes += json_bufs.iter().map(Vec::len).sum::<usize>();
        }
        json_rates.push(t.rates(CYCLES));
    }
    let json_only = best(json_rates);

    // Baseline 2: protobuf wire encoding only.
    let mut pb_bufs: [Vec<u8>; 4] = Default::default();
    let mut pb_bytes = 0;
    let mut pb_rates = Vec::new();
    for _ in 0..PASSES {
        pb_bytes = 0;
        let t = Clock::start();
        for r in &records {
            pb_encode(r, &mut pb_bufs);
            pb_bytes += pb_bufs.iter().map(Vec::len).sum::<usize>();
        }
        pb_rates.push(t.rates(CYCLES));
    }
    let pb_only = best(pb_rates);

    // The real recorder (JSON, zstd chunks, flush once a second with fdatasync), with its
    // writer thread (the default) and compressing on the recording thread.
    let dir = tempfile::tempdir().expect("temp dir");
    let store = touchline_store::blocking::Store::open(dir.path()).expect("store");
    let record_all = |config: RecorderConfig, seed: u64| -> ((f64, f64), u64) {
        let meta = SessionMeta::new(
            touchline_store::schema::SessionKind::Synthetic,
            "bench",
            seed,
        );
        let mut recorder = store.begin_session_with(meta, config).expect("begin");
        let t = Clock::start();
        for r in &records {
            recorder.record_cycle(r).expect("record");
        }
        let row = recorder.finish(None).expect("finish");
        (t.rates(CYCLES), row.mcap_size_bytes)
    };
    let mut rec_rates = Vec::new();
    let mut inline_rates = Vec::new();
    let mut rec_size = 0;
    for pass in 0..PASSES {
        let (r, size) = record_all(RecorderConfig::default(), pass as u64);
        rec_rates.push(r);
        rec_size = size;
        let threaded = RecorderConfig {
            writer_thread: false,
            ..RecorderConfig::default()
        };
        inline_rates.push(record_all(threaded, 100 + pass as u64).0);
    }
    let recorded = best(rec_rates);
    let recorded_inline = best(inline_rates);

    // The same cycles through the `mcap` crate's writer (zstd-1, 1 MB chunks, written on this
    // thread): JSON (what the recorder wrote before its own chunk writer) and protobuf.
    let through_mcap_writer = |pass: usize,
                               encoding: &str,
                               encode: &dyn Fn(&CycleRecord, &mut [Vec<u8>; 4])|
     -> ((f64, f64), u64) {
        let mut bufs: [Vec<u8>; 4] = Default::default();
        let path = dir.path().join(format!("{encoding}-{pass}.mcap"));
        let file = std::fs::File::create(&path).expect("create");
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(RecorderConfig::default().zstd_level)
            .compression_threads(0)
            .create(std::io::BufWriter::with_capacity(256 * 1024, file))
            .expect("writer");
        let mut ids = [0u16; 4];
        for (i, topic) in ["/world", "/percept", "/action", "/rule"]
            .iter()
            .enumerate()
        {
            let schema = w.add_schema(topic, encoding, b"schema").expect("schema");
            ids[i] = w
                .add_channel(schema, topic, encoding, &BTreeMap::new())
                .expect("channel");
        }
        let t = Clock::start();
        let mut seq = 0;
        for r in &records {
            encode(r, &mut bufs);
            for (i, b) in bufs.iter().enumerate() {
                if b.is_empty() {
                    continue;
                }
                let time = u64::from(r.cycle) * touchline_store::CYCLE_NS;
                w.write_to_known_channel(
                    &mcap::records::MessageHeader {
                        channel_id: ids[i],
                        sequence: seq,
                        log_time: time,
                        publish_time: time,
                    },
                    b,
                )
                .expect("write");
                seq += 1;
            }
        }
        w.finish().expect("finish");
        let file = w.into_inner().into_inner().expect("flush");
        file.sync_all().expect("sync");
        (t.rates(CYCLES), file.metadata().expect("meta").len())
    };
    let mut crate_rates = Vec::new();
    let mut crate_size = 0;
    let mut pbrec_rates = Vec::new();
    let mut pbrec_size = 0;
    for pass in 0..PASSES {
        let (r, size) = through_mcap_writer(pass, "json", &json_encode);
        crate_rates.push(r);
        crate_size = size;
        let (r, size) = through_mcap_writer(pass, "protobuf", &pb_encode);
        pbrec_rates.push(r);
        pbrec_size = size;
    }
    let crate_recorded = best(crate_rates);
    let pb_recorded = best(pbrec_rates);

    // Generator alone versus generator + recorder: what recording costs a running session.
    let mut gen_rates = Vec::new();
    let mut genrec_rates = Vec::new();
    for pass in 0..PASSES {
        let mut g = SyntheticSession::new(pass as u64);
        let t = Clock::start();
        let mut sink = 0u64;
        for _ in 0..CYCLES {
            sink = sink.wrapping_add(u64::from(g.next_cycle().cycle));
        }
        std::hint::black_box(sink);
        gen_rates.push(t.rates(CYCLES));
        let meta = SessionMeta::new(
            touchline_store::schema::SessionKind::Synthetic,
            "bench-gen",
            pass as u64,
        );
        let mut recorder = store.begin_session(meta).expect("begin");
        let mut g = SyntheticSession::new(pass as u64);
        let t = Clock::start();
        for _ in 0..CYCLES {
            recorder.record_cycle(&g.next_cycle()).expect("record");
        }
        recorder.finish(None).expect("finish");
        genrec_rates.push(t.rates(CYCLES));
    }
    let gen_only = best(gen_rates);
    let gen_rec = best(genrec_rates);

    let per = |b: u64| b as f64 / CYCLES as f64;
    let row = |name: &str, (wall, cpu): (f64, f64), bytes: String| {
        println!("{name:<54} {wall:>12.0} {cpu:>12.0} {bytes:>12}");
    };
    println!();
    println!(
        "{:<54} {:>12} {:>12} {:>12}",
        "", "cycles/s", "cycles/cpu-s", "bytes/cycle"
    );
    row(
        "baseline: JSON (serde) serialise only (no write)",
        json_only,
        format!("{:.0}", per(json_bytes as u64)),
    );
    row(
        "baseline: protobuf encode only (no write)",
        pb_only,
        format!("{:.0}", per(pb_bytes as u64)),
    );
    row(
        "recorder: JSON, MCAP zstd-1, writer thread, fsync 1/s",
        recorded,
        format!("{:.0}", per(rec_size)),
    );
    row(
        "recorder, compressing on the recording thread",
        recorded_inline,
        "same".to_string(),
    );
    row(
        "JSON (serde) through the mcap crate's writer, inline",
        crate_recorded,
        format!("{:.0}", per(crate_size)),
    );
    row(
        "protobuf through the mcap crate's writer, inline",
        pb_recorded,
        format!("{:.0}", per(pbrec_size)),
    );
    row(
        "synthetic generator alone (the session being recorded)",
        gen_only,
        "-".to_string(),
    );
    row("synthetic generator + recorder", gen_rec, "-".to_string());
    println!(
        "ratios (cpu): recorder / JSON serialise-only {:.2}; recorder inline / JSON through the \
         mcap crate's writer {:.2}; protobuf / JSON, both through the mcap crate's writer {:.2}; \
         generator+recorder / generator {:.2}",
        recorded.1 / json_only.1,
        recorded_inline.1 / crate_recorded.1,
        pb_recorded.1 / crate_recorded.1,
        gen_rec.1 / gen_only.1
    );
    println!(
        "ratios (wall): writer thread / inline {:.2}; generator+recorder / generator {:.2}",
        recorded.0 / recorded_inline.0,
        gen_rec.0 / gen_only.0
    );
    println!(
        "target 1,000,000 cycles per cpu-second written: {}",
        if recorded.1 >= 1_000_000.0 {
            "met"
        } else {
            "NOT met"
        }
    );
}
