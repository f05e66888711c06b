//! NGSIM parser throughput: `cargo run --release --example ngsim_bench -- [MB | FILE]`.
//! With a number (default 200), generates a text-format file of that many MB, writes it to
//! /tmp/ngsim-bench.txt (for comparisons with other readers) and parses it three times;
//! with a file name, parses that file.

use platoon_lab::ngsim::bench::{generate_text, parse_throughput};

fn main() {
    let arg = std::env::args().nth(1).unwrap_or_else(|| "200".to_string());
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
            }
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        }
    }
    println!("best: {:.0} MB/s", bytes.len() as f64 / 1e6 / best);
}
