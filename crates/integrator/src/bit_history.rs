//! The bit's recent history for the regenerative delay of the RGD law
//! (issue 19): samples `(t, u_b, u̇_b, φ_b, φ̇_b)` in a ring buffer, the
//! cubic Hermite interpolant through them (from the stored velocities:
//! fourth order in the step, above the explicit scheme's second), and the
//! state-dependent delay `t_n` solving `φ_b(t) − φ_b(t − t_n) = 2π/n`.
//!
//! The delay search finds the newest interval whose angles bracket the
//! target `φ_b(t) − 2π/n` (so with backward rotation it finds the most
//! recent time the bit was there) — by bisection inside the history's
//! monotone stretches of φ_b, newest stretch first ([`stretches`]), the
//! interval a scan from the newest sample back would find (tested equal)
//! in O(stretches + log samples) instead of O(samples): a stuck bit's
//! delay grows with the time stuck, and the scan with it — then solves the
//! interval's cubic for the time by safeguarded Newton (bisection whenever
//! a Newton step leaves the bracket) to rounding.
//!
//! Memory: a sample is dropped once the one after it has turned more than
//! two blade spacings, `2·2π/n`, behind the largest angle reached — the
//! buffer spans the longest delay the law can ask for, with one blade
//! spacing of backward rotation as margin. A search past the oldest sample
//! (the bit turned back by more than that) is an error naming the cause,
//! never a silent extrapolation.

mod stretches;

use bitbounce_state::{StateError, StateVisitor, VisitorExt};
use std::collections::VecDeque;
use stretches::Stretches;

/// One sample of the bit's motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BitSample {
    /// Time, s.
    pub time: f64,
    /// Axial displacement u_b, m, and velocity u̇_b, m/s.
    pub displacement: f64,
    pub velocity: f64,
    /// Rotation angle φ_b, rad, and angular velocity φ̇_b, rad/s.
    pub angle: f64,
    pub angular_velocity: f64,
}

/// The bit's motion at the delayed time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Delayed {
    /// The delay t_n, s.
    pub delay: f64,
    /// u_b(t − t_n), m.
    pub displacement: f64,
}

/// Why the delay could not be found.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum HistoryError {
    #[error(
        "the bit turned back by more than a blade spacing (φ_b = {angle} rad, history from {oldest} rad): \
         the RGD delay φ_b(t) − φ_b(t − t_n) = 2π/n has no solution in the kept history"
    )]
    Exhausted { angle: f64, oldest: f64 },
    #[error(
        "the bit would turn more than a blade spacing 2π/n in one time step (φ_b = {angle} rad, history to \
         {newest} rad): the RGD delay t_n is shorter than the step; use a smaller simulation.time_step"
    )]
    Ahead { angle: f64, newest: f64 },
}

/// The ring buffer of bit samples for blades spaced `spacing = 2π/n` rad.
#[derive(Debug, Clone)]
pub struct BitHistory {
    spacing: f64,
    samples: VecDeque<BitSample>,
    /// The largest angle reached, rad.
    angle_max: f64,
    /// Absolute index (from the first sample ever) of `samples[0]`.
    first: u64,
    /// The monotone stretches of the finished intervals.
    stretches: Stretches,
}

/// Cubic Hermite on `[a, b]` of values `(ya, yb)` and slopes `(sa, sb)` at
/// time t: value and slope.
fn hermite(a: f64, b: f64, ya: f64, yb: f64, sa: f64, sb: f64, t: f64) -> (f64, f64) {
    let h = b - a;
    let s = (t - a) / h;
    let (s2, s3) = (s * s, s * s * s);
    let value = (2.0 * s3 - 3.0 * s2 + 1.0) * ya
        + (s3 - 2.0 * s2 + s) * h * sa
        + (-2.0 * s3 + 3.0 * s2) * yb
        + (s3 - s2) * h * sb;
    let slope = ((6.0 * s2 - 6.0 * s) * (ya - yb)) / h + (3.0 * s2 - 4.0 * s + 1.0) * sa + (3.0 * s2 - 2.0 * s) * sb;
    (value, slope)
}

impl BitHistory {
    /// An empty history for `blades` blades.
    pub fn new(blades: u32) -> Self {
        BitHistory {
            spacing: std::f64::consts::TAU / f64::from(blades.max(1)),
            samples: VecDeque::new(),
            angle_max: f64::NEG_INFINITY,
            first: 0,
            stretches: Stretches::default(),
        }
    }

    /// The blade spacing 2π/n, rad.
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// Samples kept.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether no sample is kept.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// The newest sample.
    pub fn newest(&self) -> Option<&BitSample> {
        self.samples.back()
    }

    /// Replaces the newest sample's velocities (once the centred
    /// differences at its level are known).
    pub fn correct_newest_velocities(&mut self, velocity: f64, angular_velocity: f64) {
        if let Some(last) = self.samples.back_mut() {
            last.velocity = velocity;
            last.angular_velocity = angular_velocity;
        }
    }

    /// Replaces the newest sample's values (its time kept), once its
    /// neighbours are known.
    pub fn correct_newest(&mut self, sample: BitSample) {
        if let Some(last) = self.samples.back_mut() {
            *last = BitSample { time: last.time, ..sample };
            self.angle_max = self.angle_max.max(sample.angle);
        }
    }

    /// Appends a sample (times increasing) and drops what no delay can
    /// reach any more (see the module doc).
    pub fn push(&mut self, sample: BitSample) {
        self.angle_max = self.angle_max.max(sample.angle);
        // The newest interval is final now (its end no longer corrected).
        let n = self.samples.len();
        if n >= 2 {
            let index = self.first + (n - 2) as u64;
            self.stretches.finish(index, self.samples[n - 2].angle, self.samples[n - 1].angle);
        }
        self.samples.push_back(sample);
        let floor = self.angle_max - 2.0 * self.spacing;
        while self.samples.len() > 2 && self.samples[1].angle < floor {
            self.samples.pop_front();
            self.first += 1;
        }
        self.stretches.drop_before(self.first);
    }

    /// The stretches rebuilt from the kept samples (after a restore).
    fn rebuild_stretches(&mut self) {
        self.stretches.clear();
        for k in 0..self.samples.len().saturating_sub(2) {
            self.stretches.finish(self.first + k as u64, self.samples[k].angle, self.samples[k + 1].angle);
        }
    }

    /// Fills the history with the steady motion `u_b = u₀ + V t`,
    /// `φ_b = φ₀ + ω t` at the times `t_end − k·dt` back over two blade
    /// spacings (ω > 0), so a run started in steady drilling has its past.
    /// With ω ≤ 0 only the sample at `t_end` is kept (no delay is found:
    /// the run stops with the cause).
    pub fn fill_steady(&mut self, t_end: f64, dt: f64, u_end: f64, v: f64, phi_end: f64, omega: f64) {
        self.samples.clear();
        self.stretches.clear();
        self.first = 0;
        self.angle_max = f64::NEG_INFINITY;
        if !(omega > 0.0 && dt > 0.0) {
            self.push(BitSample {
                time: t_end,
                displacement: u_end,
                velocity: v,
                angle: phi_end,
                angular_velocity: omega,
            });
            return;
        }
        let span = 2.0 * self.spacing / omega + 2.0 * dt;
        let count = (span / dt).ceil() as u64;
        for k in (0..=count).rev() {
            let back = k as f64 * dt;
            self.push(BitSample {
                time: t_end - back,
                displacement: u_end - v * back,
                velocity: v,
                angle: phi_end - omega * back,
                angular_velocity: omega,
            });
        }
    }

    /// The interpolated sample between stored samples `k` and `k + 1` at
    /// time t: (u, φ, φ̇).
    fn at(&self, k: usize, t: f64) -> (f64, f64, f64) {
        let (a, b) = (self.samples[k], self.samples[k + 1]);
        let (u, _) = hermite(a.time, b.time, a.displacement, b.displacement, a.velocity, b.velocity, t);
        let (phi, omega) = hermite(a.time, b.time, a.angle, b.angle, a.angular_velocity, b.angular_velocity, t);
        (u, phi, omega)
    }

    /// The delay at time `time` for the bit at angle `angle` (rad): t_n and
    /// u_b(t − t_n). `None` with fewer than two samples.
    pub fn delayed(&self, time: f64, angle: f64) -> Result<Option<Delayed>, HistoryError> {
        let n = self.samples.len();
        if n < 2 {
            return Ok(None);
        }
        let target = angle - self.spacing;
        match self.bracketing_interval(target) {
            Some(k) => {
                let t = self.solve_interval(k, target);
                let (u, _, _) = self.at(k, t);
                Ok(Some(Delayed { delay: time - t, displacement: u }))
            }
            None if target > self.angle_max => Err(HistoryError::Ahead { angle, newest: self.angle_max }),
            None => Err(HistoryError::Exhausted { angle, oldest: self.samples[0].angle }),
        }
    }

    /// Whether interval k's ends bracket `target` with distinct angles.
    fn brackets(&self, k: usize, target: f64) -> bool {
        let (a, b) = (self.samples[k].angle, self.samples[k + 1].angle);
        let (low, high) = (a.min(b), a.max(b));
        low < high && (low..=high).contains(&target)
    }

    /// The newest interval bracketing `target`: the newest (still
    /// corrected) one, then the finished ones by their stretches.
    fn bracketing_interval(&self, target: f64) -> Option<usize> {
        let n = self.samples.len();
        if self.brackets(n - 2, target) {
            return Some(n - 2);
        }
        if n < 3 {
            return None;
        }
        self.stretches.find(target, self.first, n - 2, &|k| self.samples[k].angle)
    }

    /// The scan the stretches replace: newest interval first, the first
    /// bracketing `target` (the tests hold the two equal).
    #[cfg(test)]
    fn scanned_interval(&self, target: f64) -> Option<usize> {
        (0..self.samples.len() - 1).rev().find(|&k| self.brackets(k, target))
    }

    /// The time in interval k where the Hermite φ equals `target` (its ends
    /// bracket it): safeguarded Newton.
    fn solve_interval(&self, k: usize, target: f64) -> f64 {
        let (a, b) = (self.samples[k], self.samples[k + 1]);
        // Orient the bracket so that the residual is negative at `lo`.
        let increasing = b.angle >= a.angle;
        let (mut lo, mut hi) = if increasing { (a.time, b.time) } else { (b.time, a.time) };
        // Linear guess.
        let mut t = a.time + (target - a.angle) / (b.angle - a.angle) * (b.time - a.time);
        for _ in 0..60 {
            let (_, phi, omega) = self.at(k, t);
            let r = phi - target;
            if r == 0.0 {
                return t;
            }
            if r < 0.0 {
                lo = t;
            } else {
                hi = t;
            }
            let newton = t - r / omega;
            let inside = (newton - lo) * (newton - hi) < 0.0;
            let next = if omega.is_finite() && omega != 0.0 && inside { newton } else { 0.5 * (lo + hi) };
            if (next - t).abs() <= 4.0 * f64::EPSILON * t.abs().max(b.time - a.time) {
                return next;
            }
            t = next;
        }
        t
    }

    /// The history as one flat vector (5 numbers a sample), the largest
    /// angle and the blade spacing (checked), for checkpoints: restored bit
    /// for bit.
    pub fn persist(&mut self, state: &mut dyn StateVisitor, name: &str) -> Result<(), StateError> {
        state.constant(&format!("{name}_spacing"), self.spacing)?;
        state.f64(&format!("{name}_angle_max"), &mut self.angle_max)?;
        let mut flat: Vec<f64> = Vec::with_capacity(5 * self.samples.len());
        for s in &self.samples {
            flat.extend([s.time, s.displacement, s.velocity, s.angle, s.angular_velocity]);
        }
        state.f64_vec(name, &mut flat)?;
        if state.restoring() {
            if flat.len() % 5 != 0 {
                let whole = flat.len() - flat.len() % 5;
                return Err(StateError::Length { name: name.into(), expected: whole, found: flat.len() });
            }
            self.samples = flat
                .chunks_exact(5)
                .map(|c| BitSample {
                    time: c[0],
                    displacement: c[1],
                    velocity: c[2],
                    angle: c[3],
                    angular_velocity: c[4],
                })
                .collect();
            self.first = 0;
            self.rebuild_stretches();
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn sampled(history: &mut BitHistory, dt: f64, steps: u64, phi: impl Fn(f64) -> (f64, f64)) {
        for k in 0..=steps {
            let t = k as f64 * dt;
            let (angle, angular_velocity) = phi(t);
            history.push(BitSample { time: t, displacement: 0.0, velocity: 0.0, angle, angular_velocity });
        }
    }

    /// Constant ω: t_n = 2π/(nω) to rounding (the Hermite cubic of a line
    /// is the line; 1e-12 relative is a few hundred ulps of t ≈ 1).
    #[test]
    fn the_delay_at_constant_speed_is_two_pi_over_n_omega() {
        let (blades, omega, dt) = (4, 7.3, 1e-3);
        let mut history = BitHistory::new(blades);
        sampled(&mut history, dt, 2000, |t| (omega * t, omega));
        let t = 2000.0 * dt;
        let delayed = history.delayed(t, omega * t).unwrap().unwrap();
        let exact = TAU / (f64::from(blades) * omega);
        assert!((delayed.delay - exact).abs() < 1e-12 * exact, "{} vs {exact}", delayed.delay);
        // Memory: two blade spacings of rotation plus an interval.
        let kept = history.len() as f64 * dt;
        assert!(kept <= 2.0 * exact + 2.0 * dt, "{kept} s kept for a delay of {exact} s");
    }

    /// A linear ramp ω = ω₀ + αt: φ = ω₀t + αt²/2, and
    /// `φ(t) − φ(t − τ) = 2π/n` is the quadratic `ατ²/2 − ω(t)τ + 2π/n = 0`,
    /// `τ = (ω(t) − √(ω(t)² − 2α·2π/n))/α`. The Hermite cubic of a quadratic
    /// is exact, so only the root solve's rounding remains (1e-11).
    #[test]
    fn the_delay_on_a_speed_ramp_meets_its_closed_form() {
        let (blades, w0, alpha, dt) = (3, 2.0, 1.5, 2e-3);
        for step in [1000u64, 2200, 3000] {
            let mut history = BitHistory::new(blades);
            sampled(&mut history, dt, step, |t| (w0 * t + 0.5 * alpha * t * t, w0 + alpha * t));
            let t = step as f64 * dt;
            let w = w0 + alpha * t;
            let gap = TAU / f64::from(blades);
            let exact = (w - (w * w - 2.0 * alpha * gap).sqrt()) / alpha;
            let found = history.delayed(t, w0 * t + 0.5 * alpha * t * t).unwrap().unwrap();
            assert!((found.delay - exact).abs() < 1e-11, "t = {t}: {} vs {exact}", found.delay);
        }
    }

    /// φ = ω₀t + A sin Ωt (a speed swinging by ±AΩ = ±27 % of ω₀) and
    /// u = V₀t + B sin Ωt. The exact delay at each query time by bisection on the
    /// closed-form φ (200 halvings: rounding), u(t − t_n) from the closed
    /// form. The largest error over 101 query times in [4, 5] s (every
    /// position inside the sampling intervals, so the interpolant's worst
    /// point is met) falls as dt⁴ with the exact slopes (observed order in
    /// [3.6, 4.4]) and at least as dt³ (≥ 2.7) with centred-difference
    /// slopes — the run's — both above the scheme's second order.
    #[test]
    fn the_delay_error_falls_at_the_interpolation_order() {
        let (w0, a, big_omega, v0, b) = (3.0, 0.4, 2.0, 0.05, 1e-3);
        let phi = |t: f64| w0 * t + a * (big_omega * t).sin();
        let omega = |t: f64| w0 + a * big_omega * (big_omega * t).cos();
        let u = |t: f64| v0 * t + b * (big_omega * t).sin();
        let velocity = |t: f64| v0 + b * big_omega * (big_omega * t).cos();
        let blades = 2;
        let exact_delay = |t: f64| {
            let target = phi(t) - TAU / f64::from(blades);
            let (mut lo, mut hi) = (0.0, t);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if phi(mid) < target {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            t - 0.5 * (lo + hi)
        };
        let error = |dt: f64, centred: bool| {
            let mut history = BitHistory::new(blades);
            let steps = (5.2 / dt).round() as u64;
            for k in 0..=steps {
                let t = k as f64 * dt;
                let (v, w) = if centred {
                    ((u(t + dt) - u(t - dt)) / (2.0 * dt), (phi(t + dt) - phi(t - dt)) / (2.0 * dt))
                } else {
                    (velocity(t), omega(t))
                };
                history.push(BitSample {
                    time: t,
                    displacement: u(t),
                    velocity: v,
                    angle: phi(t),
                    angular_velocity: w,
                });
            }
            (0..=100)
                .map(|i| {
                    let t = 4.0 + f64::from(i) * 0.01;
                    let found = history.delayed(t, phi(t)).unwrap().unwrap();
                    let exact = exact_delay(t);
                    let delay_error = (found.delay - exact).abs() / exact;
                    let displacement_error = (found.displacement - u(t - exact)).abs() / b;
                    delay_error.max(displacement_error)
                })
                .fold(0.0, f64::max)
        };
        for (centred, low, high) in [(false, 3.6, 4.4), (true, 2.7, 4.4)] {
            let errors = [error(0.04, centred), error(0.02, centred), error(0.01, centred)];
            eprintln!("centred slopes {centred}: largest errors {errors:?}");
            for pair in errors.windows(2) {
                let order = (pair[0] / pair[1]).log2();
                assert!((low..high).contains(&order), "centred {centred}: errors {errors:?}, order {order:.2}");
            }
        }
    }

    /// Backward rotation past the kept history is an error naming the cause.
    #[test]
    fn turning_back_beyond_the_history_is_an_error() {
        let mut history = BitHistory::new(4);
        sampled(&mut history, 1e-2, 1000, |t| (5.0 * t, 5.0));
        let angle = 50.0 - 2.5 * history.spacing();
        assert!(matches!(history.delayed(10.0, angle), Err(HistoryError::Exhausted { .. })));
    }

    /// The stretch search finds the interval of the linear scan on
    /// histories with forward and backward rotation, stick plateaus and
    /// targets equal to stored angles (a small LCG: deterministic), every
    /// query over the whole kept history, through pushes that drop old
    /// samples and through a persist round trip.
    #[test]
    fn the_stretch_search_finds_the_interval_of_the_linear_scan() {
        let mut seed = 12345u64;
        let mut next = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut history = BitHistory::new(3);
        let (mut angle, mut checked) = (0.0, 0u32);
        for step in 0..6000 {
            // Mostly forward, plateaus (stuck), some backward stretches; angles on a grid of
            // 1/64 rad so equal values recur.
            let r = next();
            let change = if r < 0.2 {
                0.0
            } else if r < 0.3 {
                -1.0 / 64.0
            } else {
                (1.0 + (4.0 * next()).floor()) / 64.0
            };
            angle += change;
            history.push(BitSample {
                time: step as f64,
                displacement: 0.0,
                velocity: 0.0,
                angle,
                angular_velocity: 0.0,
            });
            if history.len() < 2 {
                continue;
            }
            for target in history.samples.iter().map(|s| s.angle).chain((0..5).map(|_| angle - 2.5 * next())) {
                for t in [target, target + 1.0 / 128.0] {
                    assert_eq!(history.bracketing_interval(t), history.scanned_interval(t), "step {step}, target {t}");
                    checked += 1;
                }
            }
        }
        assert!(checked > 100_000, "{checked} queries");
        // The stretches rebuilt on restore answer alike.
        let mut save = bitbounce_state::Save::default();
        history.clone().persist(&mut save, "h").unwrap();
        let mut restored = BitHistory::new(3);
        restored.persist(&mut bitbounce_state::Restore { record: &save.record }, "h").unwrap();
        for k in 0..history.len() {
            let target = history.samples[k].angle;
            assert_eq!(restored.bracketing_interval(target), history.bracketing_interval(target));
        }
    }
}
