//! Numbers as the page, the CLI's tables and the CSV notes print them for reading: the minus
//! sign (−, U+2212) rather than a hyphen, significant digits without trailing zeros, signs
//! written where they matter, and counts with their noun in the right number ("1 car",
//! "2 cars"). A leaf: it imports nothing of the crate.

/// The minus sign of printed numbers.
pub const MINUS: char = '\u{2212}';

fn with_minus(s: String) -> String {
    s.replace('-', "\u{2212}")
}

/// `v` to `digits` significant digits (at least 1), trailing zeros dropped: 143.2 → "143",
/// −2.2345 → "−2.23"; below 10⁻³ or from 10⁶ on in powers of ten ("1.2e−4"); "–" for NaN,
/// "∞"/"−∞" for infinities. The page's `fmt` rounds the same way.
pub fn number(v: f64, digits: usize) -> String {
    if v.is_nan() {
        return "–".into();
    }
    if v.is_infinite() {
        return if v > 0.0 {
            "∞".into()
        } else {
            "−∞".into()
        };
    }
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e6).contains(&a) {
        return with_minus(format!("{v:.2e}"));
    }
    let d = digits.max(1);
    let rounded: f64 = format!("{v:.*e}", d - 1).parse().unwrap_or(v);
    // −0 prints as 0.
    with_minus(format!("{}", rounded + 0.0))
}

/// `v` with exactly `decimals` decimals and the minus sign: fixed(−0.381, 2) = "−0.38".
pub fn fixed(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    // A value that rounds to zero prints without a sign.
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        return s.trim_start_matches('-').to_string();
    }
    with_minus(s)
}

/// `v` with `decimals` decimals and its sign always written: "+3.03", "−1.89", "0.00".
pub fn signed(v: f64, decimals: usize) -> String {
    let s = fixed(v, decimals);
    if s.starts_with(MINUS) || s.trim_start_matches(['0', '.']).is_empty() {
        s
    } else {
        format!("+{s}")
    }
}

/// "1 car", "2 cars", "0 cars": `n` and `noun` (singular; the plural adds an s).
pub fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_as_written() {
        assert_eq!(number(143.2, 3), "143");
        assert_eq!(number(-2.2345, 3), "−2.23");
        assert_eq!(number(33.333333333333336, 3), "33.3");
        assert_eq!(number(120.00000000000001, 4), "120");
        assert_eq!(number(0.5, 3), "0.5");
        assert_eq!(number(0.0, 3), "0");
        assert_eq!(number(-0.0, 3), "0");
        assert_eq!(number(1.5e-4, 3), "1.50e−4");
        assert_eq!(number(2.5e7, 3), "2.50e7");
        assert_eq!(number(f64::NAN, 3), "–");
        assert_eq!(number(f64::NEG_INFINITY, 3), "−∞");
        assert_eq!(fixed(-0.381, 2), "−0.38");
        assert_eq!(fixed(-0.001, 2), "0.00");
        assert_eq!(signed(3.031, 2), "+3.03");
        assert_eq!(signed(-1.886, 2), "−1.89");
        assert_eq!(signed(0.0, 2), "0.00");
        assert_eq!(count(1, "car"), "1 car");
        assert_eq!(count(2, "car"), "2 cars");
        assert_eq!(count(0, "seed"), "0 seeds");
    }
}
