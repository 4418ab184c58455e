//! `bitbounce plot FILE.h5… [-o FIG.png|FIG.svg] [--what …]`: figures of run,
//! frequency-response, sweep and modes files (see the `bitbounce-plot` crate).
//! A file that is not a bitbounce file, or lacks what was asked, exits 2 with
//! what it has; `--list` says what each file can plot.

use crate::failure::{Classify, Failure};
use bitbounce_plot::{available, default_output, plot as draw, PlotError, PlotOptions, SweepStyle};
use std::path::PathBuf;

/// The arguments of `bitbounce plot`.
#[derive(Debug, clap::Args)]
pub struct PlotArgs {
    /// Input files: one, or several of one kind to overlay (e.g. with and without shock sub).
    #[arg(required = true, value_name = "FILE.h5")]
    pub files: Vec<PathBuf>,
    /// Output figure, .png or .svg; default: the first input's name with .png.
    #[arg(short, long, value_name = "FIG")]
    pub output: Option<PathBuf>,
    /// What to plot. Run: forces (default), wob, hook_load, hook_load_scenario1,
    /// hook_load_scenario2, displacement, velocity, acceleration, contact; with
    /// /profiles also axial_force_map (depth–time map) and axial_force_profile
    /// (the force along the string at --at times), likewise displacement_… and velocity_….
    /// Frequency response or sweep: a quantity, e.g. amplitude_top (default),
    /// wob_fluctuation_percent. Modes: campbell. `--list` shows what each file has.
    #[arg(short, long)]
    pub what: Option<String>,
    /// Start of the time window of a run, s.
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub from: Option<f64>,
    /// End of the time window of a run, s.
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub to: Option<f64>,
    /// Figure width in pixels.
    #[arg(long, default_value_t = bitbounce_plot::DEFAULT_SIZE.0)]
    pub width: u32,
    /// Figure height in pixels.
    #[arg(long, default_value_t = bitbounce_plot::DEFAULT_SIZE.1)]
    pub height: u32,
    /// Campbell chart: right end of the RPM axis (default 1.2 × the largest critical RPM).
    #[arg(long, value_name = "RPM")]
    pub rpm_max: Option<f64>,
    /// Sweep: the varied key on the x axis (default: the one with most numeric values).
    #[arg(long, value_name = "KEY")]
    pub x: Option<String>,
    /// Sweep over two parameters: lines (one per value of the other), heatmap, or auto.
    #[arg(long, default_value = "auto", value_parser = parse_style)]
    pub style: SweepStyle,
    /// Caption instead of the generated one.
    #[arg(long)]
    pub title: Option<String>,
    /// Heat map: print each cell's value in it (where it fits).
    #[arg(long)]
    pub labels: bool,
    /// `*_profile` figures: the times to draw, s, comma-separated (e.g. --at 1.5,3).
    #[arg(long, value_name = "T,…", value_delimiter = ',', allow_negative_numbers = true)]
    pub at: Vec<f64>,
    /// Sweep heat map: draw the curve of this CSV file over the cells (a
    /// header naming the two varied keys, then one point a line in their
    /// stored units; a blank line starts a new piece) — e.g. the linear
    /// stability boundary from `bitbounce stability`.
    #[arg(long, value_name = "FILE.csv")]
    pub boundary: Option<PathBuf>,
    /// The --boundary curve's legend entry.
    #[arg(long, value_name = "TEXT")]
    pub boundary_label: Option<String>,
    /// Sweep heat map of an RGD sweep over bit.rpm and bit.wob: the axes in
    /// the 2007 paper's groups ω₀t_* and δ₀ = d₀/L_* (as `check` prints them).
    #[arg(long)]
    pub dimensionless: bool,
    /// Print each file's kind and what it can plot; draw nothing.
    #[arg(long)]
    pub list: bool,
}

fn parse_style(text: &str) -> Result<SweepStyle, String> {
    match text.trim().to_ascii_lowercase().as_str() {
        "auto" => Ok(SweepStyle::Auto),
        "lines" => Ok(SweepStyle::Lines),
        "heatmap" | "heat-map" => Ok(SweepStyle::HeatMap),
        other => Err(format!("unknown style {other:?}; expected auto, lines or heatmap")),
    }
}

/// A plot-crate error as the user's (exit 2) or a failure while drawing (exit 1).
fn classify<T>(result: Result<T, PlotError>) -> Result<T, Failure> {
    match result {
        Err(e) if !e.is_bad_input() => Err(e).runtime(),
        other => other.bad_input(),
    }
}

pub fn plot(args: PlotArgs) -> Result<(), Failure> {
    if args.list {
        for file in &args.files {
            let (kind, whats) = classify(available(file))?;
            outln!("{}: {} file; --what {}", file.display(), kind.name(), whats.join(", "));
        }
        return Ok(());
    }
    let output = args.output.clone().unwrap_or_else(|| default_output(&args.files[0]));
    let options = PlotOptions {
        what: args.what,
        from: args.from,
        to: args.to,
        // `--units` (global) or BITBOUNCE_UNITS: si (kN, mm, kN/m) or field (klbf, in, lbf/in, ft/s²).
        units: crate::units::current(),
        size: (args.width, args.height),
        rpm_max: args.rpm_max,
        x: args.x,
        style: args.style,
        title: args.title,
        labels: args.labels,
        at: args.at,
        boundary: args.boundary,
        boundary_label: args.boundary_label,
        dimensionless: args.dimensionless,
    };
    // The figure is drawn into its file: a signal removes it.
    let drawing = crate::interrupt::remove_on_signal(&output);
    let report = classify(draw(&args.files, &output, &options));
    let writing = crate::interrupt::writing();
    drop(drawing);
    let report = report?;
    writing.done();
    outln!("{}: {} of {} {} file(s)", report.output.display(), report.what, args.files.len(), report.kind.name());
    Ok(())
}
