//! Fast decimal parsing for the scene readers.
//!
//! Most numbers in scene files have at most seven significant digits and a small exponent. Those
//! are parsed exactly with Clinger's fast path: the digits as an integer m < 2^24 and a power of
//! ten 10^k with |k| <= 10 are both exact in f32, so one multiplication or division rounds
//! correctly. Numbers with more digits (m < 2^53) or a larger exponent (|k| <= 22, such as the
//! 7.30595e-17 of a mesh normal) take the same path in f64, where both are exact: the f64
//! quotient is correctly rounded, and rounding it again to f32 is still correct because f64
//! carries more than 2 * 24 + 2 bits (Figueroa, "When is double rounding innocuous?", SIGNUM
//! Newsletter 30(3), 1995). Everything else goes to the standard library's (correctly rounded)
//! parser, so the result always equals `str::parse::<f32>`.

const POWERS: [f32; 11] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10];
const POWERS_F64: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Parses a decimal number; None where `str::parse::<f32>` fails.
#[inline]
pub fn parse_f32(text: &str) -> Option<f32> {
    fast_path(text.as_bytes()).or_else(|| text.parse::<f32>().ok())
}

/// Reads a run of decimal digits into `mantissa`; returns the new position and the count.
#[inline(always)]
fn digits(bytes: &[u8], mut i: usize, mantissa: &mut u64) -> (usize, usize) {
    let start = i;
    while let Some(&b) = bytes.get(i) {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        // Wrapping: more than 19 digits are rejected below, before the value is used.
        *mantissa = mantissa.wrapping_mul(10).wrapping_add(d as u64);
        i += 1;
    }
    (i, i - start)
}

#[inline]
fn fast_path(bytes: &[u8]) -> Option<f32> {
    match fast_prefix(bytes, 0)? {
        (value, end) if end == bytes.len() => Some(value),
        _ => None,
    }
}

/// The fast path on the number that starts at `bytes[start]`, stopping at the first byte that
/// cannot continue it: the value and that byte's position. The caller checks that the number
/// ends its token there (a reader can so parse straight from its buffer, without cutting the
/// token out first); it is then exactly `fast_path` of the token, and None where that is None.
#[inline(always)]
pub fn fast_prefix(bytes: &[u8], start: usize) -> Option<(f32, usize)> {
    let (negative, i) = match bytes.get(start)? {
        b'-' => (true, start + 1),
        b'+' => (false, start + 1),
        _ => (false, start),
    };
    let mut mantissa = 0u64;
    let (mut i, integer_digits) = digits(bytes, i, &mut mantissa);
    let mut fraction_digits = 0;
    if bytes.get(i) == Some(&b'.') {
        (i, fraction_digits) = digits(bytes, i + 1, &mut mantissa);
    }
    let total = integer_digits + fraction_digits;
    if total == 0 || total > 19 {
        return None;
    }
    let mut exponent = -(fraction_digits as i32);
    if let Some(b'e' | b'E') = bytes.get(i) {
        let (exponent_negative, j) = match bytes.get(i + 1)? {
            b'-' => (true, i + 2),
            b'+' => (false, i + 2),
            _ => (false, i + 1),
        };
        let mut e = 0u64;
        let (j, count) = digits(bytes, j, &mut e);
        if count == 0 || count > 4 {
            return None;
        }
        i = j;
        exponent += if exponent_negative {
            -(e as i32)
        } else {
            e as i32
        };
    }
    let value = if mantissa < 1 << 24 && (-10..=10).contains(&exponent) {
        let m = mantissa as f32;
        if exponent >= 0 {
            m * POWERS[exponent as usize]
        } else {
            m / POWERS[(-exponent) as usize]
        }
    } else if mantissa < 1 << 53 && (-22..=22).contains(&exponent) {
        // Below 2^53 * 10^22 < f32::MAX and above 10^-22: no overflow, no subnormal.
        let m = mantissa as f64;
        let wide = if exponent >= 0 {
            m * POWERS_F64[exponent as usize]
        } else {
            m / POWERS_F64[(-exponent) as usize]
        };
        wide as f32
    } else {
        return None;
    };
    Some((if negative { -value } else { value }, i))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn same(text: &str) {
        let expected = text.parse::<f32>().ok();
        let got = parse_f32(text);
        assert_eq!(got.map(f32::to_bits), expected.map(f32::to_bits), "{text}");
    }

    #[test]
    fn known_values_match_the_standard_parser() {
        for text in [
            "0",
            "-0",
            "1",
            "-1",
            "0.5",
            "0.998559",
            "-2.55836e-17",
            "1.24194e-14",
            "16.902",
            "100000",
            "1e10",
            "1e11",
            "3.0827",
            ".5",
            "5.",
            "+2",
            "1e-10",
            "16777216",
            "16777217",
            "7.30595e-17",
            "2.22045e-16",
            "1.000000059604645",
            "1.000000059604644",
            "9007199254740991e-22",
            "9007199254740992e-22",
            "3.4e22",
            "1e-22",
            "1e-23",
            "0.1",
            "123456.7",
            "9.999999",
            "1E3",
            "2e+2",
            "nan",
            "inf",
            "-inf",
            "abc",
            "1.2.3",
            "",
            "-",
            ".",
            "1e",
            "1e+",
            "--1",
            "0x10",
            "1_0",
            "00000000000000012",
            "0.000000000001",
            "340282350000000000000000000000000000000",
            "1e39",
        ] {
            same(text);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 20000,
            rng_seed: proptest::test_runner::RngSeed::Fixed(14),
            .. ProptestConfig::default()
        })]
        #[test]
        fn long_mantissas_and_wide_exponents_match_the_standard_parser(
            negative in any::<bool>(), digits in 1u64..(1 << 53), point in 0usize..17,
            exponent in -30i32..30
        ) {
            // Up to 16 digits with the point anywhere and exponents past the f32 range of the
            // fast path: the f64 path (and its edges, 2^53 and 10^22) against the standard one.
            let mut text = digits.to_string();
            let point = point.min(text.len());
            text.insert(text.len() - point, '.');
            if negative { text.insert(0, '-'); }
            text.push_str(&format!("e{exponent}"));
            same(&text);
        }

        #[test]
        fn random_decimals_match_the_standard_parser(
            negative in any::<bool>(), integer in 0u64..100_000_000, fraction in 0u64..10_000_000,
            fraction_digits in 0usize..9, exponent in -40i32..40, with_exponent in any::<bool>()
        ) {
            let mut text = String::new();
            if negative { text.push('-'); }
            text.push_str(&integer.to_string());
            if fraction_digits > 0 {
                let f = format!("{fraction:07}");
                text.push('.');
                text.push_str(&f[..fraction_digits.min(f.len())]);
            }
            if with_exponent { text.push_str(&format!("e{exponent}")); }
            same(&text);
        }
    }
}
