//! A structural pre-scan of JSON text: nesting depth, list lengths and string lengths are
//! checked, each against a cap chosen by the JSON path, *before* serde builds anything. A
//! 214 MB state with 25 M traced cars is refused here with its count and the limit, without a
//! 25 M-element `Vec` ever being allocated.
//!
//! The scan is one pass over the bytes with a stack as deep as the nesting cap; it does not
//! validate JSON syntax (serde_json does that next, on text already known to be small enough
//! in every list), it only has to find every list, object and string correctly, and it never
//! panics on any input (a property test feeds it arbitrary bytes).

use std::fmt::Write as _;

/// Deepest nesting a saved state may use (the deepest real field,
/// `panels[0].scenario.perturbation.speeds[0]`, sits at depth 6).
pub const MAX_DEPTH: usize = 16;
/// Longest string (in bytes) anywhere in a saved state: names, model ids, labels.
pub const MAX_STRING_BYTES: usize = 256;
/// Longest number literal (in characters).
pub const MAX_NUMBER_CHARS: usize = 64;
/// Longest object key shown in a path (longer keys are cut with `…`).
const MAX_KEY_SHOWN: usize = 40;

/// One step of a JSON path.
#[derive(Debug, Clone, PartialEq)]
pub enum Segment {
    /// An object key.
    Key(String),
    /// An array index.
    Index(usize),
}

/// Formats a path the way messages name fields: `panels[2].spec.params.t`.
pub fn path_string(segments: &[Segment]) -> String {
    let mut s = String::new();
    for seg in segments {
        match seg {
            Segment::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Segment::Index(i) => {
                let _ = write!(s, "[{i}]");
            }
        }
    }
    s
}

/// What the scan refused: the path of the offending value and a sentence with its size and
/// the limit.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanError {
    /// JSON path of the offending value.
    pub path: String,
    /// Its size and the limit.
    pub message: String,
}

enum Frame {
    Object {
        key: Option<String>,
        expect_key: bool,
    },
    Array {
        count: usize,
        cap: usize,
    },
}

/// A list that went over its cap; it is counted to its end so the message gives its size.
struct Oversized {
    depth: usize,
    path: String,
    cap: usize,
}

/// Scans `text`; `list_cap(path)` is the most entries the list at `path` may hold.
pub fn scan(text: &[u8], list_cap: &dyn Fn(&[Segment]) -> usize) -> Result<(), ScanError> {
    let mut stack: Vec<Frame> = Vec::with_capacity(MAX_DEPTH);
    let mut oversized: Option<Oversized> = None;
    let mut i = 0;
    let n = text.len();
    while i < n {
        let b = text[i];
        match b {
            b' ' | b'\t' | b'\n' | b'\r' => {
                i += 1;
            }
            b'{' | b'[' => {
                value_start(&mut stack, &mut oversized);
                if stack.len() >= MAX_DEPTH {
                    return Err(ScanError {
                        path: path_string(&segments(&stack)),
                        message: format!(
                            "nested deeper than {MAX_DEPTH} levels; a lab state needs at most 6"
                        ),
                    });
                }
                stack.push(if b == b'{' {
                    Frame::Object {
                        key: None,
                        expect_key: true,
                    }
                } else {
                    // The list's own path: its entries are numbered below it.
                    let cap = list_cap(&segments(&stack));
                    Frame::Array { count: 0, cap }
                });
                i += 1;
            }
            b'}' | b']' => {
                if let Some(Frame::Array { count, .. }) = stack.last() {
                    if let Some(o) = &oversized {
                        if o.depth == stack.len() {
                            return Err(ScanError {
                                path: o.path.clone(),
                                message: format!(
                                    "a list of {count} entries; at most {} allowed here",
                                    o.cap
                                ),
                            });
                        }
                    }
                }
                stack.pop();
                i += 1;
            }
            b':' => {
                if let Some(Frame::Object { expect_key, .. }) = stack.last_mut() {
                    *expect_key = false;
                }
                i += 1;
            }
            b',' => {
                if let Some(Frame::Object { expect_key, .. }) = stack.last_mut() {
                    *expect_key = true;
                }
                i += 1;
            }
            b'"' => {
                let start = i + 1;
                let mut j = start;
                while j < n && text[j] != b'"' {
                    j += if text[j] == b'\\' { 2 } else { 1 };
                }
                let end = j.min(n);
                let is_key = matches!(
                    stack.last(),
                    Some(Frame::Object {
                        expect_key: true,
                        ..
                    })
                );
                if is_key {
                    let raw = &text[start..end];
                    let shown = String::from_utf8_lossy(&raw[..raw.len().min(MAX_KEY_SHOWN)]);
                    let key = if raw.len() > MAX_KEY_SHOWN {
                        format!("{shown}…")
                    } else {
                        shown.into_owned()
                    };
                    if let Some(Frame::Object { key: k, .. }) = stack.last_mut() {
                        *k = Some(key);
                    }
                } else {
                    value_start(&mut stack, &mut oversized);
                    if end - start > MAX_STRING_BYTES {
                        return Err(ScanError {
                            path: path_string(&segments(&stack)),
                            message: format!(
                                "a text of {} bytes; at most {MAX_STRING_BYTES} allowed",
                                end - start
                            ),
                        });
                    }
                }
                i = end + 1;
            }
            _ => {
                // A number or a literal (true, false, null), or a syntax error serde reports.
                value_start(&mut stack, &mut oversized);
                let start = i;
                while i < n
                    && !matches!(
                        text[i],
                        b',' | b']'
                            | b'}'
                            | b' '
                            | b'\t'
                            | b'\n'
                            | b'\r'
                            | b':'
                            | b'"'
                            | b'['
                            | b'{'
                    )
                {
                    i += 1;
                }
                if i - start > MAX_NUMBER_CHARS {
                    return Err(ScanError {
                        path: path_string(&segments(&stack)),
                        message: format!(
                            "a value written with {} characters; at most {MAX_NUMBER_CHARS} allowed",
                            i - start
                        ),
                    });
                }
            }
        }
    }
    if let Some(o) = oversized {
        let count = match stack.get(o.depth - 1) {
            Some(Frame::Array { count, .. }) => *count,
            _ => o.cap + 1,
        };
        return Err(ScanError {
            path: o.path,
            message: format!(
                "a list of at least {count} entries (the text ends inside it); at most {} allowed here",
                o.cap
            ),
        });
    }
    Ok(())
}

/// A value begins in the innermost frame: count it when that frame is a list.
fn value_start(stack: &mut [Frame], oversized: &mut Option<Oversized>) {
    let depth = stack.len();
    if let Some(Frame::Array { count, cap }) = stack.last_mut() {
        *count += 1;
        if *count > *cap && oversized.is_none() {
            let cap = *cap;
            let mut segs = segments(stack);
            segs.pop(); // the list itself, not this entry
            *oversized = Some(Oversized {
                depth,
                path: path_string(&segs),
                cap,
            });
        }
    }
}

/// The path of the value being read: keys of the objects, indices of the lists.
fn segments(stack: &[Frame]) -> Vec<Segment> {
    stack
        .iter()
        .filter_map(|f| match f {
            Frame::Object { key, .. } => key.clone().map(Segment::Key),
            Frame::Array { count, .. } => Some(Segment::Index(count.saturating_sub(1))),
        })
        .collect()
}
