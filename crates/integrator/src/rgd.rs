//! The RGD bit–rock law (Richard, Germay & Detournay, J. Sound Vib. 305,
//! 2007; issue 19) in the explicit time step: the bit's WOB and TOB from
//! its depth of cut, solved inside the step with the bit's new levels.
//!
//! Depth of cut `d = n (u_b(t) − u_b(t − t_n))`, the delay from the bit's
//! history ([`crate::bit_history`]). The law is taken at tⁿ, centred like
//! the scheme's boundary springs: t_n solves the delay equation for φⁿ
//! (known), `u_b(tⁿ − t_n)` is interpolated from the stored levels (t_n >
//! dt: the bit turns less than a blade spacing per step), and the current
//! displacement is `ū = (uⁿ⁺¹ + uⁿ⁻¹)/2`, linear in the unknown uⁿ⁺¹. The
//! bit node's update is `u = free − (W − W₀)/D_a` (D_a its
//! `m/dt² + c/(2dt)`, W₀ the static WOB the dynamics is about), with `W(u)`
//! piecewise linear and non-decreasing — cutting `W = ζεa·n(ū − u_d) + σal`
//! when that gives d > 0; lift-off `W = 0` when that gives d ≤ 0; else the
//! flats hold the bit at d = 0 (ū = u_d) with `W = D_a(free − u) + W₀ ∈
//! (0, σal]` (the set-valued contact of the paper's steady state). The
//! root is unique; each branch is closed form. (A force taken at n+1
//! alone damps at O(dt): measured, it put the onset of rgd-vertical.toml's
//! axial instability 2.5 % low at 600 elements and 1.3 % at 1200.)
//!
//! Torque: `T = ½εa²d + ½μγa W_f` with W_f the flats' force (σal while
//! cutting, W at d = 0, none at lift-off). The torque does not depend on ω
//! away from ω = 0, so the stick solve of [`crate::torsion`] (Moreau–Jean:
//! the torque that holds the bit over the step, `T_hold = D_t(free_t − φⁿ)`,
//! compared with the set-valued bound) closes in one comparison.
//! Backward rotation follows the paper's rule that the cutters cut only
//! forward: at ω = 0 the torque is anywhere in `[−T_f, T_c + T_f]`; the bit
//! slips forward with `T_c + T_f` above it, backward with `−T_f` (friction
//! only, no cutting) below it.
//!
//! In the run ([`RgdDrilling`], carried by [`crate::ExplicitStepper`]) the
//! string's displacements are about the steady drilling state in a frame
//! fed at the steady rate of penetration V₀ (the block fed at V₀; the
//! steady viscous drag `c V₀` is carried by the hook like the static
//! loads): the bit's advance is `u_b = V₀ t + u_L`, u_L the collar-bottom
//! node's displacement from its static place.

use crate::bit_history::{BitHistory, BitSample, Delayed, HistoryError};
use bitbounce_model::RgdParameters;
use bitbounce_state::{StateError, StateVisitor};
use std::f64::consts::TAU;

/// The law's parameters with the bit radius a (m), SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RgdLaw {
    pub parameters: RgdParameters,
    pub radius: f64,
}

/// A bit node's update without the law's load: `next = free − load/denominator`
/// (m or rad; N/m or N·m/rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeUpdate {
    pub free: f64,
    pub denominator: f64,
}

/// How the bit meets the rock over the step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contact {
    /// d > 0: cutting and fully mobilised flats.
    Cutting,
    /// d = 0: the flats carry the WOB (≤ σal), no cutting.
    Flats,
    /// d ≤ 0 with no force: off the rock.
    LiftOff,
}

/// The bit's levels n+1 and the law's loads over the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RgdStep {
    /// u_b and φ_b at n+1, m and rad.
    pub displacement: f64,
    pub angle: f64,
    /// WOB W and TOB T, N and N·m.
    pub wob: f64,
    pub tob: f64,
    /// Depth of cut per revolution d, m, and the delay t_n, s.
    pub depth: f64,
    pub delay: f64,
    pub contact: Contact,
    /// ω_b = 0 over the step.
    pub stick: bool,
}

impl RgdLaw {
    /// Cutting stiffness `n ζ ε a`, N/m: dW_c/du_b.
    pub fn cutting_stiffness(&self) -> f64 {
        let p = &self.parameters;
        f64::from(p.blades) * p.cutting_ratio * p.intrinsic_specific_energy * self.radius
    }

    /// Fully mobilised flat force `W_f = σ a l`, N.
    pub fn flat_force(&self) -> f64 {
        self.parameters.contact_strength * self.radius * self.parameters.wear_flat_length
    }

    /// Cutting torque `T_c = ½ ε a² d`, N·m, for depth `depth` (m).
    pub fn cutting_torque(&self, depth: f64) -> f64 {
        0.5 * self.parameters.intrinsic_specific_energy * self.radius * self.radius * depth
    }

    /// Friction torque `T_f = ½ μ γ a W_f`, N·m, for the flats' force `flat` (N).
    pub fn friction_torque(&self, flat: f64) -> f64 {
        0.5 * self.parameters.friction * self.parameters.geometry * self.radius * flat
    }

    /// The axial solve (module doc): u_b at n+1, W, d, the flats' force,
    /// contact. The law sees the centred `ū = (uⁿ⁺¹ + uⁿ⁻¹)/2` (`prev` is
    /// uⁿ⁻¹), like the scheme's boundary springs: a force taken at n+1
    /// alone would damp the step at O(dt) (measured: it moved the onset of
    /// rgd-vertical.toml's axial instability 2.5 % low at 600 elements,
    /// 1.3 % at 1200 — first order).
    fn axial(&self, axial: NodeUpdate, static_wob: f64, prev: f64, delayed_u: f64) -> (f64, f64, f64, f64, Contact) {
        let (d_a, k) = (axial.denominator, self.cutting_stiffness());
        let n = f64::from(self.parameters.blades);
        let flat = self.flat_force();
        let u = (d_a * axial.free + static_wob - flat - k * (0.5 * prev - delayed_u)) / (d_a + 0.5 * k);
        let mean = 0.5 * (u + prev);
        if mean > delayed_u {
            return (u, k * (mean - delayed_u) + flat, n * (mean - delayed_u), flat, Contact::Cutting);
        }
        let u = axial.free + static_wob / d_a;
        let mean = 0.5 * (u + prev);
        if mean <= delayed_u {
            return (u, 0.0, n * (mean - delayed_u), 0.0, Contact::LiftOff);
        }
        let u = 2.0 * delayed_u - prev;
        let wob = d_a * (axial.free - u) + static_wob;
        (u, wob, 0.0, wob, Contact::Flats)
    }

    /// One step of the bit under the law: `prev` u_b at n−1 (m), `delayed`
    /// the delay at tⁿ, `angle_now` φⁿ (module doc for the rules).
    pub fn step(
        &self,
        axial: NodeUpdate,
        static_wob: f64,
        prev: f64,
        torsional: NodeUpdate,
        angle_now: f64,
        delayed: Delayed,
    ) -> RgdStep {
        let (u, wob, depth, flat, contact) = self.axial(axial, static_wob, prev, delayed.displacement);
        let friction = self.friction_torque(flat);
        let forward = self.cutting_torque(depth.max(0.0)) + friction;
        let hold = torsional.denominator * (torsional.free - angle_now);
        let (tob, stick) = bit_torque(hold, forward, friction);
        let angle = if stick { angle_now } else { torsional.free - tob / torsional.denominator };
        RgdStep { displacement: u, angle, wob, tob, depth, delay: delayed.delay, contact, stick }
    }
}

/// The torque rule at the bit (module doc, the paper's rule that the
/// cutters cut only forward), N·m: `hold` the torque that keeps the bit at
/// rest over the step, `forward` the law's torque of forward rotation
/// (cutting and friction), `friction` its friction torque T_f. Returns the
/// TOB and whether the bit sticks: it slips forward with `forward` when the
/// hold exceeds it, backward with `−friction` (no cutting) below
/// `−friction`, and sticks with the hold in between (the set-valued torque).
pub fn bit_torque(hold: f64, forward: f64, friction: f64) -> (f64, bool) {
    if hold > forward {
        (forward, false)
    } else if hold < -friction {
        (-friction, false)
    } else {
        (hold, true)
    }
}

/// The bit's axial level n+1 on the generalized-α step
/// ([`crate::implicit`]), m and N: the step gives the bit's displacement
/// `u = U − c G` linear in the law's load G (U the displacement without it,
/// `predicted`, m; c = βdt² z_b the bit's compliance over the step, m/N),
/// and the load G is the law's cutting force `W_c = ζεa·n(u − u_d)` (u_d
/// `delayed`, u_b at the delayed time) weighted by `weight` (1 − αf: the
/// cutting force is split between levels like every smooth force) plus the
/// flats' force W_f at n+1 (σal while cutting, a reaction in [0, σal] at
/// d = 0, none at lift-off: the set-valued part is one unknown, not split).
/// G(u) is maximal monotone, so the root is unique and each branch is
/// closed form: cutting when `U − cσal > u_d`, lift-off when `U ≤ u_d`,
/// else the flats hold the bit at d = 0 with `W_f = (U − u_d)/c`. Returns
/// (u, W_c, W_f, d, contact).
pub fn generalized_alpha_axial(
    law: &RgdLaw,
    predicted: f64,
    compliance: f64,
    weight: f64,
    delayed: f64,
) -> (f64, f64, f64, f64, Contact) {
    let (k, flat) = (law.cutting_stiffness(), law.flat_force());
    let n = f64::from(law.parameters.blades);
    if predicted - compliance * flat > delayed {
        let gap = (predicted - compliance * flat - delayed) / (1.0 + compliance * weight * k);
        return (delayed + gap, k * gap, flat, n * gap, Contact::Cutting);
    }
    if predicted <= delayed {
        return (predicted, 0.0, 0.0, n * (predicted - delayed), Contact::LiftOff);
    }
    (delayed, 0.0, (predicted - delayed) / compliance, 0.0, Contact::Flats)
}

/// The law in a run: the law, the bit's history, the frame's feed and the
/// last step's result.
#[derive(Debug, Clone)]
pub struct RgdDrilling {
    pub law: RgdLaw,
    pub history: BitHistory,
    /// V₀, m/s: the feed of the string's frame (module doc).
    pub feed_rate: f64,
    /// W₀, N: the static WOB the axial dynamics is about.
    pub static_wob: f64,
    /// The step from tⁿ (after `compute_next`).
    pub last: RgdStep,
    /// Why the delay could not be found (the run stops with it).
    pub failure: Option<HistoryError>,
}

/// What observers see of the law at level n.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RgdView {
    /// The step from tⁿ: WOB, TOB, depth of cut, delay, contact, stick.
    pub step: RgdStep,
    /// The bit's advance u_b(tⁿ) = V₀ tⁿ + u_L, m.
    pub advance: f64,
    /// V₀, m/s.
    pub feed_rate: f64,
    /// W₀, N.
    pub static_wob: f64,
}

impl RgdDrilling {
    /// The law at steady drilling: feed V₀ (m/s), WOB W₀ (N), the bit at
    /// `angle` (rad) turning at `omega` (rad/s) at time `time` (s), its past
    /// the steady motion at step `dt` (s).
    pub fn steady(law: RgdLaw, static_wob: f64, feed_rate: f64, time: f64, dt: f64, angle: f64, omega: f64) -> Self {
        let mut history = BitHistory::new(law.parameters.blades);
        history.fill_steady(time, dt, feed_rate * time, feed_rate, angle, omega);
        let depth = TAU * feed_rate / omega;
        let flat = law.flat_force().min(static_wob);
        let last = RgdStep {
            displacement: feed_rate * time,
            angle,
            wob: static_wob,
            tob: law.cutting_torque(depth) + law.friction_torque(flat),
            depth,
            delay: TAU / (f64::from(law.parameters.blades) * omega),
            contact: if depth > 0.0 { Contact::Cutting } else { Contact::Flats },
            stick: false,
        };
        RgdDrilling { law, history, feed_rate, static_wob, last, failure: None }
    }

    /// The bit's levels n+1 from level n at `time` (s): `axial` the
    /// collar-bottom node's update in the string's frame (m) and
    /// `axial_prev` its uⁿ⁻¹ there, `torsional` the bit node's update (rad),
    /// `angle_now` φⁿ (rad), `dt` the step (s). The law is taken at tⁿ,
    /// centred: the delay for φⁿ, the displacement `(uⁿ⁺¹ + uⁿ⁻¹)/2`.
    /// Returns `u_L`ⁿ⁺¹ in the string's frame and the step, or the
    /// history's failure.
    pub fn advance(
        &mut self,
        time: f64,
        dt: f64,
        axial: NodeUpdate,
        axial_prev: f64,
        torsional: NodeUpdate,
        angle_now: f64,
    ) -> Result<(f64, RgdStep), HistoryError> {
        let delayed = match self.history.delayed(time, angle_now)? {
            Some(delayed) => delayed,
            None => return Err(HistoryError::Exhausted { angle: angle_now, oldest: angle_now }),
        };
        let offset = self.feed_rate * (time + dt);
        let framed = NodeUpdate { free: axial.free + offset, ..axial };
        let prev = axial_prev + self.feed_rate * (time - dt);
        let step = self.law.step(framed, self.static_wob, prev, torsional, angle_now, delayed);
        self.last = step;
        Ok((step.displacement - offset, step))
    }

    /// Records level n+1 (time `time_next`, s) once computed: the newest
    /// sample (level n) becomes the smoothed one, `(xⁿ⁺¹ + 2xⁿ + xⁿ⁻¹)/4`
    /// with the centred velocities, and n+1 enters as computed with
    /// backward differences (corrected at the next level). `axial` and
    /// `angle` are `(n−1, n, n+1)` of u_L (string frame, m) and φ_b (rad).
    ///
    /// Why smoothed: the delayed term is the law's only explicit feedback,
    /// and unfiltered it feeds the grid's highest mode (at the Courant-1
    /// step the chain's Nyquist mode, ~1/(2dt), is undamped by the scheme):
    /// measured on rgd-vertical.toml at 170 rpm, a linearly stable speed, a
    /// 510 Hz oscillation grew at ≈ 0.3 1/s. The three-level mean removes
    /// the Nyquist component exactly, is exact on steady drilling (linear
    /// in t) and errs by `dt² ẍ/4`: second order, the scheme's own.
    pub fn record(&mut self, time_next: f64, dt: f64, axial: [f64; 3], angle: [f64; 3]) {
        let v0 = self.feed_rate;
        let mean = |x: [f64; 3]| 0.25 * (x[0] + 2.0 * x[1] + x[2]);
        let time_now = time_next - dt;
        self.history.correct_newest(BitSample {
            time: time_now,
            displacement: mean(axial) + v0 * time_now,
            velocity: (axial[2] - axial[0]) / (2.0 * dt) + v0,
            angle: mean(angle),
            angular_velocity: (angle[2] - angle[0]) / (2.0 * dt),
        });
        self.history.push(BitSample {
            time: time_next,
            displacement: axial[2] + v0 * time_next,
            velocity: (axial[2] - axial[1]) / dt + v0,
            angle: angle[2],
            angular_velocity: (angle[2] - angle[1]) / dt,
        });
    }

    /// The view at level n with `u_L`ⁿ = `axial_now` (m) at `time` (s).
    pub fn view(&self, time: f64, axial_now: f64) -> RgdView {
        RgdView {
            step: self.last,
            advance: self.feed_rate * time + axial_now,
            feed_rate: self.feed_rate,
            static_wob: self.static_wob,
        }
    }

    /// The history, for checkpoints (the step is recomputed by `prepare`).
    pub fn persist(&mut self, state: &mut dyn StateVisitor) -> Result<(), StateError> {
        state.constant("rgd/feed_rate", self.feed_rate)?;
        self.history.persist(state, "rgd/history")
    }
}

#[cfg(test)]
mod tests;
