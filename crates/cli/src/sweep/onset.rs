//! The linear lift-off onset of a sweep (issue 5, lift-off maps): the
//! analytic ratio `|ΔF|/WOB0` of every case
//! ([`bitbounce_analytic::lift_off_onset_ratio`]: above 1 the linear,
//! bit-held model's contact force turns tensile once a period), and, over
//! two varied parameters, the same ratio on a grid finer than the cells, so a
//! map can draw the onset `ratio = 1` as a contour from the file alone.
//!
//! The fine grid lies in cell units: position `p` along an axis is the
//! value interpolated piecewise-linearly between the cells' values (`p = j`
//! is value `j`), from the first cell's edge `p = −½` to the last's `n − ½`
//! (extrapolated by the end spacing). An axis whose values are not all
//! numeric (`rigid`, words) or are plain numbers (counts such as
//! `bit.lobes`) is not refined: its grid is the cells' own values.

use crate::sweep::spec::Varied;
use bitbounce_analytic::lift_off_onset_ratio;
use bitbounce_model::units::parse_quantity;
use bitbounce_model::{load_str_in, Model};
use rayon::prelude::*;
use std::path::Path;

/// Doc attribute of the per-case ratio.
pub const RATIO_DOC: &str = "linear lift-off onset ratio |dF|/WOB0 of the case: the steady amplitude of the \
    dynamic contact force of the linear model with the bit held on the rock (bonded: the WOB fluctuation \
    -N(L); unilateral: the bit body on the rock spring), over the static WOB0; > 1: the linear model predicts \
    lift-off; linear in the excitation amplitude a0";

/// Doc attribute of the onset grid.
pub const GRID_DOC: &str = "liftoff_onset_ratio on a grid finer than the sweep's cells, for the onset contour \
    ratio = 1 on a map; first key slowest; cell_index/<key> is each point's position in cell units (0 = the \
    first value's cell centre, -0.5 its edge), parameters/<key> its value in SI";

/// Fine points per cell along a refined axis, at most.
pub const MAX_REFINEMENT: usize = 8;

/// Most points an onset grid takes (the refinement is lowered to fit).
pub const MAX_GRID_POINTS: usize = 250_000;

/// The linear onset ratio of one case, NaN where the analytic solution
/// does not exist (an undamped resonance, overflow).
pub fn onset_ratio(model: &Model) -> f64 {
    lift_off_onset_ratio(model).unwrap_or(f64::NAN)
}

/// One axis of the fine grid.
#[derive(Debug, Clone, PartialEq)]
pub struct GridAxis {
    pub key: String,
    /// SI units of [`GridAxis::values`].
    pub units: String,
    /// Value at each point, SI (+∞ for words such as `rigid`).
    pub values: Vec<f64>,
    /// Position of each point in cell units.
    pub cells: Vec<f64>,
    /// The `--set` value of each point.
    texts: Vec<String>,
    /// Points per cell (1: not refined).
    pub refinement: usize,
}

/// The onset ratio over two parameters, first key slowest.
#[derive(Debug, Clone, PartialEq)]
pub struct OnsetGrid {
    pub axes: [GridAxis; 2],
    /// `ratio[i * axes[1].values.len() + j]`.
    pub ratio: Vec<f64>,
}

/// Whether an axis of cell values `si` (SI `units`) can be refined: plain
/// numbers other than the rotary speed (counts) and words cannot, and the
/// SI text must read back as the same value.
fn refinable(si: &[f64], units: &str) -> bool {
    let numeric = si.len() >= 2 && si.iter().all(|v| v.is_finite());
    let counts = units == "1";
    numeric && !counts && (units == "rpm" || parse_quantity(&si_text(si[0], units)).is_ok_and(|q| q.value == si[0]))
}

/// The `--set` value of `value` (SI) in `units`: a plain number for RPM.
fn si_text(value: f64, units: &str) -> String {
    if units == "rpm" {
        format!("{value}")
    } else {
        format!("{value} {units}")
    }
}

/// Piecewise-linear value at cell position `p` of the cell values `si`
/// (at least two), extrapolated by the end spacing.
fn interpolate(si: &[f64], p: f64) -> f64 {
    let last = si.len() - 1;
    let i = (p.floor().max(0.0) as usize).min(last - 1);
    si[i] + (p - i as f64) * (si[i + 1] - si[i])
}

/// The fine axis of `varied` with `refinement` points per cell.
fn axis(varied: &Varied, refinement: usize) -> GridAxis {
    let (si, units) = varied.si_values();
    if refinement <= 1 || !refinable(&si, &units) {
        let cells = (0..si.len()).map(|j| j as f64).collect();
        return GridAxis {
            key: varied.key.clone(),
            units,
            values: si,
            cells,
            texts: varied.values.clone(),
            refinement: 1,
        };
    }
    let n = si.len() * refinement;
    let cells: Vec<f64> = (0..=n).map(|k| -0.5 + k as f64 / refinement as f64).collect();
    let values: Vec<f64> = cells.iter().map(|&p| interpolate(&si, p)).collect();
    let texts = values.iter().map(|&v| si_text(v, &units)).collect();
    GridAxis { key: varied.key.clone(), units, values, cells, texts, refinement }
}

/// The refinement (even, so the cell centres are grid points) that keeps
/// the grid of `counts` cells within [`MAX_GRID_POINTS`].
pub fn refinement(counts: [usize; 2]) -> usize {
    (2..=MAX_REFINEMENT)
        .rev()
        .step_by(2)
        .find(|&r| (counts[0] * r + 1) * (counts[1] * r + 1) <= MAX_GRID_POINTS)
        .unwrap_or(1)
}

/// The onset grid of a two-parameter sweep of the config `text` (file
/// `origin`, relative files under `base_dir`) with `overrides` under every
/// case; `None` unless exactly two parameters vary or when no point has a
/// ratio. Points whose values make no valid model (a negative RPM past the
/// first cell's edge, …) are NaN. Runs on the current rayon pool.
pub fn onset_grid(
    text: &str,
    origin: &str,
    base_dir: &Path,
    overrides: &[String],
    varied: &[Varied],
) -> Option<OnsetGrid> {
    let [first, second] = varied else { return None };
    let r = refinement([first.values.len(), second.values.len()]);
    let axes = [axis(first, r), axis(second, r)];
    let columns = axes[1].values.len();
    let ratio: Vec<f64> = (0..axes[0].values.len() * columns)
        .into_par_iter()
        .map(|k| {
            let mut all = overrides.to_vec();
            all.push(format!("{}={}", axes[0].key, axes[0].texts[k / columns]));
            all.push(format!("{}={}", axes[1].key, axes[1].texts[k % columns]));
            load_str_in(text, origin, base_dir, &all).map_or(f64::NAN, |loaded| onset_ratio(&loaded.model))
        })
        .collect();
    ratio.iter().any(|v| v.is_finite()).then_some(OnsetGrid { axes, ratio })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::spec::parse_vary;

    #[test]
    fn axes_refine_numeric_values_to_the_cell_edges() {
        let rpm = axis(&parse_vary("bit.rpm=60:100:20").unwrap(), 4);
        assert_eq!(rpm.cells.len(), 13);
        assert_eq!((rpm.cells[0], rpm.cells[12]), (-0.5, 2.5));
        assert_eq!((rpm.values[0], rpm.values[2], rpm.values[6], rpm.values[12]), (50.0, 60.0, 80.0, 110.0));
        assert_eq!(rpm.texts[1], "55");
        let wob = axis(&parse_vary("bit.wob=100 kN,150 kN,250 kN").unwrap(), 2);
        // 100, 150 kN apart by 50; 150, 250 by 100: each cell interval its own spacing.
        assert_eq!(wob.values, [75e3, 100e3, 125e3, 150e3, 200e3, 250e3, 300e3]);
        assert_eq!(wob.texts[0], "75000 N");
        let words = axis(&parse_vary("shock_sub.stiffness=20000 lbf/in,rigid").unwrap(), 8);
        assert_eq!((words.refinement, words.cells.clone()), (1, vec![0.0, 1.0]));
        assert_eq!(words.texts, ["20000 lbf/in", "rigid"]);
        let lobes = axis(&parse_vary("bit.lobes=1,2,3").unwrap(), 8);
        assert_eq!(lobes.refinement, 1);
    }

    #[test]
    fn refinement_fits_the_point_budget() {
        assert_eq!(refinement([4, 3]), 8);
        assert_eq!(refinement([40, 40]), 8);
        assert_eq!(refinement([100, 100]), 4);
        assert_eq!(refinement([1000, 1000]), 1);
    }
}
