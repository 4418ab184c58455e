//! Issue 5 target: energy balance over a bouncing run. The input work of the
//! moving rock equals what the string, the dashpots and the contact dissipate
//! plus the change of mechanical energy, within 1e-3 of the input work.
//!
//! The account ([`EnergyAccount`]) is an [`Observer`] of [`StateView`]s and
//! nothing else, so [`account`] runs on any [`Stepper`] with a unilateral
//! bit: once the implicit stepper has a contact, the same cases can be run
//! through it. Only the explicit stepper is tested here.
//!
//! Why the bound holds, and is not luck: the explicit scheme balances its own
//! discrete energy exactly (to rounding, checked below), and the continuous
//! account differs from that by O(dt²) — the trapezoid rule on a piecewise-
//! smooth power (kinks and, with c_r > 0, jumps of the contact force at
//! landing) and the continuous energy at a level against the scheme's
//! half-step one. The residual is checked to fall at second order with dt.

use bitbounce_integrator::{
    energy_parts, run, BitContact, Bottom, DiscreteEnergy, ExplicitStepper, ImplicitStepper, Observer, ObserverError,
    Rates, RockSurface, Scheduled, StateView, Stepper, Top,
};
use bitbounce_mesh::Mesh;
use bitbounce_model::Section;
use std::f64::consts::TAU;

/// The target: |W_in − D − ΔE| ≤ 1e-3 |W_in|.
const TOLERANCE: f64 = 1e-3;

// ------------------------------------------------------------ the account

/// Elastic part of the contact law, `F_el(δ) = max(0, WOB0 + k_r δ)`, N.
fn elastic_force(law: &BitContact, penetration: f64) -> f64 {
    (law.static_wob + law.rock_stiffness * penetration).max(0.0)
}

/// Contact potential about static equilibrium, `V(δ) = ∫₀^δ (F_el(x) − WOB0) dx`,
/// J: `½ k_r δ²` while the rock spring is compressed; beyond lift-off
/// (`WOB0 + k_r δ < 0`) linear, `−WOB0 δ − WOB0²/(2k_r)`, since lifting the
/// bit further works against WOB0 alone.
fn contact_potential(law: &BitContact, penetration: f64) -> f64 {
    let (w0, k) = (law.static_wob, law.rock_stiffness);
    if w0 + k * penetration >= 0.0 {
        0.5 * k * penetration * penetration
    } else {
        -w0 * penetration - 0.5 * w0 * w0 / k
    }
}

/// Powers at one level, W (or their time integrals, J): `input` delivered by
/// the rock, the rest dissipated.
#[derive(Debug, Clone, Copy, Default)]
struct Powers {
    input: f64,
    string: f64,
    rig: f64,
    shock_sub: f64,
    contact: f64,
}

impl Powers {
    fn dissipated(&self) -> f64 {
        self.string + self.rig + self.shock_sub + self.contact
    }

    fn add_scaled(&mut self, scale: f64, p: &Powers) {
        self.input += scale * p.input;
        self.string += scale * p.string;
        self.rig += scale * p.rig;
        self.shock_sub += scale * p.shock_sub;
        self.contact += scale * p.contact;
    }
}

/// Mechanical energy at one level, J.
#[derive(Debug, Clone, Copy, Default)]
struct Energy {
    /// Nodes, rig mass, bit mass.
    kinetic: f64,
    /// Elements.
    strain: f64,
    rig_spring: f64,
    shock_sub_spring: f64,
    /// V(δ).
    contact: f64,
}

impl Energy {
    fn total(&self) -> f64 {
        self.kinetic + self.strain + self.rig_spring + self.shock_sub_spring + self.contact
    }
}

/// Powers at the view's level.
///
/// The rock's input power is `−(F − WOB0) ṡ` (u positive down). The bit obeys
/// `m_b ü_b = −K (u_b − u_L) − c_s (u̇_b − u̇_L) − (F − WOB0)`: the rock pushes
/// up with F, and about static equilibrium only F − WOB0 acts. Times
/// `u̇_b = δ̇ + ṡ`, added to the string's and collar node's equations times
/// their velocities: `dE/dt + dissipation = −(F − WOB0) δ̇ − (F − WOB0) ṡ`.
/// With `F = F_el(δ) + (F − F_el(δ))`, `−(F_el − WOB0) δ̇ = −dV/dt` moves V
/// into E, `(F − F_el) δ̇ ≥ 0` is the contact's dissipation, and what is left,
/// `−(F − WOB0) ṡ`, is the rock's work: positive when it rises (ṡ < 0) into
/// a bit it presses harder than WOB0. Without a shock sub the bit is the
/// collar-bottom node: the same with K = c_s = 0.
fn powers(view: &StateView<'_>, law: &BitContact) -> Powers {
    let bit = view.bit.expect("a unilateral bit");
    let last = view.collar_bottom();
    let string = (0..view.u.len()).map(|i| view.node_damping[i] * view.velocity(i).powi(2)).sum();
    let shock_sub = match view.bottom {
        Bottom::ShockSub { damping, .. } => damping * (view.velocity(last) - bit.velocity).powi(2),
        Bottom::Rigid => 0.0,
    };
    let (s, s_dot, _) = view.rock_motion();
    let (penetration, penetration_rate) = (bit.displacement - s, bit.velocity - s_dot);
    Powers {
        input: -(bit.contact_force - law.static_wob) * s_dot,
        string,
        rig: view.top.damping * view.velocity(0).powi(2),
        shock_sub,
        contact: (bit.contact_force - elastic_force(law, penetration)) * penetration_rate,
    }
}

/// Mechanical energy at the view's level: the continuous expressions at the
/// level's displacements and velocities.
fn energy(view: &StateView<'_>, law: &BitContact) -> Energy {
    let bit = view.bit.expect("a unilateral bit");
    let (u, last) = (view.u, view.collar_bottom());
    let nodes: f64 = (0..u.len()).map(|i| 0.5 * view.node_mass[i] * view.velocity(i).powi(2)).sum();
    // Lumped on the collar bottom the bit moves with that node, but its mass
    // is not in `node_mass`: counted here in both cases.
    let kinetic = nodes + 0.5 * view.top.mass * view.velocity(0).powi(2) + 0.5 * law.mass * bit.velocity.powi(2);
    let strain = view.element_stiffness.iter().enumerate().map(|(e, k)| 0.5 * k * (u[e + 1] - u[e]).powi(2)).sum();
    let shock_sub_spring = match view.bottom {
        Bottom::ShockSub { stiffness, .. } => 0.5 * stiffness * (u[last] - bit.displacement).powi(2),
        Bottom::Rigid => 0.0,
    };
    Energy {
        kinetic,
        strain,
        rig_spring: 0.5 * view.top.stiffness * u[0] * u[0],
        shock_sub_spring,
        contact: contact_potential(law, bit.displacement - view.rock.displacement),
    }
}

/// Deliberately wrong accountings, to show the bound has teeth.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Mistake {
    /// Forgets the contact's dissipation `(F − F_el) δ̇`.
    NoContactDissipation,
    /// Keeps `V = ½ k_r δ²` in flight too.
    QuadraticPotentialInFlight,
    /// Takes the rock's power as `−F ṡ` (the static WOB0 works on a moving
    /// rock too); over whole periods WOB0 ∫ṡ dt vanishes, so only the
    /// balance during the run sees it.
    TotalForceInInput,
}

/// The running energy account of a unilateral run, fed every level: powers
/// integrated by the trapezoid rule, the energy at the first and the latest
/// level, the imbalance at every level, and the bounces.
#[derive(Debug, Clone)]
struct EnergyAccount {
    law: BitContact,
    mistake: Option<Mistake>,
    /// Time and powers of the previous level.
    previous: Option<(f64, Powers)>,
    /// ∫ powers dt, J.
    work: Powers,
    initial: Energy,
    latest: Energy,
    /// Largest |W_in − D − ΔE| at any level so far, J.
    worst_residual: f64,
    levels: u64,
    flight_levels: u64,
    lift_offs: u64,
    in_contact: bool,
}

impl EnergyAccount {
    fn new(law: BitContact, mistake: Option<Mistake>) -> Self {
        EnergyAccount {
            law,
            mistake,
            previous: None,
            work: Powers::default(),
            initial: Energy::default(),
            latest: Energy::default(),
            worst_residual: 0.0,
            levels: 0,
            flight_levels: 0,
            lift_offs: 0,
            in_contact: true,
        }
    }

    /// `W_in − D − ΔE` at the latest level, J.
    fn residual(&self) -> f64 {
        self.work.input - self.work.dissipated() - (self.latest.total() - self.initial.total())
    }

    /// The largest imbalance at any level, relative to the whole run's input
    /// work: what the target bounds (it includes the end of the run).
    fn imbalance(&self) -> f64 {
        self.worst_residual / self.work.input.abs()
    }

    fn flight_fraction(&self) -> f64 {
        self.flight_levels as f64 / self.levels as f64
    }

    fn summary(&self) -> String {
        let w = &self.work;
        format!(
            "W_in {:.6e} J, dissipated {:.6e} J (string {:.4e}, rig {:.4e}, shock sub {:.4e}, contact {:.4e}), \
             ΔE {:.6e} J; end residual {:.3e} J = {:.2e} W_in, worst over the run {:.2e} W_in; \
             {} lift-offs, in flight {:.1} % of the levels",
            w.input,
            w.dissipated(),
            w.string,
            w.rig,
            w.shock_sub,
            w.contact,
            self.latest.total() - self.initial.total(),
            self.residual(),
            self.residual() / w.input,
            self.imbalance(),
            self.lift_offs,
            100.0 * self.flight_fraction()
        )
    }
}

impl Observer for EnergyAccount {
    fn observe(&mut self, view: &StateView<'_>) -> Result<(), ObserverError> {
        let bit = view.bit.expect("a unilateral bit");
        let mut p = powers(view, &self.law);
        let mut e = energy(view, &self.law);
        match self.mistake {
            None => {}
            Some(Mistake::NoContactDissipation) => p.contact = 0.0,
            Some(Mistake::QuadraticPotentialInFlight) => {
                e.contact = 0.5 * self.law.rock_stiffness * (bit.displacement - view.rock.displacement).powi(2)
            }
            Some(Mistake::TotalForceInInput) => p.input = -bit.contact_force * view.rock.velocity,
        }
        match self.previous {
            Some((time, previous)) => {
                let half = 0.5 * (view.time - time);
                self.work.add_scaled(half, &previous);
                self.work.add_scaled(half, &p);
            }
            None => self.initial = e,
        }
        self.previous = Some((view.time, p));
        self.latest = e;
        self.worst_residual = self.worst_residual.max(self.residual().abs());
        self.lift_offs += u64::from(self.in_contact && !bit.in_contact);
        self.flight_levels += u64::from(!bit.in_contact);
        self.in_contact = bit.in_contact;
        self.levels += 1;
        Ok(())
    }
}

/// Runs `steps` steps of any stepper through the run loop, accounting every level.
fn account<S: Stepper>(stepper: &mut S, law: BitContact, steps: u64, mistake: Option<Mistake>) -> EnergyAccount {
    let mut account = EnergyAccount::new(law, mistake);
    run(stepper, steps, &mut [Scheduled { every: 1, observer: &mut account }], None).expect("a stable run");
    account
}

// ------------------------------------------------------------ the cases

/// Seed Table 1 read in feet (SI): steel pipe and collars, damped.
fn seed_feet_sections() -> [Section; 2] {
    let steel = |name: &str, length: f64, area: f64, damping: f64| Section {
        name: name.into(),
        length,
        area,
        youngs_modulus: 2.068e11,
        density: 7801.4,
        damping,
        ..Section::default()
    };
    [steel("pipe", 2865.0, 3.787e-3, 61.2), steel("collars", 183.0, 1.9097e-2, 91.8)]
}

/// Travelling block (seed Table 1) with a rig dashpot.
const TOP: Top = Top { mass: 6812.0, stiffness: 1.138e7, damping: 5.0e4 };
/// Shock sub K = 40000 lbf/in with a dashpot.
const SHOCK_SUB: Bottom = Bottom::ShockSub { stiffness: 7.0e6, damping: 2.0e4 };
/// 126 RPM × 3 lobes, rad/s.
const OMEGA: f64 = 39.58;
/// A rock of 5 mm per MN and 18 % of critical damping under a 100 kg bit
/// (contact period 2π √(m_b/k_r) = 4.4 ms, some 30 steps at Courant 0.25):
/// the impacts are resolved, so the O(dt²) account means something.
const LAW: BitContact = BitContact { mass: 100.0, rock_stiffness: 2.0e8, rock_damping: 5.0e4, static_wob: 150e3 };
/// The step, as a fraction of the wave limit of the 1000-element mesh
/// (0.592 ms): dt = 0.148 ms. The imbalance goes as dt²: about 2e-4 of W_in
/// here with the shock sub, 3e-3 at Courant 1 (some 7 steps per contact
/// period), hence the finer step.
const COURANT: f64 = 0.25;
/// Excitation periods run (3.2 s; the first is the smooth start).
const PERIODS: f64 = 20.0;
/// The rock amplitude, in multiples of the lift-off onset.
const ABOVE_ONSET: f64 = 2.0;

#[derive(Debug, Clone, Copy)]
struct Case {
    bottom: Bottom,
    /// a0, m
    amplitude: f64,
    courant: f64,
    /// The bit's sub-steps per string step (`None`: the stepper's choice,
    /// sub-cycled below the shock sub where dt does not resolve the contact).
    substeps: Option<u32>,
}

impl Case {
    fn stepper(&self) -> (ExplicitStepper, u64) {
        let mesh = Mesh::new(&seed_feet_sections(), 1000).unwrap();
        let dt = self.courant * mesh.wave_time_step();
        // A one-period smooth start: no jump of the rock's velocity at t = 0.
        let rock = RockSurface { amplitude: self.amplitude, angular_frequency: OMEGA, ramp: TAU / OMEGA, offset: 0.0 };
        let steps = (PERIODS * TAU / OMEGA / dt).round() as u64;
        let stepper = ExplicitStepper::with_bit(&mesh, TOP, self.bottom, rock, dt, Some(LAW));
        (
            match self.substeps {
                Some(m) => stepper.with_bit_substeps(m),
                None => stepper,
            },
            steps,
        )
    }

    /// The same case on the implicit scheme, dt the same multiple of the wave limit.
    fn implicit_stepper(&self) -> (ImplicitStepper, u64) {
        let (explicit, steps) = self.stepper();
        let mesh = Mesh::new(&seed_feet_sections(), 1000).unwrap();
        let rock = RockSurface { amplitude: self.amplitude, angular_frequency: OMEGA, ramp: TAU / OMEGA, offset: 0.0 };
        let stepper = ImplicitStepper::with_bit(&mesh, TOP, self.bottom, rock, explicit.dt(), 0.9, Some(LAW));
        (stepper.expect("a factorisable system"), steps)
    }

    fn account(&self, mistake: Option<Mistake>) -> EnergyAccount {
        let (mut stepper, steps) = self.stepper();
        account(&mut stepper, LAW, steps, mistake)
    }
}

/// Smallest contact force seen, N.
struct MinimumForce(f64);

impl Observer for MinimumForce {
    fn observe(&mut self, view: &StateView<'_>) -> Result<(), ObserverError> {
        self.0 = self.0.min(view.bit.map_or(f64::INFINITY, |b| b.contact_force));
        Ok(())
    }
}

/// The rock amplitude at which the bit starts to lift off, m: from a run so
/// small that the bit stays on the rock, where the force swing is linear in
/// the amplitude (lift-off when it reaches WOB0).
fn onset_amplitude(bottom: Bottom) -> f64 {
    let probe = 1e-4;
    let (mut stepper, steps) = Case { bottom, amplitude: probe, courant: COURANT, substeps: None }.stepper();
    let mut minimum = MinimumForce(f64::INFINITY);
    run(&mut stepper, steps, &mut [Scheduled { every: 1, observer: &mut minimum }], None).expect("a stable run");
    assert!(minimum.0 > 0.0, "the probe run must stay in contact");
    probe * LAW.static_wob / (LAW.static_wob - minimum.0)
}

fn bouncing(bottom: Bottom) -> Case {
    Case { bottom, amplitude: ABOVE_ONSET * onset_amplitude(bottom), courant: COURANT, substeps: None }
}

fn assert_balanced(name: &str, case: Case) {
    let account = case.account(None);
    eprintln!("{name}: a0 = {:.3} mm, dt = {COURANT} × wave limit: {}", 1e3 * case.amplitude, account.summary());
    assert!(
        account.lift_offs >= 10 && account.flight_fraction() > 0.2,
        "{name}: a bouncing run needs many lift-offs and a good fraction in flight: {}",
        account.summary()
    );
    assert!(account.work.contact > 0.0 && account.work.shock_sub >= 0.0, "{name}: {}", account.summary());
    assert!(account.imbalance() <= TOLERANCE, "{name}: imbalance above {TOLERANCE:e}: {}", account.summary());
}

// ------------------------------------------------------------ the tests

#[test]
fn bouncing_run_with_a_shock_sub_balances_energy() {
    assert_balanced("shock sub", bouncing(SHOCK_SUB));
}

#[test]
fn bouncing_run_with_the_bit_on_the_collar_bottom_balances_energy() {
    assert_balanced("no shock sub", bouncing(Bottom::Rigid));
}

/// Each deliberate mistake breaks the bound the right accounting meets.
/// The implicit scheme's bouncing run (the contact solved through the
/// bit's influence column) balances the same way: with the shock sub and
/// without, at the same step; its own numerical damping (ρ∞ = 0.9) acts
/// only far above the resolved frequencies and shows as an imbalance below
/// the quadrature's (measured 1.3e-5 lumped). Below the shock sub the
/// step does not resolve the contact (Courant 0.25, 5 sub-steps), so the
/// bit is sub-cycled outside the system: 3.6e-4, inside the same bound.
#[test]
fn implicit_bouncing_runs_balance_energy() {
    for bottom in [SHOCK_SUB, Bottom::Rigid] {
        let case = bouncing(bottom);
        let (mut stepper, steps) = case.implicit_stepper();
        let account = account(&mut stepper, LAW, steps, None);
        eprintln!("implicit {bottom:?}: {}", account.summary());
        assert!(account.lift_offs >= 10 && account.flight_fraction() > 0.2, "{}", account.summary());
        assert!(account.imbalance() <= TOLERANCE, "implicit {bottom:?}: {}", account.summary());
    }
}

#[test]
fn a_wrong_account_breaks_the_balance() {
    for bottom in [SHOCK_SUB, Bottom::Rigid] {
        let case = bouncing(bottom);
        for mistake in [Mistake::NoContactDissipation, Mistake::QuadraticPotentialInFlight, Mistake::TotalForceInInput]
        {
            let wrong = case.account(Some(mistake));
            eprintln!("{bottom:?}, {mistake:?}: imbalance {:.2e}", wrong.imbalance());
            assert!(wrong.imbalance() > TOLERANCE, "{bottom:?}, {mistake:?} went unnoticed: {}", wrong.summary());
        }
    }
}

/// The imbalance is the account's O(dt²), not a fault of the stepper: four
/// times finer a step cuts it by 4² = 16 at second order; ≥ 8 (order ≥ 1.5)
/// is asked, as the bounces' timing moves a little with dt. This is the
/// unsplit scheme (`M = 1`); the sub-cycled one is below.
#[test]
fn imbalance_falls_at_second_order_with_the_step() {
    for bottom in [SHOCK_SUB, Bottom::Rigid] {
        let amplitude = bouncing(bottom).amplitude;
        let coarse = Case { bottom, amplitude, courant: 0.5, substeps: Some(1) }.account(None);
        let fine = Case { bottom, amplitude, courant: 0.125, substeps: Some(1) }.account(None);
        let ratio = coarse.imbalance() / fine.imbalance();
        eprintln!(
            "{bottom:?}: imbalance {:.3e} at Courant 0.5, {:.3e} at 0.125: ratio {ratio:.1}",
            coarse.imbalance(),
            fine.imbalance()
        );
        assert!(ratio >= 8.0, "{bottom:?}: ratio {ratio}: {} / {}", coarse.summary(), fine.summary());
    }
}

/// The sub-cycled bit (below the shock sub, at the production Courant
/// number 1: 9 sub-steps, each a 20th of the 1.41 ms contact step) balances
/// the continuous account better than the unsplit step at the same dt. At
/// Courant 1 the account itself is the limit — its trapezoid rule on the
/// string's levels sees some 7 levels a contact period (the unsplit scheme:
/// 3e-3 of W_in, see `LAW`'s note), so the bound there is 2e-3, not 1e-3;
/// at Courant 0.25 ([`bouncing`], 2 sub-steps) the 1e-3 of the other tests
/// holds. The split couples string and bit at the string's levels, an O(dt)
/// exchange at impacts (measured 1.9e-4 at Courant 0.5, 8.7e-5 at 0.125),
/// so finer steps stay inside 3e-4.
#[test]
fn subcycled_bit_balances_energy() {
    let case = Case { courant: 1.0, ..bouncing(SHOCK_SUB) };
    let (stepper, _) = case.stepper();
    assert!(stepper.bit_substeps() > 1, "the contact is unresolved at Courant 1: sub-cycled");
    let account = case.account(None);
    let unsplit = Case { substeps: Some(1), ..case }.account(None);
    eprintln!("sub-cycled, Courant 1, {} sub-steps: {}", stepper.bit_substeps(), account.summary());
    eprintln!("unsplit, Courant 1: {}", unsplit.summary());
    assert!(account.lift_offs >= 10 && account.flight_fraction() > 0.2, "{}", account.summary());
    assert!(account.imbalance() <= 2e-3 && account.imbalance() < unsplit.imbalance(), "{}", account.summary());
    for courant in [0.5, 0.125] {
        let finer = Case { courant, ..case }.account(None);
        eprintln!("sub-cycled, Courant {courant}: imbalance {:.2e}", finer.imbalance());
        assert!(finer.imbalance() <= 3e-4, "Courant {courant}: {}", finer.summary());
    }
}

/// A bit lumped with the collar bottom, sub-cycled with the string's last
/// elements (no shock sub, issue 11): within the 1e-3 of W_in of the other
/// tests at Courant 1 and 0.5, and below the unsplit step's imbalance at
/// Courant 1 (measured 3.3e-4 against 6.0e-4; 4.0e-5 at Courant 0.5): the
/// region's interface, interpolated across the string's step, exchanges
/// energy at O(dt) like the split bit's, far inside the bound.
#[test]
fn subcycled_lumped_bit_balances_energy() {
    let case = Case { courant: 1.0, ..bouncing(Bottom::Rigid) };
    let (stepper, _) = case.stepper();
    assert!(stepper.bit_substeps() > 1, "the lumped contact is unresolved at Courant 1: sub-cycled");
    let account = case.account(None);
    let unsplit = Case { substeps: Some(1), ..case }.account(None);
    eprintln!("lumped sub-cycled, Courant 1, {} sub-steps: {}", stepper.bit_substeps(), account.summary());
    eprintln!("lumped unsplit, Courant 1: {}", unsplit.summary());
    assert!(account.lift_offs >= 10 && account.flight_fraction() > 0.2, "{}", account.summary());
    assert!(account.imbalance() <= TOLERANCE && account.imbalance() < unsplit.imbalance(), "{}", account.summary());
    let finer = Case { courant: 0.5, ..case }.account(None);
    eprintln!("lumped sub-cycled, Courant 0.5: imbalance {:.2e}", finer.imbalance());
    assert!(finer.imbalance() <= TOLERANCE, "Courant 0.5: {}", finer.summary());
}

/// The explicit scheme's own discrete energy between levels n and n+1
/// (`lower`, `upper`: nodal displacements and the bit's), J: kinetic at the
/// half-step velocities, element strain `½ k Δuⁿ Δuⁿ⁺¹`, boundary springs
/// `¼ k (xⁿ² + xⁿ⁺¹²)` (rig; shock sub on u_L − u_b).
fn discrete_energy(view: &StateView<'_>, law: &BitContact, lower: (&[f64], f64), upper: (&[f64], f64)) -> f64 {
    // The library's parts (what `/energy` stores), the shock sub's far end the bit body.
    energy_parts(view, lower, upper, law.mass).total()
}

/// The explicit scheme's exact balance: `E_d(n+½) − E_d(−½) =
/// Σ dt [−(Fⁿ − WOB0) u̇_bⁿ − dissipationⁿ]`, the rectangle sum of the same
/// level powers (the scheme's equations times `(uⁿ⁺¹ − uⁿ⁻¹)/2`).
#[derive(Default)]
struct DiscreteAccount {
    initial: Option<f64>,
    work: f64,
    /// Σ dt |each term|, J: the scale of rounding.
    magnitude: f64,
    worst_residual: f64,
}

impl Observer for DiscreteAccount {
    fn observe(&mut self, view: &StateView<'_>) -> Result<(), ObserverError> {
        let Rates::CentralDifferences { u_prev, u_next } = view.rates else { panic!("explicit levels") };
        let bit = view.bit.expect("a unilateral bit");
        let dt = view.dt;
        // The bit's levels n±1 from its central differences.
        let curvature = 0.5 * dt * dt * bit.acceleration;
        let (bit_prev, bit_next) =
            (bit.displacement - dt * bit.velocity + curvature, bit.displacement + dt * bit.velocity + curvature);
        if self.initial.is_none() {
            self.initial = Some(discrete_energy(view, &LAW, (u_prev, bit_prev), (view.u, bit.displacement)));
        }
        let p = powers(view, &LAW);
        let delivered = -(bit.contact_force - LAW.static_wob) * bit.velocity;
        let dissipated = p.string + p.rig + p.shock_sub;
        self.work += dt * (delivered - dissipated);
        self.magnitude += dt * (delivered.abs() + dissipated);
        let now = discrete_energy(view, &LAW, (view.u, bit.displacement), (u_next, bit_next));
        self.worst_residual = self.worst_residual.max((self.work - (now - self.initial.unwrap_or(0.0))).abs());
        Ok(())
    }
}

/// The stepper is exact to its own scheme through every lift-off and
/// landing, at the production Courant number 1: whatever the continuous
/// account misses is quadrature. Rounding over ~5000 steps stays far
/// below 1e-10 of the energy that flowed.
#[test]
fn explicit_scheme_balances_its_discrete_energy_to_rounding() {
    for bottom in [SHOCK_SUB, Bottom::Rigid] {
        // The unsplit scheme (M = 1): the sub-cycled bit's split is not this balance.
        let case = Case { courant: 1.0, substeps: Some(1), ..bouncing(bottom) };
        let (mut stepper, steps) = case.stepper();
        let mut discrete = DiscreteAccount::default();
        run(&mut stepper, steps, &mut [Scheduled { every: 1, observer: &mut discrete }], None).expect("stable");
        let relative = discrete.worst_residual / discrete.magnitude;
        eprintln!("{bottom:?}: discrete imbalance {relative:.2e} of {:.3e} J", discrete.magnitude);
        assert!(relative < 1e-10, "{bottom:?}: discrete imbalance {relative:e}");
    }
}

/// The bonded account of `/energy` ([`DiscreteEnergy`]): with a shock sub and
/// on a rigid bottom, damped, through the smooth start and on to the steady
/// state, the scheme's energy balances its dissipation and the rock's work
/// to rounding: ≤ 1e-9 of the work put in (the bound; rounding over
/// some 10⁴ steps of sums over 10³ nodes is ~1e-12 of the energies). A wrong
/// account fails it: leaving out the string's dashpots leaves their share,
/// about a tenth of the work.
#[test]
fn bonded_account_closes_to_rounding() {
    for bottom in [SHOCK_SUB, Bottom::Rigid] {
        let mesh = Mesh::new(&seed_feet_sections(), 1000).unwrap();
        let dt = mesh.wave_time_step();
        let rock = RockSurface { amplitude: 0.0254, angular_frequency: OMEGA, ramp: TAU / OMEGA, offset: 0.0 };
        let mut stepper = ExplicitStepper::new(&mesh, TOP, bottom, rock, dt);
        struct Feed(DiscreteEnergy, f64);
        impl Observer for Feed {
            fn observe(&mut self, view: &StateView<'_>) -> Result<(), ObserverError> {
                self.0.observe(view)?;
                self.1 = self.1.max(self.0.budget().residual.abs());
                Ok(())
            }
        }
        let mut feed = Feed(DiscreteEnergy::new(rock), 0.0);
        let steps = (10.0 * TAU / OMEGA / dt).round() as u64;
        run(&mut stepper, steps, &mut [Scheduled { every: 1, observer: &mut feed }], None).expect("stable");
        let budget = feed.0.budget();
        let work = budget.excitation_work;
        eprintln!("{bottom:?}: {budget:?}, worst residual {:.2e} of the work", feed.1 / work);
        assert!(work > 0.0 && budget.dissipated_string > 0.05 * work, "{budget:?}");
        assert!(feed.1 <= 1e-9 * work, "{bottom:?}: worst residual {:.3e} J of {work:.3e} J", feed.1);
        let forgetting = budget.residual - budget.dissipated_string;
        assert!(forgetting.abs() > 1e-3 * work, "the string's dashpots matter: {forgetting:e}");
    }
}

// ------------------------------------------------- the `/energy` account

/// A run's [`DiscreteEnergy`] (`/energy`) and the largest |residual| and
/// |residual − interface error| at any level.
struct Budget {
    energy: DiscreteEnergy,
    worst: f64,
    worst_beyond_interface: f64,
}

impl Observer for Budget {
    fn observe(&mut self, view: &StateView<'_>) -> Result<(), ObserverError> {
        self.energy.observe(view)?;
        let b = self.energy.budget();
        self.worst = self.worst.max(b.residual.abs());
        self.worst_beyond_interface = self.worst_beyond_interface.max((b.residual - b.interface_error).abs());
        Ok(())
    }
}

/// `case`'s explicit run through the `/energy` account, and the continuous
/// account beside it (the independent check of the split into contact,
/// dissipation and the rock's work).
fn budget(case: Case) -> (Budget, EnergyAccount, u32) {
    let (stepper, steps) = case.stepper();
    let mut stepper = stepper.with_energy_account();
    let substeps = stepper.bit_substeps();
    let rock = RockSurface { amplitude: case.amplitude, angular_frequency: OMEGA, ramp: TAU / OMEGA, offset: 0.0 };
    let mut feed =
        Budget { energy: DiscreteEnergy::new(rock).with_contact(Some(LAW)), worst: 0.0, worst_beyond_interface: 0.0 };
    let mut continuous = EnergyAccount::new(LAW, None);
    run(
        &mut stepper,
        steps,
        &mut [Scheduled { every: 1, observer: &mut feed }, Scheduled { every: 1, observer: &mut continuous }],
        None,
    )
    .expect("a stable run");
    (feed, continuous, substeps)
}

/// The unsplit bouncing run's `/energy` (both bottoms, M = 1): the residual
/// is the contact's midpoint error at the steps across the lift-off
/// penetration, so |residual| stays within their bound Σ k_r Δδ²/16 (plus
/// rounding, 1e-10 of the work: ~10⁴ steps of sums over 10³ nodes), and
/// that bound falls at second order: from Courant 1 to 0.25 by ≥ 8 (16 at
/// exactly second order; the bounces' timing moves a little with dt). The
/// split has teeth: the contact's loss is far above the bound, so an
/// account without it fails, and the contact loss and the rock's work
/// agree with the continuous account's where both resolve the contact
/// (Courant 0.25: 5 %; the rock's work 1 % at every step).
#[test]
fn unsplit_bouncing_account_closes_to_the_contact_midpoint_error() {
    for bottom in [SHOCK_SUB, Bottom::Rigid] {
        let amplitude = bouncing(bottom).amplitude;
        let mut bounds = vec![];
        for courant in [1.0, 0.5, 0.25] {
            let (feed, continuous, substeps) = budget(Case { bottom, amplitude, courant, substeps: Some(1) });
            assert_eq!(substeps, 1);
            let b = feed.energy.budget();
            let work = b.excitation_work;
            eprintln!(
                "{bottom:?}, Courant {courant}: W_in {work:.4e} J, residual {:.2e} W_in (worst {:.2e}), bound {:.2e} W_in, \
                 contact loss {:.4e} J (continuous {:.4e}), W_in continuous {:.4e} J",
                b.residual / work,
                feed.worst / work,
                b.kink_bound / work,
                b.dissipated_contact,
                continuous.work.contact,
                continuous.work.input
            );
            assert!(continuous.lift_offs >= 10, "{bottom:?}: a bouncing run: {}", continuous.summary());
            assert!(feed.worst <= b.kink_bound + 1e-10 * work, "{bottom:?}, Courant {courant}: {b:?}");
            // Without the contact's loss the residual would leave the bound.
            assert!(b.dissipated_contact > feed.worst + b.kink_bound, "{bottom:?}: the contact's loss matters: {b:?}");
            if courant == 0.25 {
                // Resolved (some 30 steps a contact period): the two accounts agree.
                assert!((b.dissipated_contact / continuous.work.contact - 1.0).abs() < 0.05, "{bottom:?}: {b:?}");
            }
            assert!((work / continuous.work.input - 1.0).abs() < 0.01, "{bottom:?}: {b:?}");
            bounds.push(b.kink_bound / work);
        }
        assert!(bounds[0] / bounds[2] >= 8.0, "{bottom:?}: the bound at Courant 1, 0.5, 0.25: {bounds:?}");
    }
}

/// The sub-cycled bit below the shock sub (Courant 1, 0.5, 0.25: 9, 5, 3
/// sub-steps), its energy at its own sub-steps: the residual is exactly the
/// split's interface error (the shock sub's work on the string as the
/// string sees it, from the bit at its level, less the same as the bit's
/// sub-steps see it) and the sub-steps' midpoint errors: |residual −
/// interface error| within their bound plus rounding. The interface error
/// is what the split scheme loses at impacts: it falls with the string's
/// step, by ≥ 4 from Courant 1 to 0.25 (measured 3.8e-5, 1.2e-5, 2.8e-6
/// of W_in: about second order; 4 asks for first). The midpoint part goes
/// with the sub-step h = dt/M, which the sub-step count keeps near a
/// twentieth of the contact step at every dt (measured 7e-5, 6e-5, 4e-5),
/// so the whole residual stays within 3e-4 of W_in (the continuous
/// account's bound at finer steps, `subcycled_bit_balances_energy`;
/// measured 1.4e-4 at worst).
#[test]
fn subcycled_bouncing_account_closes_to_the_split_interface_error() {
    let amplitude = bouncing(SHOCK_SUB).amplitude;
    let mut residuals = vec![];
    for courant in [1.0, 0.5, 0.25] {
        let (feed, continuous, substeps) = budget(Case { bottom: SHOCK_SUB, amplitude, courant, substeps: None });
        assert!(substeps > 1, "Courant {courant}: sub-cycled");
        let b = feed.energy.budget();
        let work = b.excitation_work;
        eprintln!(
            "sub-cycled, Courant {courant}, {substeps} sub-steps: W_in {work:.4e} J, residual {:.2e} W_in (worst {:.2e}), \
             interface error {:.2e} W_in, beyond it {:.2e} W_in, bound {:.2e} W_in, contact loss {:.4e} J (continuous {:.4e})",
            b.residual / work,
            feed.worst / work,
            b.interface_error / work,
            feed.worst_beyond_interface / work,
            b.kink_bound / work,
            b.dissipated_contact,
            continuous.work.contact
        );
        assert!(continuous.lift_offs >= 10, "a bouncing run: {}", continuous.summary());
        assert!(feed.worst_beyond_interface <= b.kink_bound + 1e-10 * work, "Courant {courant}: {b:?}");
        // The continuous account's own quadrature error (its worst imbalance) on top of 5 %.
        let tolerance = 0.05 * continuous.work.contact + continuous.worst_residual;
        assert!((b.dissipated_contact - continuous.work.contact).abs() < tolerance, "{b:?}");
        assert!(feed.worst <= 3e-4 * work, "Courant {courant}: {b:?}");
        residuals.push(b.interface_error.abs() / work);
    }
    assert!(residuals[0] / residuals[2] >= 4.0, "interface error at Courant 1, 0.5, 0.25: {residuals:?}");
}

/// The bit lumped with the collar bottom, sub-cycled with the string's end
/// region (Courant 1 and 0.5), through `/energy`: the region's nodes at
/// their own sub-steps, the string above at its levels, so the residual is
/// the split's interface error (the last element's work on the interface
/// as the string sees it, less the same as the region's sub-steps see it)
/// and the sub-steps' midpoint errors: |residual − interface error| within
/// their bound plus rounding (1e-10 of the work, as the unsplit account).
/// The split has teeth: the interface error is far above rounding, and
/// the contact's loss above both; the contact loss and the rock's work
/// agree with the continuous account's (its own quadrature error on top of
/// 5 %, as the shock sub's split). The whole residual stays within the
/// continuous account's 1e-3 of the work, and the interface error falls
/// with the string's step, by ≥ 4 from Courant 1 to 0.5 (measured 1.5e-4
/// and 2.1e-5 of W_in; 2 would be first order).
#[test]
fn subcycled_lumped_bouncing_account_closes_to_the_split_interface_error() {
    let amplitude = bouncing(Bottom::Rigid).amplitude;
    let mut errors = vec![];
    for courant in [1.0, 0.5] {
        let (feed, continuous, substeps) = budget(Case { bottom: Bottom::Rigid, amplitude, courant, substeps: None });
        assert!(substeps > 1, "Courant {courant}: sub-cycled with the end region");
        let b = feed.energy.budget();
        let work = b.excitation_work;
        eprintln!(
            "lumped sub-cycled, Courant {courant}, {substeps} sub-steps: W_in {work:.4e} J, residual {:.2e} W_in \
             (worst {:.2e}), interface error {:.2e} W_in, beyond it {:.2e} W_in, bound {:.2e} W_in, \
             contact loss {:.4e} J (continuous {:.4e}), W_in continuous {:.4e} J",
            b.residual / work,
            feed.worst / work,
            b.interface_error / work,
            feed.worst_beyond_interface / work,
            b.kink_bound / work,
            b.dissipated_contact,
            continuous.work.contact,
            continuous.work.input
        );
        assert!(continuous.lift_offs >= 10, "a bouncing run: {}", continuous.summary());
        assert!(feed.worst_beyond_interface <= b.kink_bound + 1e-10 * work, "Courant {courant}: {b:?}");
        assert!(b.interface_error.abs() > 1e-8 * work, "the split's exchange is not rounding: {b:?}");
        assert!(b.dissipated_contact > feed.worst + b.kink_bound, "the contact's loss matters: {b:?}");
        let tolerance = 0.05 * continuous.work.contact + continuous.worst_residual;
        assert!((b.dissipated_contact - continuous.work.contact).abs() < tolerance, "{b:?}");
        assert!((work / continuous.work.input - 1.0).abs() < 0.01, "{b:?}");
        assert!(feed.worst <= TOLERANCE * work, "Courant {courant}: {b:?}");
        errors.push(b.interface_error.abs() / work);
    }
    assert!(errors[0] / errors[1] >= 4.0, "interface error at Courant 1, 0.5: {errors:?}");
}

/// `case` on the implicit scheme at `rho` through `/energy`
/// ([`DiscreteEnergy::implicit`]); the bit must be in the system.
fn implicit_budget(case: Case, rho: f64) -> (Budget, EnergyAccount) {
    let (explicit, steps) = case.stepper();
    let mesh = Mesh::new(&seed_feet_sections(), 1000).unwrap();
    let rock = RockSurface { amplitude: case.amplitude, angular_frequency: OMEGA, ramp: TAU / OMEGA, offset: 0.0 };
    let mut stepper =
        ImplicitStepper::with_bit(&mesh, TOP, case.bottom, rock, explicit.dt(), rho, Some(LAW)).expect("factorisable");
    assert_eq!(stepper.bit_substeps(), 1, "the bit in the implicit system");
    let energy = DiscreteEnergy::new(rock).with_contact(Some(LAW)).implicit(stepper.parameters());
    let mut feed = Budget { energy, worst: 0.0, worst_beyond_interface: 0.0 };
    let mut continuous = EnergyAccount::new(LAW, None);
    run(
        &mut stepper,
        steps,
        &mut [Scheduled { every: 1, observer: &mut feed }, Scheduled { every: 1, observer: &mut continuous }],
        None,
    )
    .expect("a stable run");
    (feed, continuous)
}

/// The implicit scheme's unilateral bit in its system (lumped with the
/// collar bottom, and below the shock sub at a step that resolves the
/// contact, Courant 0.1: no sub-cycling), through `/energy`: at ρ∞ = 1
/// (the trapezoidal rule) the contact's work at `n+1−αf` splits into the
/// rock's, the potential's change, the contact's loss and the trapezoid's
/// error across the lift-off kink, so |residual| stays within that bound
/// Σ k_r Δδ²/8 plus rounding (1e-10 of the work). The contact's loss is far
/// above the bound (an account without it fails), and the loss and the
/// rock's work agree with the continuous account's (5 %, 1 %). At ρ∞ = 0.9
/// the residual is the scheme's algorithmic dissipation: above the bound,
/// and small against the work (≤ 1e-3).
#[test]
fn implicit_bouncing_account_closes_to_the_contact_trapezoid_error() {
    for (bottom, courant) in [(Bottom::Rigid, COURANT), (SHOCK_SUB, 0.1)] {
        let case = Case { courant, ..bouncing(bottom) };
        for rho in [1.0, 0.9] {
            let (feed, continuous) = implicit_budget(case, rho);
            let b = feed.energy.budget();
            let work = b.excitation_work;
            eprintln!(
                "implicit {bottom:?}, Courant {courant}, ρ∞ = {rho}: W_in {work:.4e} J, residual {:.2e} W_in \
                 (worst {:.2e}), bound {:.2e} W_in, contact loss {:.4e} J (continuous {:.4e}), W_in continuous {:.4e} J",
                b.residual / work,
                feed.worst / work,
                b.kink_bound / work,
                b.dissipated_contact,
                continuous.work.contact,
                continuous.work.input
            );
            assert!(continuous.lift_offs >= 10, "{bottom:?}: a bouncing run: {}", continuous.summary());
            assert!((work / continuous.work.input - 1.0).abs() < 0.01, "{bottom:?}: {b:?}");
            let tolerance = 0.05 * continuous.work.contact + continuous.worst_residual;
            assert!((b.dissipated_contact - continuous.work.contact).abs() < tolerance, "{bottom:?}: {b:?}");
            if rho == 1.0 {
                assert!(feed.worst <= b.kink_bound + 1e-10 * work, "{bottom:?}: {b:?}");
                assert!(b.dissipated_contact > feed.worst + b.kink_bound, "{bottom:?}: the loss matters: {b:?}");
            } else {
                assert!(feed.worst > b.kink_bound && feed.worst <= TOLERANCE * work, "{bottom:?}: {b:?}");
            }
        }
    }
}
