//! Std-curve charts (the paper's Figures 3, 4 and 7 kind): the band between its edges, the
//! reference following the paper's merged fit, shared and unshared axes, bad input; checked
//! pixel by pixel in in-memory bitmaps (PNGs under `$CARGO_TARGET_TMPDIR/plot-artifacts/`).

mod plot_common;

use platoon_lab::analysis::ExpCurve;
use platoon_lab::plot::*;
use plot_common::*;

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
