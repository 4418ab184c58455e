//! Sweep files (`bitbounce sweep`): a quantity against a varied parameter —
//! time-domain values as markers, analytic values (`/sweep/analytic/…`) as
//! lines — one series per value of any other varied parameter and per file;
//! or, over two parameters, a heat map.
//!
//! The table is `/sweep/<quantity>` [cases] and `/sweep/parameters/<key>`
//! [cases] (SI, `units`; attribute `key` the dotted config key, `values` the
//! texts given); group `/sweep` has `varied` (keys, comma-separated, first
//! slowest) and `shape` (counts). Non-numeric values such as `rigid` are
//! stored as +inf: against the parameter they are drawn as dashed horizontal
//! lines labelled with their text.

use plotters::style::text_anchor::{HPos, VPos};

use bitbounce_store::AttrValue;

use crate::figure::{Colour, Figure, LegendEntry, Mark, Note, Panel, Series};
use crate::heatmap::{Axis, HeatMap};
use crate::names;
use crate::response::capitalised;
use crate::source::{legend_labels, read_error, Source};
use crate::ticks::{finite_extent, padded, short_number};
use crate::units::{display_unit, DisplayUnit};
use crate::{Picture, Plan, PlotError, PlotOptions, SweepStyle};

const DEFAULT: &str = "amplitude_top";
const PARAMETERS: &str = "/sweep/parameters/";
const ANALYTIC: &str = "/sweep/analytic/";

/// Quantities that are fractions (0 … 1): their heat maps' colour scale is the whole range.
const FRACTIONS: [&str; 4] = ["lift_off_fraction", "settled", "stick_fraction", "bit_bounce_fraction"];

/// Most series a line figure takes before it asks for a heat map.
const MAX_SERIES: usize = 12;

/// At most this many values of the other parameter draw as lines under `SweepStyle::Auto`.
const AUTO_LINES: usize = 8;

/// One varied parameter.
struct Parameter {
    key: String,
    units: String,
    /// The value of every case, SI.
    values: Vec<f64>,
    /// The texts given on the command line, one per value along its axis, if they line up.
    texts: Option<Vec<String>>,
}

/// The parameter table of a sweep file.
struct Table {
    parameters: Vec<Parameter>,
    shape: Vec<usize>,
}

impl Table {
    fn cases(&self) -> usize {
        self.shape.iter().product()
    }

    /// The stride of parameter `i` in the case index (row-major, first key slowest).
    fn stride(&self, i: usize) -> usize {
        self.shape[i + 1..].iter().product()
    }

    /// The case of index `j` along each parameter.
    fn case(&self, indices: &[usize]) -> usize {
        indices.iter().enumerate().map(|(i, j)| j * self.stride(i)).sum()
    }

    /// The value of parameter `i` at index `j` along its axis.
    fn axis_value(&self, i: usize, j: usize) -> f64 {
        self.parameters[i].values[j * self.stride(i)]
    }

    fn index_of(&self, key: &str) -> Option<usize> {
        self.parameters.iter().position(|p| p.key == key)
    }

    fn keys(&self) -> String {
        self.parameters.iter().map(|p| p.key.as_str()).collect::<Vec<_>>().join(", ")
    }

    /// Value `j` of parameter `i` in words: the shown number with its unit, or the text given.
    fn value_text(&self, i: usize, j: usize, unit: &DisplayUnit, with_unit: bool) -> String {
        let value = self.axis_value(i, j);
        if value.is_finite() {
            let number = short_number(unit.show(value));
            if with_unit && !unit.label.is_empty() {
                format!("{number} {}", unit.label)
            } else {
                number
            }
        } else {
            self.parameters[i].texts.as_ref().and_then(|t| t.get(j).cloned()).unwrap_or_else(|| "non-numeric".into())
        }
    }
}

/// The quantities of a sweep file: time-domain and analytic, sorted, deduplicated.
pub(crate) fn available(source: &Source) -> Vec<String> {
    let mut names: Vec<String> = source
        .datasets
        .iter()
        .filter_map(|d| d.strip_prefix(ANALYTIC).or_else(|| d.strip_prefix("/sweep/")))
        .filter(|name| !name.contains('/'))
        .map(str::to_owned)
        .collect();
    names.sort();
    names.dedup();
    names
}

fn string_attribute(source: &Source, object: &str, name: &str) -> Result<String, PlotError> {
    source
        .reader
        .attribute_string(object, name)
        .map_err(|e| read_error(source.path(), &format!("{object} attribute {name}"), e))
}

fn malformed(source: &Source, reason: String) -> PlotError {
    PlotError::Malformed { path: source.path().to_path_buf(), reason }
}

fn read_table(source: &Source) -> Result<Table, PlotError> {
    let keys: Vec<String> = string_attribute(source, "/sweep", "varied")?
        .split(',')
        .map(|k| k.trim().to_owned())
        .filter(|k| !k.is_empty())
        .collect();
    let shape: Vec<usize> = match source.reader.attribute("/sweep", "shape") {
        Ok(AttrValue::Str(text)) => text
            .split(',')
            .map(|n| n.trim().parse::<usize>())
            .collect::<Result<_, _>>()
            .map_err(|_| malformed(source, format!("/sweep attribute shape {text:?} is not a list of counts")))?,
        Ok(AttrValue::U64(n)) => vec![n as usize],
        Ok(AttrValue::I64(n)) if n >= 0 => vec![n as usize],
        Ok(other) => return Err(malformed(source, format!("/sweep attribute shape is {other:?}, expected counts"))),
        Err(e) => return Err(read_error(source.path(), "/sweep attribute shape", e)),
    };
    if keys.is_empty() || keys.len() != shape.len() || shape.contains(&0) {
        return Err(malformed(source, format!("/sweep varies {keys:?} with shape {shape:?}")));
    }
    let cases: usize = shape.iter().product();
    let mut parameters = Vec::with_capacity(keys.len());
    for (key, &count) in keys.iter().zip(&shape) {
        let dataset = parameter_dataset(source, key).ok_or_else(|| PlotError::Missing {
            path: source.path().to_path_buf(),
            kind: "sweep",
            asked: format!("a dataset {PARAMETERS}… for varied parameter {key}"),
            available: crate::source::describe(&source.datasets),
        })?;
        let values = source.series(&dataset)?;
        if values.len() != cases {
            return Err(malformed(source, format!("{dataset} has {} values for {cases} cases", values.len())));
        }
        let texts = string_attribute(source, &dataset, "values")
            .ok()
            .map(|t| t.split(',').map(|s| s.trim().to_owned()).collect::<Vec<_>>())
            .filter(|t| t.len() == count);
        parameters.push(Parameter { key: key.clone(), units: source.units(&dataset)?, values, texts });
    }
    Ok(Table { parameters, shape })
}

/// The dataset of `key`: the one whose attribute `key` says so, or the one named so.
fn parameter_dataset(source: &Source, key: &str) -> Option<String> {
    let candidates = source.datasets.iter().filter(|d| d.starts_with(PARAMETERS));
    let mut by_name = None;
    for dataset in candidates {
        if source.reader.attribute_string(dataset, "key").is_ok_and(|k| k == key) {
            return Some(dataset.clone());
        }
        if dataset.strip_prefix(PARAMETERS) == Some(key) {
            by_name = Some(dataset.clone());
        }
    }
    by_name
}

/// A quantity's values per case: time domain, analytic (either may be absent,
/// not both), and their units.
struct Values {
    time_domain: Option<Vec<f64>>,
    analytic: Option<Vec<f64>>,
    units: String,
}

/// Points of one series: those with a numeric x, and (index, y) of those without.
type Split = (Vec<(f64, f64)>, Vec<(usize, f64)>);

/// The time-domain and analytic values of `what`.
fn quantity(source: &Source, what: &str, cases: usize) -> Result<Values, PlotError> {
    let time_domain = format!("/sweep/{what}");
    let analytic = format!("{ANALYTIC}{what}");
    let read = |dataset: &str| -> Result<Option<Vec<f64>>, PlotError> {
        if !source.has(dataset) {
            return Ok(None);
        }
        let values = source.series(dataset)?;
        if values.len() != cases {
            return Err(malformed(source, format!("{dataset} has {} values for {cases} cases", values.len())));
        }
        Ok(Some(values))
    };
    let (td, an) = (read(&time_domain)?, read(&analytic)?);
    let units = match (&td, &an) {
        (Some(_), _) => source.units(&time_domain)?,
        (None, Some(_)) => source.units(&analytic)?,
        (None, None) => return Err(missing_quantity(source, what)),
    };
    Ok(Values { time_domain: td, analytic: an, units })
}

/// Where a rotary-speed sweep keeps its analytic curve on a fine grid.
const DENSE: &str = "/sweep/analytic/dense/";

/// The dense analytic curve of `what` against `key` (SI), when the file has one.
fn dense_curve(source: &Source, key: &str, what: &str) -> Result<Option<Vec<(f64, f64)>>, PlotError> {
    let (x, y) = (format!("{DENSE}{key}"), format!("{DENSE}{what}"));
    if !(source.has(&x) && source.has(&y)) {
        return Ok(None);
    }
    let (xs, ys) = (source.series(&x)?, source.series(&y)?);
    if xs.len() != ys.len() {
        return Err(malformed(source, format!("{y} has {} values, {x} {}", ys.len(), xs.len())));
    }
    Ok(Some(xs.into_iter().zip(ys).filter(|(x, _)| x.is_finite()).collect()))
}

/// The parameter on the x axis: `--x`, or the one with the most numeric values.
fn x_parameter(table: &Table, source: &Source, options: &PlotOptions) -> Result<usize, PlotError> {
    if let Some(key) = &options.x {
        return table.index_of(key).ok_or_else(|| PlotError::Missing {
            path: source.path().to_path_buf(),
            kind: "sweep",
            asked: format!("--x {key}"),
            available: format!("varied parameters {}", table.keys()),
        });
    }
    let numeric = |i: usize| (0..table.shape[i]).filter(|&j| table.axis_value(i, j).is_finite()).count();
    Ok((0..table.parameters.len()).max_by_key(|&i| (numeric(i), std::cmp::Reverse(i))).unwrap_or(0))
}

/// The figure of `--what` for sweep files `sources`.
pub(crate) fn plan(sources: &[Source], options: &PlotOptions) -> Result<Plan, PlotError> {
    let tables = sources.iter().map(read_table).collect::<Result<Vec<_>, _>>()?;
    let first = available(&sources[0]);
    let what = match options.what.as_deref() {
        Some(what) => what.to_owned(),
        None if first.iter().any(|q| q == DEFAULT) => DEFAULT.to_owned(),
        None => first.first().cloned().unwrap_or_else(|| DEFAULT.to_owned()),
    };
    let x = x_parameter(&tables[0], &sources[0], options)?;
    let key = tables[0].parameters[x].key.clone();
    for (source, table) in sources.iter().zip(&tables).skip(1) {
        if table.index_of(&key).is_none() {
            return Err(PlotError::Missing {
                path: source.path().to_path_buf(),
                kind: "sweep",
                asked: format!("varied parameter {key} (the x axis of {})", sources[0].file_name()),
                available: format!("varied parameters {}", table.keys()),
            });
        }
    }
    let two = tables[0].parameters.len() == 2;
    let heat = match options.style {
        SweepStyle::HeatMap if !two => {
            return Err(PlotError::Option(format!(
                "a heat map needs a sweep over two parameters; {} varies {}",
                sources[0].path().display(),
                tables[0].keys()
            )))
        }
        SweepStyle::HeatMap if sources.len() > 1 => {
            return Err(PlotError::Option("a heat map shows one sweep file; give one file".into()))
        }
        SweepStyle::HeatMap => true,
        SweepStyle::Lines => false,
        SweepStyle::Auto => two && sources.len() == 1 && tables[0].shape[1 - x] > AUTO_LINES,
    };
    let picture = if heat {
        Picture::Heat(heat_map(&sources[0], &tables[0], x, &what, options)?)
    } else {
        Picture::Lines(lines(sources, &tables, &key, &what, options)?)
    };
    Ok(Plan { picture, what })
}

/// Every combination of indices of the parameters other than `x`, in case order.
fn groups(table: &Table, x: usize) -> Vec<Vec<usize>> {
    let mut all = vec![vec![0; table.shape.len()]];
    for (i, &count) in table.shape.iter().enumerate() {
        if i == x {
            continue;
        }
        all = all
            .into_iter()
            .flat_map(|g| {
                (0..count).map(move |j| {
                    let mut h = g.clone();
                    h[i] = j;
                    h
                })
            })
            .collect();
    }
    all
}

fn lines(
    sources: &[Source],
    tables: &[Table],
    key: &str,
    what: &str,
    options: &PlotOptions,
) -> Result<Figure, PlotError> {
    let labels = legend_labels(sources, options.units);
    let config = sources[0].config();
    let (x_name, x_scale) = names::parameter(key, config.as_ref());
    let (y_name, y_scale) = names::quantity(what);
    let mut panel = Panel::default();
    let mut legend = Vec::new();
    let mut levels: Vec<(f64, String, Colour)> = Vec::new();
    let (mut any_td, mut any_an) = (false, false);
    let mut x_unit = None;
    let mut serial = 0;
    let total: usize = tables.iter().map(|t| groups(t, t.index_of(key).unwrap_or(0)).len()).sum();
    if total > MAX_SERIES {
        return Err(PlotError::Option(format!(
            "{total} series against {key} are too many for one figure (at most {MAX_SERIES}); \
             use --style heatmap for two parameters, or sweep fewer values"
        )));
    }
    for (k, (source, table)) in sources.iter().zip(tables).enumerate() {
        let x = table.index_of(key).unwrap_or(0);
        let Values { time_domain: td, analytic: an, units } = quantity(source, what, table.cases())?;
        let xu = display_unit(&table.parameters[x].units, x_scale, options.units);
        let yu = display_unit(&units, y_scale, options.units);
        panel.y_label = yu.axis_label(&y_name);
        let group_list = groups(table, x);
        for group in &group_list {
            let colour = Colour::Series(serial);
            serial += 1;
            let mut parts = Vec::new();
            if sources.len() > 1 {
                parts.push(labels[k].clone());
            }
            if group_list.len() > 1 {
                parts.extend(group_description(table, x, group, options));
            }
            let label = parts.join(", ");
            let points = |values: &[f64]| -> Split {
                let mut finite = Vec::new();
                let mut other = Vec::new();
                for j in 0..table.shape[x] {
                    let mut indices = group.clone();
                    indices[x] = j;
                    let (xv, yv) = (table.axis_value(x, j), values[table.case(&indices)]);
                    if xv.is_finite() {
                        finite.push((xu.show(xv), yu.show(yv)));
                    } else {
                        other.push((j, yu.show(yv)));
                    }
                }
                (finite, other)
            };
            let mut reference = Vec::new();
            if let Some(values) = &an {
                let (mut finite, other) = points(values);
                // A rotary-speed sweep's analytic curve from its own fine grid
                // (`/sweep/analytic/dense/`), so coarse steps do not cut the peaks.
                if group_list.len() == 1 {
                    if let Some(dense) = dense_curve(source, key, what)? {
                        finite = dense.into_iter().map(|(x, y)| (xu.show(x), yu.show(y))).collect();
                    }
                }
                panel.series.push(Series { points: finite, colour, mark: Mark::Line });
                reference = other;
                any_an = true;
            }
            if let Some(values) = &td {
                let (finite, other) = points(values);
                panel.series.push(Series { points: finite, colour, mark: Mark::Markers });
                reference = other;
                any_td = true;
            }
            for (j, y) in reference {
                panel.series.push(Series { points: vec![(f64::NAN, y)], colour, mark: Mark::Level });
                let text = table.value_text(x, j, &xu, true);
                levels.push((y, if label.is_empty() { text } else { format!("{label}: {text}") }, colour));
            }
            if !label.is_empty() {
                let mark = if an.is_some() { Mark::Line } else { Mark::Markers };
                legend.push(LegendEntry { label, colour, mark });
            }
        }
        x_unit.get_or_insert(xu);
    }
    let x_unit = x_unit.unwrap_or_else(|| display_unit("", x_scale, options.units));
    let xs = panel.series.iter().filter(|s| s.mark != Mark::Level).flat_map(|s| s.points.iter().map(|p| p.0));
    let Some(extent) = finite_extent(xs) else {
        return Err(PlotError::Option(format!(
            "{key} has no numeric values in {}; choose another --x",
            sources[0].path().display()
        )));
    };
    let x_range = padded(extent, 0.04);
    for (y, text, colour) in levels {
        panel.notes.push(Note {
            at: (x_range.1, y),
            text,
            colour,
            anchor: (HPos::Right, VPos::Bottom),
            offset: (-6, -4),
        });
    }
    if sources.len() == 1 {
        // Spans of one curve only; WOB0 is the same for every curve.
        let spans = total == 1;
        lift_off(&sources[0], &tables[0], (key, spans), what, &x_unit, options, &mut panel, &mut legend)?;
    }
    let single = legend.iter().all(|e| e.mark == Mark::Band || e.colour == Colour::Grey);
    for (present, label, mark) in [(any_td, "time domain", Mark::Markers), (any_an, "analytic", Mark::Line)] {
        if present {
            let colour = if single { Colour::Series(0) } else { Colour::Black };
            legend.push(LegendEntry { label: label.into(), colour, mark });
        }
    }
    let mut caption = format!("{} vs {}", capitalised(&y_name), x_name);
    if sources.len() == 1 {
        caption = format!("{caption} — {}", labels[0]);
    }
    Ok(Figure {
        caption,
        x_label: x_unit.axis_label(&x_name),
        x_range: Some(x_range),
        x_padding: 0.0,
        panels: vec![panel],
        legend,
    })
}

/// The lift-off marks of a sweep: for one curve (`spans`), the x spans where the linear
/// lift-off onset ratio `|ΔWOB|·a0/WOB0` reaches 1, shaded (from the dense
/// analytic WOB fluctuation over WOB0 for a bonded RPM sweep, else from the
/// cases' `/sweep/analytic/liftoff_onset_ratio`); and WOB0 (or 100 %) as a
/// dashed level on the WOB fluctuation, when WOB0 is not itself varied.
#[allow(clippy::too_many_arguments)]
fn lift_off(
    source: &Source,
    table: &Table,
    (key, spans): (&str, bool),
    what: &str,
    x_unit: &DisplayUnit,
    options: &PlotOptions,
    panel: &mut Panel,
    legend: &mut Vec<LegendEntry>,
) -> Result<(), PlotError> {
    let Some(model) = source.model() else { return Ok(()) };
    let x = table.index_of(key).unwrap_or(0);
    let wob0 = model.bit.wob;
    let fixed_wob = table.index_of("bit.wob").is_none() && wob0.is_finite() && wob0 > 0.0;
    let bonded = model.bit.contact == bitbounce_model::Contact::Bonded;
    let ratio: Vec<(f64, f64)> = match dense_curve(source, key, "wob_fluctuation")? {
        _ if !spans => Vec::new(),
        Some(dense) if bonded && fixed_wob => dense.into_iter().map(|(x, y)| (x_unit.show(x), y / wob0)).collect(),
        _ if source.has(ONSET) => {
            let values = source.series(ONSET)?;
            let case = |j: usize| {
                let mut indices = vec![0; table.shape.len()];
                indices[x] = j;
                table.case(&indices)
            };
            (0..table.shape[x]).map(|j| (x_unit.show(table.axis_value(x, j)), values[case(j)])).collect()
        }
        _ => Vec::new(),
    };
    panel.bands = crate::onset::spans_above(&ratio, 1.0);
    if !panel.bands.is_empty() {
        legend.push(LegendEntry {
            label: crate::onset::SPANS_LABEL.into(),
            colour: Colour::Series(1),
            mark: Mark::Band,
        });
    }
    let level = match what {
        "wob_fluctuation" if fixed_wob => {
            let unit = display_unit("N", names::quantity(what).1, options.units);
            Some((unit.show(wob0), format!("WOB0 = {} {}", short_number(unit.show(wob0)), unit.label)))
        }
        "wob_fluctuation_percent" => Some((100.0, "WOB0 (100 %)".to_owned())),
        _ => None,
    };
    if let Some((y, label)) = level {
        panel.series.push(Series { points: vec![(f64::NAN, y)], colour: Colour::Grey, mark: Mark::Level });
        legend.push(LegendEntry { label: format!("{label}: lift-off above"), colour: Colour::Grey, mark: Mark::Level });
    }
    Ok(())
}

/// The cases' linear lift-off onset ratio.
const ONSET: &str = "/sweep/analytic/liftoff_onset_ratio";

/// `K = 40000 lbf/in` for each parameter of `group` other than `x`.
fn group_description(table: &Table, x: usize, group: &[usize], options: &PlotOptions) -> Vec<String> {
    (0..table.parameters.len())
        .filter(|&i| i != x)
        .map(|i| {
            let p = &table.parameters[i];
            let (name, scale) = names::parameter(&p.key, None);
            let unit = display_unit(&p.units, scale, options.units);
            format!("{name} = {}", table.value_text(i, group[i], &unit, true))
        })
        .collect()
}

fn heat_map(source: &Source, table: &Table, x: usize, what: &str, options: &PlotOptions) -> Result<HeatMap, PlotError> {
    let y = 1 - x;
    let Values { time_domain: td, analytic: an, units } = quantity(source, what, table.cases())?;
    let (analytic, values) = match (td, an) {
        (Some(values), _) => (false, values),
        (None, Some(values)) => (true, values),
        (None, None) => return Err(missing_quantity(source, what)),
    };
    let config = source.config();
    let axis = |i: usize| -> Result<(String, Axis), PlotError> {
        if options.dimensionless {
            let other = 1 - i;
            let case = |j: usize, k: usize| {
                let mut indices = vec![0; 2];
                (indices[i], indices[other]) = (j, k);
                table.case(&indices)
            };
            let key = &table.parameters[i].key;
            let (label, values) = crate::dimensionless::axis(source, key, table.shape[i], table.shape[other], &case)?;
            let texts = values.iter().map(|v| short_number(*v)).collect();
            return Ok((label, Axis::of(&values, texts)));
        }
        let (name, scale) = names::parameter(&table.parameters[i].key, config.as_ref());
        let unit = display_unit(&table.parameters[i].units, scale, options.units);
        let texts = (0..table.shape[i]).map(|j| table.value_text(i, j, &unit, false)).collect::<Vec<_>>();
        let shown: Vec<f64> = (0..table.shape[i]).map(|j| unit.show(table.axis_value(i, j))).collect();
        Ok((unit.axis_label(&name), Axis::of(&shown, texts)))
    };
    let ((x_label, x_axis), (y_label, y_axis)) = (axis(x)?, axis(y)?);
    let (name, scale) = names::quantity(what);
    let unit = display_unit(&units, scale, options.units);
    // Per-case values in the map's order: row (y) by row, columns along x.
    let in_rows = |values: &[f64]| -> Vec<f64> {
        let mut cells = Vec::with_capacity(table.cases());
        for row in 0..table.shape[y] {
            for column in 0..table.shape[x] {
                let mut indices = vec![0; 2];
                indices[x] = column;
                indices[y] = row;
                cells.push(values[table.case(&indices)]);
            }
        }
        cells
    };
    let cells = in_rows(&values).into_iter().map(|v| unit.show(v)).collect();
    let keys = |i: usize| (table.parameters[i].key.as_str(), table.shape[i]);
    let cells_of = |i: usize| (0..table.shape[i]).map(|j| table.axis_value(i, j)).collect::<Vec<f64>>();
    let rgd = source.model().is_some_and(|m| matches!(m.bit.model, bitbounce_model::BitModel::Rgd(_)));
    let overlay = match &options.boundary {
        Some(path) => {
            let label = options.boundary_label.as_deref().unwrap_or(crate::boundary::DEFAULT_LABEL);
            let (xs, ys) = (cells_of(x), cells_of(y));
            let (x_key, y_key) = (keys(x).0, keys(y).0);
            Some(crate::boundary::overlay(path, label, (x_key, &xs), (y_key, &ys))?)
        }
        // The lift-off onset is the lobed bit's (|ΔWOB|·a0 = WOB0): not the RGD law's.
        None if rgd => None,
        None => crate::onset::overlay(source, keys(x), keys(y), &in_rows)?,
    };
    let source_words = if analytic { " (analytic)" } else { "" };
    let title = crate::source::legend_labels(std::slice::from_ref(source), options.units).remove(0);
    Ok(HeatMap {
        caption: format!("{}{source_words} — {title}", capitalised(&name)),
        x_label,
        y_label,
        x_axis,
        y_axis,
        values: cells,
        colour_label: unit.axis_label(&name),
        // A fraction of time: its whole scale, 0 … 1, whatever the map holds.
        range: FRACTIONS.contains(&what).then_some((0.0, 1.0)),
        overlay,
        labels: options.labels,
        y_down: false,
    })
}

/// The error for a sweep file without quantity `what`, listing those it has.
fn missing_quantity(source: &Source, what: &str) -> PlotError {
    PlotError::Missing {
        path: source.path().to_path_buf(),
        kind: "sweep",
        asked: format!("--what {what}"),
        available: format!("--what {}", available(source).join(", ")),
    }
}
