//! What the plot tests share: an in-memory RGB image of a drawn chart, the same chart written
//! as a PNG under `$CARGO_TARGET_TMPDIR/plot-artifacts/` for a look by eye, colour predicates.
#![allow(dead_code)]

use std::path::PathBuf;

use platoon_lab::plot::{register_bundled_font, PlotError, TrajectoryData, TrajectoryPlot};
use plotters::prelude::*;

pub type Rgb = (u8, u8, u8);

pub struct Image {
    pub w: u32,
    pub h: u32,
    pub buf: Vec<u8>,
}

impl Image {
    pub fn px(&self, x: i32, y: i32) -> Rgb {
        assert!(
            x >= 0 && y >= 0 && (x as u32) < self.w && (y as u32) < self.h,
            "({x},{y}) off image"
        );
        let i = (y as usize * self.w as usize + x as usize) * 3;
        (self.buf[i], self.buf[i + 1], self.buf[i + 2])
    }

    /// Pixels in the rectangle [x0, x1] × [y0, y1] (clamped to the image) that satisfy `f`.
    pub fn count(
        &self,
        (x0, y0): (i32, i32),
        (x1, y1): (i32, i32),
        f: impl Fn(Rgb) -> bool,
    ) -> usize {
        let mut n = 0;
        for y in y0.max(0)..=y1.min(self.h as i32 - 1) {
            for x in x0.max(0)..=x1.min(self.w as i32 - 1) {
                if f(self.px(x, y)) {
                    n += 1;
                }
            }
        }
        n
    }
}

pub fn artifact(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("plot-artifacts");
    std::fs::create_dir_all(&dir).expect("create artefact dir");
    dir.join(name)
}

/// Draws with `f` into an RGB buffer (pre-filled with grey 77 so untouched pixels show), and the
/// same chart into `name` as a PNG.
pub fn render<T>(
    name: &str,
    (w, h): (u32, u32),
    f: impl Fn(&DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<T, PlotError>,
) -> (Image, Result<T, PlotError>) {
    register_bundled_font().expect("bundled font");
    let mut buf = vec![77u8; (w * h * 3) as usize];
    let res = {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let r = f(&root);
        root.present().expect("present");
        r
    };
    if res.is_ok() {
        let path = artifact(name);
        let root = BitMapBackend::new(&path, (w, h)).into_drawing_area();
        f(&root).expect("second render");
        root.present().expect("write png");
    }
    (Image { w, h, buf }, res)
}

pub fn is_red(c: Rgb) -> bool {
    c.0 > 140 && c.1 < 110 && c.2 < 60
}
pub fn is_green(c: Rgb) -> bool {
    c.1 > 90 && c.1 as i32 > c.0 as i32 + 30 && c.1 as i32 > c.2 as i32 + 20
}
pub fn is_blue(c: Rgb) -> bool {
    c.2 > 180 && c.0 < 60 && c.1 < 120
}
pub fn is_dark(c: Rgb) -> bool {
    c.0 < 90 && c.1 < 90 && c.2 < 90
}
pub fn near(c: Rgb, d: Rgb, tol: i32) -> bool {
    (c.0 as i32 - d.0 as i32).abs() <= tol
        && (c.1 as i32 - d.1 as i32).abs() <= tol
        && (c.2 as i32 - d.2 as i32).abs() <= tol
}

/// A trajectory plot of a whole platoon: `x[s·cars + k]`, `v[s·cars + k]` is car k at `t[s]`.
pub fn platoon_plot<'a>(
    t: &'a [f64],
    x: &'a [f64],
    v: &'a [f64],
    cars: usize,
) -> TrajectoryPlot<'a> {
    TrajectoryPlot::new(TrajectoryData::Platoon { t, x, v, cars })
}
