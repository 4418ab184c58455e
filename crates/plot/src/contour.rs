//! Contour lines of a gridded function by marching squares: each grid
//! square whose corners straddle the level gets one segment (two at a
//! saddle, split by the square's mean), the crossings placed by linear
//! interpolation along the square's edges; segments sharing an edge crossing
//! are joined into polylines — closed where the line closes, open where it
//! meets the grid's border or a square with a missing (non-finite) corner.

use std::collections::HashMap;

/// A gridded function: `values[row * xs.len() + column]`, the value at
/// `(xs[column], ys[row])`; non-finite values are missing.
pub(crate) struct Grid<'a> {
    pub xs: &'a [f64],
    pub ys: &'a [f64],
    pub values: &'a [f64],
}

/// Edge sides of a square, counter-clockwise from the bottom.
#[derive(Clone, Copy)]
enum Side {
    Bottom,
    Right,
    Top,
    Left,
}

/// The segments of a square of corner case `case` (bit 0 bottom-left, 1
/// bottom-right, 2 top-right, 3 top-left set where the corner is above the
/// level); `centre_above` splits the saddles 5 and 10.
fn segments(case: u8, centre_above: bool) -> &'static [(Side, Side)] {
    use Side::*;
    match case {
        1 | 14 => &[(Left, Bottom)],
        2 | 13 => &[(Bottom, Right)],
        3 | 12 => &[(Left, Right)],
        4 | 11 => &[(Right, Top)],
        6 | 9 => &[(Bottom, Top)],
        7 | 8 => &[(Left, Top)],
        5 if centre_above => &[(Bottom, Right), (Top, Left)],
        5 => &[(Left, Bottom), (Right, Top)],
        10 if centre_above => &[(Left, Bottom), (Right, Top)],
        10 => &[(Bottom, Right), (Top, Left)],
        _ => &[],
    }
}

impl Grid<'_> {
    fn value(&self, column: usize, row: usize) -> f64 {
        self.values[row * self.xs.len() + column]
    }

    /// Key of a square's side: edges are numbered `2·(row·nx + column)` for
    /// the horizontal edge right of node (column, row) and `+1` for the
    /// vertical edge above it, so neighbouring squares share the number.
    fn edge_key(&self, column: usize, row: usize, side: Side) -> usize {
        let node = |c: usize, r: usize| 2 * (r * self.xs.len() + c);
        match side {
            Side::Bottom => node(column, row),
            Side::Top => node(column, row + 1),
            Side::Left => node(column, row) + 1,
            Side::Right => node(column + 1, row) + 1,
        }
    }

    /// Where `level` crosses a square's side, by linear interpolation.
    fn crossing(&self, column: usize, row: usize, side: Side, level: f64) -> (f64, f64) {
        let ((c0, r0), (c1, r1)) = match side {
            Side::Bottom => ((column, row), (column + 1, row)),
            Side::Top => ((column, row + 1), (column + 1, row + 1)),
            Side::Left => ((column, row), (column, row + 1)),
            Side::Right => ((column + 1, row), (column + 1, row + 1)),
        };
        let (v0, v1) = (self.value(c0, r0), self.value(c1, r1));
        let t = ((level - v0) / (v1 - v0)).clamp(0.0, 1.0);
        let (x0, y0, x1, y1) = (self.xs[c0], self.ys[r0], self.xs[c1], self.ys[r1]);
        (x0 + t * (x1 - x0), y0 + t * (y1 - y0))
    }
}

/// The contour lines `value = level` of `grid`, as polylines (a closed one
/// ends at its first point).
pub(crate) fn contour_lines(grid: &Grid<'_>, level: f64) -> Vec<Vec<(f64, f64)>> {
    let (nx, ny) = (grid.xs.len(), grid.ys.len());
    if nx < 2 || ny < 2 || grid.values.len() != nx * ny || !level.is_finite() {
        return Vec::new();
    }
    let mut points: HashMap<usize, (f64, f64)> = HashMap::new();
    let mut links: HashMap<usize, Vec<usize>> = HashMap::new();
    for row in 0..ny - 1 {
        for column in 0..nx - 1 {
            let corners = [
                grid.value(column, row),
                grid.value(column + 1, row),
                grid.value(column + 1, row + 1),
                grid.value(column, row + 1),
            ];
            if !corners.iter().all(|v| v.is_finite()) {
                continue;
            }
            let case = corners.iter().enumerate().fold(0u8, |c, (bit, &v)| c | (u8::from(v > level) << bit));
            let centre_above = corners.iter().sum::<f64>() / 4.0 > level;
            for &(a, b) in segments(case, centre_above) {
                let (ka, kb) = (grid.edge_key(column, row, a), grid.edge_key(column, row, b));
                points.entry(ka).or_insert_with(|| grid.crossing(column, row, a, level));
                points.entry(kb).or_insert_with(|| grid.crossing(column, row, b, level));
                links.entry(ka).or_default().push(kb);
                links.entry(kb).or_default().push(ka);
            }
        }
    }
    chain(&points, &mut links)
}

/// Joins the linked crossings into polylines: open ones from their ends
/// first, then the closed loops that remain. Keys are visited in order, so
/// the result does not depend on the hash order.
fn chain(points: &HashMap<usize, (f64, f64)>, links: &mut HashMap<usize, Vec<usize>>) -> Vec<Vec<(f64, f64)>> {
    let mut keys: Vec<usize> = links.keys().copied().collect();
    keys.sort_unstable();
    let ends: Vec<usize> = keys.iter().copied().filter(|k| links[k].len() == 1).collect();
    let mut lines = Vec::new();
    for start in ends.into_iter().chain(keys) {
        if links.get(&start).is_none_or(Vec::is_empty) {
            continue;
        }
        let mut line = vec![points[&start]];
        let mut here = start;
        while let Some(next) = links.get_mut(&here).and_then(Vec::pop) {
            if let Some(back) = links.get_mut(&next) {
                if let Some(i) = back.iter().position(|&k| k == here) {
                    back.swap_remove(i);
                }
            }
            line.push(points[&next]);
            here = next;
        }
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis(n: usize, from: f64, to: f64) -> Vec<f64> {
        (0..n).map(|i| from + (to - from) * i as f64 / (n - 1) as f64).collect()
    }

    fn sample(xs: &[f64], ys: &[f64], f: impl Fn(f64, f64) -> f64) -> Vec<f64> {
        ys.iter().flat_map(|&y| xs.iter().map(move |&x| (x, y))).map(|(x, y)| f(x, y)).collect()
    }

    /// The unit circle of `x² + y²` on a 41 × 41 grid over ±2 (h = 0.1): one
    /// closed line, every point within the interpolation error h²/4 of it,
    /// going all the way round.
    #[test]
    fn a_circle_is_one_closed_line_on_the_circle() {
        let (xs, ys) = (axis(41, -2.0, 2.0), axis(41, -2.0, 2.0));
        let values = sample(&xs, &ys, |x, y| x * x + y * y);
        let lines = contour_lines(&Grid { xs: &xs, ys: &ys, values: &values }, 1.0);
        assert_eq!(lines.len(), 1);
        let line = &lines[0];
        assert_eq!(line.first(), line.last(), "closed");
        assert!(line.len() > 40, "{} points", line.len());
        for &(x, y) in line {
            assert!(((x * x + y * y).sqrt() - 1.0).abs() < 0.0025, "({x}, {y})");
        }
        let angles: Vec<f64> = line.iter().map(|&(x, y)| y.atan2(x)).collect();
        assert!(
            angles.iter().any(|a| *a > 3.0) && angles.iter().any(|a| *a < -3.0) && angles.iter().any(|a| a.abs() < 0.1)
        );
    }

    /// A linear function's contour is exact: `x + 0.3 y = 0.5`, one open line
    /// from border to border; a missing value cuts it in two.
    #[test]
    fn a_plane_gives_an_exact_open_line_cut_by_missing_values() {
        let (xs, ys) = (axis(11, 0.0, 1.0), axis(7, 0.0, 1.0));
        let mut values = sample(&xs, &ys, |x, y| x + 0.3 * y);
        let grid = Grid { xs: &xs, ys: &ys, values: &values };
        let lines = contour_lines(&grid, 0.5);
        assert_eq!(lines.len(), 1);
        for &(x, y) in &lines[0] {
            assert!((x + 0.3 * y - 0.5).abs() < 1e-12);
        }
        let (first, last) = (lines[0][0], *lines[0].last().unwrap());
        let ys_at_ends = [first.1.min(last.1), first.1.max(last.1)];
        assert_eq!(ys_at_ends, [0.0, 1.0], "border to border");
        // No crossing: nothing; too small a grid: nothing.
        assert!(contour_lines(&grid, 5.0).is_empty());
        assert!(contour_lines(&Grid { xs: &xs[..1], ys: &ys, values: &values[..7] }, 0.5).is_empty());
        // A NaN at the line's crossing of the middle row.
        values[3 * 11 + 4] = f64::NAN;
        let lines = contour_lines(&Grid { xs: &xs, ys: &ys, values: &values }, 0.5);
        assert_eq!(lines.len(), 2);
    }

    /// A saddle `x·y` at level 0.1 over ±1: two separate branches (the
    /// centre, 0, is below), each open, none crossing the other quadrants.
    #[test]
    fn a_saddle_splits_by_its_centre() {
        let (xs, ys) = (axis(2, -1.0, 1.0), axis(2, -1.0, 1.0));
        let values = sample(&xs, &ys, |x, y| x * y);
        let lines = contour_lines(&Grid { xs: &xs, ys: &ys, values: &values }, 0.1);
        assert_eq!(lines.len(), 2);
        for line in &lines {
            assert!(line.iter().all(|&(x, y)| x * y >= 0.0), "{line:?}");
        }
    }
}
