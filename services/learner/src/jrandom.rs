//! `java.util.Random` reimplemented bit for bit: Weka shuffles CV folds and REP folds with it.

/// Java's 48-bit linear congruential generator.
#[derive(Debug, Clone)]
pub struct JavaRandom {
    state: u64,
}

const MULTIPLIER: u64 = 0x5_DEEC_E66D;
const ADDEND: u64 = 0xB;
const MASK: u64 = (1 << 48) - 1;

impl JavaRandom {
    /// `new Random(seed)`.
    pub fn new(seed: i64) -> Self {
        Self {
            state: (seed as u64 ^ MULTIPLIER) & MASK,
        }
    }

    /// `next(bits)`: the top `bits` bits of the next state, as Java's signed int.
    fn next(&mut self, bits: u32) -> i32 {
        self.state = (self.state.wrapping_mul(MULTIPLIER).wrapping_add(ADDEND)) & MASK;
        (self.state >> (48 - bits)) as i32
    }

    /// `nextInt(bound)` for bound > 0.
    pub fn next_int(&mut self, bound: i32) -> i32 {
        debug_assert!(bound > 0);
        if bound & bound.wrapping_neg() == bound {
            return ((i64::from(bound) * i64::from(self.next(31))) >> 31) as i32;
        }
        loop {
            let bits = self.next(31);
            let val = bits % bound;
            // Java's int overflow makes this negative when the draw falls in the biased tail.
            if bits.wrapping_sub(val).wrapping_add(bound - 1) >= 0 {
                return val;
            }
        }
    }

    /// `nextDouble()`.
    pub fn next_double(&mut self) -> f64 {
        let hi = i64::from(self.next(26)) << 27;
        let lo = i64::from(self.next(27));
        (hi + lo) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// Weka's `Instances.randomize(random)`: a backward Fisher-Yates shuffle.
pub fn randomize<T>(items: &mut [T], rnd: &mut JavaRandom) {
    for j in (1..items.len()).rev() {
        let k = rnd.next_int((j + 1) as i32) as usize;
        items.swap(j, k);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_java_random_sequence_seed_1() {
        // Values printed by OpenJDK 17 for the same calls.
        let mut r = JavaRandom::new(1);
        let got: Vec<i32> = (0..5).map(|_| r.next_int(10)).collect();
        assert_eq!(got, vec![5, 8, 7, 3, 4]);
        let mut r = JavaRandom::new(1);
        assert_eq!(r.next(32), -1155869325);
        let mut r = JavaRandom::new(42);
        assert_eq!(r.next_int(16), 11);
    }
}
