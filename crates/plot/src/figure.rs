//! The line figure every plot kind except the heat map is drawn as: a caption,
//! a legend strip under it (outside the data, so it never hides a curve), and
//! one or more panels stacked on a shared x axis. Each panel holds series
//! (lines, dashed lines, markers, horizontal and vertical reference lines),
//! shaded x intervals and text notes at data coordinates.
//!
//! The kind modules build a [`Figure`] from a file; this module only draws.

use plotters::coord::Shift;
use plotters::element::{Circle, EmptyElement, PathElement, Rectangle, Text};
use plotters::prelude::*;
use plotters::series::{DashedLineSeries, LineSeries};
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::font::FAMILY;
use crate::ticks::{finite_extent, formatter, padded, tick_count, tick_values};

/// Series colours (Tableau 10 order; distinct in print and for most colour-blind readers).
const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// A colour of the figure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Colour {
    /// The n-th series colour (cycling).
    Series(usize),
    /// Black, for reference lines.
    Black,
    /// Mid grey, for secondary reference lines.
    Grey,
}

impl Colour {
    pub(crate) fn rgb(self) -> RGBColor {
        match self {
            Colour::Series(i) => PALETTE[i % PALETTE.len()],
            Colour::Black => RGBColor(0, 0, 0),
            Colour::Grey => RGBColor(120, 120, 120),
        }
    }
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Mark {
    /// A solid line through the points (broken at non-finite values).
    Line,
    /// A dashed line through the points.
    Dashed,
    /// A filled circle at each point.
    Markers,
    /// A dashed horizontal line across the panel at the first point's y.
    Level,
    /// A dashed vertical line across the panel at the first point's x.
    Vertical,
    /// A shaded interval (legend swatch only; the intervals are [`Panel::bands`]).
    Band,
}

/// One series of a panel.
#[derive(Debug, Clone)]
pub(crate) struct Series {
    pub points: Vec<(f64, f64)>,
    pub colour: Colour,
    pub mark: Mark,
}

/// A text at data coordinates, offset by `offset` figure pixels, anchored at `anchor`.
#[derive(Clone)]
pub(crate) struct Note {
    pub at: (f64, f64),
    pub text: String,
    pub colour: Colour,
    pub anchor: (HPos, VPos),
    pub offset: (i32, i32),
}

/// One chart of a figure.
#[derive(Clone, Default)]
pub(crate) struct Panel {
    /// Small title above the chart (used when panels are stacked).
    pub title: Option<String>,
    /// The y axis label, with units.
    pub y_label: String,
    pub series: Vec<Series>,
    pub notes: Vec<Note>,
    /// Shaded x intervals (e.g. the bit off bottom).
    pub bands: Vec<(f64, f64)>,
    /// A fixed y range; otherwise the data's, padded.
    pub y_range: Option<(f64, f64)>,
    /// The y values are a depth stored negated, so it increases downward; the
    /// tick labels show it positive.
    pub y_down: bool,
}

/// An entry of the legend strip.
#[derive(Debug, Clone)]
pub(crate) struct LegendEntry {
    pub label: String,
    pub colour: Colour,
    pub mark: Mark,
}

/// A whole line figure.
#[derive(Clone, Default)]
pub(crate) struct Figure {
    pub caption: String,
    pub x_label: String,
    /// A fixed x range; otherwise the data's, padded by `x_padding`.
    pub x_range: Option<(f64, f64)>,
    /// Fraction of the x span added on each side when the range comes from the data.
    pub x_padding: f64,
    pub panels: Vec<Panel>,
    pub legend: Vec<LegendEntry>,
}

/// Font sizes, line widths and margins for a figure of a given size, in
/// device pixels.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sizes {
    pub caption: f64,
    pub label: f64,
    pub tick: f64,
    pub legend: f64,
    pub note: f64,
    pub line: u32,
    pub marker: u32,
    pub margin: u32,
    /// Device pixels to a figure pixel: the PNG supersampling factor, 1 for
    /// SVG. Every other size here is already multiplied by it; fixed pixel
    /// sizes in the drawing code (hairlines, offsets) are multiplied by it.
    pub px: u32,
}

impl Sizes {
    /// Sizes that read well at 1200 × 800 and scale with the figure, for a
    /// drawing area of `width` × `height` device pixels at `px` device pixels
    /// to a figure pixel. They are those of the `width / px` × `height / px`
    /// figure multiplied by `px`, so a supersampled figure is laid out alike.
    pub(crate) fn of(width: u32, height: u32, px: u32) -> Self {
        let px = px.max(1);
        let k = f64::from(px);
        let unit = (f64::from(width).min(1.5 * f64::from(height)) / k / 1200.0).clamp(0.35, 6.0);
        let font = |size: f64| (size * unit).max(11.0) * k;
        let pixels = |size: f64, least: f64| (size * unit).round().max(least) as u32 * px;
        Sizes {
            caption: font(28.0),
            label: font(21.0),
            tick: font(18.0),
            legend: font(19.0),
            note: font(16.0),
            line: pixels(2.0, 1.0),
            marker: pixels(5.0, 2.0),
            margin: pixels(16.0, 4.0),
            px,
        }
    }

    /// `length` device pixels rounded down to whole figure pixels: the layout
    /// (splits, margins, label areas) keeps to the figure pixel grid, so the
    /// plotting areas' edges, and the axes along them, are sharp after the
    /// downsampling. With `px` 1, `length` truncated.
    pub(crate) fn whole(&self, length: f64) -> u32 {
        (length.max(0.0) / f64::from(self.px)) as u32 * self.px
    }

    /// Half the margin, in whole figure pixels.
    pub(crate) fn half_margin(&self) -> u32 {
        self.margin / self.px / 2 * self.px
    }

    /// `n` figure pixels in device pixels.
    pub(crate) fn px(&self, n: i32) -> i32 {
        n * self.px as i32
    }

    /// The length of the axes' tick marks: plotters' default (5 % of the
    /// plotting area's smaller side, at most 5 pixels) in figure pixels.
    pub(crate) fn tick_mark(&self, (width, height): (u32, u32)) -> i32 {
        let side = f64::from(width.min(height)) / f64::from(self.px);
        self.px((0.05 * side).round().min(5.0) as i32)
    }
}

/// A plotters text style of the bundled font.
pub(crate) fn text_style(size: f64, colour: RGBColor) -> TextStyle<'static> {
    TextStyle { font: (FAMILY, size).into_font(), color: colour.to_backend_color(), pos: Pos::default() }
}

/// Converts a plotters error to the message kept in [`crate::PlotError::Render`].
pub(crate) fn drawn<T, E: std::fmt::Display>(result: Result<T, E>) -> Result<T, String> {
    result.map_err(|e| e.to_string())
}

impl Figure {
    /// Draws the figure onto `root`, `px` device pixels to a figure pixel.
    pub(crate) fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, px: u32) -> Result<(), String> {
        drawn(root.fill(&WHITE))?;
        let (width, height) = root.dim_in_pixel();
        let sizes = Sizes::of(width, height, px);
        let rows = legend_rows(root, &self.legend, &sizes, width.saturating_sub(2 * sizes.margin));
        let lines = caption_lines(root, &self.caption, &sizes);
        let caption_height = caption_height(lines.len(), &sizes);
        let legend_height = rows.len() as u32 * sizes.whole(sizes.legend * 1.6);
        let (head, body) = root.split_vertically(caption_height + legend_height + sizes.half_margin());
        draw_caption(&head, &lines, &sizes)?;
        draw_legend(&head, &rows, &sizes, caption_height)?;

        let x_range = self.x_range.unwrap_or_else(|| self.data_x_range());
        let areas = split_panels(&body, self.panels.len().max(1), x_desc_height(&sizes), &sizes);
        let layouts: Vec<PanelLayout> = self
            .panels
            .iter()
            .zip(&areas)
            .enumerate()
            .map(|(i, (panel, area))| PanelLayout::of(panel, area, i + 1 == self.panels.len(), &sizes))
            .collect();
        // One y label width for all panels, so their x axes line up.
        let widest = layouts.iter().map(|l| l.widest_tick).max().unwrap_or(0);
        for (i, ((panel, area), layout)) in self.panels.iter().zip(&areas).zip(&layouts).enumerate() {
            let last = i + 1 == self.panels.len();
            let x_label = if last { self.x_label.as_str() } else { "" };
            draw_panel(area, panel, layout, widest, x_range, x_label, &sizes)?;
        }
        Ok(())
    }

    fn data_x_range(&self) -> (f64, f64) {
        let xs = self.panels.iter().flat_map(|p| &p.series).flat_map(|s| match s.mark {
            Mark::Level | Mark::Band => Vec::new(),
            _ => s.points.iter().map(|p| p.0).collect(),
        });
        let extent = finite_extent(xs).unwrap_or((0.0, 1.0));
        padded(extent, self.x_padding)
    }
}

fn draw_caption<DB: DrawingBackend>(
    head: &DrawingArea<DB, Shift>,
    lines: &[String],
    sizes: &Sizes,
) -> Result<(), String> {
    let (width, _) = head.dim_in_pixel();
    let style = text_style(sizes.caption, RGBColor(0, 0, 0)).pos(Pos::new(HPos::Center, VPos::Center));
    for (i, line) in lines.iter().enumerate() {
        let y = sizes.caption * (0.9 + CAPTION_LEADING * i as f64);
        drawn(head.draw_text(line, &style, (width as i32 / 2, y as i32)))?;
    }
    Ok(())
}

/// Distance between caption lines, in caption font sizes.
pub(crate) const CAPTION_LEADING: f64 = 1.25;

/// The height of a caption of `lines` lines, device pixels.
pub(crate) fn caption_height(lines: usize, sizes: &Sizes) -> u32 {
    sizes.whole(sizes.caption * (1.7 + CAPTION_LEADING * lines.saturating_sub(1) as f64))
}

/// `caption` in lines that fit `area`'s width (less the margins) at the
/// caption's full size: whole when it fits; else broken after its " — "
/// (what is plotted, then of what) and, where a part is still too wide, at
/// spaces. A figure in a report keeps one caption size, so nothing is shrunk.
pub(crate) fn caption_lines<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    sizes: &Sizes,
) -> Vec<String> {
    let (width, _) = area.dim_in_pixel();
    // A little slack: the estimate is of the unhinted outline.
    let room = 0.96 * f64::from(width.saturating_sub(2 * sizes.margin));
    let style = text_style(sizes.caption, RGBColor(0, 0, 0));
    let fits = |text: &str| area.estimate_text_size(text, &style).map_or(true, |(w, _)| f64::from(w) <= room);
    wrap(caption, fits)
}

/// `text` broken into lines for which `fits` holds: whole if it fits; else
/// at its " — " first, then greedily at spaces (a single word too wide for a
/// line keeps a line of its own).
pub(crate) fn wrap(text: &str, fits: impl Fn(&str) -> bool) -> Vec<String> {
    if text.is_empty() || fits(text) {
        return vec![text.to_owned()];
    }
    let mut lines = Vec::new();
    for part in text.split(" — ") {
        let mut line = String::new();
        for word in part.split(' ').filter(|w| !w.is_empty()) {
            let longer = if line.is_empty() { word.to_owned() } else { format!("{line} {word}") };
            if line.is_empty() || fits(&longer) {
                line = longer;
            } else {
                lines.push(std::mem::replace(&mut line, word.to_owned()));
            }
        }
        if !line.is_empty() {
            lines.push(line);
        }
    }
    lines
}

/// Entries laid out in rows that fit `width`: (x offset, entry) per row.
fn legend_rows<'a, DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    legend: &'a [LegendEntry],
    sizes: &Sizes,
    width: u32,
) -> Vec<Vec<(i32, &'a LegendEntry)>> {
    let style = text_style(sizes.legend, RGBColor(0, 0, 0));
    let swatch = (sizes.legend * 2.8) as i32;
    let gap = (sizes.legend * 1.6) as i32;
    let mut rows: Vec<Vec<(i32, &LegendEntry)>> = Vec::new();
    let mut x = 0;
    for entry in legend {
        let text_width = root.estimate_text_size(&entry.label, &style).map(|(w, _)| w as i32).unwrap_or(0);
        let entry_width = swatch + text_width + gap;
        if rows.is_empty() || (x + entry_width > width as i32 && x > 0) {
            rows.push(Vec::new());
            x = 0;
        }
        if let Some(row) = rows.last_mut() {
            row.push((x, entry));
        }
        x += entry_width;
    }
    rows
}

fn draw_legend<DB: DrawingBackend>(
    head: &DrawingArea<DB, Shift>,
    rows: &[Vec<(i32, &LegendEntry)>],
    sizes: &Sizes,
    top: u32,
) -> Result<(), String> {
    let (width, _) = head.dim_in_pixel();
    let row_height = sizes.whole(sizes.legend * 1.6) as i32;
    let swatch = (sizes.legend * 2.8) as i32;
    for (r, row) in rows.iter().enumerate() {
        let row_width = row.last().map_or(0, |(x, e)| {
            let style = text_style(sizes.legend, RGBColor(0, 0, 0));
            x + swatch + head.estimate_text_size(&e.label, &style).map(|(w, _)| w as i32).unwrap_or(0)
        });
        let left = (width as i32 - row_width).max(0) / 2;
        let y = top as i32 + r as i32 * row_height + row_height / 2;
        for (x, entry) in row {
            let x0 = left + x;
            draw_swatch(head, entry, (x0, y), swatch - (sizes.legend * 0.6) as i32, sizes)?;
            let style = text_style(sizes.legend, RGBColor(0, 0, 0)).pos(Pos::new(HPos::Left, VPos::Center));
            drawn(head.draw_text(&entry.label, &style, (x0 + swatch, y)))?;
        }
    }
    Ok(())
}

fn draw_swatch<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entry: &LegendEntry,
    (x, y): (i32, i32),
    length: i32,
    sizes: &Sizes,
) -> Result<(), String> {
    let colour = entry.colour.rgb();
    let stroke = colour.stroke_width(sizes.line + sizes.px);
    match entry.mark {
        Mark::Line => drawn(area.draw(&PathElement::new(vec![(x, y), (x + length, y)], stroke))),
        Mark::Dashed | Mark::Level | Mark::Vertical => {
            let dash = length / 5;
            for k in [0, 2, 4] {
                drawn(area.draw(&PathElement::new(vec![(x + k * dash, y), (x + (k + 1) * dash, y)], stroke)))?;
            }
            Ok(())
        }
        Mark::Markers => drawn(area.draw(&Circle::new((x + length / 2, y), sizes.marker, colour.filled()))),
        Mark::Band => {
            let half = (sizes.legend * 0.45) as i32;
            drawn(area.draw(&Rectangle::new([(x, y - half), (x + length, y + half)], colour.mix(0.13).filled())))
        }
    }
}

/// The formatted tick labels of an axis over `range` (to size the label area).
pub(crate) fn tick_labels(range: (f64, f64), max_points: usize) -> Vec<String> {
    let format = formatter(range, max_points);
    tick_values(range, max_points).iter().map(&format).collect()
}

fn title_height(sizes: &Sizes) -> u32 {
    sizes.whole(sizes.label * 1.5)
}

fn x_tick_height(sizes: &Sizes) -> u32 {
    sizes.whole(sizes.tick * 1.7)
}

fn x_desc_height(sizes: &Sizes) -> u32 {
    sizes.whole(sizes.label * 1.5)
}

/// `count` stacked areas whose charts are of equal height: the last, which
/// carries the x axis label, is `extra` pixels taller.
fn split_panels<DB: DrawingBackend>(
    body: &DrawingArea<DB, Shift>,
    count: usize,
    extra: u32,
    sizes: &Sizes,
) -> Vec<DrawingArea<DB, Shift>> {
    let (_, height) = body.dim_in_pixel();
    let each = sizes.whole(f64::from(height.saturating_sub(extra) / count as u32));
    let mut areas = Vec::with_capacity(count);
    let mut rest = body.clone();
    for _ in 1..count {
        let (top, bottom) = rest.split_vertically(each);
        areas.push(top);
        rest = bottom;
    }
    areas.push(rest);
    areas
}

/// A panel's y range, tick count and widest tick label, worked out before drawing.
struct PanelLayout {
    y_range: (f64, f64),
    y_ticks: usize,
    widest_tick: u32,
}

impl PanelLayout {
    fn of<DB: DrawingBackend>(panel: &Panel, area: &DrawingArea<DB, Shift>, last: bool, sizes: &Sizes) -> Self {
        let (_, height) = area.dim_in_pixel();
        let title = if panel.title.is_some() { title_height(sizes) } else { 0 };
        let desc = if last { x_desc_height(sizes) } else { 0 };
        let plot_height = height.saturating_sub(title + desc + x_tick_height(sizes) + sizes.margin);
        let y_range = panel.y_range.unwrap_or_else(|| padded(panel_y_extent(panel), 0.06));
        let y_ticks = tick_count(y_range, ((f64::from(plot_height) / (sizes.tick * 2.0)) as usize).clamp(3, 10), 3);
        let style = text_style(sizes.tick, RGBColor(0, 0, 0));
        let shown = if panel.y_down { (-y_range.1, -y_range.0) } else { y_range };
        let widest_tick = tick_labels(shown, y_ticks)
            .iter()
            .map(|t| area.estimate_text_size(t, &style).map(|(w, _)| w).unwrap_or(0))
            .max()
            .unwrap_or(0);
        PanelLayout { y_range, y_ticks, widest_tick }
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    layout: &PanelLayout,
    widest_tick: u32,
    x_range: (f64, f64),
    x_label: &str,
    sizes: &Sizes,
) -> Result<(), String> {
    let (width, _) = area.dim_in_pixel();
    let mut area = area.clone();
    if let Some(title) = &panel.title {
        let title_height = title_height(sizes);
        let (top, rest) = area.split_vertically(title_height);
        let style = text_style(sizes.label, RGBColor(40, 40, 40)).pos(Pos::new(HPos::Center, VPos::Center));
        drawn(top.draw_text(title, &style, (width as i32 / 2, title_height as i32 * 3 / 5)))?;
        area = rest;
    }
    let (y_range, y_ticks) = (layout.y_range, layout.y_ticks);
    let x_ticks = tick_count(x_range, ((f64::from(width) / (sizes.tick * 7.0)) as usize).clamp(3, 12), 3);
    let tick_style = text_style(sizes.tick, RGBColor(0, 0, 0));
    let y_area = sizes.whole(f64::from(widest_tick) + sizes.label * 1.6) + sizes.half_margin();
    let x_area = x_tick_height(sizes) + if x_label.is_empty() { 0 } else { x_desc_height(sizes) };

    let mut chart = drawn(
        ChartBuilder::on(&area)
            .margin_right(sizes.margin * 2)
            .margin_top(sizes.half_margin())
            .margin_left(sizes.half_margin())
            .margin_bottom(sizes.half_margin())
            .x_label_area_size(x_area)
            .y_label_area_size(y_area)
            .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1),
    )?;
    let format_x = formatter(x_range, x_ticks);
    let format_stored = formatter(y_range, y_ticks);
    let format_y = |v: &f64| if panel.y_down { format_stored(&-v) } else { format_stored(v) };
    let hairline = sizes.px;
    let tick_mark = sizes.tick_mark(chart.plotting_area().dim_in_pixel());
    drawn(
        chart
            .configure_mesh()
            .set_all_tick_mark_size(tick_mark)
            .x_labels(x_ticks)
            .y_labels(y_ticks)
            .max_light_lines(4)
            .x_label_formatter(&format_x)
            .y_label_formatter(&format_y)
            .x_desc(x_label)
            .y_desc(panel.y_label.as_str())
            .label_style(tick_style.clone())
            .axis_desc_style(text_style(sizes.label, RGBColor(0, 0, 0)))
            .bold_line_style(RGBColor(215, 215, 215).stroke_width(hairline))
            .light_line_style(RGBColor(242, 242, 242).stroke_width(hairline))
            .axis_style(RGBColor(60, 60, 60).stroke_width(hairline))
            .draw(),
    )?;

    let shade = RGBColor(214, 39, 40).mix(0.13).filled();
    drawn(
        chart.draw_series(panel.bands.iter().map(|&(a, b)| Rectangle::new([(a, y_range.0), (b, y_range.1)], shade))),
    )?;

    // Markers last, so no line hides them.
    let (markers, lines): (Vec<&Series>, Vec<&Series>) = panel.series.iter().partition(|s| s.mark == Mark::Markers);
    for series in lines.into_iter().chain(markers) {
        draw_series(&mut chart, series, x_range, y_range, sizes)?;
    }
    for note in &panel.notes {
        let style = text_style(sizes.note, note.colour.rgb()).pos(Pos::new(note.anchor.0, note.anchor.1));
        // A pale box behind the text keeps it readable where a curve passes.
        let (w, h) = drawn(chart.plotting_area().estimate_text_size(&note.text, &style))?;
        let (w, h) = (w as i32 + sizes.px(4), h as i32 + sizes.px(2));
        let (x, y) = (sizes.px(note.offset.0), sizes.px(note.offset.1));
        let left = match note.anchor.0 {
            HPos::Left => x - sizes.px(2),
            HPos::Center => x - w / 2,
            HPos::Right => x - w + sizes.px(2),
        };
        let top = match note.anchor.1 {
            VPos::Top => y - sizes.px(1),
            VPos::Center => y - h / 2,
            VPos::Bottom => y - h + sizes.px(1),
        };
        let backing = Rectangle::new([(left, top), (left + w, top + h)], WHITE.mix(0.8).filled());
        let element = EmptyElement::at(note.at) + backing + Text::new(note.text.clone(), (x, y), style);
        drawn(chart.plotting_area().draw(&element))?;
    }
    Ok(())
}

fn panel_y_extent(panel: &Panel) -> (f64, f64) {
    let ys = panel.series.iter().filter(|s| s.mark != Mark::Vertical).flat_map(|s| s.points.iter().map(|p| p.1));
    finite_extent(ys.chain(panel.notes.iter().map(|n| n.at.1))).unwrap_or((0.0, 1.0))
}

type Chart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

fn draw_series<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    series: &Series,
    x_range: (f64, f64),
    y_range: (f64, f64),
    sizes: &Sizes,
) -> Result<(), String> {
    let colour = series.colour.rgb();
    let stroke = colour.stroke_width(sizes.line);
    let dash = (sizes.line * 5) as i32;
    let gap = (sizes.line * 3) as i32;
    match series.mark {
        Mark::Line => {
            for segment in finite_segments(&series.points) {
                drawn(chart.draw_series(LineSeries::new(segment, stroke)))?;
            }
        }
        Mark::Dashed => {
            for segment in finite_segments(&series.points) {
                drawn(chart.draw_series(DashedLineSeries::new(segment, dash, gap, stroke)))?;
            }
        }
        Mark::Markers => {
            let points = series.points.iter().filter(|p| p.0.is_finite() && p.1.is_finite());
            drawn(chart.draw_series(points.map(|&p| Circle::new(p, sizes.marker, colour.filled()))))?;
        }
        Mark::Level => {
            for &(_, y) in series.points.iter().filter(|p| p.1.is_finite()) {
                let line = vec![(x_range.0, y), (x_range.1, y)];
                drawn(chart.draw_series(DashedLineSeries::new(line, dash, gap, stroke)))?;
            }
        }
        Mark::Vertical => {
            for &(x, _) in series.points.iter().filter(|p| p.0.is_finite()) {
                let line = vec![(x, y_range.0), (x, y_range.1)];
                drawn(chart.draw_series(DashedLineSeries::new(line, dash, gap, stroke)))?;
            }
        }
        Mark::Band => {}
    }
    Ok(())
}

/// The runs of finite points, so a line breaks at NaN instead of jumping.
fn finite_segments(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut segments = Vec::new();
    let mut current = Vec::new();
    for &p in points {
        if p.0.is_finite() && p.1.is_finite() {
            current.push(p);
        } else if !current.is_empty() {
            segments.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        segments.push(current);
    }
    segments
}

#[cfg(test)]
mod tests {
    use super::wrap;

    #[test]
    fn captions_wrap_after_the_dash_then_at_spaces() {
        let fits = |n: usize| move |text: &str| text.chars().count() <= n;
        assert_eq!(wrap("WOB — 140 RPM", fits(40)), ["WOB — 140 RPM"]);
        assert_eq!(wrap("Weight on bit — 140 RPM, WOB0 150 kN", fits(20)), ["Weight on bit", "140 RPM, WOB0 150 kN"]);
        assert_eq!(
            wrap("Weight on bit — 140 RPM, WOB0 150 kN", fits(12)),
            ["Weight on", "bit", "140 RPM,", "WOB0 150 kN"]
        );
        // No-break spaces hold a number to its unit.
        assert_eq!(wrap("a — b 150\u{a0}kN", fits(7)), ["a", "b", "150\u{a0}kN"]);
        // A word wider than a line keeps a line of its own; nothing is lost.
        assert_eq!(wrap("x — averyveryverylongword y", fits(5)), ["x", "averyveryverylongword", "y"]);
    }
}
