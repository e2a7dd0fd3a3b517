//! The channel CSV's number text, byte for byte what `format!("{:.6e}")` writes, without an exact big-number conversion per value.

/// 10^k for k = −300..=300, each the f64 nearest to it (Rust's parser rounds correctly).
fn pow10(k: i32) -> f64 {
    static TABLE: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    let t = TABLE.get_or_init(|| (-300..=300).map(|k| format!("1e{k}").parse().unwrap_or(f64::NAN)).collect());
    t[(k + 300) as usize]
}

/// A non-zero magnitude `a` as seven digits n (10⁶ ≤ n < 10⁷) and a decimal exponent e, with
/// a = n · 10^(e − 6) rounded as the exact value rounds; None where the product below cannot
/// decide it (see [`push_exp6`]).
fn seven_digits(a: f64) -> Option<(u32, i32)> {
    if !(1e-290..1e290).contains(&a) {
        return None;
    }
    // floor(log10 a) is floor(e2 · log10 2) or one more (e2 = floor(log2 a)).
    let e2 = ((a.to_bits() >> 52) as i32) - 1023;
    let mut e10 = (e2 * 78_913) >> 18;
    let mut y = a * pow10(6 - e10);
    if y >= 1e7 {
        e10 += 1;
        y = a * pow10(6 - e10);
    }
    if !(999_999.5..1e7).contains(&y) {
        return None;
    }
    // y is positive, so truncation is its floor.
    let whole = y as u32;
    let frac = y - f64::from(whole);
    if (frac - 0.5).abs() < 1e-7 {
        return None;
    }
    let n = whole + u32::from(frac > 0.5);
    // 9 999 999.5 and above round up into the next decade: 1.000000e(e + 1).
    Some(if n == 10_000_000 { (1_000_000, e10 + 1) } else { (n, e10) })
}

/// Appends `v` as `format!("{:.6e}", v)` writes it: seven significant digits, the exact value
/// rounded (`-1.234500e3`, `5.000000e-7`, `0.000000e0`).
///
/// The seven digits are `|v| · 10^(6 − e)` rounded to an integer, with the product taken in f64:
/// its relative error is at most two roundings (2.3·10⁻¹⁶, 2.3·10⁻⁹ of a unit at 10⁷), so
/// wherever the product is farther than 10⁻⁷ of a unit from a rounding midpoint the integer is
/// the exact value's rounding. Closer to a midpoint (about one value in five million), and for
/// subnormals, magnitudes beyond 10^±290, infinities and NaN, `format!` writes it.
#[inline]
pub fn push_exp6(out: &mut Vec<u8>, v: f64) {
    if v == 0.0 {
        // One fixed-size copy, the tail cut off (as below).
        let (text, used) = if v.is_sign_negative() { (b"-0.000000e0     ", 11) } else { (b"0.000000e0      ", 10) };
        let len = out.len();
        out.extend_from_slice(text);
        out.truncate(len + used);
        return;
    }
    push_exp6_nonzero(out, v);
}

/// "00" to "99": the two digits of each number below 100.
const PAIRS: &[u8; 200] = b"0001020304050607080910111213141516171819\
    2021222324252627282930313233343536373839\
    4041424344454647484950515253545556575859\
    6061626364656667686970717273747576777879\
    8081828384858687888990919293949596979899";

/// The two digits of `two` < 100 as a little-endian u16's bytes.
fn pair(two: u32) -> u64 {
    let k = 2 * two as usize;
    u64::from(PAIRS[k]) | u64::from(PAIRS[k + 1]) << 8
}

/// [`push_exp6`] for a value that is not zero.
fn push_exp6_nonzero(out: &mut Vec<u8>, v: f64) {
    let Some((n, e10)) = seven_digits(v.abs()) else {
        use std::io::Write as _;
        let _ = write!(out, "{v:.6e}");
        return;
    };
    // `d.dddddd`, eight bytes, as a little-endian u64.
    let rest = n % 1_000_000;
    let mantissa = u64::from(b'0' + (n / 1_000_000) as u8)
        | u64::from(b'.') << 8
        | pair(rest / 10_000) << 16
        | pair(rest / 100 % 100) << 32
        | pair(rest % 100) << 48;
    // `e[-]d[d[d]]`, two to five bytes.
    let e = e10.unsigned_abs();
    let (digits, digit_count) = if e < 10 {
        (u64::from(b'0' + e as u8), 1)
    } else if e < 100 {
        (pair(e), 2)
    } else {
        (u64::from(b'0' + (e / 100) as u8) | pair(e % 100) << 8, 3)
    };
    let minus = u32::from(e10 < 0);
    let exponent = u64::from(b'e') | (u64::from(b'-') * u64::from(minus)) << 8 | digits << (8 + 8 * minus);
    // The sign's byte if any, then the two parts: one 16-byte copy, the tail cut off.
    let sign = u32::from(v < 0.0);
    let text = (u128::from(b'-') * u128::from(sign))
        | u128::from(mantissa) << (8 * sign)
        | u128::from(exponent) << (64 + 8 * sign);
    let len = out.len();
    out.extend_from_slice(&text.to_le_bytes());
    out.truncate(len + (sign + 9 + minus + digit_count) as usize);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic stream of test values (xorshift), no crate needed.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
    }

    fn check(v: f64) {
        let mut bytes = Vec::new();
        push_exp6(&mut bytes, v);
        assert_eq!(
            std::str::from_utf8(&bytes),
            Ok(format!("{v:.6e}").as_str()),
            "{{:.6e}} of {v:?} ({:#018x})",
            v.to_bits()
        );
    }

    #[test]
    fn the_texts_are_formats_to_the_byte() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        // Every bit pattern's kind: random bits over the whole range (NaNs, infinities and
        // subnormals among them).
        for _ in 0..300_000 {
            check(f64::from_bits(rng.next()));
        }
        // Values of a run's size: physical magnitudes from 1e-12 to 1e7, either sign.
        for _ in 0..300_000 {
            let m = (rng.next() >> 11) as f64 / (1u64 << 53) as f64;
            let e = (rng.next() % 20) as i32 - 12;
            let sign = if rng.next() & 1 == 0 { 1.0 } else { -1.0 };
            check(sign * m * 10f64.powi(e));
        }
        // Decimals with few digits (sensor values on a grid, 0.1 steps), and the eight-digit
        // midpoints `…5` with their neighbours, where the fast path hands over to `format!`.
        for k in 0..200_000u64 {
            let v = (k as f64) * 0.1 - 7_000.0;
            check(v);
            let mid: f64 = format!("{}.{:07}5e{}", 1 + k % 9, rng.next() % 10_000_000, (k % 40) as i32 - 20)
                .parse()
                .unwrap_or(1.0);
            for w in [mid, f64::from_bits(mid.to_bits() + 1), f64::from_bits(mid.to_bits() - 1)] {
                check(w);
            }
        }
        // Round-up carries across a decade, exact powers of ten and their neighbours, the ends
        // of the normal range.
        for e in -307..=308 {
            let p: f64 = format!("1e{e}").parse().unwrap_or(1.0);
            for w in
                [p, f64::from_bits(p.to_bits() + 1), f64::from_bits(p.to_bits() - 1), p * 9.9999995, -p * 9.99999951]
            {
                check(w);
            }
        }
        for v in [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            5e-324,
            f64::INFINITY,
            f64::NAN,
            1.0,
            -1.0,
            0.5,
            123.456,
        ] {
            check(v);
        }
    }
}
