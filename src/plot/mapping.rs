//! Between pixels and data: each axis's mapping ([`AxisMap`], [`ChartMapping`], for hover
//! read-outs), the axis ranges (1-2-5 ticks, decades), and the clipping and thinning of lines to
//! the plot's window and pixels.

use plotters::coord::ranged1d::Ranged;
use plotters::prelude::*;
use serde::Serialize;

/// One axis of a [`ChartMapping`]: data range `min..max` (linear, or logarithmic when `log`)
/// onto pixels `pixel_start..=pixel_end` in the backend's coordinates (for y, `pixel_start` is
/// the bottom row). The same rounding as plotters' own coordinate spec.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AxisMap {
    /// Data value at `pixel_start`.
    pub min: f64,
    /// Data value at `pixel_end`.
    pub max: f64,
    /// Logarithmic axis.
    pub log: bool,
    /// First pixel (for y, the bottom row).
    pub pixel_start: i32,
    /// Last pixel.
    pub pixel_end: i32,
}

impl AxisMap {
    fn f(&self, v: f64) -> f64 {
        if self.log {
            v.ln()
        } else {
            v
        }
    }

    /// Pixel of data value `v` (plotters' rounding: floor towards the start).
    pub fn to_pixel(&self, v: f64) -> i32 {
        let (a, b) = (self.f(self.min), self.f(self.max));
        let actual = self.pixel_end - self.pixel_start;
        if a == b || actual == 0 {
            return self.pixel_start;
        }
        let logic = (self.f(v) - a) / (b - a);
        if !logic.is_finite() {
            return if logic > 0.0 {
                self.pixel_end
            } else {
                self.pixel_start
            };
        }
        if actual > 0 {
            self.pixel_start + (actual as f64 * logic + 1e-3).floor() as i32
        } else {
            self.pixel_start + (actual as f64 * logic - 1e-3).ceil() as i32
        }
    }

    /// Data value at the centre of pixel `p`, or `None` outside the plotting area.
    pub fn to_value(&self, p: i32) -> Option<f64> {
        let (lo, hi) = (
            self.pixel_start.min(self.pixel_end),
            self.pixel_start.max(self.pixel_end),
        );
        if p < lo || p > hi || lo == hi {
            return None;
        }
        let actual = (self.pixel_end - self.pixel_start) as f64;
        let offset = (p - self.pixel_start) as f64 + 0.5 * actual.signum();
        let logic = (offset / actual).clamp(0.0, 1.0);
        let (a, b) = (self.f(self.min), self.f(self.max));
        let u = a + logic * (b - a);
        Some(if self.log { u.exp() } else { u })
    }
}

/// Pixel ↔ data mapping of a drawn chart, for hover read-outs. Data values are in the axes'
/// units, named by `x_unit` / `y_unit` (e.g. "s", "km", "m/s").
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChartMapping {
    /// The x axis.
    pub x: AxisMap,
    /// The y axis.
    pub y: AxisMap,
    /// Unit of x values.
    pub x_unit: &'static str,
    /// Unit of y values.
    pub y_unit: &'static str,
}

impl ChartMapping {
    /// Data value (x, y) under backend pixel `(px, py)`, `None` outside the plotting area.
    pub fn to_data(&self, (px, py): (i32, i32)) -> Option<(f64, f64)> {
        Some((self.x.to_value(px)?, self.y.to_value(py)?))
    }

    /// Backend pixel of data point (x, y).
    pub fn to_pixel(&self, (x, y): (f64, f64)) -> (i32, i32) {
        (self.x.to_pixel(x), self.y.to_pixel(y))
    }

    /// Plotting rectangle in backend pixels: (left, top, right, bottom), all inclusive.
    pub fn plot_rect(&self) -> (i32, i32, i32, i32) {
        (
            self.x.pixel_start.min(self.x.pixel_end),
            self.y.pixel_start.min(self.y.pixel_end),
            self.x.pixel_start.max(self.x.pixel_end),
            self.y.pixel_start.max(self.y.pixel_end),
        )
    }

    pub(crate) fn of<DB: DrawingBackend, X: Ranged, Y: Ranged>(
        chart: &ChartContext<'_, DB, Cartesian2d<X, Y>>,
        x: (f64, f64, bool),
        y: (f64, f64, bool),
        units: (&'static str, &'static str),
    ) -> Self {
        // Same pixel limits as ChartBuilder::build_cartesian_2d gives its Cartesian2d.
        let (xs, ys) = chart.plotting_area().get_pixel_range();
        ChartMapping {
            x: AxisMap {
                min: x.0,
                max: x.1,
                log: x.2,
                pixel_start: xs.start,
                pixel_end: xs.end - 1,
            },
            y: AxisMap {
                min: y.0,
                max: y.1,
                log: y.2,
                pixel_start: ys.end - 1,
                pixel_end: ys.start,
            },
            x_unit: units.0,
            y_unit: units.1,
        }
    }

    pub(crate) fn contains(&self, (x, y): (f64, f64)) -> bool {
        let inside = |a: &AxisMap, v: f64| v >= a.min.min(a.max) && v <= a.min.max(a.max);
        inside(&self.x, x) && inside(&self.y, y)
    }
}

/// Axis ranges of a chart: `x` and `y` as (min, max) in the axes' units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Ranges {
    /// x range (min, max).
    pub x: (f64, f64),
    /// y range (min, max).
    pub y: (f64, f64),
}

impl Ranges {
    /// The smallest ranges that hold both.
    pub fn union(self, o: Ranges) -> Ranges {
        Ranges {
            x: (self.x.0.min(o.x.0), self.x.1.max(o.x.1)),
            y: (self.y.0.min(o.y.0), self.y.1.max(o.y.1)),
        }
    }
}

/// Shared axis ranges of several charts (each chart's `auto_ranges()`), so panels drawn with
/// them as fixed ranges can be compared by eye. `None` for no charts.
pub fn union_ranges<I: IntoIterator<Item = Ranges>>(all: I) -> Option<Ranges> {
    all.into_iter().reduce(Ranges::union)
}

/// A 1-2-5 tick step near `span / 5`.
pub(crate) fn nice_step(span: f64) -> f64 {
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let r = raw / mag;
    let m = if r < 1.5 {
        1.0
    } else if r < 3.5 {
        2.0
    } else if r < 7.5 {
        5.0
    } else {
        10.0
    };
    m * mag
}

/// (min, max) widened to whole 1-2-5 tick steps; a zero-width range is widened around its value.
pub fn nice_range((min, max): (f64, f64)) -> (f64, f64) {
    let (mut lo, mut hi) = (min.min(max), min.max(max));
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    if hi - lo <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        lo -= pad;
        hi += pad;
    }
    let step = nice_step(hi - lo);
    let nlo = (lo / step + 1e-9).floor() * step;
    let nhi = (hi / step - 1e-9).ceil() * step;
    (nlo, nhi)
}

/// (min, max) widened to whole decades, for a log axis (both must be > 0).
pub(crate) fn decade_range((min, max): (f64, f64)) -> (f64, f64) {
    let lo = 10f64.powf((min.log10() + 1e-9).floor());
    let mut hi = 10f64.powf((max.log10() - 1e-9).ceil());
    if hi <= lo {
        hi = lo * 10.0;
    }
    (lo, hi)
}

/// Extent of finite values.
pub(crate) fn extent<'a, I: IntoIterator<Item = &'a f64>>(v: I) -> Option<(f64, f64)> {
    v.into_iter().fold(None, |acc, &x| {
        if !x.is_finite() {
            return acc;
        }
        Some(match acc {
            None => (x, x),
            Some((a, b)) => (a.min(x), b.max(x)),
        })
    })
}

pub(crate) fn merge(a: Option<(f64, f64)>, b: Option<(f64, f64)>) -> Option<(f64, f64)> {
    match (a, b) {
        (Some(a), Some(b)) => Some((a.0.min(b.0), a.1.max(b.1))),
        (a, None) => a,
        (None, b) => b,
    }
}

/// Clips a polyline to an axis-aligned data window (Liang–Barsky per segment). Returns the
/// visible pieces; plotters would otherwise clamp outside points onto the frame.
pub(crate) fn clip_polyline(
    pts: impl IntoIterator<Item = (f64, f64)>,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let mut prev: Option<(f64, f64)> = None;
    let inside = |p: (f64, f64)| p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1;
    for p in pts {
        match prev {
            None => {
                if inside(p) {
                    cur.push(p);
                }
            }
            Some(q) => match clip_segment(q, p, (x0, x1), (y0, y1)) {
                Some((a, b)) => {
                    if cur.last() != Some(&a) {
                        if cur.len() > 1 {
                            out.push(std::mem::take(&mut cur));
                        }
                        cur.clear();
                        cur.push(a);
                    }
                    cur.push(b);
                    if !inside(p) || b != p {
                        if cur.len() > 1 {
                            out.push(std::mem::take(&mut cur));
                        }
                        cur.clear();
                    }
                }
                None => {
                    if cur.len() > 1 {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                }
            },
        }
        prev = Some(p);
    }
    if cur.len() > 1 {
        out.push(cur);
    } else if cur.len() == 1 && out.is_empty() {
        // A lone visible point (e.g. a one-sample series) is still shown as a dot.
        out.push(cur);
    }
    out
}

/// The part of segment p–q inside the window, if any (Liang–Barsky).
pub(crate) fn clip_segment(
    p: (f64, f64),
    q: (f64, f64),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (pk, qk) in [
        (-dx, p.0 - x0),
        (dx, x1 - p.0),
        (-dy, p.1 - y0),
        (dy, y1 - p.1),
    ] {
        if pk == 0.0 {
            if qk < 0.0 {
                return None;
            }
        } else {
            let r = qk / pk;
            if pk < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| {
        if t == 0.0 {
            p
        } else if t == 1.0 {
            q
        } else {
            (p.0 + t * dx, p.1 + t * dy)
        }
    };
    Some((at(t0), at(t1)))
}

/// Drops consecutive points that land on the same pixel (keeps the first and the last of each
/// run of the polyline): a 15 000-sample series costs at most a few points per pixel column.
pub(crate) fn thin_to_pixels(pts: Vec<(f64, f64)>, map: &ChartMapping) -> Vec<(f64, f64)> {
    if pts.len() <= 2 {
        return pts;
    }
    let mut out = Vec::with_capacity(pts.len().min(4 * map.x.pixel_end.unsigned_abs() as usize));
    let mut last_px = None;
    let n = pts.len();
    for (i, p) in pts.into_iter().enumerate() {
        let px = map.to_pixel(p);
        if Some(px) != last_px || i + 1 == n {
            out.push(p);
            last_px = Some(px);
        }
    }
    out
}

/// Points inside the chart, at most one per pixel.
pub(crate) fn visible_points(
    pts: impl IntoIterator<Item = (f64, f64)>,
    map: &ChartMapping,
) -> Vec<(f64, f64)> {
    let mut seen = std::collections::HashSet::new();
    pts.into_iter()
        .filter(|&p| map.contains(p) && seen.insert(map.to_pixel(p)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::coord::types::RangedCoordf64;

    #[test]
    fn axis_map_matches_plotters_rounding_and_inverts_within_half_a_pixel() {
        let coord: RangedCoordf64 = (0.0..1500.0).into();
        let a = AxisMap {
            min: 0.0,
            max: 1500.0,
            log: false,
            pixel_start: 60,
            pixel_end: 479,
        };
        for v in [0.0, 1.0, 333.3, 749.99, 1499.0, 1500.0] {
            assert_eq!(a.to_pixel(v), coord.map(&v, (60, 479)));
            let back = a.to_value(a.to_pixel(v)).unwrap();
            assert!((back - v).abs() <= 1500.0 / 419.0, "{v} -> {back}");
        }
        let y = AxisMap {
            min: 0.0,
            max: 12.0,
            log: false,
            pixel_start: 300,
            pixel_end: 20,
        };
        let ycoord: RangedCoordf64 = (0.0..12.0).into();
        for v in [0.0, 0.5, 6.0, 11.99, 12.0] {
            assert_eq!(y.to_pixel(v), ycoord.map(&v, (300, 20)));
            assert!((y.to_value(y.to_pixel(v)).unwrap() - v).abs() <= 12.0 / 280.0);
        }
        assert_eq!(a.to_value(59), None);
        assert_eq!(y.to_value(301), None);
    }

    #[test]
    fn log_axis_matches_plotters() {
        use plotters::coord::combinators::{IntoLogRange, LogCoord};
        let coord: LogCoord<f64> = (0.01..10.0).log_scale().into();
        let a = AxisMap {
            min: 0.01,
            max: 10.0,
            log: true,
            pixel_start: 50,
            pixel_end: 450,
        };
        for v in [0.01, 0.0314, 0.1, 1.0, 3.3, 10.0] {
            assert_eq!(a.to_pixel(v), coord.map(&v, (50, 450)));
            let back = a.to_value(a.to_pixel(v)).unwrap();
            // one pixel is a factor 1000^(1/400) = 1.7 %
            assert!((back / v).ln().abs() < 0.0173, "{v} -> {back}");
        }
    }

    #[test]
    fn nice_ranges_are_tick_aligned() {
        assert_eq!(nice_range((0.0, 10.3)), (0.0, 12.0));
        assert_eq!(nice_range((1.0, 95.0)), (0.0, 100.0));
        assert_eq!(nice_range((0.0, 1500.0)), (0.0, 1600.0)); // step 200
        let (a, b) = nice_range((5.0, 5.0));
        assert!(a < 5.0 && b > 5.0);
        assert_eq!(decade_range((0.013, 4.0)), (0.01, 10.0));
        assert_eq!(decade_range((0.01, 10.0)), (0.01, 10.0));
    }

    #[test]
    fn clipping_cuts_segments_at_the_window() {
        let pieces = clip_polyline(
            [(0.0, 0.0), (2.0, 2.0), (4.0, 0.0), (6.0, 2.0)],
            (0.0, 10.0),
            (0.0, 1.0),
        );
        assert_eq!(pieces.len(), 2);
        assert_eq!(pieces[0], vec![(0.0, 0.0), (1.0, 1.0)]);
        assert_eq!(pieces[1], vec![(3.0, 1.0), (4.0, 0.0), (5.0, 1.0)]);
        assert!(clip_polyline([(0.0, 5.0), (1.0, 6.0)], (0.0, 1.0), (0.0, 1.0)).is_empty());
    }
}
