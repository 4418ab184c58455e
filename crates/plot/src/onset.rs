//! The linear lift-off onset on a sweep's heat map: the contour
//! `liftoff_onset_ratio = 1` (the bit-held linear model's contact-force
//! amplitude equals the static WOB0, `|ΔWOB|·a0 = WOB0`) drawn over the
//! cells, from the fine grid `bitbounce sweep` stores in
//! `/sweep/analytic/onset_grid/` (attributes `varied`, `shape`, `level`;
//! `cell_index/<key>` the points' positions in cell units,
//! `liftoff_onset_ratio` first key slowest), or, in a file without one, from
//! the cells' own `/sweep/analytic/liftoff_onset_ratio`.

use crate::contour::{contour_lines, Grid};
use crate::heatmap::Overlay;
use crate::source::{read_error, Source};
use crate::ticks::{finite_extent, short_number};
use crate::PlotError;

const GRID: &str = "/sweep/analytic/onset_grid";
const CELLS: &str = "/sweep/analytic/liftoff_onset_ratio";

/// The legend entry of the onset contour.
pub(crate) const LABEL: &str = "linear onset |ΔWOB|·a0 = WOB0";

fn malformed(source: &Source, reason: String) -> PlotError {
    PlotError::Malformed { path: source.path().to_path_buf(), reason }
}

/// The ratio on the heat map's grid: positions along x (columns) and y
/// (rows) in cell units and `values[row * xs.len() + column]`.
struct Ratio {
    xs: Vec<f64>,
    ys: Vec<f64>,
    values: Vec<f64>,
    level: f64,
}

/// The fine grid, if the file has one over the keys `x` and `y` (either order).
fn fine_grid(source: &Source, x: &str, y: &str) -> Result<Option<Ratio>, PlotError> {
    let ratio = format!("{GRID}/liftoff_onset_ratio");
    if !source.has(&ratio) {
        return Ok(None);
    }
    let attribute = |name: &str| {
        source
            .reader
            .attribute_string(GRID, name)
            .map_err(|e| read_error(source.path(), &format!("{GRID} attribute {name}"), e))
    };
    let keys: Vec<String> = attribute("varied")?.split(',').map(|k| k.trim().to_owned()).collect();
    let transposed = match keys.as_slice() {
        [a, b] if a == x && b == y => false,
        [a, b] if a == y && b == x => true,
        _ => return Ok(None),
    };
    let level = source.reader.attribute_f64(GRID, "level").unwrap_or(1.0);
    let axis = |key: &str| -> Result<Vec<f64>, PlotError> {
        let path = format!("{GRID}/cell_index/{key}");
        if !source.has(&path) {
            return Err(malformed(source, format!("{GRID} varies {key} but has no {path}")));
        }
        source.series(&path)
    };
    let (xs, ys) = (axis(x)?, axis(y)?);
    let stored = source.series(&ratio)?;
    if stored.len() != xs.len() * ys.len() {
        return Err(malformed(
            source,
            format!("{ratio} has {} values for a {} × {} grid", stored.len(), xs.len(), ys.len()),
        ));
    }
    // Stored first key slowest; wanted row (y) slowest.
    let values = (0..ys.len())
        .flat_map(|row| (0..xs.len()).map(move |column| (row, column)))
        .map(|(row, column)| if transposed { stored[row * xs.len() + column] } else { stored[column * ys.len() + row] })
        .collect();
    Ok(Some(Ratio { xs, ys, values, level }))
}

/// The onset contour over the heat map whose columns are `x_key` (`columns`
/// of them) and rows `y_key`; `cells` reorders the per-case values into the
/// map's rows. `None` when the file has no onset ratio.
pub(crate) fn overlay(
    source: &Source,
    (x_key, columns): (&str, usize),
    (y_key, rows): (&str, usize),
    cells: &dyn Fn(&[f64]) -> Vec<f64>,
) -> Result<Option<Overlay>, PlotError> {
    let ratio = match fine_grid(source, x_key, y_key)? {
        Some(ratio) => ratio,
        None if source.has(CELLS) => {
            let values = source.series(CELLS)?;
            if values.len() != columns * rows {
                return Err(malformed(
                    source,
                    format!("{CELLS} has {} values for {} cases", values.len(), columns * rows),
                ));
            }
            Ratio {
                xs: (0..columns).map(|c| c as f64).collect(),
                ys: (0..rows).map(|r| r as f64).collect(),
                values: cells(&values),
                level: 1.0,
            }
        }
        None => return Ok(None),
    };
    let lines = contour_lines(&Grid { xs: &ratio.xs, ys: &ratio.ys, values: &ratio.values }, ratio.level);
    let label = if lines.is_empty() {
        match finite_extent(ratio.values.iter().copied()) {
            Some((lo, hi)) => {
                format!("{LABEL}: not in the map (|ΔWOB|·a0/WOB0 = {} … {})", short_number(lo), short_number(hi))
            }
            None => format!("{LABEL}: no analytic values"),
        }
    } else {
        LABEL.to_owned()
    };
    Ok(Some(Overlay { lines, label }))
}

/// The legend entry of the shaded lift-off spans of a line figure.
pub(crate) const SPANS_LABEL: &str = "linear lift-off: |ΔWOB|·a0 ≥ WOB0";

/// The x intervals where the curve `points` (x ascending) is at or above
/// `level`, crossings placed by linear interpolation between neighbours;
/// points with a non-finite coordinate break the curve.
pub(crate) fn spans_above(points: &[(f64, f64)], level: f64) -> Vec<(f64, f64)> {
    let mut spans = Vec::new();
    let mut start: Option<f64> = None;
    let mut previous: Option<(f64, f64)> = None;
    for &(x, y) in points {
        if !(x.is_finite() && y.is_finite()) {
            if let (Some(s), Some((px, _))) = (start.take(), previous) {
                spans.push((s, px));
            }
            previous = None;
            continue;
        }
        let above = y >= level;
        match (previous, start) {
            (None, _) if above => start = Some(x),
            (Some((px, py)), None) if above => start = Some(px + (level - py) / (y - py) * (x - px)),
            (Some((px, py)), Some(s)) if !above => {
                spans.push((s, px + (level - py) / (y - py) * (x - px)));
                start = None;
            }
            _ => {}
        }
        previous = Some((x, y));
    }
    if let (Some(s), Some((px, _))) = (start, previous) {
        spans.push((s, px));
    }
    spans
}

#[cfg(test)]
mod tests {
    use super::spans_above;

    #[test]
    fn spans_cross_where_the_lines_do() {
        // y = 2 − |x − 2| on 0 … 4 is ≥ 1.5 on 1.5 … 2.5 (exact for a piecewise-linear curve).
        let points: Vec<(f64, f64)> = (0..=8).map(|i| f64::from(i) / 2.0).map(|x| (x, 2.0 - (x - 2.0).abs())).collect();
        assert_eq!(spans_above(&points, 1.5), vec![(1.5, 2.5)]);
        // Crossing between samples: y = x on 0, 1, 2 crosses 0.25 at 0.25; above to the end.
        assert_eq!(spans_above(&[(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)], 0.25), vec![(0.25, 2.0)]);
        // Above from the start, a NaN breaks the span, then two more.
        let broken = [(0.0, 2.0), (1.0, 2.0), (2.0, f64::NAN), (3.0, 0.0), (4.0, 2.0), (5.0, 0.0)];
        assert_eq!(spans_above(&broken, 1.0), vec![(0.0, 1.0), (3.5, 4.5)]);
        assert!(spans_above(&[(0.0, 0.0), (1.0, 0.5)], 1.0).is_empty());
    }
}
