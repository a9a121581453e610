//! Fast decimal parsing for the scene readers.
//!
//! Most numbers in scene files have at most seven significant digits and a small exponent. Those
//! are parsed exactly with Clinger's fast path: the digits as an integer m < 2^24 and a power of
//! ten 10^k with |k| <= 10 are both exact in f32, so one multiplication or division rounds
//! correctly. Everything else goes to the standard library's (correctly rounded) parser, so the
//! result always equals `str::parse::<f32>`.

const POWERS: [f32; 11] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10];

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
    let (negative, i) = match bytes.first()? {
        b'-' => (true, 1),
        b'+' => (false, 1),
        _ => (false, 0),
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
    if i != bytes.len() || mantissa >= 1 << 24 || !(-10..=10).contains(&exponent) {
        return None;
    }
    let m = mantissa as f32;
    let value = if exponent >= 0 {
        m * POWERS[exponent as usize]
    } else {
        m / POWERS[(-exponent) as usize]
    };
    Some(if negative { -value } else { value })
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
        #![proptest_config(ProptestConfig { cases: 20000, .. ProptestConfig::default() })]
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
