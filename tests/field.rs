//! The speed field (Edie 1963) against an independent computation from the trajectories at the
//! model's step, a platoon at one constant speed, q = k·v in every cell, and its refusals.

use platoon_lab::analysis::field::{speed_field, FieldRequest, Paths, SpeedField, Track};
use platoon_lab::budget::Limits;
use platoon_lab::field::{lane_field, simulated_field, FieldSource};
use platoon_lab::models::ModelSpec;
use platoon_lab::ngsim::{parse_bytes, ParseOptions};
use platoon_lab::sim::{paper, run, Scenario};

/// Total time and distance of each cell, computed independently of the core's edge cutting:
/// for every segment and every cell of its bounding box, the time interval in which the
/// segment is inside the cell is the intersection of the cell's time interval with the
/// times at which x(t) = xa + v·(t − ta) lies between the cell's space edges.
fn by_intersection(
    segments: &[(f64, f64, f64, f64)],
    te: &[f64],
    xe: &[f64],
) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let (nt, nx) = (te.len() - 1, xe.len() - 1);
    let mut time = vec![vec![0.0; nx]; nt];
    let mut dist = vec![vec![0.0; nx]; nt];
    // The cells whose interval overlaps [lo, hi].
    let span = |e: &[f64], lo: f64, hi: f64| {
        let first = e.partition_point(|&v| v <= lo).saturating_sub(1);
        let last = e.partition_point(|&v| v < hi).min(e.len() - 1);
        first..last.max(first + 1).min(e.len() - 1)
    };
    for &(ta, xa, tb, xb) in segments {
        let v = (xb - xa) / (tb - ta);
        for i in span(te, ta, tb) {
            let (t0, t1) = (ta.max(te[i]), tb.min(te[i + 1]));
            if t1 <= t0 {
                continue;
            }
            for j in span(xe, xa.min(xb), xa.max(xb)) {
                let (lo, hi) = if v > 0.0 {
                    (ta + (xe[j] - xa) / v, ta + (xe[j + 1] - xa) / v)
                } else if v < 0.0 {
                    (ta + (xe[j + 1] - xa) / v, ta + (xe[j] - xa) / v)
                } else if xe[j] <= xa && (xa < xe[j + 1] || j == nx - 1) {
                    (f64::NEG_INFINITY, f64::INFINITY)
                } else {
                    continue;
                };
                let len = t1.min(hi) - t0.max(lo);
                if len > 0.0 {
                    time[i][j] += len;
                    dist[i][j] += v * len;
                }
            }
        }
    }
    (time, dist)
}

/// The cell's area |A|.
fn area(f: &SpeedField, i: usize, j: usize) -> f64 {
    (f.t_edges[i + 1] - f.t_edges[i]) * (f.x_edges[j + 1] - f.x_edges[j])
}

/// The stochastic 2D-IDM with Figure 7's leader noise: 20 cars, 300 s.
fn stochastic() -> (ModelSpec, Scenario) {
    let scenario = Scenario {
        n_vehicles: 20,
        duration: 300.0,
        window: (60.0, 300.0),
        perturbation: paper::figure7_noise(),
        trajectory_interval: 0.0,
        ..Scenario::default()
    };
    (ModelSpec::preset("2d-idm").unwrap(), scenario)
}

#[test]
fn a_stochastic_run_s_field_is_the_exact_clip_of_its_paths_at_the_model_s_step() {
    let (spec, scenario) = stochastic();
    // Cells that do not divide the window, a window and space range cutting the paths.
    let request = FieldRequest {
        cell: Some((7.3, 41.9)),
        window: Some((13.7, 287.3)),
        space: Some((-55.5, 2400.3)),
    };
    let r = simulated_field(&spec, &scenario, 7, None, &request).unwrap();
    let f = &r.field;
    assert!(matches!(r.source, FieldSource::Simulated { interval, .. } if interval == spec.dt()));
    assert_eq!(f.t_edges[0], 13.7);
    assert_eq!(*f.t_edges.last().unwrap(), 287.3);
    assert_eq!(f.t_edges.len() - 1, 38, "⌈273.6 / 7.3⌉ time cells");
    assert_eq!(f.x_edges.len() - 1, 59, "⌈2455.8 / 41.9⌉ space cells");
    // The same run's record at the model's step, from the engine directly.
    let rec = run(
        &spec,
        &Scenario {
            trajectory_interval: spec.dt(),
            ..scenario.clone()
        },
        7,
    )
    .unwrap()
    .trajectories;
    assert_eq!(rec.samples(), 3001);
    let mut segments = Vec::new();
    for k in 1..rec.samples() {
        for c in 0..rec.cars {
            let (xa, xb) = (rec.x[(k - 1) * rec.cars + c], rec.x[k * rec.cars + c]);
            segments.push((rec.t[k - 1], xa, rec.t[k], xb));
        }
    }
    let (time, dist) = by_intersection(&segments, &f.t_edges, &f.x_edges);
    let mut occupied = 0;
    for i in 0..time.len() {
        for j in 0..time[i].len() {
            let a = area(f, i, j);
            let t = f.density[i][j].map_or(0.0, |k| k * a);
            let d = f.flow[i][j].map_or(0.0, |q| q * a);
            assert!(
                (t - time[i][j]).abs() <= 1e-9,
                "cell {i},{j}: time {t} vs {}",
                time[i][j]
            );
            assert!(
                (d - dist[i][j]).abs() <= 1e-9 * dist[i][j].abs().max(1.0),
                "cell {i},{j}"
            );
            if time[i][j] > 1e-6 {
                let v = f.speed[i][j].unwrap();
                let want = dist[i][j] / time[i][j];
                assert!((v - want).abs() <= 1e-9, "cell {i},{j}: {v} vs {want} m/s");
                occupied += 1;
            }
        }
    }
    assert_eq!(
        f.occupied, occupied,
        "no cell holds only a rounding residue"
    );
    assert!(occupied > 400, "{occupied} cells");
    // The noise makes the speed vary from cell to cell.
    let speeds: Vec<f64> = f.speed.iter().flatten().flatten().copied().collect();
    let (lo, hi) = speeds
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(hi - lo > 1.0, "speeds {lo}..{hi}");
}

#[test]
fn flow_is_density_times_speed_in_every_cell() {
    let (spec, scenario) = stochastic();
    let r = simulated_field(&spec, &scenario, 3, None, &FieldRequest::default()).unwrap();
    let f = &r.field;
    let mut n = 0;
    for i in 0..f.speed.len() {
        for j in 0..f.speed[i].len() {
            match (f.speed[i][j], f.flow[i][j], f.density[i][j]) {
                (Some(v), Some(q), Some(k)) => {
                    assert!((q - k * v).abs() <= 1e-12 * q.abs().max(1e-300), "{i},{j}");
                    assert!(k > 0.0 && v >= 0.0);
                    n += 1;
                }
                (None, None, None) => {}
                other => panic!("cell {i},{j} is partly empty: {other:?}"),
            }
        }
    }
    assert_eq!(n, f.occupied);
    // The default grid: 10 s × 100 m cells over the whole run, space edges multiples of 100 m.
    assert_eq!(f.cell, (10.0, 100.0));
    assert_eq!(f.t_edges.len(), 31);
    assert_eq!((f.t_edges[0], f.t_edges[30]), (0.0, 300.0));
    assert!(f.x_edges.iter().all(|x| (x / 100.0).fract() == 0.0));
    // Empty cells exist (ahead of the leader early on) and are None in all three quantities.
    let last = f.x_edges.len() - 2;
    assert_eq!(f.speed[0][last], None);
    assert_eq!(f.flow[0][last], None);
    assert_eq!(f.density[0][last], None);
}

/// A platoon of `cars` at `v` m/s, sampled every `dt` s for `samples` samples, `gap` m apart.
fn constant_platoon(
    cars: usize,
    v: f64,
    dt: f64,
    samples: usize,
    gap: f64,
) -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..samples).map(|k| k as f64 * dt).collect();
    let mut x = Vec::with_capacity(samples * cars);
    for &tk in &t {
        x.extend((0..cars).map(|c| -(c as f64) * gap + v * tk));
    }
    (t, x)
}

#[test]
fn a_platoon_at_one_constant_speed_has_that_speed_in_every_occupied_cell() {
    for (v, dt, gap, cell) in [
        // Dyadic numbers: every value exact, the speed exactly v.
        (12.5, 0.125, 20.0, (8.0, 64.0)),
        (13.7, 0.1, 23.3, (10.0, 100.0)),
        (13.7, 0.1, 23.3, (3.7, 17.1)),
    ] {
        let (t, x) = constant_platoon(12, v, dt, 2401, gap);
        let paths = Paths::Platoon {
            t: &t,
            x: &x,
            cars: 12,
        };
        let request = FieldRequest {
            cell: Some(cell),
            ..FieldRequest::default()
        };
        let f = speed_field(paths, &request, &Limits::default()).unwrap();
        let mut n = 0;
        for row in &f.speed {
            for s in row.iter().flatten() {
                assert!((s - v).abs() <= 1e-12 * v, "{s} vs {v} m/s, cell {cell:?}");
                n += 1;
            }
        }
        assert_eq!(n, f.occupied);
        assert!(n > 100, "{n}");
        // The default window and space hold every path whole: 12 cars × 300 s in all.
        let mut total = 0.0;
        for i in 0..f.density.len() {
            for j in 0..f.density[i].len() {
                total += f.density[i][j].map_or(0.0, |k| k * area(&f, i, j));
            }
        }
        let want = 12.0 * 2400.0 * dt;
        assert!((total - want).abs() <= 1e-9 * want, "{total} vs {want} s");
    }
}

#[test]
fn refusals_name_the_field_and_the_limit() {
    let (spec, scenario) = stochastic();
    let refused =
        |request: FieldRequest| simulated_field(&spec, &scenario, 1, None, &request).unwrap_err();
    for cell in [
        (0.0, 100.0),
        (10.0, -1.0),
        (f64::NAN, 100.0),
        (10.0, f64::INFINITY),
    ] {
        let e = refused(FieldRequest {
            cell: Some(cell),
            ..FieldRequest::default()
        });
        assert_eq!(e.parameter, "cell", "{e}");
        assert!(e.message.contains("finite numbers above 0"), "{e}");
    }
    let e = refused(FieldRequest {
        cell: Some((0.01, 0.1)),
        ..FieldRequest::default()
    });
    assert_eq!(e.parameter, "cell");
    assert!(
        e.message
            .contains("is more than the limit of 1000000 speed-field cells")
            && e.message.contains("--limit field-cells=N"),
        "{e}"
    );
    // Time cells alone past the limit are refused before the run, space cells after it.
    let e = refused(FieldRequest {
        cell: Some((1e-5, 100.0)),
        ..FieldRequest::default()
    });
    assert!(
        e.message
            .starts_with("30000000 speed-field cells (30000000 time cells"),
        "{e}"
    );
    for (window, words) in [
        ((200.0, 100.0), "the start before the end"),
        ((100.0, f64::NAN), "the start before the end"),
        ((-5.0, 100.0), "inside the run 0:300 s"),
        ((100.0, 301.0), "inside the run 0:300 s"),
    ] {
        let e = refused(FieldRequest {
            window: Some(window),
            ..FieldRequest::default()
        });
        assert_eq!(e.parameter, "window", "{e}");
        assert!(e.message.contains(words), "{e}");
    }
    let e = refused(FieldRequest {
        space: Some((1e6, 2e6)),
        ..FieldRequest::default()
    });
    assert_eq!(e.parameter, "space");
    assert!(e.message.contains("every cell would be empty"), "{e}");
    let e = simulated_field(&spec, &scenario, 1, Some(0.15), &FieldRequest::default()).unwrap_err();
    assert_eq!(e.parameter, "interval");
    assert!(
        e.message.contains("not a multiple of the model's step"),
        "{e}"
    );
    // Bad paths are named by their sample.
    let tracks = [Track {
        t: vec![0.0, 1.0, 1.0],
        x: vec![0.0, 1.0, 2.0],
    }];
    let e = speed_field(
        Paths::Tracks(&tracks),
        &FieldRequest::default(),
        &Limits::default(),
    )
    .unwrap_err();
    assert!(
        e.message
            .contains("path 0 sample 2: time 1 s is not after 1 s"),
        "{e}"
    );
}

#[test]
fn an_ngsim_lane_s_field_holds_the_time_its_vehicles_spend_on_the_lane() {
    // The page's NGSIM sample: a simulated platoon written as an NGSIM file (10 Hz).
    let sample = platoon_lab::sim::ngsim_sample(&ModelSpec::preset("2d-idm").unwrap(), 1).unwrap();
    let ds = parse_bytes(&sample.text, ParseOptions::default()).unwrap();
    let lane = ds.rows.lane[0];
    let r = lane_field(&ds, 0, lane, &FieldRequest::default()).unwrap();
    let f = &r.field;
    let FieldSource::Ngsim {
        paths, vehicles, ..
    } = r.source
    else {
        panic!("{:?}", r.source)
    };
    assert!(
        paths >= 10 && vehicles >= 10,
        "{paths} paths, {vehicles} vehicles"
    );
    // The default grid holds every path whole: the total time is each stay's duration.
    let d = platoon_lab::ngsim::LaneDiagram::new(&ds, 0, lane, &Default::default()).unwrap();
    let want: f64 = d
        .trajectories
        .iter()
        .filter(|tr| tr.end - tr.start >= 2)
        .map(|tr| f64::from(d.t[tr.end - 1]) - f64::from(d.t[tr.start]))
        .sum();
    let mut total = 0.0;
    for i in 0..f.density.len() {
        for j in 0..f.density[i].len() {
            total += f.density[i][j].map_or(0.0, |k| k * area(f, i, j));
        }
    }
    assert!((total - want).abs() <= 1e-9 * want, "{total} vs {want} s");
    // An unknown lane is refused by name.
    let e = lane_field(&ds, 0, 99, &FieldRequest::default());
    assert!(e.is_err());
}
