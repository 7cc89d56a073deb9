//! Benchmark of the `see` parser: messages parsed per second on one core for a realistic
//! v19 see (the reference's 25-object verification scene), against a byte scan of the same
//! message measured in the same run. Run: `cargo bench -p touchline-protocol --bench parse`.

use divan::counter::{BytesCount, ItemsCount};
use divan::{black_box, Bencher};
use touchline_protocol::{See, SenseBody, ServerMessage};

/// `samples/verify_see_v19.txt`: 22 landmarks, ball, one opponent, one line (25 objects).
const SEE_V19: &[u8] = b"(see 8 ((f c) 11.1 -57 0 0) ((f c b) 30.6 41) ((f r b) 68.7 -5) ((f g r b) 62.8 -28) ((g r) 62.8 -35) ((f g r t) 63.4 -41) ((f p r b) 48.4 -12) ((f p r c) 46.1 -36) ((f p r t) 52.5 -59) ((f b 0) 35.5 44) ((f b r 10) 39.3 30) ((f b r 20) 45.2 19) ((f b r 30) 52.5 10) ((f b r 40) 60.3 4) ((f b r 50) 68.7 0) ((f r 0) 67.4 -34) ((f r t 10) 69.4 -43) ((f r t 20) 72.2 -50) ((f r t 30) 75.9 -57) ((f r b 10) 67.4 -26) ((f r b 20) 69.4 -17) ((f r b 30) 72.2 -10) ((b) 10 -13 0 0) ((p \"Opp\" 1) 14.9 -2 0 0 150 150) ((l b) 58 -30))\0";

/// `samples/v19/sense_body_v19.txt`.
const SENSE_BODY_V19: &[u8] = b"(sense_body 0 (view_mode high normal) (stamina 8000 1 130600) (speed 0 0) (head_angle 0) (kick 0) (dash 0) (turn 0) (say 0) (turn_neck 0) (catch 0) (move 0) (change_view 0) (change_focus 0) (arm (movable 0) (expires 0) (target 0 0) (count 0)) (focus (target none) (count 0)) (tackle (expires 0) (count 0)) (collision none) (foul (charged 0) (card none)) (focus_point 0 0))\0";

fn main() {
    divan::main();
}

/// Baseline: one pass over the bytes counting `(` (the least any parser must do).
#[divan::bench]
fn baseline_byte_scan(bencher: Bencher) {
    bencher
        .counter(ItemsCount::new(1usize))
        .counter(BytesCount::of_slice(SEE_V19))
        .bench(|| black_box(SEE_V19).iter().filter(|&&b| b == b'(').count());
}

/// The fast path: parse into a reused `See` (no allocation once the vector has grown).
#[divan::bench]
fn see_parse_into_reused(bencher: Bencher) {
    let mut see = See::default();
    bencher
        .counter(ItemsCount::new(1usize))
        .counter(BytesCount::of_slice(SEE_V19))
        .bench_local(|| {
            see.parse_into(black_box(SEE_V19)).ok();
            black_box(see.objects.len())
        });
}

/// A fresh `See` per message (one vector allocation).
#[divan::bench]
fn see_parse_fresh(bencher: Bencher) {
    bencher
        .counter(ItemsCount::new(1usize))
        .bench(|| See::parse(black_box(SEE_V19)).map(|s| s.objects.len()));
}

/// Through the general entry point that dispatches on the message name.
#[divan::bench]
fn server_message_parse_see(bencher: Bencher) {
    bencher
        .counter(ItemsCount::new(1usize))
        .bench(|| ServerMessage::parse(black_box(SEE_V19)).is_ok());
}

/// A v19 sense_body.
#[divan::bench]
fn sense_body_parse(bencher: Bencher) {
    bencher
        .counter(ItemsCount::new(1usize))
        .bench(|| SenseBody::parse(black_box(SENSE_BODY_V19)).map(|s| s.cycle));
}

/// Formatting the see back to text (what the embedded server does per player per see).
#[divan::bench]
fn see_format(bencher: Bencher) {
    let see = See::parse(SEE_V19).unwrap_or_default();
    let mut out = String::with_capacity(1024);
    bencher.counter(ItemsCount::new(1usize)).bench_local(|| {
        use std::fmt::Write;
        out.clear();
        write!(out, "{}", black_box(&see)).ok();
        out.len()
    });
}
