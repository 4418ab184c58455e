//! A pipe whose mass per length m′ (tool joints included) exceeds the body's
//! ρA while its stiffness is the body's EA: both steppers carry a wave at
//! √(EA/m′), not at √(E/ρ), and the mesh lumps m′ at the nodes.

use bitbounce_integrator::{Bottom, ExplicitStepper, ImplicitStepper, RockSurface, Top};
use bitbounce_mesh::Mesh;
use bitbounce_model::Section;

const STEEL_E: f64 = 2.07e11;
const STEEL_RHO: f64 = 7850.0;
const AREA: f64 = 3.8e-3;
/// Tool joints add a quarter to the body's mass per length.
const JOINTED: f64 = 1.25 * STEEL_RHO * AREA;
const LENGTH: f64 = 2000.0;

fn jointed_pipe() -> Section {
    Section { linear_mass: Some(JOINTED), ..Section::bar("pipe", LENGTH, AREA, STEEL_E, STEEL_RHO, 0.0) }
}

/// √(EA/m′) by hand: 2.07e11 · 3.8e-3 / (1.25 · 7850 · 3.8e-3) = 2.07e11 / 9812.5.
fn hand_wave_speed() -> f64 {
    (STEEL_E / (1.25 * STEEL_RHO)).sqrt()
}

const FREE_TOP: Top = Top { mass: 0.0, stiffness: 0.0, damping: 0.0 };
const FREE_BOTTOM: Bottom = Bottom::ShockSub { stiffness: 0.0, damping: 0.0 };

fn still_rock() -> RockSurface {
    RockSurface { amplitude: 0.0, angular_frequency: 0.0, ramp: 0.0, offset: 0.0 }
}

/// Unit Gaussian pulse at the bottom end, 40 m wide.
fn bottom_pulse(mesh: &Mesh) -> Vec<f64> {
    mesh.x.iter().map(|&x| (-((x - LENGTH) / 40.0).powi(2)).exp()).collect()
}

/// Time at which the top displacement peaks, s, stepping with `advance`.
fn top_peak_time(until: f64, mut state: impl FnMut() -> (f64, f64), mut advance: impl FnMut()) -> f64 {
    let (mut best_time, mut best) = (0.0, f64::MIN);
    loop {
        let (time, top) = state();
        if time >= until {
            return best_time;
        }
        if top > best {
            (best, best_time) = (top, time);
        }
        advance();
    }
}

#[test]
fn the_mesh_lumps_the_weight_not_the_body() {
    let mesh = Mesh::new(&[jointed_pipe()], 400).unwrap();
    let total: f64 = mesh.node_mass.iter().sum();
    // Σ nodal masses = m′ L exactly up to rounding of 401 additions.
    assert!((total - JOINTED * LENGTH).abs() <= 1e-12 * JOINTED * LENGTH, "{total} vs {}", JOINTED * LENGTH);
    let a = mesh.element_wave_speed[0];
    assert!((a - hand_wave_speed()).abs() <= 1e-12 * a, "{a} vs {}", hand_wave_speed());
    // The stiffness stays the body's: EA/dx per element.
    let dx = mesh.element_length[0];
    assert!((mesh.element_stiffness[0] - STEEL_E * AREA / dx).abs() <= 1e-12 * STEEL_E * AREA / dx);
}

/// The pulse arrives after L/√(EA/m′) (within one step explicit, at Courant
/// 1); L/√(E/ρ) is 11.8 % earlier, 100 steps away.
#[test]
fn a_pulse_crosses_the_jointed_pipe_at_sqrt_ea_over_m_prime() {
    let mesh = Mesh::new(&[jointed_pipe()], 800).unwrap();
    let expected = LENGTH / hand_wave_speed();
    let dt = mesh.wave_time_step();
    let mut explicit = ExplicitStepper::new(&mesh, FREE_TOP, FREE_BOTTOM, still_rock(), dt);
    explicit.set_initial_displacement(&bottom_pulse(&mesh));
    let explicit = std::cell::RefCell::new(explicit);
    let arrival = top_peak_time(
        1.5 * expected,
        || {
            let s = explicit.borrow();
            (s.time(), s.displacement()[0])
        },
        || explicit.borrow_mut().advance(),
    );
    assert!((arrival - expected).abs() <= dt, "explicit: peak at {arrival} s, L/a = {expected} s, dt = {dt}");

    // Trapezoidal rule at a quarter of the wave step: its phase error on the
    // 40 m pulse (≈ 16 elements wide) shifts the peak by well under 0.5 %.
    let dt = 0.25 * mesh.wave_time_step();
    let mut implicit = ImplicitStepper::new(&mesh, FREE_TOP, FREE_BOTTOM, still_rock(), dt, 1.0).unwrap();
    implicit.set_initial_displacement(&bottom_pulse(&mesh));
    let implicit = std::cell::RefCell::new(implicit);
    let arrival = top_peak_time(
        1.5 * expected,
        || {
            let s = implicit.borrow();
            (s.time(), s.displacement()[0])
        },
        || implicit.borrow_mut().advance(),
    );
    assert!((arrival / expected - 1.0).abs() < 5e-3, "implicit: peak at {arrival} s, L/a = {expected} s");
}
