//! The soft-string model of seed eq. 1 (Johancsik, Friesen & Dawson 1984,
//! as the seed quotes it): the string lies on the low or high side of the
//! hole, carries no bending moment, and each element of length ds passes
//! the axial force at its bottom F_i up to its top F_{i+1}, adding its
//! buoyed weight along the hole, wall friction on the normal force, and the
//! fluid-flow force. Rotating, the friction acts around the string instead
//! (axial drag ≈ 0) and builds torque.
//!
//! Signs: axial force tension positive; friction adds while tripping out and
//! subtracts while tripping in; `dθ = θ_bottom − θ_top` (inclination gained
//! going down), so that tension in a build section (dθ > 0) lifts the
//! string off the low side, as the seed's `β w_s sin θ ds − F dθ` writes.

/// Seed eq. 1, the normal (side) force on one element, N:
/// `N = √((β w_s sin θ ds − F dθ)² + (F sin θ dφ)²)`, with `F` the axial
/// force at the element's bottom (N), `buoyed_weight = β w_s ds` (N), `θ`
/// its mean inclination and `dθ`, `dφ` the changes of inclination and
/// azimuth from its top to its bottom (rad).
pub fn normal_force(
    bottom_force: f64,
    buoyed_weight: f64,
    mean_inclination: f64,
    inclination_change: f64,
    azimuth_change: f64,
) -> f64 {
    let sin = mean_inclination.sin();
    (buoyed_weight * sin - bottom_force * inclination_change).hypot(bottom_force * sin * azimuth_change)
}

/// Seed eq. 1, the axial force step over one element, N:
/// `F_{i+1} = F_i ± μ N + β w_s cos θ ds + F_fl`, with `friction_sign` +1
/// tripping out, −1 tripping in and 0 rotating (the friction then acts
/// around the string), `buoyed_weight = β w_s ds` (N), `θ` the mean
/// inclination (rad) and `fluid_flow` the element's term of seed eq. 2 (N),
/// added as the seed writes it.
pub fn axial_force_step(
    bottom_force: f64,
    friction_sign: f64,
    friction: f64,
    normal_force: f64,
    buoyed_weight: f64,
    mean_inclination: f64,
    fluid_flow: f64,
) -> f64 {
    bottom_force + friction_sign * friction * normal_force + buoyed_weight * mean_inclination.cos() + fluid_flow
}

/// Torque step over one element while rotating (Johancsik et al., the
/// torque half of the soft-string model), N·m: `T_{i+1} = T_i + μ N r`, with
/// `r` the radius at which the string touches the wall (half the tool-joint
/// OD), m.
pub fn torque_step(bottom_torque: f64, friction: f64, normal_force: f64, contact_radius: f64) -> f64 {
    bottom_torque + friction * normal_force * contact_radius
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Vertical element: no normal force, the step is the buoyed weight
    /// (plus F_fl) whatever μ, exactly.
    #[test]
    fn vertical_element_adds_its_weight() {
        let n = normal_force(-1.5e5, 300.0, 0.0, 0.0, 0.0);
        assert_eq!(n, 0.0);
        assert_eq!(axial_force_step(-1.5e5, 1.0, 0.4, n, 300.0, 0.0, 2.0), -1.5e5 + 302.0);
    }

    /// Horizontal straight element: N = w ds, the step is ±μ w ds.
    #[test]
    fn horizontal_element_drags_its_weight() {
        let half_pi = std::f64::consts::FRAC_PI_2;
        let n = normal_force(1e4, 200.0, half_pi, 0.0, 0.0);
        assert!((n - 200.0).abs() < 1e-12);
        let out = axial_force_step(1e4, 1.0, 0.3, n, 200.0, half_pi, 0.0);
        let inn = axial_force_step(1e4, -1.0, 0.3, n, 200.0, half_pi, 0.0);
        // cos(π/2) = 6.1e-17: the weight term is 1.2e-14 N.
        assert!((out - (1e4 + 60.0)).abs() < 1e-9 && (inn - (1e4 - 60.0)).abs() < 1e-9, "{out} {inn}");
        assert!((torque_step(5.0, 0.3, n, 0.1) - 11.0).abs() < 1e-12);
    }

    /// A pure turn at 90° inclination, weightless: N = |F dφ|.
    #[test]
    fn turn_in_a_horizontal_hole_presses_by_tension() {
        let n = normal_force(2e4, 0.0, std::f64::consts::FRAC_PI_2, 0.0, 0.01);
        assert!((n - 200.0).abs() < 1e-9, "{n}");
    }
}
