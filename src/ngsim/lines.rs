//! Line framing, the first layer of the reader: chunks of any size in, complete lines out.
//!
//! A line cut by a chunk boundary is carried over (at most [`MAX_LINE`] bytes), so the lines do
//! not depend on how the input was chunked. The framer strips a UTF-8 byte-order mark from line
//! 1 and one `\r` before each `\n`, refuses a line longer than [`MAX_LINE`], and, while its sink
//! is still sniffing the format, refuses binary input as soon as [`EARLY_CHECK`] bytes of the
//! line are in. It knows nothing of NGSIM: the sink gives the lines their meaning and turns a
//! [`FrameError`] into a message.

/// The longest line accepted, in bytes (NGSIM lines are 100–300 bytes).
pub const MAX_LINE: usize = 64 * 1024;

/// The first line is checked for binary content once this many bytes of it are in.
pub(crate) const EARLY_CHECK: usize = 4096;

const BOM: &[u8] = b"\xEF\xBB\xBF";

/// Why the framer stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum FrameError {
    /// Line `line` (1-based) is longer than [`MAX_LINE`] bytes and its start is text.
    TooLong { line: u64 },
    /// Byte `column` (1-based) of line `line` is `byte`, which no text line holds.
    Binary { line: u64, column: usize, byte: u8 },
}

/// What the framer hands its lines to.
pub(crate) trait LineSink {
    /// The sink's own refusal.
    type Error;
    /// Line `number` (1-based), without its line end (and without the BOM on line 1); `last` is
    /// true for a final line that had no line end.
    fn line(&mut self, number: u64, line: &[u8], last: bool) -> Result<(), Self::Error>;
    /// True while the sink still decides what the input is: a partial line is then checked for
    /// binary bytes once [`EARLY_CHECK`] bytes of it are in.
    fn sniffing(&self) -> bool;
}

/// Why feeding stopped: the framing or the sink.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Stop<E> {
    /// A framing refusal (too long, binary).
    Frame(FrameError),
    /// The sink's refusal.
    Sink(E),
}

/// The framer's state between chunks.
#[derive(Debug, Clone, Default)]
pub(crate) struct LineFramer {
    carry: Vec<u8>,
    lines: u64,
    bytes: u64,
}

impl LineFramer {
    /// Lines handed to the sink so far (also the number of the line last handed out).
    pub fn lines(&self) -> u64 {
        self.lines
    }

    /// Bytes fed so far.
    pub fn bytes(&self) -> u64 {
        self.bytes
    }

    /// Frame the next chunk: every line it completes goes to `sink`.
    #[inline]
    pub fn feed<S: LineSink>(&mut self, chunk: &[u8], sink: &mut S) -> Result<(), Stop<S::Error>> {
        self.bytes += chunk.len() as u64;
        let mut rest = chunk;
        if !self.carry.is_empty() {
            match memchr::memchr(b'\n', rest) {
                None => {
                    self.carry.extend_from_slice(rest);
                    if self.carry.len() > MAX_LINE {
                        let carry = std::mem::take(&mut self.carry);
                        return Err(Stop::Frame(self.too_long(&carry)));
                    }
                    return self.early_binary_check(sink);
                }
                Some(i) => {
                    self.carry.extend_from_slice(&rest[..i]);
                    let mut carry = std::mem::take(&mut self.carry);
                    let r = self.line(&carry, false, sink);
                    carry.clear();
                    self.carry = carry;
                    r?;
                    rest = &rest[i + 1..];
                }
            }
        }
        while let Some(i) = memchr::memchr(b'\n', rest) {
            self.line(&rest[..i], false, sink)?;
            rest = &rest[i + 1..];
        }
        if rest.len() > MAX_LINE {
            return Err(Stop::Frame(self.too_long(rest)));
        }
        self.carry.extend_from_slice(rest);
        self.early_binary_check(sink)
    }

    /// End of input: a last line without a line end goes to `sink` with `last` set. Returns
    /// whether there was one.
    pub fn finish<S: LineSink>(&mut self, sink: &mut S) -> Result<bool, Stop<S::Error>> {
        if self.carry.is_empty() {
            return Ok(false);
        }
        let carry = std::mem::take(&mut self.carry);
        self.line(&carry, true, sink)?;
        Ok(true)
    }

    /// One complete line (without its `\n`).
    #[inline(always)]
    fn line<S: LineSink>(
        &mut self,
        raw: &[u8],
        last: bool,
        sink: &mut S,
    ) -> Result<(), Stop<S::Error>> {
        let n = self.lines + 1;
        let mut l = raw;
        if n == 1 && l.starts_with(BOM) {
            l = &l[3..];
        }
        if let Some((&b'\r', head)) = l.split_last() {
            l = head;
        }
        if l.len() > MAX_LINE {
            return Err(Stop::Frame(self.too_long(l)));
        }
        self.lines = n;
        sink.line(n, l, last).map_err(Stop::Sink)
    }

    /// The line being read is longer than [`MAX_LINE`]: binary, or too long.
    fn too_long(&self, start: &[u8]) -> FrameError {
        let line = self.lines + 1;
        let start = if line == 1 {
            start.strip_prefix(BOM).unwrap_or(start)
        } else {
            start
        };
        let head = &start[..start.len().min(MAX_LINE)];
        match binary_at(head) {
            Some(column) => binary(line, head, column),
            None => FrameError::TooLong { line },
        }
    }

    /// Refuse binary input early: the first [`EARLY_CHECK`] bytes of the line decide, so the
    /// answer is the same whether the line arrives whole or in pieces.
    fn early_binary_check<S: LineSink>(&mut self, sink: &S) -> Result<(), Stop<S::Error>> {
        if !sink.sniffing() || self.carry.len() < EARLY_CHECK {
            return Ok(());
        }
        let line = self.lines + 1;
        let l = if line == 1 {
            self.carry.strip_prefix(BOM).unwrap_or(&self.carry)
        } else {
            &self.carry[..]
        };
        let head = &l[..l.len().min(EARLY_CHECK)];
        match binary_at(head) {
            Some(column) => Err(Stop::Frame(binary(line, head, column))),
            None => Ok(()),
        }
    }
}

/// The binary refusal for byte `column` (1-based) of `l`, line `line`.
fn binary(line: u64, l: &[u8], column: usize) -> FrameError {
    FrameError::Binary {
        line,
        column,
        byte: l.get(column - 1).copied().unwrap_or(0),
    }
}

/// The 1-based position of the first byte that cannot be in a text line: NUL, control bytes
/// other than tab/CR, DEL, or the start of invalid UTF-8 (a sequence cut by the end of `l` is
/// not counted, so a prefix of a line gives the same answer as the whole line when the first
/// bad byte lies in the prefix).
pub(crate) fn binary_at(l: &[u8]) -> Option<usize> {
    let ctrl = l
        .iter()
        .position(|&b| (b < 0x20 && b != b'\t' && b != b'\r') || b == 0x7f);
    let utf8 = match std::str::from_utf8(l) {
        Ok(_) => None,
        Err(e) if e.error_len().is_some() => Some(e.valid_up_to()),
        Err(_) => None,
    };
    match (ctrl, utf8) {
        (Some(a), Some(b)) => Some(a.min(b) + 1),
        (a, b) => a.or(b).map(|i| i + 1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Records every line; sniffs until it has seen a non-empty line.
    #[derive(Default)]
    struct Collect {
        lines: Vec<(u64, Vec<u8>, bool)>,
    }

    impl LineSink for Collect {
        type Error = ();
        fn line(&mut self, number: u64, line: &[u8], last: bool) -> Result<(), ()> {
            self.lines.push((number, line.to_vec(), last));
            Ok(())
        }
        fn sniffing(&self) -> bool {
            self.lines.iter().all(|(_, l, _)| l.is_empty())
        }
    }

    type Framed = Result<Vec<(u64, Vec<u8>, bool)>, Stop<()>>;

    /// Frames `input` cut into pieces of `chunk` bytes.
    fn frame(input: &[u8], chunk: usize) -> Framed {
        let mut f = LineFramer::default();
        let mut sink = Collect::default();
        for piece in input.chunks(chunk.max(1)) {
            f.feed(piece, &mut sink)?;
        }
        f.finish(&mut sink)?;
        assert_eq!(f.bytes(), input.len() as u64);
        assert_eq!(f.lines(), sink.lines.len() as u64);
        Ok(sink.lines)
    }

    fn lines(v: &[(u64, &str, bool)]) -> Framed {
        Ok(v.iter()
            .map(|&(n, l, last)| (n, l.as_bytes().to_vec(), last))
            .collect())
    }

    #[test]
    fn table_of_cases_at_every_chunk_size() {
        let long = vec![b'a'; MAX_LINE + 1];
        let at_limit = [vec![b'a'; MAX_LINE], b"\n".to_vec()].concat();
        let mut bin_late = vec![b'x'; EARLY_CHECK + 10];
        bin_late[EARLY_CHECK - 1] = 0;
        let mut second_bin = b"ok\n".to_vec();
        second_bin.extend(vec![b'x'; EARLY_CHECK]);
        second_bin[10] = 0x01;
        let cases: Vec<(&str, Vec<u8>, Framed)> = vec![
            ("empty input", b"".to_vec(), lines(&[])),
            ("one line", b"a b\n".to_vec(), lines(&[(1, "a b", false)])),
            (
                "no final line end",
                b"a\nb".to_vec(),
                lines(&[(1, "a", false), (2, "b", true)]),
            ),
            (
                "CRLF and a lone CR kept inside",
                b"a\r\nb\rc\r\n".to_vec(),
                lines(&[(1, "a", false), (2, "b\rc", false)]),
            ),
            (
                "BOM on line 1 only",
                b"\xEF\xBB\xBFa\n\xEF\xBB\xBFb\n".to_vec(),
                lines(&[(1, "a", false), (2, "\u{feff}b", false)]),
            ),
            (
                "blank lines are lines",
                b"\n\na\n".to_vec(),
                lines(&[(1, "", false), (2, "", false), (3, "a", false)]),
            ),
            ("a line of exactly MAX_LINE bytes", at_limit.clone(), {
                Ok(vec![(1, at_limit[..MAX_LINE].to_vec(), false)])
            }),
            (
                "a line over MAX_LINE",
                long.clone(),
                Err(Stop::Frame(FrameError::TooLong { line: 1 })),
            ),
            (
                "an over-long line 2",
                [b"a\n".to_vec(), long.clone(), b"\n".to_vec()].concat(),
                Err(Stop::Frame(FrameError::TooLong { line: 2 })),
            ),
            (
                "an over-long binary line",
                [vec![b'a'; 5], vec![0xff], vec![b'a'; MAX_LINE]].concat(),
                Err(Stop::Frame(FrameError::Binary {
                    line: 1,
                    column: 6,
                    byte: 0xff,
                })),
            ),
            (
                "binary within the first EARLY_CHECK bytes, no line end yet",
                bin_late,
                Err(Stop::Frame(FrameError::Binary {
                    line: 1,
                    column: EARLY_CHECK,
                    byte: 0,
                })),
            ),
            (
                "no early check once the sink stopped sniffing",
                second_bin.clone(),
                Ok(vec![
                    (1, b"ok".to_vec(), false),
                    (2, second_bin[3..].to_vec(), true),
                ]),
            ),
        ];
        for (name, input, want) in &cases {
            // Every size for short inputs; for the long ones, pieces just under the line limit
            // and the early-check length (a piece of 1 byte would re-check 4 KiB per byte).
            let chunks: &[usize] = if input.len() < 1000 {
                &[1, 2, 3, 7, 64, 4096, 1 << 20]
            } else {
                &[509, 4093, 1 << 20]
            };
            for &chunk in chunks {
                assert_eq!(&frame(input, chunk), want, "{name}, chunks of {chunk}");
            }
        }
    }

    #[test]
    fn binary_at_finds_the_first_bad_byte() {
        let cases: [(&[u8], Option<usize>); 7] = [
            (b"plain text\t1\r", None),
            (b"a\x00b", Some(2)),
            (b"ab\x7f", Some(3)),
            (b"ab\xff", Some(3)),
            ("é ok".as_bytes(), None),
            // A UTF-8 sequence cut by the end of the slice is not counted.
            (&[b'a', 0xC3], None),
            (b"\x01\xff", Some(1)),
        ];
        for (l, want) in cases {
            assert_eq!(binary_at(l), want, "{l:?}");
        }
    }
}
