//! Fixed-point text of plot coordinates: the bytes of Rust's `format!("{x:.N}")` for a few
//! decimals, from integer arithmetic on the binary value instead of `core::fmt`'s exact
//! formatting (a report writes some 60 000 coordinates).

use std::fmt::Write as _;

/// `10^d` for the decimals [`push_fixed`] supports.
const POWERS_OF_TEN: [u64; 4] = [1, 10, 100, 1000];

/// Magnitudes from which [`push_fixed`] leaves the text to `core::fmt` (below it, `a 10^3`
/// is below `2^53` and every scaled significand fits in 64 bits).
const LARGEST: f64 = 1e12;

/// Appends the text of `format!("{x:.decimals$}")` for `decimals` at most 3: the value
/// `x = m 2^e` (`m` the integer significand) scaled exactly to `u = m 10^decimals 2^e`, `u`
/// rounded to an integer with ties to even (Rust rounds the exact binary value, and a tie is
/// exact), then `u / 10^decimals`, a point and `u mod 10^decimals` padded to `decimals` digits;
/// a `-` for every negative `x`, `-0.0` included, as Rust writes it. Non-finite values,
/// magnitudes of at least 1e12 and more decimals go through `core::fmt`.
pub fn push_fixed(out: &mut String, x: f64, decimals: usize) {
    let a = x.abs();
    let Some(&scale) = POWERS_OF_TEN.get(decimals) else {
        let _ = write!(out, "{x:.decimals$}");
        return;
    };
    // NaN is not below LARGEST either.
    if a.partial_cmp(&LARGEST) != Some(std::cmp::Ordering::Less) {
        let _ = write!(out, "{x:.decimals$}");
        return;
    }
    let bits = a.to_bits();
    let biased = (bits >> 52) as u32;
    let fraction = bits & ((1 << 52) - 1);
    // a = m 2^-shift; below 1e12 < 2^52 the shift is at least 1.
    let (m, shift) = if biased == 0 {
        (fraction, 1074)
    } else {
        (fraction | (1 << 52), 1075 - biased)
    };
    let scaled = m * scale; // < 2^53 * 1000 < 2^63
    let units = if shift >= 64 {
        // scaled 2^-shift < 2^63 2^-64 = 1/2: rounds to 0.
        0
    } else {
        let whole = scaled >> shift;
        let rest = scaled & ((1 << shift) - 1);
        let half = 1 << (shift - 1);
        whole + u64::from(rest > half || (rest == half && whole & 1 == 1))
    };
    // The text from its end: the decimals, the point, the integer part, the sign.
    let mut text = [0u8; 24];
    let mut at = text.len();
    let mut rest = units;
    for _ in 0..decimals {
        at -= 1;
        text[at] = b'0' + (rest % 10) as u8;
        rest /= 10;
    }
    if decimals > 0 {
        at -= 1;
        text[at] = b'.';
    }
    loop {
        at -= 1;
        text[at] = b'0' + (rest % 10) as u8;
        rest /= 10;
        if rest == 0 {
            break;
        }
    }
    if x.is_sign_negative() {
        at -= 1;
        text[at] = b'-';
    }
    // Pushed byte by byte as ASCII characters: cheaper for a few bytes than checking them as
    // UTF-8 for one `push_str`.
    out.reserve(text.len() - at);
    for &byte in &text[at..] {
        out.push(char::from(byte));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixed(x: f64, decimals: usize) -> String {
        let mut out = String::new();
        push_fixed(&mut out, x, decimals);
        out
    }

    /// Every decimal count against `format!`, for `x` and `-x`.
    fn assert_as_rust(x: f64) {
        for decimals in 0..=4 {
            for x in [x, -x] {
                assert_eq!(
                    fixed(x, decimals),
                    format!("{x:.decimals$}"),
                    "{x:e} ({:#x}) with {decimals} decimals",
                    x.to_bits()
                );
            }
        }
    }

    #[test]
    fn zeros_signs_and_non_finite_values_are_written_as_rust_writes_them() {
        for x in [
            0.0,
            f64::MIN_POSITIVE,
            5e-324,
            f64::INFINITY,
            f64::NAN,
            f64::MAX,
            1.0,
            0.04,
            0.05,
            0.06,
            0.5,
            1.5,
            2.5,
            9.95,
            99.95,
            999.5,
            LARGEST,
            LARGEST.next_down(),
        ] {
            assert_as_rust(x);
        }
        assert_eq!(fixed(-0.0, 1), "-0.0");
        assert_eq!(fixed(-0.01, 1), "-0.0");
        assert_eq!(fixed(0.25, 1), format!("{:.1}", 0.25));
    }

    #[test]
    fn ties_and_their_neighbours_round_as_rust_rounds_them() {
        // Exact ties (k + 1/2) 10^-d for d = 1..3 where they are representable, the nearest
        // doubles either side, and the decimal x.xx5 that is not a tie in binary.
        for k in 0..20_000u32 {
            for d in 1..=3 {
                let x = (f64::from(k) + 0.5) / 10f64.powi(d);
                for y in [x, x.next_down(), x.next_up()] {
                    assert_as_rust(y);
                }
            }
        }
    }

    #[test]
    fn random_values_of_every_magnitude_are_written_as_rust_writes_them() {
        let mut next = crate::report::xorshift(0x9E37_79B9_7F4A_7C15);
        for i in 0..200_000 {
            let r = next();
            // A random significand times 10^k, k from -20 to 13 (coordinates, and beyond
            // LARGEST on either side); and raw bit patterns of every exponent (fewer: Rust
            // writes hundreds of digits for the large ones).
            let k = (r % 34) as i32 - 20;
            let x = ((r >> 11) as f64 / (1u64 << 53) as f64) * 10f64.powi(k);
            assert_as_rust(x);
            if i % 8 == 0 {
                assert_as_rust(f64::from_bits(next()));
            }
        }
        for x in (0..100_000).map(|i| f64::from(i) * 0.0173 - 400.0) {
            assert_as_rust(x);
        }
    }

    #[test]
    fn a_wrong_digit_is_seen() {
        // The check the tests rely on: a text that differs from Rust's fails the comparison.
        assert_ne!(fixed(0.35, 1), "0.4");
        assert_eq!(fixed(0.35, 1), "0.3");
        assert_eq!(fixed(12.3456, 3), "12.346");
        assert_eq!(fixed(-812.25, 1), "-812.2");
        assert_eq!(fixed(812.75, 0), "813");
    }
}
