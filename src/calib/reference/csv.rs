//! The page's "Load CSV" field reference: a std-of-speed curve, one car per line, as `car,std`
//! rows (cars 1, 2, 3, … in order; a header line and extra columns are allowed, e.g. the page's
//! own std export) or one std per line. Cells are separated by commas, semicolons, tabs or
//! spaces.
//!
//! Bounded: the caller checks the file's size before reading it; binary data is refused on
//! the first line that has it, and reading stops at the first car over the cap. Every refusal
//! is `file:line:column: message`.

use super::{check_field_reference, check_std_value, FieldReference};
use crate::budget::{readable_number as show, Limits};

/// Longest label taken from a file name (characters).
pub const MAX_LABEL_CHARS: usize = 60;

/// The label of a reference read from `file_name`: the name without its extension, at most
/// [`MAX_LABEL_CHARS`] characters.
pub fn label_from_file_name(file_name: &str) -> String {
    let stem = match file_name.rfind('.') {
        Some(i) if i > 0 => &file_name[..i],
        _ => file_name,
    };
    stem.chars().take(MAX_LABEL_CHARS).collect()
}

/// Reads a field reference curve from the bytes of a CSV file named `file_name`: its label
/// from the file name ([`label_from_file_name`]), its curve by [`super::check_reference_curve`].
pub fn read_field_reference(
    bytes: &[u8],
    file_name: &str,
    limits: &Limits,
) -> Result<FieldReference, String> {
    let at = |line: usize, col: usize, m: &str| {
        if col == 0 {
            format!("{file_name}:{line}: {m}")
        } else {
            format!("{file_name}:{line}:{col}: {m}")
        }
    };
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(at(1, 0, "the file is empty; expected car,std rows (m/s)"));
    }
    let mut std: Vec<f64> = Vec::new();
    let mut first = true;
    // Fields per row, from the header or the first row; the line that fixed them.
    let mut fields: Option<usize> = None;
    let mut fixed_by = String::new();
    for (i, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line_no = i + 1;
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        if let Some(col) = raw
            .iter()
            .position(|&b| b == 0 || (b < 0x20 && b != b'\t') || b == 0x7f)
        {
            return Err(at(
                line_no,
                col + 1,
                &format!(
                    "binary data, not a text file (byte 0x{:02x}); expected car,std rows (m/s)",
                    raw[col]
                ),
            ));
        }
        let line = std::str::from_utf8(raw).map_err(|e| {
            at(
                line_no,
                e.valid_up_to() + 1,
                "not UTF-8 text; expected car,std rows (m/s)",
            )
        })?;
        let cells = cells(line);
        if cells.iter().all(|(_, c)| c.is_empty()) {
            continue;
        }
        let header = std::mem::replace(&mut first, false);
        let numbers = cells
            .iter()
            .map(|(_, c)| c.parse::<f64>())
            .collect::<Vec<_>>();
        if header && numbers.iter().any(|n| n.is_err()) {
            // The header fixes the row's fields (`car,std`, or one `std` column).
            fields = Some(cells.len());
            fixed_by = format!("the header (line {line_no})");
            continue;
        }
        let want = *fields.get_or_insert_with(|| {
            fixed_by = format!("the first row (line {line_no})");
            cells.len()
        });
        if cells.len() != want {
            let col = cells.get(want).map_or(line.len() + 1, |c| c.0);
            return Err(at(
                line_no,
                col,
                &format!(
                    "{} fields where {fixed_by} has {want}; expected car,std rows (m/s)",
                    cells.len()
                ),
            ));
        }
        // car and std must be numbers; further columns (the page's own std export) numbers
        // or empty.
        for (k, (&(col, c), n)) in cells.iter().zip(&numbers).enumerate() {
            let must = k < want.min(2);
            if n.is_err() && (must || !c.is_empty()) {
                let shown: String = c.chars().take(40).collect();
                let what = if c.is_empty() {
                    format!(
                        "an empty {}",
                        if k == 0 && want >= 2 { "car" } else { "std" }
                    )
                } else {
                    format!("\"{shown}\"")
                };
                return Err(at(
                    line_no,
                    col,
                    &format!("{what} is not a number; expected car,std rows (m/s)"),
                ));
            }
        }
        if std.len() as u64 == limits.cars {
            return Err(at(
                line_no,
                0,
                &format!(
                    "more than {} cars; a field reference has at most {} (one per line)",
                    limits.cars, limits.cars
                ),
            ));
        }
        let (value, col) = if want >= 2 {
            let car = numbers[0].clone().unwrap_or(f64::NAN);
            let next = std.len() + 1;
            if car != next as f64 {
                return Err(at(
                    line_no,
                    cells[0].0,
                    &format!(
                        "car {}, expected car {next} (cars must run 1, 2, 3, … in order)",
                        show(car)
                    ),
                ));
            }
            (numbers[1].clone().unwrap_or(f64::NAN), cells[1].0)
        } else {
            (numbers[0].clone().unwrap_or(f64::NAN), cells[0].0)
        };
        if let Err(m) = check_std_value(value) {
            return Err(at(line_no, col, &m));
        }
        std.push(value);
    }
    check_field_reference(
        FieldReference {
            label: label_from_file_name(file_name),
            std,
            curve: None,
        },
        limits,
    )
    .map_err(|e| format!("{file_name}: {}", e.message))
}

/// The cells of a line with their 1-based byte columns: split at every comma (or, in a line
/// with none, every semicolon, then every tab) so that an empty field stays a field, each cell
/// trimmed of spaces; a line with none of these splits at runs of spaces.
fn cells(line: &str) -> Vec<(usize, &str)> {
    let cut = [',', ';', '\t'].into_iter().find(|&d| line.contains(d));
    let mut out = Vec::new();
    match cut {
        Some(d) => {
            let mut offset = 0;
            for part in line.split(d) {
                let lead = part.len() - part.trim_start().len();
                out.push((offset + lead + 1, part.trim()));
                offset += part.len() + 1;
            }
        }
        None => {
            let mut offset = 0;
            for part in line.split(' ') {
                if !part.is_empty() {
                    out.push((offset + 1, part));
                }
                offset += part.len() + 1;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &[u8]) -> Result<Vec<f64>, String> {
        read_field_reference(text, "ref.csv", &Limits::default()).map(|r| r.std)
    }

    #[test]
    fn reads_car_std_rows_a_header_and_one_std_per_line() {
        assert_eq!(
            read(b"car,std\n1,0.1\n2,0.5\n3,0.9\n").unwrap(),
            vec![0.1, 0.5, 0.9]
        );
        assert_eq!(
            read(b"\xEF\xBB\xBF0.2\r\n0.4\r\n\r\n0.5\r\n").unwrap(),
            vec![0.2, 0.4, 0.5]
        );
        // The page's own std export: extra columns after car and std.
        let export = b"car,std_mean_m_s,std_sd_m_s,reference_m_s\n1,0,0,0.16\n2,0.3,0.1,0.4\n";
        assert_eq!(
            read(
                b"car,std_mean_m_s,std_sd_m_s,reference_m_s\n1,0,0,0.16\n2,0.3,0.1,0.4\n3,0.5,,\n"
            )
            .unwrap(),
            vec![0.0, 0.3, 0.5]
        );
        assert_eq!(
            read(export).unwrap_err(),
            "ref.csv: a field std curve of 2 cars; it needs 3 to 100000 cars"
        );
        assert_eq!(
            read(b"1;0.5\n2\t0.7\n3 0.9\n").unwrap(),
            vec![0.5, 0.7, 0.9]
        );
        assert_eq!(
            read(b"1, 0.5\n 2 ,0.7\n3,0.9").unwrap(),
            vec![0.5, 0.7, 0.9]
        );
        let r = read_field_reference(b"1\n2\n3\n", "i-80 merged.csv", &Limits::default()).unwrap();
        assert_eq!(r.label, "i-80 merged");
    }

    #[test]
    fn refusals_say_file_line_column_and_what() {
        assert_eq!(
            read(b"").unwrap_err(),
            "ref.csv:1: the file is empty; expected car,std rows (m/s)"
        );
        let e = read(b"1,0.1\n2,abc\n").unwrap_err();
        assert_eq!(
            e,
            "ref.csv:2:3: \"abc\" is not a number; expected car,std rows (m/s)"
        );
        let e = read(b"1,0.1\n3,0.2\n").unwrap_err();
        assert!(e.starts_with("ref.csv:2:1: car 3, expected car 2"), "{e}");
        let e = read(b"1,0.1\n2,-1\n").unwrap_err();
        assert!(e.starts_with("ref.csv:2:3: -1 is not a std"), "{e}");
        let e = read(b"0.5\n").unwrap_err();
        assert!(e.starts_with("ref.csv: a field std curve of 1 cars"), "{e}");
        // Binary garbage is refused on its first line, never read as a header.
        let e = read(b"car\x01std\n1,2\n").unwrap_err();
        assert!(
            e.starts_with("ref.csv:1:4: binary data, not a text file (byte 0x01)"),
            "{e}"
        );
        let e = read(b"\x89PNG\r\n\x1a\n\x00\x00").unwrap_err();
        assert!(e.starts_with("ref.csv:1:1: not UTF-8"), "{e}");
        // Only the first line may be a header.
        let e = read(b"name\nother\n1\n2\n").unwrap_err();
        assert!(
            e.starts_with("ref.csv:2:1: \"other\" is not a number"),
            "{e}"
        );
        let e = read(b"name\nother words\n1\n2\n").unwrap_err();
        assert!(
            e.starts_with("ref.csv:2:7: 2 fields where the header (line 1) has 1"),
            "{e}"
        );
        let e = read(b"car,std\n1,\xff\xfe\n").unwrap_err();
        assert!(e.starts_with("ref.csv:2:3: not UTF-8"), "{e}");
    }

    /// A missing field is never filled from its neighbour: every row has the header's (or the
    /// first row's) fields, car and std are numbers, extra columns numbers or empty, and a std
    /// past [`super::super::MAX_REFERENCE_STD`] is refused where it stands.
    #[test]
    fn a_row_short_or_long_of_fields_is_refused_where_it_differs() {
        let e = read(b"car,std\n1,0.1\n2,\n3,0.3\n").unwrap_err();
        assert_eq!(
            e,
            "ref.csv:3:3: an empty std is not a number; expected car,std rows (m/s)"
        );
        let e = read(b"car,std\n1,0.1\n3\n4,0.3\n").unwrap_err();
        assert_eq!(
            e,
            "ref.csv:3:2: 1 fields where the header (line 1) has 2; expected car,std rows (m/s)"
        );
        let e = read(b"1,0.1\n2,0.2,zz\n3,0.3\n").unwrap_err();
        assert_eq!(
            e,
            "ref.csv:2:7: 3 fields where the first row (line 1) has 2; expected car,std rows (m/s)"
        );
        let e = read(b"car,std,sd\n1,0.1,0\n2,0.2,zz\n3,0.3,0\n").unwrap_err();
        assert_eq!(
            e,
            "ref.csv:3:7: \"zz\" is not a number; expected car,std rows (m/s)"
        );
        let e = read(b"car,std\n,0.1\n").unwrap_err();
        assert!(
            e.starts_with("ref.csv:2:1: an empty car is not a number"),
            "{e}"
        );
        let e = read(b"car,std\n1,0.1\n2,1e308\n3,0.3\n").unwrap_err();
        assert_eq!(
            e,
            "ref.csv:3:3: 1e308 is not a std of speed in m/s (finite, 0 to 100)"
        );
        assert!(read(b"1,0.1\n2,100\n3,0.3\n").is_ok());
        let e = read(b"0.1\n0.2\n100.5\n").unwrap_err();
        assert!(e.starts_with("ref.csv:3:1: 100.5 is not a std"), "{e}");
    }

    #[test]
    fn reading_stops_at_the_first_car_over_the_cap() {
        // 3·10^7 lines of `1.0` must not be taken as 30 000 000 cars.
        let caps = Limits {
            cars: 1000,
            ..Limits::default()
        };
        let text = "1.0\n".repeat(30_000);
        let e = read_field_reference(text.as_bytes(), "big.csv", &caps).unwrap_err();
        assert_eq!(
            e,
            "big.csv:1001: more than 1000 cars; a field reference has at most 1000 (one per line)"
        );
    }

    #[test]
    fn labels_drop_the_extension_and_stay_short() {
        assert_eq!(label_from_file_name("a.b.csv"), "a.b");
        assert_eq!(label_from_file_name(".hidden"), ".hidden");
        assert_eq!(
            label_from_file_name(&"x".repeat(300)).chars().count(),
            MAX_LABEL_CHARS
        );
    }
}
