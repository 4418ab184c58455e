//! A read-only view of the stepper at one time level, for observers: nodal
//! displacement, velocity and acceleration by central differences, the rock
//! surface, and the axial forces at the two ends of the string.

use crate::boundary::{Bottom, RockMotion, Top};

/// Axial force `N = EA ∂u/∂x` (tension positive) at the ends of the string, N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndForces {
    /// N(0), at the top of the drill pipe.
    pub top: f64,
    /// N(L), at the collar bottom.
    pub bottom: f64,
    /// Force in the cable/derrick spring and dashpot, `k u(0) + c_r u̇(0)`.
    pub rig: f64,
}

/// The state at level n with levels n−1 and n+1 beside it.
#[derive(Debug, Clone, Copy)]
pub struct StateView<'a> {
    pub step: u64,
    /// tⁿ, s
    pub time: f64,
    pub dt: f64,
    pub u_prev: &'a [f64],
    pub u: &'a [f64],
    pub u_next: &'a [f64],
    pub top: Top,
    pub bottom: Bottom,
    /// The rock surface at tⁿ.
    pub rock: RockMotion,
    pub node_mass: &'a [f64],
    pub node_damping: &'a [f64],
    pub element_stiffness: &'a [f64],
}

impl StateView<'_> {
    pub fn collar_bottom(&self) -> usize {
        self.u.len() - 1
    }

    /// uⁿᵢ, m.
    pub fn displacement(&self, node: usize) -> f64 {
        self.u[node]
    }

    /// `(uⁿ⁺¹ − uⁿ⁻¹)/(2dt)`, m/s.
    pub fn velocity(&self, node: usize) -> f64 {
        (self.u_next[node] - self.u_prev[node]) / (2.0 * self.dt)
    }

    /// `(uⁿ⁺¹ − 2uⁿ + uⁿ⁻¹)/dt²`, m/s².
    pub fn acceleration(&self, node: usize) -> f64 {
        (self.u_next[node] - 2.0 * self.u[node] + self.u_prev[node]) / (self.dt * self.dt)
    }

    /// Rock surface displacement, velocity, acceleration at tⁿ.
    pub fn rock_motion(&self) -> (f64, f64, f64) {
        (self.rock.displacement, self.rock.velocity, self.rock.acceleration)
    }

    /// End forces, second-order accurate: the element force plus the
    /// inertia and damping of the end node's half element (the node's own
    /// equation of motion solved for the end force), or the boundary spring
    /// law where the end rides on one.
    pub fn end_forces(&self) -> EndForces {
        let last = self.collar_bottom();
        let node_inertia =
            |i: usize| self.node_mass[i] * self.acceleration(i) + self.node_damping[i] * self.velocity(i);
        let (top, bottom) = if last == 0 {
            (0.0, 0.0)
        } else {
            // Node 0: m₀ü₀ + c₀u̇₀ = N₁ − N(0)  ⇒  N(0) = N₁ − m₀ü₀ − c₀u̇₀.
            let first_element = self.element_stiffness[0] * (self.u[1] - self.u[0]);
            let top = first_element - node_inertia(0);
            let bottom = match self.bottom {
                // Node L: m_L ü_L + c_L u̇_L = N(L) − N_last  ⇒  N(L) = N_last + m_L ü_L + c_L u̇_L,
                // with the prescribed motion's exact ü, u̇.
                Bottom::Rigid => {
                    let (_, v, a) = self.rock_motion();
                    let last_element = self.element_stiffness[last - 1] * (self.u[last] - self.u[last - 1]);
                    last_element + self.node_mass[last] * a + self.node_damping[last] * v
                }
                Bottom::ShockSub { stiffness, damping } => {
                    let (s, v, _) = self.rock_motion();
                    -stiffness * (self.u[last] - s) - damping * (self.velocity(last) - v)
                }
            };
            (top, bottom)
        };
        let rig = self.top.stiffness * self.u[0] + self.top.damping * self.velocity(0);
        EndForces { top, bottom, rig }
    }

    /// Whether the probed ends are finite (a cheap per-sample blow-up check).
    pub fn ends_finite(&self) -> bool {
        self.u[0].is_finite() && self.u[self.collar_bottom()].is_finite() && self.u_next[0].is_finite()
    }
}
