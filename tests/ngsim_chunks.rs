//! Property tests: a file parsed in chunks of any sizes gives exactly the result of one parse,
//! and arbitrary bytes never make the parser panic.

mod ngsim_common;

use ngsim_common::*;
use platoon_lab::ngsim::{
    parse_bytes, Dataset, ExportOptions, LaneChange, LoadError, ParseOptions, Parser,
};
use proptest::prelude::*;
use std::sync::OnceLock;

/// Text rows with lane changes and noise, plus injected problems: a duplicate, a conflict,
/// rows out of order, a bad number, a wrong column count, CRLF endings, blank lines and a
/// truncated last line.
fn text_file() -> &'static [u8] {
    static F: OnceLock<Vec<u8>> = OnceLock::new();
    F.get_or_init(|| {
        let o = ExportOptions {
            noise: Some(platoon_lab::ngsim::Noise {
                position_sd_m: 0.2,
                speed_sd_mps: 0.1,
                seed: 3,
            }),
            ..Default::default()
        };
        let text = text_fixture(
            4,
            120,
            &[LaneChange {
                car: 1,
                time: 5.0,
                lane: 2,
            }],
            &o,
        );
        let lines: Vec<&str> = std::str::from_utf8(&text).unwrap().lines().collect();
        let mut out: Vec<String> = Vec::new();
        for (i, l) in lines.iter().enumerate() {
            match i {
                10 => {
                    out.push(l.to_string());
                    out.push(l.to_string());
                }
                20 => out.push(l.replacen(" 2 ", " 2.5x ", 1)),
                30 => out.push(format!("{l} 9")),
                40 => {
                    out.push(lines[41].to_string());
                    out.push(l.to_string());
                }
                41 => {}
                50 => out.push(String::new()),
                60 => out.push(l.replace("0.00 0.00", "0.00 1.00")),
                _ => out.push(l.to_string()),
            }
            if i == 60 {
                out.push(lines[59].replacen(".", ".9", 2));
            }
        }
        let mut s = out.join("\r\n");
        s.push_str("\r\n");
        s.push_str(&lines[5][..30]);
        s.into_bytes()
    })
}

/// The same rows as a portal CSV with a BOM, two locations and three I-80 periods.
fn portal_file() -> &'static [u8] {
    static F: OnceLock<Vec<u8>> = OnceLock::new();
    F.get_or_init(|| {
        let text = text_fixture(3, 100, &[], &ExportOptions::default());
        let mut csv = String::from("\u{feff}");
        csv.push_str(&PORTAL_ORDER.join(","));
        csv.push('\n');
        to_portal_rows(&text, &PORTAL_ORDER, "peachtree", 0, &mut csv);
        for shift in [0u64, 2_700_000, 4_500_000] {
            to_portal_rows(&text, &PORTAL_ORDER, "i-80", shift, &mut csv);
        }
        csv.into_bytes()
    })
}

fn opts() -> ParseOptions {
    ParseOptions {
        file_name: "prop".into(),
        ..Default::default()
    }
}

fn chunked(bytes: &[u8], cuts: &[usize], o: ParseOptions) -> Result<Dataset, LoadError> {
    let mut cuts: Vec<usize> = cuts.iter().map(|c| c % (bytes.len() + 1)).collect();
    cuts.sort_unstable();
    let mut p = Parser::new(o);
    let mut at = 0;
    for c in cuts.into_iter().chain([bytes.len()]) {
        p.feed(&bytes[at..c])?;
        at = c;
    }
    p.finish()
}

#[test]
fn the_fixtures_exercise_what_they_claim() {
    let ds = parse_bytes(text_file(), opts()).unwrap();
    let kinds: Vec<_> = ds.summary.problems.iter().map(|p| p.kind).collect();
    use platoon_lab::ngsim::ProblemKind::*;
    for k in [
        DuplicateRow,
        ConflictingRow,
        FramesOutOfOrder,
        BadNumber,
        WrongColumnCount,
        BlankLine,
        TruncatedLastLine,
    ] {
        assert!(kinds.contains(&k), "{k:?} missing from {kinds:?}");
    }
    let ds = parse_bytes(portal_file(), opts()).unwrap();
    assert_eq!(ds.periods.len(), 4);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn chunk_sizes_do_not_change_the_result(cuts in prop::collection::vec(0usize..100_000, 0..40), portal in any::<bool>(), lane in any::<bool>()) {
        let bytes = if portal { portal_file() } else { text_file() };
        let mut o = opts();
        if lane {
            o.filter.lanes = vec![1];
            o.filter.location = Some("i-80".into());
        }
        let whole = parse_bytes(bytes, o.clone());
        prop_assert!(whole.is_ok());
        prop_assert_eq!(chunked(bytes, &cuts, o), whole);
    }

    #[test]
    fn tiny_chunks_at_every_offset(size in 1usize..17, skew in 0usize..16) {
        let bytes = portal_file();
        let whole = parse_bytes(bytes, opts());
        let mut cuts = vec![skew];
        let mut c = skew;
        while c < bytes.len() { c += size; cuts.push(c); }
        prop_assert_eq!(chunked(bytes, &cuts, opts()), whole);
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..3000), cuts in prop::collection::vec(0usize..3000, 0..8)) {
        let whole = parse_bytes(&bytes, opts());
        prop_assert_eq!(chunked(&bytes, &cuts, opts()), whole);
    }

    #[test]
    fn mutated_files_never_panic_and_stay_chunk_invariant(
        edits in prop::collection::vec((0usize..1_000_000, any::<u8>(), 0u8..3), 1..12),
        cut in 0usize..1_000_000,
        cuts in prop::collection::vec(0usize..100_000, 0..10),
        portal in any::<bool>(),
    ) {
        let mut bytes = if portal { portal_file() } else { text_file() }.to_vec();
        for (at, b, op) in edits {
            let at = at % (bytes.len() + 1);
            match op {
                0 if at < bytes.len() => bytes[at] = b,
                1 => bytes.insert(at, b),
                _ if at < bytes.len() => { bytes.remove(at); }
                _ => {}
            }
        }
        bytes.truncate(cut % (bytes.len() + 1) + bytes.len() / 2);
        let whole = parse_bytes(&bytes, opts());
        prop_assert_eq!(chunked(&bytes, &cuts, opts()), whole);
    }
}
