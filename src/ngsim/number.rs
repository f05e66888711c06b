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

const ONES: u64 = 0x0101_0101_0101_0101;
const LO7: u64 = 0x7f7f_7f7f_7f7f_7f7f;

/// One bit per byte of `w` (bit k = byte k, little-endian) that is a space, tab or CR.
/// Exact SWAR zero-byte test: `!(((v & 0x7f..) + 0x7f..) | v | 0x7f..)` has 0x80 exactly in
/// the zero bytes of `v` (no carry crosses a byte).
#[inline(always)]
fn space_bits(w: u64) -> u32 {
    let zero = |v: u64| !(((v & LO7).wrapping_add(LO7)) | v | LO7);
    let m = zero(w ^ (ONES * 0x20)) | zero(w ^ (ONES * 0x09)) | zero(w ^ (ONES * 0x0d));
    // Gather the eight 0x80 bits into the low byte.
    (((m >> 7).wrapping_mul(0x0102_0408_1020_4080)) >> 56) as u32
}

/// Split on runs of spaces, tabs and CRs (the NGSIM text format), eight bytes at a time: only
/// the bytes where a field starts or ends are visited. `n` counts all fields, also those past
/// [`MAX_FIELDS`].
#[inline]
pub(crate) fn split_whitespace(line: &[u8], out: &mut Fields) {
    let mut n = 0usize;
    let mut start = 0usize;
    let mut in_field = false;
    let mut record = |s: usize, e: usize, n: &mut usize| {
        if *n < MAX_FIELDS {
            out.span[*n] = (s as u32, e as u32);
        }
        *n += 1;
    };
    let mut chunks = line.chunks_exact(8);
    let mut base = 0usize;
    for c in &mut chunks {
        let mut w = [0u8; 8];
        w.copy_from_slice(c);
        let sep = space_bits(u64::from_le_bytes(w));
        // Bit k set where byte k differs in kind from the byte before it.
        let prev = if in_field { 0 } else { 1 };
        let mut changes = (sep ^ ((sep << 1) | prev)) & 0xff;
        while changes != 0 {
            let k = changes.trailing_zeros() as usize;
            changes &= changes - 1;
            if in_field {
                record(start, base + k, &mut n);
            } else {
                start = base + k;
            }
            in_field = !in_field;
        }
        base += 8;
    }
    for (k, &b) in chunks.remainder().iter().enumerate() {
        let is_sep = b == b' ' || b == b'\t' || b == b'\r';
        if in_field && is_sep {
            record(start, base + k, &mut n);
            in_field = false;
        } else if !in_field && !is_sep {
            start = base + k;
            in_field = true;
        }
    }
    if in_field {
        record(start, line.len(), &mut n);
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

    /// The byte-by-byte definition the SWAR splitter must match.
    fn naive(line: &[u8]) -> Vec<&[u8]> {
        line.split(|&b| b == b' ' || b == b'\t' || b == b'\r')
            .filter(|f| !f.is_empty())
            .collect()
    }

    #[test]
    fn space_bits_is_exact() {
        for pattern in 0u32..256 {
            let mut w = [b'7'; 8];
            for (k, b) in w.iter_mut().enumerate() {
                if pattern >> k & 1 == 1 {
                    *b = [b' ', b'\t', b'\r'][k % 3];
                }
            }
            assert_eq!(space_bits(u64::from_le_bytes(w)), pattern);
        }
        // Bytes next to separators in value (0x1f, 0x21, 0x08, 0x0a, 0x0c, 0x0e, 0xa0) are not.
        let w = [0x1f, 0x21, 0x08, 0x0a, 0x0c, 0x0e, 0xa0, 0x00];
        assert_eq!(space_bits(u64::from_le_bytes(w)), 0);
    }

    #[test]
    fn swar_split_matches_the_definition() {
        let mut f = Fields::new();
        let mut seed = 12345u64;
        for len in 0..200 {
            for _ in 0..20 {
                let line: Vec<u8> = (0..len)
                    .map(|_| {
                        seed = seed
                            .wrapping_mul(6364136223846793005)
                            .wrapping_add(1442695040888963407);
                        [b'1', b'.', b' ', b'\t', b'\r', b'a', 0u8, b' '][(seed >> 61) as usize]
                    })
                    .collect();
                split_whitespace(&line, &mut f);
                let want = naive(&line);
                assert_eq!(f.n, want.len());
                for (i, w) in want.iter().enumerate().take(MAX_FIELDS) {
                    assert_eq!(f.get(&line, i), *w);
                }
            }
        }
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
