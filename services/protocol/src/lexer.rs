//! Zero-copy S-expression cursor over the bytes of one message, and the number codec.
//!
//! The cursor never allocates on the success path: atoms and quoted strings are returned
//! as sub-slices of the input. Allocation happens only when an error excerpt is built.

use crate::error::ParseError;
use std::fmt;

/// Cursor over one message or command (a NUL terminator and trailing whitespace are ignored).
#[derive(Debug, Clone)]
pub(crate) struct Cursor<'a> {
    buf: &'a [u8],
    pos: usize,
}

/// Byte classes: bit 0 = whitespace (space and every control byte, NUL included: the
/// server only ever sends single spaces, and a client's stray control byte is read as a
/// separator), bit 1 = ends a word (whitespace, parentheses, quote).
static CLASS: [u8; 256] = {
    let mut t = [0u8; 256];
    let mut b = 0;
    while b <= 0x20 {
        t[b] = 0b11;
        b += 1;
    }
    t[b'(' as usize] = 0b10;
    t[b')' as usize] = 0b10;
    t[b'"' as usize] = 0b10;
    t
};

#[inline]
fn is_space(b: u8) -> bool {
    CLASS[usize::from(b)] & 1 != 0
}

#[inline]
pub(crate) fn is_delim(b: u8) -> bool {
    CLASS[usize::from(b)] & 2 != 0
}

/// Strips the NUL terminator(s) and trailing whitespace rcssserver datagrams carry.
pub(crate) fn trim_datagram(buf: &[u8]) -> &[u8] {
    let mut end = buf.len();
    while end > 0 && (buf[end - 1] == 0 || is_space(buf[end - 1])) {
        end -= 1;
    }
    &buf[..end]
}

impl<'a> Cursor<'a> {
    /// A cursor over `buf`; the datagram's NUL terminator is dropped here.
    pub(crate) fn new(buf: &'a [u8]) -> Self {
        Cursor {
            buf: trim_datagram(buf),
            pos: 0,
        }
    }

    /// The error for "expected `expected` at the current position".
    pub(crate) fn err(&self, expected: &'static str) -> ParseError {
        self.err_at(self.pos, expected)
    }

    /// The error for "expected `expected` at byte `offset`".
    pub(crate) fn err_at(&self, offset: usize, expected: &'static str) -> ParseError {
        let offset = offset.min(self.buf.len());
        let rest = &self.buf[offset..];
        let excerpt = if rest.is_empty() {
            "end of input".to_string()
        } else {
            let cut = rest.len().min(40);
            String::from_utf8_lossy(&rest[..cut]).into_owned()
        };
        ParseError::Unexpected {
            offset,
            expected,
            excerpt,
        }
    }

    /// Current byte offset.
    pub(crate) fn pos(&self) -> usize {
        self.pos
    }

    /// The whole (trimmed) input, for fast paths that scan it directly.
    pub(crate) fn buf(&self) -> &'a [u8] {
        self.buf
    }

    /// Moves to `pos` (a fast path that consumed input up to there).
    pub(crate) fn set_pos(&mut self, pos: usize) {
        self.pos = pos.min(self.buf.len());
    }

    /// The input between two offsets.
    pub(crate) fn slice(&self, from: usize, to: usize) -> &'a [u8] {
        &self.buf[from.min(self.buf.len())..to.min(self.buf.len())]
    }

    #[inline]
    pub(crate) fn skip_ws(&mut self) {
        while self.pos < self.buf.len() && is_space(self.buf[self.pos]) {
            self.pos += 1;
        }
    }

    /// The next non-space byte, without consuming it.
    #[inline]
    pub(crate) fn peek(&mut self) -> Option<u8> {
        self.skip_ws();
        self.buf.get(self.pos).copied()
    }

    /// Consumes `(` or fails.
    #[inline]
    pub(crate) fn open(&mut self, expected: &'static str) -> Result<(), ParseError> {
        if self.peek() == Some(b'(') {
            self.pos += 1;
            Ok(())
        } else {
            Err(self.err(expected))
        }
    }

    /// Consumes `)` or fails.
    #[inline]
    pub(crate) fn close(&mut self, expected: &'static str) -> Result<(), ParseError> {
        if self.peek() == Some(b')') {
            self.pos += 1;
            Ok(())
        } else {
            Err(self.err(expected))
        }
    }

    /// Consumes `(` if it is next.
    #[inline]
    pub(crate) fn try_open(&mut self) -> bool {
        if self.peek() == Some(b'(') {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    /// Consumes `)` if it is next.
    #[inline]
    pub(crate) fn try_close(&mut self) -> bool {
        if self.peek() == Some(b')') {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    /// True when only whitespace is left.
    pub(crate) fn at_end(&mut self) -> bool {
        self.peek().is_none()
    }

    /// Fails unless the whole input was consumed.
    pub(crate) fn finish(&mut self) -> Result<(), ParseError> {
        if self.at_end() {
            Ok(())
        } else {
            Err(self.err("end of message"))
        }
    }

    /// A bare word (no parentheses, quotes or spaces).
    #[inline]
    pub(crate) fn atom(&mut self, expected: &'static str) -> Result<&'a [u8], ParseError> {
        match self.atom_opt() {
            Some(a) => Ok(a),
            None => Err(self.err(expected)),
        }
    }

    /// A bare word, or `None` (cheap: the probing paths must not build error excerpts).
    #[inline]
    fn atom_opt(&mut self) -> Option<&'a [u8]> {
        self.skip_ws();
        let start = self.pos;
        while self.pos < self.buf.len() && !is_delim(self.buf[self.pos]) {
            self.pos += 1;
        }
        (self.pos > start).then(|| &self.buf[start..self.pos])
    }

    /// True when the next element is a bare word (not `(`, `)`, a quote or the end).
    #[inline]
    pub(crate) fn at_atom(&mut self) -> bool {
        matches!(self.peek(), Some(b) if !is_delim(b))
    }

    /// The next bare word without consuming it.
    pub(crate) fn peek_atom(&mut self) -> Option<&'a [u8]> {
        let save = self.pos;
        let r = self.atom_opt();
        self.pos = save;
        r
    }

    /// Consumes the bare word `word` or fails.
    pub(crate) fn keyword(
        &mut self,
        word: &[u8],
        expected: &'static str,
    ) -> Result<(), ParseError> {
        let save = self.pos;
        match self.atom(expected) {
            Ok(a) if a == word => Ok(()),
            _ => {
                self.pos = save;
                self.skip_ws();
                Err(self.err(expected))
            }
        }
    }

    /// Consumes the bare word `word` if it is next.
    pub(crate) fn try_keyword(&mut self, word: &[u8]) -> bool {
        let save = self.pos;
        match self.atom_opt() {
            Some(a) if a == word => true,
            _ => {
                self.pos = save;
                false
            }
        }
    }

    /// A `"quoted"` string's content (no escapes exist in the protocol).
    pub(crate) fn quoted(&mut self, expected: &'static str) -> Result<&'a [u8], ParseError> {
        if self.peek() != Some(b'"') {
            return Err(self.err(expected));
        }
        let start = self.pos + 1;
        let Some(len) = self.buf[start..].iter().position(|&b| b == b'"') else {
            return Err(self.err(expected));
        };
        self.pos = start + len + 1;
        Ok(&self.buf[start..start + len])
    }

    /// True when the next element is a quoted string.
    pub(crate) fn at_quote(&mut self) -> bool {
        self.peek() == Some(b'"')
    }

    /// A finite number.
    #[inline]
    pub(crate) fn number(&mut self, expected: &'static str) -> Result<f64, ParseError> {
        self.skip_ws();
        if let Some(v) = self.fast_number() {
            return Ok(v);
        }
        let start = self.pos;
        let a = self.atom(expected)?;
        match parse_f64(a) {
            Some(v) => Ok(v),
            None => {
                self.pos = start;
                Err(self.err(expected))
            }
        }
    }

    /// A number if the next element is one (leaves the cursor unchanged otherwise).
    #[inline]
    pub(crate) fn try_number(&mut self) -> Option<f64> {
        self.skip_ws();
        if let Some(v) = self.fast_number() {
            return Some(v);
        }
        let start = self.pos;
        match self.atom_opt() {
            Some(a) => match parse_f64(a) {
                Some(v) => Some(v),
                None => {
                    self.pos = start;
                    None
                }
            },
            None => None,
        }
    }

    /// Scans a short plain decimal at the cursor (see [`scan_number`]); `None` leaves the
    /// cursor unchanged.
    #[inline]
    fn fast_number(&mut self) -> Option<f64> {
        let (v, end) = scan_number(self.buf, self.pos)?;
        self.pos = end;
        Some(v)
    }

    /// A non-negative integer that fits `u32`.
    pub(crate) fn uint(&mut self, expected: &'static str) -> Result<u32, ParseError> {
        self.skip_ws();
        let start = self.pos;
        let a = self.atom(expected)?;
        match parse_u32(a) {
            Some(v) => Ok(v),
            None => {
                self.pos = start;
                Err(self.err(expected))
            }
        }
    }

    /// An optionally signed integer that fits `i32` (rcssserver's `[+-]?[0-9]+`).
    pub(crate) fn int(&mut self, expected: &'static str) -> Result<i32, ParseError> {
        self.skip_ws();
        let start = self.pos;
        let a = self.atom(expected)?;
        match std::str::from_utf8(a)
            .ok()
            .and_then(|t| t.parse::<i32>().ok())
        {
            Some(v) => Ok(v),
            None => {
                self.pos = start;
                Err(self.err(expected))
            }
        }
    }

    /// Skips one element (a word, a quoted string or a balanced expression).
    pub(crate) fn skip_element(&mut self, expected: &'static str) -> Result<(), ParseError> {
        match self.peek() {
            Some(b'(') => {
                let start = self.pos;
                let mut depth = 0usize;
                while self.pos < self.buf.len() {
                    match self.buf[self.pos] {
                        b'(' => depth += 1,
                        b')' => {
                            depth -= 1;
                            if depth == 0 {
                                self.pos += 1;
                                return Ok(());
                            }
                        }
                        b'"' => {
                            if let Some(len) =
                                self.buf[self.pos + 1..].iter().position(|&b| b == b'"')
                            {
                                self.pos += len + 1;
                            } else {
                                return Err(self.err_at(start, "a balanced expression"));
                            }
                        }
                        _ => {}
                    }
                    self.pos += 1;
                }
                Err(self.err_at(start, "a balanced expression"))
            }
            Some(b'"') => self.quoted(expected).map(|_| ()),
            Some(b')') | None => Err(self.err(expected)),
            Some(_) => self.atom(expected).map(|_| ()),
        }
    }

    /// The raw text of the remaining elements up to (not including) the closing `)` of the
    /// current expression; the `)` is consumed.
    pub(crate) fn rest_until_close(
        &mut self,
        expected: &'static str,
    ) -> Result<&'a [u8], ParseError> {
        self.skip_ws();
        let start = self.pos;
        let mut end = start;
        while self.peek() != Some(b')') {
            if self.at_end() {
                return Err(self.err(expected));
            }
            self.skip_element(expected)?;
            end = self.pos;
        }
        self.pos += 1;
        Ok(&self.buf[start..end])
    }
}

/// Scans a short plain decimal (`-12.5`, `150`) starting at `i` in one pass, the form every
/// number of a see takes, returning it and the offset after it; `None` for anything else
/// (exponents, more than 15 digits, a word), which then takes the general path. Integers
/// skip the division; a fraction is one correctly rounded division of exact operands, so
/// the result equals `str::parse`.
#[inline]
pub(crate) fn scan_number(buf: &[u8], mut i: usize) -> Option<(f64, usize)> {
    let neg = buf.get(i) == Some(&b'-');
    if neg {
        i += 1;
    }
    let digits_start = i;
    let mut mant: u64 = 0;
    while let Some(&b) = buf.get(i) {
        if !b.is_ascii_digit() || i - digits_start >= 15 {
            break;
        }
        mant = mant * 10 + u64::from(b - b'0');
        i += 1;
    }
    let int_digits = i - digits_start;
    let mut frac_digits = 0usize;
    if buf.get(i) == Some(&b'.') {
        i += 1;
        while let Some(&b) = buf.get(i) {
            if !b.is_ascii_digit() || int_digits + frac_digits >= 15 {
                break;
            }
            mant = mant * 10 + u64::from(b - b'0');
            i += 1;
            frac_digits += 1;
        }
    }
    if int_digits + frac_digits == 0 {
        return None;
    }
    if let Some(&b) = buf.get(i) {
        if !is_delim(b) {
            return None;
        }
    }
    // At most 15 digits: the mantissa fits i64 (one-instruction conversion) and is exact.
    let m = mant as i64 as f64;
    let v = if frac_digits == 0 {
        m
    } else {
        m / POW10[frac_digits]
    };
    Some((if neg { -v } else { v }, i))
}

/// Powers of ten exactly representable as `f64` (Clinger's fast path).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Parses a finite decimal number. Correctly rounded: short plain decimals (the only kind
/// rcssserver prints) take an exact fast path (mantissa < 2^53 divided by an exact power of
/// ten is one correctly rounded IEEE operation); anything else falls back to `str::parse`.
/// `inf`, `nan` and other non-finite spellings are rejected.
#[inline]
pub(crate) fn parse_f64(a: &[u8]) -> Option<f64> {
    let (neg, digits) = match a.first()? {
        b'-' => (true, &a[1..]),
        b'+' => (false, &a[1..]),
        _ => (false, a),
    };
    let mut mant: u64 = 0;
    let mut n_digits = 0usize;
    let mut frac_digits = 0usize;
    let mut seen_dot = false;
    let mut simple = true;
    for &b in digits {
        match b {
            b'0'..=b'9' => {
                if n_digits >= 19 {
                    simple = false;
                    break;
                }
                mant = mant * 10 + u64::from(b - b'0');
                n_digits += 1;
                if seen_dot {
                    frac_digits += 1;
                }
            }
            b'.' if !seen_dot => seen_dot = true,
            _ => {
                simple = false;
                break;
            }
        }
    }
    if simple {
        if n_digits == 0 {
            return None;
        }
        if mant < (1u64 << 53) && frac_digits < POW10.len() {
            let v = mant as f64 / POW10[frac_digits];
            return Some(if neg { -v } else { v });
        }
    }
    // Slow path: exponents, long mantissas. Reject words std accepts but servers never send.
    if !a
        .iter()
        .all(|b| matches!(b, b'0'..=b'9' | b'.' | b'-' | b'+' | b'e' | b'E'))
    {
        return None;
    }
    let s = std::str::from_utf8(a).ok()?;
    let v: f64 = s.parse().ok()?;
    v.is_finite().then_some(v)
}

/// Parses a plain non-negative integer.
#[inline]
pub(crate) fn parse_u32(a: &[u8]) -> Option<u32> {
    if a.is_empty() || a.len() > 10 {
        return None;
    }
    let mut v: u64 = 0;
    for &b in a {
        if !b.is_ascii_digit() {
            return None;
        }
        v = v * 10 + u64::from(b - b'0');
    }
    u32::try_from(v).ok()
}

/// Formats a number the way the codec writes it: the shortest decimal that parses back to
/// the same `f64` (rcssserver reads numbers with `strtod`, which accepts it). Below 1e-4 in
/// magnitude it takes C's `%g` exponent form with at least two exponent digits, as the real
/// server's streams print such values (`-4.99413e-25`, `1e-05`), instead of a 27-digit
/// decimal. `-0` stays `-0`, as the server prints it. Non-finite values cannot be
/// represented on the wire and are written as `0`.
#[derive(Debug, Clone, Copy)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        if !v.is_finite() {
            return f.write_str("0");
        }
        // Fast path for the short decimals the protocol is made of (`-13`, `36.6`, `0.0125`):
        // the first k <= 4 for which round(v * 10^k) / 10^k == v exactly gives a k-decimal
        // string that reads back to v; no string with fewer decimals does (it would have
        // matched at a smaller k), and among k-decimal strings it is the closest to v, so it
        // is exactly what the general shortest-round-trip `Display` prints, only faster.
        // Below 2^52 the k-decimal grid is coarser than the f64 grid, so exactly one
        // k-decimal string can read back to v and the choice is unambiguous.
        const EXACT: f64 = 4_503_599_627_370_496.0; // 2^52
        let a = v.abs();
        if a < EXACT {
            let mut scale = 1.0;
            for k in 0..=4u32 {
                let t = (a * scale).round();
                if t >= EXACT {
                    break;
                }
                if t / scale == a {
                    return write_fixed(f, v.is_sign_negative(), t as u64, k);
                }
                scale *= 10.0;
            }
        }
        if a != 0.0 && a < 1e-4 {
            let e = format!("{v:e}");
            if let Some((mantissa, exp)) = e.split_once('e') {
                if let Ok(exp) = exp.parse::<i32>() {
                    let sign = if exp < 0 { '-' } else { '+' };
                    return write!(f, "{mantissa}e{sign}{:02}", exp.unsigned_abs());
                }
            }
        }
        write!(f, "{v}")
    }
}

/// Writes `[-]u / 10^k` with exactly `k` decimals.
fn write_fixed(f: &mut fmt::Formatter<'_>, neg: bool, u: u64, k: u32) -> fmt::Result {
    let mut buf = [0u8; 24];
    let mut i = buf.len();
    let mut u = u;
    let mut digits = 0u32;
    loop {
        if digits == k && k > 0 {
            i -= 1;
            buf[i] = b'.';
        }
        i -= 1;
        buf[i] = b'0' + (u % 10) as u8;
        u /= 10;
        digits += 1;
        if u == 0 && digits > k {
            break;
        }
    }
    if neg {
        i -= 1;
        buf[i] = b'-';
    }
    f.write_str(std::str::from_utf8(&buf[i..]).unwrap_or("0"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_num(text: &str, expected: Option<f64>) {
        let got = parse_f64(text.as_bytes());
        assert_eq!(
            got.map(f64::to_bits),
            expected.map(f64::to_bits),
            "parsing {text}"
        );
    }

    #[test]
    fn numbers_parse_like_std() {
        check_num("125.096", Some(125.096));
        check_num("-0", Some(-0.0));
        check_num("0.0125", Some(0.0125));
        check_num("+3", Some(3.0));
        check_num("1e3", Some(1000.0));
        check_num("12345678901234567890.5", Some(12345678901234567890.5));
        check_num(".5", Some(0.5));
        check_num("5.", Some(5.0));
        check_num(".", None);
        check_num("-", None);
        check_num("inf", None);
        check_num("nan", None);
        check_num("1e400", None);
        check_num("1.2.3", None);
        for s in [
            "0.1",
            "36.6",
            "-0.554",
            "0.00717373",
            "1797058874",
            "90.123456",
        ] {
            check_num(s, s.parse().ok());
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(20000))]

        /// The fast path prints exactly what the general shortest round-trip `Display` does.
        #[test]
        fn fast_number_formatting_equals_display(
            m in -10_000_000i64..10_000_000, e in 0u32..6, x in proptest::prelude::any::<f64>()
        ) {
            let short = m as f64 / 10f64.powi(e as i32);
            for v in [short, x, -short] {
                // Below 1e-4 the codec takes C's exponent form instead (tested above).
                if v.is_finite() && (v == 0.0 || v.abs() >= 1e-4) {
                    proptest::prop_assert_eq!(Num(v).to_string(), format!("{v}"));
                }
            }
        }
    }

    #[test]
    fn numbers_format_shortest() {
        assert_eq!(Num(-0.5).to_string(), "-0.5");
        assert_eq!(Num(0.0125).to_string(), "0.0125");
        assert_eq!(Num(130600.0).to_string(), "130600");
        assert_eq!(Num(-13.0).to_string(), "-13");
        assert_eq!(Num(0.05).to_string(), "0.05");
        assert_eq!(Num(100.0).to_string(), "100");
        assert_eq!(Num(-0.0).to_string(), "-0");
        assert_eq!(Num(0.1 + 0.2).to_string(), "0.30000000000000004");
        assert_eq!(Num(1e-7).to_string(), "1e-07");
        assert_eq!(Num(-4.99413e-25).to_string(), "-4.99413e-25");
        assert_eq!(Num(1.5e-5).to_string(), "1.5e-05");
        assert_eq!(Num(0.0001).to_string(), "0.0001");
        assert_eq!(Num(1e-123).to_string(), "1e-123");
        for v in [1e-7, -4.99413e-25, 1.5e-5, 1e-123] {
            check_num(&Num(v).to_string(), Some(v));
        }
        assert_eq!(Num(f64::NAN).to_string(), "0");
    }
}
