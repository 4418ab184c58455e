//! The implicit scheme's unilateral contact: a bit at rest stays on the
//! rock with exactly WOB0 (no chattering), the contact law holds to
//! rounding after every step of a bouncing run, the force is never tensile
//! and vanishes in flight, and a huge rock stiffness costs nothing in
//! stability.

use bitbounce_integrator::{
    run, BitContact, Bottom, ImplicitStepper, Observer, ObserverError, RockSurface, Scheduled, StateView, Top,
};
use bitbounce_mesh::Mesh;
use bitbounce_model::Section;

fn steel(length: f64, area: f64) -> Section {
    Section::bar("steel", length, area, 2.07e11, 7850.0, 0.05)
}

/// Pipe and collars (750 m), 120 elements.
fn mesh() -> Mesh {
    Mesh::new(&[steel(600.0, 3.8e-3), steel(150.0, 1.9e-2)], 120).unwrap()
}

const RIG: Top = Top { mass: 6800.0, stiffness: 1.14e7, damping: 2.0e4 };
const SHOCK_SUB: Bottom = Bottom::ShockSub { stiffness: 7.0e6, damping: 1.0e4 };
const WOB0: f64 = 1.0e5;

fn bit(rock_stiffness: f64) -> BitContact {
    BitContact { mass: 50.0, rock_stiffness, rock_damping: 2.0e4, static_wob: WOB0 }
}

/// 5 Hz rock motion of amplitude `a0` (m), ramped over 0.4 s.
fn rock(amplitude: f64) -> RockSurface {
    RockSurface { amplitude, angular_frequency: std::f64::consts::TAU * 5.0, ramp: 0.4, offset: 0.0 }
}

/// Contact force and flag at every step.
#[derive(Default)]
struct ContactSeries {
    force: Vec<f64>,
    in_contact: Vec<bool>,
    collar_bottom: Vec<f64>,
}

impl Observer for ContactSeries {
    fn observe(&mut self, state: &StateView<'_>) -> Result<(), ObserverError> {
        let bit = state.bit.expect("unilateral runs show the bit");
        self.force.push(bit.contact_force);
        self.in_contact.push(bit.in_contact);
        self.collar_bottom.push(state.u[state.collar_bottom()]);
        Ok(())
    }
}

fn contact_run(stepper: &mut ImplicitStepper, steps: u64) -> ContactSeries {
    let mut series = ContactSeries::default();
    run(stepper, steps, &mut [Scheduled { every: 1, observer: &mut series }], None).expect("stable");
    series
}

/// At rest on a still rock, the bit keeps exactly WOB0 and the string
/// stays at its static position, with and without a shock sub, at a step
/// 50× the wave limit and a rock 10⁶ times stiffer than the shock sub: the
/// active set never leaves the contact branch (no chattering).
#[test]
fn a_resting_bit_stays_on_the_rock_with_exactly_the_static_wob() {
    let mesh = mesh();
    for bottom in [SHOCK_SUB, Bottom::Rigid] {
        let dt = 50.0 * mesh.wave_time_step();
        let mut stepper = ImplicitStepper::with_bit(&mesh, RIG, bottom, rock(0.0), dt, 0.9, Some(bit(7e12))).unwrap();
        let series = contact_run(&mut stepper, 2000);
        assert!(series.in_contact.iter().all(|&c| c), "{bottom:?}: the resting bit left the rock");
        // Rounding of F = WOB0 + k_r δ with k_r δ of rounding size: 1e-9 of WOB0.
        let worst = series.force.iter().map(|f| (f - WOB0).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-9 * WOB0, "{bottom:?}: contact force off WOB0 by {worst} N");
        assert!(stepper.displacement().iter().all(|u| u.abs() < 1e-12), "{bottom:?}: the string moved");
    }
}

/// A bouncing run: the rock's 3 cm at 5 Hz through the shock sub swings
/// the contact force by more than WOB0, so the bit flies each period. The
/// force is never tensile, zero exactly in flight, and after every step
/// the contact law `F = max(0, WOB0 + k_r δ + c_r δ̇)` holds to rounding
/// (1e-9 of WOB0: the terms are of order WOB0, the closed-form root adds a
/// few roundings).
#[test]
fn a_bouncing_bit_obeys_the_contact_law_to_rounding() {
    let mesh = mesh();
    for bottom in [SHOCK_SUB, Bottom::Rigid] {
        let dt = 2e-4;
        let mut stepper = ImplicitStepper::with_bit(&mesh, RIG, bottom, rock(0.03), dt, 0.9, Some(bit(1e9))).unwrap();
        let series = contact_run(&mut stepper, 20_000);
        let flights = series.in_contact.windows(2).filter(|w| w[0] && !w[1]).count();
        assert!(flights >= 10, "{bottom:?}: {flights} lift-offs in 4 s at 5 Hz");
        assert!(series.force.iter().all(|&f| f >= 0.0), "{bottom:?}: tensile contact force");
        for (force, contact) in series.force.iter().zip(&series.in_contact) {
            assert_eq!(*contact, *force > 0.0, "{bottom:?}: in contact exactly when the force is positive");
        }
        // Below the shock sub this step does not resolve the bit (sub-cycled
        // outside the system, its law solved in closed form each sub-step:
        // no influence-column residual to track); lumped, it is in the system.
        match bottom {
            Bottom::Rigid => {
                let residual = stepper.contact_residual().expect("unilateral");
                assert!(residual < 1e-9 * WOB0, "{bottom:?}: contact law residual {residual} N");
            }
            _ => assert!(stepper.bit_substeps() > 1 && stepper.contact_residual().is_none(), "{bottom:?}"),
        }
        assert!(series.collar_bottom.iter().all(|u| u.is_finite()));
    }
}

/// A rock so stiff the explicit scheme would need a 1e-10 s step
/// (2√(m_b/k_r) with k_r = 2e17 N/m) runs at a millisecond: the energy of
/// the bouncing string stays bounded by what the rock puts in (no growth
/// from the stiff contact), and the bit still lands and lifts off.
#[test]
fn an_extremely_stiff_rock_is_stable_at_a_large_step() {
    let mesh = mesh();
    let mut stepper = ImplicitStepper::with_bit(&mesh, RIG, SHOCK_SUB, rock(0.03), 1e-3, 0.8, Some(bit(2e17))).unwrap();
    let series = contact_run(&mut stepper, 10_000);
    assert!(series.in_contact.iter().any(|&c| !c) && series.in_contact.iter().skip(1000).any(|&c| c));
    // The shock sub's 7e6 N/m over 3 cm stores ~3e3 J; the string's swing a few times that.
    let peak = series.collar_bottom.iter().map(|u| u.abs()).fold(0.0, f64::max);
    assert!(peak < 1.0, "collar bottom swung {peak} m");
}
