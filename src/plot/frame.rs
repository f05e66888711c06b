//! The chart frame every plot draws in: background and title, margins and label areas sized
//! for the font, the axes with their tick labels, grid and descriptions, and the legend.

use plotters::chart::ChartContext;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::common::{LegendCorner, Metrics, PlotError, PlotStyle};
use super::mapping::{nice_step, ChartMapping};

/// Tick label formatter with as many decimals as a 1-2-5 step over `span` needs.
pub(crate) fn tick_format(span: f64) -> impl Fn(&f64) -> String {
    let step = nice_step(span.abs().max(1e-300)) / 2.0;
    let decimals = (-step.log10().floor()).clamp(0.0, 8.0) as usize;
    move |v: &f64| {
        let s = format!("{:.*}", decimals, v);
        if s.trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            format!("{:.*}", decimals, 0.0)
        } else {
            s
        }
    }
}

/// Tick labels of a log axis: 0.01, 0.1, 1, 10.
pub(crate) fn log_tick_format(v: &f64) -> String {
    if *v >= 1.0 {
        format!("{v:.0}")
    } else {
        let d = (-v.log10()).ceil().clamp(0.0, 12.0) as usize;
        format!("{:.*}", d, v)
    }
}

/// The frame every chart uses: background, optional title, margins and label areas sized for the
/// font. Returns the area for `ChartBuilder` and the metrics.
pub(crate) fn frame<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: Option<&str>,
    style: &PlotStyle,
    dim: (u32, u32),
) -> Result<(DrawingArea<DB, Shift>, Metrics), PlotError> {
    let m = style.metrics(dim);
    area.fill(&style.background)?;
    let inner = match title {
        Some(t) if !t.is_empty() => area.titled(t, style.text(m.font * 1.15))?,
        _ => area.clone(),
    };
    Ok((inner, m))
}

/// A chart builder on `area` with every chart's margins and label areas.
pub(crate) fn builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    m: &Metrics,
) -> ChartBuilder<'a, 'b, DB> {
    let mut b = rows_builder(area, m);
    b.margin_right((m.font * 1.2) as u32)
        .margin_left((m.font * 0.4) as u32)
        .y_label_area_size((m.font * 4.3) as u32);
    b
}

/// A chart builder on `area` with only [`builder`]'s top and bottom margins and x label area:
/// a chart beside another (the heatmap's colour bar) then spans the same rows.
pub(crate) fn rows_builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    m: &Metrics,
) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.margin_top((m.font * 0.8) as u32)
        .margin_bottom((m.font * 0.4) as u32)
        .x_label_area_size((m.font * 2.9) as u32);
    b
}

pub(crate) type LinearChart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

pub(crate) fn linear_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    m: &Metrics,
    x: (f64, f64),
    y: (f64, f64),
) -> Result<LinearChart<'a, DB>, PlotError> {
    Ok(builder(area, m).build_cartesian_2d(x.0..x.1, y.0..y.1)?)
}

/// The axes of a linear chart on `inner` (from [`frame`]): [`linear_chart`] over `x` × `y`,
/// `under` drawn below the grid (window fills), [`draw_mesh`] with the descriptions `desc`
/// (x, y) and ticks to each range's precision, and the chart's mapping in `units` (x, y).
pub(crate) fn linear_axes<'a, DB: DrawingBackend>(
    inner: &'a DrawingArea<DB, Shift>,
    m: &Metrics,
    style: &PlotStyle,
    (x, y): ((f64, f64), (f64, f64)),
    desc: (&str, &str),
    units: (&'static str, &'static str),
    under: impl FnOnce(&mut LinearChart<'a, DB>) -> Result<(), PlotError>,
) -> Result<(LinearChart<'a, DB>, ChartMapping), PlotError> {
    let mut chart = linear_chart(inner, m, x, y)?;
    under(&mut chart)?;
    let (x_fmt, y_fmt) = (tick_format(x.1 - x.0), tick_format(y.1 - y.0));
    draw_mesh(&mut chart, m, style, desc.0, desc.1, &x_fmt, &y_fmt)?;
    let map = ChartMapping::of(&chart, (x.0, x.1, false), (y.0, y.1, false), units);
    Ok((chart, map))
}

/// Axes, tick labels, light grid and axis descriptions.
#[allow(clippy::too_many_arguments)]
pub(crate) fn draw_mesh<DB, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    m: &Metrics,
    style: &PlotStyle,
    x_desc: &str,
    y_desc: &str,
    x_fmt: &dyn Fn(&f64) -> String,
    y_fmt: &dyn Fn(&f64) -> String,
) -> Result<(), PlotError>
where
    DB: DrawingBackend,
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let x_labels = ((m.w as f64 / (m.font * 6.0)) as usize).clamp(3, 12);
    let y_labels = ((m.h as f64 / (m.font * 3.0)) as usize).clamp(3, 12);
    chart
        .configure_mesh()
        .x_labels(x_labels)
        .y_labels(y_labels)
        .x_label_formatter(x_fmt)
        .y_label_formatter(y_fmt)
        .label_style(style.text(m.font * 0.9))
        .axis_desc_style(style.text(m.font))
        .x_desc(x_desc)
        .y_desc(y_desc)
        .bold_line_style(RGBColor(215, 215, 215))
        .light_line_style(RGBColor(244, 244, 244))
        .max_light_lines(1)
        .axis_style(RGBColor(60, 60, 60))
        .draw()?;
    Ok(())
}

/// The legend box in `corner`.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    m: &Metrics,
    style: &PlotStyle,
    corner: LegendCorner,
) -> Result<(), PlotError>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_series_labels()
        .position(style.legend_position(corner))
        .margin((m.font * 0.5) as u32)
        .legend_area_size((m.font * 1.8) as u32)
        .label_font(style.text(m.font * 0.85))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(150, 150, 150))
        .draw()?;
    Ok(())
}

/// The legend corner: the style's if set, else of the four corners (tried in `order`) the one
/// whose estimated legend box covers the least of the drawn `lines` (polylines walked in 3 px
/// steps, each pixel counted `weight` times). `entries` legend rows, `longest` the longest
/// label in characters.
pub(crate) fn pick_corner(
    style: &PlotStyle,
    m: &Metrics,
    map: &ChartMapping,
    entries: usize,
    longest: usize,
    lines: &[(Vec<(f64, f64)>, usize)],
    order: [LegendCorner; 4],
) -> LegendCorner {
    if let Some(c) = style.legend {
        return c;
    }
    let (l, t, r, b) = map.plot_rect();
    let margin = (m.font * 0.5) as i32;
    let w = (m.font * (1.8 + 0.85 * 0.62 * longest as f64) + 2.0 * margin as f64) as i32;
    let h = (m.font * (1.35 * entries as f64 + 0.8)) as i32;
    let boxes = order.map(|c| {
        let (x0, y0) = match c {
            LegendCorner::UpperLeft => (l + margin, t + margin),
            LegendCorner::UpperRight => (r - margin - w, t + margin),
            LegendCorner::LowerLeft => (l + margin, b - margin - h),
            LegendCorner::LowerRight => (r - margin - w, b - margin - h),
        };
        (x0, y0, x0 + w, y0 + h)
    });
    let mut hits = [0usize; 4];
    let mut hit = |(px, py): (f64, f64), weight: usize| {
        for (k, bx) in boxes.iter().enumerate() {
            if px >= bx.0 as f64 && px <= bx.2 as f64 && py >= bx.1 as f64 && py <= bx.3 as f64 {
                hits[k] += weight;
            }
        }
    };
    let px = |p: (f64, f64)| {
        let q = map.to_pixel(p);
        (q.0 as f64, q.1 as f64)
    };
    for (line, weight) in lines {
        let mut prev: Option<(f64, f64)> = None;
        for &p in line {
            if !map.contains(p) {
                prev = None;
                continue;
            }
            let b = px(p);
            match prev {
                Some(a) => {
                    let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) / 3.0).ceil();
                    let steps = steps.clamp(1.0, 200.0) as usize;
                    for i in 1..=steps {
                        let f = i as f64 / steps as f64;
                        hit((a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1)), *weight);
                    }
                }
                None => hit(b, *weight),
            }
            prev = Some(b);
        }
    }
    let best = (0..4).min_by_key(|&k| (hits[k], k)).unwrap_or(0);
    order[best]
}

/// Legend glyph: a short line in `style`.
pub(crate) fn legend_line(
    (x, y): (i32, i32),
    len: i32,
    style: ShapeStyle,
) -> PathElement<(i32, i32)> {
    PathElement::new(vec![(x, y), (x + len, y)], style)
}
