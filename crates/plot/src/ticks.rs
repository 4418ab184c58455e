//! Axis ranges and tick labels: a little padding around the data, and tick
//! numbers printed with as many decimals as their spacing needs (`0.5`, `1.0`,
//! `1.5`, not `1.0000000002`), in exponent form only when very large or small.

/// The smallest and largest finite values, if any.
pub(crate) fn finite_extent(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values.into_iter().filter(|v| v.is_finite()).fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// Largest axis end: beyond it `hi − lo` and plotters' tick arithmetic
/// overflow to infinity (its tick search then never ends). Data past it is
/// drawn at the frame's edge.
pub(crate) const AXIS_LIMIT: f64 = f64::MAX / 8.0;

/// `extent` widened by `fraction` of its span on each side; a single value gets
/// a span of its own size (or ±1 around zero). Ends are kept within
/// ±[`AXIS_LIMIT`] (after padding: ±4·AXIS_LIMIT at most for `fraction` ≤ 1).
pub(crate) fn padded((lo, hi): (f64, f64), fraction: f64) -> (f64, f64) {
    let (lo, hi) = (lo.clamp(-AXIS_LIMIT, AXIS_LIMIT), hi.clamp(-AXIS_LIMIT, AXIS_LIMIT));
    let span = hi - lo;
    if span > f64::EPSILON * lo.abs().max(hi.abs()) {
        (lo - fraction * span, hi + fraction * span)
    } else {
        let half = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - half, hi + half)
    }
}

/// The tick spacing plotters picks for `range` with at most `max_points` ticks:
/// the finest of 1, 2, 5 × 10^k whose multiples inside the range are no more than that.
pub(crate) fn tick_step((lo, hi): (f64, f64), max_points: usize) -> f64 {
    let span = (hi - lo).abs();
    if !(span.is_finite() && span > 0.0) || max_points < 2 {
        return if span.is_finite() && span > 0.0 { span } else { 1.0 };
    }
    let top = span.log10().floor() as i32 + 1;
    let mut best = 10f64.powi(top);
    for exponent in (top - 15..top).rev() {
        for mantissa in [5.0, 2.0, 1.0] {
            let step = mantissa * 10f64.powi(exponent);
            if ((hi.max(lo) / step).floor() - (lo.min(hi) / step).ceil() + 1.0) as usize > max_points {
                return best;
            }
            best = step;
        }
    }
    best
}

/// The ticks of an axis over `range` with at most `max_points` of them: the
/// multiples of [`tick_step`] inside the range, as plotters draws them — so
/// always round values of the shown unit (1, 2 or 5 × 10^k apart).
pub(crate) fn tick_values(range: (f64, f64), max_points: usize) -> Vec<f64> {
    let (lo, hi) = (range.0.min(range.1), range.0.max(range.1));
    let step = tick_step((lo, hi), max_points);
    if !(step.is_finite() && step > 0.0) {
        return Vec::new();
    }
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last.min(first + 1000)).map(|k| k as f64 * step).collect()
}

/// The largest tick count up to `max_points`, raised until the range shows at
/// least `min_labels` ticks (plotters may otherwise leave a lone `0`).
pub(crate) fn tick_count(range: (f64, f64), max_points: usize, min_labels: usize) -> usize {
    let shown = |n: usize| {
        let step = tick_step(range, n);
        ((range.1 / step).floor() - (range.0 / step).ceil() + 1.0).max(0.0) as usize
    };
    let mut n = max_points.max(1);
    while shown(n) < min_labels && n < 4 * max_points.max(3) {
        n += 1;
    }
    n
}

/// A tick-label formatter for an axis over `range` with at most `max_points` ticks.
pub(crate) fn formatter(range: (f64, f64), max_points: usize) -> impl Fn(&f64) -> String {
    let step = tick_step(range, max_points);
    let magnitude = range.0.abs().max(range.1.abs());
    let exponent_form = magnitude >= 1e6 || (magnitude < 1e-3 && magnitude > 0.0);
    // A step a little finer than plotters' keeps neighbouring labels distinct.
    let decimals = (-(step / 2.0).log10().floor()).max(0.0) as usize;
    move |value: &f64| format_tick(*value, step, decimals, exponent_form)
}

fn format_tick(value: f64, step: f64, decimals: usize, exponent_form: bool) -> String {
    if value.abs() < step * 1e-9 {
        return "0".into();
    }
    if exponent_form {
        let digits = ((value.abs().log10().floor() - step.log10().floor()).max(0.0) as usize).min(6);
        return format!("{value:.digits$e}");
    }
    let text = format!("{value:.decimals$}");
    trim_zeros(&text)
}

/// A value for a label or legend: four significant digits, whole numbers from
/// 1000 up, exponent form from 10^7.
pub(crate) fn short_number(value: f64) -> String {
    if !value.is_finite() {
        return format!("{value}");
    }
    let magnitude = value.abs();
    if magnitude >= 1e7 || (magnitude < 1e-3 && magnitude > 0.0) {
        let text = format!("{value:.3e}");
        return match text.split_once('e') {
            Some((mantissa, exponent)) => format!("{}e{exponent}", trim_zeros(mantissa)),
            None => text,
        };
    }
    let decimals = if magnitude == 0.0 { 0 } else { (3.0 - magnitude.log10().floor()).max(0.0) as usize };
    trim_zeros(&format!("{value:.decimals$}"))
}

/// `2.50` → `2.5`, `3.00` → `3`; integers untouched.
fn trim_zeros(text: &str) -> String {
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        text.to_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_follow_one_two_five() {
        assert_eq!(tick_step((0.0, 10.0), 11), 1.0);
        assert_eq!(tick_step((0.0, 10.0), 6), 2.0);
        assert_eq!(tick_step((0.0, 10.0), 3), 5.0);
        assert!((tick_step((0.0, 0.5), 6) - 0.1).abs() < 1e-15);
        assert_eq!(tick_step((-140.0, 160.0), 10), 50.0);
    }

    #[test]
    fn labels_have_the_decimals_their_spacing_needs() {
        let f = formatter((0.0, 0.5), 6);
        assert_eq!(f(&0.1), "0.1");
        assert_eq!(f(&0.30000000000000004), "0.3");
        assert_eq!(f(&0.0), "0");
        let g = formatter((-150.0, 150.0), 8);
        assert_eq!(g(&-100.0), "-100");
        assert_eq!(g(&-1e-14), "0");
        let h = formatter((0.0, 3e7), 6);
        assert_eq!(h(&2e7), "2e7");
    }

    #[test]
    fn tick_counts_give_at_least_three_labels() {
        let range = (-46.6, 46.6);
        assert_eq!(tick_step(range, 4), 50.0);
        let n = tick_count(range, 4, 3);
        assert_eq!(tick_step(range, n), 20.0);
    }

    /// Plotters' own key points for `range` and `max_points` (what the
    /// figures draw): an independent implementation of the same chooser.
    fn plotters_ticks(range: (f64, f64), max_points: usize) -> Vec<f64> {
        use plotters::coord::ranged1d::Ranged;
        use plotters::coord::types::RangedCoordf64;
        RangedCoordf64::from(range.0..range.1).key_points(max_points)
    }

    /// Whether `step` is 1, 2 or 5 × 10^k (to rounding).
    fn one_two_five(step: f64) -> bool {
        let mantissa = step / 10f64.powf(step.log10().floor());
        [1.0, 2.0, 5.0, 10.0].iter().any(|m| (mantissa - m).abs() < 1e-9)
    }

    #[test]
    fn inch_steps_in_millimetres_get_round_ticks() {
        // A heat map over a0 = 0.1 … 0.5 in shown in mm: the axis spans the
        // cells' edges, 1.27 … 13.97 mm; the ticks are 2, 4, … not 2.54, 5.08.
        let ticks = tick_values((1.27, 13.97), 8);
        assert_eq!(ticks, vec![2.0, 4.0, 6.0, 8.0, 10.0, 12.0]);
        let format = formatter((1.27, 13.97), 8);
        assert_eq!(ticks.iter().map(&format).collect::<Vec<_>>(), ["2", "4", "6", "8", "10", "12"]);
        // RPM 40:140:25 (cells 27.5 … 152.5): 40, 60, … not 40, 65, 90.
        assert_eq!(tick_values((27.5, 152.5), 8), vec![40.0, 60.0, 80.0, 100.0, 120.0, 140.0]);
    }

    proptest::proptest! {
        /// Over any range and tick budget: every tick is a whole multiple of a
        /// 1-2-5 step, inside the range, no more than asked, what plotters
        /// draws, and printed as a short label that reads back as the tick
        /// (distinct from its neighbours).
        #[test]
        fn ticks_are_round_and_those_plotters_draws(
            lo in -1e5f64..1e5,
            span_exp in -3.0f64..5.0,
            max_points in 3usize..13,
        ) {
            let range = (lo, lo + 10f64.powf(span_exp));
            let ticks = tick_values(range, max_points);
            let step = tick_step(range, max_points);
            proptest::prop_assert!(one_two_five(step), "step {step}");
            proptest::prop_assert!(!ticks.is_empty() && ticks.len() <= max_points, "{ticks:?}");
            for t in &ticks {
                proptest::prop_assert!(*t >= range.0 - 1e-9 * step && *t <= range.1 + 1e-9 * step);
                let k = t / step;
                proptest::prop_assert!((k - k.round()).abs() < 1e-6, "{t} is not a multiple of {step}");
            }
            // Plotters' (accumulating) loop may drop an end tick far from 0
            // (69760.6 of 69760.0 … 69760.69); every tick it draws is one of ours.
            let theirs = plotters_ticks(range, max_points);
            proptest::prop_assert!(theirs.len() + 1 >= ticks.len() && theirs.len() <= ticks.len(), "{:?} vs {:?}", theirs, ticks);
            for a in &theirs {
                proptest::prop_assert!(ticks.iter().any(|b| (a - b).abs() <= 1e-6 * step), "{a} not in {ticks:?}");
            }
            let format = formatter(range, max_points);
            let labels: Vec<String> = ticks.iter().map(&format).collect();
            for (label, t) in labels.iter().zip(&ticks) {
                let read: f64 = label.parse().unwrap();
                proptest::prop_assert!((read - t).abs() <= 1e-6 * step.max(t.abs() * 1e-9), "{label} for {t}");
            }
            let mut distinct = labels.clone();
            distinct.dedup();
            proptest::prop_assert_eq!(distinct.len(), labels.len());
        }
    }

    #[test]
    fn short_numbers() {
        assert_eq!(short_number(7004.95), "7005");
        assert_eq!(short_number(40_000.0), "40000");
        assert_eq!(short_number(0.254), "0.254");
        assert_eq!(short_number(1.23456), "1.235");
        assert_eq!(short_number(3e7), "3e7");
        assert_eq!(short_number(1.5e7), "1.5e7");
        assert_eq!(short_number(0.0), "0");
    }

    #[test]
    fn padding_and_extent() {
        assert_eq!(finite_extent([f64::NAN, 2.0, -1.0, f64::INFINITY]), Some((-1.0, 2.0)));
        assert_eq!(finite_extent([f64::NAN]), None);
        assert_eq!(padded((0.0, 10.0), 0.05), (-0.5, 10.5));
        assert_eq!(padded((5.0, 5.0), 0.05), (4.5, 5.5));
        assert_eq!(padded((0.0, 0.0), 0.05), (-1.0, 1.0));
        // ±9.5e307: the span would overflow; the ends stay finite and their span too.
        let (lo, hi) = padded((-9.5e307, 9.5e307), 0.06);
        assert!(lo.is_finite() && hi.is_finite() && (hi - lo).is_finite(), "{lo} {hi}");
    }
}
