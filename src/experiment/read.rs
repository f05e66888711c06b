//! Reading an experiment file whole, bounded: binary data refused on the first chunk, a file
//! above the budget's bytes limit refused before it is held.

use crate::budget::{BudgetError, Limit, Limits};
use crate::ngsim::file_name;
use crate::ngsim::problem::{Problem, ProblemKind, ProblemLog};
use std::fmt;
use std::io::Read;

/// Size of the chunks [`read_capped`] reads (the first one is checked for binary data).
pub const READ_CHUNK: usize = 1 << 20;

/// Why [`read_capped`] refused a file.
#[derive(Debug)]
pub enum ReadError {
    /// The file could not be read.
    Io(String, std::io::Error),
    /// Binary data in the first chunk.
    Problem(Problem),
    /// Larger than the bytes limit.
    TooLarge(Problem, BudgetError),
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReadError::Io(file, e) => write!(f, "{file}: {e}"),
            ReadError::Problem(p) | ReadError::TooLarge(p, _) => write!(f, "{}", p.message),
        }
    }
}

impl std::error::Error for ReadError {}

/// Refuses a file whose beginning (`head`, e.g. its first chunk) is not text: a NUL byte, a
/// control byte other than tab, CR, LF and form feed, or invalid UTF-8 (an incomplete character
/// at the very end of `head` is allowed: the chunk may cut it). The page checks the first slice
/// of a file with it before showing column names.
pub fn check_text_start(head: &[u8], file_name: &str) -> Result<(), Problem> {
    let log = ProblemLog::new(file_name);
    let line_of = |pos: usize| head[..pos].iter().filter(|&&b| b == b'\n').count() as u64 + 1;
    if let Some(pos) = head
        .iter()
        .position(|&b| b < 0x20 && !matches!(b, b'\t' | b'\r' | b'\n' | 0x0c) || b == 0x7f)
    {
        let what = if head[pos] == 0 {
            "a NUL byte".to_string()
        } else {
            format!("control byte 0x{:02x}", head[pos])
        };
        return Err(log.make(
            ProblemKind::NotText,
            line_of(pos),
            0,
            &format!("binary data ({what}); a CSV file is text"),
        ));
    }
    if let Err(e) = std::str::from_utf8(head) {
        if e.error_len().is_some() {
            return Err(log.make(
                ProblemKind::NotText,
                line_of(e.valid_up_to()),
                0,
                "not UTF-8 text; a CSV file is text",
            ));
        }
    }
    Ok(())
}

/// Reads an experiment CSV from `reader` in [`READ_CHUNK`] chunks: refused on the first chunk
/// when it is binary ([`check_text_start`]) and as soon as it passes `limits.bytes`, so an
/// endless stream (a random device) costs at most that much memory.
pub fn read_capped(
    mut reader: impl Read,
    file_name: &str,
    limits: &Limits,
) -> Result<Vec<u8>, ReadError> {
    let io = |e| ReadError::Io(file_name.to_string(), e);
    let mut bytes = Vec::new();
    let mut chunk = vec![0u8; READ_CHUNK];
    let mut first = true;
    loop {
        let k = match reader.read(&mut chunk) {
            Ok(0) => break,
            Ok(k) => k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(io(e)),
        };
        if first {
            check_text_start(&chunk[..k], file_name).map_err(ReadError::Problem)?;
            first = false;
        }
        let size = (bytes.len() + k) as u128;
        if let Err(e) = limits.check_count(Limit::Bytes, file_name, size) {
            let e = BudgetError {
                detail: " read so far".into(),
                ..e
            };
            let p = ProblemLog::new(file_name).make(ProblemKind::FileTooLarge, 0, 0, &e.message());
            return Err(ReadError::TooLarge(p, e));
        }
        bytes.extend_from_slice(&chunk[..k]);
    }
    Ok(bytes)
}

/// Opens `path` and reads it with [`read_capped`] (a regular file's size is checked before
/// the first byte is read); a file that cannot be opened is named by its path, problems in it
/// by [`file_name`]. The one way the
/// CLI and the Python package read an experiment, reference or platoon file.
pub fn read_capped_file(path: &std::path::Path, limits: &Limits) -> Result<Vec<u8>, ReadError> {
    let name = file_name(path);
    let file =
        std::fs::File::open(path).map_err(|e| ReadError::Io(path.display().to_string(), e))?;
    if let Ok(m) = file.metadata() {
        if m.is_file() {
            if let Err(e) = limits.check_count(Limit::Bytes, &name, m.len() as u128) {
                let p = ProblemLog::new(&name).make(ProblemKind::FileTooLarge, 0, 0, &e.message());
                return Err(ReadError::TooLarge(p, e));
            }
        }
    }
    read_capped(file, &name, limits)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_starts_and_capped_reads() {
        // "é" cut after its first byte at the end of a chunk is text; inside it is not.
        assert!(check_text_start("t,v\n1,é".as_bytes(), "f.csv").is_ok());
        assert!(check_text_start(&"t,v\n1,é".as_bytes()[..8], "f.csv").is_ok());
        let e = check_text_start(b"t,v\n\xc3(", "f.csv").unwrap_err();
        assert_eq!(e.message, "f.csv:2: not UTF-8 text; a CSV file is text");
        let e = check_text_start(b"t\tv\r\n1\x1b", "f.csv").unwrap_err();
        assert_eq!(e.kind, ProblemKind::NotText);
        assert!(
            e.message
                .starts_with("f.csv:2: binary data (control byte 0x1b)"),
            "{e:?}"
        );
        let limits = Limits {
            bytes: 10,
            ..Limits::default()
        };
        assert_eq!(
            read_capped(&b"0123456789"[..], "f.csv", &limits)
                .unwrap()
                .len(),
            10
        );
        let e = read_capped(&b"0123456789a"[..], "f.csv", &limits).unwrap_err();
        assert_eq!(
            e.to_string(),
            "f.csv: 11 bytes read so far is more than the limit of 10 bytes (lowered from the default of 67108864); to raise it: --limit bytes=N"
        );
    }
}
