//! The dimensionless regime map of an RGD sweep (`plot --dimensionless`):
//! a heat map over `bit.rpm` and `bit.wob` drawn in the groups of
//! Richard, Germay & Detournay (2007) that `bitbounce check` prints — the
//! scaled speed `ω₀t_*` for `bit.rpm` and the scaled depth of cut
//! `δ₀ = d₀/L_*` for `bit.wob` — read from the cases' own
//! `/sweep/scaled_speed` and `/sweep/scaled_depth_of_cut` (the sweep
//! computes them with `check`'s code). Each group must depend on its own
//! axis alone (t_* and L_* are the string's and the rock's): a sweep where
//! it does not (another key varied) is refused, not drawn on a wrong axis.

use crate::source::Source;
use crate::PlotError;

/// The group of a varied key: (dataset, axis label).
fn group(key: &str) -> Option<(&'static str, &'static str)> {
    match key {
        "bit.rpm" => Some(("/sweep/scaled_speed", "scaled speed ω₀t_*")),
        "bit.wob" => Some(("/sweep/scaled_depth_of_cut", "scaled depth of cut δ₀ = d₀/L_*")),
        _ => None,
    }
}

/// The label and the cell values of the axis of `key` (`count` cells;
/// `others` cells along the other axis), `case(j, k)` the case at cell j
/// of this axis and k of the other.
pub(crate) fn axis(
    source: &Source,
    key: &str,
    count: usize,
    others: usize,
    case: &dyn Fn(usize, usize) -> usize,
) -> Result<(String, Vec<f64>), PlotError> {
    let option = |reason: String| PlotError::Option(format!("--dimensionless: {reason}"));
    let Some((dataset, label)) = group(key) else {
        return Err(option(format!(
            "{} varies {key}; the dimensionless map is over bit.rpm (ω₀t_*) and bit.wob (δ₀)",
            source.path().display()
        )));
    };
    if !source.has(dataset) {
        return Err(option(format!(
            "{} has no {dataset} (a sweep of bit.model = \"rgd\" made by this version stores it)",
            source.path().display()
        )));
    }
    let values = source.series(dataset)?;
    let cell = |j: usize, k: usize| values.get(case(j, k)).copied().unwrap_or(f64::NAN);
    let axis: Vec<f64> = (0..count).map(|j| cell(j, 0)).collect();
    for (j, &v) in axis.iter().enumerate() {
        if !v.is_finite() {
            return Err(option(format!(
                "{dataset} in {} is not a number: not a sweep of bit.model = \"rgd\" (no dimensionless groups)",
                source.path().display()
            )));
        }
        // Rounding only: the same products of the same inputs (1e-12).
        let same = (0..others).all(|k| (cell(j, k) - v).abs() <= 1e-12 * v.abs());
        if !same {
            return Err(option(format!(
                "{dataset} in {} is not a function of {key} alone: no dimensionless axis",
                source.path().display()
            )));
        }
    }
    Ok((label.to_owned(), axis))
}
