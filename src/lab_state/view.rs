//! A panel's view of its time–space diagram: the time window `t` (s) and the
//! position window `x` (m) the diagram shows, saved with the panel (`"view": {"t": [a, b],
//! "x": [a, b]}`) so that a link reopens at the same zoom; absent, the diagram shows the whole
//! run. [`check`] refuses a view that shows nothing or is finer than the model can draw, naming
//! `view.t` or `view.x`; [`PanelView::zoomed`], [`PanelView::panned`] and
//! [`PanelView::clamped`] are the page's zoom, pan and box zoom, kept inside the run's extent
//! and no finer than [`MIN_VIEW_STEPS`] model steps.

use super::{refuse, show, StateError};
use crate::sim::scenario::MAX_DURATION;
use serde::{Deserialize, Serialize};

/// The narrowest time window, in model steps: at the model's step the re-run draws one sample
/// per step ([`crate::sim::record_window`]), and ten samples are the fewest that still show a
/// trajectory's curvature.
pub const MIN_VIEW_STEPS: f64 = 10.0;
/// The narrowest position window, m (a fifth of a car length).
pub const MIN_VIEW_METRES: f64 = 1.0;
/// Largest position a view may name, m (a million kilometres: past any platoon's travel).
pub const MAX_VIEW_POSITION: f64 = 1e9;

/// A time–space window: `t` = [start, end] in s, `x` = [low, high] in m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PanelView {
    /// Time window, s.
    pub t: (f64, f64),
    /// Position window, m.
    pub x: (f64, f64),
}

/// Checks a saved view of a panel at model step `dt` (s): both windows finite and increasing,
/// the time window within 0 to the longest run's [`MAX_DURATION`], at least
/// [`MIN_VIEW_STEPS`] steps long, the position window at least [`MIN_VIEW_METRES`] wide and
/// within ±[`MAX_VIEW_POSITION`]. Errors name `view.t` or `view.x`.
pub fn check(v: &PanelView, dt: f64) -> Result<(), StateError> {
    let (a, b) = v.t;
    let pair = |(a, b): (f64, f64)| format!("[{}, {}]", show(a), show(b));
    if !(a.is_finite() && b.is_finite() && a < b) {
        return Err(refuse(
            "view.t",
            format!(
                "{} is not a time window (two finite times in s, the first before the second)",
                pair(v.t)
            ),
        ));
    }
    // (inside any run, not only this one's: with shared axes a shorter run's view may reach
    // the longest panel's end, as its unzoomed axis does)
    if !(a >= 0.0 && b <= MAX_DURATION) {
        return Err(refuse(
            "view.t",
            format!(
                "{} is outside the times of a run (0 to {} s)",
                pair(v.t),
                show(MAX_DURATION)
            ),
        ));
    }
    let min_t = MIN_VIEW_STEPS * dt;
    if b - a < min_t * (1.0 - 1e-9) {
        return Err(refuse(
            "view.t",
            format!(
                "{} is {} s long; the narrowest view is {} model steps ({} s at the model's step of {} s)",
                pair(v.t),
                show(rounded(b - a)),
                show(MIN_VIEW_STEPS),
                show(min_t),
                show(dt)
            ),
        ));
    }
    let (lo, hi) = v.x;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(refuse(
            "view.x",
            format!(
                "{} is not a position window (two finite positions in m, the first below the second)",
                pair(v.x)
            ),
        ));
    }
    if lo.abs() > MAX_VIEW_POSITION || hi.abs() > MAX_VIEW_POSITION {
        return Err(refuse(
            "view.x",
            format!(
                "{} m is past the largest position a view names (±{} m)",
                pair(v.x),
                show(MAX_VIEW_POSITION)
            ),
        ));
    }
    if hi - lo < MIN_VIEW_METRES * (1.0 - 1e-9) {
        return Err(refuse(
            "view.x",
            format!(
                "{} is {} m wide; the narrowest view is {} m",
                pair(v.x),
                show(rounded(hi - lo)),
                show(MIN_VIEW_METRES)
            ),
        ));
    }
    Ok(())
}

/// `w` to nine decimals (a difference of two typed times reads as typed: 100.2 − 100 = 0.2).
fn rounded(w: f64) -> f64 {
    (w * 1e9).round() / 1e9
}

/// Why a zoom stopped: the time window reached [`MIN_VIEW_STEPS`] model steps, or the position
/// window [`MIN_VIEW_METRES`]; `None` when it went as asked.
pub type ZoomNote = Option<String>;

impl PanelView {
    /// The view zoomed by `factor` (< 1 zooms in) about `at` = (t s, x m), the point under the
    /// cursor staying where it is; then [`PanelView::clamped`] to `full`.
    pub fn zoomed(self, factor: f64, at: (f64, f64), full: PanelView, dt: f64) -> (Self, ZoomNote) {
        let f = if factor.is_finite() && factor > 0.0 {
            factor
        } else {
            1.0
        };
        let about = |(a, b): (f64, f64), c: f64| (c + (a - c) * f, c + (b - c) * f);
        PanelView {
            t: about(self.t, at.0),
            x: about(self.x, at.1),
        }
        .clamped(full, dt)
    }

    /// The view moved by `by` = (Δt s, Δx m), kept inside `full`.
    pub fn panned(self, by: (f64, f64), full: PanelView, dt: f64) -> Self {
        let shift = |(a, b): (f64, f64), d: f64| {
            let d = if d.is_finite() { d } else { 0.0 };
            (a + d, b + d)
        };
        PanelView {
            t: shift(self.t, by.0),
            x: shift(self.x, by.1),
        }
        .clamped(full, dt)
        .0
    }

    /// The view inside `full` (the whole run's extent): each window no wider than `full`'s, no
    /// narrower than [`MIN_VIEW_STEPS`] × `dt` (time) or [`MIN_VIEW_METRES`] (position), and
    /// moved inside it keeping its width. The note says when a window was widened to its
    /// narrowest.
    pub fn clamped(self, full: PanelView, dt: f64) -> (Self, ZoomNote) {
        let mut notes = Vec::new();
        let min_t = MIN_VIEW_STEPS * dt.max(0.0);
        let t = fit(self.t, full.t, min_t).unwrap_or(full.t);
        if t.1 - t.0 <= min_t * (1.0 + 1e-9) && self.t.1 - self.t.0 < min_t * (1.0 - 1e-9) {
            notes.push(format!(
                "the time axis stops at {} s: {} steps of the model's {} s",
                show(min_t),
                show(MIN_VIEW_STEPS),
                show(dt)
            ));
        }
        let x = fit(self.x, full.x, MIN_VIEW_METRES).unwrap_or(full.x);
        if self.x.1 - self.x.0 < MIN_VIEW_METRES * (1.0 - 1e-9) {
            notes.push(format!(
                "the position axis stops at {} m",
                show(MIN_VIEW_METRES)
            ));
        }
        let note = (!notes.is_empty()).then(|| format!("Zoom limit: {}.", notes.join("; ")));
        (PanelView { t, x }, note)
    }

    /// Whether this view shows all of `full` (the reset view).
    pub fn covers(&self, full: &PanelView) -> bool {
        self.t.0 <= full.t.0 && self.t.1 >= full.t.1 && self.x.0 <= full.x.0 && self.x.1 >= full.x.1
    }
}

/// Window `w` no wider than `full`, no narrower than `min` (unless `full` is), moved inside
/// `full`; `None` for a window or extent that is not finite and increasing.
fn fit(w: (f64, f64), full: (f64, f64), min: f64) -> Option<(f64, f64)> {
    let ok = |(a, b): (f64, f64)| a.is_finite() && b.is_finite() && a <= b;
    if !ok(w) || !ok(full) {
        return None;
    }
    let room = full.1 - full.0;
    let width = (w.1 - w.0).max(min).min(room);
    let centre = 0.5 * (w.0 + w.1);
    let a = (centre - 0.5 * width).clamp(full.0, full.1 - width);
    Some((a, a + width))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn full() -> PanelView {
        PanelView {
            t: (0.0, 1500.0),
            x: (-100.0, 15_000.0),
        }
    }

    #[test]
    fn a_zoom_keeps_the_point_under_the_cursor_and_stops_at_ten_steps() {
        let (v, note) = full().zoomed(0.5, (300.0, 5000.0), full(), 0.1);
        assert_eq!(v.t, (150.0, 900.0));
        assert_eq!(v.x, (2450.0, 10_000.0));
        assert!(note.is_none());
        // 1500 s × 0.5^20 is far below 10 steps of 0.1 s: it stops at 1 s, with a note
        let (v, note) = full().zoomed(0.5f64.powi(20), (300.0, 5000.0), full(), 0.1);
        assert!((v.t.1 - v.t.0 - 1.0).abs() < 1e-9, "{:?}", v.t);
        assert!((v.t.0 - 299.5).abs() < 1e-3, "{:?}", v.t);
        assert!(note.expect("a note").contains("1 s: 10 steps"));
    }

    #[test]
    fn pan_and_zoom_out_stay_inside_the_run() {
        let v = PanelView {
            t: (100.0, 200.0),
            x: (0.0, 1000.0),
        };
        let p = v.panned((-500.0, 20_000.0), full(), 0.1);
        assert_eq!(p.t, (0.0, 100.0));
        assert_eq!(p.x, (14_000.0, 15_000.0));
        let (out, _) = v.zoomed(100.0, (150.0, 500.0), full(), 0.1);
        assert_eq!(out, full());
        assert!(out.covers(&full()));
    }

    #[test]
    fn a_saved_view_reads_back_and_a_bad_one_is_refused_by_its_json_path() {
        let limits = crate::budget::Limits::default();
        let text = r#"{"panels":[{"spec":{"model":"idm","params":{}},"seeds":1,
            "view":{"t":[100,160],"x":[400,1400]}}]}"#;
        let s = super::super::parse(text, &limits).unwrap();
        let v = s.panels[0].view.expect("the view");
        assert_eq!((v.t, v.x), ((100.0, 160.0), (400.0, 1400.0)));
        let again = serde_json::to_string(&s).unwrap();
        assert!(
            again.contains(r#""view":{"t":[100.0,160.0],"x":[400.0,1400.0]}"#),
            "{again}"
        );
        let bad = text.replace("[100,160]", "[100,100.5]");
        let e = super::super::parse(&bad, &limits).unwrap_err();
        assert_eq!(e.field, "panels[0].view.t");
        let bad = text.replace(r#""x":[400,1400]"#, r#""x":[400,1400],"y":[0,1]"#);
        let e = super::super::parse(&bad, &limits).unwrap_err();
        assert!(e.field.starts_with("panels[0].view"), "{e}");
    }

    #[test]
    fn a_bad_saved_view_is_refused_by_its_field() {
        let ok = PanelView {
            t: (100.0, 200.0),
            x: (0.0, 500.0),
        };
        assert!(check(&ok, 0.1).is_ok());
        let refused = |t: (f64, f64), x: (f64, f64)| check(&PanelView { t, x }, 0.1).unwrap_err();
        let e = refused((200.0, 100.0), ok.x);
        assert_eq!(e.field, "view.t");
        let e = refused((100.0, 100.5), ok.x);
        assert!(
            e.message.contains("narrowest view is 10 model steps (1 s"),
            "{e}"
        );
        let e = refused((-10.0, 100.0), ok.x);
        assert!(
            e.message
                .contains("outside the times of a run (0 to 1000000 s)"),
            "{e}"
        );
        let e = refused(ok.t, (0.0, f64::NAN));
        assert_eq!(e.field, "view.x");
        let e = refused(ok.t, (0.0, 2e9));
        assert!(
            e.message
                .contains("past the largest position a view names (±1e9 m)"),
            "{e}"
        );
    }
}
