//! The periodic steady state of a run: for each series, the first harmonic
//! at the excitation frequency, fitted by least squares over the last whole
//! excitation periods, its peak value, and whether the run has settled
//! (period-to-period change of the harmonic amplitude below a tolerance).
//!
//! A linear string driven at ω settles to `x(t) = x̄ + A sin(ωt + φ)`; the
//! least-squares fit of `x̄ + a sin ωt + b cos ωt` is exact for that whatever
//! the sampling, so stored samples need not line up with the period. Only
//! running sums are kept — one set per period — so memory does not grow with
//! the run.

use bitbounce_state::{Persist, StateError, StateVisitor, VisitorExt};
use std::collections::VecDeque;
use std::f64::consts::TAU;

/// Running sums of the least-squares normal equations for
/// `x ≈ mean + a sin ωt + b cos ωt`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct HarmonicSums {
    n: f64,
    s: f64,
    c: f64,
    ss: f64,
    sc: f64,
    cc: f64,
    x: f64,
    xs: f64,
    xc: f64,
    min: f64,
    max: f64,
}

impl HarmonicSums {
    fn empty() -> Self {
        HarmonicSums { min: f64::INFINITY, max: f64::NEG_INFINITY, ..Default::default() }
    }

    fn push(&mut self, sin: f64, cos: f64, x: f64) {
        self.n += 1.0;
        self.s += sin;
        self.c += cos;
        self.ss += sin * sin;
        self.sc += sin * cos;
        self.cc += cos * cos;
        self.x += x;
        self.xs += x * sin;
        self.xc += x * cos;
        self.min = self.min.min(x);
        self.max = self.max.max(x);
    }

    fn add(&mut self, o: &Self) {
        self.n += o.n;
        self.s += o.s;
        self.c += o.c;
        self.ss += o.ss;
        self.sc += o.sc;
        self.cc += o.cc;
        self.x += o.x;
        self.xs += o.xs;
        self.xc += o.xc;
        self.min = self.min.min(o.min);
        self.max = self.max.max(o.max);
    }

    /// Solves the 3×3 normal equations by Cramer's rule.
    fn solve(&self) -> Option<Harmonic> {
        let m = [[self.n, self.s, self.c], [self.s, self.ss, self.sc], [self.c, self.sc, self.cc]];
        let r = [self.x, self.xs, self.xc];
        let det3 = |m: &[[f64; 3]; 3]| {
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        let det = det3(&m);
        if !det.is_finite() || det.abs() <= 1e-12 * self.n.powi(3) {
            return None;
        }
        let replaced = |col: usize| {
            let mut a = m;
            for (row, value) in a.iter_mut().zip(r) {
                row[col] = value;
            }
            det3(&a) / det
        };
        let (mean, sine, cosine) = (replaced(0), replaced(1), replaced(2));
        Some(Harmonic {
            mean,
            amplitude: sine.hypot(cosine),
            phase: cosine.atan2(sine),
            peak: 0.5 * (self.max - self.min),
        })
    }
}

/// One series' periodic steady state: `x(t) ≈ mean + amplitude·sin(ωt + phase)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Harmonic {
    pub mean: f64,
    /// First-harmonic amplitude (peak), units of the series.
    pub amplitude: f64,
    /// rad, relative to sin(ωt) (the rock surface's phase).
    pub phase: f64,
    /// Half the peak-to-peak range of the samples in the window.
    pub peak: f64,
}

/// The steady state of every tracked series.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyState {
    /// One per tracked series, in the order pushed; `None` where the window
    /// has too few samples.
    pub harmonics: Vec<Option<Harmonic>>,
    /// Largest relative change of a harmonic amplitude between the last two
    /// whole periods (relative to the largest amplitude of that series).
    pub period_change: f64,
    /// The same change for each series (∞ with fewer than two periods).
    pub period_changes: Vec<f64>,
    /// Whole periods in the window.
    pub periods: usize,
    /// `period_change` ≤ the tolerance, over at least two whole periods.
    pub settled: bool,
}

/// Tracks the last whole excitation periods of several series.
#[derive(Debug, Clone)]
pub struct SteadyStateTracker {
    omega: f64,
    period: f64,
    window: usize,
    tolerance: f64,
    /// Index of the period being filled, and its sums per series.
    current_period: i64,
    current: Vec<HarmonicSums>,
    /// The last `window` whole periods, oldest first.
    finished: VecDeque<Vec<HarmonicSums>>,
    /// Whole periods completed since the start.
    completed: usize,
}

impl SteadyStateTracker {
    /// `series` series at excitation `omega` (rad/s), fitted over the last
    /// `window` (≥ 2) whole periods; settled when the period-to-period
    /// change is ≤ `tolerance`.
    pub fn new(series: usize, omega: f64, window: usize, tolerance: f64) -> Self {
        let period = if omega > 0.0 { TAU / omega } else { f64::INFINITY };
        SteadyStateTracker {
            omega,
            period,
            window: window.max(2),
            tolerance,
            current_period: 0,
            current: vec![HarmonicSums::empty(); series],
            finished: VecDeque::with_capacity(window.max(2) + 1),
            completed: 0,
        }
    }

    /// Adds one sample of every series at time `t`.
    pub fn push(&mut self, t: f64, values: &[f64]) {
        if !self.period.is_finite() {
            return;
        }
        let period_index = (t / self.period).floor() as i64;
        if period_index != self.current_period {
            let done = std::mem::replace(&mut self.current, vec![HarmonicSums::empty(); values.len()]);
            // Only a period that was sampled from its start counts as whole.
            if period_index == self.current_period + 1 && done.first().is_some_and(|s| s.n > 0.0) {
                self.finished.push_back(done);
                self.completed += 1;
                if self.finished.len() > self.window {
                    self.finished.pop_front();
                }
            }
            self.current_period = period_index;
        }
        let (sin, cos) = (self.omega * t).sin_cos();
        for (sums, &x) in self.current.iter_mut().zip(values) {
            sums.push(sin, cos, x);
        }
    }

    /// Whole periods completed so far (counting past the window).
    pub fn whole_periods(&self) -> usize {
        self.completed
    }

    /// The steady state over the whole periods seen so far (at most `window`).
    pub fn result(&self) -> SteadyState {
        let series = self.current.len();
        let mut harmonics = Vec::with_capacity(series);
        let mut period_changes = vec![f64::INFINITY; series];
        for k in 0..series {
            let mut total = HarmonicSums::empty();
            for period in &self.finished {
                total.add(&period[k]);
            }
            harmonics.push(total.solve());
            if self.finished.len() >= 2 {
                let last = self.finished[self.finished.len() - 1][k].solve();
                let before = self.finished[self.finished.len() - 2][k].solve();
                if let (Some(a), Some(b)) = (last, before) {
                    let scale = a.amplitude.max(b.amplitude);
                    period_changes[k] = if scale > 0.0 { (a.amplitude - b.amplitude).abs() / scale } else { 0.0 };
                }
            }
        }
        let period_change = period_changes.iter().copied().fold(f64::NEG_INFINITY, f64::max).max(0.0);
        SteadyState {
            harmonics,
            period_change,
            period_changes,
            periods: self.finished.len(),
            settled: self.finished.len() >= 2 && period_change <= self.tolerance,
        }
    }
}

// ---- state persistence (checkpoints): the open period and the window ----

impl HarmonicSums {
    const FIELDS: usize = 11;

    fn to_array(self) -> [f64; Self::FIELDS] {
        [self.n, self.s, self.c, self.ss, self.sc, self.cc, self.x, self.xs, self.xc, self.min, self.max]
    }

    fn from_array(a: &[f64]) -> Self {
        HarmonicSums {
            n: a[0],
            s: a[1],
            c: a[2],
            ss: a[3],
            sc: a[4],
            cc: a[5],
            x: a[6],
            xs: a[7],
            xc: a[8],
            min: a[9],
            max: a[10],
        }
    }
}

/// Sums of several series, flattened `FIELDS` values each.
fn flatten(sums: &[HarmonicSums]) -> Vec<f64> {
    sums.iter().flat_map(|s| s.to_array()).collect()
}

impl Persist for SteadyStateTracker {
    fn persist(&mut self, state: &mut dyn StateVisitor) -> Result<(), StateError> {
        state.constant("omega", self.omega)?;
        state.i64("current_period", &mut self.current_period)?;
        state.usize("completed", &mut self.completed)?;
        let series = self.current.len();
        let mut current = flatten(&self.current);
        state.f64s("current", &mut current)?;
        self.current = current.chunks_exact(HarmonicSums::FIELDS).map(HarmonicSums::from_array).collect();
        let mut finished: Vec<f64> = self.finished.iter().flat_map(|period| flatten(period)).collect();
        state.f64_vec("finished", &mut finished)?;
        let per_period = series * HarmonicSums::FIELDS;
        if per_period > 0 && finished.len() % per_period != 0 {
            return Err(StateError::Length { name: "finished".into(), expected: per_period, found: finished.len() });
        }
        self.finished = finished
            .chunks_exact(per_period.max(1))
            .map(|period| period.chunks_exact(HarmonicSums::FIELDS).map(HarmonicSums::from_array).collect())
            .collect();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// A sampled sinusoid whose sampling does not line up with the period:
    /// the fit is exact (to rounding), whatever the alignment.
    #[test]
    fn fit_recovers_amplitude_phase_and_mean_exactly() {
        let omega = 39.584;
        let mut tracker = SteadyStateTracker::new(2, omega, 5, 1e-6);
        let h = 0.000_986_58;
        for i in 0..20_000 {
            let t = i as f64 * h;
            tracker.push(t, &[3.0 + 2.0 * (omega * t + 0.7).sin(), -1.5 * (omega * t).cos()]);
        }
        let result = tracker.result();
        assert_eq!(result.periods, 5);
        assert!(result.settled, "{result:?}");
        let first = result.harmonics[0].unwrap();
        assert_relative_eq!(first.mean, 3.0, max_relative = 1e-10);
        assert_relative_eq!(first.amplitude, 2.0, max_relative = 1e-10);
        assert_relative_eq!(first.phase, 0.7, max_relative = 1e-10);
        // Peak of sampled data is within the sampling's reach of the true peak: 1 − cos(ωh/2) ≈ 2e-4.
        assert!((first.peak - 2.0).abs() < 2.0 * 2e-4, "{}", first.peak);
        let second = result.harmonics[1].unwrap();
        assert_relative_eq!(second.amplitude, 1.5, max_relative = 1e-10);
        assert_relative_eq!(second.phase, -std::f64::consts::FRAC_PI_2, max_relative = 1e-10);
    }

    /// A decaying transient on top: the change between periods shows it, and
    /// the run is not settled until it has died away.
    #[test]
    fn decaying_transient_is_not_settled() {
        let omega = 10.0;
        let series = |t: f64| (omega * t).sin() + (-0.5 * t).exp() * (23.0 * t).sin();
        let mut tracker = SteadyStateTracker::new(1, omega, 4, 1e-3);
        let mut t = 0.0;
        while t < 3.0 {
            tracker.push(t, &[series(t)]);
            t += 1e-3;
        }
        assert!(!tracker.result().settled);
        while t < 40.0 {
            tracker.push(t, &[series(t)]);
            t += 1e-3;
        }
        let result = tracker.result();
        assert!(result.settled, "{result:?}");
        assert!((result.harmonics[0].unwrap().amplitude - 1.0).abs() < 1e-6);
    }

    #[test]
    fn too_short_a_run_has_no_steady_state() {
        let mut tracker = SteadyStateTracker::new(1, 10.0, 4, 1e-3);
        tracker.push(0.0, &[1.0]);
        let result = tracker.result();
        assert!(!result.settled);
        assert_eq!(result.harmonics[0], None);
    }
}
