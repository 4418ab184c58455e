//! The explicit scheme's energy account ([`DiscreteEnergy`]) under an
//! operation: a scheduled block (hoisting, then lowering) with an RPM ramp.
//! (The autodriller needs unilateral contact, outside the account.) The block works on the string through the
//! rig spring and dashpot, so the balance `E − E₀ + D − W` must still close
//! to rounding, W now the rock's work plus the block's.

use bitbounce_integrator::{
    run, BitContact, Bottom, DiscreteEnergy, Drilling, ExplicitStepper, ImplicitStepper, Observer, ObserverError,
    Operation, RockSurface, Scheduled, StateView, Top,
};
use bitbounce_mesh::Mesh;
use bitbounce_model::{load_str, Model};

/// A 1000 m steel string (40 cm², damped) on a damped rig with a shock sub,
/// 3 lobes at 1 in, with `extra` appended (a schedule), read with a
/// unilateral bit (the reader lets only such a bit have a moving block)
/// and then bonded: the scheme's account does not care that a bonded
/// string hoisted against the rock makes no drilling sense, and it is the
/// account the contact's own terms will add to.
fn model(extra: &str) -> Model {
    let text = format!(
        "[string]\nyoungs_modulus = \"200 GPa\"\ndensity = \"7850 kg/m^3\"\n\
         [[string.sections]]\nlength = \"1000 m\"\narea = \"40 cm^2\"\ndamping = \"200 N*s/m^2\"\n\
         [rig]\nmass = \"5000 kg\"\nstiffness = \"1e7 N/m\"\ndamping = \"1e5 N*s/m\"\n\
         [shock_sub]\nstiffness = \"7e6 N/m\"\ndamping = \"2e4 N*s/m\"\n\
         [bit]\nlobes = 3\namplitude = \"1 in\"\nwob = \"100 kN\"\ncontact = \"unilateral\"\nmass = \"20 kg\"\nramp = \"0.5 s\"\n\
         {extra}\n[simulation]\nduration = \"1 s\"\n"
    );
    let mut model = load_str(&text, "test.toml", &[]).unwrap_or_else(|e| panic!("{e}")).model;
    model.bit.contact = bitbounce_model::Contact::Bonded;
    model
}

/// The largest |residual| and the largest of |W|, D and E seen: the scale.
struct Feed {
    account: DiscreteEnergy,
    worst: f64,
    scale: f64,
    block_travel: f64,
}

impl Observer for Feed {
    fn observe(&mut self, view: &StateView<'_>) -> Result<(), ObserverError> {
        self.account.observe(view)?;
        let b = self.account.budget();
        let dissipated = b.dissipated_string + b.dissipated_rig + b.dissipated_shock_sub;
        self.worst = self.worst.max(b.residual.abs());
        self.scale = self.scale.max(b.excitation_work.abs()).max(dissipated).max(b.parts.total());
        self.block_travel = self.block_travel.max(view.operation.block.position.abs());
        Ok(())
    }
}

/// Runs `model` for `duration` s (100 elements) feeding `account`.
fn follow(model: &Model, duration: f64, account: DiscreteEnergy) -> Feed {
    let mesh = Mesh::new(&model.sections, 100).unwrap();
    let rock = RockSurface::from_model(model);
    let mut stepper = ExplicitStepper::with_bit(
        &mesh,
        Top::from_model(model),
        Bottom::from_model(model),
        rock,
        mesh.wave_time_step(),
        BitContact::from_model(model),
    )
    .with_drilling(Drilling::from_model(model))
    .with_operation(Operation::from_model(model));
    let steps = (duration / stepper.dt()).round() as u64;
    let mut feed = Feed { account, worst: 0.0, scale: 0.0, block_travel: 0.0 };
    assert!(BitContact::from_model(model).is_none(), "bonded");
    run(&mut stepper, steps, &mut [Scheduled { every: 1, observer: &mut feed }], None).expect("stable");
    feed
}

/// Hoisting at up to 0.5 m/s, then lowering, while the RPM ramps 60 → 120:
/// the residual stays ≤ 1e-9 of the largest energy term (the bound
/// for bonded runs; rounding over ~10⁵ steps of sums over 10² nodes is
/// ~1e-13). The same run accounted with the block and RPM held (the old
/// account) misses the block's work by far more, so the test can fail.
#[test]
fn a_scheduled_block_and_rpm_ramp_close_the_balance() {
    let model = model(
        "[schedule]\npoints = [\n  { time = \"0 s\", block_velocity = \"0 m/s\", rpm = 60 },\n  \
         { time = \"2 s\", block_velocity = \"-0.5 m/s\" },\n  { time = \"4 s\", block_velocity = \"0.3 m/s\", rpm = 120 },\n  \
         { time = \"6 s\", block_velocity = \"0 m/s\", rpm = 120 },\n]\n",
    );
    let operation = Operation::from_model(&model);
    let rock = RockSurface::from_model(&model);
    let feed = follow(&model, 7.0, DiscreteEnergy::new(rock).with_operation(operation));
    let b = feed.account.budget();
    eprintln!("scheduled block: {b:?}, worst residual {:.2e} of {:.3e} J", feed.worst / feed.scale, feed.scale);
    assert!(feed.block_travel > 0.4, "the block moved {} m", feed.block_travel);
    assert!(b.dissipated_rig > 0.0 && b.dissipated_shock_sub > 0.0 && b.dissipated_string > 0.0, "{b:?}");
    assert!(feed.worst <= 1e-9 * feed.scale, "worst residual {:.3e} J of {:.3e} J", feed.worst, feed.scale);

    let held = follow(&model, 7.0, DiscreteEnergy::new(rock));
    assert!(
        held.worst > 1e-3 * held.scale,
        "without the block and the ramp: {:.3e} of {:.3e} J",
        held.worst,
        held.scale
    );
}

/// The implicit scheme's account ([`DiscreteEnergy::implicit`]): at ρ∞ = 1
/// (generalized-α is then the trapezoidal rule, `Δu = dt v̄`, no algorithmic
/// dissipation) it closes to rounding, ≤ 1e-12 of the work (measured
/// 2e-15); at ρ∞ = 0.5 the scheme's algorithmic dissipation is what is left
/// (measured 1.3e-5 of the work at 1 ms), far above rounding and smaller at
/// a halved step — the residual is the algorithm's, not the account's.
#[test]
fn the_implicit_account_closes_at_rho_1_and_shows_algorithmic_dissipation() {
    let model = model("[schedule]\npoints = [{ time = \"0 s\", rpm = 90 }]\n");
    let rock = RockSurface::from_model(&model);
    let residual = |dt: f64, rho: f64| {
        let mesh = Mesh::new(&model.sections, 100).unwrap();
        let mut stepper = ImplicitStepper::with_bit(
            &mesh,
            Top::from_model(&model),
            Bottom::from_model(&model),
            rock,
            dt,
            rho,
            BitContact::from_model(&model),
        )
        .unwrap()
        .with_operation(Operation::from_model(&model))
        .unwrap();
        let account =
            DiscreteEnergy::new(rock).with_operation(Operation::from_model(&model)).implicit(stepper.parameters());
        let mut feed = Feed { account, worst: 0.0, scale: 0.0, block_travel: 0.0 };
        let steps = (3.0 / dt).round() as u64;
        run(&mut stepper, steps, &mut [Scheduled { every: 1, observer: &mut feed }], None).expect("stable");
        let b = feed.account.budget();
        assert!(b.excitation_work > 0.0 && b.dissipated_shock_sub > 0.0, "{b:?}");
        (b.residual, b.excitation_work)
    };
    let (exact, work) = residual(1e-3, 1.0);
    let (exact_fine, _) = residual(5e-4, 1.0);
    let (damped, _) = residual(1e-3, 0.5);
    let (damped_fine, _) = residual(5e-4, 0.5);
    eprintln!("ρ∞ = 1: {exact:.3e} J, {exact_fine:.3e} J; ρ∞ = 0.5: {damped:.3e} J (1 ms), {damped_fine:.3e} J (0.5 ms); work {work:.3e} J");
    assert!(exact.abs().max(exact_fine.abs()) <= 1e-12 * work, "ρ∞ = 1: {exact:e}, {exact_fine:e} of {work:e}");
    assert!(damped.abs() >= 1e-8 * work, "ρ∞ = 0.5 shows its dissipation: {damped:e} of {work:e}");
    assert!(damped_fine.abs() < damped.abs(), "smaller at a halved step: {damped:e} → {damped_fine:e}");
}
