//! Parser throughput benchmark (rerun it; figures come from here, not from timed tests).
//!
//! `cargo run --release --example ngsim_bench -- [MB | FILE]` generates (or reads) a text-format
//! file and prints the throughput; the CLI's `bench` command can call [`parse_throughput`].
//! MB/s counts 10⁶ bytes of input per second of feeding and finishing (sorting included).

use super::export::{export_ngsim_text, ExportInput, ExportOptions};
use super::options::ParseOptions;
use super::parser::Parser;
use super::problem::LoadError;
use serde::Serialize;

/// One timed parse.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Throughput {
    /// Bytes parsed.
    pub bytes: u64,
    /// Valid rows.
    pub rows: u64,
    /// Size of the chunks fed, bytes.
    pub chunk_bytes: usize,
    /// Wall time of the parse, s.
    pub seconds: f64,
    /// Throughput, MB/s (10⁶ bytes).
    pub mb_per_s: f64,
    /// Rows per second.
    pub rows_per_s: f64,
}

/// Parse `bytes` fed in chunks of `chunk_bytes`, timed with `now` (seconds; e.g.
/// `performance.now() / 1000` in a browser, where `std::time::Instant` is unavailable).
pub fn parse_throughput_with_clock(
    bytes: &[u8],
    chunk_bytes: usize,
    opts: ParseOptions,
    now: &mut dyn FnMut() -> f64,
) -> Result<Throughput, LoadError> {
    let chunk = chunk_bytes.max(1);
    let t0 = now();
    let mut p = Parser::new(opts);
    for c in bytes.chunks(chunk) {
        p.feed(c)?;
    }
    let ds = p.finish()?;
    let seconds = (now() - t0).max(1e-9);
    Ok(Throughput {
        bytes: bytes.len() as u64,
        rows: ds.summary.rows,
        chunk_bytes: chunk,
        seconds,
        mb_per_s: bytes.len() as f64 / 1e6 / seconds,
        rows_per_s: ds.summary.rows as f64 / seconds,
    })
}

/// Native throughput with 1 MiB chunks and default options (every row kept).
#[cfg(not(target_arch = "wasm32"))]
pub fn parse_throughput(bytes: &[u8]) -> Result<Throughput, LoadError> {
    let start = std::time::Instant::now();
    let mut clock = move || start.elapsed().as_secs_f64();
    parse_throughput_with_clock(bytes, 1 << 20, ParseOptions::default(), &mut clock)
}

/// A synthetic text-format file of about `target_bytes`: blocks of 50 cars (one lane per block,
/// lanes 1–6 in turn) in Newell's form (the leader at 10 + 2·sin(2πt/60) m/s, each follower
/// 1.2 s later and 8 m behind), observed on a 640 m section (cars enter and leave, as in
/// NGSIM), written by the exporter.
pub fn generate_text(target_bytes: usize) -> Vec<u8> {
    let cars = 50usize;
    let samples = 4000usize;
    let times: Vec<f64> = (0..samples).map(|s| s as f64 / 10.0).collect();
    let two_pi = 2.0 * std::f64::consts::PI;
    let x_lead = |t: f64| 10.0 * t - 60.0 / std::f64::consts::PI * (two_pi * t / 60.0).cos();
    let v_lead = |t: f64| 10.0 + 2.0 * (two_pi * t / 60.0).sin();
    let pos: Vec<Vec<f64>> = (0..cars)
        .map(|k| {
            times
                .iter()
                .map(|&t| 600.0 + x_lead(t - 1.2 * k as f64) - 8.0 * k as f64)
                .collect()
        })
        .collect();
    let spd: Vec<Vec<f64>> = (0..cars)
        .map(|k| times.iter().map(|&t| v_lead(t - 1.2 * k as f64)).collect())
        .collect();
    let input = ExportInput {
        times: &times,
        positions: &pos,
        speeds: &spd,
        lanes: None,
        lane_changes: &[],
    };
    let mut out = Vec::with_capacity(target_bytes + (4 << 20));
    let mut block = 0u32;
    while out.len() < target_bytes {
        let opts = ExportOptions {
            first_vehicle_id: 1 + block * cars as u32,
            default_lane: (1 + block % 6) as u8,
            section: Some((600.0, 1240.0)),
            ..Default::default()
        };
        match export_ngsim_text(&input, &opts) {
            Ok(b) => out.extend_from_slice(&b),
            Err(_) => break,
        }
        block += 1;
    }
    out
}

/// The portal header (25 columns, the portal's own spelling).
pub const PORTAL_HEADER: &str = "Vehicle_ID,Frame_ID,Total_Frames,Global_Time,Local_X,Local_Y,Global_X,Global_Y,v_length,v_Width,v_Class,v_Vel,v_Acc,Lane_ID,O_Zone,D_Zone,Int_ID,Section_ID,Direction,Movement,Preceding,Following,Space_Headway,Time_Headway,Location";

/// A synthetic portal CSV of about `total_bytes`, produced block by block (so a 1.5 GB file
/// never sits in memory): the header, then blocks of [`generate_text`] rows rewritten as portal
/// rows for us-101, i-80, lankershim and peachtree in turn, each block 20 min later than the
/// one before (a new period), so no row repeats.
pub struct PortalStream {
    base: Vec<u8>,
    block: u64,
    produced: u64,
    total: u64,
}

impl PortalStream {
    /// A stream of `total_bytes` bytes of portal CSV.
    pub fn new(total_bytes: u64) -> Self {
        Self {
            base: generate_text(4_000_000),
            block: 0,
            produced: 0,
            total: total_bytes,
        }
    }
}

impl Iterator for PortalStream {
    type Item = Vec<u8>;
    fn next(&mut self) -> Option<Vec<u8>> {
        if self.produced >= self.total {
            return None;
        }
        const LOCATIONS: [&str; 4] = ["us-101", "i-80", "lankershim", "peachtree"];
        let mut out = String::with_capacity(self.base.len() * 3 / 2);
        if self.block == 0 {
            out.push_str(PORTAL_HEADER);
            out.push('\n');
        }
        let loc = LOCATIONS[(self.block % 4) as usize];
        let shift = (self.block / 4) * 20 * 60_000;
        let text = std::str::from_utf8(&self.base).unwrap_or("");
        for line in text.lines() {
            let f: Vec<&str> = line.split_ascii_whitespace().collect();
            if f.len() != 18 {
                continue;
            }
            let gt = f[3].parse::<u64>().unwrap_or(0) + shift;
            let _ = std::fmt::Write::write_fmt(
                &mut out,
                format_args!(
                    "{},{},{},{gt},{},{},{},{},{},{},{},{},{},{},101.0,201.0,0.0,1.0,2.0,1.0,{},{},{},{},{loc}\n",
                    f[0], f[1], f[2], f[4], f[5], f[6], f[7], f[8], f[9], f[10], f[11], f[12], f[13], f[14],
                    f[15], f[16], f[17]
                ),
            );
        }
        self.block += 1;
        self.produced += out.len() as u64;
        Some(out.into_bytes())
    }
}

/// Peak resident memory of this process (VmHWM), bytes; `None` where /proc is absent.
pub fn peak_rss_bytes() -> Option<u64> {
    proc_status_kb("VmHWM:").map(|kb| kb * 1024)
}

/// Current resident memory of this process (VmRSS), bytes; `None` where /proc is absent.
pub fn rss_bytes() -> Option<u64> {
    proc_status_kb("VmRSS:").map(|kb| kb * 1024)
}

fn proc_status_kb(field: &str) -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with(field))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ngsim::ProblemKind;

    #[test]
    fn generated_file_parses_cleanly() {
        let bytes = generate_text(1 << 20);
        assert!(bytes.len() >= 1 << 20);
        let mut t = 0.0;
        let r = parse_throughput_with_clock(&bytes, 65_536, ParseOptions::default(), &mut || {
            t += 1.0;
            t
        })
        .unwrap();
        assert_eq!(r.seconds, 1.0);
        assert_eq!(r.bytes, bytes.len() as u64);
        assert_eq!(r.rows, bytes.iter().filter(|&&b| b == b'\n').count() as u64);
    }

    #[test]
    fn portal_stream_is_distinct_rows_in_four_locations() {
        let mut p = Parser::new(ParseOptions {
            filter: super::super::Filter {
                location: Some("i-80".into()),
                ..Default::default()
            },
            ..Default::default()
        });
        let mut bytes = 0;
        let mut i80_blocks = 0;
        for (b, chunk) in PortalStream::new(30_000_000).enumerate() {
            bytes += chunk.len();
            i80_blocks += usize::from(b % 4 == 1);
            p.feed(&chunk).unwrap();
        }
        let ds = p.finish().unwrap();
        assert!(bytes >= 30_000_000);
        assert_eq!(ds.locations.len(), 4);
        // Only the note about the portal's lower-case v_length.
        assert!(
            ds.summary
                .problems
                .iter()
                .all(|p| p.kind == ProblemKind::ColumnNameCase),
            "{:?}",
            ds.summary.problems
        );
        let i80 = ds
            .summary
            .locations
            .iter()
            .find(|l| l.name == "i-80")
            .unwrap();
        assert_eq!(ds.summary.rows_kept, i80.rows);
        // Each i-80 block is its own period (20 min after the previous one).
        assert!(i80_blocks >= 1);
        assert_eq!(i80.periods, i80_blocks);
    }
}
