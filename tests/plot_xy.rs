//! The follower charts: speed against spacing (a fixed point and a loop), speed and gap against
//! time (a follower and its leader), and the gain |H(jω)| on a log axis; checked pixel by pixel
//! in in-memory bitmaps (PNGs under `$CARGO_TARGET_TMPDIR/plot-artifacts/`).

mod plot_common;

use platoon_lab::plot::*;
use plot_common::*;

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
