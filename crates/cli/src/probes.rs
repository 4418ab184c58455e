//! Probes: where on the mesh each `/probes/<name>` series is read, and the
//! nodal fields they (and `/profiles`) are read from, so a probe on a node
//! and a profile snapshot at that node are the same number.
//!
//! Every run has the probes `top`, `collar_bottom` and `bit`, then those of
//! `[[output.probes]]`. A probe between two nodes interpolates linearly
//! (exact at nodes); the axial force at a node is the mean of its two
//! elements' forces carried to the node ([`NodalForces`]), the end forces at
//! the ends.

use bitbounce_integrator::StateView;
use bitbounce_mesh::Mesh;
use bitbounce_model::{Model, ProbePoint, DEFAULT_PROBES};

/// The quantities of every probe, with their units, in row order.
pub const PROBE_QUANTITIES: [(&str, &str); 4] =
    [("displacement", "m"), ("velocity", "m/s"), ("acceleration", "m/s^2"), ("axial_force", "N")];

/// Where one probe reads the string.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Place {
    /// Between `node` and `node + 1`, `weight` of the way (0: on `node`).
    String { node: usize, weight: f64 },
    /// The bit itself: the rock surface while bonded, the bit body under
    /// unilateral contact.
    Bit,
}

/// One probe: its name, measured depth (m) and place on the mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeSampler {
    pub name: String,
    pub depth: f64,
    pub place: Place,
}

/// The probes of a run of `model` on `mesh`, the three default ones first.
pub fn probes(mesh: &Mesh, model: &Model) -> Vec<ProbeSampler> {
    let last = mesh.collar_bottom();
    let bottom = mesh.x[last];
    let on_node = |node| Place::String { node, weight: 0.0 };
    let mut probes: Vec<ProbeSampler> = DEFAULT_PROBES
        .iter()
        .zip([(0.0, on_node(0)), (bottom, on_node(last)), (bottom, Place::Bit)])
        .map(|(name, (depth, place))| ProbeSampler { name: (*name).to_string(), depth, place })
        .collect();
    for probe in &model.output.probes {
        let (depth, place) = match probe.point {
            ProbePoint::Bit => (bottom, Place::Bit),
            ProbePoint::Depth(depth) => (depth, locate(&mesh.x, depth)),
        };
        probes.push(ProbeSampler { name: probe.name.clone(), depth, place });
    }
    probes
}

/// The element holding `depth` (m) and how far along it, exactly on a node
/// when the depth is a node's (within 1e-9 of the element's length, a
/// rounding of the config's units).
pub fn locate(x: &[f64], depth: f64) -> Place {
    let last = x.len() - 1;
    // The first node at or below the depth.
    let below = x.partition_point(|&xi| xi < depth).min(last);
    if below == 0 {
        return Place::String { node: 0, weight: 0.0 };
    }
    let (top, bottom) = (x[below - 1], x[below]);
    let weight = (depth - top) / (bottom - top);
    if weight >= 1.0 - 1e-9 {
        Place::String { node: below, weight: 0.0 }
    } else if weight <= 1e-9 {
        Place::String { node: below - 1, weight: 0.0 }
    } else {
        Place::String { node: below - 1, weight }
    }
}

/// Each element's half mass and half damping, what it lumps on each of its
/// nodes: what the nodal axial force adds to an element's force to carry
/// it from the element's midpoint to the node.
#[derive(Debug, Clone, PartialEq)]
pub struct NodalForces {
    /// `ρA l/2`, kg.
    half_mass: Vec<f64>,
    /// `c l/2`, N·s/m.
    half_damping: Vec<f64>,
}

impl NodalForces {
    pub fn new(mesh: &Mesh, model: &Model) -> Self {
        let half = |per_length: &dyn Fn(usize) -> f64| -> Vec<f64> {
            (0..mesh.elements()).map(|e| 0.5 * per_length(mesh.element_section[e]) * mesh.element_length[e]).collect()
        };
        NodalForces {
            half_mass: half(&|s| model.sections[s].mass_per_length()),
            half_damping: half(&|s| model.sections[s].damping),
        }
    }

    /// Dynamic axial force at node `i`, N (tension positive, about the
    /// static state): the mean of the two elements' forces `EA ∂u/∂x`, each
    /// carried from its midpoint to the node by its half element's equation
    /// of motion, `N(xᵢ) = N_above + m_a üᵢ + c_a u̇ᵢ = N_below − m_b üᵢ − c_b u̇ᵢ`
    /// (second order, also where the section changes and ∂N/∂x jumps); the
    /// view's second-order end forces `top`, `bottom` at the ends.
    pub fn at(&self, view: &StateView<'_>, top: f64, bottom: f64, i: usize) -> f64 {
        let last = view.collar_bottom();
        if i == 0 {
            return top;
        }
        if i == last {
            return bottom;
        }
        let element_force = |e: usize| view.element_stiffness[e] * (view.u[e + 1] - view.u[e]);
        let (a, v) = (view.acceleration(i), view.velocity(i));
        let inertia = |e: usize| self.half_mass[e] * a + self.half_damping[e] * v;
        0.5 * ((element_force(i - 1) + inertia(i - 1)) + (element_force(i) - inertia(i)))
    }
}

/// The kinematics of the bit probe (rock or bit body) and the dynamic axial
/// force at the bit, `WOB0 − WOB` (N, tension positive).
#[derive(Debug, Clone, Copy)]
pub struct BitReading {
    pub displacement: f64,
    pub velocity: f64,
    pub acceleration: f64,
    pub axial_force: f64,
}

/// Appends a probe's [`PROBE_QUANTITIES`] at the view's level to `row`.
pub fn push_probe(
    row: &mut Vec<f64>,
    view: &StateView<'_>,
    forces: &NodalForces,
    ends: (f64, f64),
    bit: &BitReading,
    place: Place,
) {
    match place {
        Place::Bit => row.extend([bit.displacement, bit.velocity, bit.acceleration, bit.axial_force]),
        Place::String { node, weight } => {
            let at = |i: usize| {
                [view.displacement(i), view.velocity(i), view.acceleration(i), forces.at(view, ends.0, ends.1, i)]
            };
            let here = at(node);
            if weight == 0.0 {
                row.extend(here);
            } else {
                let next = at(node + 1);
                row.extend(here.iter().zip(next).map(|(a, b)| a + weight * (b - a)));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{locate, Place};

    #[test]
    fn depths_find_their_elements() {
        let x = [0.0, 10.0, 20.0, 25.0];
        assert_eq!(locate(&x, 0.0), Place::String { node: 0, weight: 0.0 });
        assert_eq!(locate(&x, 10.0), Place::String { node: 1, weight: 0.0 });
        assert_eq!(locate(&x, 25.0), Place::String { node: 3, weight: 0.0 });
        assert_eq!(locate(&x, 22.5), Place::String { node: 2, weight: 0.5 });
        assert_eq!(locate(&x, 12.5), Place::String { node: 1, weight: 0.25 });
        // A unit conversion's rounding lands on the node.
        assert_eq!(locate(&x, 20.0 - 1e-12), Place::String { node: 2, weight: 0.0 });
        assert_eq!(locate(&x, 20.0 + 1e-12), Place::String { node: 2, weight: 0.0 });
    }
}
