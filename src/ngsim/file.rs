//! Loading from a path: the CLI's and Python's way into the streaming parser (the page feeds
//! the parser chunks of a `File` itself).

use super::options::ParseOptions;
use super::parser::Parser;
use super::{Dataset, LoadError};
use std::fmt;
use std::io::Read;
use std::path::Path;

/// Bytes read per [`Parser::feed`] call.
pub const CHUNK_BYTES: usize = 8 << 20;

/// Why a file could not be loaded: it could not be read, or its content was refused.
#[derive(Debug, Clone, PartialEq)]
pub enum FileError {
    /// `path: reason` from the operating system.
    Io(String),
    /// The parser refused the content (`file:line:column: ...`).
    Load(LoadError),
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FileError::Io(m) => f.write_str(m),
            FileError::Load(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for FileError {}

/// The last component of `path`: the name problems are reported under.
pub fn file_name(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// Reads a whole file, the error naming the path.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>, FileError> {
    std::fs::read(path).map_err(|e| FileError::Io(format!("{}: {e}", path.display())))
}

/// Streams the NGSIM file at `path` through the parser in [`CHUNK_BYTES`] chunks. Problems are
/// reported under the file's name (`opts.file_name` is replaced by it).
pub fn parse_file(path: &Path, opts: ParseOptions) -> Result<Dataset, FileError> {
    let io = |e: std::io::Error| FileError::Io(format!("{}: {e}", path.display()));
    let mut file = std::fs::File::open(path).map_err(io)?;
    let mut parser = Parser::new(ParseOptions {
        file_name: file_name(path),
        ..opts
    });
    let mut chunk = vec![0u8; CHUNK_BYTES];
    loop {
        let k = file.read(&mut chunk).map_err(io)?;
        if k == 0 {
            break;
        }
        parser.feed(&chunk[..k]).map_err(FileError::Load)?;
    }
    parser.finish().map_err(FileError::Load)
}
