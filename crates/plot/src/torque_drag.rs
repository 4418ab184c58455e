//! Torque & drag files (`bitbounce torque-drag -o`): the axial force or the
//! torque along the string in each mode (trip out, trip in, rotating off and on
//! bottom), drawn as drillers do: measured depth on the vertical axis,
//! increasing downward from the surface, the quantity on the horizontal axis
//! (tension positive, compression negative, as stored), with its zero line,
//! the neutral point (rotating on bottom, `/torque_drag` attribute
//! `neutral_point_md`) and the casing shoe (the bottom of a `well.friction`
//! interval named cased or casing) as dashed levels.

use plotters::style::text_anchor::{HPos, VPos};

use crate::figure::{Colour, Figure, LegendEntry, Mark, Note, Panel, Series};
use crate::source::{legend_labels, Source};
use crate::ticks::{finite_extent, padded, short_number};
use crate::units::{display_unit, LengthScale};
use crate::{Picture, Plan, PlotError, PlotOptions};

const MD: &str = "/torque_drag/md";

/// The modes the command writes, in its order, and their names in words.
const MODES: [(&str, &str); 4] = [
    ("trip_out", "trip out"),
    ("trip_in", "trip in"),
    ("rotating_off_bottom", "rotating off bottom"),
    ("rotating_on_bottom", "rotating on bottom"),
];

/// The `--what` values (dataset name in each mode's group) and their names in words.
const QUANTITIES: [(&str, &str); 2] = [("axial_force", "axial force"), ("torque", "torque")];

/// The `--what` values of a torque & drag file: the quantities some mode has.
pub(crate) fn available(source: &Source) -> Vec<String> {
    QUANTITIES
        .iter()
        .filter(|(q, _)| MODES.iter().any(|(m, _)| source.has(&format!("/torque_drag/{m}/{q}"))))
        .map(|(q, _)| (*q).to_owned())
        .collect()
}

/// The quantity of every mode against measured depth, of one file.
pub(crate) fn plan(sources: &[Source], options: &PlotOptions) -> Result<Plan, PlotError> {
    let source = match sources {
        [one] => one,
        _ => return Err(PlotError::Option("a torque & drag figure draws one file at a time".into())),
    };
    let path = source.path();
    let what = options.what.as_deref().unwrap_or(QUANTITIES[0].0);
    let kinds = available(source);
    let Some(&(quantity, name)) = QUANTITIES.iter().find(|(q, _)| *q == what && kinds.iter().any(|k| k == q)) else {
        return Err(PlotError::Missing {
            path: path.to_path_buf(),
            kind: "torque-drag",
            asked: format!("--what {what}"),
            available: format!("--what {}", kinds.join(", ")),
        });
    };
    let md = source.series(MD)?;
    let depth_unit = display_unit(&source.units(MD)?, LengthScale::Geometry, options.units);

    let mut panel = Panel { y_label: depth_unit.axis_label("measured depth"), y_down: true, ..Panel::default() };
    let mut legend = Vec::new();
    let mut unit = None;
    let mut idle = Vec::new();
    for (k, (mode, words)) in MODES.iter().enumerate() {
        let dataset = format!("/torque_drag/{mode}/{quantity}");
        if !source.has(&dataset) {
            continue;
        }
        let values = source.series(&dataset)?;
        if values.len() != md.len() {
            return Err(PlotError::Malformed {
                path: path.to_path_buf(),
                reason: format!("{dataset} has {} values and {MD} {}", values.len(), md.len()),
            });
        }
        let shown = unit.get_or_insert(display_unit(&source.units(&dataset)?, LengthScale::Geometry, options.units));
        if quantity == "torque" && values.iter().all(|v| *v == 0.0) {
            // Not rotating: a line along the zero line would hide it.
            idle.push(*words);
            continue;
        }
        let points = md.iter().zip(&values).map(|(&d, &v)| (shown.show(v), -depth_unit.show(d))).collect();
        panel.series.push(Series { points, colour: Colour::Series(k), mark: Mark::Line });
        legend.push(LegendEntry { label: (*words).to_owned(), colour: Colour::Series(k), mark: Mark::Line });
    }
    let Some(unit) = unit else {
        return Err(PlotError::Malformed {
            path: path.to_path_buf(),
            reason: format!("no /torque_drag/<mode>/{quantity} datasets"),
        });
    };

    let deepest = md.iter().copied().filter(|d| d.is_finite()).fold(0.0, f64::max);
    let bottom = if deepest > 0.0 { -depth_unit.show(deepest) } else { -1.0 };
    panel.y_range = Some((bottom, 0.0));
    let xs = panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let x_range = padded(finite_extent(xs.chain([0.0])).unwrap_or((0.0, 1.0)), 0.05);
    // The zero line: tension to its right, compression to its left.
    panel.series.insert(0, Series { points: vec![(0.0, 0.0)], colour: Colour::Grey, mark: Mark::Vertical });
    for (md, text, colour) in depth_marks(source)? {
        let y = -depth_unit.show(md);
        panel.series.push(Series { points: vec![(f64::NAN, y)], colour, mark: Mark::Level });
        let shown = format!("{text} {} {}", short_number(depth_unit.show(md)), depth_unit.label);
        // Above its line, or below it near the surface (the frame's top edge).
        let near_top = md < 0.05 * deepest;
        let (anchor, offset) = if near_top { (VPos::Top, (-6, 4)) } else { (VPos::Bottom, (-6, -4)) };
        panel.notes.push(Note { at: (x_range.1, y), text: shown, colour, anchor: (HPos::Right, anchor), offset });
    }
    if !idle.is_empty() {
        panel.notes.push(Note {
            at: (0.0, 0.0),
            text: format!("{}: no torque (not rotating)", idle.join(", ")),
            colour: Colour::Grey,
            anchor: (HPos::Left, VPos::Top),
            offset: (8, 6),
        });
    }
    let figure = Figure {
        caption: format!("Torque & drag: {name} — {}", legend_labels(sources, options.units)[0]),
        x_label: match quantity {
            "axial_force" => format!("{}; tension positive", unit.axis_label(name)),
            _ => unit.axis_label(name),
        },
        x_range: Some(x_range),
        x_padding: 0.0,
        panels: vec![panel],
        legend,
    };
    Ok(Plan { picture: Picture::Lines(figure), what: quantity.to_owned() })
}

/// Depths to mark, m MD, with their words: the neutral point, and the
/// casing shoe of the stored config's friction intervals.
fn depth_marks(source: &Source) -> Result<Vec<(f64, String, Colour)>, PlotError> {
    let mut marks = Vec::new();
    if let Ok(md) = source.reader.attribute_f64("/torque_drag", "neutral_point_md") {
        if md.is_finite() {
            marks.push((md, "neutral point (rotating on bottom)".to_owned(), Colour::Black));
        }
    }
    if let Some(model) = source.model() {
        for interval in &model.well.friction.intervals {
            let name = interval.name.to_lowercase();
            if interval.bottom.is_finite() && (name.contains("cased") || name.contains("casing")) {
                marks.push((interval.bottom, "casing shoe".to_owned(), Colour::Grey));
            }
        }
    }
    Ok(marks)
}
