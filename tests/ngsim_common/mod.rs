//! Shared fixture generators for the ngsim tests: a closed-form platoon written with the
//! exporter, and a converter to the portal CSV layout.
#![allow(dead_code)]

use platoon_lab::ngsim::{export_ngsim_text, ExportInput, ExportOptions, LaneChange};

/// A platoon in Newell's form: the leader's speed is 10 + 2·sin(2πt/60) m/s, and car k repeats
/// the leader's trajectory k·τ later and k·δ behind (τ = 1.2 s, δ = 8 m). Sampled every 0.1 s
/// for `samples` samples. Returns (times, positions[car][s], speeds[car][s]).
pub fn newell_platoon(cars: usize, samples: usize) -> (Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let tau = 1.2;
    let delta = 8.0;
    let v_lead = |t: f64| 10.0 + 2.0 * (2.0 * std::f64::consts::PI * t / 60.0).sin();
    // x_lead(t) = 10 t − (60/π)·cos(2πt/60) + 60/π (so x_lead(0) = 0)
    let x_lead = |t: f64| {
        10.0 * t - 60.0 / std::f64::consts::PI * (2.0 * std::f64::consts::PI * t / 60.0).cos()
            + 60.0 / std::f64::consts::PI
    };
    let times: Vec<f64> = (0..samples).map(|s| s as f64 / 10.0).collect();
    let mut pos = Vec::new();
    let mut spd = Vec::new();
    for k in 0..cars {
        let shift = k as f64 * tau;
        pos.push(
            times
                .iter()
                .map(|&t| 500.0 + x_lead(t - shift) - k as f64 * delta)
                .collect(),
        );
        spd.push(times.iter().map(|&t| v_lead(t - shift)).collect());
    }
    (times, pos, spd)
}

/// The exporter's text for a Newell platoon with optional lane changes.
pub fn text_fixture(
    cars: usize,
    samples: usize,
    lane_changes: &[LaneChange],
    opts: &ExportOptions,
) -> Vec<u8> {
    let (t, x, v) = newell_platoon(cars, samples);
    let input = ExportInput {
        times: &t,
        positions: &x,
        speeds: &v,
        lanes: None,
        lane_changes,
    };
    export_ngsim_text(&input, opts).unwrap()
}

/// The 18 text columns, then the 7 portal-only ones.
pub const PORTAL_ORDER: [&str; 25] = [
    "Vehicle_ID",
    "Frame_ID",
    "Total_Frames",
    "Global_Time",
    "Local_X",
    "Local_Y",
    "Global_X",
    "Global_Y",
    "v_length",
    "v_Width",
    "v_Class",
    "v_Vel",
    "v_Acc",
    "Lane_ID",
    "Preceding",
    "Following",
    "Space_Headway",
    "Time_Headway",
    "O_Zone",
    "D_Zone",
    "Int_ID",
    "Section_ID",
    "Direction",
    "Movement",
    "Location",
];

/// Rewrite NGSIM text rows as portal CSV rows in the column order `order` (names from
/// [`PORTAL_ORDER`], any case), with `location` and `shift_ms` added to Global_Time.
pub fn to_portal_rows(
    text: &[u8],
    order: &[&str],
    location: &str,
    shift_ms: u64,
    out: &mut String,
) {
    for line in std::str::from_utf8(text).unwrap().lines() {
        let f: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(f.len(), 18);
        let gt = (f[3].parse::<u64>().unwrap() + shift_ms).to_string();
        let cells: Vec<String> = order
            .iter()
            .map(|name| {
                let i = PORTAL_ORDER
                    .iter()
                    .position(|p| p.eq_ignore_ascii_case(name))
                    .unwrap();
                match i {
                    3 => gt.clone(),
                    0..=17 => f[i].to_string(),
                    24 => location.to_string(),
                    _ => "0.0".to_string(),
                }
            })
            .collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
}
