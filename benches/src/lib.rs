//! What the criterion benches in benches/benches/ share: the benchmark
//! string (seed Table 1 read in feet: steel pipe and collars, damped) and its
//! rig, shock sub and rock excitation.

use bitbounce_integrator::{Bottom, RockSurface, Top};
use bitbounce_mesh::Mesh;
use bitbounce_model::Section;

/// Travelling block on cables and derrick (seed Table 1, SI).
pub const TOP: Top = Top { mass: 6812.0, stiffness: 1.138e7, damping: 0.0 };
/// Shock sub K = 40000 lbf/in.
pub const BOTTOM: Bottom = Bottom::ShockSub { stiffness: 7.0e6, damping: 0.0 };
/// a0 = 1 in at 126 RPM × 3 lobes.
pub const ROCK: RockSurface = RockSurface { amplitude: 0.0254, angular_frequency: 39.58, ramp: 0.0, offset: 0.0 };

/// The benchmark string meshed with `nodes` nodes.
pub fn seed_feet_mesh(nodes: usize) -> Mesh {
    let steel = |name: &str, length: f64, area: f64, damping: f64| Section {
        name: name.into(),
        length,
        area,
        youngs_modulus: 2.068e11,
        density: 7801.4,
        damping,
        ..Section::default()
    };
    let sections = [steel("pipe", 2865.0, 3.787e-3, 61.2), steel("collars", 183.0, 1.9097e-2, 91.8)];
    Mesh::new(&sections, nodes - 1).expect("mesh")
}
