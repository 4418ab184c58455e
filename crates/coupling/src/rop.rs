//! Rate of penetration of a run from the instantaneous bit force (the laws
//! of [`bitbounce_model::rop`]), evaluated each step (0 in flight),
//! integrated to the drilled depth and reported against the static ROP.

/// How the bit drills: the config's `[rop]` law (see [`bitbounce_model::RopModel`]).
use bitbounce_state::{Persist, StateError, StateVisitor, VisitorExt};

pub use bitbounce_model::RopModel as RopLaw;

pub use bitbounce_model::rop::{bingham_rop, detournay_rop};

/// ROP of `law` at bit force `wob` (N, 0 in flight) and rotary speed `rpm`, m/s.
pub fn rop_rate(law: &RopLaw, wob: f64, rpm: f64) -> f64 {
    law.rate(wob, rpm)
}

/// ROP of a run, step by step from the bit force: the drilled depth over the
/// whole run and over its steady part (`time ≥ steady_from`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RopTracker {
    pub law: RopLaw,
    /// RPM
    pub rpm: f64,
    /// s
    pub steady_from: f64,
    pub total: DrilledDepth,
    pub steady: DrilledDepth,
}

impl RopTracker {
    pub fn new(law: RopLaw, rpm: f64, steady_from: f64) -> Self {
        RopTracker { law, rpm, steady_from, total: DrilledDepth::default(), steady: DrilledDepth::default() }
    }

    /// One step of `dt` (s) at time `time` (s) with bit force `wob` (N, 0 in flight).
    pub fn push(&mut self, time: f64, wob: f64, dt: f64) {
        let rop = rop_rate(&self.law, wob.max(0.0), self.rpm);
        self.total.advance(rop, dt);
        if time >= self.steady_from {
            self.steady.advance(rop, dt);
        }
    }

    /// ROP at a constant bit force `wob`, m/s (the static WOB0: the ROP without vibration).
    pub fn rop_at(&self, wob: f64) -> f64 {
        rop_rate(&self.law, wob, self.rpm)
    }

    /// Reduction of the steady mean ROP from the ROP at `static_wob`, %:
    /// `100 (1 − mean/ROP(WOB0))` (negative: the vibration drills faster).
    pub fn reduction_percent(&self, static_wob: f64) -> f64 {
        100.0 * (1.0 - self.steady.mean_rop() / self.rop_at(static_wob))
    }
}

/// Drilled depth and mean ROP, integrated step by step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DrilledDepth {
    /// m
    pub depth: f64,
    /// s
    pub time: f64,
}

impl DrilledDepth {
    /// Advances by one step of `dt` (s) at rate `rop` (m/s).
    pub fn advance(&mut self, rop: f64, dt: f64) {
        self.depth += rop * dt;
        self.time += dt;
    }

    /// Mean ROP so far, m/s.
    pub fn mean_rop(&self) -> f64 {
        if self.time > 0.0 {
            self.depth / self.time
        } else {
            0.0
        }
    }
}

// ---- state persistence (checkpoints): the drilled depths ----

impl RopTracker {
    /// As [`crate::bounce::BounceTracker::restart_steady_part`]: moves the
    /// steady part's start when no step has reached it yet.
    pub fn restart_steady_part(&mut self, steady_from: f64, time_reached: f64) -> bool {
        if steady_from == self.steady_from {
            return true;
        }
        if time_reached >= steady_from {
            return false;
        }
        self.steady_from = steady_from;
        self.steady = DrilledDepth::default();
        true
    }
}

impl Persist for RopTracker {
    fn persist(&mut self, state: &mut dyn StateVisitor) -> Result<(), StateError> {
        state.f64("steady_from", &mut self.steady_from)?;
        let mut depths = [self.total.depth, self.total.time, self.steady.depth, self.steady.time];
        state.f64s("total_and_steady_depth_time", &mut depths)?;
        [self.total.depth, self.total.time, self.steady.depth, self.steady.time] = depths;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand values: K = 1e-9, a = 1, b = 0.5, W_t = 10 kN, d_b = 0.2159 m (8½ in),
    /// W = 150 kN, N = 100 RPM: (140e3/0.2159)·1e-9·10 = 6.4845e-3 m/s.
    #[test]
    fn bingham_by_hand() {
        let rop = bingham_rop(1e-9, 1.0, 0.5, 10e3, 0.2159, 150e3, 100.0);
        assert!((rop - 140e3 / 0.2159 * 1e-9 * 10.0).abs() < 1e-15);
        assert_eq!(bingham_rop(1e-9, 1.0, 0.5, 10e3, 0.2159, 5e3, 100.0), 0.0);
        assert_eq!(bingham_rop(1e-9, 1.0, 0.5, 0.0, 0.2159, 0.0, 100.0), 0.0);
    }

    /// ε = 100 MPa, ζ = 0.6, W_f = 20 kN, d_b = 0.2 m, W = 80 kN, 120 RPM:
    /// δ = 60e3/(0.6·100e6·0.1) = 0.01 m per revolution, ROP = 0.02 m/s.
    #[test]
    fn detournay_by_hand() {
        let rop = detournay_rop(100e6, 0.6, 20e3, 0.2, 80e3, 120.0);
        assert!((rop - 0.02).abs() < 1e-15);
        assert_eq!(detournay_rop(100e6, 0.6, 20e3, 0.2, 10e3, 120.0), 0.0);
    }

    #[test]
    fn drilled_depth_integrates_the_rate() {
        let mut drilled = DrilledDepth::default();
        for _ in 0..1000 {
            drilled.advance(0.01, 1e-3);
        }
        assert!((drilled.depth - 0.01).abs() < 1e-15);
        assert!((drilled.mean_rop() - 0.01).abs() < 1e-14);
    }
}
