//! Physics of the explicit scheme against closed forms: discrete energy
//! conservation, wave travel time, d'Alembert exactness at Courant 1,
//! reflection at an area change, and the static stretch.

use bitbounce_integrator::{Bottom, ExplicitStepper, RockSurface, Top};
use bitbounce_mesh::Mesh;
use bitbounce_model::Section;

const STEEL_E: f64 = 2.07e11;
const STEEL_RHO: f64 = 7850.0;

fn steel(length: f64, area: f64, damping: f64) -> Section {
    Section::bar("steel", length, area, STEEL_E, STEEL_RHO, damping)
}

fn still_rock() -> RockSurface {
    RockSurface { amplitude: 0.0, angular_frequency: 0.0, ramp: 0.0, offset: 0.0 }
}

const FREE_TOP: Top = Top { mass: 0.0, stiffness: 0.0, damping: 0.0 };
const FREE_BOTTOM: Bottom = Bottom::ShockSub { stiffness: 0.0, damping: 0.0 };

/// Gaussian pulse of unit height centred at `centre` with width `width`.
fn pulse(x: f64, centre: f64, width: f64) -> f64 {
    (-((x - centre) / width).powi(2)).exp()
}

/// Undamped, unforced: the discrete energy is conserved to rounding. Over
/// 10⁵ steps rounding accumulates like √n · 1e-16 per step ≈ 1e-13, so 1e-9
/// is a wide margin that a wrong energy or scheme (O(dt) drift) would break.
#[test]
fn undamped_free_vibration_conserves_discrete_energy() {
    let sections = [steel(600.0, 3.8e-3, 0.0), steel(150.0, 1.9e-2, 0.0)];
    let mesh = Mesh::new(&sections, 120).unwrap();
    for (courant, bottom) in [
        (1.0, Bottom::ShockSub { stiffness: 7.0e6, damping: 0.0 }),
        (0.73, Bottom::ShockSub { stiffness: 3.0e9, damping: 0.0 }),
        (1.0, Bottom::Rigid),
    ] {
        let top = Top { mass: 6800.0, stiffness: 1.14e7, damping: 0.0 };
        let dt = courant * mesh.wave_time_step();
        let mut stepper = ExplicitStepper::new(&mesh, top, bottom, still_rock(), dt);
        let mut shape: Vec<f64> = mesh.x.iter().map(|&x| 1e-3 * (x / 750.0 * 2.3).sin()).collect();
        if bottom == Bottom::Rigid {
            *shape.last_mut().unwrap() = 0.0;
        }
        stepper.set_initial_displacement(&shape);
        stepper.advance();
        let initial = stepper.discrete_energy();
        assert!(initial > 0.0);
        let mut worst: f64 = 0.0;
        for step in 0..100_000 {
            stepper.advance();
            if step % 97 == 0 {
                worst = worst.max((stepper.discrete_energy() - initial).abs() / initial);
            }
        }
        assert!(worst < 1e-9, "courant {courant}, {bottom:?}: relative energy drift {worst:e}");
    }
}

/// Free–free uniform bar at Courant 1 with d'Alembert initial levels: the
/// scheme reproduces u(x,t) = ½[f(x−at) + f(x+at)] (evenly extended at the
/// free ends) to rounding.
#[test]
fn courant_one_is_exact_for_uniform_undamped_string() {
    let length = 1000.0;
    let mesh = Mesh::new(&[steel(length, 3.8e-3, 0.0)], 400).unwrap();
    let dt = mesh.wave_time_step();
    let a = mesh.element_wave_speed[0];
    let initial = |x: f64| pulse(x, 400.0, 30.0);
    // Even extension about both free ends, period 2L.
    let extended = |x: f64| {
        let y = x.rem_euclid(2.0 * length);
        initial(if y > length { 2.0 * length - y } else { y })
    };
    let exact = |x: f64, t: f64| 0.5 * (extended(x - a * t) + extended(x + a * t));
    let mut stepper = ExplicitStepper::new(&mesh, FREE_TOP, FREE_BOTTOM, still_rock(), dt);
    let previous: Vec<f64> = mesh.x.iter().map(|&x| exact(x, -dt)).collect();
    let current: Vec<f64> = mesh.x.iter().map(|&x| exact(x, 0.0)).collect();
    stepper.set_initial_levels(&previous, &current);
    for _ in 0..1500 {
        stepper.advance();
    }
    let t = stepper.time();
    let worst = mesh.x.iter().zip(stepper.displacement()).map(|(&x, &u)| (u - exact(x, t)).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-12, "max deviation from d'Alembert {worst:e}");
}

/// A pulse released at rest at the free bottom end travels up whole and
/// reaches the free top after L/a: the top displacement peaks then, within
/// one step, at Courant 1 and below it.
#[test]
fn pulse_from_the_bottom_reaches_the_top_after_length_over_wave_speed() {
    let length = 2000.0;
    for (courant, elements) in [(1.0, 800), (0.6, 800)] {
        let mesh = Mesh::new(&[steel(length, 3.8e-3, 0.0)], elements).unwrap();
        let dt = courant * mesh.wave_time_step();
        let a = mesh.element_wave_speed[0];
        let shape: Vec<f64> = mesh.x.iter().map(|&x| pulse(x, length, 40.0)).collect();
        let mut stepper = ExplicitStepper::new(&mesh, FREE_TOP, FREE_BOTTOM, still_rock(), dt);
        stepper.set_initial_displacement(&shape);
        let expected = length / a;
        let (mut best_time, mut best) = (0.0, f64::MIN);
        while stepper.time() < 1.5 * expected {
            if stepper.displacement()[0] > best {
                best = stepper.displacement()[0];
                best_time = stepper.time();
            }
            stepper.advance();
        }
        assert!(
            (best_time - expected).abs() <= dt,
            "courant {courant}: peak at {best_time} s, L/a = {expected} s, dt = {dt}"
        );
        // Released at rest on the free end, the pulse travels up at half height
        // (its other half is the mirror image) and doubles at the free top.
        assert!((best - 1.0).abs() < 0.01, "top peak {best}");
    }
}

/// A pulse going down through an area change A1 → A2 (same steel) reflects
/// with amplitude (Z1 − Z2)/(Z1 + Z2) and transmits 2 Z1/(Z1 + Z2), Z = A√(Eρ).
/// Same material ⇒ equal dx/a, so at Courant 1 the lattice transmits exactly;
/// 1e-6 allows for the Gaussian's tails.
#[test]
fn area_change_reflects_by_impedance_ratio() {
    let (a1, a2) = (3.8e-3, 1.9e-2);
    let sections = [steel(2000.0, a1, 0.0), steel(2000.0, a2, 0.0)];
    let mesh = Mesh::new(&sections, 1000).unwrap();
    let dt = mesh.wave_time_step();
    let a = mesh.element_wave_speed[0];
    // Downward-travelling pulse u = f(x − a t), centred at 1000 m.
    let f = |x: f64| pulse(x, 1000.0, 40.0);
    let previous: Vec<f64> = mesh.x.iter().map(|&x| f(x + a * dt)).collect();
    let current: Vec<f64> = mesh.x.iter().map(|&x| f(x)).collect();
    let mut stepper = ExplicitStepper::new(&mesh, FREE_TOP, FREE_BOTTOM, still_rock(), dt);
    stepper.set_initial_levels(&previous, &current);
    // After 2000/a: the reflection is back at 1000 m, the transmitted pulse at 3000 m.
    while stepper.time() < 2000.0 / a - 0.5 * dt {
        stepper.advance();
    }
    let u = stepper.displacement();
    let extreme = |range: std::ops::Range<f64>| {
        mesh.x.iter().zip(u).filter(|(x, _)| range.contains(x)).map(|(_, &v)| v).fold(0.0, |m: f64, v| {
            if v.abs() > m.abs() {
                v
            } else {
                m
            }
        })
    };
    let (z1, z2) = (sections[0].impedance(), sections[1].impedance());
    let reflected = extreme(0.0..2000.0);
    let transmitted = extreme(2000.0..4000.0);
    assert!((reflected - (z1 - z2) / (z1 + z2)).abs() < 1e-6, "reflected {reflected}");
    assert!((transmitted - 2.0 * z1 / (z1 + z2)).abs() < 1e-6, "transmitted {transmitted}");
}

/// Rock offset d held under a rigid bottom, string hung on the rig spring k:
/// with damping the string settles to the static stretch, in which the
/// string force EA/L·(d − u(0)) equals the rig spring force k·u(0):
/// u(0) = d·k_s/(k_s + k), k_s = EA/L. The decay is exponential; after many
/// time constants the residual is < 1e-9 relative.
#[test]
fn static_load_converges_to_static_stretch() {
    let length = 800.0;
    let section = steel(length, 3.8e-3, 2.0e3);
    let mesh = Mesh::new(std::slice::from_ref(&section), 80).unwrap();
    let dt = mesh.wave_time_step();
    let top = Top { mass: 500.0, stiffness: 2.0e6, damping: 5.0e4 };
    let offset = 0.05;
    let rock = RockSurface { offset, ..still_rock() };
    let mut stepper = ExplicitStepper::new(&mesh, top, Bottom::Rigid, rock, dt);
    for _ in 0..400_000 {
        stepper.advance();
    }
    let string_spring = section.axial_stiffness() / length;
    let expected_top = offset * string_spring / (string_spring + top.stiffness);
    stepper.compute_next();
    let view = stepper.view();
    let u0 = view.displacement(0);
    assert!((u0 - expected_top).abs() < 1e-9 * expected_top, "u(0) = {u0}, expected {expected_top}");
    let forces = view.end_forces();
    let expected_force = string_spring * (offset - expected_top);
    for force in [forces.top, forces.bottom, forces.rig] {
        assert!((force - expected_force).abs() < 1e-6 * expected_force, "{forces:?} vs {expected_force}");
    }
}

/// Boundary springs far stiffer than the string's elements, no rig mass, at
/// Courant 1: still stable (they are implicit at their node), the discrete
/// energy is still conserved and the motion stays bounded. The initial shape
/// vanishes at the ends, so the stiff springs start unloaded.
#[test]
fn extreme_boundary_springs_stay_stable_at_courant_one() {
    let mesh = Mesh::new(&[steel(500.0, 3.8e-3, 0.0)], 100).unwrap();
    let element = mesh.element_stiffness[0];
    let top = Top { mass: 0.0, stiffness: 1e6 * element, damping: 0.0 };
    let bottom = Bottom::ShockSub { stiffness: 1e6 * element, damping: 0.0 };
    let mut stepper = ExplicitStepper::new(&mesh, top, bottom, still_rock(), mesh.wave_time_step());
    let shape: Vec<f64> = mesh.x.iter().map(|&x| 1e-3 * (x / 500.0 * 3.0 * std::f64::consts::PI).sin()).collect();
    stepper.set_initial_displacement(&shape);
    stepper.advance();
    let initial = stepper.discrete_energy();
    let mut largest: f64 = 0.0;
    for _ in 0..50_000 {
        stepper.advance();
        largest = largest.max(stepper.displacement().iter().fold(0.0, |m: f64, u| m.max(u.abs())));
    }
    let drift = (stepper.discrete_energy() - initial).abs() / initial;
    assert!(drift < 1e-9, "relative energy drift {drift:e}");
    // An instability grows exponentially; a stable scheme keeps the initial amplitude.
    assert!(largest < 1.5e-3, "largest displacement {largest:e}");
}

/// Above the wave limit the explicit scheme blows up, and the run loop stops
/// with the step and time instead of writing garbage.
#[test]
fn a_blow_up_stops_the_run_with_step_and_time() {
    use bitbounce_integrator::{run, RunError};
    let mesh = Mesh::new(&[steel(500.0, 3.8e-3, 0.0)], 100).unwrap();
    let dt = 1.05 * mesh.wave_time_step();
    let mut stepper = ExplicitStepper::new(&mesh, FREE_TOP, FREE_BOTTOM, still_rock(), dt);
    let shape: Vec<f64> = mesh.x.iter().map(|&x| 1e-3 * pulse(x, 250.0, 10.0)).collect();
    stepper.set_initial_displacement(&shape);
    match run(&mut stepper, 1_000_000, &mut [], None) {
        Err(RunError::Unstable { step, time, .. }) => {
            assert!(step > 10 && step < 1_000_000, "step {step}");
            assert!((time - step as f64 * dt).abs() < 1e-12);
        }
        other => panic!("expected a blow-up, got {other:?}"),
    }
}
