//! The speed-field heatmap drawn into an in-memory bitmap: each cell's pixels in the colour of
//! its value on the scale, empty cells blank, the colour bar spanning the values in km/h.

mod plot_common;

use platoon_lab::analysis::field::{speed_field, FieldRequest, Paths, Quantity};
use platoon_lab::budget::Limits;
use platoon_lab::plot::*;
use plot_common::*;

/// 10 cars 20 m apart, 3 m/s before 300 s and 15 m/s after, sampled every second.
fn slow_then_fast() -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..=600).map(f64::from).collect();
    let pos = |t: f64| {
        if t < 300.0 {
            3.0 * t
        } else {
            900.0 + 15.0 * (t - 300.0)
        }
    };
    let mut x = Vec::new();
    for &ti in &t {
        x.extend((0..10).map(|c| pos(ti) - 20.0 * c as f64));
    }
    (t, x)
}

#[test]
fn each_cell_is_drawn_in_its_speed_s_colour_and_empty_cells_are_blank() {
    let (t, x) = slow_then_fast();
    let request = FieldRequest {
        cell: Some((30.0, 200.0)),
        ..FieldRequest::default()
    };
    let f = speed_field(
        Paths::Platoon {
            t: &t,
            x: &x,
            cars: 10,
        },
        &request,
        &Limits::default(),
    )
    .unwrap();
    let (img, res) = render("speed-field.png", (800, 500), |a| {
        let p = FieldPlot {
            title: Some("slow then fast"),
            ..FieldPlot::new(&f, Quantity::Speed)
        };
        draw_field(a, &p, &PlotStyle::default())
    });
    let chart = res.unwrap();
    // The scale spans the cells' speeds in km/h: 3 and 15 m/s.
    assert!((chart.scale.min - 10.8).abs() < 1e-9 && (chart.scale.max - 54.0).abs() < 1e-9);
    let near = |a: Rgb, b: plotters::style::RGBColor| {
        (a.0 as i32 - b.0 as i32).abs() <= 2
            && (a.1 as i32 - b.1 as i32).abs() <= 2
            && (a.2 as i32 - b.2 as i32).abs() <= 2
    };
    let mut checked = (0, 0);
    for (i, row) in f.speed.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            let c = (
                0.5 * (f.t_edges[i] + f.t_edges[i + 1]),
                0.5 * (f.x_edges[j] + f.x_edges[j + 1]) / 1000.0,
            );
            let (px, py) = chart.mapping.to_pixel(c);
            let got = img.px(px, py);
            match v {
                Some(v) => {
                    let want = chart.scale.colour(v * 3.6);
                    assert!(near(got, want), "cell {i},{j}: {got:?} vs {want:?}");
                    checked.0 += 1;
                }
                None => {
                    // Blank, or a grid line of the mesh.
                    assert!(
                        got.0 > 200 && got.1 > 200 && got.2 > 200,
                        "cell {i},{j}: {got:?}"
                    );
                    checked.1 += 1;
                }
            }
        }
    }
    assert!(checked.0 > 20 && checked.1 > 20, "{checked:?}");
    // Slow cells are dark (viridis' violet), fast ones light (yellow).
    let slow = chart.scale.colour(10.8);
    let fast = chart.scale.colour(54.0);
    assert!(u32::from(slow.0) + u32::from(slow.1) < u32::from(fast.0) + u32::from(fast.1));
}

#[test]
fn flow_and_density_are_drawn_in_veh_per_hour_and_per_km_and_bad_fields_are_refused() {
    let (t, x) = slow_then_fast();
    let paths = Paths::Platoon {
        t: &t,
        x: &x,
        cars: 10,
    };
    let f = speed_field(paths, &FieldRequest::default(), &Limits::default()).unwrap();
    let (_, res) = render("density-field.png", (640, 420), |a| {
        draw_field(
            a,
            &FieldPlot::new(&f, Quantity::Density),
            &PlotStyle::default(),
        )
    });
    let chart = res.unwrap();
    let most = f
        .density
        .iter()
        .flatten()
        .flatten()
        .fold(0.0f64, |a, &k| a.max(k));
    assert!(
        (chart.scale.max - 1000.0 * most).abs() < 1e-9,
        "{}",
        chart.scale.max
    );
    let mut bad = f.clone();
    bad.speed[3].pop();
    let (img, res) = render("bad-field.png", (640, 420), |a| {
        draw_field(
            a,
            &FieldPlot::new(&bad, Quantity::Speed),
            &PlotStyle::default(),
        )
    });
    let e = res.unwrap_err().to_string();
    assert!(
        e.contains("speed field plot: the speed values are not"),
        "{e}"
    );
    assert_eq!(img.count((0, 0), (639, 419), |c| c != (77, 77, 77)), 0);
}
