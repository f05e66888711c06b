//! NGSIM trajectory import: a streaming parser for the original 18-column text files and the
//! data-portal CSV, the per-lane time–space view, the paper's oscillation platoons (Section 2.1),
//! and an exporter back to the text format (experiment platoon CSVs: [`crate::experiment`]).
//!
//! # Loading
//! ```
//! use platoon_lab::ngsim::{parse_bytes, ParseOptions};
//! let text = b"2 13 437 1118846980200 16.467 35.381 6451137.641 1873344.962 14.5 4.9 2 40.00 0.00 2 0 0 0.00 0.00\n";
//! let ds = parse_bytes(text, ParseOptions::default()).unwrap();
//! assert_eq!(ds.summary.rows, 1);
//! assert!((ds.rows.y[0] - 35.381 * 0.3048).abs() < 1e-4); // metres inside
//! ```
//! Stream a big file with [`Parser::feed`] and [`Parser::finish`]; the result does not depend
//! on the chunk sizes. The [`Filter`] decides what is stored; everything is validated and
//! counted in the [`Summary`].
//!
//! # Formats (detected from the first non-blank line)
//! - A first field starting with a letter: a header line (the portal CSV). Names are matched
//!   ignoring case, in any order; the delimiter is `,`, else tab, else `;`, else whitespace.
//!   Required: Vehicle_ID, Frame_ID, Local_Y, v_Vel, Lane_ID.
//! - Otherwise 18 whitespace-separated numbers: the original text format (or 24: the arterial
//!   Lankershim/Peachtree files, which carry O_Zone..Movement after Lane_ID, as in the portal).
//!
//! # Keys, time and periods
//! A vehicle is (location, period, Vehicle_ID, part). Within a location, rows of one Vehicle_ID
//! with different Total_Frames are different vehicles (the portal reuses ids), and so are rows
//! more than [`ParseOptions::split_gap_s`] apart; both splits are reported. A row's clock is
//! Global_Time when the location's first row has epoch milliseconds there, else 100 ms·Frame_ID
//! (Peachtree in the portal, whose Global_Time is 1163030300 + 100·Frame_ID). A location's
//! recorded time is split into periods at gaps longer than [`ParseOptions::period_gap_s`]
//! (the portal's I-80 merges three). Times in the [`Rows`] are seconds since the period start.
//!
//! # Problems
//! Every problem has a kind with a fixed action ([`ProblemKind::action`]): refuse the load, skip
//! the line, drop the row, split the vehicle, sort, ignore a column, or note. Messages read
//! `file:line:column: text`, the column being the 1-based field number.
//!
//! # The reader's layers
//! One-way, each file importing only the ones below it (checked by a test here):
//! `parser` ([`Parser`]: feed, finish) → `finish` (the dataset built in named steps) →
//! `collect` (locations, clocks, vehicle spans, the row store) → `row` (format detection,
//! header map, a line parsed into a row, the messages about a line) → `lines` (line framing: chunk carry,
//! BOM, line limit, binary check; nothing of NGSIM) → `dataset` (what a load produces) →
//! `options` (what it takes), with the helpers `columns`, `number` and `problem` beneath.

pub mod candidates;
mod collect;
mod columns;
mod dataset;
pub mod export;
mod file;
mod finish;
mod lines;
pub(crate) mod number;
mod options;
mod parser;
pub mod platoon;
pub(crate) mod problem;
mod row;
pub mod shortfall;
pub mod throughput;

pub use candidates::{candidates_by_period, leftmost_lane, PeriodPlatoons};
pub use columns::Format;
pub use dataset::{Dataset, LaneSet, LocationSummary, Period, Rows, Summary, Vehicle};
pub use export::{
    export_ngsim_text, write_ngsim_text, ExportError, ExportInput, ExportOptions, ExportStats,
    LaneChange, Noise,
};
pub use file::{file_name, parse_file, read_bytes, FileError, CHUNK_BYTES};
pub use lines::MAX_LINE;
pub use options::{ClockMode, Filter, ParseOptions};
pub use parser::{parse_bytes, Parser};
pub use platoon::{
    mean_std, platoon_from, propose_platoons, Exclusion, LaneDiagram, LaneVehicle, Platoon,
    PlatoonCar, PlatoonError, PlatoonOptions, ThresholdInfo, Trajectory,
};
pub use problem::{Action, LoadError, Problem, ProblemCount, ProblemKind, FIRST_LINES_KEPT};
pub use row::FT;
pub use shortfall::{candidate_shortfall, CandidateShortfall};

#[cfg(test)]
mod layering {
    /// The reader's files, lowest first, with the helpers every layer may use.
    const LAYERS: [(&str, &str); 7] = [
        ("options", include_str!("options.rs")),
        ("dataset", include_str!("dataset.rs")),
        ("lines", include_str!("lines.rs")),
        ("row", include_str!("row.rs")),
        ("collect", include_str!("collect.rs")),
        ("finish", include_str!("finish.rs")),
        ("parser", include_str!("parser.rs")),
    ];
    const HELPERS: [&str; 3] = ["columns", "number", "problem"];

    /// The module names a file reaches through `super::` (in code and doc links alike).
    fn reached(src: &str) -> Vec<String> {
        src.match_indices("super::")
            .map(|(i, _)| {
                let rest = &src[i + "super::".len()..];
                let end = rest
                    .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                    .unwrap_or(rest.len());
                rest[..end].to_string()
            })
            .collect()
    }

    #[test]
    fn reader_layers_import_only_downwards() {
        for (i, (name, src)) in LAYERS.iter().enumerate() {
            // Unit tests (`use super::*` of the file itself) are not imports of another layer.
            let code = src.split("#[cfg(test)]").next().unwrap_or(src);
            assert!(
                !code.contains("crate::ngsim"),
                "{name}.rs reaches crate::ngsim"
            );
            for m in reached(code) {
                let below = LAYERS[..i].iter().any(|(l, _)| *l == m);
                assert!(
                    below || HELPERS.contains(&m.as_str()),
                    "{name}.rs reaches super::{m}, which is not a layer below it"
                );
            }
        }
        // The helpers reach no layer of the reader.
        for (name, src) in [
            ("columns", include_str!("columns.rs")),
            ("number", include_str!("number.rs")),
            ("problem", include_str!("problem.rs")),
        ] {
            let code = src.split("#[cfg(test)]").next().unwrap_or(src);
            for m in reached(code) {
                assert!(
                    !LAYERS.iter().any(|(l, _)| *l == m),
                    "{name}.rs reaches super::{m}"
                );
            }
        }
    }
}
