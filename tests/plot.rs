//! The charts drawn into in-memory RGB bitmaps, checked pixel by pixel against where the data
//! must land. Each chart is also written as a PNG under `$CARGO_TARGET_TMPDIR/plot-artifacts/`
//! for a look by eye.

mod plot_common;

use platoon_lab::analysis::ExpCurve;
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

/// A trajectory plot of a whole platoon: `x[s·cars + k]`, `v[s·cars + k]` is car k at `t[s]`.
fn platoon_plot<'a>(t: &'a [f64], x: &'a [f64], v: &'a [f64], cars: usize) -> TrajectoryPlot<'a> {
    TrajectoryPlot::new(TrajectoryData::Platoon { t, x, v, cars })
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

/// The paper's merged fit, computed here independently of the library.
fn paper_fit(k: f64) -> f64 {
    -10.4 * (-k / 94.29f64).exp() + 10.56
}

#[test]
fn std_plot_band_lies_between_its_edges_and_the_reference_follows_the_paper_fit() {
    let n = 95;
    let mean: Vec<f64> = (1..=n).map(|k| 0.6 * paper_fit(k as f64)).collect();
    let sd: Vec<f64> = vec![0.6; n];
    let mut s = StdSeries::new("model A (20 seeds)", &mean);
    s.sd = Some(&sd);
    s.fit = Some(ExpCurve {
        a: -6.24,
        x0: 94.29,
        y0: 6.336,
    });
    let series = [s];
    let mut plot = StdPlot::new(&series);
    plot.title = Some("Std of speed, synthetic");
    let (img, res) = render("std_500x350.png", (500, 350), |a| {
        draw_std_curves(a, &plot, &PlotStyle::default())
    });
    let map = res.expect("drawn");
    assert_eq!(map.x.min, 0.0);
    assert_eq!(map.x.max, 100.0);
    assert!(
        map.y.max >= paper_fit(100.0) && map.y.max <= 12.0,
        "{:?}",
        map.y
    );
    let blue = PALETTE[0];
    let band = |c: Rgb| c.2 as i32 - c.0 as i32 > 15 && c.0 > 150; // pale tint of the blue
    for k in [40.0, 60.0, 80.0] {
        let col = map.x.to_pixel(k);
        // reference: black pixels within 2 px of the paper fit's row
        let row = map.y.to_pixel(paper_fit(k));
        assert!(
            img.count((col, row - 2), (col, row + 2), |c| c.0 < 40
                && c.1 < 40
                && c.2 < 40)
                > 0,
            "reference not at car {k}"
        );
        // mean line in the series colour
        let mrow = map.y.to_pixel(0.6 * paper_fit(k));
        assert!(
            img.count((col, mrow - 1), (col, mrow + 1), |c| near(
                c,
                (blue.0, blue.1, blue.2),
                40
            )) > 0
        );
        // band between mean+sd and mean-sd, away from the mean line and the dashed fit
        let up = map.y.to_pixel(0.6 * paper_fit(k) + 0.6);
        let lo = map.y.to_pixel(0.6 * paper_fit(k) - 0.6);
        let inside = [up + 2, mrow - 5, mrow + 5, lo - 2];
        for y in inside {
            assert!(
                band(img.px(col + 1, y)),
                "car {k} row {y}: {:?} not band",
                img.px(col + 1, y)
            );
        }
        for y in [up - 3, lo + 3] {
            assert!(!band(img.px(col + 1, y)), "car {k} row {y}: band leaks");
        }
    }
    // legend text in the upper left, inside the plot
    let (l, top, r, b) = map.plot_rect();
    assert!(img.count((l + 2, top + 2), ((l + r) / 2, (top + b) / 2), is_dark) > 100);
    // hover
    let back = map.to_data(map.to_pixel((47.0, 3.3))).unwrap();
    assert!((back.0 - 47.0).abs() <= 100.0 / (r - l) as f64);
    assert!((back.1 - 3.3).abs() <= (map.y.max - map.y.min) / (b - top) as f64);
}

#[test]
fn std_overlay_with_shared_fixed_ranges() {
    let n = 95;
    let curves: Vec<Vec<f64>> = (0..4)
        .map(|j| {
            (1..=n)
                .map(|k| (0.4 + 0.2 * j as f64) * paper_fit(k as f64))
                .collect()
        })
        .collect();
    let labels = ["2D-IDM", "SDAM", "KKW", "Insensitive"];
    let series: Vec<StdSeries> = curves
        .iter()
        .zip(labels)
        .map(|(c, l)| StdSeries::new(l, c))
        .collect();
    // shared ranges from two separate panels
    let a = StdPlot::new(&series[..1]).auto_ranges().unwrap();
    let b = StdPlot::new(&series[3..]).auto_ranges().unwrap();
    let shared = union_ranges([a, b]).unwrap();
    assert!(shared.y.1 >= b.y.1 && shared.y.1 >= 1.0 * paper_fit(95.0));
    let mut plot = StdPlot::new(&series);
    plot.markers = false;
    plot.x_range = Some(shared.x);
    plot.y_range = Some((0.0, 14.0));
    plot.title = Some("All panels");
    let (img, res) = render("std_overlay_1000x700.png", (1000, 700), |a| {
        draw_std_curves(a, &plot, &PlotStyle::default())
    });
    let map = res.expect("drawn");
    assert_eq!((map.y.min, map.y.max), (0.0, 14.0));
    for (j, c) in curves.iter().enumerate() {
        let col = map.x.to_pixel(70.0);
        let row = map.y.to_pixel(c[69]);
        let p = PALETTE[j];
        assert!(
            img.count((col, row - 2), (col, row + 2), |q| near(
                q,
                (p.0, p.1, p.2),
                40
            )) > 0,
            "series {j}"
        );
    }
    // four distinct colours in the legend
    let (l, top, r, b) = map.plot_rect();
    for p in &PALETTE[..4] {
        assert!(
            img.count((l, top), ((l + r) / 2, (top + b) / 2), |q| near(
                q,
                (p.0, p.1, p.2),
                20
            )) > 20
        );
    }
}

#[test]
fn std_reference_points_and_bad_input() {
    let field: Vec<f64> = (1..=40).map(|k| paper_fit(k as f64 * 2.0)).collect();
    let cars: Vec<f64> = (1..=40).map(|k| k as f64 * 2.0).collect();
    let mean: Vec<f64> = (1..=95).map(|k| paper_fit(k as f64) * 1.1).collect();
    let series = [StdSeries::new("model", &mean)];
    let mut plot = StdPlot::new(&series);
    plot.reference = StdReference::Points {
        label: "NGSIM US-101",
        cars: Some(&cars),
        std: &field,
    };
    let (img, res) = render("std_field_points.png", (500, 350), |a| {
        draw_std_curves(a, &plot, &PlotStyle::default())
    });
    let map = res.expect("drawn");
    let (px, py) = map.to_pixel((60.0, paper_fit(60.0)));
    assert!(img.count((px - 4, py - 4), (px + 4, py + 4), is_dark) > 3);

    let untouched = |img: &Image| img.buf.iter().all(|&b| b == 77);
    let mut nan = mean.clone();
    nan[10] = f64::NAN;
    let short_sd = vec![0.1; 94];
    let neg_sd = vec![-0.1; 95];
    let bad: Vec<(Vec<StdSeries>, &str)> = vec![
        (vec![], "series is empty"),
        (vec![StdSeries::new("e", &[])], "mean is empty"),
        (vec![StdSeries::new("n", &nan)], "mean[10] is NaN"),
        (
            vec![StdSeries {
                sd: Some(&short_sd),
                ..StdSeries::new("s", &mean)
            }],
            "sd has 94 values but mean has 95",
        ),
        (
            vec![StdSeries {
                sd: Some(&neg_sd),
                ..StdSeries::new("s", &mean)
            }],
            "negative",
        ),
        (
            vec![StdSeries {
                cars: Some(&cars),
                ..StdSeries::new("c", &mean)
            }],
            "cars has 40 values",
        ),
        (
            vec![StdSeries {
                fit: Some(ExpCurve {
                    a: 1.0,
                    x0: 0.0,
                    y0: 1.0,
                }),
                ..StdSeries::new("f", &mean)
            }],
            "x0 ≠ 0",
        ),
    ];
    for (s, msg) in &bad {
        let plot = StdPlot::new(s);
        let (img, res) = render("unused.png", (300, 200), |a| {
            draw_std_curves(a, &plot, &PlotStyle::default())
        });
        let e = res.expect_err(msg).to_string();
        assert!(e.starts_with("std plot: ") && e.contains(msg), "{e}");
        assert!(untouched(&img));
    }
    let mut plot = StdPlot::new(&series);
    plot.y_range = Some((f64::NAN, 1.0));
    let (_, res) = render("unused.png", (300, 200), |a| {
        draw_std_curves(a, &plot, &PlotStyle::default())
    });
    assert!(res.expect_err("nan range").to_string().contains("y_range"));
}

#[test]
fn speed_spacing_plane_shows_a_fixed_point_and_a_loop() {
    // deterministic Newell: one state repeated (Figure 8c)
    let s_fixed = vec![25.0; 1000];
    let v_fixed = vec![10.5; 1000];
    // stochastic: the state wanders round a loop (Figure 8d)
    let t: Vec<f64> = (0..2000).map(|i| i as f64 * 0.1).collect();
    let s_loop: Vec<f64> = t.iter().map(|t| 25.0 + 5.0 * (t / 10.0).cos()).collect();
    let v_loop: Vec<f64> = t.iter().map(|t| 10.0 + 2.0 * (t / 10.0).sin()).collect();
    let series = [
        XySeries {
            label: "Newell, car 10",
            x: &s_fixed,
            y: &v_fixed,
            colour: None,
        },
        XySeries {
            label: "Newell + noise, car 10",
            x: &s_loop,
            y: &v_loop,
            colour: None,
        },
    ];
    let mut plot = XyPlot::new(&series);
    plot.title = Some("Speed–spacing plane");
    let (img, res) = render("speed_spacing_500x350.png", (500, 350), |a| {
        draw_speed_spacing(a, &plot, &PlotStyle::default())
    });
    let map = res.expect("drawn");
    assert_eq!((map.x_unit, map.y_unit), ("m", "km/h"));
    let c0 = PALETTE[0];
    let c1 = PALETTE[1];
    // the fixed point is a visible dot, not a zero-length line
    let (px, py) = map.to_pixel((25.0, 10.5 * 3.6));
    let dot = img.count((px - 3, py - 3), (px + 3, py + 3), |q| {
        near(q, (c0.0, c0.1, c0.2), 30)
    });
    assert!(dot >= 20, "dot has {dot} pixels");
    // the loop passes through (30 m, 36 km/h) and (25 m, 43.2 km/h)
    for (s, v) in [(30.0, 10.0), (25.0, 12.0), (20.0, 10.0)] {
        let (px, py) = map.to_pixel((s, v * 3.6));
        assert!(
            img.count((px - 1, py - 1), (px + 1, py + 1), |q| near(
                q,
                (c1.0, c1.1, c1.2),
                30
            )) > 0,
            "({s}, {v})"
        );
    }
    // and not through its centre
    let (px, py) = map.to_pixel((25.0, 36.0));
    assert_eq!(
        img.count((px - 1, py - 1), (px + 1, py + 1), |q| near(
            q,
            (c1.0, c1.1, c1.2),
            30
        )),
        0
    );
    let back = map.to_data(map.to_pixel((22.2, 40.0))).unwrap();
    let (l, top, r, b) = map.plot_rect();
    assert!((back.0 - 22.2).abs() <= (map.x.max - map.x.min) / (r - l) as f64);
    assert!((back.1 - 40.0).abs() <= (map.y.max - map.y.min) / (b - top) as f64);
}

#[test]
fn speed_time_of_a_follower_and_its_leader() {
    let t: Vec<f64> = (0..3000).map(|i| i as f64 * 0.1).collect();
    let lead: Vec<f64> = t.iter().map(|t| 10.0 + (t / 20.0).sin()).collect();
    let follow: Vec<f64> = t
        .iter()
        .map(|t| 10.0 + 1.3 * ((t - 2.0) / 20.0).sin())
        .collect();
    let series = [
        XySeries {
            label: "car 9 (leader)",
            x: &t,
            y: &lead,
            colour: None,
        },
        XySeries {
            label: "car 10",
            x: &t,
            y: &follow,
            colour: None,
        },
    ];
    let mut plot = XyPlot::new(&series);
    plot.speed_unit = SpeedAxisUnit::MetrePerSecond;
    plot.title = Some("Speed of a follower and its leader");
    let (img, res) = render("speed_time_500x350.png", (500, 350), |a| {
        draw_speed_time(a, &plot, &PlotStyle::default())
    });
    let map = res.expect("drawn");
    assert_eq!((map.x.min, map.x.max), (0.0, t[2999]));
    assert_eq!(map.y_unit, "m/s");
    for (j, (tt, f)) in [
        (100.0, 10.0 + (5.0f64).sin()),
        (100.0, 10.0 + 1.3 * (4.9f64).sin()),
    ]
    .into_iter()
    .enumerate()
    {
        let p = PALETTE[j];
        let (px, py) = map.to_pixel((tt, f));
        assert!(
            img.count((px - 1, py - 1), (px + 1, py + 1), |q| near(
                q,
                (p.0, p.1, p.2),
                30
            )) > 0,
            "series {j}"
        );
    }
    // bad input
    let short = &lead[..10];
    let bad = [XySeries {
        label: "x",
        x: &t,
        y: short,
        colour: None,
    }];
    let (img, res) = render("unused.png", (300, 200), |a| {
        draw_speed_time(a, &XyPlot::new(&bad), &PlotStyle::default())
    });
    let e = res.expect_err("short").to_string();
    assert!(e.contains("speed has 10 values but t has 3000"), "{e}");
    assert!(img.buf.iter().all(|&b| b == 77));
    let mut nan = t.clone();
    nan[3] = f64::NAN;
    let bad = [XySeries {
        label: "x",
        x: &nan,
        y: &lead,
        colour: None,
    }];
    let (_, res) = render("unused.png", (300, 200), |a| {
        draw_speed_spacing(a, &XyPlot::new(&bad), &PlotStyle::default())
    });
    assert!(res
        .expect_err("nan")
        .to_string()
        .contains("spacing[3] is NaN"));
    let (_, res) = render("unused.png", (300, 200), |a| {
        draw_speed_spacing(a, &XyPlot::new(&[]), &PlotStyle::default())
    });
    assert!(res.expect_err("empty").to_string().contains("no series"));
}

/// |H(jω)| of the second-order low-pass ω0²/(s² + 2ζω0 s + ω0²): peak 1/(2ζ√(1−ζ²)) at
/// ω0√(1−2ζ²).
fn second_order(w: f64, w0: f64, z: f64) -> f64 {
    let re = w0 * w0 - w * w;
    let im = 2.0 * z * w0 * w;
    w0 * w0 / (re * re + im * im).sqrt()
}

#[test]
fn gain_plot_marks_the_peak_on_a_log_axis() {
    let (w0, z) = (0.5, 0.3);
    let grid: Vec<(f64, f64)> = (0..400)
        .map(|i| {
            let w = 1e-3 * 10f64.powf(4.0 * i as f64 / 399.0);
            (w, second_order(w, w0, z))
        })
        .collect();
    let stable: Vec<(f64, f64)> = grid
        .iter()
        .map(|&(w, _)| (w, 1.0 / (1.0 + (w / 0.2).powi(2)).sqrt()))
        .collect();
    let peak_w = w0 * (1.0 - 2.0 * z * z).sqrt();
    let peak_h = 1.0 / (2.0 * z * (1.0 - z * z).sqrt());
    let mut stable_series = GainSeries::new("stable model", &stable);
    stable_series.peak = Some((0.0, 1.0));
    let series = [GainSeries::new("unstable model", &grid), stable_series];
    let found = series[0].peak();
    assert!((found.0 / peak_w - 1.0).abs() < 0.025 && (found.1 / peak_h - 1.0).abs() < 1e-3);
    let mut plot = GainPlot::new(&series);
    plot.title = Some("|H(jω)|, Section 3");
    let (img, res) = render("gain_500x350.png", (500, 350), |a| {
        draw_gain(a, &plot, &PlotStyle::default())
    });
    let map = res.expect("drawn");
    assert!(map.x.log && !map.y.log);
    assert_eq!((map.x.min, map.x.max), (1e-3, 10.0));
    assert!(map.y.max > peak_h);
    let c0 = PALETTE[0];
    let (px, py) = map.to_pixel((peak_w, peak_h));
    assert!(
        img.count((px - 2, py - 2), (px + 2, py + 2), |q| near(
            q,
            (c0.0, c0.1, c0.2),
            30
        )) >= 9
    );
    // the curve itself at ω = 0.05 (|H| ≈ 1.008) and ω = 2 (|H| ≈ 0.066)
    for w in [0.05, 2.0] {
        let (px, py) = map.to_pixel((w, second_order(w, w0, z)));
        assert!(
            img.count((px - 1, py - 1), (px + 1, py + 1), |q| near(
                q,
                (c0.0, c0.1, c0.2),
                30
            )) > 0,
            "ω {w}"
        );
    }
    // the dashed |H| = 1 line: grey dashes along its row at high ω, where both curves are low
    let row = map.y.to_pixel(1.0);
    let (c20, c99) = (map.x.to_pixel(3.0), map.x.to_pixel(9.0));
    let grey = img.count((c20, row), (c99, row), |q| near(q, (80, 80, 80), 25));
    assert!(grey > (c99 - c20) as usize / 4, "dashes {grey}");
    // the stable model's ‖H‖∞ = 1 (ω → 0) marker at the left end
    let c1 = PALETTE[1];
    let (l, _, r, _) = map.plot_rect();
    assert!(
        img.count((l, row - 3), (l + 4, row + 3), |q| near(
            q,
            (c1.0, c1.1, c1.2),
            30
        )) >= 6
    );
    // hover on a log axis: within one pixel's factor
    let back = map.to_data(map.to_pixel((0.123, 0.8))).unwrap();
    let factor = (10.0f64 / 1e-3).powf(1.0 / (r - l) as f64);
    assert!((back.0 / 0.123).ln().abs() <= factor.ln(), "{}", back.0);
    // bad input
    let bad = [(0.0, 1.0), (1.0, 1.0)];
    let s = [GainSeries::new("zero ω", &bad)];
    let (img, res) = render("unused.png", (300, 200), |a| {
        draw_gain(a, &GainPlot::new(&s), &PlotStyle::default())
    });
    let e = res.expect_err("ω = 0").to_string();
    assert!(e.contains("point 0") && e.contains("ω > 0"), "{e}");
    assert!(img.buf.iter().all(|&b| b == 77));
    let nan = [(1.0, f64::NAN)];
    let s = [GainSeries::new("nan", &nan)];
    let (_, res) = render("unused.png", (300, 200), |a| {
        draw_gain(a, &GainPlot::new(&s), &PlotStyle::default())
    });
    assert!(res.expect_err("nan").to_string().contains("|H| NaN"));
    let mut p = GainPlot::new(&series);
    p.omega_range = Some((0.0, 1.0));
    let (_, res) = render("unused.png", (300, 200), |a| {
        draw_gain(a, &p, &PlotStyle::default())
    });
    assert!(res.expect_err("range").to_string().contains("min > 0"));
}

/// The paper's figures from real runs of the engine: 2D-IDM trajectories and std curves
/// (Figure 9), SDAM's Figure 8 traces, the IDM's |H(jω)| (Section 3). Checks the plots accept
/// the engine's layouts as they are; the PNGs are for looking at.
#[test]
fn figures_from_engine_runs() {
    use platoon_lab::analysis::{fit_exponential, stability, PAPER_FIT};
    use platoon_lab::models::ModelSpec;
    use platoon_lab::sim::{run, run_ensemble, seeds, Scenario};

    let spec = ModelSpec::preset("2d-idm").expect("preset");
    let scenario = Scenario::default();
    let ens = run_ensemble(&spec, &scenario, &seeds(1, 3)).expect("runs");
    let tr = &ens.first.trajectories;
    let mut plot = platoon_plot(&tr.t, &tr.x, &tr.v, tr.cars);
    plot.title = Some("2D-IDM, 95 cars, leader at 38 km/h");
    plot.position_unit = PositionUnit::Kilometre;
    let started = std::time::Instant::now();
    let (img, res) = render("fig9a_2d_idm_trajectories_1000x700.png", (1000, 700), |a| {
        draw_trajectories(a, &plot, &PlotStyle::default())
    });
    println!(
        "trajectories 95 × {} samples drawn twice in {:?}",
        tr.t.len(),
        started.elapsed()
    );
    let map = res.expect("drawn");
    assert_eq!(map.x.max, *tr.t.last().unwrap());
    // the leader cruises at 38 km/h: its line at 1400 s is in the colour of 38 km/h
    let s = plot.speed_scale_kmh().unwrap();
    let want = speed_colour((38.0 - s.0) / (s.1 - s.0));
    let i = tr.t.iter().position(|&t| t >= 1400.0).unwrap();
    let (px, py) = map.to_pixel((tr.t[i], tr.x[i * tr.cars] / 1000.0));
    assert!(
        img.count((px - 2, py - 2), (px + 2, py + 2), |q| near(
            q,
            (want.0, want.1, want.2),
            40
        )) > 0
    );
    let (_, res) = render("fig9a_2d_idm_trajectories_500x350.png", (500, 350), |a| {
        draw_trajectories(a, &plot, &PlotStyle::default())
    });
    res.expect("small");

    let cars: Vec<f64> = (1..=ens.mean.len()).map(|k| k as f64).collect();
    let fit = fit_exponential(&cars, &ens.mean).ok().map(|f| f.curve());
    let label = format!("2D-IDM, mean of {} seeds", ens.runs.seeds.len());
    let series = [StdSeries {
        sd: Some(&ens.sd),
        fit,
        ..StdSeries::new(&label, &ens.mean)
    }];
    let mut sp = StdPlot::new(&series);
    sp.title = Some("Std of speed, 300–1500 s");
    let (img, res) = render("fig9b_2d_idm_std_500x350.png", (500, 350), |a| {
        draw_std_curves(a, &sp, &PlotStyle::default())
    });
    let map = res.expect("drawn");
    let (px, py) = map.to_pixel((60.0, PAPER_FIT.eval(60.0)));
    assert!(
        img.count((px, py - 2), (px, py + 2), |c| c.0 < 40
            && c.1 < 40
            && c.2 < 40)
            > 0
    );
    let (_, res) = render("fig9b_2d_idm_std_1000x700.png", (1000, 700), |a| {
        draw_std_curves(a, &sp, &PlotStyle::default())
    });
    res.expect("big");

    // Figure 8: SDAM (Newell with noise) and deterministic Newell, car 10 and its leader
    let sc = Scenario {
        trace_cars: vec![9, 10],
        duration: 600.0,
        window: (100.0, 600.0),
        ..Scenario::default()
    };
    for (id, name) in [("newell", "Newell"), ("sdam", "SDAM")] {
        let r = run(&ModelSpec::preset(id).unwrap(), &sc, 3).expect("run");
        let c10 = r.traces.iter().find(|t| t.car == 10).expect("trace 10");
        let keep: Vec<usize> = (0..c10.t.len()).filter(|&i| c10.t[i] >= 100.0).collect();
        let s: Vec<f64> = keep.iter().map(|&i| c10.spacing[i]).collect();
        let v: Vec<f64> = keep.iter().map(|&i| c10.v[i]).collect();
        let t: Vec<f64> = keep.iter().map(|&i| c10.t[i]).collect();
        let va: Vec<f64> = keep.iter().map(|&i| c10.v_ahead[i]).collect();
        let label = format!("{name}, car 10");
        let series = [XySeries {
            label: &label,
            x: &s,
            y: &v,
            colour: None,
        }];
        let mut p = XyPlot::new(&series);
        let title = format!("{name}: speed–spacing plane");
        p.title = Some(&title);
        let (_, res) = render(&format!("fig8_{id}_speed_spacing.png"), (500, 350), |a| {
            draw_speed_spacing(a, &p, &PlotStyle::default())
        });
        res.expect("phase");
        let series = [
            XySeries {
                label: "car 9 (leader)",
                x: &t,
                y: &va,
                colour: None,
            },
            XySeries {
                label: "car 10",
                x: &t,
                y: &v,
                colour: None,
            },
        ];
        let mut p = XyPlot::new(&series);
        let title = format!("{name}: speeds");
        p.title = Some(&title);
        let (_, res) = render(&format!("fig8_{id}_speed_time.png"), (500, 350), |a| {
            draw_speed_time(a, &p, &PlotStyle::default())
        });
        res.expect("speeds");
    }

    // Section 3: IDM (unstable at 38 km/h) and OVM
    let idm = ModelSpec::preset("idm")
        .unwrap()
        .acceleration_model()
        .expect("deterministic");
    let st = stability(&*idm, 38.0 / 3.6).expect("stability");
    let ovm = ModelSpec::preset("ovm")
        .unwrap()
        .acceleration_model()
        .expect("deterministic");
    let st2 = stability(&*ovm, 38.0 / 3.6).expect("stability");
    let series = [
        GainSeries {
            peak: Some((st.omega, st.hinf)),
            ..GainSeries::new("IDM at 38 km/h", &st.grid)
        },
        GainSeries {
            peak: Some((st2.omega, st2.hinf)),
            ..GainSeries::new("OVM at 38 km/h", &st2.grid)
        },
    ];
    let mut gp = GainPlot::new(&series);
    gp.title = Some("|H(jω)| of the linearised models");
    let (img, res) = render("section3_gain_1000x700.png", (1000, 700), |a| {
        draw_gain(a, &gp, &PlotStyle::default())
    });
    let map = res.expect("gain");
    let c0 = PALETTE[0];
    let (px, py) = map.to_pixel((st.omega, st.hinf));
    assert!(
        img.count((px - 2, py - 2), (px + 2, py + 2), |q| near(
            q,
            (c0.0, c0.1, c0.2),
            30
        )) >= 9
    );
}

/// Drawing cost of the default run's trajectories (95 cars × 1501 samples) on a 1000×700
/// bitmap. Run: `cargo test --release --test plot -- --ignored --nocapture bench_`.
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

#[test]
fn unshared_std_axes_fit_the_curves_and_speed_axes_start_at_zero() {
    // Figure 7's FVDM: a 0.1 m/s curve under the 7 m/s field curve. Its own axis fits it (the
    // field curve is 70× its top, more than the 3× it may squeeze the curves by) ...
    let low: Vec<f64> = (0..95).map(|k| 0.1 + 1e-4 * k as f64).collect();
    let series = [StdSeries::new("FVDM", &low)];
    let r = StdPlot::new(&series).auto_ranges().unwrap();
    assert!(r.y.0 == 0.0 && r.y.1 < 0.2, "{r:?}");
    // ... while a curve of the field curve's size keeps it in (top 6.9 m/s at car 95).
    let high: Vec<f64> = (0..95).map(|k| 5.0 * (k as f64 / 94.0).sqrt()).collect();
    let series = [StdSeries::new("2D-IDM", &high)];
    let r = StdPlot::new(&series).auto_ranges().unwrap();
    assert!(r.y.1 >= 6.9, "{r:?}");

    // A follower from standstill: speeds 0..10.5 m/s, padding would reach below 0.
    let t: Vec<f64> = (0..200).map(|i| i as f64).collect();
    let v: Vec<f64> = t.iter().map(|t| (t / 10.0).min(10.5)).collect();
    let series = [XySeries {
        label: "car 2",
        x: &t,
        y: &v,
        colour: None,
    }];
    let plot = XyPlot::new(&series);
    let r = plot.auto_ranges_speed_time().unwrap();
    assert_eq!(r.y.0, 0.0, "{r:?}");
    assert!(r.y.1 >= 10.5 * 3.6, "{r:?}");
    assert_eq!(plot.auto_ranges_speed_spacing().unwrap().y.0, 0.0);
}

#[test]
fn gap_against_time_of_the_traced_followers() {
    // Figure 8 a/b: a follower's gap settles from its standing 2 m to 16 m; the axis reads
    // metres from 0, and the line lands where the gap is.
    let t: Vec<f64> = (0..1500).map(|i| i as f64).collect();
    let gap: Vec<f64> = t
        .iter()
        .map(|t| 2.0 + 14.0 * (t / 100.0).min(1.0))
        .collect();
    let series = [XySeries {
        label: "car 2",
        x: &t,
        y: &gap,
        colour: None,
    }];
    let mut plot = XyPlot::new(&series);
    plot.title = Some("Gap of car 2");
    let r = plot.auto_ranges_gap_time().unwrap();
    assert!(r.y.0 == 0.0 && r.y.1 >= 16.0 && r.y.1 <= 20.0, "{r:?}");
    let (img, res) = render("gap_time_500x350.png", (500, 350), |a| {
        draw_gap_time(a, &plot, &PlotStyle::default())
    });
    let map = res.expect("drawn");
    assert_eq!(map.y_unit, "m");
    let p = PALETTE[0];
    let (px, py) = map.to_pixel((800.0, 16.0));
    assert!(
        img.count((px - 1, py - 2), (px + 1, py + 2), |q| near(
            q,
            (p.0, p.1, p.2),
            30
        )) > 0,
        "the line at 16 m"
    );
    // A collision (a gap down to −1 m) is shown, not cut off at 0.
    let crash: Vec<f64> = gap.iter().map(|g| g - 3.0).collect();
    let series = [XySeries {
        label: "car 2",
        x: &t,
        y: &crash,
        colour: None,
    }];
    assert!(XyPlot::new(&series).auto_ranges_gap_time().unwrap().y.0 <= -1.0);
}
