//! The implicit scheme's account: the energy at the levels, J,
//! `½ Σ m v² + ½ Σ k Δu² + ½ k u₀² + ½ K (u_L − s)²` (a unilateral bit:
//! its kinetic energy, the shock sub to it and the contact potential
//! `V(δ)`, [`contact_potential`]), with the dashpots' loss and the rock's
//! work between levels at the mean velocities, `c v̄² dt` (the shock sub's
//! in the explicit account's form, with `s̄` and `ṡ̄`).
//!
//! Generalized-α at ρ∞ = 1 is the trapezoidal rule, which moves `Δu = dt v̄`
//! and balances this account to rounding (measured 2e-15 of the work);
//! below 1 the residual is its algorithmic dissipation. The loads at
//! `n+1−αf` are taken as the scheme applies them: a scheduled pressure
//! gradient's nodal load (seed eq. 2) at the gradient `gⁿ + (1−αf)(gⁿ⁺¹ − gⁿ)`
//! along `Δu`, and a unilateral bit's contact force
//! `F̃ = (1−αf) Fⁿ⁺¹ + αf Fⁿ` along the bit's `Δy`. That contact work splits
//! exactly into the rock's `−(F̃ − WOB0) Δs`, the potential's change, the
//! contact's loss `D_c = (F̃ − F̃_el) Δδ` (F_el the elastic law at the
//! levels' penetrations, weighted alike) and the quadrature error
//! `e = (F̃_el − WOB0) Δδ − ΔV`: at ρ∞ = 1 the trapezoidal rule on the
//! piecewise-linear `V′` is exact but across the kink at δ* = −WOB0/k_r,
//! where `|e| ≤ k_r Δδ²/8` ([`EnergyBudget::kink_bound`]); so the residual is
//! `−Σ e` within that bound, plus rounding.

use super::{contact_potential, DiscreteEnergy, EnergyParts, ENERGY_SCOPE};
use crate::boundary::{BitContact, Bottom};
use crate::state::{Rates, StateView};
use bitbounce_state::{StateError, StateVisitor, VisitorExt};

/// One level of the implicit scheme, kept for the next: displacements,
/// velocities (m, m/s), the rock (m, m/s, m/s²), the time (s) and a
/// unilateral bit's `(y, ẏ, F, s)` (m, m/s, N, m: s the rock as its
/// contact took it).
#[derive(Debug, Clone, Default)]
pub struct Level {
    u: Vec<f64>,
    v: Vec<f64>,
    rock: (f64, f64, f64),
    time: f64,
    bit: [f64; 4],
}

/// The elastic contact force `max(0, WOB0 + k_r δ)`, N, at penetration δ (m).
fn elastic_force(law: &BitContact, penetration: f64) -> f64 {
    (law.static_wob + law.rock_stiffness * penetration).max(0.0)
}

impl DiscreteEnergy {
    pub(super) fn observe_implicit(&mut self, view: &StateView<'_>) -> Result<(), String> {
        let scope = || format!("the energy account needs {ENERGY_SCOPE}");
        let alpha_f = self.alpha_f;
        let (Some(previous), Rates::Equilibrium { velocity }) = (self.previous.as_mut(), view.rates) else {
            return Err(scope());
        };
        if self.operation.top_prescribed() || self.operation.autodriller.is_some() {
            return Err(scope());
        }
        if self.operation.scheduled_block(view.time).position != 0.0 {
            return Err(format!("{} (the block at rest)", scope()));
        }
        // A unilateral bit in the system (not sub-cycled outside it).
        let bit = match (view.bit, self.contact) {
            (None, _) => None,
            (Some(bit), Some(law)) if bit.substeps.is_none() => Some((bit, law)),
            (Some(_), _) => {
                return Err(format!("{} (the implicit scheme's sub-cycled bit keeps no sub-step account)", scope()))
            }
        };
        let (dt, last, u, v) = (view.dt, view.collar_bottom(), view.u, velocity);
        let rock = (view.rock.displacement, view.rock.velocity, view.rock.acceleration);
        let strain: f64 =
            view.element_stiffness.iter().enumerate().map(|(e, k)| 0.5 * k * (u[e + 1] - u[e]).powi(2)).sum();
        let mut kinetic: f64 = (0..u.len()).map(|i| 0.5 * view.node_mass[i] * v[i] * v[i]).sum::<f64>()
            + 0.5 * view.top.mass * v[0] * v[0];
        // The shock sub's far end: the bit body below it, else the rock.
        let far_end = bit.map_or(rock.0, |(b, _)| b.displacement);
        let shock_sub = match view.bottom {
            Bottom::ShockSub { stiffness, .. } => 0.5 * stiffness * (u[last] - far_end).powi(2),
            Bottom::Rigid => 0.0,
        };
        let mut contact = 0.0;
        let now_bit = bit.map(|(b, law)| {
            kinetic += 0.5 * law.mass * b.velocity * b.velocity;
            contact = contact_potential(&law, b.displacement - rock.0);
            [b.displacement, b.velocity, b.contact_force, rock.0]
        });
        let parts = EnergyParts { kinetic, strain, rig_spring: 0.5 * view.top.stiffness * u[0] * u[0], shock_sub };
        let b = &mut self.budget;
        if previous.u.is_empty() {
            self.initial = Some(parts.total() + contact);
        } else {
            let (up, vp, (s0, ds0, _)) = (&previous.u, &previous.v, previous.rock);
            let mean = |i: usize| 0.5 * (v[i] + vp[i]);
            b.dissipated_string += dt * (0..u.len()).map(|i| view.node_damping[i] * mean(i).powi(2)).sum::<f64>();
            b.dissipated_rig += dt * view.top.damping * mean(0).powi(2);
            if let Some(load) = self.fluid_flow.as_ref().filter(|l| l.nodes() == u.len()) {
                // Seed eq. 2's load at n+1−αf on every free node, along Δu; a
                // bonded rigid bottom's node rides the rock (its load is not applied).
                let (before, after) = (load.gradient(previous.time), load.gradient(view.time));
                let gradient = before + (1.0 - alpha_f) * (after - before);
                let free = if bit.is_none() && view.bottom == Bottom::Rigid { u.len() - 1 } else { u.len() };
                b.excitation_work += (0..free).map(|i| load.force(i, gradient) * (u[i] - up[i])).sum::<f64>();
            }
            let (s_mean, ds_mean, travel) = (0.5 * (rock.0 + s0), 0.5 * (rock.1 + ds0), rock.0 - s0);
            match (view.bottom, bit) {
                (Bottom::ShockSub { damping, .. }, Some((now, _))) => {
                    // Between the collar bottom and the bit: stored and lost, no work.
                    let rate = mean(last) - 0.5 * (now.velocity + previous.bit[1]);
                    b.dissipated_shock_sub += dt * damping * rate * rate;
                }
                (Bottom::ShockSub { stiffness, damping }, None) => {
                    let stretch = 0.5 * (u[last] + up[last]) - s_mean;
                    let rate = mean(last) - ds_mean;
                    b.dissipated_shock_sub += dt * damping * rate * rate;
                    b.excitation_work += -stiffness * stretch * travel - damping * rate * ds_mean * dt;
                }
                // The lumped bit's node is free: the contact below is all.
                (Bottom::Rigid, Some(_)) => {}
                // The rock's reaction on the prescribed collar bottom from
                // its equation over the step, along the step it moves it.
                (Bottom::Rigid, None) => {
                    let k = if last > 0 { view.element_stiffness[last - 1] } else { 0.0 };
                    let spring =
                        if last > 0 { k * 0.5 * (u[last] - u[last - 1] + up[last] - up[last - 1]) } else { 0.0 };
                    let reaction = view.node_mass[last] * (v[last] - vp[last]) / dt
                        + view.node_damping[last] * mean(last)
                        + spring;
                    b.excitation_work += reaction * (u[last] - up[last]);
                }
            }
            if let (Some((now, law)), Some(_)) = (bit, now_bit) {
                // The contact force at n+1−αf along the bit's step.
                let [y0, _, force0, rock0] = previous.bit;
                let (penetration0, penetration1) = (y0 - rock0, now.displacement - rock.0);
                let weighted = |before: f64, after: f64| (1.0 - alpha_f) * after + alpha_f * before;
                let force = weighted(force0, now.contact_force);
                let elastic = weighted(elastic_force(&law, penetration0), elastic_force(&law, penetration1));
                let depth = penetration1 - penetration0;
                b.excitation_work += -(force - law.static_wob) * (rock.0 - rock0);
                b.dissipated_contact += (force - elastic) * depth;
                let straddles = (law.static_wob + law.rock_stiffness * penetration0)
                    * (law.static_wob + law.rock_stiffness * penetration1)
                    < 0.0;
                if straddles {
                    b.kink_bound += law.rock_stiffness * depth * depth / 8.0;
                }
            }
        }
        previous.u.clear();
        previous.u.extend_from_slice(u);
        previous.v.clear();
        previous.v.extend_from_slice(v);
        previous.rock = rock;
        previous.time = view.time;
        previous.bit = now_bit.unwrap_or_default();
        b.parts = parts;
        b.contact = contact;
        self.close();
        Ok(())
    }

    /// Checkpoints of the implicit account: level n−1 (the levels' lengths
    /// are the mesh's), its time with a pressure gradient, its bit with a
    /// unilateral one.
    pub(super) fn persist_implicit(&mut self, state: &mut dyn StateVisitor) -> Result<(), StateError> {
        let (fluid_flow, contact) = (self.fluid_flow.is_some(), self.contact.is_some());
        let Some(level) = self.previous.as_mut() else { return Ok(()) };
        state.f64_vec("previous_u", &mut level.u)?;
        state.f64_vec("previous_v", &mut level.v)?;
        let mut rock = [level.rock.0, level.rock.1, level.rock.2];
        state.f64s("previous_rock", &mut rock)?;
        level.rock = (rock[0], rock[1], rock[2]);
        if fluid_flow {
            state.f64("previous_time", &mut level.time)?;
        }
        if contact {
            state.f64s("previous_bit", &mut level.bit)?;
        }
        Ok(())
    }
}
