//! The page's two drawing backends besides plotters-canvas' own: [`BatchedCanvas`] (the
//! trajectory charts on a canvas) and [`PageSvg`] (every chart as an SVG document, the SVG
//! export). [`super::target`] picks one.

use plotters::prelude::*;
use plotters_backend::text_anchor::Pos;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind, FontFamily,
    FontStyle, FontTransform,
};
use plotters_canvas::CanvasBackend;
use wasm_bindgen::JsCast;
use web_sys::HtmlCanvasElement;

/// The trajectory chart's backend: a [`CanvasBackend`] that collects stroked paths per
/// (colour, width) and strokes each collection as one canvas path, when anything else is drawn
/// and at the end. A 95-car run is some 10⁴ short pieces of one speed colour; stroked one by one
/// (a colour string parsed and a path rasterised each) they took ~130 ms on a 680-px canvas,
/// batched a few ms. Only the z-order between crossing lines of different colours changes, which
/// the time–space diagram does not show; everything else keeps its order.
pub(crate) struct BatchedCanvas {
    inner: CanvasBackend,
    ctx: web_sys::CanvasRenderingContext2d,
    batches: Vec<Batch>,
}

struct Batch {
    colour: BackendColor,
    width: u32,
    /// Subpaths, each a list of backend points.
    paths: Vec<Vec<BackendCoord>>,
}

type CanvasResult = Result<(), DrawingErrorKind<<CanvasBackend as DrawingBackend>::ErrorType>>;

impl BatchedCanvas {
    pub(crate) fn new(canvas: HtmlCanvasElement) -> Option<Self> {
        let ctx = canvas.get_context("2d").ok()??.dyn_into().ok()?;
        Some(BatchedCanvas {
            inner: CanvasBackend::with_canvas_object(canvas)?,
            ctx,
            batches: Vec::new(),
        })
    }

    fn flush(&mut self) {
        for b in self.batches.drain(..) {
            let (r, g, bl) = b.colour.rgb;
            self.ctx
                .set_stroke_style_str(&format!("rgba({r},{g},{bl},{})", b.colour.alpha));
            self.ctx.set_line_width(b.width as f64);
            self.ctx.begin_path();
            for path in &b.paths {
                let mut pts = path.iter();
                if let Some(&(x, y)) = pts.next() {
                    self.ctx.move_to(x as f64, y as f64);
                    for &(x, y) in pts {
                        self.ctx.line_to(x as f64, y as f64);
                    }
                }
            }
            self.ctx.stroke();
        }
    }
}

impl DrawingBackend for BatchedCanvas {
    type ErrorType = <CanvasBackend as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }
    fn ensure_prepared(&mut self) -> CanvasResult {
        self.inner.ensure_prepared()
    }
    fn present(&mut self) -> CanvasResult {
        self.flush();
        self.inner.present()
    }
    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> CanvasResult {
        self.flush();
        self.inner.draw_pixel(point, color)
    }
    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> CanvasResult {
        self.flush();
        self.inner.draw_line(from, to, style)
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> CanvasResult {
        self.flush();
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> CanvasResult {
        let colour = style.color();
        if colour.alpha == 0.0 {
            return Ok(());
        }
        let width = style.stroke_width();
        let path: Vec<BackendCoord> = path.into_iter().collect();
        match self.batches.iter_mut().find(|b| {
            b.width == width && b.colour.rgb == colour.rgb && b.colour.alpha == colour.alpha
        }) {
            Some(b) => b.paths.push(path),
            None => self.batches.push(Batch {
                colour,
                width,
                paths: vec![path],
            }),
        }
        Ok(())
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> CanvasResult {
        self.flush();
        self.inner.draw_circle(center, radius, style, fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> CanvasResult {
        self.flush();
        self.inner.fill_polygon(vert, style)
    }
    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> CanvasResult {
        self.flush();
        self.inner.draw_text(text, style, pos)
    }
    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        self.inner.estimate_text_size(text, style)
    }
    fn blit_bitmap(&mut self, pos: BackendCoord, size: (u32, u32), src: &[u8]) -> CanvasResult {
        self.flush();
        self.inner.blit_bitmap(pos, size, src)
    }
}

/// plotters' ratio of a text size to its font's em: its SVG backend writes `font-size` as the
/// size / 1.24 (the em its native fonts draw, `plotters::style::font::ab_glyph`), while the
/// canvas draws the size itself in CSS px and the page measures text at that size.
const SIZE_PER_EM: f64 = 1.24;

/// plotters' [`SVGBackend`] writing into a string, with the text the size the canvas draws it:
/// each text style reaches the SVG backend scaled by [`SIZE_PER_EM`], so its `font-size` is the
/// size the page measured the text at (plotters' layout in the browser) and an exported SVG
/// reads as the plot on screen. Everything else is the SVG backend's own.
pub(crate) struct PageSvg<'a>(pub SVGBackend<'a>);

/// A text style whose size is the wrapped one's × [`SIZE_PER_EM`] (for [`PageSvg`]).
struct EmSized<'a, S>(&'a S);

impl<S: BackendTextStyle> BackendTextStyle for EmSized<'_, S> {
    type FontError = S::FontError;
    fn color(&self) -> BackendColor {
        self.0.color()
    }
    fn size(&self) -> f64 {
        self.0.size() * SIZE_PER_EM
    }
    fn transform(&self) -> FontTransform {
        self.0.transform()
    }
    fn style(&self) -> FontStyle {
        self.0.style()
    }
    fn anchor(&self) -> Pos {
        self.0.anchor()
    }
    fn family(&self) -> FontFamily<'_> {
        self.0.family()
    }
    fn layout_box(&self, text: &str) -> Result<((i32, i32), (i32, i32)), Self::FontError> {
        self.0.layout_box(text)
    }
    fn draw<E, F: FnMut(i32, i32, BackendColor) -> Result<(), E>>(
        &self,
        text: &str,
        pos: BackendCoord,
        draw: F,
    ) -> Result<Result<(), E>, Self::FontError> {
        self.0.draw(text, pos, draw)
    }
}

type SvgResult<'a> = Result<(), DrawingErrorKind<<SVGBackend<'a> as DrawingBackend>::ErrorType>>;

impl<'a> DrawingBackend for PageSvg<'a> {
    type ErrorType = <SVGBackend<'a> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }
    fn ensure_prepared(&mut self) -> SvgResult<'a> {
        self.0.ensure_prepared()
    }
    fn present(&mut self) -> SvgResult<'a> {
        self.0.present()
    }
    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> SvgResult<'a> {
        self.0.draw_pixel(point, color)
    }
    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> SvgResult<'a> {
        self.0.draw_line(from, to, style)
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> SvgResult<'a> {
        self.0.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> SvgResult<'a> {
        self.0.draw_path(path, style)
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> SvgResult<'a> {
        self.0.draw_circle(center, radius, style, fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> SvgResult<'a> {
        self.0.fill_polygon(vert, style)
    }
    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> SvgResult<'a> {
        self.0.draw_text(text, &EmSized(style), pos)
    }
    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        self.0.estimate_text_size(text, style)
    }
    fn blit_bitmap(&mut self, pos: BackendCoord, size: (u32, u32), src: &[u8]) -> SvgResult<'a> {
        self.0.blit_bitmap(pos, size, src)
    }
}
