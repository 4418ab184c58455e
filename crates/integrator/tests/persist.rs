//! Saving and restoring a stepper's state ([`bitbounce_state::Persist`]):
//! a stepper restored from a state saved between two steps and advanced
//! alongside the original gives the same levels bit for bit, for both
//! schemes, bonded and with a bouncing, drilling unilateral bit. A field
//! left out of a stepper's `persist` makes this fail.

use bitbounce_integrator::{BitContact, Bottom, Drilling, ExplicitStepper, ImplicitStepper, RockSurface, Stepper, Top};
use bitbounce_mesh::Mesh;
use bitbounce_model::{RopModel, Section};
use bitbounce_state::{restore, save};

fn mesh() -> Mesh {
    let steel = |length: f64, area: f64| Section {
        name: "steel".into(),
        length,
        area,
        youngs_modulus: 2.07e11,
        density: 7850.0,
        damping: 0.05,
        ..Section::default()
    };
    Mesh::new(&[steel(600.0, 3.8e-3), steel(150.0, 1.9e-2)], 60).unwrap()
}

const RIG: Top = Top { mass: 6800.0, stiffness: 1.14e7, damping: 2.0e4 };
const SHOCK_SUB: Bottom = Bottom::ShockSub { stiffness: 7.0e6, damping: 1.0e4 };
/// 5 Hz, 30 mm: the shock sub alone swings the bit force by ±210 kN about WOB0 = 100 kN, so it bounces.
const ROCK: RockSurface =
    RockSurface { amplitude: 3e-2, angular_frequency: std::f64::consts::TAU * 5.0, ramp: 0.1, offset: 0.0 };
const BIT: BitContact = BitContact { mass: 50.0, rock_stiffness: 1e8, rock_damping: 2.0e4, static_wob: 1.0e5 };

fn drilling() -> Option<Drilling> {
    let law = RopModel::Detournay {
        intrinsic_specific_energy: 1e9,
        cutting_ratio: 0.6,
        friction_wob: 0.0,
        bit_diameter: 0.2159,
    };
    Some(Drilling { law, rpm: 100.0, feed_rate: 5e-3 })
}

/// Bits of every node's displacement and velocity and the bit at the current level.
fn levels<S: Stepper>(stepper: &mut S) -> Vec<u64> {
    stepper.prepare();
    let view = stepper.view();
    let mut bits: Vec<u64> =
        (0..view.u.len()).flat_map(|i| [view.displacement(i), view.velocity(i)]).map(f64::to_bits).collect();
    if let Some(bit) = view.bit {
        bits.extend([bit.displacement, bit.velocity, bit.contact_force, bit.drilled_depth].map(f64::to_bits));
    }
    bits
}

/// Advances `original` `before` steps, saves it, restores into `fresh`,
/// then advances both `after` steps comparing every level; returns the
/// levels after the restore at which the bit was in flight.
fn round_trip<S: Stepper>(original: &mut S, fresh: &mut S, before: u64, after: u64) -> usize {
    for _ in 0..before {
        original.prepare();
        original.complete();
    }
    let record = save(original).unwrap();
    restore(fresh, &record).unwrap();
    assert_eq!(fresh.step_index(), before);
    let mut flight = 0;
    for step in 0..after {
        assert_eq!(levels(original), levels(fresh), "level {} after the restore", before + step);
        flight += usize::from(original.view().bit.is_some_and(|b| !b.in_contact));
        original.complete();
        fresh.complete();
    }
    flight
}

#[test]
fn explicit_steppers_continue_bit_for_bit_after_a_restore() {
    let mesh = mesh();
    let dt = 0.9 * 750.0 / 60.0 / (2.07e11f64 / 7850.0).sqrt();
    for (bottom, bit) in [(Bottom::Rigid, None), (SHOCK_SUB, None), (SHOCK_SUB, Some(BIT)), (Bottom::Rigid, Some(BIT))]
    {
        let make = || ExplicitStepper::with_bit(&mesh, RIG, bottom, ROCK, dt, bit).with_drilling(drilling());
        let flight = round_trip(&mut make(), &mut make(), 3001, 3000);
        // The unilateral cases bounce across the restore, so flight and landing states are covered.
        assert!(bit.is_none() || flight > 0, "{bottom:?}: the bit never left the rock");
    }
}

#[test]
fn implicit_steppers_continue_bit_for_bit_after_a_restore() {
    let mesh = mesh();
    for (bottom, bit) in [(Bottom::Rigid, None), (SHOCK_SUB, None), (SHOCK_SUB, Some(BIT)), (Bottom::Rigid, Some(BIT))]
    {
        let make =
            || ImplicitStepper::with_bit(&mesh, RIG, bottom, ROCK, 2e-4, 0.9, bit).unwrap().with_drilling(drilling());
        let flight = round_trip(&mut make(), &mut make(), 2001, 2000);
        assert!(bit.is_none() || flight > 0, "{bottom:?}: the bit never left the rock");
    }
}

#[test]
fn a_state_of_another_step_is_refused() {
    let mesh = mesh();
    let mut saved = ImplicitStepper::new(&mesh, RIG, SHOCK_SUB, ROCK, 2e-4, 0.9).unwrap();
    let record = save(&mut saved).unwrap();
    let mut other = ImplicitStepper::new(&mesh, RIG, SHOCK_SUB, ROCK, 1e-4, 0.9).unwrap();
    let error = restore(&mut other, &record).unwrap_err();
    assert!(error.to_string().contains("dt"), "{error}");
}

/// With `[torsion]` (a PI top drive clipped at its torque limit and a
/// Coulomb–Stribeck bit in stick-slip on the bouncing axial bit's WOB), the
/// restored stepper continues bit for bit: φ, TOB, the stick flag, the
/// motor torque (the PI integral and set angle behind it).
#[test]
fn explicit_torsion_continues_bit_for_bit_after_a_restore() {
    use bitbounce_integrator::{BitTorqueLaw, Operation, TopDriveLaw, TorsionSetup};
    use bitbounce_mesh::TorsionalMesh;
    use bitbounce_model::SectionTorsion;
    let mesh = mesh();
    let sections = [
        Section { outer_diameter: Some(0.127), ..Section::bar("pipe", 600.0, 3.8e-3, 2.07e11, 7850.0, 0.05) },
        Section { outer_diameter: Some(0.2), ..Section::bar("collars", 150.0, 1.9e-2, 2.07e11, 7850.0, 0.05) },
    ];
    let torsion = [
        SectionTorsion { shear_modulus: 7.96e10, polar_moment: 1.2e-5, damping: 0.05 },
        SectionTorsion { shear_modulus: 7.96e10, polar_moment: 1.4e-4, damping: 0.05 },
    ];
    let chain = TorsionalMesh::new(&mesh, &sections, &torsion);
    let setup = TorsionSetup {
        top_drive: TopDriveLaw::Pi { inertia: 500.0, gain_p: 800.0, gain_i: 1500.0, torque_limit: Some(9000.0) },
        bit_inertia: 30.0,
        law: BitTorqueLaw::CoulombStribeck {
            static_friction: 0.9,
            dynamic_friction: 0.4,
            stribeck_velocity: 1.0,
            radius: 0.1,
        },
        fluctuation: None,
    };
    let dt = 0.9 * 750.0 / 60.0 / (2.07e11f64 / 7850.0).sqrt();
    let build = || {
        ExplicitStepper::with_bit(&mesh, RIG, SHOCK_SUB, ROCK, dt, Some(BIT))
            .with_operation(Operation::constant_rpm(30.0))
            .with_torsion(&chain, setup, BIT.static_wob)
    };
    let (mut original, mut fresh) = (build(), build());
    for _ in 0..3000 {
        original.prepare();
        original.complete();
    }
    let record = save(&mut original).unwrap();
    restore(&mut fresh, &record).unwrap();
    let mut stuck = 0;
    for step in 0..3000 {
        original.prepare();
        fresh.prepare();
        let bits = |s: &ExplicitStepper| {
            let t = s.view().torsion.unwrap();
            let mut bits: Vec<u64> = t.phi.iter().chain(t.phi_next).map(|v| v.to_bits()).collect();
            bits.extend([t.torque_on_bit, t.motor_torque].map(f64::to_bits));
            bits.push(u64::from(t.stick));
            bits
        };
        assert_eq!(bits(&original), bits(&fresh), "level {} after the restore", 3000 + step);
        stuck += usize::from(original.view().torsion.unwrap().stick);
        original.complete();
        fresh.complete();
    }
    assert!(stuck > 0, "the bit stuck in the compared steps, so the stick flag was exercised");
}

/// The implicit stepper with `[torsion]` (a PI top drive, a
/// Coulomb–Stribeck bit in stick-slip on the bouncing axial bit's WOB):
/// the restored stepper continues bit for bit — φ, φ̇, TOB, the stick flag,
/// the motor torque (the set point and the PI offset behind it; the clip
/// at `LIMIT`, its torque of the last step).
#[test]
fn implicit_torsion_continues_bit_for_bit_after_a_restore() {
    use bitbounce_integrator::{BitTorqueLaw, Operation, TopDriveLaw, TorsionSetup};
    use bitbounce_mesh::TorsionalMesh;
    use bitbounce_model::SectionTorsion;
    let mesh = mesh();
    let sections = [
        Section { outer_diameter: Some(0.127), ..Section::bar("pipe", 600.0, 3.8e-3, 2.07e11, 7850.0, 0.05) },
        Section { outer_diameter: Some(0.2), ..Section::bar("collars", 150.0, 1.9e-2, 2.07e11, 7850.0, 0.05) },
    ];
    let torsion = [
        SectionTorsion { shear_modulus: 7.96e10, polar_moment: 1.2e-5, damping: 0.05 },
        SectionTorsion { shear_modulus: 7.96e10, polar_moment: 1.4e-4, damping: 0.05 },
    ];
    let chain = TorsionalMesh::new(&mesh, &sections, &torsion);
    // Reached on about two thirds of the compared levels (measured 1978 of 3000).
    const LIMIT: f64 = 5000.0;
    let setup = TorsionSetup {
        top_drive: TopDriveLaw::Pi { inertia: 500.0, gain_p: 800.0, gain_i: 1500.0, torque_limit: Some(LIMIT) },
        bit_inertia: 30.0,
        law: BitTorqueLaw::CoulombStribeck {
            static_friction: 0.9,
            dynamic_friction: 0.4,
            stribeck_velocity: 1.0,
            radius: 0.1,
        },
        fluctuation: None,
    };
    let build = || {
        ImplicitStepper::with_bit(&mesh, RIG, SHOCK_SUB, ROCK, 2e-4, 0.9, Some(BIT))
            .unwrap()
            .with_operation(Operation::constant_rpm(30.0))
            .unwrap()
            .with_torsion(&chain, setup, BIT.static_wob)
            .unwrap()
    };
    let (mut original, mut fresh) = (build(), build());
    for _ in 0..3000 {
        original.prepare();
        original.complete();
    }
    let record = save(&mut original).unwrap();
    restore(&mut fresh, &record).unwrap();
    let (mut stuck, mut saturated) = (0, 0);
    for step in 0..3000 {
        original.prepare();
        fresh.prepare();
        let bits = |s: &ImplicitStepper| {
            let t = s.view().torsion.unwrap();
            let mut bits: Vec<u64> = t.phi.iter().map(|v| v.to_bits()).collect();
            bits.extend((0..t.phi.len()).map(|i| t.angular_velocity(i).to_bits()));
            bits.extend([t.torque_on_bit, t.motor_torque, t.surface_torque()].map(f64::to_bits));
            bits.push(u64::from(t.stick));
            bits
        };
        assert_eq!(bits(&original), bits(&fresh), "level {} after the restore", 3000 + step);
        stuck += usize::from(original.view().torsion.unwrap().stick);
        saturated += usize::from(original.view().torsion.unwrap().motor_torque.abs() == LIMIT);
        original.complete();
        fresh.complete();
    }
    assert!(stuck > 0, "the bit stuck in the compared steps, so the stick flag was exercised");
    assert!(saturated > 0, "the motor saturated in the compared steps, so the clip was exercised");
}

/// Under the RGD law (`bit.model = "rgd"`), kicked hard enough that the
/// bit leaves the rock and sticks, the restored stepper continues bit for
/// bit: both fields, the law's WOB, TOB, depth of cut and delay (the bit's
/// history is in the state; a sample or the largest angle left out would
/// change the delay).
#[test]
fn explicit_rgd_continues_bit_for_bit_after_a_restore() {
    use bitbounce_integrator::rgd::Contact;
    use bitbounce_integrator::{BitTorqueLaw, Operation, RgdLaw, TopDriveLaw, TorsionSetup};
    use bitbounce_mesh::TorsionalMesh;
    use bitbounce_model::{RgdParameters, SectionTorsion};
    let mesh = mesh();
    let sections = [
        Section { outer_diameter: Some(0.127), ..Section::bar("pipe", 600.0, 3.8e-3, 2.07e11, 7850.0, 0.05) },
        Section { outer_diameter: Some(0.2), ..Section::bar("collars", 150.0, 1.9e-2, 2.07e11, 7850.0, 0.05) },
    ];
    let torsion = [
        SectionTorsion { shear_modulus: 7.96e10, polar_moment: 1.2e-5, damping: 0.05 },
        SectionTorsion { shear_modulus: 7.96e10, polar_moment: 1.4e-4, damping: 0.05 },
    ];
    let chain = TorsionalMesh::new(&mesh, &sections, &torsion);
    let law = RgdLaw {
        parameters: RgdParameters {
            blades: 4,
            intrinsic_specific_energy: 6e7,
            cutting_ratio: 0.6,
            contact_strength: 6e7,
            wear_flat_length: 1.2e-3,
            friction: 0.6,
            geometry: 1.0,
            initial_kick: 0.0,
        },
        radius: 0.1,
    };
    let (wob, rpm) = (1.0e5, 60.0);
    let omega = rpm * std::f64::consts::TAU / 60.0;
    // V₀ = d₀ω/2π, d₀ = (W₀ − σal)/(ζεa).
    let feed = (wob - 6e7 * 0.1 * 1.2e-3) / (0.6 * 6e7 * 0.1) * omega / std::f64::consts::TAU;
    let steady_tob = 0.5 * 6e7 * 0.01 * (feed * std::f64::consts::TAU / omega) + 0.5 * 0.6 * 0.1 * 7200.0;
    let setup = TorsionSetup {
        top_drive: TopDriveLaw::Pi { inertia: 500.0, gain_p: 800.0, gain_i: 1500.0, torque_limit: None },
        bit_inertia: 30.0,
        law: BitTorqueLaw::Constant { torque: steady_tob },
        fluctuation: None,
    };
    let still = RockSurface { amplitude: 0.0, angular_frequency: 1.0, ramp: 0.0, offset: 0.0 };
    let dt = 0.9 * 750.0 / 60.0 / (2.07e11f64 / 7850.0).sqrt();
    let build = || {
        let mut stepper = ExplicitStepper::with_bit(&mesh, RIG, Bottom::Rigid, still, dt, None)
            .with_operation(Operation::constant_rpm(rpm))
            .with_torsion(&chain, setup, wob)
            .with_rgd(law, wob, feed);
        // A 0.3 m/s kick down the whole string.
        let current = stepper.displacement().to_vec();
        let previous: Vec<f64> = current.iter().map(|u| u - 0.3 * dt).collect();
        stepper.set_initial_levels(&previous, &current);
        stepper
    };
    let (mut original, mut fresh) = (build(), build());
    for _ in 0..3000 {
        original.prepare();
        original.complete();
    }
    let record = save(&mut original).unwrap();
    restore(&mut fresh, &record).unwrap();
    let (mut off, mut stuck) = (0, 0);
    for step in 0..3000 {
        original.prepare();
        fresh.prepare();
        let bits = |s: &ExplicitStepper| {
            let view = s.view();
            let (t, r) = (view.torsion.unwrap(), view.rgd.unwrap());
            let mut bits: Vec<u64> = view.u.iter().chain(t.phi).chain(t.phi_next).map(|v| v.to_bits()).collect();
            bits.extend([r.step.wob, r.step.tob, r.step.depth, r.step.delay, r.advance].map(f64::to_bits));
            bits.push(u64::from(r.step.stick));
            bits
        };
        assert_eq!(bits(&original), bits(&fresh), "level {} after the restore", 3000 + step);
        let r = original.view().rgd.unwrap();
        off += usize::from(r.step.contact != Contact::Cutting);
        stuck += usize::from(r.step.stick);
        original.complete();
        fresh.complete();
    }
    eprintln!("compared steps off the cutting branch: {off}, stuck: {stuck}");
    assert!(off > 0, "the bit left the cutting branch in the compared steps");
}

/// The implicit stepper under the RGD law, kicked as the explicit test's
/// and with a torque limit reached in the compared steps: the restored
/// stepper continues bit for bit — both fields, the law's WOB, TOB, depth
/// of cut, delay, contact and stick (the history and the law's level n are
/// state: the next step splits the cutting force with level n's).
#[test]
fn implicit_rgd_continues_bit_for_bit_after_a_restore() {
    use bitbounce_integrator::rgd::Contact;
    use bitbounce_integrator::{BitTorqueLaw, Operation, RgdLaw, TopDriveLaw, TorsionSetup};
    use bitbounce_mesh::TorsionalMesh;
    use bitbounce_model::{RgdParameters, SectionTorsion};
    let mesh = mesh();
    let sections = [
        Section { outer_diameter: Some(0.127), ..Section::bar("pipe", 600.0, 3.8e-3, 2.07e11, 7850.0, 0.05) },
        Section { outer_diameter: Some(0.2), ..Section::bar("collars", 150.0, 1.9e-2, 2.07e11, 7850.0, 0.05) },
    ];
    let torsion = [
        SectionTorsion { shear_modulus: 7.96e10, polar_moment: 1.2e-5, damping: 0.05 },
        SectionTorsion { shear_modulus: 7.96e10, polar_moment: 1.4e-4, damping: 0.05 },
    ];
    let chain = TorsionalMesh::new(&mesh, &sections, &torsion);
    let law = RgdLaw {
        parameters: RgdParameters {
            blades: 4,
            intrinsic_specific_energy: 6e7,
            cutting_ratio: 0.6,
            contact_strength: 6e7,
            wear_flat_length: 1.2e-3,
            friction: 0.6,
            geometry: 1.0,
            initial_kick: 0.0,
        },
        radius: 0.1,
    };
    let (wob, rpm) = (1.0e5, 60.0);
    let omega = rpm * std::f64::consts::TAU / 60.0;
    let feed = (wob - 6e7 * 0.1 * 1.2e-3) / (0.6 * 6e7 * 0.1) * omega / std::f64::consts::TAU;
    let steady_tob = 0.5 * 6e7 * 0.01 * (feed * std::f64::consts::TAU / omega) + 0.5 * 0.6 * 0.1 * 7200.0;
    const LIMIT: f64 = 9000.0;
    let setup = TorsionSetup {
        top_drive: TopDriveLaw::Pi { inertia: 500.0, gain_p: 800.0, gain_i: 1500.0, torque_limit: Some(LIMIT) },
        bit_inertia: 30.0,
        law: BitTorqueLaw::Constant { torque: steady_tob },
        fluctuation: None,
    };
    let still = RockSurface { amplitude: 0.0, angular_frequency: 1.0, ramp: 0.0, offset: 0.0 };
    let dt = 2e-3;
    let build = || {
        let mut stepper = ImplicitStepper::with_bit(&mesh, RIG, Bottom::Rigid, still, dt, 0.9, None)
            .unwrap()
            .with_operation(Operation::constant_rpm(rpm))
            .unwrap()
            .with_torsion(&chain, setup, wob)
            .unwrap()
            .with_rgd(law, wob, feed)
            .unwrap();
        // A 0.3 m/s kick down the whole string.
        let displacement = stepper.displacement().to_vec();
        stepper.set_initial_state(&displacement, &vec![0.3; displacement.len()]);
        stepper
    };
    let (mut original, mut fresh) = (build(), build());
    for _ in 0..1500 {
        original.prepare();
        original.complete();
    }
    let record = save(&mut original).unwrap();
    restore(&mut fresh, &record).unwrap();
    let (mut off, mut stuck, mut saturated) = (0, 0, 0);
    for step in 0..1500 {
        original.prepare();
        fresh.prepare();
        let bits = |s: &ImplicitStepper| {
            let view = s.view();
            let (t, r) = (view.torsion.unwrap(), view.rgd.unwrap());
            let mut bits: Vec<u64> = view.u.iter().chain(t.phi).map(|v| v.to_bits()).collect();
            bits.extend((0..view.u.len()).map(|i| view.velocity(i).to_bits()));
            bits.extend(
                [r.step.wob, r.step.tob, r.step.depth, r.step.delay, r.advance, t.motor_torque].map(f64::to_bits),
            );
            bits.push(u64::from(r.step.stick));
            bits
        };
        assert_eq!(bits(&original), bits(&fresh), "level {} after the restore", 1500 + step);
        let view = original.view();
        let r = view.rgd.unwrap();
        assert!(r.step.wob.is_finite(), "{:?} ({:?})", r.step, original.failure());
        off += usize::from(r.step.contact != Contact::Cutting);
        stuck += usize::from(r.step.stick);
        saturated += usize::from(view.torsion.unwrap().motor_torque.abs() == LIMIT);
        original.complete();
        fresh.complete();
    }
    eprintln!("compared steps off the cutting branch: {off}, stuck: {stuck}, motor at its limit: {saturated}");
    assert!(off > 0, "the bit left the cutting branch in the compared steps");
    assert!(stuck > 0 && saturated > 0, "the stick and the clipped motor torque were exercised");
}
