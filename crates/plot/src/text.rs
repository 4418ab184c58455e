//! Text for the PNG figures, set properly.
//!
//! plotters 0.3.7 draws `ab_glyph` text without each glyph's left side
//! bearing, so letters sit unevenly (`stiff ness`, `positi ve`). [`CrispText`]
//! wraps the bitmap backend and sets text itself with the same bundled font:
//! glyphs at their advance plus kerning, outlines placed by their own bounds,
//! coverage blended as alpha. Layout boxes (and so every label position) stay
//! those plotters computes, so PNG and SVG figures are laid out alike.
//!
//! A supersampled figure ([`crate::supersample`]) is drawn `px` device pixels
//! to a figure pixel; [`CrispText`] then also snaps horizontal and vertical
//! strokes (grid lines, axes, tick marks, reference lines) and the edges of
//! filled rectangles (shaded bands, heat map cells) to whole figure pixels, so
//! they stay sharp after the downsampling instead of being smeared over two
//! pixels at part strength. Curves, markers and text are what the
//! supersampling smooths. Wide opaque polylines (the data curves) are stroked
//! by [`stroke`], as plotters' own outline of them breaks up at sharp turns.

use std::sync::OnceLock;

use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};
use plotters::prelude::{BitMapBackend, DrawingBackend};
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind, FontTransform};

use crate::font::DEJAVU_SANS;

/// The bundled font, parsed once; `None` if it does not parse.
fn font() -> Option<&'static FontRef<'static>> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(DEJAVU_SANS).ok()).as_ref()
}

/// A bitmap backend whose text is set by [`set_text`] and wide lines by
/// [`stroke`], with strokes and rectangles on the figure pixel grid when
/// supersampled.
pub(crate) struct CrispText<'a> {
    pub inner: BitMapBackend<'a>,
    /// Device pixels to a figure pixel (the supersampling factor).
    pub px: u32,
}

type Error<'a> = DrawingErrorKind<<BitMapBackend<'a> as DrawingBackend>::ErrorType>;

impl<'a> DrawingBackend for CrispText<'a> {
    type ErrorType = <BitMapBackend<'a> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), Error<'a>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), Error<'a>> {
        self.inner.present()
    }

    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> Result<(), Error<'a>> {
        self.inner.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(&mut self, from: BackendCoord, to: BackendCoord, style: &S) -> Result<(), Error<'a>> {
        match self.snapped(from, to, style.stroke_width()) {
            Some((upper_left, bottom_right)) => self.inner.draw_rect(upper_left, bottom_right, &style.color(), true),
            None => self.inner.draw_line(from, to, style),
        }
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), Error<'a>> {
        if self.px <= 1 {
            self.inner.draw_rect(upper_left, bottom_right, style, fill)
        } else if fill {
            // Edges on figure pixel boundaries: shaded bands and heat map cells stay sharp.
            let (upper_left, bottom_right) = (self.to_boundary(upper_left), self.to_boundary(bottom_right));
            self.inner.draw_rect(upper_left, bottom_right, style, true)
        } else {
            // The four sides, snapped by `draw_line`.
            plotters_backend::rasterizer::draw_rect(self, upper_left, bottom_right, style, false)
        }
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), Error<'a>> {
        let points: Vec<BackendCoord> = path.into_iter().collect();
        if let [from, to] = points[..] {
            if let Some((upper_left, bottom_right)) = self.snapped(from, to, style.stroke_width()) {
                return self.inner.draw_rect(upper_left, bottom_right, &style.color(), true);
            }
        }
        if style.stroke_width() > 1 && style.color().alpha >= 1.0 {
            // Opaque, so overlapping pieces may paint a pixel twice.
            return stroke(&mut self.inner, &points, style.stroke_width(), style.color());
        }
        self.inner.draw_path(points, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), Error<'a>> {
        self.inner.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), Error<'a>> {
        self.inner.fill_polygon(vert, style)
    }

    fn blit_bitmap(&mut self, pos: BackendCoord, size: (u32, u32), src: &[u8]) -> Result<(), Error<'a>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Result<(), Error<'a>> {
        match font() {
            Some(font) => set_text(&mut self.inner, font, text, style, pos),
            None => self.inner.draw_text(text, style, pos),
        }
    }
}

impl CrispText<'_> {
    /// `point` moved to the nearest corner of a figure pixel.
    fn to_boundary(&self, point: BackendCoord) -> BackendCoord {
        let k = f64::from(self.px);
        let snap = |v: i32| (f64::from(v) / k).round() as i32 * self.px as i32;
        (snap(point.0), snap(point.1))
    }

    /// The filled rectangle (upper left, bottom right exclusive) a horizontal
    /// or vertical stroke `from` → `to` of `width` device pixels is drawn as
    /// in a supersampled figure: its width a whole number of figure pixels,
    /// centred on the figure pixel (or boundary) nearest to the stroke's
    /// middle, its ends rounded to the nearest figure pixel boundary. `None`
    /// for an oblique stroke, or when not supersampled.
    fn snapped(&self, from: BackendCoord, to: BackendCoord, width: u32) -> Option<(BackendCoord, BackendCoord)> {
        let k = self.px as i32;
        if k <= 1 || width == 0 || from == to || (from.0 != to.0 && from.1 != to.1) {
            return None;
        }
        // Across: `width` device pixels centred on the device pixel `middle`.
        let across = |middle: i32| {
            let pixels = ((width as f64 / f64::from(k)).round() as i32).max(1);
            let centre = (f64::from(middle) + 0.5) / f64::from(k);
            let first = (centre - f64::from(pixels) / 2.0).round() as i32;
            (first * k, (first + pixels) * k)
        };
        // Along: device pixels `a` … `b` inclusive, at least one figure pixel.
        let along = |a: i32, b: i32| {
            let (low, high) = (a.min(b), a.max(b) + 1);
            let start = (f64::from(low) / f64::from(k)).round() as i32;
            let end = ((f64::from(high) / f64::from(k)).round() as i32).max(start + 1);
            (start * k, end * k)
        };
        let ((x0, x1), (y0, y1)) =
            if from.1 == to.1 { (along(from.0, to.0), across(from.1)) } else { (across(from.0), along(from.1, to.1)) };
        Some(((x0, y0), (x1, y1)))
    }
}

/// Draws the polyline `points` `width` pixels wide in the opaque `color`:
/// every pixel whose centre is within `width / 2` of a segment (butt ends),
/// with a disc at each inner vertex (round joins).
///
/// plotters instead outlines the whole polyline as one polygon with mitred
/// corners; where a curve turns sharply within a pixel or two — the min / max
/// envelope of a long run zig-zags within each pixel column — that outline
/// crosses itself and the fill leaves holes and spikes, so a clean signal
/// looks broken or noisy.
fn stroke<'a>(
    target: &mut BitMapBackend<'a>,
    points: &[BackendCoord],
    width: u32,
    color: BackendColor,
) -> Result<(), Error<'a>> {
    let mut vertices: Vec<(f64, f64)> = Vec::with_capacity(points.len());
    for &(x, y) in points {
        let vertex = (f64::from(x), f64::from(y));
        if vertices.last() != Some(&vertex) {
            vertices.push(vertex);
        }
    }
    let r = f64::from(width) / 2.0;
    let (w, h) = target.get_size();
    let rows = |low: f64, high: f64| low.ceil().max(0.0) as i32..=high.floor().min(f64::from(h) - 1.0) as i32;
    let mut span = |y: i32, (x0, x1): (f64, f64)| {
        let (x0, x1) = (x0.ceil().max(0.0), x1.floor().min(f64::from(w) - 1.0));
        if x0 > x1 {
            return Ok(());
        }
        target.draw_rect((x0 as i32, y), (x1 as i32 + 1, y + 1), &color, true)
    };
    for (i, pair) in vertices.windows(2).enumerate() {
        let ((ax, ay), (bx, by)) = (pair[0], pair[1]);
        let length = (bx - ax).hypot(by - ay);
        let (ux, uy) = ((bx - ax) / length, (by - ay) / length);
        // The x where `c · (x - ax) + d · (y - ay)` lies in `low ..= high`, at row `y`.
        let band = |(c, d): (f64, f64), y: f64, (low, high): (f64, f64)| {
            let offset = d * (y - ay);
            if c.abs() < 1e-12 {
                return if (low..=high).contains(&offset) { (f64::NEG_INFINITY, f64::INFINITY) } else { (1.0, 0.0) };
            }
            let (p, q) = ((low - offset) / c + ax, (high - offset) / c + ax);
            (p.min(q), p.max(q))
        };
        for y in rows(ay.min(by) - r, ay.max(by) + r) {
            let across = band((-uy, ux), f64::from(y), (-r, r));
            let along = band((ux, uy), f64::from(y), (0.0, length));
            span(y, (across.0.max(along.0), across.1.min(along.1)))?;
        }
        if i > 0 {
            for y in rows(ay - r, ay + r) {
                let half = (r * r - (f64::from(y) - ay).powi(2)).max(0.0).sqrt();
                span(y, (ax - half, ax + half))?;
            }
        }
    }
    Ok(())
}

/// Sets `text` in `style` at `pos` (the anchor point of plotters' layout box).
fn set_text<'a, TStyle: BackendTextStyle>(
    target: &mut BitMapBackend<'a>,
    font: &FontRef<'static>,
    text: &str,
    style: &TStyle,
    pos: BackendCoord,
) -> Result<(), Error<'a>> {
    let color = style.color();
    if color.alpha == 0.0 {
        return Ok(());
    }
    let layout = style.layout_box(text).map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
    let ((min_x, min_y), (max_x, max_y)) = layout;
    let (width, height) = (max_x - min_x, max_y - min_y);
    let dx = match style.anchor().h_pos {
        HPos::Left => 0,
        HPos::Right => -width,
        HPos::Center => -width / 2,
    };
    let dy = match style.anchor().v_pos {
        VPos::Top => 0,
        VPos::Center => -height / 2,
        VPos::Bottom => -height,
    };
    let size = style.size() as f32;
    let scaled = font.as_scaled(PxScale::from(size));
    // Capitals centred in the layout box: the baseline half a cap height below its middle.
    let cap = font.outline_glyph(font.glyph_id('H').with_scale(size)).map_or(0.63 * size, |g| g.px_bounds().height());
    let baseline = height as f32 / 2.0 + cap / 2.0;
    let transform = style.transform();
    let (w, h) = target.get_size();
    let mut pen = 0.0f32;
    let mut previous = None;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(before) = previous {
            pen += scaled.kern(before, id);
        }
        previous = Some(id);
        let glyph = id.with_scale_and_position(size, point(pen, baseline));
        pen += scaled.h_advance(id);
        let Some(outline) = font.outline_glyph(glyph) else { continue };
        let bounds = outline.px_bounds();
        let mut result = Ok(());
        outline.draw(|gx, gy, coverage| {
            if result.is_err() || coverage <= 0.0 {
                return;
            }
            let (x, y) = (bounds.min.x as i32 + gx as i32, bounds.min.y as i32 + gy as i32);
            let (x, y) = rotate(transform.clone(), x + dx, y + dy);
            let (x, y) = (pos.0 + x, pos.1 + y);
            if x >= 0 && y >= 0 && (x as u32) < w && (y as u32) < h {
                let alpha = color.alpha * f64::from(coverage.min(1.0));
                result = target.draw_pixel((x, y), BackendColor { alpha, rgb: color.rgb });
            }
        });
        result?;
    }
    Ok(())
}

fn rotate(transform: FontTransform, x: i32, y: i32) -> (i32, i32) {
    transform.transform(x, y)
}

#[cfg(test)]
mod tests {
    use plotters::prelude::{BitMapBackend, Color, DrawingBackend, RGBColor};

    use super::CrispText;

    const BLUE: RGBColor = RGBColor(0, 0, 255);

    /// The pixels of a `width` × `height` white image that `draw` painted blue.
    fn painted(width: u32, height: u32, px: u32, draw: impl FnOnce(&mut CrispText<'_>)) -> Vec<(i32, i32)> {
        let mut pixels = vec![255u8; 3 * (width * height) as usize];
        draw(&mut CrispText { inner: BitMapBackend::with_buffer(&mut pixels, (width, height)), px });
        let blue = |p: &[u8]| p == [0, 0, 255];
        pixels
            .chunks_exact(3)
            .enumerate()
            .filter(|(_, p)| blue(p))
            .map(|(i, _)| ((i % width as usize) as i32, (i / width as usize) as i32))
            .collect()
    }

    #[test]
    fn supersampled_horizontal_and_vertical_strokes_fill_whole_figure_pixels() {
        // A hairline (one figure pixel, 3 device pixels) through device row 10: figure row 3.
        let line = painted(30, 30, 3, |b| b.draw_path([(4, 10), (20, 10)], &BLUE.stroke_width(3)).unwrap());
        let expected: Vec<(i32, i32)> = (9..12).flat_map(|y| (3..21).map(move |x| (x, y))).collect();
        assert_eq!(line, expected);
        // Two figure pixels wide, vertical, centred nearest the boundary at device column 15.
        let line = painted(30, 30, 3, |b| b.draw_line((14, 3), (14, 8), &BLUE.stroke_width(6)).unwrap());
        let expected: Vec<(i32, i32)> = (3..9).flat_map(|y| (12..18).map(move |x| (x, y))).collect();
        assert_eq!(line, expected);
        // A filled rectangle's edges go to the nearest figure pixel boundary.
        let rect = painted(30, 30, 3, |b| b.draw_rect((4, 5), (13, 17), &BLUE.filled(), true).unwrap());
        let expected: Vec<(i32, i32)> = (6..18).flat_map(|y| (3..12).map(move |x| (x, y))).collect();
        assert_eq!(rect, expected);
        // Not supersampled: as plotters draws it.
        let line = painted(30, 30, 1, |b| b.draw_path([(4, 10), (20, 10)], &BLUE.stroke_width(1)).unwrap());
        assert_eq!(line, (4..=20).map(|x| (x, 10)).collect::<Vec<_>>());
    }

    #[test]
    fn a_wide_zig_zag_is_filled_without_holes_or_spikes() {
        // The min / max envelope of a fast signal: up and down within a pixel or two.
        let points = [(10, 10), (11, 40), (12, 12), (12, 38), (14, 10), (30, 25)];
        let drawn = painted(50, 50, 1, |b| b.draw_path(points, &BLUE.stroke_width(6)).unwrap());
        // Distance to the stroke's centre line: round joins, butt ends.
        let last = points.len() - 2;
        let distance = |(x, y): (i32, i32)| {
            let (x, y) = (f64::from(x), f64::from(y));
            points
                .windows(2)
                .enumerate()
                .map(|(i, s)| {
                    let (a, b) = ((f64::from(s[0].0), f64::from(s[0].1)), (f64::from(s[1].0), f64::from(s[1].1)));
                    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
                    let t = ((x - a.0) * dx + (y - a.1) * dy) / (dx * dx + dy * dy);
                    if (i == 0 && t < 0.0) || (i == last && t > 1.0) {
                        return f64::INFINITY;
                    }
                    let t = t.clamp(0.0, 1.0);
                    (x - a.0 - t * dx).hypot(y - a.1 - t * dy)
                })
                .fold(f64::INFINITY, f64::min)
        };
        for y in 0..50 {
            for x in 0..50 {
                let d = distance((x, y));
                let on = drawn.contains(&(x, y));
                assert!(on || d >= 2.9, "hole at ({x}, {y}), {d:.2} from the line");
                assert!(!on || d <= 3.1, "spike at ({x}, {y}), {d:.2} from the line");
            }
        }
    }
}
