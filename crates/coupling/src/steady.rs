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
//!
//! A period-to-period change alone is fooled by beats: near a natural
//! frequency the start-up transient beats against the forced response at
//! `|ω − ω_d|`, and from one period to the next the fitted amplitude barely
//! moves while the envelope is still far off. So a run is settled only once
//! the transient has also decayed: the tracker is given the model's slowest
//! decay rate σ (the damped modes' `Im ω`, `bitbounce_analytic`) and settles
//! no earlier than [`transient_decay_time`] — `T_ramp + ln(M/tol)/σ`, with a
//! margin M on the transient's size relative to the response — and never
//! for an undamped string. Every verdict names its cause ([`Verdict`]).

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

/// Samples per excitation period below which a steady state is not
/// claimed: fewer cannot tell the first harmonic from the transient's and
/// the higher harmonics' aliases.
pub const MIN_SAMPLES_PER_PERIOD: f64 = 20.0;

/// The start-up transient's largest size relative to the steady response
/// that [`transient_decay_time`] allows for (from rest, at resonance, it is
/// about 1; off resonance a quantity near its own anti-resonance can see a
/// larger ratio).
pub const TRANSIENT_MARGIN: f64 = 10.0;

/// Time by which a start-up transient decaying at `decay_rate` (1/s) has
/// fallen below `tolerance` of the response, s: `ramp + ln(M/tol)/σ` with
/// M = [`TRANSIENT_MARGIN`] (the transient is made while the excitation
/// ramps up and decays from there). ∞ for σ ≤ 0 (an undamped string's
/// transient never decays).
pub fn transient_decay_time(decay_rate: f64, ramp: f64, tolerance: f64) -> f64 {
    if decay_rate > 0.0 {
        ramp.max(0.0) + (TRANSIENT_MARGIN / tolerance).ln().max(0.0) / decay_rate
    } else {
        f64::INFINITY
    }
}

/// Why a run has, or has not, settled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    Settled,
    /// Fewer than [`MIN_SAMPLES_PER_PERIOD`] samples per excitation period.
    Undersampled {
        samples_per_period: f64,
    },
    /// Fewer than two whole (sampled) excitation periods.
    TooShort {
        periods: usize,
    },
    /// The start-up transient has not decayed: it needs `needed` s
    /// ([`transient_decay_time`], ∞ when undamped) and the run has
    /// `simulated` s; σ is the decay rate used (1/s).
    TransientNotDecayed {
        needed: f64,
        simulated: f64,
        decay_rate: f64,
    },
    /// The amplitudes still change by `change` per period (> tolerance).
    StillChanging {
        change: f64,
        tolerance: f64,
    },
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Verdict::Settled => write!(f, "settled"),
            Verdict::Undersampled { samples_per_period } => write!(
                f,
                "NOT settled: undersampled, {samples_per_period:.2} samples per excitation period (at least {MIN_SAMPLES_PER_PERIOD:.0} needed); lower simulation.output_interval"
            ),
            Verdict::TooShort { periods } => {
                write!(f, "NOT settled: the run is shorter than two excitation periods ({periods} whole)")
            }
            Verdict::TransientNotDecayed { needed, simulated, decay_rate } if needed.is_finite() => write!(
                f,
                "NOT settled: the start-up transient (slowest decay rate {decay_rate:.3} 1/s) needs {needed:.1} s to fall below the tolerance, the run has {simulated:.1} s; run longer"
            ),
            Verdict::TransientNotDecayed { .. } => {
                write!(f, "NOT settled: the string is undamped, so its start-up transient never decays")
            }
            Verdict::StillChanging { change, tolerance } => write!(
                f,
                "NOT settled: the amplitudes still change by {change:.1e} per period (tolerance {tolerance:.1e}); run longer"
            ),
        }
    }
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
    /// `period_change` ≤ the tolerance, over at least two whole periods,
    /// enough samples a period and the start-up transient decayed.
    pub settled: bool,
    /// Why (not) settled.
    pub verdict: Verdict,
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
    /// Samples per excitation period (∞ until given).
    samples_per_period: f64,
    /// Earliest time the run may settle ([`transient_decay_time`]), s, and
    /// the decay rate behind it (NaN: not given, the period change alone).
    settle_after: f64,
    decay_rate: f64,
    /// Time of the last sample, s.
    last_time: f64,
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
            samples_per_period: f64::INFINITY,
            settle_after: 0.0,
            decay_rate: f64::NAN,
            last_time: f64::NEG_INFINITY,
        }
    }

    /// Samples arrive every `interval` s: below [`MIN_SAMPLES_PER_PERIOD`]
    /// a period the run is not settled (undersampled).
    pub fn with_sample_interval(mut self, interval: f64) -> Self {
        if interval > 0.0 && self.period.is_finite() {
            self.samples_per_period = self.period / interval;
        }
        self
    }

    /// The model's slowest decay rate (1/s) and excitation ramp (s): no
    /// settling before [`transient_decay_time`].
    pub fn with_transient_decay(mut self, decay_rate: f64, ramp: f64) -> Self {
        self.decay_rate = decay_rate;
        self.settle_after = transient_decay_time(decay_rate, ramp, self.tolerance);
        self
    }

    /// The earliest time the run may settle, s (0 without a decay rate).
    pub fn settle_after(&self) -> f64 {
        self.settle_after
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
        self.last_time = t;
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
        let verdict = if self.samples_per_period < MIN_SAMPLES_PER_PERIOD {
            Verdict::Undersampled { samples_per_period: self.samples_per_period }
        } else if self.finished.len() < 2 {
            Verdict::TooShort { periods: self.completed }
        } else if self.last_time < self.settle_after || self.settle_after.is_nan() {
            Verdict::TransientNotDecayed {
                needed: self.settle_after,
                simulated: self.last_time.max(0.0),
                decay_rate: self.decay_rate,
            }
        } else if period_change > self.tolerance {
            Verdict::StillChanging { change: period_change, tolerance: self.tolerance }
        } else {
            Verdict::Settled
        };
        SteadyState {
            harmonics,
            period_change,
            period_changes,
            periods: self.finished.len(),
            settled: verdict == Verdict::Settled,
            verdict,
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
        // The verdict's clock (the sampling and the decay rate behind it
        // come from the config, which the checkpoint's fingerprint matches).
        state.f64("last_time", &mut self.last_time)?;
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

    /// A forced response beating against a slowly decaying transient near
    /// resonance, `sin ωt − e^{−σt} sin ω_d t` with `|ω − ω_d| = 0.6 rad/s`,
    /// σ = 0.4 1/s (the Table 1 case): the period-to-period change
    /// drops below 1e-3 while the envelope is still percents off, so the
    /// change alone settles falsely; given σ the tracker never says settled
    /// while the amplitude is further than the tolerance from its final 1.
    #[test]
    fn beats_do_not_fool_the_decay_criterion() {
        let (omega, omega_d, sigma, tol) = (38.3, 38.9, 0.4, 1e-3);
        let series = |t: f64| (omega * t).sin() - (-sigma * t).exp() * (omega_d * t).sin();
        let h = 1e-3;
        let mut plain = SteadyStateTracker::new(1, omega, 5, tol).with_sample_interval(h);
        let mut decay =
            SteadyStateTracker::new(1, omega, 5, tol).with_sample_interval(h).with_transient_decay(sigma, 0.0);
        let (mut fooled, mut settled_at) = (false, None);
        let mut periods = 0;
        for i in 0..(60.0 / h) as usize {
            let t = i as f64 * h;
            plain.push(t, &[series(t)]);
            decay.push(t, &[series(t)]);
            if decay.whole_periods() == periods {
                continue;
            }
            periods = decay.whole_periods();
            let (p, d) = (plain.result(), decay.result());
            let error = |r: &SteadyState| (r.harmonics[0].map_or(f64::NAN, |h| h.amplitude) - 1.0).abs();
            fooled |= p.settled && error(&p) > 10.0 * tol;
            if d.settled {
                assert!(error(&d) <= tol, "settled at t = {t} with the amplitude {:.2e} off", error(&d));
                settled_at.get_or_insert(t);
            } else if t > 1.0 {
                assert!(matches!(d.verdict, Verdict::TransientNotDecayed { .. } | Verdict::StillChanging { .. }));
            }
        }
        assert!(fooled, "the period change alone should have been fooled by the beat");
        // ln(10/1e-3)/0.4 = 23.0 s.
        let settled_at = settled_at.expect("settles once the transient has decayed");
        assert!((23.0..24.0).contains(&settled_at), "{settled_at}");
    }

    /// Two samples a period fit nothing trustworthy: the verdict says so.
    #[test]
    fn undersampled_run_names_the_cause() {
        let omega = 100.0;
        let interval = TAU / omega / 4.0;
        let mut tracker = SteadyStateTracker::new(1, omega, 3, 1e-3).with_sample_interval(interval);
        for i in 0..400 {
            let t = i as f64 * interval;
            tracker.push(t, &[(omega * t).sin()]);
        }
        let result = tracker.result();
        assert!(!result.settled);
        assert_eq!(result.verdict, Verdict::Undersampled { samples_per_period: 4.0 });
        assert!(result.verdict.to_string().contains("undersampled"));
    }

    #[test]
    fn undamped_transient_never_settles() {
        assert_eq!(transient_decay_time(0.0, 1.0, 1e-3), f64::INFINITY);
        // ramp + ln(10/1e-3)/σ
        assert!((transient_decay_time(0.5, 2.0, 1e-3) - (2.0 + (1e4f64).ln() / 0.5)).abs() < 1e-12);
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
