//! Field splitting and number parsing for the hot loop: no allocation, no panics.

/// Most fields a line may have before it is a wrong column count for sure.
pub(crate) const MAX_FIELDS: usize = 48;

/// Field boundaries of one line, as (start, end) byte offsets.
pub(crate) struct Fields {
    pub n: usize,
    pub span: [(u32, u32); MAX_FIELDS],
}

impl Fields {
    pub fn new() -> Self {
        Self {
            n: 0,
            span: [(0, 0); MAX_FIELDS],
        }
    }

    /// The `i`-th field of `line` (empty when out of range).
    #[inline]
    pub fn get<'a>(&self, line: &'a [u8], i: usize) -> &'a [u8] {
        if i >= self.n.min(MAX_FIELDS) {
            return &[];
        }
        let (s, e) = self.span[i];
        line.get(s as usize..e as usize).unwrap_or(&[])
    }
}

#[inline]
fn is_space(b: u8) -> bool {
    b == b' ' || b == b'\t' || b == b'\r'
}

/// Split on runs of spaces and tabs (the NGSIM text format). `n` counts all fields, also those
/// past [`MAX_FIELDS`].
#[inline]
pub(crate) fn split_whitespace(line: &[u8], out: &mut Fields) {
    let mut n = 0usize;
    let mut i = 0usize;
    let len = line.len();
    while i < len {
        while i < len && is_space(line[i]) {
            i += 1;
        }
        if i == len {
            break;
        }
        let s = i;
        while i < len && !is_space(line[i]) {
            i += 1;
        }
        if n < MAX_FIELDS {
            out.span[n] = (s as u32, i as u32);
        }
        n += 1;
    }
    out.n = n;
}

/// Split on a delimiter byte (the portal CSV); fields are trimmed of spaces and one pair of
/// double quotes. Quoted delimiters are not supported (NGSIM files have none).
#[inline]
pub(crate) fn split_delimited(line: &[u8], delim: u8, out: &mut Fields) {
    let mut n = 0usize;
    let mut s = 0usize;
    let len = line.len();
    let mut push = |s: usize, e: usize, n: &mut usize| {
        if *n < MAX_FIELDS {
            let (mut a, mut b) = (s, e);
            while a < b && is_space(line[a]) {
                a += 1;
            }
            while b > a && is_space(line[b - 1]) {
                b -= 1;
            }
            if b >= a + 2 && line[a] == b'"' && line[b - 1] == b'"' {
                a += 1;
                b -= 1;
            }
            out.span[*n] = (a as u32, b as u32);
        }
        *n += 1;
    };
    for (i, &b) in line.iter().enumerate() {
        if b == delim {
            push(s, i, &mut n);
            s = i + 1;
        }
    }
    push(s, len, &mut n);
    out.n = n;
}

/// An unsigned integer: digits, optionally followed by `.` and zeros (the portal writes some
/// integer columns as `121.0`). At most 18 digits.
#[inline]
pub(crate) fn parse_uint(f: &[u8]) -> Option<u64> {
    let mut v: u64 = 0;
    let mut i = 0;
    while i < f.len() && f[i].is_ascii_digit() {
        v = v * 10 + u64::from(f[i] - b'0');
        i += 1;
    }
    if i == 0 || i > 18 {
        return None;
    }
    if i < f.len() && (f[i] != b'.' || !f[i + 1..].iter().all(|&b| b == b'0')) {
        return None;
    }
    Some(v)
}

/// A finite decimal number, parsed with `fast-float2` (correctly rounded, Eisel–Lemire).
#[inline]
pub(crate) fn parse_f64(f: &[u8]) -> Option<f64> {
    match fast_float2::parse::<f64, _>(f) {
        Ok(v) if v.is_finite() => Some(v),
        _ => None,
    }
}

/// A cheap check for columns the store does not keep: empty, or only characters of a number.
#[inline]
pub(crate) fn looks_numeric(f: &[u8]) -> bool {
    f.iter()
        .all(|&b| b.is_ascii_digit() || matches!(b, b'.' | b'-' | b'+' | b'e' | b'E'))
}

/// Show a field in a message: at most 40 characters, non-printable bytes escaped.
pub(crate) fn show(f: &[u8]) -> String {
    let s: String = String::from_utf8_lossy(&f[..f.len().min(40)])
        .chars()
        .flat_map(|c| {
            if c.is_control() {
                c.escape_default().collect::<Vec<_>>()
            } else {
                vec![c]
            }
        })
        .collect();
    if f.len() > 40 {
        format!("'{s}…'")
    } else {
        format!("'{s}'")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integers() {
        assert_eq!(parse_uint(b"352"), Some(352));
        assert_eq!(parse_uint(b"121.0"), Some(121));
        assert_eq!(parse_uint(b"1118846980200"), Some(1_118_846_980_200));
        assert_eq!(parse_uint(b"12.5"), None);
        assert_eq!(parse_uint(b"-3"), None);
        assert_eq!(parse_uint(b""), None);
        assert_eq!(parse_uint(b"abc"), None);
        assert_eq!(parse_uint(b"1234567890123456789"), None);
    }

    #[test]
    fn floats() {
        assert_eq!(parse_f64(b"40.00"), Some(40.0));
        assert_eq!(parse_f64(b"-4.178999999999999"), Some(-4.178999999999999));
        assert_eq!(parse_f64(b"nan"), None);
        assert_eq!(parse_f64(b"inf"), None);
        assert_eq!(parse_f64(b"1.5x"), None);
        assert_eq!(parse_f64(b""), None);
    }

    #[test]
    fn splitting() {
        let line = b"  2 13\t437  1118846980200 ";
        let mut f = Fields::new();
        split_whitespace(line, &mut f);
        assert_eq!(f.n, 4);
        assert_eq!(f.get(line, 1), b"13");
        assert_eq!(f.get(line, 3), b"1118846980200");
        let line = b"a, \"b\" ,,c";
        split_delimited(line, b',', &mut f);
        assert_eq!(f.n, 4);
        assert_eq!(f.get(line, 1), b"b");
        assert_eq!(f.get(line, 2), b"");
        assert_eq!(f.get(line, 3), b"c");
    }
}
