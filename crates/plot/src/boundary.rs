//! A curve given by the user over a sweep's heat map (`plot --boundary
//! FILE.csv`), e.g. the linear stability boundary `bitbounce stability`
//! finds: a CSV file whose header names the map's two varied keys (either
//! order, e.g. `bit.rpm,bit.wob`), then one point a line in the sweep's
//! stored units (SI, rpm for `bit.rpm`); a blank line (or a `nan` value)
//! ends one piece of the curve and starts the next, `#` lines are comments.
//! The points are placed in the map's cell units by piecewise-linear
//! interpolation of each axis's case values (extrapolated past the end
//! cells), so a curve drawn on the dimensional map lands on the same cells
//! of the dimensionless one. Every fault names the file and the line.

use std::path::Path;

use crate::heatmap::Overlay;
use crate::PlotError;

/// Default legend entry of the curve.
pub(crate) const DEFAULT_LABEL: &str = "linear stability boundary";

fn bad(path: &Path, reason: String) -> PlotError {
    PlotError::Option(format!("--boundary {}: {reason}", path.display()))
}

/// The curve's pieces, as (x, y) in the stored units of keys `x_key` and
/// `y_key`.
pub(crate) fn read(path: &Path, x_key: &str, y_key: &str) -> Result<Vec<Vec<(f64, f64)>>, PlotError> {
    let text = std::fs::read_to_string(path).map_err(|e| bad(path, format!("cannot read it: {e}")))?;
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim_start().starts_with('#'));
    let header = loop {
        match lines.next() {
            Some((_, l)) if l.trim().is_empty() => continue,
            Some((n, l)) => break (n + 1, l),
            None => return Err(bad(path, format!("empty; expected a header {x_key},{y_key} and points"))),
        }
    };
    let names: Vec<&str> = header.1.split(',').map(str::trim).collect();
    let swapped = match names.as_slice() {
        [a, b] if *a == x_key && *b == y_key => false,
        [a, b] if *a == y_key && *b == x_key => true,
        _ => {
            return Err(bad(
                path,
                format!(
                    "line {}: the header {:?} must name the map's two varied keys, {x_key},{y_key}",
                    header.0,
                    header.1.trim()
                ),
            ))
        }
    };
    let mut pieces = vec![Vec::new()];
    for (n, line) in lines {
        if line.trim().is_empty() {
            pieces.push(Vec::new());
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let values: Vec<f64> = match fields.as_slice() {
            [a, b] => [a, b]
                .iter()
                .map(|f| f.parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| bad(path, format!("line {}: {:?} is not two numbers", n + 1, line.trim())))?,
            _ => {
                return Err(bad(path, format!("line {}: {:?} is not two comma-separated numbers", n + 1, line.trim())))
            }
        };
        let (x, y) = if swapped { (values[1], values[0]) } else { (values[0], values[1]) };
        if x.is_nan() || y.is_nan() {
            pieces.push(Vec::new());
        } else if !(x.is_finite() && y.is_finite()) {
            return Err(bad(path, format!("line {}: {:?} is not finite", n + 1, line.trim())));
        } else {
            pieces.last_mut().expect("one piece at least").push((x, y));
        }
    }
    pieces.retain(|p| !p.is_empty());
    if pieces.iter().all(|p| p.len() < 2) {
        return Err(bad(path, "no piece of two points or more: nothing to draw".into()));
    }
    Ok(pieces)
}

/// The position of `value` in cell units along an axis whose cells hold
/// `cells` (monotone; at least two): piecewise linear, extrapolated from
/// the end cells.
pub(crate) fn cell_position(cells: &[f64], value: f64) -> f64 {
    let last = cells.len() - 1;
    let segment = (0..last)
        .find(|&k| {
            let (a, b) = (cells[k], cells[k + 1]);
            (a.min(b)..=a.max(b)).contains(&value)
        })
        .unwrap_or_else(|| {
            // Past an end: the segment at the end nearer the value.
            let near_first = (value - cells[0]).abs() < (value - cells[last]).abs();
            if near_first {
                0
            } else {
                last - 1
            }
        });
    let (a, b) = (cells[segment], cells[segment + 1]);
    segment as f64 + (value - a) / (b - a)
}

/// The curve of `path` over a map whose columns hold `x_cells` of key
/// `x_key` and rows `y_cells` of `y_key` (stored units), as an overlay
/// labelled `label`.
pub(crate) fn overlay(
    path: &Path,
    label: &str,
    (x_key, x_cells): (&str, &[f64]),
    (y_key, y_cells): (&str, &[f64]),
) -> Result<Overlay, PlotError> {
    for (key, cells) in [(x_key, x_cells), (y_key, y_cells)] {
        let monotone = cells.windows(2).all(|w| w[1] > w[0]) || cells.windows(2).all(|w| w[1] < w[0]);
        if cells.len() < 2 || !monotone || cells.iter().any(|v| !v.is_finite()) {
            return Err(bad(
                path,
                format!(
                    "the map's {key} axis is not two or more distinct numeric values in order: no place for a curve"
                ),
            ));
        }
    }
    let pieces = read(path, x_key, y_key)?;
    let lines = pieces
        .into_iter()
        .map(|piece| piece.into_iter().map(|(x, y)| (cell_position(x_cells, x), cell_position(y_cells, y))).collect())
        .collect();
    Ok(Overlay { lines, label: label.to_owned() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_interpolate_and_extrapolate_the_cells() {
        let cells = [40.0, 60.0, 100.0];
        assert_eq!(cell_position(&cells, 40.0), 0.0);
        assert_eq!(cell_position(&cells, 50.0), 0.5);
        assert_eq!(cell_position(&cells, 80.0), 1.5);
        // Past the ends, the end segments' spacing.
        assert_eq!(cell_position(&cells, 30.0), -0.5);
        assert_eq!(cell_position(&cells, 120.0), 2.5);
        // Descending cells.
        assert_eq!(cell_position(&[3.0, 2.0, 1.0], 1.5), 1.5);
    }

    #[test]
    fn the_csv_reads_in_pieces_either_column_order() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("b.csv");
        std::fs::write(&path, "# critical WOB\nbit.wob,bit.rpm\n1,10\n2,20\n\n3,30\n4,40\nnan,nan\n5,50\n").unwrap();
        let pieces = read(&path, "bit.rpm", "bit.wob").unwrap();
        assert_eq!(pieces, vec![vec![(10.0, 1.0), (20.0, 2.0)], vec![(30.0, 3.0), (40.0, 4.0)], vec![(50.0, 5.0)]]);
        for (text, says) in [
            ("bit.rpm,bit.mass\n1,2\n3,4\n", "header"),
            ("bit.rpm,bit.wob\n1,x\n3,4\n", "line 2"),
            ("bit.rpm,bit.wob\n1,2,3\n", "line 2"),
            ("bit.rpm,bit.wob\n1,2\n", "nothing to draw"),
            ("", "empty"),
        ] {
            std::fs::write(&path, text).unwrap();
            let error = read(&path, "bit.rpm", "bit.wob").unwrap_err().to_string();
            assert!(error.contains(says) && error.contains("b.csv"), "{text:?}: {error}");
        }
    }
}
