//! The explicit scheme's account of a bit lumped with the collar bottom and
//! sub-cycled with the string's end region (the last
//! [`END_REGION_ELEMENTS`](crate::END_REGION_ELEMENTS) elements at the bit's
//! sub-step `h = dt/M`).
//!
//! The string above the region's first node f (the interface) is the
//! string's account at its levels, f included, the element below f left
//! out: on f it is a load, `k_f (u_{f+1} − u_f)ⁿ`, working along
//! `(u_fⁿ⁺¹ − u_fⁿ⁻¹)/2`. The region's nodes (the bit's mass on the last)
//! are their own sub-steps' account ([`RegionEnergy`]): each sub-step's
//! equations times `(y⁺ − y⁻)/2` telescope into the kinetic energy
//! `½ Σ m ((y⁺ − y)/h)²`, the element strain `½ k Δʲ Δʲ⁺¹` (the interface at
//! its interpolated sub-levels xʲ), the contact's pair energy and loss, the
//! rock's work and the dashpots' `h c ẏ²`, exactly as the sub-cycled bit's
//! ([`SubstepEnergy`]), and leave the interface's
//! `½ k_f (y₁ − x)ʲ (xʲ⁺¹ − xʲ⁻¹)`: the string's end's work on the region
//! as the sub-steps see it. The two sides of the interface are the split's
//! coupling, so their difference is its interface error
//! ([`EnergyBudget::interface_error`](super::EnergyBudget::interface_error)),
//! and the residual is that error less the sub-steps' midpoint errors
//! (within [`EnergyBudget::kink_bound`](super::EnergyBudget::kink_bound)),
//! plus rounding.

use super::{contact_potential, parts_upto, DiscreteEnergy};
use crate::boundary::BitContact;
use crate::state::StateView;
use crate::subcycle::SubstepEnergy;

/// The end region's nodes and elements (local 0 the interface): node
/// masses (kg, the bit's added on the last) and dashpots (N·s/m), element
/// stiffnesses (N/m), the bit's law and the sub-step h (s).
pub(crate) struct RegionEnergy<'a> {
    pub masses: &'a [f64],
    pub damping: &'a [f64],
    pub stiffness: &'a [f64],
    pub bit: BitContact,
    pub h: f64,
}

impl RegionEnergy<'_> {
    /// The region's `[kinetic, strain, contact]` at the sub-pair of levels
    /// `lower`, `upper` (m; index 0 ignored, the interface at `x`, m), the
    /// rock at them `rock` (m), J.
    pub fn parts(&self, lower: &[f64], upper: &[f64], x: (f64, f64), rock: [f64; 2]) -> [f64; 3] {
        let k = lower.len() - 1;
        let (l, u) = (|i: usize| if i == 0 { x.0 } else { lower[i] }, |i: usize| if i == 0 { x.1 } else { upper[i] });
        let mass = |i: usize| self.masses[i] + if i == k { self.bit.mass } else { 0.0 };
        let kinetic = (1..=k).map(|i| 0.5 * mass(i) * ((u(i) - l(i)) / self.h).powi(2)).sum();
        let strain = (1..=k).map(|i| 0.5 * self.stiffness[i - 1] * (l(i) - l(i - 1)) * (u(i) - u(i - 1))).sum();
        let contact =
            0.5 * (contact_potential(&self.bit, lower[k] - rock[0]) + contact_potential(&self.bit, upper[k] - rock[1]));
        [kinetic, strain, contact]
    }

    /// The sum of [`Self::parts`], J.
    pub fn pair(&self, lower: &[f64], upper: &[f64], x: (f64, f64), rock: [f64; 2]) -> f64 {
        self.parts(lower, upper, x, rock).iter().sum()
    }
}

impl DiscreteEnergy {
    /// [`DiscreteEnergy::observe`] of an explicit level whose lumped bit is
    /// sub-cycled with the string's end region from node `first`.
    pub(super) fn observe_end_region(
        &mut self,
        view: &StateView<'_>,
        (u_prev, u_next): (&[f64], &[f64]),
        first: usize,
        energy: SubstepEnergy,
    ) {
        let (rig_lower, rig_upper) = self.string_and_rig(view, u_prev, u_next, first + 1);
        if self.initial.is_none() {
            let mut parts = parts_upto(view, (u_prev, 0.0), (view.u, 0.0), 0.0, first + 1);
            parts.rig_spring = rig_lower;
            self.initial = Some(parts.total() + energy.before);
        }
        let b = &mut self.budget;
        // The string's side of the interface: the element below f on f.
        b.interface_error += energy.string_force * 0.5 * (u_next[first] - u_prev[first]) - energy.interface_work;
        b.dissipated_string += energy.dissipated_ground;
        b.dissipated_contact += energy.dissipated_contact;
        b.excitation_work += energy.rock_work + energy.load_work;
        b.kink_bound += energy.kink_bound;
        b.parts = parts_upto(view, (view.u, 0.0), (u_next, 0.0), 0.0, first + 1);
        b.parts.rig_spring = rig_upper;
        b.parts.kinetic += energy.kinetic;
        b.parts.strain += energy.strain;
        b.contact = energy.contact;
        self.close();
    }
}
