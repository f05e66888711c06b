//! Platoon extraction on a generated file with known lane changers and a known short stay.

use platoon_lab::ngsim::{
    export_ngsim_text, leftmost_lane, mean_std, parse_bytes, platoon_from, propose_platoons,
    Exclusion, ExportInput, ExportOptions, LaneChange, LaneDiagram, ParseOptions, PlatoonOptions,
};

const CARS: usize = 20;
const SAMPLES: usize = 1000; // 100 s
const SECTION: (f64, f64) = (600.0, 1240.0);

/// Car k (0 = leader) cruises at 10 m/s and dips by D_k·exp(−((t−c_k)/σ)²/2), D_k = 0.3 + growth·k,
/// σ = 5 s, when its undisturbed position passes `dip_at` (m): an oscillation that grows along
/// the platoon. Cars start 25 m apart (car 19 another 300 m back, so it is on the section only
/// at the end: a short stay). Positions integrate the speeds in closed form (erf).
fn platoon(dip_at: f64, growth: f64) -> (Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let sigma = 5.0;
    let times: Vec<f64> = (0..SAMPLES).map(|s| s as f64 / 10.0).collect();
    let mut x = Vec::new();
    let mut v = Vec::new();
    for k in 0..CARS {
        let offset = 25.0 * k as f64 + if k == 19 { 300.0 } else { 0.0 };
        let x0 = SECTION.0 - offset;
        let d = 0.3 + growth * k as f64;
        let c = (dip_at - x0) / 10.0;
        let area = |t: f64| {
            d * sigma
                * (std::f64::consts::PI / 2.0).sqrt()
                * (1.0 + libm::erf((t - c) / (sigma * 2f64.sqrt())))
        };
        x.push(
            times
                .iter()
                .map(|&t| x0 + 10.0 * t - (area(t) - area(0.0)))
                .collect(),
        );
        v.push(
            times
                .iter()
                .map(|&t| 10.0 - d * (-0.5 * ((t - c) / sigma).powi(2)).exp())
                .collect(),
        );
    }
    (times, x, v)
}

/// Car index 4 (Vehicle_ID 5) leaves lane 1 for lane 2 at 40 s; car index 11 (Vehicle_ID 12)
/// is in lane 2 until 30 s, then joins lane 1 in its place in the platoon.
fn file(dip_at: f64, growth: f64) -> (Vec<u8>, Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let (t, x, v) = platoon(dip_at, growth);
    let mut lanes = vec![vec![1u8; SAMPLES]; CARS];
    lanes[11] = vec![2; SAMPLES];
    let changes = [
        LaneChange {
            car: 4,
            time: 40.0,
            lane: 2,
        },
        LaneChange {
            car: 11,
            time: 30.0,
            lane: 1,
        },
    ];
    let input = ExportInput {
        times: &t,
        positions: &x,
        speeds: &v,
        lanes: Some(&lanes),
        lane_changes: &changes,
    };
    let opts = ExportOptions {
        section: Some(SECTION),
        ..Default::default()
    };
    (export_ngsim_text(&input, &opts).unwrap(), x, v)
}

fn diagram(bytes: &[u8]) -> (platoon_lab::ngsim::Dataset, LaneDiagram) {
    let ds = parse_bytes(bytes, ParseOptions::default()).unwrap();
    let lane = leftmost_lane(&ds, 0).unwrap();
    assert_eq!(lane, 1);
    let d = LaneDiagram::new(&ds, 0, lane, &PlatoonOptions::default()).unwrap();
    (ds, d)
}

#[test]
fn diagram_flags_lane_changers_and_short_stays() {
    let (bytes, _, _) = file(920.0, 0.25);
    let (_, d) = diagram(&bytes);
    assert_eq!(d.vehicles.len(), CARS);
    // The observed section: within one 0.1 s step (≤ 1 m at ≤ 10 m/s) of the exported one.
    assert!(
        d.section.0 >= 0.0 && d.section.0 < 1.0 && d.section.1 > 639.0 && d.section.1 <= 640.0,
        "{:?}",
        d.section
    );
    let flagged: Vec<(u32, bool, bool)> = d
        .vehicles
        .iter()
        .filter(|v| v.changes_lane || v.short)
        .map(|v| (v.vehicle_id, v.changes_lane, v.short))
        .collect();
    assert_eq!(
        flagged
            .iter()
            .filter(|f| f.1)
            .map(|f| f.0)
            .collect::<Vec<_>>(),
        vec![5, 12]
    );
    // Vehicle 20 is on the section for 22.5 s over 225 m: short on both counts.
    let v20 = d.vehicles.iter().find(|v| v.vehicle_id == 20).unwrap();
    assert!(v20.short && !v20.changes_lane);
    assert!(
        (v20.t_exit - v20.t_enter - 22.4).abs() < 0.2,
        "{}",
        v20.t_exit - v20.t_enter
    );
    // Among the vehicles that stay on lane 1, only vehicle 20 is short (vehicle 5 is short on
    // lane 1 too: 30 s over < 320 m before it leaves).
    assert_eq!(
        flagged
            .iter()
            .filter(|f| f.2 && !f.1)
            .map(|f| f.0)
            .collect::<Vec<_>>(),
        vec![20]
    );
    // The trajectories carry the flags; vehicle 5's lane-1 piece ends at its lane change.
    let tr5: Vec<_> = d
        .trajectories
        .iter()
        .filter(|t| t.vehicle_id == 5)
        .collect();
    assert_eq!(tr5.len(), 1);
    assert!(tr5[0].changes_lane);
    assert!((f64::from(d.t[tr5[0].end - 1]) - 39.9).abs() < 1e-3);
    // A click on the diagram finds the vehicle passing there.
    let lv = &d.vehicles[7];
    let mid = d.trajectories.iter().find(|t| t.lane_vehicle == 7).unwrap();
    let k = (mid.start + mid.end) / 2;
    assert_eq!(
        d.vehicle_near(f64::from(d.t[k]), f64::from(d.y[k]) + 3.0),
        Some(7)
    );
    assert_eq!(lv.vehicle_id, 8);
}

#[test]
fn platoon_follows_the_chain_and_excludes_changers_and_short_stays() {
    let (bytes, _, v) = file(920.0, 0.25);
    let (_, d) = diagram(&bytes);
    let leader = d.vehicles.iter().position(|v| v.vehicle_id == 1).unwrap();
    let p = platoon_from(&d, leader, &PlatoonOptions::default()).unwrap();
    let included: Vec<u32> = p
        .chain
        .iter()
        .filter(|c| c.car.is_some())
        .map(|c| c.vehicle_id)
        .collect();
    let want: Vec<u32> = (1..=19).filter(|id| *id != 5 && *id != 12).collect();
    assert_eq!(included, want);
    // Car numbers count the included cars only, 1 = leader.
    let numbers: Vec<usize> = p.chain.iter().filter_map(|c| c.car).collect();
    assert_eq!(numbers, (1..=want.len()).collect::<Vec<_>>());
    // Vehicle 12 joined in front of 13, so the chain passes through it, excluded.
    let c12 = p.chain.iter().find(|c| c.vehicle_id == 12).unwrap();
    assert_eq!(c12.excluded, Some(Exclusion::ChangesLane));
    let c20 = p.chain.iter().find(|c| c.vehicle_id == 20).unwrap();
    assert!(matches!(c20.excluded, Some(Exclusion::Short { .. })));
    assert_eq!(p.chain.last().unwrap().vehicle_id, 20);
    // std of each included car: population s.d. of its true speeds on the section, to within
    // the format's speed rounding (0.005 ft/s = 1.5 mm/s).
    let (_, x, _) = platoon(920.0, 0.25);
    for (c, id) in want.iter().enumerate() {
        let k = *id as usize - 1;
        let inside = (0..SAMPLES).filter(|&s| x[k][s] >= SECTION.0 && x[k][s] <= SECTION.1);
        let (_, sd) = mean_std(inside.map(|s| v[k][s])).unwrap();
        assert!(
            (p.std[c] - sd).abs() < 2e-3,
            "car {} (id {id}): {} vs {sd}",
            c + 1,
            p.std[c]
        );
    }
    // The oscillation grows along the platoon and forms inside the section.
    assert!(p.std.windows(2).filter(|w| w[1] > w[0]).count() >= p.std.len() - 2);
    assert!(p.growth > 1.0, "{}", p.growth);
    assert!(p.formation_inside, "{:?}", p.formation_y);
    assert_eq!(p.downstream_jam_at, None);
    assert!(p.leader_std < 0.15);
    // A lane changer cannot lead.
    let five = d.vehicles.iter().position(|v| v.vehicle_id == 5).unwrap();
    let e = platoon_from(&d, five, &PlatoonOptions::default()).unwrap_err();
    assert!(e.0.contains("changes lanes"), "{e}");
}

#[test]
fn proposals_rank_the_steady_leader_first() {
    let (bytes, _, _) = file(920.0, 0.25);
    let (_, d) = diagram(&bytes);
    let cands = propose_platoons(&d, &PlatoonOptions::default());
    // Every later leader's chain overlaps the first: one non-overlapping candidate.
    assert_eq!(cands.len(), 1);
    assert_eq!(cands[0].chain[0].vehicle_id, 1);
    // Asking for shorter platoons gives more, disjoint, candidates.
    let opts = PlatoonOptions {
        max_cars: 8,
        min_cars: 3,
        oscillation_std_mps: 0.3,
        ..Default::default()
    };
    let cands = propose_platoons(&d, &opts);
    assert!(cands.len() >= 2, "{}", cands.len());
    let mut seen = std::collections::HashSet::new();
    for c in &cands {
        for car in &c.chain {
            assert!(
                seen.insert(car.vehicle_id),
                "vehicle {} in two candidates",
                car.vehicle_id
            );
        }
    }
    assert!(cands.windows(2).all(|w| w[0].score >= w[1].score));
    // The CLI's per-period view: the leftmost lane by default, the same first candidate.
    let ds = parse_bytes(&bytes, ParseOptions::default()).unwrap();
    let per = platoon_lab::ngsim::candidates_by_period(&ds, None, &PlatoonOptions::default());
    assert_eq!(per.len(), 1);
    assert_eq!((per[0].period, per[0].lane), (0, 1));
    assert_eq!(per[0].candidates[0].chain[0].vehicle_id, 1);
    // The leader's measured speed trace, for driving a simulation.
    let (t, v) = d.speed_trace(per[0].candidates[0].chain[0].lane_vehicle);
    assert_eq!(
        t.len(),
        d.vehicles[per[0].candidates[0].chain[0].lane_vehicle].samples
    );
    assert!(t.windows(2).all(|w| w[1] > w[0]) && v.iter().all(|&x| x > 9.0 && x < 10.01));
}

#[test]
fn a_jam_at_the_exit_cuts_the_platoon_and_is_not_a_formation_inside() {
    // The dip happens at the downstream end and deepens fast: a jam arriving from downstream.
    let (bytes, _, _) = file(1235.0, 0.45);
    let (_, d) = diagram(&bytes);
    let leader = d.vehicles.iter().position(|v| v.vehicle_id == 1).unwrap();
    let opts = PlatoonOptions::default();
    let p = platoon_from(&d, leader, &opts).unwrap();
    let cut = p.downstream_jam_at.expect("a jam from downstream");
    assert!(cut > 1 && cut < 19, "{cut}");
    let lead_mean = d.vehicles[leader].mean_speed;
    for c in &p.chain[1..] {
        if c.excluded.is_none() {
            assert!(d.vehicles[c.lane_vehicle].exit_speed >= opts.jam_speed_ratio * lead_mean);
        }
    }
    assert!(!p.formation_inside);
    assert!(propose_platoons(&d, &opts)
        .iter()
        .all(|c| c.chain[0].vehicle_id != 1));
}

/// The form's thresholds are exactly the editable fields of `PlatoonOptions` (all but the
/// display limit `max_candidates`), each once, and a count is a count.
#[test]
fn threshold_fields_name_every_editable_option_once() {
    let json = serde_json::to_value(PlatoonOptions::default()).unwrap();
    let mut fields: Vec<&str> = json
        .as_object()
        .unwrap()
        .keys()
        .map(|k| k.as_str())
        .filter(|k| *k != "max_candidates")
        .collect();
    let mut keys: Vec<&str> = PlatoonOptions::FIELDS.iter().map(|f| f.key).collect();
    fields.sort_unstable();
    keys.sort_unstable();
    assert_eq!(keys, fields);
    for f in PlatoonOptions::FIELDS {
        assert_eq!(f.whole, json[f.key].is_u64(), "{}", f.key);
        assert!(!f.label.is_empty() && !f.unit.is_empty() && !f.title.is_empty());
    }
}
