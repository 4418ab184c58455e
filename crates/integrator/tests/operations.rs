//! Operations in time against closed forms, both schemes: steady hoisting
//! and lowering off bottom (hook load = buoyed weight ± |v| Σ c L), the
//! block position of the schedule's closed form, a fixed top's reflection
//! (2F) and its fixed–free ringing ((2n−1) a/4L), an RPM step that keeps
//! the rock surface continuous, and an autodriller that holds its WOB
//! target with the block settling at the ROP law's rate.

use bitbounce_integrator::{
    run, BitContact, Bottom, Drilling, ExplicitStepper, ImplicitStepper, Observer, ObserverError, Operation,
    RockSurface, Scheduled, StateView, Stepper, Top,
};
use bitbounce_mesh::Mesh;
use bitbounce_model::{load_str, Model};

/// A 1000 m steel string (40 cm², E = 200 GPa, ρ = 7850 kg/m³, a = 5047.6
/// m/s) with `damping` (N·s/m²) on the drawworks, unilateral bit, `extra`
/// config appended (a `[bit]`-free part: schedule, rop, …).
fn model(damping: &str, bit: &str, extra: &str) -> Model {
    let text = format!(
        "[string]\nyoungs_modulus = \"200 GPa\"\ndensity = \"7850 kg/m^3\"\n\
         [[string.sections]]\nlength = \"1000 m\"\narea = \"40 cm^2\"\ndamping = \"{damping}\"\n\
         [rig]\nmass = \"5000 kg\"\nstiffness = \"1e7 N/m\"\ndamping = \"1e5 N*s/m\"\n{extra_rig}\n\
         [bit]\nlobes = 3\nwob = \"100 kN\"\ncontact = \"unilateral\"\nmass = \"20 kg\"\n{bit}\n\
         {extra}\n[simulation]\nduration = \"1 s\"\n",
        extra_rig = "",
    );
    load_str(&text, "test.toml", &[]).unwrap_or_else(|e| panic!("{e}")).model
}

/// What the tests follow at every step.
#[derive(Default)]
struct Series {
    time: Vec<f64>,
    rig: Vec<f64>,
    top: Vec<f64>,
    block: Vec<f64>,
    block_velocity: Vec<f64>,
    contact_force: Vec<f64>,
    rock: Vec<f64>,
}

impl Observer for Series {
    fn observe(&mut self, state: &StateView<'_>) -> Result<(), ObserverError> {
        self.time.push(state.time);
        self.rig.push(state.end_forces().rig);
        self.top.push(state.u[0]);
        self.block.push(state.operation.block.position);
        self.block_velocity.push(state.operation.block.velocity);
        self.contact_force.push(state.bit.map_or(f64::NAN, |b| b.contact_force));
        self.rock.push(state.rock.displacement);
        Ok(())
    }
}

fn follow<S: Stepper>(stepper: &mut S, duration: f64) -> Series {
    let steps = (duration / stepper.dt()).round() as u64;
    let mut series = Series::default();
    run(stepper, steps, &mut [Scheduled { every: 1, observer: &mut series }], None).expect("stable");
    series
}

fn explicit(model: &Model, elements: usize, rock: RockSurface) -> ExplicitStepper {
    let mesh = Mesh::new(&model.sections, elements).unwrap();
    ExplicitStepper::with_bit(
        &mesh,
        Top::from_model(model),
        Bottom::from_model(model),
        rock,
        mesh.wave_time_step(),
        BitContact::from_model(model),
    )
    .with_drilling(Drilling::from_model(model))
    .with_operation(Operation::from_model(model))
}

fn implicit(model: &Model, elements: usize, dt: f64, rock: RockSurface) -> ImplicitStepper {
    implicit_at(model, elements, dt, rock, 0.9)
}

/// [`implicit`] at ρ∞ = `rho`.
fn implicit_at(model: &Model, elements: usize, dt: f64, rock: RockSurface, rho: f64) -> ImplicitStepper {
    let mesh = Mesh::new(&model.sections, elements).unwrap();
    ImplicitStepper::with_bit(
        &mesh,
        Top::from_model(model),
        Bottom::from_model(model),
        rock,
        dt,
        rho,
        BitContact::from_model(model),
    )
    .unwrap()
    .with_drilling(Drilling::from_model(model))
    .with_operation(Operation::from_model(model))
    .unwrap()
}

fn mean_over(series: &Series, values: &[f64], from: f64, to: f64) -> f64 {
    let picked: Vec<f64> =
        series.time.iter().zip(values).filter(|(t, _)| **t >= from && **t < to).map(|(_, v)| *v).collect();
    picked.iter().sum::<f64>() / picked.len() as f64
}

/// Hoisting at 0.5 m/s for 10 s (5 m off bottom), then lowering at
/// 0.3 m/s (3 m, still 2 m off): in each steady stretch the rig force above
/// static is WOB0 (the weight the rock no longer carries) ± |v| c L (the
/// fluid drag on the moving string), and nothing from the rig dashpot
/// (u̇0 = ż_d). c L = 400 N·s/m² · 1000 m = 4e5 N·s/m.
#[test]
fn steady_hoisting_and_lowering_hook_load_is_buoyed_weight_plus_minus_drag() {
    let model = model(
        "400 N*s/m^2",
        "rpm = 0\namplitude = \"0 m\"",
        "[schedule]\npoints = [\n  { time = \"0 s\", block_velocity = \"-0.5 m/s\", hold = true },\n  \
         { time = \"10 s\", block_velocity = \"0.3 m/s\", hold = true },\n  { time = \"20 s\", block_velocity = \"0 m/s\" },\n]\n",
    );
    let still = RockSurface::from_model(&model);
    let drag = 400.0 * 1000.0;
    let wob0 = 1e5;
    for (scheme, series) in [
        ("explicit", follow(&mut explicit(&model, 100, still), 20.0)),
        ("implicit", follow(&mut implicit(&model, 100, 1e-3, still), 20.0)),
    ] {
        // The strongly damped string (ζ₁ ≈ 0.8) settles within 3 s of each switch:
        // e^{-ζω t} < 1e-6 there, so 1e-4 is the scheme, not the transient.
        let hoisting = mean_over(&series, &series.rig, 6.0, 10.0);
        let lowering = mean_over(&series, &series.rig, 16.0, 20.0);
        let expected_up = wob0 + 0.5 * drag;
        let expected_down = wob0 - 0.3 * drag;
        assert!((hoisting - expected_up).abs() < 1e-4 * expected_up, "{scheme}: hoisting {hoisting} vs {expected_up}");
        assert!(
            (lowering - expected_down).abs() < 1e-4 * expected_down.abs(),
            "{scheme}: lowering {lowering} vs {expected_down}"
        );
        // Off bottom throughout the steady stretches.
        let contact = mean_over(&series, &series.contact_force, 6.0, 20.0);
        assert_eq!(contact, 0.0, "{scheme}: the bit is off bottom");
    }
}

/// The block position the steppers apply is the schedule's piecewise-linear
/// velocity integrated in closed form: at t = 10 s after 0 → −0.5 m/s over
/// 4 s (−1 m), −0.5 held for 3 s (−1.5 m), −0.5 → +0.25 over 3 s (−0.375 m):
/// z = −2.875 m exactly (binary-exact segment areas), not a sum of dt·v.
#[test]
fn block_position_is_the_closed_form_integral_of_the_schedule() {
    let model = model(
        "400 N*s/m^2",
        "rpm = 0\namplitude = \"0 m\"",
        "[schedule]\npoints = [\n  { time = \"0 s\", block_velocity = \"0 m/s\" },\n  \
         { time = \"4 s\", block_velocity = \"-0.5 m/s\", hold = true },\n  { time = \"7 s\", block_velocity = \"-0.5 m/s\" },\n  \
         { time = \"10 s\", block_velocity = \"0.25 m/s\" },\n]\n",
    );
    let still = RockSurface::from_model(&model);
    // dt = 1/1024 s puts a level exactly on t = 4, 7 and 10 s.
    let series = follow(&mut implicit(&model, 20, 1.0 / 1024.0, still), 12.0);
    let at = |t: f64| series.time.iter().position(|s| *s == t).unwrap();
    assert_eq!(series.block[at(4.0)], -1.0);
    assert_eq!(series.block[at(7.0)], -2.5);
    assert_eq!(series.block[at(10.0)], -2.875);
    assert_eq!(series.block[at(11.0)], -2.625);
    assert_eq!(series.block_velocity[at(5.5)], -0.5);
}

/// A fixed top (`rig.top = "fixed"`) reflects a bit force step at 2F: the
/// rock drops away at t = 0, so the bit lets go of WOB0 = F (a tensile step
/// at the bottom, the free bit now carrying the weight); the top's reaction
/// rises by 2F at t = L/a and falls back at 3L/a — a square wave of period
/// 4L/a, whose Fourier series holds only the fixed–free frequencies
/// (2n−1) a/4L. Explicit at Courant 1 is exact for the undamped string;
/// the implicit scheme at Courant 0.25 to ±1 % on the plateaus.
#[test]
fn a_fixed_top_reflects_a_bit_force_step_at_twice_the_force() {
    let model = model("0 N*s/m^2", "rpm = 0\namplitude = \"0 m\"", "");
    let mut model = model;
    model.rig.top = bitbounce_model::TopBoundary::Fixed;
    let dropped = RockSurface { offset: 1.0, ..RockSurface::from_model(&model) };
    let travel = 1000.0 / (200e9f64 / 7850.0).sqrt();
    let wob0 = 1e5;
    let mesh = Mesh::new(&model.sections, 200).unwrap();
    let dt_implicit = 0.25 * mesh.wave_time_step();
    for (scheme, series, tolerance) in [
        ("explicit", follow(&mut explicit(&model, 200, dropped), 6.0 * travel), 1e-3),
        ("implicit", follow(&mut implicit(&model, 200, dt_implicit, dropped), 6.0 * travel), 1e-2),
    ] {
        assert!(series.top.iter().all(|u| *u == 0.0), "{scheme}: u0 = 0 exactly");
        // The bit mass (20 kg on Z = A√(Eρ) = 1.58e5 N·s/m) rounds the front over
        // m/Z ≈ 0.13 ms; the windows keep 10 % of L/a (20 ms) clear of it.
        let margin = 0.1 * travel;
        let quiet = mean_over(&series, &series.rig, margin, travel - margin);
        let plateau = mean_over(&series, &series.rig, travel + margin, 3.0 * travel - margin);
        let back = mean_over(&series, &series.rig, 3.0 * travel + margin, 5.0 * travel - margin);
        assert!(quiet.abs() < tolerance * wob0, "{scheme}: before the wave arrives {quiet}");
        assert!((plateau - 2.0 * wob0).abs() < tolerance * 2.0 * wob0, "{scheme}: plateau {plateau} vs 2F");
        assert!(back.abs() < tolerance * 2.0 * wob0, "{scheme}: after the second reflection {back}");
        // The rise at L/a: the first crossing of F is half a step of the front from L/a.
        let rise = series.time[series.rig.iter().position(|f| *f > wob0).unwrap()];
        assert!((rise - travel).abs() < 0.01 * travel, "{scheme}: rise at {rise} vs L/a = {travel}");
        let first_period = series.time.iter().position(|t| *t > 4.0 * travel).unwrap();
        let fall = series.time[series.rig[..first_period].iter().rposition(|f| *f > wob0).unwrap()];
        assert!((fall - 3.0 * travel).abs() < 0.01 * travel, "{scheme}: fall at {fall} vs 3L/a");
    }
}

/// A fixed-free string rings at `(2n−1) a/4L`, seen directly in the
/// spectrum: the fixed top's reaction after the bit is released (the rock
/// dropped 1 m, so the bit end is free but for its 20 kg, 6e-4 of the
/// string's mass: it lowers the first modes by under 1e-3, far inside the
/// tolerance) over T = 20 s undamped, Hann-windowed, scanned on a grid of
/// 2e-3 Hz over ±0.1 Hz around each expected peak. A Hann-windowed tone peaks at its
/// frequency; the neighbouring modes are 2a/4L ≈ 2.5 Hz = 50 bins away, so
/// their leakage moves it by far less than the tolerance, half the
/// frequency resolution 1/(2T) = 0.025 Hz. The even multiples `2n·a/4L`
/// (a fixed–fixed or free–free string's) must carry next to nothing:
/// below 1 % of the first mode's magnitude.
#[test]
fn a_fixed_free_string_rings_at_odd_quarter_wave_frequencies() {
    let mut model = model("0 N*s/m^2", "rpm = 0\namplitude = \"0 m\"", "");
    model.rig.top = bitbounce_model::TopBoundary::Fixed;
    let dropped = RockSurface { offset: 1.0, ..RockSurface::from_model(&model) };
    let quarter = (200e9f64 / 7850.0).sqrt() / (4.0 * 1000.0);
    let duration = 20.0;
    let mesh = Mesh::new(&model.sections, 200).unwrap();
    let dt_implicit = 0.25 * mesh.wave_time_step();
    for (scheme, series) in [
        ("explicit", follow(&mut explicit(&model, 200, dropped), duration)),
        ("implicit", follow(&mut implicit(&model, 200, dt_implicit, dropped), duration)),
    ] {
        let (t0, count) = (series.time[0], series.time.len());
        let span = series.time[count - 1] - t0;
        let mean = series.rig.iter().sum::<f64>() / count as f64;
        // |Σ w(t) (F(t) − mean) e^{−iωt}| with the Hann window w over the record.
        let magnitude = |f: f64| {
            let omega = std::f64::consts::TAU * f;
            let (mut re, mut im) = (0.0, 0.0);
            for (t, force) in series.time.iter().zip(&series.rig) {
                let x = t - t0;
                let w = 0.5 - 0.5 * (std::f64::consts::TAU * x / span).cos();
                let (sin, cos) = (omega * x).sin_cos();
                re += w * (force - mean) * cos;
                im -= w * (force - mean) * sin;
            }
            re.hypot(im)
        };
        let tolerance = 0.5 / span;
        let first = magnitude(quarter);
        for n in 1..=3 {
            let expected = f64::from(2 * n - 1) * quarter;
            let grid = (-50..=50).map(|k| expected + 2e-3 * f64::from(k));
            let (peak, height) =
                grid.map(|f| (f, magnitude(f))).fold((0.0, 0.0), |best, p| if p.1 > best.1 { p } else { best });
            eprintln!("{scheme}: mode {n} peak at {peak:.4} Hz vs (2n−1)a/4L = {expected:.4} Hz");
            assert!((peak - expected).abs() <= tolerance, "{scheme}: mode {n} at {peak} Hz, expected {expected}");
            let even = magnitude(f64::from(2 * n) * quarter);
            assert!(even < 0.01 * first && height > 10.0 * even, "{scheme}: {}a/4L carries {even} vs {height}", 2 * n);
        }
    }
}

/// The rock surface under a scheduled RPM step (60 → 120 rpm at t = 1 s,
/// 3 lobes): continuous across the step, its velocity jumping by exactly
/// a0 Δω cos φ (Δω = 3 · 60 · 2π/60 = 6π rad/s), φ = 3 · 2π/60 · 60 · 1 s
/// = 6π at the step.
#[test]
fn an_rpm_step_keeps_the_rock_surface_continuous() {
    let model = model(
        "400 N*s/m^2",
        "amplitude = \"1 cm\"",
        "[schedule]\ninterpolation = \"step\"\npoints = [\n  { time = \"0 s\", rpm = 60 },\n  { time = \"1 s\", rpm = 120 },\n]\n",
    );
    let operation = Operation::from_model(&model);
    let rock = RockSurface::from_model(&model);
    let h = 1e-9;
    let (before, after) = (operation.rock(&rock, 1.0 - h), operation.rock(&rock, 1.0));
    // |Δs| ≤ max|ṡ| h = 0.01 · 12π · 1e-9 ≈ 4e-10 m.
    assert!((after.displacement - before.displacement).abs() < 1e-9, "{before:?} {after:?}");
    let phase = 6.0 * std::f64::consts::PI;
    let jump = 0.01 * 6.0 * std::f64::consts::PI * phase.cos();
    // Across h the velocity moves by |s̈| h ≈ 0.01 · (12π)² · 1e-9 ≈ 1.4e-8 m/s.
    assert!(((after.velocity - before.velocity) - jump).abs() < 1e-7, "{} vs {jump}", after.velocity - before.velocity);
    // Far from the step: the constant-RPM closed form with the accumulated phase.
    let t = 3.3;
    let phi = 3.0 * std::f64::consts::TAU / 60.0 * (60.0 * 1.0 + 120.0 * (t - 1.0));
    assert!((operation.rock(&rock, t).displacement - 0.01 * phi.sin()).abs() < 1e-15);
}

/// The autodriller holds 80 kN of surface WOB (`HL_off_bottom − HL`,
/// WOB0 − the rig force above static) while the bit drills a linear law
/// ROP = (K/d_b) W, K/d_b = 5e-8 (m/s)/N, no excitation. In steady
/// drilling the block runs at the ROP and the string's drag adds to the
/// bit's WOB at the surface: W_surface = W_bit + v c L, v = (K/d_b) W_bit,
/// so W_bit = T/(1 + (K/d_b) c L) = 80 kN/1.0025 and v = 3.99e-3 m/s.
#[test]
fn the_autodriller_holds_its_wob_target_at_the_rate_of_penetration() {
    let model = model(
        "50 N*s/m^2",
        "rpm = 60\namplitude = \"0 m\"",
        "[rop]\nlaw = \"bingham\"\ncoefficient = 1e-8\nwob_exponent = 1\nrpm_exponent = 0\nbit_diameter = \"0.2 m\"\n\
         [autodriller]\ngain_p = \"1e-7 m/s/N\"\ngain_i = \"2e-8 m/s/N/s\"\nmax_velocity = \"0.01 m/s\"\nwob = \"80 kN\"\n",
    );
    let still = RockSurface::from_model(&model);
    let (target, drag, rate) = (8e4, 50.0 * 1000.0, 5e-8);
    let bit_wob = target / (1.0 + rate * drag);
    let velocity = rate * bit_wob;
    for (scheme, series) in [
        ("explicit", follow(&mut explicit(&model, 50, still), 200.0)),
        ("implicit", follow(&mut implicit(&model, 50, 2e-3, still), 200.0)),
    ] {
        let surface: Vec<f64> = series.rig.iter().map(|rig| 1e5 - rig).collect();
        let held = mean_over(&series, &surface, 150.0, 200.0);
        // The loop's time constant is ≈ 10 s (k_eff (k_p + K/d_b) ≈ 0.11 /s): 150 s
        // leaves e^{-15} of the 20 kN start, so 1 % is the controller, not the transient.
        assert!((held - target).abs() < 0.01 * target, "{scheme}: surface WOB {held} vs {target}");
        let block = mean_over(&series, &series.block_velocity, 150.0, 200.0);
        let bit = mean_over(&series, &series.contact_force, 150.0, 200.0);
        assert!((block - velocity).abs() < 0.01 * velocity, "{scheme}: block {block} vs ROP {velocity}");
        assert!((block - rate * bit).abs() < 0.01 * velocity, "{scheme}: block {block} vs law at the bit's WOB {bit}");
        assert!((bit - bit_wob).abs() < 0.01 * bit_wob, "{scheme}: bit WOB {bit} vs {bit_wob}");
    }
}

/// A slow RPM ramp (40 → 60 rpm over 100 s, 3 lobes, bonded) far from the
/// string's resonances follows the frequency-domain steady state at the
/// instantaneous RPM: the top's displacement envelope over one period is
/// within 1 % of the analytic amplitude there (independent solution:
/// transfer matrices, bitbounce-analytic). The amplitude itself changes by
/// 27 % over the ramp (2.68 → 3.41 → 2.98 mm), so a constant would fail;
/// measured worst error 0.34 %.
#[test]
fn a_slow_rpm_ramp_follows_the_steady_state_at_the_instantaneous_rpm() {
    let text = "[string]\nyoungs_modulus = \"200 GPa\"\ndensity = \"7850 kg/m^3\"\n\
         [[string.sections]]\nlength = \"1000 m\"\narea = \"40 cm^2\"\ndamping = \"200 N*s/m^2\"\n\
         [rig]\nmass = \"5000 kg\"\nstiffness = \"1e7 N/m\"\ndamping = \"1e5 N*s/m\"\n\
         [bit]\nlobes = 3\nwob = \"100 kN\"\namplitude = \"1 cm\"\n\
         [schedule]\npoints = [{ time = \"0 s\", rpm = 40 }, { time = \"30 s\", rpm = 40 }, { time = \"130 s\", rpm = 60 }]\n\
         [simulation]\nduration = \"1 s\"\n";
    let model = load_str(text, "test.toml", &[]).unwrap().model;
    let operation = Operation::from_model(&model);
    let series = follow(&mut explicit(&model, 100, RockSurface::from_model(&model)), 135.0);
    let mut worst: f64 = 0.0;
    for t in [30.0, 50.0, 70.0, 90.0, 110.0, 130.0] {
        let rpm = operation.rpm(t);
        let omega = 3.0 * rpm * std::f64::consts::TAU / 60.0;
        let period = std::f64::consts::TAU / omega;
        let window: Vec<f64> = series
            .time
            .iter()
            .zip(&series.top)
            .filter(|(s, _)| (**s - t).abs() <= 0.5 * period)
            .map(|(_, u)| *u)
            .collect();
        let envelope =
            0.5 * (window.iter().copied().fold(f64::MIN, f64::max) - window.iter().copied().fold(f64::MAX, f64::min));
        let analytic = bitbounce_analytic::steady_state(&model, omega).unwrap().amplitude_top();
        worst = worst.max((envelope - analytic).abs() / analytic);
        assert!((envelope - analytic).abs() < 0.01 * analytic, "t = {t} s, {rpm} rpm: {envelope} vs {analytic}");
    }
    eprintln!("worst envelope error {worst:.2e}");
}

/// A scheduled `pressure_gradient` (seed eq. 2 in time): raised from the
/// static 500 Pa/m to 3000 Pa/m over 1 s on a bonded two-section string
/// (pipe 800 m, 30 cm², OD 5 in; collars 200 m, 100 cm², OD 6.5 in) held
/// by the rig spring k at the top and the rock at the bottom. The extra
/// downward load per length `q_s = π/4 Δg d_s²` is shared by the rig and
/// the rock as the statically indeterminate string dictates: with
/// `Q(x) = ∫₀ˣ q` and the bottom fixed, `k u₀ = N(0)` and
/// `u(L) − u(0) = ∫ (N(0) − Q)/EA dx` give the rig force's change
/// `ΔHL = ∫ Q/EA dx / (1/k + ∫ dx/EA)`, in closed form per section. Linear
/// elements with the load lumped half to each node are nodally exact for
/// this 1D statics, so once the transient has decayed (string damping
/// σ = c/2ρA ≈ 6 1/s and the rig dashpot: e^{-σ·3 s} < 1e-7 of the step)
/// the mean rig force is ΔHL to 1e-6 on both schemes; the static 500 Pa/m
/// alone gives none (it is in HL0 already).
#[test]
fn a_scheduled_pressure_gradient_changes_the_hook_load_by_the_statics_closed_form() {
    use bitbounce_integrator::{fluid_flow_per_gradient, FluidFlowLoad};
    let text = "[string]\nyoungs_modulus = \"200 GPa\"\ndensity = \"7850 kg/m^3\"\ndamping = \"400 N*s/m^2\"\n\
         [[string.sections]]\nlength = \"800 m\"\narea = \"30 cm^2\"\nouter_diameter = \"5 in\"\n\
         [[string.sections]]\nlength = \"200 m\"\narea = \"100 cm^2\"\nouter_diameter = \"6.5 in\"\n\
         [rig]\nmass = \"5000 kg\"\nstiffness = \"1e7 N/m\"\ndamping = \"1e5 N*s/m\"\n\
         [bit]\nrpm = 60\nlobes = 3\namplitude = \"0 m\"\nwob = \"100 kN\"\n\
         [fluid]\npressure_gradient = \"500 Pa/m\"\n\
         [schedule]\npoints = [{ time = \"0 s\", pressure_gradient = \"500 Pa/m\" }, { time = \"1 s\", pressure_gradient = \"3000 Pa/m\" }]\n\
         [simulation]\nduration = \"1 s\"\n";
    let model = load_str(text, "test.toml", &[]).unwrap_or_else(|e| panic!("{e}")).model;
    let (e, k) = (200e9, 1e7);
    let (l1, a1, d1, l2, a2, d2) = (800.0, 30e-4, 5.0 * 0.0254, 200.0, 100e-4, 6.5 * 0.0254);
    let dg = 3000.0 - 500.0;
    let (q1, q2) = (dg * fluid_flow_per_gradient(d1, 1.0), dg * fluid_flow_per_gradient(d2, 1.0));
    let integral_q = q1 * l1 * l1 / (2.0 * e * a1) + (q1 * l1 * l2 + 0.5 * q2 * l2 * l2) / (e * a2);
    let expected = integral_q / (1.0 / k + l1 / (e * a1) + l2 / (e * a2));
    let mesh = Mesh::new(&model.sections, 100).unwrap();
    let still = RockSurface::from_model(&model);
    let load = || FluidFlowLoad::from_model(&model, &mesh);
    let mut explicit = explicit(&model, 100, still).with_fluid_flow(load());
    let mut implicit = implicit(&model, 100, 1e-3, still).with_fluid_flow(load());
    for (scheme, series) in [("explicit", follow(&mut explicit, 4.0)), ("implicit", follow(&mut implicit, 4.0))] {
        let before = mean_over(&series, &series.rig, 0.0, 0.001);
        let after = mean_over(&series, &series.rig, 3.5, 4.0);
        eprintln!("{scheme}: ΔHL {after:.6} N vs closed form {expected:.6} N ({:+.2e})", after / expected - 1.0);
        assert!(before.abs() < 1e-6 * expected, "{scheme}: the static gradient is in HL0 already: {before}");
        assert!((after - expected).abs() < 1e-6 * expected, "{scheme}: ΔHL {after} vs {expected}");
    }
}

/// The same pressure-gradient rise in the explicit scheme's energy account
/// (`/energy`): seed eq. 2's nodal load works `Σ fᵢ (uᵢⁿ⁺¹ − uᵢⁿ⁻¹)/2` a
/// step, so with it the budget closes to rounding, ≤ 1e-9 of the work (the
/// bonded account's bound); without it the residual is that work itself
/// (the rock is still, so the load is all that drives the string).
#[test]
fn a_scheduled_pressure_gradient_works_in_the_energy_account() {
    use bitbounce_integrator::{DiscreteEnergy, FluidFlowLoad};
    let text = "[string]\nyoungs_modulus = \"200 GPa\"\ndensity = \"7850 kg/m^3\"\ndamping = \"400 N*s/m^2\"\n\
         [[string.sections]]\nlength = \"800 m\"\narea = \"30 cm^2\"\nouter_diameter = \"5 in\"\n\
         [[string.sections]]\nlength = \"200 m\"\narea = \"100 cm^2\"\nouter_diameter = \"6.5 in\"\n\
         [rig]\nmass = \"5000 kg\"\nstiffness = \"1e7 N/m\"\ndamping = \"1e5 N*s/m\"\n\
         [bit]\nrpm = 60\nlobes = 3\namplitude = \"0 m\"\nwob = \"100 kN\"\n\
         [fluid]\npressure_gradient = \"500 Pa/m\"\n\
         [schedule]\npoints = [{ time = \"0 s\", pressure_gradient = \"500 Pa/m\" }, { time = \"1 s\", pressure_gradient = \"3000 Pa/m\" }]\n\
         [simulation]\nduration = \"1 s\"\n";
    let model = load_str(text, "test.toml", &[]).unwrap_or_else(|e| panic!("{e}")).model;
    let mesh = Mesh::new(&model.sections, 100).unwrap();
    let still = RockSurface::from_model(&model);
    let load = || FluidFlowLoad::from_model(&model, &mesh);
    struct Feed(DiscreteEnergy, f64);
    impl Observer for Feed {
        fn observe(&mut self, view: &StateView<'_>) -> Result<(), ObserverError> {
            self.0.observe(view)?;
            self.1 = self.1.max(self.0.budget().residual.abs());
            Ok(())
        }
    }
    let mut worst = vec![];
    for with_load in [true, false] {
        let mut stepper = explicit(&model, 100, still).with_fluid_flow(load());
        let account = DiscreteEnergy::new(still).with_operation(Operation::from_model(&model));
        let mut feed = Feed(if with_load { account.with_fluid_flow(load()) } else { account }, 0.0);
        let steps = (2.0 / stepper.dt()).round() as u64;
        run(&mut stepper, steps, &mut [Scheduled { every: 1, observer: &mut feed }], None).expect("stable");
        let budget = feed.0.budget();
        eprintln!("load accounted {with_load}: {budget:?}, worst residual {:.2e} J", feed.1);
        worst.push((feed.1, budget.excitation_work, budget.dissipated_string + budget.dissipated_rig));
    }
    let (residual, work, dissipated) = worst[0];
    assert!(work > 0.0 && residual <= 1e-9 * work, "residual {residual:e} J of the load's work {work:e} J");
    assert!(worst[1].0 > 0.5 * dissipated, "without the load's work the account cannot close: {worst:?}");
}

/// The same rise in the implicit scheme's account: its load at `n+1−αf`
/// (the gradient interpolated across the step, as the stepper applies it)
/// along `Δu`. At ρ∞ = 1 (the trapezoidal rule) the budget closes to
/// rounding, ≤ 1e-9 of the work; without the load's work it cannot close
/// (the load is all that drives the string); at ρ∞ = 0.9 what is left is
/// the scheme's algorithmic dissipation, far above rounding (≥ 1e-9) and
/// small against the work (≤ 1e-3).
#[test]
fn a_scheduled_pressure_gradient_works_in_the_implicit_energy_account() {
    use bitbounce_integrator::{DiscreteEnergy, FluidFlowLoad};
    let text = "[string]\nyoungs_modulus = \"200 GPa\"\ndensity = \"7850 kg/m^3\"\ndamping = \"400 N*s/m^2\"\n\
         [[string.sections]]\nlength = \"800 m\"\narea = \"30 cm^2\"\nouter_diameter = \"5 in\"\n\
         [[string.sections]]\nlength = \"200 m\"\narea = \"100 cm^2\"\nouter_diameter = \"6.5 in\"\n\
         [rig]\nmass = \"5000 kg\"\nstiffness = \"1e7 N/m\"\ndamping = \"1e5 N*s/m\"\n\
         [bit]\nrpm = 60\nlobes = 3\namplitude = \"0 m\"\nwob = \"100 kN\"\n\
         [fluid]\npressure_gradient = \"500 Pa/m\"\n\
         [schedule]\npoints = [{ time = \"0 s\", pressure_gradient = \"500 Pa/m\" }, { time = \"1 s\", pressure_gradient = \"3000 Pa/m\" }]\n\
         [simulation]\nduration = \"1 s\"\n";
    let model = load_str(text, "test.toml", &[]).unwrap_or_else(|e| panic!("{e}")).model;
    let mesh = Mesh::new(&model.sections, 100).unwrap();
    let still = RockSurface::from_model(&model);
    let load = || FluidFlowLoad::from_model(&model, &mesh);
    struct Feed(DiscreteEnergy, f64);
    impl Observer for Feed {
        fn observe(&mut self, view: &StateView<'_>) -> Result<(), ObserverError> {
            self.0.observe(view)?;
            self.1 = self.1.max(self.0.budget().residual.abs());
            Ok(())
        }
    }
    let mut results = vec![];
    for (rho, with_load) in [(1.0, true), (1.0, false), (0.9, true)] {
        let mut stepper = implicit_at(&model, 100, 1e-3, still, rho).with_fluid_flow(load());
        let account = DiscreteEnergy::new(still).with_operation(Operation::from_model(&model));
        let account = if with_load { account.with_fluid_flow(load()) } else { account };
        let mut feed = Feed(account.implicit(stepper.parameters()), 0.0);
        run(&mut stepper, 2000, &mut [Scheduled { every: 1, observer: &mut feed }], None).expect("stable");
        let budget = feed.0.budget();
        eprintln!("ρ∞ = {rho}, load accounted {with_load}: {budget:?}, worst residual {:.2e} J", feed.1);
        results.push((feed.1, budget.excitation_work, budget.dissipated_string + budget.dissipated_rig));
    }
    let (residual, work, dissipated) = results[0];
    assert!(work > 0.0 && residual <= 1e-9 * work, "ρ∞ = 1: residual {residual:e} J of the load's work {work:e} J");
    assert!(results[1].0 > 0.5 * dissipated, "without the load's work the account cannot close: {results:?}");
    let (damped, work, _) = results[2];
    assert!(damped >= 1e-9 * work && damped <= 1e-3 * work, "ρ∞ = 0.9: residual {damped:e} J of {work:e} J");
}
