//! Frequency-response files (`bitbounce analytic -o`): a chosen quantity of
//! `/frequency_response/` against rotary speed, as lines, files overlaid. With
//! one file the peak is marked and labelled — the critical speed in range —
//! and the speeds at which the linear model lifts the bit off (WOB amplitude
//! at or above the config's WOB0) are shaded; the WOB amplitude has WOB0 as a
//! dashed line.

use plotters::style::text_anchor::{HPos, VPos};

use crate::figure::{Colour, Figure, LegendEntry, Mark, Note, Panel, Series};
use crate::names;
use crate::source::{legend_labels, Source};
use crate::ticks::formatter;
use crate::units::display_unit;
use crate::{Picture, Plan, PlotError, PlotOptions};

const GROUP: &str = "/frequency_response/";
const RPM: &str = "/frequency_response/rpm";
const DEFAULT: &str = "amplitude_top";

/// The quantities of the file (every dataset of the group but `rpm`), sorted.
pub(crate) fn available(source: &Source) -> Vec<String> {
    source
        .datasets
        .iter()
        .filter_map(|d| d.strip_prefix(GROUP))
        .filter(|name| !name.contains('/') && *name != "rpm")
        .map(str::to_owned)
        .collect()
}

/// The figure of one frequency-response quantity for `sources`.
pub(crate) fn plan(sources: &[Source], options: &PlotOptions) -> Result<Plan, PlotError> {
    let first = available(&sources[0]);
    let what = match options.what.as_deref() {
        Some(what) => what.to_owned(),
        None if first.iter().any(|q| q == DEFAULT) => DEFAULT.to_owned(),
        None => first.first().cloned().unwrap_or_else(|| DEFAULT.to_owned()),
    };
    let dataset = format!("{GROUP}{what}");
    for source in sources {
        if !source.has(&dataset) {
            return Err(PlotError::Missing {
                path: source.path().to_path_buf(),
                kind: "frequency-response",
                asked: format!("--what {what}"),
                available: format!("--what {}", available(source).join(", ")),
            });
        }
    }
    let (name, scale) = names::quantity(&what);
    let labels = legend_labels(sources, options.units);
    let mut panel = Panel::default();
    let mut legend = Vec::new();
    for (k, source) in sources.iter().enumerate() {
        let rpm = source.series(RPM)?;
        let values = source.series(&dataset)?;
        if values.len() != rpm.len() {
            return Err(PlotError::Malformed {
                path: source.path().to_path_buf(),
                reason: format!("{dataset} has {} values, {RPM} {}", values.len(), rpm.len()),
            });
        }
        let unit = display_unit(&source.units(&dataset)?, scale, options.units);
        panel.y_label = unit.axis_label(&name);
        let mut points: Vec<(f64, f64)> = rpm.iter().zip(&values).map(|(&r, &v)| (r, unit.show(v))).collect();
        // The file's own fine grid (`/frequency_response/dense/`): the curve and its
        // peaks from it, the table's points as markers on it.
        let dense = format!("{GROUP}dense/{what}");
        let dense_rpm = format!("{GROUP}dense/rpm");
        if source.has(&dense) && source.has(&dense_rpm) {
            let (x, y) = (source.series(&dense_rpm)?, source.series(&dense)?);
            if x.len() == y.len() && x.len() > points.len() {
                let markers =
                    std::mem::replace(&mut points, x.iter().zip(&y).map(|(&r, &v)| (r, unit.show(v))).collect());
                panel.series.push(Series { points: markers, colour: Colour::Series(k), mark: Mark::Markers });
            }
        }
        let mark = if points.len() == 1 { Mark::Markers } else { Mark::Line };
        // A phase has no resonance peak of its own (its maximum is the ±π wrap).
        if sources.len() == 1 && !what.starts_with("phase") {
            for note in peak_notes(&points, &unit.label) {
                panel.series.push(Series { points: vec![note.at], colour: Colour::Black, mark: Mark::Markers });
                panel.notes.push(note);
            }
        }
        panel.series.insert(k, Series { points, colour: Colour::Series(k), mark });
        legend.push(LegendEntry { label: labels[k].clone(), colour: Colour::Series(k), mark });
    }
    if sources.len() == 1 {
        legend.clear();
        if let Some(wob0) = sources[0].model().map(|m| m.bit.wob).filter(|w| w.is_finite() && *w > 0.0) {
            lift_off(&sources[0], &what, wob0, options, &mut panel, &mut legend)?;
        }
    }
    let caption = match sources {
        [_] => format!("{} vs rotary speed (analytic) — {}", capitalised(&name), labels[0]),
        _ => format!("{} vs rotary speed (analytic)", capitalised(&name)),
    };
    let figure = Figure {
        caption,
        x_label: "rotary speed (rpm)".into(),
        x_range: None,
        x_padding: 0.0,
        panels: vec![panel],
        legend,
    };
    Ok(Plan { picture: Picture::Lines(figure), what })
}

/// The lift-off marks of a single file with static WOB `wob0` (N): the RPM
/// spans where the WOB amplitude (its dense grid where it has one) reaches
/// WOB0, shaded, and on the WOB amplitude itself WOB0 as a dashed level.
fn lift_off(
    source: &Source,
    what: &str,
    wob0: f64,
    options: &PlotOptions,
    panel: &mut Panel,
    legend: &mut Vec<LegendEntry>,
) -> Result<(), PlotError> {
    let (rpm, wob) = if source.has(&format!("{GROUP}dense/wob_amplitude")) && source.has(&format!("{GROUP}dense/rpm")) {
        (format!("{GROUP}dense/rpm"), format!("{GROUP}dense/wob_amplitude"))
    } else {
        (RPM.to_owned(), format!("{GROUP}wob_amplitude"))
    };
    if !source.has(&wob) {
        return Ok(());
    }
    let curve: Vec<(f64, f64)> = source.series(&rpm)?.into_iter().zip(source.series(&wob)?).collect();
    panel.bands = crate::onset::spans_above(&curve, wob0);
    if !panel.bands.is_empty() {
        legend.push(LegendEntry {
            label: crate::onset::SPANS_LABEL.into(),
            colour: Colour::Series(1),
            mark: Mark::Band,
        });
    }
    if what == "wob_amplitude" {
        let unit =
            display_unit(&source.units(&format!("{GROUP}wob_amplitude"))?, names::quantity(what).1, options.units);
        let level = unit.show(wob0);
        panel.series.push(Series { points: vec![(f64::NAN, level)], colour: Colour::Grey, mark: Mark::Level });
        legend.push(LegendEntry {
            label: format!("WOB0 = {} {} (lift-off above)", crate::ticks::short_number(level), unit.label),
            colour: Colour::Grey,
            mark: Mark::Level,
        });
    }
    Ok(())
}

/// Most resonance peaks labelled.
const MAX_PEAKS: usize = 5;

/// Notes at the resonance peaks: interior local maxima of at least 20 % of
/// the largest value, the highest first.
fn peak_notes(points: &[(f64, f64)], unit: &str) -> Vec<Note> {
    let finite: Vec<(f64, f64)> = points.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
    let Some(highest) = finite.iter().map(|p| p.1).reduce(f64::max) else { return Vec::new() };
    let mut peaks: Vec<(f64, f64)> = finite
        .windows(3)
        .filter(|w| w[1].1 > w[0].1 && w[1].1 >= w[2].1 && w[1].1 >= 0.2 * highest)
        .map(|w| w[1])
        .collect();
    peaks.sort_by(|a, b| b.1.total_cmp(&a.1));
    peaks.truncate(MAX_PEAKS);
    let (first, last) = (finite[0].0, finite[finite.len() - 1].0);
    let lowest = finite.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let value = formatter((lowest, highest), 40);
    let rpm = formatter((first, last), 200);
    peaks
        .into_iter()
        .map(|peak| {
            // The label goes on the side of the peak with more room.
            let right_half = 2.0 * peak.0 > first + last;
            let (anchor, offset) = if right_half { (HPos::Right, -12) } else { (HPos::Left, 12) };
            Note {
                at: peak,
                text: format!("peak {} {unit} at {} rpm", value(&peak.1), rpm(&peak.0)),
                colour: Colour::Black,
                anchor: (anchor, VPos::Center),
                offset: (offset, 0),
            }
        })
        .collect()
}

/// `displacement amplitude` → `Displacement amplitude`.
pub(crate) fn capitalised(text: &str) -> String {
    let mut chars = text.chars();
    chars.next().map_or_else(String::new, |c| c.to_uppercase().chain(chars).collect())
}
