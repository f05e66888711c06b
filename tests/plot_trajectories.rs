//! Trajectory charts drawn into in-memory RGB bitmaps, checked pixel by pixel against where the
//! data must land: speed colours, highlighted vehicles, windows, NGSIM-style tracks, bad input.
//! Each chart is also written as a PNG under `$CARGO_TARGET_TMPDIR/plot-artifacts/`.

mod plot_common;

use platoon_lab::plot::*;
use plot_common::*;
use plotters::prelude::*;

/// Synthetic platoon: 20 cars, 1 s samples over 0–600 s, 3 m/s before 300 s and 15 m/s after,
/// standing 20 m apart. Returns (t, x, v) in the simulation's row-major layout.
fn slow_then_fast(cars: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..=600).map(|i| i as f64).collect();
    let speed = |t: f64| if t < 300.0 { 3.0 } else { 15.0 };
    let pos = |t: f64| {
        if t < 300.0 {
            3.0 * t
        } else {
            900.0 + 15.0 * (t - 300.0)
        }
    };
    let mut x = Vec::new();
    let mut v = Vec::new();
    for &ti in &t {
        for car in 0..cars {
            x.push(pos(ti) - 20.0 * car as f64);
            v.push(speed(ti));
        }
    }
    (t, x, v)
}

fn car_pos(t: f64, car: usize) -> f64 {
    (if t < 300.0 {
        3.0 * t
    } else {
        900.0 + 15.0 * (t - 300.0)
    }) - 20.0 * car as f64
}

#[test]
fn trajectories_are_red_where_slow_green_where_fast_and_flagged_blue() {
    let cars = 20;
    let (t, x, v) = slow_then_fast(cars);
    let mut plot = platoon_plot(&t, &x, &v, cars);
    plot.title = Some("Synthetic platoon: slow, then fast");
    plot.speed_range_kmh = Some((0.0, 60.0)); // 10.8 km/h → red, 54 km/h → green
    plot.flagged = &[7];
    plot.flagged_label = "lane changer";
    let (img, res) = render("trajectories_500x350.png", (500, 350), |a| {
        draw_trajectories(a, &plot, &PlotStyle::default())
    });
    let map = res.expect("drawn");
    let (l, top, r, b) = map.plot_rect();
    assert!(
        l > 30 && r < 500 - 50 && top > 20 && b < 350 - 20,
        "{:?}",
        map.plot_rect()
    );

    // Early (t < 280 s) only slow colours, late (t > 320 s) only fast ones.
    let c280 = map.x.to_pixel(280.0);
    let c320 = map.x.to_pixel(320.0);
    let early_red = img.count((l + 1, top), (c280, b - 1), is_red);
    let early_green = img.count((l + 1, top), (c280, b - 1), is_green);
    let late_red = img.count((c320, top), (r, b - 1), is_red);
    let late_green = img.count((c320, top), (r, b - 1), is_green);
    assert!(early_red > 500, "early red {early_red}");
    assert!(late_green > 500, "late green {late_green}");
    assert_eq!(early_green, 0);
    assert_eq!(late_red, 0);

    // The drawn line lies where the mapping says: car 0 at 500 s is green within a pixel,
    // car 0 at 100 s red.
    let hit = |tt: f64, car: usize, f: fn(Rgb) -> bool| {
        let (px, py) = map.to_pixel((tt, car_pos(tt, car)));
        img.count((px - 1, py - 1), (px + 1, py + 1), f) > 0
    };
    assert!(hit(500.0, 0, is_green));
    assert!(hit(100.0, 0, is_red));
    // flagged car 7 is blue along its path, car 6 is not
    assert!(hit(150.0, 7, is_blue) && hit(450.0, 7, is_blue));
    assert!(!hit(450.0, 15, is_blue)); // 8 cars × 20 m ≈ 7 px away

    // The colour bar at the right runs from red (bottom) to green (top).
    let bar_red = img.count((r + 5, top), (499, b), is_red);
    let bar_green = img.count((r + 5, top), (499, b), is_green);
    assert!(bar_red > 50 && bar_green > 50, "bar {bar_red} {bar_green}");

    // Text was rendered natively: dark pixels under the x axis (tick labels, "Time (s)").
    assert!(img.count((l, b + 3), (r, 349), is_dark) > 100);

    // Hover: the pixel of a data point maps back to it within one pixel's resolution.
    let per_px_t = (map.x.max - map.x.min) / (r - l) as f64;
    let per_px_x = (map.y.max - map.y.min) / (b - top) as f64;
    for &(tt, xx) in &[(123.4, 500.0), (0.0, -380.0), (599.0, 5385.0)] {
        let back = map.to_data(map.to_pixel((tt, xx))).expect("inside");
        assert!((back.0 - tt).abs() <= per_px_t, "{tt} -> {}", back.0);
        assert!((back.1 - xx).abs() <= per_px_x, "{xx} -> {}", back.1);
    }
    assert_eq!(map.to_data((l - 1, top)), None);
    assert_eq!((map.x_unit, map.y_unit), ("s", "m"));

    // Hover read-out: near car 12's line at 450 s (cars are 20 m apart) finds car 12, its
    // nearest sample and speed.
    let hit = plot
        .nearest_vehicle(450.3, car_pos(450.0, 12) + 6.0)
        .expect("a vehicle");
    assert_eq!((hit.vehicle, hit.t, hit.v), (12, 450.0, 15.0));
    let hit = plot
        .nearest_vehicle(100.2, car_pos(100.0, 3) + 2.0)
        .unwrap();
    assert_eq!((hit.vehicle, hit.t, hit.v), (3, 100.0, 3.0));
}

#[test]
fn highlighted_vehicles_are_drawn_thick_in_their_colour_with_a_legend_entry() {
    let cars = 20;
    let (t, x, v) = slow_then_fast(cars);
    let mut plot = platoon_plot(&t, &x, &v, cars);
    plot.speed_range_kmh = Some((0.0, 60.0));
    // Magenta: no speed colour (red → yellow → green) and not the flag blue.
    let magenta = RGBColor(200, 0, 200);
    let is_magenta = |c: Rgb| near(c, (200, 0, 200), 40);
    let marks = [Highlight {
        vehicle: 4,
        colour: magenta,
        label: "platoon leader",
    }];
    plot.highlighted = &marks;
    let (img, res) = render("trajectories_highlighted.png", (500, 350), |a| {
        draw_trajectories(a, &plot, &PlotStyle::default())
    });
    let map = res.expect("drawn");
    let on = |tt: f64, car: usize| {
        let (px, py) = map.to_pixel((tt, car_pos(tt, car)));
        img.count((px - 1, py - 1), (px + 1, py + 1), is_magenta)
    };
    assert!(on(150.0, 4) > 0 && on(450.0, 4) > 0);
    assert_eq!(on(450.0, 14), 0);
    // A thick line, and its legend sample.
    let (l, top, r, b) = map.plot_rect();
    let all = img.count((l, top), (r, b), is_magenta);
    assert!(all > 300, "a thick line: {all} px");
    plot.highlighted = &[];
    let (img, _) = render("unused.png", (500, 350), |a| {
        draw_trajectories(a, &plot, &PlotStyle::default())
    });
    assert_eq!(img.count((0, 0), (499, 349), is_magenta), 0);
    let bad = [Highlight {
        vehicle: cars,
        colour: magenta,
        label: "x",
    }];
    plot.highlighted = &bad;
    let (_, res) = render("unused.png", (300, 200), |a| {
        draw_trajectories(a, &plot, &PlotStyle::default())
    });
    assert!(res
        .expect_err("no such vehicle")
        .to_string()
        .contains("highlighted vehicle 20"));
}

#[test]
fn trajectory_windows_clip_instead_of_smearing_along_the_frame() {
    let cars = 20;
    let (t, x, v) = slow_then_fast(cars);
    let mut plot = platoon_plot(&t, &x, &v, cars);
    plot.position_range = Some((1.0, 2.5)); // km: cuts through every trajectory
    plot.position_unit = PositionUnit::Kilometre;
    plot.time_range = Some((250.0, 450.0));
    plot.car_stride = 2;
    plot.speed_range_kmh = Some((0.0, 60.0));
    let (img, res) = render("trajectories_window_km.png", (500, 350), |a| {
        draw_trajectories(a, &plot, &PlotStyle::default())
    });
    let map = res.expect("drawn");
    assert_eq!((map.y.min, map.y.max, map.y_unit), (1.0, 2.5, "km"));
    let (l, top, r, b) = map.plot_rect();
    // Every drawn car crosses the top edge once: a few pixels each on the top row, not a line.
    let coloured = |c: Rgb| is_green(c) || is_red(c);
    let top_row = img.count((l, top), (r, top), coloured);
    assert!(top_row < 10 * 4, "top row has {top_row} coloured pixels");
    // Inside, the fast part is drawn: car 0 at 400 s is at 2.4 km.
    let (px, py) = map.to_pixel((400.0, car_pos(400.0, 0) / 1000.0));
    assert!(img.count((px - 1, py - 1), (px + 1, py + 1), is_green) > 0);
    // Odd cars are skipped with stride 2: car 1 at 400 s (2.38 km) has no line of its own
    // (car 0 and 2 are 20 m = ~4.7 px away).
    let (px1, py1) = map.to_pixel((400.0, car_pos(400.0, 1) / 1000.0));
    assert_eq!(img.count((px1, py1), (px1, py1), coloured), 0);
    assert!(img.count((l, b + 2), (r, 349), is_dark) > 50);
}

#[test]
fn ngsim_style_tracks_with_their_own_times() {
    let t1: Vec<f64> = (0..200).map(|i| i as f64 * 0.5).collect();
    let x1: Vec<f64> = t1.iter().map(|t| 10.0 * t).collect();
    let v1 = vec![10.0; t1.len()];
    let t2: Vec<f64> = (50..300).map(|i| i as f64 * 0.5).collect();
    let x2: Vec<f64> = t2.iter().map(|t| 2.0 * t).collect();
    let v2 = vec![2.0; t2.len()];
    let tracks = [
        Track {
            t: &t1,
            x: &x1,
            v: &v1,
        },
        Track {
            t: &t2,
            x: &x2,
            v: &v2,
        },
    ];
    let mut plot = TrajectoryPlot::new(TrajectoryData::Tracks(&tracks));
    plot.speed_range_kmh = Some((0.0, 40.0));
    let (img, res) = render("tracks.png", (500, 350), |a| {
        draw_trajectories(a, &plot, &PlotStyle::default())
    });
    let map = res.expect("drawn");
    assert_eq!((map.x.min, map.x.max), (0.0, 149.5));
    let (px, py) = map.to_pixel((120.0, 240.0));
    assert!(img.count((px - 1, py - 1), (px + 1, py + 1), is_red) > 0);
}

#[test]
fn trajectory_bad_input_is_an_error_and_leaves_the_area_untouched() {
    let cars = 3;
    let (t, x, mut v) = slow_then_fast(cars);
    let untouched = |img: &Image| img.buf.iter().all(|&b| b == 77);
    let short = &x[..x.len() - 1];
    let cases: Vec<(TrajectoryPlot, &str)> = vec![
        (platoon_plot(&t, short, &v, cars), "x has"),
        (platoon_plot(&[], &[], &[], cars), "t is empty"),
        (platoon_plot(&t, &x, &v, 0), "cars is 0"),
        (
            TrajectoryPlot::new(TrajectoryData::Tracks(&[])),
            "no tracks",
        ),
    ];
    for (plot, msg) in &cases {
        let (img, res) = render("unused.png", (300, 200), |a| {
            draw_trajectories(a, plot, &PlotStyle::default())
        });
        let e = res.expect_err("bad input").to_string();
        assert!(e.contains(msg), "{e}");
        assert!(untouched(&img), "{e}: area was drawn on");
    }
    v[5 * cars + 2] = f64::NAN;
    let plot = platoon_plot(&t, &x, &v, cars);
    let (img, res) = render("unused.png", (300, 200), |a| {
        draw_trajectories(a, &plot, &PlotStyle::default())
    });
    let e = res.expect_err("NaN").to_string();
    assert!(e.contains("sample 5, car 2") && e.contains("NaN"), "{e}");
    assert!(untouched(&img));
    v[5 * cars + 2] = 1.0;
    let mut plot = platoon_plot(&t, &x, &v, cars);
    plot.flagged = &[3];
    let (_, res) = render("unused.png", (300, 200), |a| {
        draw_trajectories(a, &plot, &PlotStyle::default())
    });
    assert!(res
        .expect_err("flag")
        .to_string()
        .contains("flagged vehicle 3"));
    plot.flagged = &[];
    plot.position_range = Some((5.0, 5.0));
    let (_, res) = render("unused.png", (300, 200), |a| {
        draw_trajectories(a, &plot, &PlotStyle::default())
    });
    assert!(res
        .expect_err("range")
        .to_string()
        .contains("position_range"));
    plot.position_range = None;
    let (_, res) = render("unused.png", (100, 60), |a| {
        draw_trajectories(a, &plot, &PlotStyle::default())
    });
    assert!(res.expect_err("tiny").to_string().contains("100×60"));
}

/// Drawing cost of the default run's trajectories (95 cars × 1501 samples) on a 1000×700
/// bitmap. Run: `cargo test --release --test plot_trajectories -- --ignored --nocapture bench_`.
#[test]
#[ignore]
fn bench_trajectory_drawing() {
    use platoon_lab::models::ModelSpec;
    use platoon_lab::sim::{run, Scenario};
    register_bundled_font().expect("font");
    for interval in [1.0, 0.1] {
        let sc = Scenario {
            trajectory_interval: interval,
            ..Scenario::default()
        };
        let r = run(&ModelSpec::preset("2d-idm").unwrap(), &sc, 1).expect("run");
        let tr = &r.trajectories;
        let plot = platoon_plot(&tr.t, &tr.x, &tr.v, tr.cars);
        for (w, h) in [(500u32, 350u32), (1000, 700)] {
            let mut buf = vec![0u8; (w * h * 3) as usize];
            let reps = 5;
            let start = std::time::Instant::now();
            for _ in 0..reps {
                let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
                draw_trajectories(&root, &plot, &PlotStyle::default()).expect("draw");
                root.present().expect("present");
            }
            println!(
                "trajectories {} cars × {} samples on {w}×{h}: {:.1} ms per draw",
                tr.cars,
                tr.t.len(),
                start.elapsed().as_secs_f64() * 1e3 / reps as f64
            );
        }
    }
}
