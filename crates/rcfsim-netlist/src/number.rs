//! SPICE numbers: `10k`, `4.7uF`, `1e-3`, `2.5E+6`, `1MEGohm`.
//!
//! A number is an optional sign, digits with an optional decimal point, an
//! optional exponent (`e`/`E`, optional sign, digits), an optional scale
//! suffix and then an optional unit made of letters only, which is ignored.
//! Suffixes are case-insensitive:
//!
//! | suffix | scale | | suffix | scale |
//! | --- | --- | --- | --- | --- |
//! | `t` | 1e12 | | `m` | 1e-3 |
//! | `g` | 1e9 | | `u`, `µ` | 1e-6 |
//! | `meg` | 1e6 | | `n` | 1e-9 |
//! | `k` | 1e3 | | `p` | 1e-12 |
//! | `mil` | 25.4e-6 | | `f` | 1e-15 |
//!
//! As in SPICE, `m` is milli (`1m` = `1ms` = `1mF` = 1e-3) and only `meg`
//! is mega; a letter that is no suffix starts the unit (`5V`, `2A`, `3ohm`
//! are 5, 2 and 3; there is no atto, so `1a` is one ampere).

/// Parse a SPICE number; `None` when `text` is not one (`abc`, `1..2`,
/// `1n4148`, where the tail after the suffix holds a digit) or when the
/// value is not finite (`1e999`).
///
/// ```
/// use rcfsim_netlist::parse_number;
/// assert_eq!(parse_number("10kohm"), Some(1e4));
/// assert_eq!(parse_number("1uF"), Some(1e-6));
/// assert_eq!(parse_number("1MEGohm"), Some(1e6));
/// assert_eq!(parse_number("1ms"), Some(1e-3));
/// assert_eq!(parse_number("out"), None);
/// ```
pub fn parse_number(text: &str) -> Option<f64> {
    let b = text.as_bytes();
    let mut i = 0;
    if matches!(b.first(), Some(b'+' | b'-')) {
        i = 1;
    }
    let mut digits = count_digits(&b[i..]);
    i += digits;
    if b.get(i) == Some(&b'.') {
        i += 1;
        let frac = count_digits(&b[i..]);
        digits += frac;
        i += frac;
    }
    if digits == 0 {
        return None;
    }
    let mantissa = &text[..i];

    // Exponent, only when digits follow (`1e` is one with unit `e`).
    let mut exponent: i64 = 0;
    if matches!(b.get(i), Some(b'e' | b'E')) {
        let mut j = i + 1;
        let negative = b.get(j) == Some(&b'-');
        if matches!(b.get(j), Some(b'+' | b'-')) {
            j += 1;
        }
        let n = count_digits(&b[j..]);
        if n > 0 {
            // Absurd exponents saturate; the value then over- or underflows.
            let magnitude: i64 = text[j..j + n].parse().unwrap_or(100_000).min(100_000);
            exponent = if negative { -magnitude } else { magnitude };
            i = j + n;
        }
    }

    // Everything consumed so far is ASCII, so `i` is a char boundary.
    let (scale, unit) = scale_suffix(&text[i..]);
    if !unit.chars().all(char::is_alphabetic) {
        return None;
    }
    let value = match scale {
        Scale::Decade(d) => decimal(mantissa, exponent + d)?,
        Scale::Mil => decimal(mantissa, exponent)? * 25.4e-6,
    };
    value.is_finite().then_some(value)
}

/// `MANTISSAeEXPONENT` read as the nearest `f64`, the text composed on the
/// stack (numbers are most of a deck's words).
fn decimal(mantissa: &str, exponent: i64) -> Option<f64> {
    if exponent == 0 {
        // The same number: the mantissa alone is valid float syntax.
        return mantissa.parse().ok();
    }
    let mut buf = [0u8; 64];
    let m = mantissa.as_bytes();
    // Room for 'e', a sign and the 19 digits of an i64.
    if m.len() + 21 > buf.len() {
        return format!("{mantissa}e{exponent}").parse().ok();
    }
    buf[..m.len()].copy_from_slice(m);
    let mut len = m.len();
    buf[len] = b'e';
    len += 1;
    if exponent < 0 {
        buf[len] = b'-';
        len += 1;
    }
    let mut digits = [0u8; 20];
    let (mut e, mut k) = (exponent.unsigned_abs(), 0);
    loop {
        digits[k] = b'0' + (e % 10) as u8;
        k += 1;
        e /= 10;
        if e == 0 {
            break;
        }
    }
    for &d in digits[..k].iter().rev() {
        buf[len] = d;
        len += 1;
    }
    std::str::from_utf8(&buf[..len]).ok()?.parse().ok()
}

/// True when `text` starts like a number (a digit, or a point then a digit,
/// after an optional sign): such a word in a value position that
/// [`parse_number`] rejects is a mistyped number rather than a name.
pub fn looks_numeric(text: &str) -> bool {
    let rest = text.strip_prefix(['+', '-']).unwrap_or(text);
    let mut chars = rest.chars();
    match chars.next() {
        Some(c) if c.is_ascii_digit() => true,
        Some('.') => chars.next().is_some_and(|c| c.is_ascii_digit()),
        _ => false,
    }
}

enum Scale {
    /// Times ten to this power.
    Decade(i64),
    /// Times 25.4e-6.
    Mil,
}

fn count_digits(b: &[u8]) -> usize {
    b.iter().take_while(|c| c.is_ascii_digit()).count()
}

/// Split `rest` (what follows the mantissa and exponent) into a scale and
/// the unit after it.
fn scale_suffix(rest: &str) -> (Scale, &str) {
    let starts = |p: &str| rest.get(..p.len()).is_some_and(|s| s.eq_ignore_ascii_case(p));
    if starts("meg") {
        return (Scale::Decade(6), &rest[3..]);
    }
    if starts("mil") {
        return (Scale::Mil, &rest[3..]);
    }
    let Some(c) = rest.chars().next() else {
        return (Scale::Decade(0), rest);
    };
    let decade = match c.to_ascii_lowercase() {
        't' => 12,
        'g' => 9,
        'k' => 3,
        'm' => -3,
        'u' | 'µ' | 'μ' => -6,
        'n' => -9,
        'p' => -12,
        'f' => -15,
        _ => return (Scale::Decade(0), rest),
    };
    (Scale::Decade(decade), &rest[c.len_utf8()..])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn number_table() {
        let table: &[(&str, f64)] = &[
            ("0", 0.0),
            ("1", 1.0),
            ("-1", -1.0),
            ("+2", 2.0),
            ("1.5", 1.5),
            (".5", 0.5),
            ("-.5", -0.5),
            ("5.", 5.0),
            ("1e-3", 1e-3),
            ("1E3", 1e3),
            ("2.5E+6", 2.5e6),
            ("1.e2", 100.0),
            ("1f", 1e-15),
            ("1p", 1e-12),
            ("1n", 1e-9),
            ("1u", 1e-6),
            ("1µ", 1e-6),
            ("1m", 1e-3),
            ("1k", 1e3),
            ("1meg", 1e6),
            ("1g", 1e9),
            ("1t", 1e12),
            ("1F", 1e-15),
            ("1P", 1e-12),
            ("1N", 1e-9),
            ("1U", 1e-6),
            ("1M", 1e-3),
            ("1K", 1e3),
            ("1MEG", 1e6),
            ("1Meg", 1e6),
            ("1G", 1e9),
            ("1T", 1e12),
            ("4.7u", 4.7e-6),
            ("4.7uF", 4.7e-6),
            ("1uF", 1e-6),
            ("10kohm", 1e4),
            ("10KOhm", 1e4),
            ("2.2k", 2200.0),
            ("5V", 5.0),
            ("5v", 5.0),
            ("2A", 2.0),
            ("1a", 1.0),
            ("3ohm", 3.0),
            ("1ms", 1e-3),
            ("1mF", 1e-3),
            ("1meg", 1e6),
            ("1MEGohm", 1e6),
            ("1megHz", 1e6),
            ("1mil", 25.4e-6),
            ("1e3k", 1e6),
            ("1e-3m", 1e-6),
            ("1e", 1.0),
            ("100nH", 100e-9),
            ("1.5ns", 1.5e-9),
            ("0.1pF", 0.1e-12),
            ("00012", 12.0),
        ];
        for &(text, want) in table {
            let got = parse_number(text).unwrap_or_else(|| panic!("'{text}' did not parse"));
            assert!(
                (got - want).abs() <= 1e-15 * want.abs(),
                "'{text}': got {got:e}, want {want:e}"
            );
        }
    }

    #[test]
    fn decimal_suffixes_round_exactly() {
        // The suffix shifts the decimal exponent instead of multiplying, so
        // `4.7u` is the f64 nearest to 4.7e-6, as if written `4.7e-6`.
        assert_eq!(parse_number("4.7u"), Some(4.7e-6));
        assert_eq!(parse_number("0.3m"), Some(0.3e-3));
        assert_eq!(parse_number("1.1k"), Some(1.1e3));
    }

    #[test]
    fn not_numbers() {
        for text in [
            "", "+", "-", ".", "-.", "e3", "abc", "k", "1..2", "1.2.3", "1n4148", "1k2", "1e+", "1-2", "2*a", "1e999",
            "-1e999", "1k_", "1 k", "nan", "inf", "0x10", "1/2",
        ] {
            assert_eq!(parse_number(text), None, "'{text}' should not parse");
        }
    }

    #[test]
    fn tiny_exponents_underflow_to_zero() {
        assert_eq!(parse_number("1e-999"), Some(0.0));
        assert_eq!(parse_number("1e-99999999999999999999999"), Some(0.0));
        assert_eq!(parse_number("1e99999999999999999999999"), None);
    }

    #[test]
    fn numeric_looking() {
        for t in ["1", "1..2", "-3x", "+.5", ".5e", "1n4148"] {
            assert!(looks_numeric(t), "{t}");
        }
        for t in ["a1", ".", "-", "-a", ".a", "", "{1}"] {
            assert!(!looks_numeric(t), "{t}");
        }
    }
}
