//! The bad-input corpus (tests/fixtures/ngsim): each case names its line and column.

use platoon_lab::ngsim::{
    parse_bytes, Action, Dataset, LoadError, ParseOptions, Parser, ProblemKind,
};

fn load(name: &str) -> Result<Dataset, LoadError> {
    let path = format!("{}/tests/fixtures/ngsim/{name}", env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(&path).unwrap();
    let opts = ParseOptions {
        file_name: name.to_string(),
        ..Default::default()
    };
    let whole = parse_bytes(&bytes, opts.clone());
    // The same answer when fed 7 bytes at a time.
    let mut p = Parser::new(opts);
    let mut chunked = Ok(());
    for c in bytes.chunks(7) {
        chunked = p.feed(c);
        if chunked.is_err() {
            break;
        }
    }
    let chunked = chunked.and_then(|_| p.finish());
    assert_eq!(whole, chunked, "{name}: chunked parse differs");
    whole
}

/// A refused load: kind, line, column, and the message names `file:line`.
fn refused(name: &str, kind: ProblemKind, line: u64, column: u32) -> String {
    let e = load(name).expect_err(name);
    let p = &e.problem;
    assert_eq!(
        (p.kind, p.line, p.column),
        (kind, line, column),
        "{name}: {}",
        p.message
    );
    assert_eq!(p.action, Action::Refused);
    let place = match (line, column) {
        (0, _) => format!("{name}: "),
        (l, 0) => format!("{name}:{l}: "),
        (l, c) => format!("{name}:{l}:{c}: "),
    };
    assert!(p.message.starts_with(&place), "{}", p.message);
    p.message.clone()
}

/// A load that went through with one problem of `kind` first seen at (line, column).
fn reported(name: &str, kind: ProblemKind, line: u64, column: u32, count: u64) -> Dataset {
    let ds = load(name).unwrap_or_else(|e| panic!("{name}: {e}"));
    let p = ds
        .summary
        .problem(kind)
        .unwrap_or_else(|| panic!("{name}: no {kind:?} in {:?}", ds.summary.problems));
    assert_eq!(
        (p.first.line, p.first.column, p.count),
        (line, column, count),
        "{name}: {}",
        p.first.message
    );
    assert_eq!(p.first_lines[0], line);
    let place = if column == 0 {
        format!("{name}:{line}: ")
    } else {
        format!("{name}:{line}:{column}: ")
    };
    assert!(p.first.message.starts_with(&place), "{}", p.first.message);
    ds
}

#[test]
fn refused_files() {
    refused("empty.txt", ProblemKind::EmptyFile, 0, 0);
    refused("bom_and_blank_lines.txt", ProblemKind::EmptyFile, 0, 0);
    let m = refused("binary.bin", ProblemKind::NotText, 1, 1);
    assert!(m.contains("binary data") && m.contains("0x89"), "{m}");
    // 80 kB without a line end: refused after the first 4 kB, not at 64 kB or at the end.
    refused("binary_no_newline.bin", ProblemKind::NotText, 1, 1);
    let m = refused("header_only.csv", ProblemKind::HeaderOnly, 1, 0);
    assert!(m.contains("no data"));
    refused(
        "header_only_crlf_no_newline.csv",
        ProblemKind::HeaderOnly,
        1,
        0,
    );
    let m = refused("unknown_header.csv", ProblemKind::UnknownFormat, 1, 0);
    assert!(m.contains("names no NGSIM column"), "{m}");
    let m = refused("missing_column.csv", ProblemKind::MissingColumn, 1, 0);
    assert!(m.contains("v_Vel"), "{m}");
    let m = refused("duplicate_column.csv", ProblemKind::DuplicateColumn, 1, 3);
    assert!(m.contains("repeats column 1"), "{m}");
    let m = refused("csv_without_header.csv", ProblemKind::UnknownFormat, 1, 0);
    assert!(m.contains("without a header"), "{m}");
    let m = refused("seventeen_fields.txt", ProblemKind::UnknownFormat, 1, 0);
    assert!(m.contains("17 whitespace-separated fields"), "{m}");
    let m = refused("all_lines_bad.txt", ProblemKind::TooManyBadLines, 3, 0);
    // The refusal cites the first bad line with its column.
    assert!(
        m.contains("all_lines_bad.txt:1:12: v_Vel 'x' is not a number"),
        "{m}"
    );
}

#[test]
fn skipped_lines() {
    let ds = reported(
        "wrong_column_count.txt",
        ProblemKind::WrongColumnCount,
        3,
        0,
        1,
    );
    assert!(ds
        .summary
        .problem(ProblemKind::WrongColumnCount)
        .unwrap()
        .first
        .message
        .contains("19 fields, expected 18"));
    assert_eq!((ds.summary.rows, ds.rows.len()), (4, 4));
    let ds = reported("text_in_number.txt", ProblemKind::BadNumber, 2, 12, 1);
    assert!(ds.summary.problems[0]
        .first
        .message
        .contains("v_Vel 'fast' is not a number"));
    assert_eq!(ds.summary.rows, 4);
    reported("text_in_unused_column.txt", ProblemKind::BadNumber, 4, 7, 1);
    let ds = reported("negative_speed.txt", ProblemKind::NegativeSpeed, 4, 12, 1);
    assert!(ds.rows.v.iter().all(|&v| v >= 0.0));
    reported(
        "lane_out_of_range.txt",
        ProblemKind::ImplausibleValue,
        2,
        14,
        1,
    );
    let ds = reported(
        "truncated_last_line.txt",
        ProblemKind::TruncatedLastLine,
        5,
        0,
        1,
    );
    assert!(ds.summary.problems[0].first.message.contains("seems cut"));
    assert_eq!(ds.summary.rows, 4);
    reported(
        "vehicle_id_zero.txt",
        ProblemKind::ImplausibleValue,
        1,
        1,
        1,
    );
    reported("nul_in_data_line.txt", ProblemKind::BinaryLine, 3, 4, 1);
    let ds = reported("repeated_header.csv", ProblemKind::RepeatedHeader, 3, 0, 1);
    assert_eq!(ds.summary.rows, 2);
}

#[test]
fn fixed_or_noted() {
    let ds = reported(
        "last_line_without_newline.txt",
        ProblemKind::MissingFinalNewline,
        5,
        0,
        1,
    );
    assert_eq!(ds.summary.rows, 5);
    // CRLF and a BOM: three clean rows, the last field without its \r.
    let ds = load("crlf_bom.csv").unwrap();
    assert_eq!(ds.summary.rows, 3);
    assert_eq!(ds.locations, vec!["us-101".to_string()]);
    assert!(
        ds.summary.problems.iter().all(|p| p.action == Action::Note),
        "{:?}",
        ds.summary.problems
    );
    assert!((ds.rows.y[2] - 106.0 * 0.3048).abs() < 1e-4);
    let ds = reported(
        "frames_out_of_order.txt",
        ProblemKind::FramesOutOfOrder,
        3,
        2,
        1,
    );
    assert!(ds.rows.t.windows(2).all(|w| w[0] < w[1]));
    assert_eq!(ds.rows.line, vec![1, 3, 2, 4, 5]);
    let ds = reported("duplicate_rows.txt", ProblemKind::DuplicateRow, 4, 2, 1);
    assert_eq!((ds.summary.rows, ds.summary.rows_kept), (6, 5));
    let ds = reported("conflicting_rows.txt", ProblemKind::ConflictingRow, 4, 2, 1);
    assert_eq!(ds.summary.rows_kept, 5);
    assert!(
        (ds.rows.y[2] - 106.0 * 0.3048).abs() < 1e-4,
        "the first row is kept"
    );
    let ds = reported("unknown_column.csv", ProblemKind::UnknownColumn, 1, 26, 1);
    assert!(ds
        .summary
        .problem(ProblemKind::UnknownColumn)
        .unwrap()
        .first
        .message
        .contains("'Remarks'"));
    assert_eq!(ds.summary.rows, 3);
}

#[test]
fn a_line_too_long_is_refused_with_its_number() {
    let mut bytes = b"1 10 5 1104537601000 6.000 100.000 6451006.000 1873100.000 16.4 6.6 2 30.00 0.00 1 0 0 0.00 0.00\n".to_vec();
    bytes.extend(std::iter::repeat_n(b'7', 70_000));
    bytes.push(b'\n');
    let e = parse_bytes(&bytes, ParseOptions::default()).unwrap_err();
    assert_eq!(
        (e.problem.kind, e.problem.line),
        (ProblemKind::LineTooLong, 2)
    );
    let mut p = Parser::new(ParseOptions::default());
    p.feed(&bytes[..50_000]).unwrap();
    let e2 = p.feed(&bytes[50_000..]).unwrap_err();
    assert_eq!(e, e2);
    // A failed parser keeps failing with the same error.
    assert_eq!(p.feed(b"\n").unwrap_err(), e);
}

#[test]
fn mostly_garbage_is_refused_while_streaming() {
    let good = "1 10 5 1104537601000 6.000 100.000 6451006.000 1873100.000 16.4 6.6 2 30.00 0.00 1 0 0 0.00 0.00\n";
    let mut bytes = good.as_bytes().to_vec();
    for _ in 0..1500 {
        bytes.extend_from_slice(b"this is not a trajectory row at all\n");
    }
    let e = parse_bytes(&bytes, ParseOptions::default()).unwrap_err();
    assert_eq!(e.problem.kind, ProblemKind::TooManyBadLines);
    // Refused at the 1001st bad line (line 1002), without reading the rest.
    assert_eq!(e.problem.line, 1002);
}
