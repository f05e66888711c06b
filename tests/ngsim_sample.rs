//! The simulated NGSIM sample (the page's "try it" file and `export-ngsim`) parses back, and the
//! paper's platoon selection finds its platoon and leaves out exactly the labelled lane changers.

use platoon_lab::models::ModelSpec;
use platoon_lab::ngsim::{
    parse_bytes, platoon_from, Format, LaneDiagram, ParseOptions, PlatoonOptions, ProblemKind,
};
use platoon_lab::sim::{ngsim_sample, ngsim_sample::SECTION_LENGTH};

#[test]
fn the_sample_round_trips_and_its_lane_changers_are_excluded() {
    let sample = ngsim_sample(&ModelSpec::preset("2d-idm").unwrap(), 1).unwrap();
    assert_eq!(sample.lane_changers, vec![25, 40, 60]);
    let ds = parse_bytes(
        &sample.text,
        ParseOptions {
            file_name: "sample.txt".into(),
            ..ParseOptions::default()
        },
    )
    .unwrap();
    let s = &ds.summary;
    assert_eq!(s.format, Format::NgsimText);
    assert_eq!(s.rows, sample.stats.rows);
    assert_eq!(s.vehicles, 95);
    assert_eq!(s.lanes, vec![1, 2]);
    // A simulation is recorded on none of NGSIM's days: the location is named after the file.
    let kinds: Vec<_> = s.problems.iter().map(|p| p.kind).collect();
    assert_eq!(
        kinds,
        [ProblemKind::LocationFromFileName],
        "{:?}",
        s.problems
    );
    assert_eq!(ds.locations, ["sample"]);
    // The section is 640 m long (Local_Y measured from its start).
    let opts = PlatoonOptions::default();
    let lane1 = LaneDiagram::new(&ds, 0, 1, &opts).unwrap();
    assert!(
        (lane1.section.1 - lane1.section.0 - SECTION_LENGTH).abs() < 1.0,
        "{:?}",
        lane1.section
    );
    let leader = ds.find_vehicle(0, 0, 1, 60.0).unwrap();
    let leader = lane1.lane_vehicle_of(leader).unwrap();
    let p = platoon_from(&lane1, leader, &opts).unwrap();
    // Every other car is on the curve, in platoon order; the lane changers are not (the chain
    // may pass them by, as the Preceding links do once they have left).
    let included: Vec<u32> = p
        .chain
        .iter()
        .filter(|c| c.car.is_some())
        .map(|c| c.vehicle_id)
        .collect();
    let expected: Vec<u32> = (1..=95).filter(|id| ![25, 40, 60].contains(id)).collect();
    assert_eq!(included, expected);
    assert_eq!(p.std.len(), 92, "95 cars less the three lane changers");
    // The leader's measured s.d. is the measurement noise (0.25 m/s) on a steady speed; the
    // oscillation grows behind it.
    assert!(
        (p.leader_std - 0.25).abs() < 0.05,
        "leader std {}",
        p.leader_std
    );
    assert!(p.std[91] > 2.0 && p.growth > 1.0, "{:?}", &p.std[80..]);
}
