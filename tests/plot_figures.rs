//! The paper's figures drawn from real runs of the engine (PNGs under
//! `$CARGO_TARGET_TMPDIR/plot-artifacts/` for a look by eye).

mod plot_common;

use platoon_lab::plot::*;
use plot_common::*;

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
