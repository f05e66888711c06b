//! The calibration charts drawn into RGB bitmaps and checked pixel by pixel: the
//! parameter map and its colour bar, the 1D sweep, the convergence plot and the parameter
//! traces. PNGs under `$CARGO_TARGET_TMPDIR/plot-artifacts/` for a look by eye.

mod plot_common;

use platoon_lab::plot::*;
use plot_common::*;

fn rgb(c: plotters::style::RGBColor) -> Rgb {
    (c.0, c.1, c.2)
}

/// A 6 × 4 map of f(x, y) = 0.1 + (x − 0.6)² + 0.5 (y − 1.5)² over T1 ∈ 0.1..1.1 s,
/// T2 ∈ 0.5..2.0 s: its minimum 0.1 at (0.6, 1.5).
fn bowl() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let xs: Vec<f64> = (0..6).map(|i| 0.1 + 0.2 * i as f64).collect();
    let ys: Vec<f64> = (0..4).map(|j| 0.5 + 0.5 * j as f64).collect();
    let mut v = Vec::new();
    for y in &ys {
        for x in &xs {
            v.push(0.1 + (x - 0.6).powi(2) + 0.5 * (y - 1.5).powi(2));
        }
    }
    (xs, ys, v)
}

#[test]
fn map_cells_take_the_colour_bar_colour_of_their_value_and_hover_finds_the_cell() {
    let (xs, ys, mut v) = bowl();
    let n = v.len();
    v[7] = f64::NAN; // (ix 1, iy 1): no value
    let mut pending = vec![false; n];
    pending[23] = true; // the last cell is not computed yet
    let mut collided = vec![false; n];
    collided[0] = true;
    let x = GridAxis {
        name: "T1",
        unit: "s",
        values: &xs,
    };
    let y = GridAxis {
        name: "T2",
        unit: "s",
        values: &ys,
    };
    let mut p = HeatmapPlot::new(x, y, &v);
    p.title = Some("2D-IDM: RMSE over T1, T2");
    p.pending = Some(&pending);
    p.collided = Some(&collided);
    p.preset = Some((0.5, 1.9));
    p.calibrated = Some((0.62, 1.41));
    let (img, res) = render("map_bowl.png", (640, 440), |a| {
        draw_heatmap(a, &p, &PlotStyle::default())
    });
    let chart = res.expect("drawn");
    // the scale spans the computed finite cells: the least is 0.1 + 0.01 + 0 at (0.5/0.7, 1.5)
    let finite: Vec<f64> = (0..n)
        .filter(|&i| !pending[i] && v[i].is_finite())
        .map(|i| v[i])
        .collect();
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert_eq!((chart.scale.min, chart.scale.max), (lo, hi));
    assert!(!chart.scale.log, "a factor {} is not > 20: linear", hi / lo);
    let (bl, _, br, _) = chart.bar.plot_rect();
    let bar_col = (bl + br) / 2;
    for i in 0..n {
        let (ix, iy) = (i % 6, i / 6);
        // a point a quarter into the cell, clear of the markers and the cross at the centre
        let (cx, cy) = chart.mapping.to_pixel((xs[ix] - 0.05, ys[iy] + 0.125));
        let got = img.px(cx, cy);
        if pending[i] {
            assert_eq!(got, (255, 255, 255), "pending cell {i} is left empty");
            continue;
        }
        if v[i].is_nan() {
            assert_eq!(got, rgb(NO_VALUE_COLOUR), "cell {i} without value is grey");
            continue;
        }
        assert_eq!(got, rgb(chart.scale.colour(v[i])), "cell {i} ({})", v[i]);
        // the bar's row at that value has the same colour, within one pixel row's change of
        // colour (the bar is ~300 rows for a scale whose colours change by < 255 per channel)
        let row = chart.bar.y.to_pixel(v[i]);
        assert!(
            near(img.px(bar_col, row), got, 4),
            "bar at {} vs cell {i}",
            v[i]
        );
        // hover: the pixel maps back to this cell
        let at = chart.mapping.to_data((cx, cy)).expect("inside");
        assert_eq!(chart.grid.cell(at), Some((ix, iy)));
    }
    // lowest value at the bottom of the bar, highest at the top, in viridis' violet and yellow
    let (_, bt, _, bb) = chart.bar.plot_rect();
    let bottom = img.px(bar_col, bb);
    let top = img.px(bar_col, bt);
    assert!(
        bottom.2 > bottom.1 && bottom.0 < 100,
        "violet bottom {bottom:?}"
    );
    assert!(
        top.0 > 200 && top.1 > 200 && top.2 < 90,
        "yellow top {top:?}"
    );
    // the collided cell (0, 0) carries a red cross at its centre
    let (cx, cy) = chart.mapping.to_pixel((xs[0], ys[0]));
    assert!(
        img.count((cx - 6, cy - 6), (cx + 6, cy + 6), is_red) > 10,
        "cross in cell 0"
    );
    assert_eq!(
        img.count((cx - 60, cy - 60), (cx + 60, cy + 60), is_red),
        img.count((cx - 15, cy - 15), (cx + 15, cy + 15), is_red),
        "no red outside the cross"
    );
    // preset: white disc with a black ring; calibrated: white star centre
    let (px, py) = chart.mapping.to_pixel((0.5, 1.9));
    assert_eq!(img.px(px, py), (255, 255, 255));
    assert!(
        img.count((px - 9, py - 9), (px + 9, py + 9), is_dark) > 12,
        "preset ring"
    );
    let (sx, sy) = chart.mapping.to_pixel((0.62, 1.41));
    assert_eq!(img.px(sx, sy), (255, 255, 255));
    // text: the bar's labels and "RMSE (m/s)" at its right, the legend row under the axes
    let (w, h) = (img.w as i32, img.h as i32);
    assert!(
        img.count((br + 2, bt), (w - 1, bb), is_dark) > 200,
        "bar labels"
    );
    let (_, _, _, plot_bottom) = chart.mapping.plot_rect();
    assert!(
        img.count((0, plot_bottom + 45), (w - 1, h - 1), is_dark) > 150,
        "legend row"
    );
    assert_eq!(chart.grid.cell((0.0, 1.0)), Some((0, 1)));
    assert_eq!(chart.grid.cell((1.25, 1.0)), None);
}

#[test]
fn a_wide_range_of_values_gets_a_log_colour_scale() {
    let xs = [1.0, 2.0, 3.0];
    let ys = [10.0, 20.0, 30.0];
    let v: Vec<f64> = (0..9).map(|i| 0.05 * 2f64.powi(i)).collect(); // 0.05 .. 12.8
    let p = HeatmapPlot::new(
        GridAxis {
            name: "a_max",
            unit: "m/s²",
            values: &xs,
        },
        GridAxis {
            name: "d0",
            unit: "m",
            values: &ys,
        },
        &v,
    );
    let (img, res) = render("map_log.png", (500, 350), |a| {
        draw_heatmap(a, &p, &PlotStyle::default())
    });
    let chart = res.expect("drawn");
    assert!(chart.scale.log);
    // on a log scale equal ratios are equal steps: the middle cell is half way up the bar
    assert!((chart.scale.fraction(v[4]) - 0.5).abs() < 1e-12);
    let (bl, bt, br, bb) = chart.bar.plot_rect();
    let mid = img.px((bl + br) / 2, (bt + bb) / 2);
    let (cx, cy) = chart.mapping.to_pixel((2.0, 20.0));
    assert!(
        near(img.px(cx, cy), mid, 4),
        "{:?} vs {mid:?}",
        img.px(cx, cy)
    );
}

#[test]
fn map_bad_input_is_refused_before_drawing() {
    let xs = [1.0, 2.0, 2.0];
    let ys = [1.0];
    let v = [1.0, 2.0, 3.0];
    let p = HeatmapPlot::new(
        GridAxis {
            name: "T1",
            unit: "s",
            values: &xs,
        },
        GridAxis {
            name: "T2",
            unit: "s",
            values: &ys,
        },
        &v,
    );
    let (img, res) = render("map_bad.png", (400, 300), |a| {
        draw_heatmap(a, &p, &PlotStyle::default())
    });
    let err = res.unwrap_err().to_string();
    assert!(err.contains("T1") && err.contains("must increase"), "{err}");
    assert_eq!(
        img.count((0, 0), (399, 299), |c| c != (77, 77, 77)),
        0,
        "untouched"
    );
    let xs = [1.0, 2.0];
    let p = HeatmapPlot::new(
        GridAxis {
            name: "T1",
            unit: "s",
            values: &xs,
        },
        GridAxis {
            name: "T2",
            unit: "s",
            values: &ys,
        },
        &v,
    );
    let (_, res) = render("map_bad.png", (400, 300), |a| {
        draw_heatmap(a, &p, &PlotStyle::default())
    });
    assert!(res
        .unwrap_err()
        .to_string()
        .contains("values has 3 values but the grid has 2"));
}

#[test]
fn sweep_line_band_markers_and_collisions() {
    let xs: Vec<f64> = (0..9).map(|i| 0.005 + 0.005 * i as f64).collect(); // p 0.005..0.045
    let v: Vec<f64> = xs
        .iter()
        .map(|p| 0.2 + 400.0 * (p - 0.02) * (p - 0.02))
        .collect();
    let sd = vec![0.05; 9];
    let mut collided = vec![false; 9];
    collided[8] = true;
    let mut p = SweepPlot::new(
        GridAxis {
            name: "p",
            unit: "",
            values: &xs,
        },
        &v,
    );
    p.title = Some("2D-IDM: RMSE against p");
    p.sd = Some(&sd);
    p.collided = Some(&collided);
    p.preset = Some(0.015);
    p.calibrated = Some(0.02);
    let (img, res) = render("sweep_p.png", (600, 400), |a| {
        draw_sweep(a, &p, &PlotStyle::default())
    });
    let (map, grid) = res.expect("drawn");
    let line = rgb(PALETTE[0]);
    for i in 0..8 {
        // (value 8 collided: its dot is under the red cross, checked below)
        let (px, py) = map.to_pixel((xs[i], v[i]));
        assert!(
            img.count((px - 2, py - 2), (px + 2, py + 2), |c| c == line) >= 5,
            "dot {i}"
        );
        // the band: the line's colour, light, a bit above the line (0.05 m/s = several px)
        let (_, band) = map.to_pixel((xs[i], v[i] + 0.03));
        let c = img.px(px + 4, band);
        assert!(c.2 > c.0 && c.0 > 150, "band at {i}: {c:?}");
        assert_eq!(grid.cell(map.to_data((px, py)).unwrap()), Some((i, 0)));
    }
    let (px, py) = map.to_pixel((xs[8], v[8]));
    assert!(
        img.count((px - 8, py - 8), (px + 8, py + 8), is_red) > 8,
        "collision cross"
    );
    // preset: a dashed black vertical line; calibrated: a solid orange one
    let (l, t, _, b) = map.plot_rect();
    let _ = l;
    let pc = map.x.to_pixel(0.015);
    let dark = img.count((pc, t), (pc, b), is_dark);
    assert!(
        dark > (b - t) as usize / 4 && dark < (b - t) as usize * 9 / 10,
        "dashed: {dark}"
    );
    let cc = map.x.to_pixel(0.02);
    let orange = rgb(PALETTE[1]);
    assert!(img.count((cc - 1, t), (cc + 1, b), |c| c == orange) > (b - t) as usize / 2);
}

#[test]
fn convergence_best_steps_down_over_the_generation_bars() {
    // 8 generations of 10: the best falls 2.0 → 0.09, the spread shrinks
    let best: Vec<(f64, f64)> = (1..=8)
        .map(|g| (10.0 * g as f64, 2.0 * 0.64f64.powi(g - 1).max(0.045)))
        .collect();
    let gens: Vec<GenerationSpread> = best
        .iter()
        .map(|&(e, b)| GenerationSpread {
            evaluations: e,
            min: b,
            max: b * 4.0,
        })
        .collect();
    let mut p = ConvergencePlot::new(&best, &gens);
    p.title = Some("Calibration: RMSE");
    p.x_range = Some((0.0, 100.0));
    let (img, res) = render("convergence.png", (600, 400), |a| {
        draw_convergence(a, &p, &PlotStyle::default())
    });
    let map = res.expect("drawn");
    let ratio = best[0].1 / best[7].1;
    assert!(
        ratio > 10.0 && map.y.log,
        "a factor {ratio} puts the axis on a log scale"
    );
    let dot = rgb(PALETTE[1]);
    for &(e, b) in &best {
        let (px, py) = map.to_pixel((e, b));
        assert!(
            img.count((px - 2, py - 2), (px + 2, py + 2), |c| c == dot) >= 5,
            "best at {e}"
        );
        // the generation bar: light blue above the best, up to 4× it
        let (_, up) = map.to_pixel((e, b * 2.0));
        let c = img.px(px, up);
        assert!(c.2 > c.0 && c.2 > 180, "bar at {e}: {c:?}");
    }
    // the step: between generations the line stays at the previous best
    let (px, py) = map.to_pixel((45.0, best[3].1));
    assert!(img.count((px, py - 1), (px, py + 1), |c| c == dot) >= 1);
    let back = map.to_data(map.to_pixel((33.0, 0.5))).unwrap();
    assert!(
        (back.0 - 33.0).abs() < 0.5 && (back.1 / 0.5).ln().abs() < 0.02,
        "{back:?}"
    );
}

#[test]
fn traces_show_each_parameter_between_its_bounds() {
    let evals = [10.0, 20.0, 30.0, 40.0];
    let t1 = [0.2, 0.4, 0.55, 0.55]; // bounds 0.1..1.0 → 11 %, 33 %, 50 %, 50 %
    let p_ = [0.01, 0.02, 0.03, 0.035]; // bounds 0..0.04 → 25 %, 50 %, 75 %, 87.5 %
    let params = [
        ParamTrace {
            name: "T1",
            unit: "s",
            bounds: (0.1, 1.0),
            values: &t1,
        },
        ParamTrace {
            name: "p",
            unit: "",
            bounds: (0.0, 0.04),
            values: &p_,
        },
    ];
    let plot = TracesPlot {
        title: Some("Best parameters"),
        evaluations: &evals,
        params: &params,
        x_range: None,
    };
    let (img, res) = render("traces.png", (600, 400), |a| {
        draw_traces(a, &plot, &PlotStyle::default())
    });
    let map = res.expect("drawn");
    for (k, tr) in params.iter().enumerate() {
        let c = rgb(PALETTE[k]);
        for (j, &e) in evals.iter().enumerate() {
            let pct = 100.0 * (tr.values[j] - tr.bounds.0) / (tr.bounds.1 - tr.bounds.0);
            let (px, py) = map.to_pixel((e, pct));
            assert!(
                img.count((px - 2, py - 2), (px + 2, py + 2), |q| q == c) >= 4,
                "{} at {e}",
                tr.name
            );
        }
    }
    let bad = TracesPlot {
        title: None,
        evaluations: &evals[..3],
        params: &params,
        x_range: None,
    };
    let (_, res) = render("traces_bad.png", (600, 400), |a| {
        draw_traces(a, &bad, &PlotStyle::default())
    });
    assert!(res
        .unwrap_err()
        .to_string()
        .contains("'T1' has 4 values but there are 3 generations"));
}
