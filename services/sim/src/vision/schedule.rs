//! When rcssserver 19 sends `see` messages in synch mode (reference §4.2, §6.1), as a pure
//! function of the cycle and the view settings, plus a counter that follows view changes.
//!
//! * v18+ (synch_see): one see right after `sense_body` every N-th cycle, N = 1, 2, 3 for
//!   narrow, normal, wide.
//! * v<18: the server's timer loop (10 ms steps over a 300 ms period, `SyncTimer::run`) fires
//!   the visual clock at 0, 40, 80 ms after the step of cycles ≡ 0 (mod 3), at 20, 50, 90 ms
//!   in cycles ≡ 1 and at 30, 70 ms in cycles ≡ 2: 8 ticks per 3 cycles, i.e. every
//!   37.5 ms on average. The player's counter counts ticks and a see goes out when it reaches
//!   the interval: 2/4/8 ticks for narrow/normal/wide, halved in low quality. `(think)` is sent
//!   60 ms after the step, so a see with an offset of 60 ms or more arrives after it.

use super::{Protocol, ViewQuality, ViewWidth};

/// The `synch_offset` (ms after the step at which `(think)` is sent).
pub const SYNCH_OFFSET_MS: u8 = 60;

/// Tick offsets (ms after the step) of the visual clock in cycles 0, 1, 2 (mod 3).
const TICK_OFFSETS_MS: [&[u8]; 3] = [&[0, 40, 80], &[20, 50, 90], &[30, 70]];
/// Index of the first tick of cycles 0, 1, 2 (mod 3) within the 8-tick period.
const FIRST_TICK: [u64; 3] = [0, 3, 6];
/// Visual ticks per 3 cycles.
const TICKS_PER_PERIOD: u64 = 8;

/// View settings and counter phase that decide the see cycles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SeeSchedule {
    /// Client protocol.
    pub protocol: Protocol,
    /// View width.
    pub view_width: ViewWidth,
    /// View quality (ignored for v18+, which is always high).
    pub view_quality: ViewQuality,
    /// Shift of the player's counter: v18+ clients see in cycles with
    /// `(cycle + phase) % N == 0`; v<18 clients at ticks with `(tick + phase) % interval == 0`,
    /// ticks numbered from the first tick of cycle 0. It depends on when the client
    /// connected; [`SeeSchedule::new`] uses the phases of the reference captures.
    pub phase: u8,
}

impl SeeSchedule {
    /// A schedule with the phase seen in the reference runs: v19 sees in even cycles
    /// (normal view), v15 (normal) sees in cycles ≡ 0 before `(think)` and ≡ 1 after it.
    pub fn new(protocol: Protocol, view_width: ViewWidth, view_quality: ViewQuality) -> Self {
        let phase = if protocol.synch_see() { 0 } else { 3 };
        Self {
            protocol,
            view_width,
            view_quality,
            phase,
        }
    }

    /// The counter interval: cycles for v18+, visual ticks for v<18 (`Player::change_view`).
    pub fn interval(&self) -> u8 {
        interval(self.protocol, self.view_width, self.view_quality)
    }
}

fn interval(protocol: Protocol, width: ViewWidth, quality: ViewQuality) -> u8 {
    if protocol.synch_see() {
        match width {
            ViewWidth::Narrow => 1,
            ViewWidth::Normal => 2,
            ViewWidth::Wide => 3,
        }
    } else {
        let high = match width {
            ViewWidth::Narrow => 2,
            ViewWidth::Normal => 4,
            ViewWidth::Wide => 8,
        };
        match quality {
            ViewQuality::High => high,
            ViewQuality::Low => high / 2,
        }
    }
}

/// The sees of one cycle: up to three (v<18 narrow low quality), each with its send time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SeeSlots {
    offsets_ms: [u8; 3],
    len: u8,
}

impl SeeSlots {
    fn push(&mut self, offset_ms: u8) {
        if (self.len as usize) < self.offsets_ms.len() {
            self.offsets_ms[self.len as usize] = offset_ms;
            self.len += 1;
        }
    }

    /// Number of sees sent in the cycle.
    pub fn count(&self) -> usize {
        self.len as usize
    }

    /// Whether no see is sent.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Send times of the sees (ms after the step), in order.
    pub fn offsets_ms(&self) -> &[u8] {
        &self.offsets_ms[..self.len as usize]
    }

    /// Number of sees that arrive before `(think)`, usable for this cycle's decision.
    pub fn before_think(&self) -> usize {
        self.offsets_ms()
            .iter()
            .filter(|&&o| o < SYNCH_OFFSET_MS)
            .count()
    }
}

/// The sees of `cycle` for constant view settings (a pure function of cycle and settings).
pub fn sees_in_cycle(cycle: u64, schedule: &SeeSchedule) -> SeeSlots {
    let mut slots = SeeSlots::default();
    let n = u64::from(schedule.interval());
    let phase = u64::from(schedule.phase);
    if schedule.protocol.synch_see() {
        if (cycle + phase).is_multiple_of(n) {
            slots.push(0);
        }
        return slots;
    }
    let r = (cycle % 3) as usize;
    let first = (cycle / 3) * TICKS_PER_PERIOD + FIRST_TICK[r];
    for (i, &offset) in TICK_OFFSETS_MS[r].iter().enumerate() {
        if (first + i as u64 + phase).is_multiple_of(n) {
            slots.push(offset);
        }
    }
    slots
}

/// The server's per-player visual counter, for games in which the view mode changes:
/// `change_view` changes the interval but not the count, exactly as in the server.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SeeClock {
    count: u8,
}

impl SeeClock {
    /// A counter that, with constant settings, fires like [`sees_in_cycle`] with `schedule`.
    pub fn new(schedule: &SeeSchedule) -> Self {
        let n = schedule.interval();
        let phase = schedule.phase % n;
        // Firing at tick g means count0 + g + 1 ≡ 0 (mod n); the pure function fires when
        // g + phase ≡ 0, so count0 = phase - 1 (mod n).
        Self {
            count: (phase + n - 1) % n,
        }
    }

    /// Advances over `cycle` (call once per cycle, in order) with the current settings.
    pub fn advance(
        &mut self,
        cycle: u64,
        protocol: Protocol,
        width: ViewWidth,
        quality: ViewQuality,
    ) -> SeeSlots {
        let n = interval(protocol, width, quality);
        let mut slots = SeeSlots::default();
        let mut tick = |slots: &mut SeeSlots, offset: u8| {
            self.count = self.count.saturating_add(1);
            if self.count >= n {
                self.count = 0;
                slots.push(offset);
            }
        };
        if protocol.synch_see() {
            tick(&mut slots, 0);
        } else {
            for &offset in TICK_OFFSETS_MS[(cycle % 3) as usize] {
                tick(&mut slots, offset);
            }
        }
        slots
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pattern(schedule: &SeeSchedule, cycles: std::ops::Range<u64>) -> Vec<Vec<u8>> {
        cycles
            .map(|c| sees_in_cycle(c, schedule).offsets_ms().to_vec())
            .collect()
    }

    #[test]
    fn v19_normal_sees_every_second_cycle() {
        let s = SeeSchedule::new(Protocol::V19, ViewWidth::Normal, ViewQuality::High);
        let p = pattern(&s, 0..6);
        assert_eq!(p, vec![vec![0], vec![], vec![0], vec![], vec![0], vec![]]);
        let wide = SeeSchedule::new(Protocol::V19, ViewWidth::Wide, ViewQuality::High);
        assert_eq!(
            pattern(&wide, 0..6),
            vec![vec![0], vec![], vec![], vec![0], vec![], vec![]]
        );
        let narrow = SeeSchedule::new(Protocol::V19, ViewWidth::Narrow, ViewQuality::Low);
        assert!(pattern(&narrow, 0..4).iter().all(|v| v == &vec![0]));
    }

    #[test]
    fn v15_normal_matches_the_captured_two_of_three_pattern() {
        // Captured: sense_body 6, see 6, think | sense_body 7, think, see 7 | sense_body 8,
        // think | sense_body 9, see 9, think.
        let s = SeeSchedule::new(Protocol::V15, ViewWidth::Normal, ViewQuality::High);
        let slots: Vec<SeeSlots> = (6..10).map(|c| sees_in_cycle(c, &s)).collect();
        assert_eq!(slots[0].offsets_ms(), &[40]);
        assert_eq!(slots[0].before_think(), 1);
        assert_eq!(slots[1].offsets_ms(), &[90]);
        assert_eq!(slots[1].before_think(), 0);
        assert!(slots[2].is_empty());
        assert_eq!(slots[3].offsets_ms(), &[40]);
        let total: usize = (0..300).map(|c| sees_in_cycle(c, &s).count()).sum();
        assert_eq!(total, 200);
    }

    #[test]
    fn v15_rates_per_view_mode() {
        let rate = |w, q| -> usize {
            let s = SeeSchedule::new(Protocol::V15, w, q);
            (0..300).map(|c| sees_in_cycle(c, &s).count()).sum()
        };
        // 30 s of play = 800 ticks of 37.5 ms.
        assert_eq!(rate(ViewWidth::Narrow, ViewQuality::High), 400);
        assert_eq!(rate(ViewWidth::Narrow, ViewQuality::Low), 800);
        assert_eq!(rate(ViewWidth::Wide, ViewQuality::High), 100);
        assert_eq!(rate(ViewWidth::Wide, ViewQuality::Low), 200);
        assert_eq!(rate(ViewWidth::Normal, ViewQuality::Low), 400);
    }

    #[test]
    fn clock_agrees_with_the_pure_function() {
        for protocol in [Protocol::V15, Protocol::V19] {
            for width in [ViewWidth::Narrow, ViewWidth::Normal, ViewWidth::Wide] {
                for quality in [ViewQuality::High, ViewQuality::Low] {
                    for phase in 0..8 {
                        let s = SeeSchedule {
                            protocol,
                            view_width: width,
                            view_quality: quality,
                            phase,
                        };
                        let mut clock = SeeClock::new(&s);
                        for c in 0..50 {
                            assert_eq!(
                                clock.advance(c, protocol, width, quality),
                                sees_in_cycle(c, &s),
                                "{protocol:?} {width:?} {quality:?} phase {phase} cycle {c}"
                            );
                        }
                    }
                }
            }
        }
    }
}
