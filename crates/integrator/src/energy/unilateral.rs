//! The explicit scheme's account of a unilateral bit.
//!
//! Unsplit (the bit solved with the string's step: a bit below a shock sub
//! whose contact the step resolves, or one lumped with the collar bottom
//! without an end region), the bit's equation times `(yⁿ⁺¹ − yⁿ⁻¹)/2`
//! adds its kinetic energy and the shock sub's to the string's telescoping
//! sum, and the contact's work `−(F − WOB0)(yⁿ⁺¹ − yⁿ⁻¹)/2` splits exactly
//! into the rock's work `−(F − WOB0)(sⁿ⁺¹ − sⁿ⁻¹)/2`, the change of the
//! contact's pair energy `½ (V(δⁿ) + V(δⁿ⁺¹))`, its loss `D_c` and the
//! midpoint error `e` ([`contact_terms`]). So the residual is `−Σ e`:
//! zero except at the steps whose penetrations n±1 straddle the lift-off
//! one (a landing or a lift-off within the step), there at most
//! `k_r (δⁿ⁺¹ − δⁿ⁻¹)²/16` each, O(dt²) a transition, of either sign.
//!
//! Sub-cycled below a shock sub, the bit body's energy is its own sub-steps'
//! ([`SubstepEnergy`](crate::SubstepEnergy)): the residual is then the split's
//! interface error ([`EnergyBudget::interface_error`]) less the sub-steps'
//! midpoint errors, plus rounding. A bit lumped with the collar bottom and
//! sub-cycled with the string's end region: [`super::end_region`].

use super::{contact_potential, contact_terms, energy_parts, DiscreteEnergy, ENERGY_SCOPE};
use crate::boundary::Bottom;
use crate::state::StateView;

impl DiscreteEnergy {
    /// [`DiscreteEnergy::observe`] of an explicit level with a unilateral bit.
    pub(super) fn observe_unilateral(
        &mut self,
        view: &StateView<'_>,
        u_prev: &[f64],
        u_next: &[f64],
    ) -> Result<(), String> {
        let scope = || format!("the energy account needs {ENERGY_SCOPE}");
        let (Some(bit), Some(law)) = (view.bit, self.contact) else { return Err(scope()) };
        let Some((bit_prev, bit_next)) = bit.levels else { return Err(scope()) };
        let split = match (bit.substeps.is_some(), view.bottom, bit.energy) {
            (false, _, _) => None,
            (true, Bottom::ShockSub { .. }, Some(energy)) => Some(energy),
            (true, Bottom::ShockSub { .. }, None) => {
                return Err(format!("{} (the sub-cycled bit's stepper keeps no sub-step account)", scope()))
            }
            (true, Bottom::Rigid, Some(energy)) => {
                let Some(first) = energy.region else { return Err(scope()) };
                self.observe_end_region(view, (u_prev, u_next), first, energy);
                return Ok(());
            }
            (true, Bottom::Rigid, None) => {
                return Err(format!("{} (the sub-cycled end region's stepper keeps no sub-step account)", scope()))
            }
        };
        let (dt, last, n, y) = (view.dt, view.collar_bottom(), view.step as i64, bit.displacement);
        let (rig_lower, rig_upper) = self.string_and_rig(view, u_prev, u_next, view.u.len());
        let v = |i: usize| (u_next[i] - u_prev[i]) / (2.0 * dt);
        let Some(energy) = split else {
            // Unsplit: the rock as the step's contact sees it, its drilled offset of level n.
            let raw = |step: i64| self.operation.rock(&self.rock, step as f64 * dt).displacement;
            let offset = view.rock.displacement - raw(n);
            let rock = *self.rock_levels.get_or_insert([raw(n - 1) + offset, raw(n) + offset]);
            let s_next = raw(n + 1) + offset;
            if self.initial.is_none() {
                let mut parts = energy_parts(view, (u_prev, bit_prev), (view.u, y), law.mass);
                parts.rig_spring = rig_lower;
                let contact =
                    0.5 * (contact_potential(&law, bit_prev - rock[0]) + contact_potential(&law, y - rock[1]));
                self.initial = Some(parts.total() + contact);
            }
            let b = &mut self.budget;
            if let Bottom::ShockSub { damping, .. } = view.bottom {
                let rate = v(last) - (bit_next - bit_prev) / (2.0 * dt);
                b.dissipated_shock_sub += dt * damping * rate * rate;
            }
            let force = bit.contact_force - law.static_wob;
            b.excitation_work += -force * 0.5 * (s_next - rock[0]);
            let (loss, bound) = contact_terms(&law, bit.contact_force, bit_prev - rock[0], bit_next - s_next);
            b.dissipated_contact += loss;
            b.kink_bound += bound;
            b.parts = energy_parts(view, (view.u, y), (u_next, bit_next), law.mass);
            b.parts.rig_spring = rig_upper;
            b.contact = 0.5 * (contact_potential(&law, y - rock[1]) + contact_potential(&law, bit_next - s_next));
            self.rock_levels = Some([rock[1], s_next]);
            self.close();
            return Ok(());
        };
        // Sub-cycled: the string without the shock sub, the body at its sub-steps.
        if self.initial.is_none() {
            let mut parts = energy_parts(view, (u_prev, 0.0), (view.u, 0.0), 0.0);
            (parts.rig_spring, parts.shock_sub) = (rig_lower, 0.0);
            self.initial = Some(parts.total() + energy.before);
        }
        let b = &mut self.budget;
        if let Bottom::ShockSub { stiffness, damping } = view.bottom {
            // The string's node L feels `K yⁿ + c_s ẏⁿ − K ū_L − c_s u̇_L`.
            let on_string = energy.string_force - stiffness * 0.5 * (u_next[last] + u_prev[last]) - damping * v(last);
            b.interface_error += on_string * 0.5 * (u_next[last] - u_prev[last]) - energy.interface_work;
        }
        b.dissipated_string += energy.dissipated_ground;
        b.dissipated_shock_sub += energy.dissipated_shock_sub;
        b.dissipated_contact += energy.dissipated_contact;
        b.excitation_work += energy.rock_work;
        b.kink_bound += energy.kink_bound;
        b.parts = energy_parts(view, (view.u, 0.0), (u_next, 0.0), 0.0);
        b.parts.rig_spring = rig_upper;
        b.parts.shock_sub = energy.shock_sub;
        b.parts.kinetic += energy.kinetic;
        b.contact = energy.contact;
        self.close();
        Ok(())
    }
}
