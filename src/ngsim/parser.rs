//! The streaming parser: [`Parser::feed`] chunks of any size, then [`Parser::finish`].
//!
//! The reader is four one-way layers under this one, each importing only those below it:
//! `lines` frames chunks into lines (it knows nothing of NGSIM), `record` turns a line into a
//! row or a problem, `collect` gives rows their location, clock and vehicle span and stores
//! what the [`Filter`] keeps, and `finish` groups, sorts and summarises into the types of
//! `dataset` (what a load produces) and `options` (what it takes). The test
//! `reader_layers_import_only_downwards` in the module `ngsim` checks the order.
//!
//! [`Filter`]: super::options::Filter

use super::collect::Collector;
use super::columns::Col;
use super::dataset::Dataset;
use super::finish::{self, LoadCounts};
use super::lines::{LineFramer, LineSink, Stop};
use super::options::ParseOptions;
use super::problem::{LoadError, ProblemKind};
use super::row::{LoadLog, RecordReader};

/// The layers below the framer: what each line goes to.
struct Reader {
    log: LoadLog,
    records: RecordReader,
    collector: Collector,
}

impl LineSink for Reader {
    type Error = LoadError;

    #[inline(always)]
    fn line(&mut self, number: u64, l: &[u8], last: bool) -> Result<(), LoadError> {
        self.log.line = number;
        self.log.last = last;
        let before = self.log.bad_lines;
        if let Some(row) = self.records.line(l, &mut self.log)? {
            self.collector.add(l, &row, &self.records, &mut self.log)?;
        }
        if last {
            self.log.last = false;
            let blank = l.iter().all(|&b| b.is_ascii_whitespace());
            if self.log.bad_lines == before && !blank && !self.records.detecting() {
                self.log.log.add(ProblemKind::MissingFinalNewline, number, 0, || {
                    "the last line has no line end; it parsed as complete (check the file is not cut)".into()
                });
            }
        }
        Ok(())
    }

    fn sniffing(&self) -> bool {
        self.records.detecting()
    }
}

/// The streaming NGSIM parser. See the module documentation of [`super`].
pub struct Parser {
    framer: LineFramer,
    reader: Reader,
    failed: Option<LoadError>,
}

impl Parser {
    /// A parser with these options.
    pub fn new(opts: ParseOptions) -> Self {
        Self {
            framer: LineFramer::default(),
            reader: Reader {
                log: LoadLog::new(&opts.file_name),
                records: RecordReader::new(),
                collector: Collector::new(opts),
            },
            failed: None,
        }
    }

    /// The options this parser was made with.
    pub fn options(&self) -> &ParseOptions {
        self.reader.collector.options()
    }

    /// Bytes fed so far (for a progress bar).
    pub fn bytes_read(&self) -> u64 {
        self.framer.bytes()
    }

    /// Rows kept so far.
    pub fn rows_kept(&self) -> usize {
        self.reader.collector.rows_kept()
    }

    /// Feed the next chunk of the file. After an error the parser stays failed and returns the
    /// same error again.
    pub fn feed(&mut self, chunk: &[u8]) -> Result<(), LoadError> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        let r = self.framer.feed(chunk, &mut self.reader);
        self.stopped(r)
    }

    /// A framing or reading refusal as the load's error, remembered.
    fn stopped<T>(&mut self, r: Result<T, Stop<LoadError>>) -> Result<T, LoadError> {
        match r {
            Ok(v) => Ok(v),
            Err(stop) => {
                let e = match stop {
                    Stop::Frame(f) => self.reader.log.frame_error(f),
                    Stop::Sink(e) => e,
                };
                self.failed = Some(e.clone());
                Err(e)
            }
        }
    }

    /// End of the file: read the last line (if it had no line end), then group rows into
    /// vehicles and periods, drop duplicates, sort, and summarise.
    pub fn finish(mut self) -> Result<Dataset, LoadError> {
        if let Some(e) = self.failed.take() {
            return Err(e);
        }
        let r = self.framer.finish(&mut self.reader);
        self.stopped(r)?;
        let Reader {
            log,
            records,
            collector,
        } = self.reader;
        let n = self.framer.lines();
        if records.detecting() {
            return Err(log.refuse(ProblemKind::EmptyFile, 0, 0, "the file is empty".into()));
        }
        if log.data_lines == 0 {
            return Err(log.refuse(
                ProblemKind::HeaderOnly,
                n,
                0,
                "the file has a header line but no data".into(),
            ));
        }
        if log.good_rows == 0 {
            let first = log.log.first_of_skips().unwrap_or_default();
            return Err(log.refuse(
                ProblemKind::TooManyBadLines,
                n,
                0,
                format!(
                    "no valid data row in {} data lines; first problem: {first}",
                    log.data_lines
                ),
            ));
        }
        let counts = LoadCounts {
            format: records.format(),
            bytes: self.framer.bytes(),
            lines: n,
            good_rows: log.good_rows,
            vehicle_id_column: records.column_of(Col::VehicleId),
            frame_column: records.column_of(Col::FrameId),
        };
        Ok(finish::build(collector.into_collected(), counts, log.log))
    }
}

/// Parse a whole file held in memory (the same as one [`Parser::feed`] and [`Parser::finish`]).
pub fn parse_bytes(bytes: &[u8], opts: ParseOptions) -> Result<Dataset, LoadError> {
    let mut p = Parser::new(opts);
    p.feed(bytes)?;
    p.finish()
}
