//! Reading a directional survey: a CSV file whose header names each
//! column's unit (`md_ft,inc_deg,azi_deg`), or the same inline in the config;
//! checking its stations (range, order, span of the string) with errors that
//! name the row and the column; and embedding it in the resolved config.

use super::{Station, Survey, DEPTH_TOLERANCE};
use crate::reader::TableReader;
use crate::units::{parse_unit_expression, Dimension as D};
use crate::ConfigError;
use std::f64::consts::PI;
use std::path::Path;
use toml::Value;

/// Where a survey value sits, for error messages.
struct Cell<'a> {
    /// `j-well.csv row 3 (line 4)` or `well.survey.stations.2`.
    row: String,
    column: &'a str,
}

impl Cell<'_> {
    fn error(&self, reason: impl std::fmt::Display) -> String {
        format!("{}, column `{}`: {reason}", self.row, self.column)
    }
}

/// What a header column holds.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Quantity {
    Md,
    Inclination,
    Azimuth,
}

/// A column of the header: what it holds and the SI factor of its unit.
struct Column {
    quantity: Quantity,
    factor: f64,
}

/// Parses a header name `md_ft`, `inc_deg`, `azi_rad`.
fn parse_column(name: &str, index: usize) -> Result<Column, String> {
    let at = || format!("header column {} `{name}`", index + 1);
    let expected = "expected md_<length unit>, inc_<deg|rad> and azi_<deg|rad> (e.g. md_ft,inc_deg,azi_deg); \
                    TVD, north and east are computed";
    let Some((what, unit)) = name.split_once('_') else {
        return Err(format!("{}: names no unit; {expected}", at()));
    };
    let quantity = match what {
        "md" => Quantity::Md,
        "inc" => Quantity::Inclination,
        "azi" => Quantity::Azimuth,
        _ => return Err(format!("{}: not a survey column; {expected}", at())),
    };
    let factor = match quantity {
        Quantity::Md => match parse_unit_expression(unit, name) {
            Ok((factor, dimension)) if dimension == D::LENGTH => factor,
            _ => return Err(format!("{}: unknown length unit `{unit}` (known: m, ft, in, km)", at())),
        },
        Quantity::Inclination | Quantity::Azimuth => match unit {
            "deg" => PI / 180.0,
            "rad" => 1.0,
            _ => return Err(format!("{}: unknown angle unit `{unit}` (known: deg, rad)", at())),
        },
    };
    Ok(Column { quantity, factor })
}

/// The three columns of a header in MD, inclination, azimuth order: for
/// each, its position in the header and its factor.
fn parse_header(names: &[String]) -> Result<[(usize, f64); 3], String> {
    let mut found: [Option<(usize, f64)>; 3] = [None; 3];
    for (i, name) in names.iter().enumerate() {
        let column = parse_column(name, i)?;
        let slot = &mut found[column.quantity as usize];
        if slot.is_some() {
            return Err(format!(
                "header column {} `{name}`: a second {} column",
                i + 1,
                name.split('_').next().unwrap_or("")
            ));
        }
        *slot = Some((i, column.factor));
    }
    let [Some(md), Some(inc), Some(azi)] = found else {
        let missing: Vec<&str> = ["md_<unit>", "inc_<unit>", "azi_<unit>"]
            .iter()
            .zip(found)
            .filter(|(_, f)| f.is_none())
            .map(|(n, _)| *n)
            .collect();
        return Err(format!("the header has no {} column", missing.join(", no ")));
    };
    Ok([md, inc, azi])
}

/// Turns one row (values in header order) into a station, checking the
/// inclination and azimuth ranges.
fn station(
    row: &str,
    names: &[String],
    header: &[(usize, f64); 3],
    values: &[f64],
) -> Result<(Station, [f64; 3]), String> {
    let cell = |k: usize| Cell { row: row.to_string(), column: names[header[k].0].as_str() };
    let written = [values[header[0].0], values[header[1].0], values[header[2].0]];
    let [md, inclination, azimuth] = [0, 1, 2].map(|k| written[k] * header[k].1);
    if !(0.0..=PI).contains(&inclination) {
        return Err(cell(1).error(format!("inclination {} is outside 0–180°", written[1])));
    }
    if !(0.0..=2.0 * PI).contains(&azimuth) {
        return Err(cell(2).error(format!("azimuth {} is outside 0–360°", written[2])));
    }
    Ok((Station { md, inclination, azimuth }, written))
}

/// Checks the stations as a sequence: at least two, MD strictly increasing.
fn check_sequence(survey: &Survey, rows: &[String]) -> Result<(), String> {
    if survey.stations.len() < 2 {
        return Err(format!("{}: needs at least two stations, found {}", survey.source, survey.stations.len()));
    }
    for (i, pair) in survey.stations.windows(2).enumerate() {
        if pair[1].md <= pair[0].md {
            let cell = Cell { row: rows[i + 1].clone(), column: &survey.columns[0] };
            return Err(cell.error(format!(
                "MD {} is not deeper than the station above ({}): the survey must be monotonic in MD",
                survey.rows[i + 1][0],
                survey.rows[i][0]
            )));
        }
    }
    Ok(())
}

/// How errors name station `i` (0-based) of a survey.
fn row_label(survey: &Survey, i: usize) -> String {
    if survey.source == "inline" {
        format!("`well.survey.stations.{i}` (row {})", i + 1)
    } else {
        format!("{} row {}", survey.source, i + 1)
    }
}

/// The survey must start at the top of the string (MD 0) and end at the bit.
pub(super) fn check_survey_span(survey: &Survey, string_length: f64) -> Result<(), String> {
    let n = survey.stations.len();
    let written_unit = |si: f64, written: f64| -> String {
        let name = &survey.columns[0];
        let unit = name.split_once('_').map_or("", |(_, u)| u);
        if unit == "m" {
            format!("{si:.2} m")
        } else {
            format!("{si:.2} m ({written} {unit})")
        }
    };
    let first = survey.stations[0].md;
    if first.abs() > DEPTH_TOLERANCE {
        return Err(format!(
            "{}, column `{}`: the survey starts at MD {}, {:.2} m below the top of the string (MD 0); \
             add a tie-in station at 0 (e.g. 0,0,0)",
            row_label(survey, 0),
            survey.columns[0],
            written_unit(first, survey.rows[0][0]),
            first
        ));
    }
    let last = survey.stations[n - 1].md;
    let excess = last - string_length;
    if excess.abs() > DEPTH_TOLERANCE {
        let (how, fix) = if excess > 0.0 {
            ("deeper", "the bit must be at the last station: end the survey at the bit or lengthen the string")
        } else {
            ("shallower", "the survey must reach the bit: add stations down to it or shorten the string")
        };
        return Err(format!(
            "{}, column `{}`: the survey ends at MD {}, {:.2} m {how} than the string ({string_length:.2} m); {fix}",
            row_label(survey, n - 1),
            survey.columns[0],
            written_unit(last, survey.rows[n - 1][0]),
            excess.abs()
        ));
    }
    Ok(())
}

/// Reads a survey CSV: a header naming the units, one station per line;
/// blank lines and lines starting with `#` are skipped.
pub(super) fn read_survey_file(base: &Path, written: &str) -> Result<Survey, ConfigError> {
    let path = base.join(written);
    let text =
        crate::text_file::read_text(&path, crate::text_file::MAX_SURVEY_BYTES).map_err(|e| ConfigError::Invalid {
            key: "well.survey".into(),
            reason: format!("cannot read the survey file {}: {e}", path.display()),
        })?;
    read_survey_csv(&path.display().to_string(), &text)
}

/// Parses survey CSV `text`; `source` names it in errors.
pub(super) fn read_survey_csv(source: &str, text: &str) -> Result<Survey, ConfigError> {
    let invalid = |reason: String| ConfigError::Invalid { key: "well.survey".into(), reason };
    let source = source.to_string();
    let mut lines = crate::text_file::strip_bom(text)
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let Some((_, header_line)) = lines.next() else {
        return Err(invalid(format!("{source}: empty file; expected a header such as md_ft,inc_deg,azi_deg")));
    };
    let names: Vec<String> = header_line.split(',').map(|c| c.trim().to_string()).collect();
    let header = parse_header(&names).map_err(|e| invalid(format!("{source}: {e}")))?;
    let mut survey = Survey {
        source: source.clone(),
        columns: header.map(|(i, _)| names[i].clone()),
        rows: Vec::new(),
        stations: Vec::new(),
    };
    let mut row_names = Vec::new();
    for (row, (line_number, line)) in lines.enumerate() {
        let row_name = format!("{source} row {} (line {line_number})", row + 1);
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            return Err(invalid(format!("{row_name}: {} values, the header has {}", cells.len(), names.len())));
        }
        let mut values = Vec::with_capacity(cells.len());
        for (cell, name) in cells.iter().zip(&names) {
            let value: f64 = cell.parse().ok().filter(|v: &f64| v.is_finite()).ok_or_else(|| {
                invalid(Cell { row: row_name.clone(), column: name }.error(format!("{cell:?} is not a finite number")))
            })?;
            values.push(value);
        }
        let (station, written) = station(&row_name, &names, &header, &values).map_err(invalid)?;
        survey.stations.push(station);
        survey.rows.push(written);
        row_names.push(row_name);
    }
    check_sequence(&survey, &row_names).map_err(invalid)?;
    Ok(survey)
}

/// Reads an inline survey table: `columns = ["md_m", "inc_deg", "azi_deg"]`,
/// `stations = [[0, 0, 0], …]` (and `source`, where a CSV survey came from
/// when the resolved config embeds it).
pub(super) fn read_inline_survey(t: &mut TableReader) -> Result<Survey, ConfigError> {
    let invalid = |key: String, reason: String| ConfigError::Invalid { key, reason };
    let source = t.optional_string("source")?.unwrap_or("inline").to_string();
    let names: Vec<String> = match t.raw("columns") {
        Some(Value::Array(items)) => items
            .iter()
            .map(|v| v.as_str().map(str::to_string))
            .collect::<Option<_>>()
            .ok_or_else(|| invalid(t.key_path("columns"), "expected a list of column names (strings)".into()))?,
        Some(_) => {
            return Err(invalid(
                t.key_path("columns"),
                "expected a list such as [\"md_m\", \"inc_deg\", \"azi_deg\"]".into(),
            ))
        }
        None => {
            return Err(ConfigError::Missing {
                key: t.key_path("columns"),
                hint: "the column names with units, e.g. [\"md_ft\", \"inc_deg\", \"azi_deg\"]".into(),
            })
        }
    };
    let header = parse_header(&names).map_err(|e| invalid(t.key_path("columns"), e))?;
    let Some(Value::Array(rows)) = t.raw("stations") else {
        return Err(ConfigError::Missing {
            key: t.key_path("stations"),
            hint: "a list of stations, one [md, inc, azi] list each in the order of `columns`".into(),
        });
    };
    let stations_key = t.key_path("stations");
    let survey_key = stations_key.trim_end_matches(".stations").to_string();
    let mut survey =
        Survey { source, columns: header.map(|(i, _)| names[i].clone()), rows: Vec::new(), stations: Vec::new() };
    let mut row_names = Vec::new();
    for (r, row) in rows.iter().enumerate() {
        let row_name = format!("`{stations_key}.{r}` (row {})", r + 1);
        let values: Vec<f64> = match row {
            Value::Array(cells) if cells.len() == names.len() => {
                cells
                    .iter()
                    .zip(&names)
                    .map(|(cell, name)| match cell {
                        Value::Integer(i) => Ok(*i as f64),
                        Value::Float(f) if f.is_finite() => Ok(*f),
                        other => Err(Cell { row: row_name.clone(), column: name }
                            .error(format!("{other} is not a finite number"))),
                    })
                    .collect::<Result<_, _>>()
                    .map_err(|e| invalid(survey_key.clone(), e))?
            }
            _ => return Err(invalid(survey_key, format!("{row_name}: expected a list of {} numbers", names.len()))),
        };
        let (station, written) =
            station(&row_name, &names, &header, &values).map_err(|e| invalid(survey_key.clone(), e))?;
        survey.stations.push(station);
        survey.rows.push(written);
        row_names.push(row_name);
    }
    check_sequence(&survey, &row_names).map_err(|e| invalid(survey_key, e))?;
    Ok(survey)
}

/// Replaces `well.survey` in the resolved config by the stations it read,
/// inline, so the config stored with a result needs no other file.
pub(crate) fn embed_survey(root: &mut toml::Table, survey: &Survey) {
    let mut table = toml::Table::new();
    table.insert("source".into(), Value::String(survey.source.clone()));
    table.insert("columns".into(), Value::Array(survey.columns.iter().cloned().map(Value::String).collect()));
    let rows = survey.rows.iter().map(|row| Value::Array(row.iter().map(|v| Value::Float(*v)).collect())).collect();
    table.insert("stations".into(), Value::Array(rows));
    if let Some(Value::Table(well)) = root.get_mut("well") {
        well.insert("survey".into(), Value::Table(table));
    }
}
