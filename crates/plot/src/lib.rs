//! Figures of bitbounce HDF5 files, drawn with plotters into PNG or SVG with a
//! bundled font (no system font libraries).
//!
//! Files are read only through [`bitbounce_store::RunReader`], and their kind is
//! told by what they hold:
//!
//! | kind | datasets | `--what` | figure |
//! |---|---|---|---|
//! | run | `/time`, `/probes/…`, `/forces/…` | `forces`, `wob`, `hook_load`, `displacement`, …, `rpm`, `torque` | series against time, files overlaid (flights or stick spans shaded) |
//! | run with profiles | `/profiles/…` | `axial_force_map`, `axial_force_profile --at T,…`, (`displacement`, `velocity`) | depth–time map; the field against depth at chosen times |
//! | frequency response | `/frequency_response/…` | `amplitude_top`, `wob_amplitude`, … | a quantity against RPM |
//! | sweep | `/sweep/…`, `/sweep/parameters/…` | `amplitude_top`, `wob_fluctuation_percent`, … | a quantity against the varied parameter (time domain as markers, analytic as lines), or a heat map over two |
//! | modes | `/modes/frequency`, `/modes/critical_rpm` | `campbell` | critical-speed (Campbell) chart |
//! | torque & drag | `/torque_drag/md`, `/torque_drag/<mode>/…` | `axial_force`, `torque` | each mode's quantity against measured depth, depth downward |
//!
//! Values are stored in SI; figures show SI with readable prefixes (kN, mm) or
//! field units ([`UnitSystem::Field`]). [`plot`] is the whole job; every failure
//! is a [`PlotError`] naming the file and, for a file that lacks what was asked,
//! what it has.

mod boundary;
mod contour;
mod dimensionless;
mod energy;
mod error;
mod figure;
mod font;
mod heatmap;
mod modes;
mod names;
mod onset;
mod profiles;
mod response;
mod run;
mod source;
mod supersample;
mod sweep;
mod text;
mod ticks;
mod torque_drag;
mod units;

#[cfg(test)]
mod tests;

use std::path::{Path, PathBuf};

use plotters::prelude::{IntoDrawingArea, SVGBackend};

pub use error::PlotError;
pub use source::{default_output, FileKind};
pub use units::{display_unit, DisplayUnit, LengthScale, UnitSystem};

use figure::Figure;
use heatmap::HeatMap;
use source::Source;

/// Default figure size in pixels.
pub const DEFAULT_SIZE: (u32, u32) = (1200, 800);

/// Largest width or height accepted, in pixels.
pub const MAX_SIDE: u32 = 8_192;

/// How a sweep over two (or more) parameters is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SweepStyle {
    /// Lines (one per value of the other parameter) when the other parameter has
    /// few values, a heat map otherwise.
    #[default]
    Auto,
    /// The quantity against the x parameter, one series per value of the others.
    Lines,
    /// A heat map over the two varied parameters.
    HeatMap,
}

/// What to draw and how; [`Default`] is the whole file in SI at 1200 × 800.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotOptions {
    /// The quantity or group to plot; `None`: the kind's default (`forces`,
    /// `amplitude_top`, `campbell`, `axial_force`).
    pub what: Option<String>,
    /// Start of the time window of a run, s.
    pub from: Option<f64>,
    /// End of the time window of a run, s.
    pub to: Option<f64>,
    /// SI or field units.
    pub units: UnitSystem,
    /// Figure width and height in pixels.
    pub size: (u32, u32),
    /// Right end of the RPM axis of a Campbell chart.
    pub rpm_max: Option<f64>,
    /// The varied parameter on the x axis of a sweep figure (its dotted key).
    pub x: Option<String>,
    /// Lines or heat map for a sweep over two parameters.
    pub style: SweepStyle,
    /// A caption instead of the generated one.
    pub title: Option<String>,
    /// Heat maps: each cell's value printed in it.
    pub labels: bool,
    /// `*_profile` figures of `/profiles`: the times drawn, s.
    pub at: Vec<f64>,
    /// Sweep heat maps: a curve drawn over the cells from this CSV file
    /// (header: the two varied keys; points in their stored units).
    pub boundary: Option<PathBuf>,
    /// The curve's legend entry (default "linear stability boundary").
    pub boundary_label: Option<String>,
    /// Sweep heat maps of an RGD sweep over `bit.rpm` and `bit.wob`: the
    /// axes in the 2007 paper's groups ω₀t_* and δ₀ = d₀/L_*.
    pub dimensionless: bool,
}

impl Default for PlotOptions {
    fn default() -> Self {
        PlotOptions {
            what: None,
            from: None,
            to: None,
            units: UnitSystem::Si,
            size: DEFAULT_SIZE,
            rpm_max: None,
            x: None,
            style: SweepStyle::Auto,
            title: None,
            labels: false,
            at: Vec::new(),
            boundary: None,
            boundary_label: None,
            dimensionless: false,
        }
    }
}

/// The image format, from the output's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// Portable Network Graphics (`.png`).
    Png,
    /// Scalable Vector Graphics (`.svg`).
    Svg,
}

impl ImageFormat {
    /// The format `path` names by its extension (case-insensitive).
    pub fn of(path: &Path) -> Result<Self, PlotError> {
        let extension = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
        match extension.as_deref() {
            Some("png") => Ok(ImageFormat::Png),
            Some("svg") => Ok(ImageFormat::Svg),
            _ => Err(PlotError::Format { path: path.to_path_buf() }),
        }
    }
}

/// What [`plot`] drew.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotReport {
    /// The kind of the input files.
    pub kind: FileKind,
    /// What was plotted (the `--what` used, default filled in).
    pub what: String,
    /// The figure written.
    pub output: PathBuf,
    /// Its format.
    pub format: ImageFormat,
}

/// A figure ready to render.
pub(crate) enum Picture {
    Lines(Figure),
    Heat(HeatMap),
}

/// A kind module's answer: the picture and the `--what` it shows.
pub(crate) struct Plan {
    pub picture: Picture,
    pub what: String,
}

/// Draws `inputs` (one file, or several of one kind to overlay) into `output`
/// (`.png` or `.svg`).
pub fn plot(inputs: &[PathBuf], output: &Path, options: &PlotOptions) -> Result<PlotReport, PlotError> {
    let format = ImageFormat::of(output)?;
    check_options(inputs, options)?;
    let sources = inputs.iter().map(|p| Source::open(p)).collect::<Result<Vec<_>, _>>()?;
    let kind = sources[0].kind;
    if let Some(other) = sources.iter().find(|s| s.kind != kind) {
        return Err(PlotError::MixedKinds {
            first_path: sources[0].path().to_path_buf(),
            first: kind.name(),
            second_path: other.path().to_path_buf(),
            second: other.kind.name(),
        });
    }
    let mut plan = match kind {
        FileKind::Run => run::plan(&sources, options)?,
        FileKind::FrequencyResponse => response::plan(&sources, options)?,
        FileKind::Sweep => sweep::plan(&sources, options)?,
        FileKind::Modes => modes::plan(&sources, options)?,
        FileKind::TorqueDrag => torque_drag::plan(&sources, options)?,
    };
    let heat = matches!(plan.picture, Picture::Heat(_));
    for (given, flag) in [(options.boundary.is_some(), "--boundary"), (options.dimensionless, "--dimensionless")] {
        if given && !heat {
            return Err(PlotError::Option(format!(
                "{flag} draws on a sweep's heat map (two varied parameters); {} gives a line figure",
                inputs[0].display()
            )));
        }
    }
    if let Some(title) = &options.title {
        match &mut plan.picture {
            Picture::Lines(figure) => figure.caption = title.clone(),
            Picture::Heat(map) => map.caption = title.clone(),
        }
    }
    render(&plan.picture, output, format, options.size)?;
    Ok(PlotReport { kind, what: plan.what, output: output.to_path_buf(), format })
}

/// The kind of `path` and the `--what` values it can plot.
pub fn available(path: &Path) -> Result<(FileKind, Vec<String>), PlotError> {
    let source = Source::open(path)?;
    let whats = match source.kind {
        FileKind::Run => run::available(&source),
        FileKind::FrequencyResponse => response::available(&source),
        FileKind::Sweep => sweep::available(&source),
        FileKind::Modes => modes::available(),
        FileKind::TorqueDrag => torque_drag::available(&source),
    };
    Ok((source.kind, whats))
}

fn check_options(inputs: &[PathBuf], options: &PlotOptions) -> Result<(), PlotError> {
    if inputs.is_empty() {
        return Err(PlotError::Option("no input file given".into()));
    }
    let (width, height) = options.size;
    if !(64..=MAX_SIDE).contains(&width) || !(64..=MAX_SIDE).contains(&height) {
        return Err(PlotError::Option(format!(
            "figure size {width} × {height} is outside 64 … {MAX_SIDE} pixels a side"
        )));
    }
    if options.at.iter().any(|t| !t.is_finite()) {
        return Err(PlotError::Option("--at takes finite times in s".into()));
    }
    for (name, value) in [("--from", options.from), ("--to", options.to), ("--rpm-max", options.rpm_max)] {
        if value.is_some_and(|v| !v.is_finite()) {
            return Err(PlotError::Option(format!("{name} must be a finite number")));
        }
    }
    if let (Some(from), Some(to)) = (options.from, options.to) {
        if from >= to {
            return Err(PlotError::Option(format!("--from {from} s is not before --to {to} s")));
        }
    }
    if options.boundary_label.is_some() && options.boundary.is_none() {
        return Err(PlotError::Option("--boundary-label labels a --boundary curve; give --boundary FILE.csv".into()));
    }
    if options.rpm_max.is_some_and(|r| r <= 0.0) {
        return Err(PlotError::Option("--rpm-max must be positive".into()));
    }
    Ok(())
}

fn render(picture: &Picture, output: &Path, format: ImageFormat, size: (u32, u32)) -> Result<(), PlotError> {
    font::register()?;
    let rendered = |message: String| PlotError::Render { path: output.to_path_buf(), message };
    let written = |message: String| PlotError::Write { path: output.to_path_buf(), message };
    match format {
        ImageFormat::Png => {
            // Fail on an unwritable output before drawing, with the OS's reason.
            std::fs::File::create(output).map_err(|e| written(e.to_string()))?;
            let done = supersample::write_png(picture, output, size);
            if done.is_err() {
                // No half-drawn figure left behind (best effort: the error is what matters).
                let _ = std::fs::remove_file(output);
            }
            done
        }
        ImageFormat::Svg => {
            let mut text = String::new();
            {
                let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
                draw_on(picture, &root, 1).map_err(rendered)?;
                root.present().map_err(|e| rendered(e.to_string()))?;
            }
            std::fs::write(output, text).map_err(|e| written(e.to_string()))
        }
    }
}

/// Draws `picture` onto `area`, `px` device pixels to a figure pixel.
fn draw_on<DB: plotters::prelude::DrawingBackend>(
    picture: &Picture,
    area: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    px: u32,
) -> Result<(), String> {
    match picture {
        Picture::Lines(figure) => figure.draw(area, px),
        Picture::Heat(map) => map.draw(area, px),
    }
}
