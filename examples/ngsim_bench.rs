//! NGSIM parser throughput: `cargo run --release --example ngsim_bench -- [MB | FILE]`.
//! With a number (default 200), generates a text-format file of that many MB, writes it to
//! /tmp/ngsim-bench.txt (for comparisons with other readers) and parses it three times;
//! with a file name, parses that file.
//!
//! `ngsim_bench --portal MB [LOCATION [EXPECTED_ROWS]]` streams a generated portal CSV of MB
//! megabytes (four locations; never held in memory whole) through the parser keeping one
//! location (default i-80), and prints the throughput and the peak resident memory;
//! EXPECTED_ROWS is `ParseOptions::expected_rows` (the page passes its summary's count). Both modes also print the
//! bytes per kept row: (peak resident memory − resident memory before the load) / rows kept.

use platoon_lab::ngsim::throughput::{
    generate_text, parse_throughput, peak_rss_bytes, rss_bytes, PortalStream,
};
use platoon_lab::ngsim::{Filter, ParseOptions, Parser};

fn portal(mb: u64, location: String, expected_rows: Option<u64>) {
    let mut p = Parser::new(ParseOptions {
        file_name: "generated-portal.csv".into(),
        filter: Filter {
            location: Some(location.clone()),
            ..Default::default()
        },
        expected_rows,
        ..Default::default()
    });
    let mut parse_s = 0.0;
    let mut bytes = 0u64;
    let stream = PortalStream::new(mb * 1_000_000);
    let before = rss_bytes();
    for chunk in stream {
        let t = std::time::Instant::now();
        // Feed in 1 MiB pieces, as the page's worker does.
        for piece in chunk.chunks(1 << 20) {
            if let Err(e) = p.feed(piece) {
                eprintln!("{e}");
                std::process::exit(1);
            }
        }
        parse_s += t.elapsed().as_secs_f64();
        bytes += chunk.len() as u64;
    }
    let t = std::time::Instant::now();
    let ds = match p.finish() {
        Ok(d) => d,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    parse_s += t.elapsed().as_secs_f64();
    let s = &ds.summary;
    println!(
        "portal CSV {:.0} MB, {} rows in {} locations, kept {location}: {} rows, {} vehicles, {} periods",
        bytes as f64 / 1e6,
        s.rows,
        s.locations.len(),
        s.rows_kept,
        s.vehicles_kept,
        s.locations.iter().find(|l| l.name == location).map_or(0, |l| l.periods)
    );
    println!(
        "parse {:.1} s = {:.0} MB/s (generation not counted)",
        parse_s,
        bytes as f64 / 1e6 / parse_s
    );
    print_memory(before, s.rows_kept);
}

/// Peak resident memory, and the bytes per kept row above the resident memory `before`.
fn print_memory(before: Option<u64>, rows_kept: u64) {
    match (peak_rss_bytes(), before) {
        (Some(peak), Some(before)) => println!(
            "peak resident memory {:.0} MB ({:.0} MB before the load), {:.1} B per kept row",
            peak as f64 / 1e6,
            before as f64 / 1e6,
            peak.saturating_sub(before) as f64 / rows_kept.max(1) as f64
        ),
        _ => println!("peak resident memory unknown (no /proc)"),
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let arg = args.next().unwrap_or_else(|| "200".to_string());
    if arg == "--portal" {
        let mb = args.next().and_then(|a| a.parse().ok()).unwrap_or(1500);
        let location = args.next().unwrap_or_else(|| "i-80".to_string());
        portal(mb, location, args.next().and_then(|a| a.parse().ok()));
        return;
    }
    let bytes = match arg.parse::<usize>() {
        Ok(mb) => {
            let b = generate_text(mb * 1_000_000);
            let path = std::env::temp_dir().join("ngsim-bench.txt");
            if let Err(e) = std::fs::write(&path, &b) {
                eprintln!("could not write {}: {e}", path.display());
            } else {
                println!("wrote {} ({} bytes)", path.display(), b.len());
            }
            b
        }
        Err(_) => match std::fs::read(&arg) {
            Ok(b) => b,
            Err(e) => {
                eprintln!("{arg}: {e}");
                std::process::exit(2);
            }
        },
    };
    let mut best = f64::MAX;
    let before = rss_bytes();
    let mut rows = 0;
    for run in 1..=3 {
        match parse_throughput(&bytes) {
            Ok(t) => {
                println!(
                    "run {run}: {:.1} MB in {:.3} s = {:.0} MB/s, {:.2} M rows/s ({} rows)",
                    t.bytes as f64 / 1e6,
                    t.seconds,
                    t.mb_per_s,
                    t.rows_per_s / 1e6,
                    t.rows
                );
                best = best.min(t.seconds);
                rows = t.rows;
            }
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        }
    }
    println!("best: {:.0} MB/s", bytes.len() as f64 / 1e6 / best);
    print_memory(before, rows);
}
