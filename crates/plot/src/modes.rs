//! Modes files (`bitbounce modes -o`): the critical-speed (Campbell) chart.
//! Natural frequencies are horizontal lines against rotary speed; the
//! excitation of a `lobes`-lobed bottom-hole pattern is the line
//! f = lobes · RPM / 60; where they cross are the critical speeds, marked and
//! labelled. The operating speed of the file's config (`bit.rpm`) is a dashed
//! vertical line.

use plotters::style::text_anchor::{HPos, VPos};

use crate::figure::{Colour, Figure, LegendEntry, Mark, Note, Panel, Series};
use crate::source::{legend_labels, read_error, Source};
use crate::ticks::short_number;
use crate::{Picture, Plan, PlotError, PlotOptions};

const WHAT: &str = "campbell";

/// The `--what` values of a modes file.
pub(crate) fn available() -> Vec<String> {
    vec![WHAT.to_owned()]
}

/// One file's modes: frequencies (Hz), critical speeds (rpm), lobes.
struct Modes {
    frequency: Vec<f64>,
    critical_rpm: Vec<f64>,
    lobes: f64,
    operating_rpm: Option<f64>,
}

fn read(source: &Source) -> Result<Modes, PlotError> {
    let frequency = source.series("/modes/frequency")?;
    let critical_rpm = source.series("/modes/critical_rpm")?;
    if frequency.len() != critical_rpm.len() || frequency.is_empty() {
        return Err(PlotError::Malformed {
            path: source.path().to_path_buf(),
            reason: format!(
                "/modes/frequency has {} values and /modes/critical_rpm {}",
                frequency.len(),
                critical_rpm.len()
            ),
        });
    }
    let config = source.config();
    let lobes = match source.reader.attribute_f64("/modes", "lobes") {
        Ok(lobes) => lobes,
        // Without the attribute, the modes themselves say it: rpm = 60 f / lobes.
        Err(_) if critical_rpm[0] > 0.0 => 60.0 * frequency[0] / critical_rpm[0],
        Err(e) => return Err(read_error(source.path(), "/modes attribute lobes", e)),
    };
    if !(lobes.is_finite() && lobes > 0.0) {
        return Err(PlotError::Malformed {
            path: source.path().to_path_buf(),
            reason: format!("/modes lobes = {lobes}"),
        });
    }
    let operating_rpm = config.as_ref().and_then(|c| {
        c.get("bit")?.get("rpm")?.as_float().or_else(|| c.get("bit")?.get("rpm")?.as_integer().map(|i| i as f64))
    });
    Ok(Modes { frequency, critical_rpm, lobes, operating_rpm })
}

/// The Campbell chart of `sources`.
pub(crate) fn plan(sources: &[Source], options: &PlotOptions) -> Result<Plan, PlotError> {
    if let Some(what) = options.what.as_deref().filter(|w| *w != WHAT) {
        return Err(PlotError::Missing {
            path: sources[0].path().to_path_buf(),
            kind: "modes",
            asked: format!("--what {what}"),
            available: format!("--what {WHAT} (natural frequencies against RPM)"),
        });
    }
    let all = sources.iter().map(read).collect::<Result<Vec<_>, _>>()?;
    let largest = all.iter().flat_map(|m| m.critical_rpm.iter().copied()).filter(|r| r.is_finite()).fold(0.0, f64::max);
    let rpm_max = options.rpm_max.unwrap_or(if largest > 0.0 { 1.2 * largest } else { 300.0 });
    let top = all.iter().map(|m| m.lobes * rpm_max / 60.0).fold(0.0, f64::max);
    let y_max = 1.05 * top;
    let labels = legend_labels(sources, options.units);
    let single = sources.len() == 1;
    let mut panel = Panel { y_label: "frequency (Hz)".into(), y_range: Some((0.0, y_max)), ..Panel::default() };
    let mut legend = Vec::new();
    let mut lobes_drawn: Vec<f64> = Vec::new();
    let mut excitations = Vec::new();
    for (k, modes) in all.iter().enumerate() {
        let (line, cross) =
            if single { (Colour::Series(0), Colour::Series(1)) } else { (Colour::Series(k), Colour::Series(k)) };
        for (i, (&f, &rpm)) in modes.frequency.iter().zip(&modes.critical_rpm).enumerate() {
            if !(f.is_finite() && f <= y_max) {
                continue;
            }
            panel.series.push(Series { points: vec![(0.0, f), (rpm_max, f)], colour: line, mark: Mark::Line });
            if single {
                // At the right end, where the excitation line is above every mode shown.
                panel.notes.push(Note {
                    at: (rpm_max, f),
                    text: format!("mode {}: {} Hz", i + 1, short_number(f)),
                    colour: line,
                    anchor: (HPos::Right, VPos::Bottom),
                    offset: (-6, -4),
                });
            }
            if rpm.is_finite() && rpm <= rpm_max {
                panel.series.push(Series {
                    points: vec![(rpm, 0.0), (rpm, f)],
                    colour: Colour::Grey,
                    mark: Mark::Dashed,
                });
                panel.series.push(Series { points: vec![(rpm, f)], colour: cross, mark: Mark::Markers });
                panel.notes.push(Note {
                    at: (rpm, f),
                    text: format!("{} rpm", short_number(rpm)),
                    colour: cross,
                    anchor: (HPos::Left, VPos::Top),
                    offset: (8, 6),
                });
            }
        }
        if !lobes_drawn.contains(&modes.lobes) {
            lobes_drawn.push(modes.lobes);
            let f_top = modes.lobes * rpm_max / 60.0;
            panel.series.push(Series {
                points: vec![(0.0, 0.0), (rpm_max, f_top)],
                colour: Colour::Black,
                mark: Mark::Line,
            });
            excitations.push(LegendEntry {
                label: format!("excitation f = {} × RPM / 60", short_number(modes.lobes)),
                colour: Colour::Black,
                mark: Mark::Line,
            });
        }
        let label = if single { "natural frequency (bit held)".to_owned() } else { labels[k].clone() };
        legend.push(LegendEntry { label, colour: line, mark: Mark::Line });
    }
    legend.append(&mut excitations);
    if single {
        legend.push(LegendEntry { label: "critical speed".into(), colour: Colour::Series(1), mark: Mark::Markers });
    }
    if single {
        if let Some(rpm) = all[0].operating_rpm.filter(|r| *r > 0.0 && *r <= rpm_max) {
            panel.series.push(Series { points: vec![(rpm, 0.0)], colour: Colour::Series(2), mark: Mark::Vertical });
            legend.push(LegendEntry {
                label: format!("operating speed {} rpm", short_number(rpm)),
                colour: Colour::Series(2),
                mark: Mark::Vertical,
            });
        }
    }
    let mut caption = "Critical speeds (Campbell chart)".to_owned();
    if single {
        caption = format!("{caption} — {}", labels[0]);
    }
    let figure = Figure {
        caption,
        x_label: "rotary speed (rpm)".into(),
        x_range: Some((0.0, rpm_max)),
        x_padding: 0.0,
        panels: vec![panel],
        legend,
    };
    Ok(Plan { picture: Picture::Lines(figure), what: WHAT.to_owned() })
}
