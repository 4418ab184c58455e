//! Physics of the implicit (generalized-α) scheme: energy conservation by
//! the trapezoidal rule and stability of the damped variants far above the
//! wave limit, the static stretch at a huge step, agreement with the
//! explicit scheme, second order in dt, the equilibrium acceleration that
//! observers see, and the failures it reports instead of producing NaN.

use bitbounce_integrator::{
    run, Bottom, ExplicitStepper, FactorizationError, ImplicitError, ImplicitStepper, Observer, ObserverError,
    RockSurface, Scheduled, StateView, Stepper, Top,
};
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

/// 5 Hz rock motion of 1 cm, ramped over 0.4 s.
fn moving_rock() -> RockSurface {
    RockSurface { amplitude: 0.01, angular_frequency: std::f64::consts::TAU * 5.0, ramp: 0.4, offset: 0.0 }
}

const RIG: Top = Top { mass: 6800.0, stiffness: 1.14e7, damping: 0.0 };
const SHOCK_SUB: Bottom = Bottom::ShockSub { stiffness: 7.0e6, damping: 0.0 };

/// Pipe and collars (750 m), 120 elements, damped or not.
fn pipe_and_collars(damping: f64) -> Mesh {
    Mesh::new(&[steel(600.0, 3.8e-3, damping), steel(150.0, 1.9e-2, 1.5 * damping)], 120).unwrap()
}

/// A smooth initial shape, zero at the collar bottom (a rigid bottom holds it).
fn smooth_shape(mesh: &Mesh) -> Vec<f64> {
    let length = mesh.x[mesh.collar_bottom()];
    mesh.x.iter().map(|&x| 1e-3 * ((1.0 - x / length) * 2.3).sin()).collect()
}

/// Energies after each of `steps` steps, relative to the initial one.
fn relative_energies(stepper: &mut ImplicitStepper, steps: usize) -> Vec<f64> {
    let initial = stepper.energy();
    assert!(initial > 0.0);
    (0..steps)
        .map(|_| {
            stepper.advance();
            stepper.energy() / initial
        })
        .collect()
}

/// The undamped string struck at rest (a smooth initial velocity), at 1000×
/// the explicit limit, rig spring and shock sub or rigid bottom: the energy
/// `½vᵀMv + ½dᵀKd` never increases. The trapezoidal rule (ρ∞ = 1) conserves
/// it — to rounding: each solve rounds at ε·cond(S) ≈ 2e-16 · 2e6
/// (cond(S) ≈ κ ω_max²/μ, ω_max dt ≈ 2000) and the errors add up like √n,
/// ~4e-8 over 10⁴ steps (measured 4.7e-8), so 2e-7. With ρ∞ < 1 the energy
/// never exceeds the initial one (1e-13 of it allowed for rounding) — for a
/// single mode started with velocity only, E ≤ E₀ at every step and every
/// ω dt, and the string's energy is the sum of its modes' — and after 10⁴
/// steps of ρ∞ⁿ decay less than 1e-6 is left.
#[test]
fn energy_never_increases_far_above_the_wave_limit() {
    let mesh = pipe_and_collars(0.0);
    let dt = 1000.0 * mesh.wave_time_step();
    let at_rest = vec![0.0; mesh.nodes()];
    for bottom in [SHOCK_SUB, Bottom::Rigid] {
        for rho in [0.0, 0.5, 0.9, 1.0] {
            let mut stepper = ImplicitStepper::new(&mesh, RIG, bottom, still_rock(), dt, rho).unwrap();
            stepper.set_initial_state(&at_rest, &smooth_shape(&mesh));
            let energies = relative_energies(&mut stepper, 10_000);
            assert!(energies.iter().all(|e| e.is_finite()));
            if rho == 1.0 {
                let worst = energies.iter().map(|e| (e - 1.0).abs()).fold(0.0, f64::max);
                assert!(worst < 2e-7, "{bottom:?}, ρ∞ = 1: energy drift {worst:e}");
                continue;
            }
            let peak = energies.iter().copied().fold(0.0, f64::max);
            assert!(peak <= 1.0 + 1e-13, "{bottom:?}, ρ∞ = {rho}: energy rose to {peak} of the initial");
            assert!(energies[9_999] < 1e-6, "{bottom:?}, ρ∞ = {rho}: energy {} after 10⁴ steps", energies[9_999]);
        }
    }
}

/// Released from an initial displacement instead, the damped variants
/// (ρ∞ < 1) show the method's known start-up overshoot: for a mode with
/// ω dt ≫ 1 the consistent initial acceleration −ω²d makes the first
/// velocities overshoot in proportion to ω dt, and the two eigenvalues that
/// meet at −ρ∞ add a transient growth n·ρ∞ⁿ that peaks near n = ρ∞/(1 − ρ∞)
/// (9 at 0.9). It is bounded and brief: the energy peaks within the first
/// 20 steps and is below 1e-6 of its initial value after 10⁴. Runs from rest
/// at static equilibrium (every `bitbounce run`) start with no such content.
#[test]
fn start_up_overshoot_from_an_initial_displacement_is_brief() {
    let mesh = pipe_and_collars(0.0);
    let dt = 1000.0 * mesh.wave_time_step();
    for rho in [0.0, 0.5, 0.9] {
        let mut stepper = ImplicitStepper::new(&mesh, RIG, SHOCK_SUB, still_rock(), dt, rho).unwrap();
        stepper.set_initial_displacement(&smooth_shape(&mesh));
        let energies = relative_energies(&mut stepper, 10_000);
        let peak = energies.iter().copied().fold(0.0, f64::max);
        let peak_step = energies.iter().position(|&e| e == peak).unwrap_or(usize::MAX);
        assert!(peak.is_finite() && peak_step < 20, "ρ∞ = {rho}: peak {peak} at step {peak_step}");
        assert!(energies[9_999] < 1e-6, "ρ∞ = {rho}: energy {} after 10⁴ steps", energies[9_999]);
    }
}

/// Rock offset d under a rigid bottom, string hung on the rig spring k,
/// damped, at 100× the explicit limit: the string settles to the static
/// stretch u(0) = d·k_s/(k_s + k), k_s = EA/L, to 1e-9, and the end forces
/// (same formulas as the explicit scheme, from the implicit scheme's own
/// velocity and acceleration) all equal the spring force k_s (d − u(0)).
#[test]
fn settles_to_the_static_stretch_at_a_huge_step() {
    let length = 800.0;
    let section = steel(length, 3.8e-3, 2.0e3);
    let mesh = Mesh::new(std::slice::from_ref(&section), 80).unwrap();
    let top = Top { mass: 500.0, stiffness: 2.0e6, damping: 5.0e4 };
    let offset = 0.05;
    let rock = RockSurface { offset, ..still_rock() };
    let mut stepper =
        ImplicitStepper::new(&mesh, top, Bottom::Rigid, rock, 100.0 * mesh.wave_time_step(), 0.9).unwrap();
    for _ in 0..20_000 {
        stepper.advance();
    }
    let string_spring = section.axial_stiffness() / length;
    let expected_top = offset * string_spring / (string_spring + top.stiffness);
    Stepper::prepare(&mut stepper);
    let view = Stepper::view(&stepper);
    let u0 = view.displacement(0);
    assert!((u0 - expected_top).abs() < 1e-9 * expected_top, "u(0) = {u0}, expected {expected_top}");
    let forces = view.end_forces();
    let expected_force = string_spring * (offset - expected_top);
    for force in [forces.top, forces.bottom, forces.rig] {
        assert!((force - expected_force).abs() < 1e-6 * expected_force, "{forces:?} vs {expected_force}");
    }
}

/// Collects the top displacement at every observed step.
#[derive(Default)]
struct TopSeries {
    times: Vec<f64>,
    values: Vec<f64>,
}

impl Observer for TopSeries {
    fn observe(&mut self, state: &StateView<'_>) -> Result<(), ObserverError> {
        self.times.push(state.time);
        self.values.push(state.displacement(0));
        Ok(())
    }
}

/// The top displacement over `duration` from rest under the moving rock,
/// every `stride` steps, through the shared run loop.
fn top_series<S: Stepper>(stepper: &mut S, duration: f64, stride: u64) -> TopSeries {
    let steps = (duration / stepper.dt()).round() as u64;
    let mut series = TopSeries::default();
    run(stepper, steps, &mut [Scheduled { every: stride, observer: &mut series }], None).unwrap();
    series
}

/// Largest difference of two series, relative to the largest value of the first.
fn relative_difference(reference: &[f64], other: &[f64]) -> f64 {
    assert_eq!(reference.len(), other.len());
    let scale = reference.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
    reference.iter().zip(other).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / scale
}

/// A full transient from rest (damped string, rock ramped up at 5 Hz): the
/// implicit scheme at twice the explicit step agrees with the explicit
/// scheme to < 1e-3 of the peak top displacement over 4 s, rigid bottom and
/// shock sub, on a mesh that resolves the response (480 elements, ~200 per
/// wavelength at 5 Hz). The explicit scheme at Courant 1 on this equal-dx/a
/// mesh carries no dispersion; the implicit one carries the lumped mass's
/// −(k dx)²/24 and the time step's −(ω dt)²/12 in relative frequency, over
/// the 5 Hz response and the modes the start excites. Measured: 3.3e-4
/// (shock sub) and 5.6e-4 (rigid); 2.7e-5 and 7.8e-5 at the explicit step,
/// 1.5e-3 at four times it.
#[test]
fn agrees_with_the_explicit_scheme_on_a_transient() {
    let mesh = Mesh::new(&[steel(600.0, 3.8e-3, 60.0), steel(150.0, 1.9e-2, 90.0)], 480).unwrap();
    let dt = mesh.wave_time_step();
    for bottom in [SHOCK_SUB, Bottom::Rigid] {
        let mut explicit = ExplicitStepper::new(&mesh, RIG, bottom, moving_rock(), dt);
        let mut implicit = ImplicitStepper::new(&mesh, RIG, bottom, moving_rock(), 2.0 * dt, 0.9).unwrap();
        let reference = top_series(&mut explicit, 4.0, 20);
        let series = top_series(&mut implicit, 4.0, 10);
        assert_eq!(reference.times, series.times);
        let difference = relative_difference(&reference.values, &series.values);
        assert!(difference < 1e-3, "{bottom:?}: implicit vs explicit {difference:e}");
    }
}

/// Second order in dt: on the same mesh, the top displacement series over
/// 2 s at dt = 4, 2, 1 ms against a run at 1/32 ms differ as dt²: observed
/// order log2(e(dt)/e(dt/2)) = 2 ± 0.1 (the reference's own error is
/// 1/1024 of the finest run's, below the slack; measured 2.0006, 2.0016).
#[test]
fn second_order_in_the_time_step() {
    let mesh = pipe_and_collars(60.0);
    for rho in [0.9, 1.0] {
        let run_at = |dt: f64, stride: u64| {
            let mut stepper = ImplicitStepper::new(&mesh, RIG, SHOCK_SUB, moving_rock(), dt, rho).unwrap();
            top_series(&mut stepper, 2.0, stride).values
        };
        let reference = run_at(4e-3 / 128.0, 128);
        let errors: Vec<f64> = [(4e-3, 1), (2e-3, 2), (1e-3, 4)]
            .iter()
            .map(|&(dt, stride)| relative_difference(&reference, &run_at(dt, stride)))
            .collect();
        for pair in errors.windows(2) {
            let order = (pair[0] / pair[1]).log2();
            assert!((order - 2.0).abs() < 0.1, "ρ∞ = {rho}: errors {errors:?}, order {order}");
        }
    }
}

/// The acceleration observers see satisfies the equation of motion at tⁿ
/// (it is computed from it), and so agrees with the second difference of the
/// displacements, `(dⁿ⁺¹ − 2dⁿ + dⁿ⁻¹)/dt²`, to O(dt²): at dt = 0.1 ms on
/// the 5 Hz transient the two differ by < 2e-5 of the peak acceleration
/// (measured 2.7e-6; the method's own aⁿ, a time (αm − αf) dt off, would
/// differ by ~ω·0.05 dt ≈ 1.6e-4 at 5 Hz).
#[test]
fn observed_acceleration_is_second_order_at_the_level() {
    struct Levels {
        top_displacement: Vec<f64>,
        top_acceleration: Vec<f64>,
    }
    impl Observer for Levels {
        fn observe(&mut self, state: &StateView<'_>) -> Result<(), ObserverError> {
            self.top_displacement.push(state.displacement(0));
            self.top_acceleration.push(state.acceleration(0));
            Ok(())
        }
    }
    let mesh = pipe_and_collars(60.0);
    let dt = 1e-4;
    let mut stepper = ImplicitStepper::new(&mesh, RIG, SHOCK_SUB, moving_rock(), dt, 0.9).unwrap();
    let mut levels = Levels { top_displacement: Vec::new(), top_acceleration: Vec::new() };
    run(&mut stepper, 20_000, &mut [Scheduled { every: 1, observer: &mut levels }], None).unwrap();
    let d = &levels.top_displacement;
    let second_differences: Vec<f64> =
        (1..d.len() - 1).map(|n| (d[n + 1] - 2.0 * d[n] + d[n - 1]) / (dt * dt)).collect();
    let difference = relative_difference(&levels.top_acceleration[1..d.len() - 1], &second_differences);
    assert!(difference < 2e-5, "acceleration vs second difference: {difference:e}");
}

/// A new step size costs one numeric refactorisation and keeps the state and
/// the clock: halfway through, switching 2 ms → 1 ms gives the same top
/// displacement at 2 s as a run at 1 ms throughout, to the 2 ms run's time
/// error (3.9e-3 of the peak over 2 s in the order test; measured 5e-4).
#[test]
fn the_step_size_can_change_mid_run() {
    let mesh = pipe_and_collars(60.0);
    let mut switched = ImplicitStepper::new(&mesh, RIG, SHOCK_SUB, moving_rock(), 2e-3, 0.9).unwrap();
    for _ in 0..500 {
        switched.advance();
    }
    switched.set_time_step(1e-3).unwrap();
    for _ in 0..1000 {
        switched.advance();
    }
    assert!((switched.time() - 2.0).abs() < 1e-12, "t = {}", switched.time());
    let mut fine = ImplicitStepper::new(&mesh, RIG, SHOCK_SUB, moving_rock(), 1e-3, 0.9).unwrap();
    let mut peak: f64 = 0.0;
    for _ in 0..2000 {
        fine.advance();
        peak = peak.max(fine.displacement()[0].abs());
    }
    let difference = (switched.displacement()[0] - fine.displacement()[0]).abs() / peak;
    assert!(difference < 4e-3, "{difference:e}");
    assert!(matches!(switched.set_time_step(-1.0), Err(ImplicitError::TimeStep(_))));
}

/// Bad parameters and matrices that cannot be factorised are errors naming
/// the cause, never a NaN run: a non-positive or non-finite step, ρ∞ outside
/// [0, 1], a step so large that dt²·EA/dx overflows, and a truly singular
/// system (a massless, undamped string with nothing holding it: `S = κ K`
/// with K free–free has a zero eigenvalue).
#[test]
fn bad_steps_and_singular_systems_are_reported() {
    let mesh = pipe_and_collars(0.0);
    let free = Top { mass: 0.0, stiffness: 0.0, damping: 0.0 };
    let build = |mesh: &Mesh, top: Top, bottom: Bottom, dt: f64, rho: f64| {
        ImplicitStepper::new(mesh, top, bottom, still_rock(), dt, rho).map(|_| ())
    };
    assert_eq!(build(&mesh, RIG, SHOCK_SUB, 0.0, 0.9), Err(ImplicitError::TimeStep(0.0)));
    assert!(matches!(build(&mesh, RIG, SHOCK_SUB, f64::NAN, 0.9), Err(ImplicitError::TimeStep(_))));
    assert!(matches!(build(&mesh, RIG, SHOCK_SUB, 1e-3, 1.5), Err(ImplicitError::Alpha(_))));
    match build(&mesh, RIG, SHOCK_SUB, 1e200, 0.9) {
        Err(ImplicitError::Singular { source: FactorizationError::NonFinite { .. }, .. }) => {}
        other => panic!("expected a non-finite matrix, got {other:?}"),
    }
    let mut massless = mesh.clone();
    massless.node_mass.iter_mut().for_each(|m| *m = 0.0);
    let no_support = Bottom::ShockSub { stiffness: 0.0, damping: 0.0 };
    match build(&massless, free, no_support, 1e-3, 0.9) {
        Err(
            error @ ImplicitError::Singular {
                source: FactorizationError::Singular { .. } | FactorizationError::NotPositiveDefinite { .. },
                ..
            },
        ) => {
            let cause = std::error::Error::source(&error).map(ToString::to_string).unwrap_or_default();
            assert!(error.to_string().contains("cannot be factorised"), "{error}");
            assert!(cause.contains("singular") || cause.contains("not positive"), "{cause}");
        }
        other => panic!("expected a singular matrix, got {other:?}"),
    }
    // With its mass the same unsupported string is no problem for dynamics:
    // it may drift, but S = μM + κK is positive definite.
    assert!(build(&mesh, free, no_support, 1e-3, 0.9).is_ok());
}

/// The partitioned solver (the default) and faer's sparse `LDLᵀ` step the
/// same transient to rounding: both solve each step exactly, so 200 steps
/// of the shock-sub string at 20× the wave limit (κK-dominated, condition
/// ~10³) agree to 1e-10 of the largest displacement.
#[test]
fn partitioned_and_faer_solvers_agree() {
    use bitbounce_model::LinearSolver;
    // 1000 elements: eight blocks and their separators (small meshes take one block).
    let mesh = Mesh::new(&[steel(600.0, 3.8e-3, 0.02), steel(150.0, 1.9e-2, 0.03)], 1000).unwrap();
    let dt = 20.0 * mesh.wave_time_step();
    let series = |kind: LinearSolver| {
        let stepper = ImplicitStepper::new(&mesh, RIG, SHOCK_SUB, moving_rock(), dt, 0.9).unwrap();
        let mut stepper = stepper.with_linear_solver(kind).unwrap();
        (0..200)
            .flat_map(|_| {
                stepper.advance();
                stepper.displacement().to_vec()
            })
            .collect::<Vec<f64>>()
    };
    let (partitioned, faer) = (series(LinearSolver::Partitioned), series(LinearSolver::Faer));
    let scale = faer.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
    assert!(scale > 1e-4, "the rock moved the string: {scale}");
    let worst = partitioned.iter().zip(&faer).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst <= 1e-10 * scale, "partitioned vs faer: {worst} m (scale {scale} m)");
}
