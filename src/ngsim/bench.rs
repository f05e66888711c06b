//! Parser throughput benchmark (rerun it; figures come from here, not from timed tests).
//!
//! `cargo run --release --example ngsim_bench -- [MB | FILE]` generates (or reads) a text-format
//! file and prints the throughput; the CLI's `bench` command can call [`parse_throughput`].
//! MB/s counts 10⁶ bytes of input per second of feeding and finishing (sorting included).

use super::export::{export_ngsim_text, ExportInput, ExportOptions};
use super::parser::{ParseOptions, Parser};
use super::problem::LoadError;
use serde::Serialize;

/// One timed parse.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Throughput {
    pub bytes: u64,
    pub rows: u64,
    pub chunk_bytes: usize,
    pub seconds: f64,
    pub mb_per_s: f64,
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
