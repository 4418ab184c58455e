//! The RGD bit–rock law ([`crate::rgd`], issue 19) on the generalized-α
//! step: the law's WOB and TOB drive both fields' bit rows in the step
//! that produces them. The law's equations stay in [`crate::rgd`]; this
//! module couples.
//!
//! Which terms are implicit. The step balances forces at n+1−αf; the bit's
//! new levels `u_bⁿ⁺¹ = U − c_a G` and `φ_bⁿ⁺¹ = Φ − c_t TOB` are linear in
//! the law's loads through the influence columns `S⁻¹ e_bit` of the two
//! systems (the solves without the loads done once, as for the unilateral
//! contact and the torsional bit). The delayed term `u_b(tⁿ⁺¹ − t_n)` is
//! the bit's known past (t_n > dt: the delayed time lies before tⁿ) read
//! from the history — explicit, but taken at the new level, not lagged.
//! The current-time terms are implicit: the cutting force
//! `W_c = ζεa·n(u_bⁿ⁺¹ − u_d)` is a rock spring `nζεa` on the bit row plus a
//! known force, and like every smooth force of the method it is split,
//! `(1−αf) W_cⁿ⁺¹ + αf W_cⁿ` (likewise T_c); the flats' force and the
//! stick torque are set-valued reactions and enter as one unknown at
//! n+1−αf (split, a held reaction would alternate from step to step: the
//! torsional bit's measured chatter, [`super::torsion`]). The axial law is
//! solved exactly with [`crate::rgd::generalized_alpha_axial`], the torque
//! with [`crate::rgd::bit_torque`] inside the torsional step's own bit
//! solve (so a clipped motor torque re-solves the law with the clipped
//! response, the same machinery as the Coulomb–Stribeck bit).
//!
//! The delay t_n depends on φ_bⁿ⁺¹. Predictor: φ_bⁿ⁺¹ with the last step's
//! TOB (the torsional solve without TOB is already known, so the guess errs
//! only by the TOB's change over a step times the bit's compliance, O(dt³)
//! while slipping); one corrector pass with the φ_bⁿ⁺¹ it gives. The
//! delay's error after the corrector is the square of the predictor's
//! relative error (the fixed point's contraction is `c_t ∂TOB/∂φ`, small),
//! far below the method's O(dt²), so the step keeps generalized-α's second
//! order wherever the law is smooth (cutting, slipping forward). Lift-off,
//! landing and stick–slip transitions are first order, as in any scheme.
//!
//! History: each new level enters the bit's ring buffer with the method's
//! own velocities (`u̇_b`, `φ̇_b` of Newmark's update) for the Hermite
//! interpolation; no smoothing is needed (the explicit scheme's three-level
//! mean removes an undamped Nyquist mode; generalized-α damps unresolved
//! modes at ρ∞ < 1 and its velocities are not differences of levels).

use super::torsion::BitResponse;
use crate::alpha::GeneralizedAlpha;
use crate::bit_history::{BitSample, HistoryError};
use crate::rgd::{bit_torque, generalized_alpha_axial, Contact, RgdDrilling, RgdStep};
use bitbounce_state::{StateError, StateVisitor, VisitorExt};

/// Corrector passes of the delay after its predictor (module doc).
pub(super) const DELAY_CORRECTORS: usize = 1;

/// The law in the implicit run: the law, history and feed (shared with the
/// explicit run), and the axial influence column.
#[derive(Debug, Clone)]
pub(super) struct ImplicitRgd {
    /// `last` is the law at the current level n.
    pub drilling: RgdDrilling,
    /// `S⁻¹ e_bit` of the axial system, m/s² per N.
    pub influence: Vec<f64>,
}

/// The axial bit's response over a step to the law's load G (N):
/// `u_bⁿ⁺¹ = predicted − compliance·G` (m, the bit's advance including the
/// frame's feed; m/N).
#[derive(Debug, Clone, Copy)]
pub(super) struct AxialResponse {
    pub predicted: f64,
    pub compliance: f64,
}

impl ImplicitRgd {
    /// The law's levels n+1 at `time_next` (s) from both bits' responses:
    /// the step (WOB and TOB level values, depth, delay, contact, stick)
    /// and the axial load G to subtract along the influence column, N.
    pub fn solve(
        &self,
        params: GeneralizedAlpha,
        time_next: f64,
        axial: AxialResponse,
        bit: BitResponse,
    ) -> Result<(RgdStep, f64), HistoryError> {
        let (law, last) = (&self.drilling.law, &self.drilling.last);
        let (weight, alpha_f) = (1.0 - params.alpha_f, params.alpha_f);
        let cutting_torque_now = alpha_f * law.cutting_torque(last.depth.max(0.0));
        let hold = bit.free_speed * bit.scale;
        let mut angle = bit.free_angle - bit.compliance * last.tob;
        let mut step = *last;
        let mut load = 0.0;
        for _ in 0..=DELAY_CORRECTORS {
            let delayed = match self.drilling.history.delayed(time_next, angle)? {
                Some(delayed) => delayed,
                None => return Err(HistoryError::Exhausted { angle, oldest: angle }),
            };
            let (u, cutting, flat, depth, contact) =
                generalized_alpha_axial(law, axial.predicted, axial.compliance, weight, delayed.displacement);
            let friction = law.friction_torque(flat);
            let forward = weight * law.cutting_torque(depth.max(0.0)) + cutting_torque_now + friction;
            let (tob, stick) = bit_torque(hold, forward, friction);
            angle = bit.free_angle - bit.compliance * tob;
            load = weight * cutting + flat;
            step = RgdStep {
                displacement: u,
                angle,
                wob: cutting + flat,
                tob,
                depth,
                delay: delayed.delay,
                contact,
                stick,
            };
        }
        Ok((step, load))
    }

    /// Level n+1 (`time`, s) into the history: the bit's advance `V₀t + d_b`
    /// (m) and speed `V₀ + v_b` (m/s) from the string's frame, its angle
    /// and angular velocity (rad, rad/s).
    pub fn record(&mut self, time: f64, (displacement, velocity): (f64, f64), (angle, angular_velocity): (f64, f64)) {
        let v0 = self.drilling.feed_rate;
        self.drilling.history.push(BitSample {
            time,
            displacement: v0 * time + displacement,
            velocity: v0 + velocity,
            angle,
            angular_velocity,
        });
    }

    /// The feed, the history and the law at level n (the implicit step
    /// computes it at the end of the step before: it is state).
    pub fn persist(&mut self, state: &mut dyn StateVisitor) -> Result<(), StateError> {
        self.drilling.persist(state)?;
        let step = &mut self.drilling.last;
        let mut values = [step.displacement, step.angle, step.wob, step.tob, step.depth, step.delay];
        state.f64s("rgd/last_displacement_angle_wob_tob_depth_delay", &mut values)?;
        [step.displacement, step.angle, step.wob, step.tob, step.depth, step.delay] = values;
        let mut contact = match step.contact {
            Contact::Cutting => 0,
            Contact::Flats => 1,
            Contact::LiftOff => 2,
        };
        state.u64("rgd/last_contact", &mut contact)?;
        step.contact = match contact {
            0 => Contact::Cutting,
            1 => Contact::Flats,
            _ => Contact::LiftOff,
        };
        state.bool("rgd/last_stick", &mut step.stick)
    }
}
