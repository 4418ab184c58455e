//! The schemes' own energy accounts. Explicit: the discrete energy between
//! levels n and n+1 that its equations balance exactly, and the work and
//! dissipation of each boundary, so the residual is rounding.
//!
//! Each node's equation of the scheme (crate docs of [`crate::explicit`]),
//! times `(uⁿ⁺¹ − uⁿ⁻¹)/2`, summed over the nodes, telescopes into
//! `E(n+½) − E(n−½) + dt·D(n) = W(n)`: the kinetic energy at the half-step
//! velocities, the element strain `½ k Δuⁿ Δuⁿ⁺¹` and the boundary springs
//! averaged over n±1, `¼ k (xⁿ² + xⁿ⁺¹²)`, are [`EnergyParts`];
//! `D` the dashpots at the centred velocities; `W` what the rock puts in
//! (the bonded bottom; a scheduled pressure gradient's nodal load adds
//! `Σ fᵢ (uᵢⁿ⁺¹ − uᵢⁿ⁻¹)/2`). A unilateral bit ([`unilateral`]): the
//! contact potential, its loss and the rock's work, the sub-cycled bit at
//! its own sub-steps; the residual is the contact's midpoint error at
//! landings and lift-offs (and a sub-cycled bit's interface error).
//!
//! A moving block (a `[schedule]` block velocity) works
//! on the string through the rig spring and dashpot, exactly as the
//! shock sub passes the rock's work: node 0 feels `−k (ū₀ − z̄) − c_r (u̇₀ − ż)`
//! with `z̄ = (zⁿ⁺¹ + zⁿ⁻¹)/2`, so the rig spring stores `¼ k ((u₀ − z)ⁿ² +
//! (u₀ − z)ⁿ⁺¹²)`, its dashpot takes `c_r (u̇₀ − ż)²` and the block puts in
//! `−k (ū₀ − z̄) (zⁿ⁺¹ − zⁿ⁻¹)/2 − c_r (u̇₀ − ż) ż dt`. A schedule's RPM and
//! amplitude move the rock as the stepper's [`Operation`] does. Implicit
//! (generalized-α): the energy at the levels, see [`implicit`](self::implicit).

use crate::boundary::{BitContact, Bottom, RockSurface};
use crate::operation::{FluidFlowLoad, Operation};
use crate::state::{Rates, StateView};

mod end_region;
mod implicit;
mod unilateral;
use bitbounce_state::{Persist, StateError, StateVisitor, VisitorExt};
pub(crate) use end_region::RegionEnergy;
pub use implicit::Level;

/// The scheme's discrete energy between two levels, J.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyParts {
    /// `½ Σ m ((uⁿ⁺¹ − uⁿ)/dt)²`: nodes, the rig mass on node 0, a bit body.
    pub kinetic: f64,
    /// `½ Σ k_e Δuⁿ Δuⁿ⁺¹`, the elements.
    pub strain: f64,
    /// `¼ k (x₀ⁿ² + x₀ⁿ⁺¹²)`, the cable/derrick spring, `x₀ = u₀ − z` its
    /// stretch from the block (`u₀` with the block at rest; [`DiscreteEnergy`]
    /// sets it with the block).
    pub rig_spring: f64,
    /// `¼ K (xⁿ² + xⁿ⁺¹²)`, x the shock sub's stretch (to the rock or the bit).
    pub shock_sub: f64,
}

impl EnergyParts {
    /// The sum, J.
    pub fn total(&self) -> f64 {
        self.kinetic + self.strain + self.rig_spring + self.shock_sub
    }
}

/// [`EnergyParts`] between the levels `lower` and `upper` (nodal
/// displacements, m; the far end of the shock sub, m: the rock when
/// bonded, the bit body when not; the bit body's mass, kg, 0 when bonded).
pub fn energy_parts(view: &StateView<'_>, lower: (&[f64], f64), upper: (&[f64], f64), bit_mass: f64) -> EnergyParts {
    parts_upto(view, lower, upper, bit_mass, view.u.len())
}

/// [`energy_parts`] of the string's first `nodes` nodes and the elements
/// between them (the rest sub-cycled: [`end_region`]).
fn parts_upto(
    view: &StateView<'_>,
    lower: (&[f64], f64),
    upper: (&[f64], f64),
    bit_mass: f64,
    nodes: usize,
) -> EnergyParts {
    let ((l, end_l), (h, end_h)) = (lower, upper);
    let (dt, last) = (view.dt, view.collar_bottom());
    let v = |i: usize| (h[i] - l[i]) / dt;
    let kinetic_nodes: f64 = (0..nodes).map(|i| 0.5 * view.node_mass[i] * v(i).powi(2)).sum();
    let kinetic = kinetic_nodes + 0.5 * view.top.mass * v(0).powi(2) + 0.5 * bit_mass * ((end_h - end_l) / dt).powi(2);
    let strain = view.element_stiffness[..nodes - 1]
        .iter()
        .enumerate()
        .map(|(e, k)| 0.5 * k * (h[e + 1] - h[e]) * (l[e + 1] - l[e]))
        .sum();
    let shock_sub = match view.bottom {
        Bottom::ShockSub { stiffness, .. } => {
            0.25 * stiffness * ((h[last] - end_h).powi(2) + (l[last] - end_l).powi(2))
        }
        Bottom::Rigid => 0.0,
    };
    EnergyParts { kinetic, strain, rig_spring: 0.25 * view.top.stiffness * (h[0] * h[0] + l[0] * l[0]), shock_sub }
}

/// The energy budget at one level, J: the parts at n+½, what was dissipated
/// and put in from the start, and `E − E₀ + D − W`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyBudget {
    pub parts: EnergyParts,
    /// The bit's contact (unilateral runs; 0 here).
    pub contact: f64,
    pub dissipated_string: f64,
    pub dissipated_rig: f64,
    pub dissipated_shock_sub: f64,
    pub dissipated_contact: f64,
    /// The rock's work on the string, J.
    pub excitation_work: f64,
    /// `E(n+½) − E(−½) + D − W`, J: rounding when the account is the scheme's.
    pub residual: f64,
    /// A sub-cycled bit (unilateral, below a shock sub): the split's
    /// interface error, the shock sub's work on the string as the string
    /// sees it (from the bit at its level n) less the same work as the
    /// bit's sub-steps see it, J. The residual is this, plus the contact's
    /// midpoint error (within [`Self::kink_bound`]), plus rounding.
    pub interface_error: f64,
    /// Unilateral runs: Σ k_r (δ⁺ − δ⁻)²/16 over the (sub-)steps whose
    /// penetrations δ⁻, δ⁺ straddle the lift-off one δ* = −WOB0/k_r, J:
    /// the bound on the contact's midpoint error (see [`contact_terms`]).
    pub kink_bound: f64,
}

impl EnergyBudget {
    /// Names (the `/energy/<name>` datasets) in [`Self::values`] order.
    pub const NAMES: [&'static str; 11] = [
        "kinetic",
        "strain",
        "rig_spring",
        "shock_sub",
        "contact",
        "dissipated_string",
        "dissipated_rig",
        "dissipated_shock_sub",
        "dissipated_contact",
        "excitation_work",
        "residual",
    ];

    pub fn values(&self) -> [f64; 11] {
        let p = &self.parts;
        [
            p.kinetic,
            p.strain,
            p.rig_spring,
            p.shock_sub,
            self.contact,
            self.dissipated_string,
            self.dissipated_rig,
            self.dissipated_shock_sub,
            self.dissipated_contact,
            self.excitation_work,
            self.residual,
        ]
    }
}

/// The contact potential about static equilibrium, `V(δ) = ∫₀^δ (F_el(x) −
/// WOB0) dx`, J, of the elastic law `F_el(δ) = max(0, WOB0 + k_r δ)` (N, δ
/// the penetration in m): `½ k_r δ²` while the rock spring is compressed,
/// beyond lift-off (`δ < δ* = −WOB0/k_r`) linear, `−WOB0 δ − WOB0²/(2 k_r)`,
/// since lifting the bit further works against WOB0 alone.
pub fn contact_potential(law: &BitContact, penetration: f64) -> f64 {
    let (w0, k) = (law.static_wob, law.rock_stiffness);
    if w0 + k * penetration >= 0.0 {
        0.5 * k * penetration * penetration
    } else {
        -w0 * penetration - 0.5 * w0 * w0 / k
    }
}

/// One (sub-)step's contact: the loss `D_c = (F − F_el(δ̄))(δ⁺ − δ⁻)/2`
/// (J; F the step's contact force, N, δ̄ = (δ⁻ + δ⁺)/2, m) and the bound on
/// the midpoint error `e = (F_el(δ̄) − WOB0)(δ⁺ − δ⁻)/2 − ½ (V(δ⁺) − V(δ⁻))`.
///
/// The step's contact work is `−(F − WOB0)(δ⁺ − δ⁻)/2 = −½ ΔV − D_c − e`
/// exactly. `F_el − WOB0` is `V′`, piecewise linear with one kink of slope
/// k_r at δ*: the midpoint rule integrates it exactly unless δ⁻ and δ⁺
/// straddle δ*, and across the kink errs by at most `k_r (δ⁺ − δ⁻)²/8`,
/// so `|e| ≤ k_r (δ⁺ − δ⁻)²/16` (landing e ≤ 0, lift-off e ≥ 0). Returns
/// `(D_c, bound)`, J.
pub fn contact_terms(law: &BitContact, force: f64, lower: f64, upper: f64) -> (f64, f64) {
    let (w0, k) = (law.static_wob, law.rock_stiffness);
    let (mean, travel) = (0.5 * (lower + upper), upper - lower);
    let elastic = (w0 + k * mean).max(0.0);
    // δ* = −WOB0/k_r without the division: the sign of WOB0 + k_r δ.
    let straddles = (w0 + k * lower) * (w0 + k * upper) < 0.0;
    ((force - elastic) * 0.5 * travel, if straddles { k * travel * travel / 16.0 } else { 0.0 })
}

/// Why a run has no discrete account (yet): what the account needs.
pub const ENERGY_SCOPE: &str = "the rig on the drawworks, no autodriller, and a bonded bit or a unilateral one (the implicit scheme's within its system, not sub-cycled outside it)";

/// The running account of a bonded explicit run, fed every level.
#[derive(Debug, Clone)]
pub struct DiscreteEnergy {
    rock: RockSurface,
    /// The schedule: the rock's RPM and amplitude, the block.
    operation: Operation,
    /// The implicit scheme's account ([`Self::implicit`]): level n−1, and
    /// the scheme's αf (the loads' weight of level n).
    previous: Option<Level>,
    alpha_f: f64,
    /// E(−½), J (set at the first level seen).
    initial: Option<f64>,
    budget: EnergyBudget,
    /// Unilateral runs: the contact law, and the rock at levels n−1 and n
    /// as the account's penetrations took them (the drilled offset of the
    /// step they were first seen in), m.
    contact: Option<BitContact>,
    rock_levels: Option<[f64; 2]>,
    /// A scheduled pressure gradient's nodal load (seed eq. 2), as the stepper applies it.
    fluid_flow: Option<FluidFlowLoad>,
}

impl DiscreteEnergy {
    /// The account of a run on `rock` (the stepper's, without a schedule:
    /// its levels n±1 are evaluated here exactly as the stepper does).
    pub fn new(rock: RockSurface) -> Self {
        DiscreteEnergy {
            rock,
            operation: Operation::default(),
            previous: None,
            alpha_f: 0.5,
            initial: None,
            budget: EnergyBudget::default(),
            contact: None,
            rock_levels: None,
            fluid_flow: None,
        }
    }

    /// The account of a run under a scheduled pressure gradient's nodal
    /// load (the stepper's own, [`FluidFlowLoad::from_model`]; either scheme).
    pub fn with_fluid_flow(mut self, load: Option<FluidFlowLoad>) -> Self {
        self.fluid_flow = load;
        self
    }

    /// The account of a unilateral run on `contact` (`None`: bonded).
    pub fn with_contact(mut self, contact: Option<BitContact>) -> Self {
        self.contact = contact;
        self
    }

    /// The account of a run under `operation` (the stepper's own, from the
    /// same model): the rock and the block as the stepper moves them.
    pub fn with_operation(mut self, operation: Operation) -> Self {
        self.operation = operation;
        self
    }

    /// The budget after the latest level.
    pub fn budget(&self) -> EnergyBudget {
        self.budget
    }

    /// The account of the implicit scheme's levels (see [`Level`]), its
    /// loads at `n+1−αf` as the scheme with `params` applies them.
    pub fn implicit(mut self, params: crate::GeneralizedAlpha) -> Self {
        self.previous = Some(Level::default());
        self.alpha_f = params.alpha_f;
        self
    }

    /// Adds level n: its dissipation and work over `dt`, the parts at n+½.
    /// Fails (naming what it needs) on levels it cannot account for.
    pub fn observe(&mut self, view: &StateView<'_>) -> Result<(), String> {
        let Rates::CentralDifferences { u_prev, u_next } = view.rates else {
            return self.observe_implicit(view);
        };
        // The autodriller's block has no closed form (and needs unilateral contact).
        if self.operation.top_prescribed() || self.operation.autodriller.is_some() {
            return Err(format!("the energy account needs {ENERGY_SCOPE}"));
        }
        if view.bit.is_some() {
            return self.observe_unilateral(view, u_prev, u_next);
        }
        let (dt, last) = (view.dt, view.collar_bottom());
        // The rock at n±1 as the stepper evaluates it ((n±1)·dt; −dt before the start).
        let rock_at = |step: i64| self.operation.rock(&self.rock, step as f64 * dt);
        let n = view.step as i64;
        let (s_prev, s_now, s_next) = (rock_at(n - 1), view.rock, rock_at(n + 1));
        let (end_prev, end_now, end_next) = (s_prev.displacement, s_now.displacement, s_next.displacement);
        let (rig_lower, rig_upper) = self.string_and_rig(view, u_prev, u_next, view.u.len());
        if self.initial.is_none() {
            let mut parts = energy_parts(view, (u_prev, end_prev), (view.u, end_now), 0.0);
            parts.rig_spring = rig_lower;
            self.initial = Some(parts.total());
        }
        let b = &mut self.budget;
        let v = |i: usize| (u_next[i] - u_prev[i]) / (2.0 * dt);
        match view.bottom {
            // The prescribed collar bottom: the rock's reaction on it, from
            // the node's own equation, `R = m ü + c u̇ + k (u_L − u_{L−1})`.
            Bottom::Rigid => {
                let a = (u_next[last] - 2.0 * view.u[last] + u_prev[last]) / (dt * dt);
                let spring =
                    if last > 0 { view.element_stiffness[last - 1] * (view.u[last] - view.u[last - 1]) } else { 0.0 };
                let reaction = view.node_mass[last] * a + view.node_damping[last] * v(last) + spring;
                b.excitation_work += reaction * 0.5 * (u_next[last] - u_prev[last]);
            }
            // `K (ū_L − s̄) + c_s (u̇_L − ṡⁿ)` on node L: its part along the
            // rock's move is the rock's work, the rest the spring's change
            // and the dashpot's loss.
            Bottom::ShockSub { stiffness, damping } => {
                let stretch = 0.5 * (u_next[last] + u_prev[last]) - 0.5 * (end_next + end_prev);
                let rate = v(last) - s_now.velocity;
                b.dissipated_shock_sub += dt * damping * rate * rate;
                b.excitation_work +=
                    -stiffness * stretch * 0.5 * (end_next - end_prev) - damping * rate * s_now.velocity * dt;
            }
        }
        b.parts = energy_parts(view, (view.u, end_now), (u_next, end_next), 0.0);
        b.parts.rig_spring = rig_upper;
        self.close();
        Ok(())
    }

    /// The residual `E − E₀ + D − W` of the budget as it stands.
    fn close(&mut self) {
        let b = &mut self.budget;
        let dissipated = b.dissipated_string + b.dissipated_rig + b.dissipated_shock_sub + b.dissipated_contact;
        b.residual = b.parts.total() + b.contact - self.initial.unwrap_or(0.0) + dissipated - b.excitation_work;
    }
}

impl DiscreteEnergy {
    /// Step n's string dashpots and eq. 2 load (on its first `nodes` nodes:
    /// the rest sub-cycled, [`end_region`]), rig dashpot and block work
    /// (added to the budget); returns the rig spring's pair energies `(n−1, n)`
    /// and `(n, n+1)`, J (its far end on the block, in the schedule's closed form).
    fn string_and_rig(&mut self, view: &StateView<'_>, u_prev: &[f64], u_next: &[f64], nodes: usize) -> (f64, f64) {
        let (dt, n) = (view.dt, view.step as i64);
        // The block at n±1 in the schedule's closed form, as the stepper takes it.
        let block_at = |step: i64| self.operation.scheduled_block(step as f64 * dt).position;
        let (z_prev, z_now, z_next) = (block_at(n - 1), view.operation.block.position, block_at(n + 1));
        let block_velocity = view.operation.block.velocity;
        let rig_spring = |lower: (f64, f64), upper: (f64, f64)| {
            0.25 * view.top.stiffness * ((lower.0 - lower.1).powi(2) + (upper.0 - upper.1).powi(2))
        };
        let b = &mut self.budget;
        let v = |i: usize| (u_next[i] - u_prev[i]) / (2.0 * dt);
        b.dissipated_string += dt * (0..nodes).map(|i| view.node_damping[i] * v(i).powi(2)).sum::<f64>();
        if let Some(load) = self.fluid_flow.as_ref().filter(|l| l.nodes() == view.u.len()) {
            // Seed eq. 2's load at tⁿ on every free node, `Σ fᵢ (uᵢⁿ⁺¹ − uᵢⁿ⁻¹)/2`: a
            // bonded rigid bottom's node rides the rock (its load is not applied).
            let gradient = load.gradient(view.time);
            let free = if view.bit.is_none() && view.bottom == Bottom::Rigid { view.u.len() - 1 } else { nodes };
            b.excitation_work +=
                (0..free).map(|i| load.force(i, gradient) * 0.5 * (u_next[i] - u_prev[i])).sum::<f64>();
        }
        // The rig spring and dashpot between node 0 and the block.
        let (rig_stretch, rig_rate) = (0.5 * (u_next[0] + u_prev[0]) - 0.5 * (z_next + z_prev), v(0) - block_velocity);
        b.dissipated_rig += dt * view.top.damping * rig_rate * rig_rate;
        b.excitation_work += -view.top.stiffness * rig_stretch * 0.5 * (z_next - z_prev)
            - view.top.damping * rig_rate * block_velocity * dt;
        (rig_spring((u_prev[0], z_prev), (view.u[0], z_now)), rig_spring((view.u[0], z_now), (u_next[0], z_next)))
    }
}

impl Persist for DiscreteEnergy {
    /// The initial energy and the running integrals.
    fn persist(&mut self, state: &mut dyn StateVisitor) -> Result<(), StateError> {
        let mut initial = [self.initial.unwrap_or(f64::NAN)];
        state.f64s("initial", &mut initial)?;
        self.initial = (!initial[0].is_nan()).then_some(initial[0]);
        let b = &mut self.budget;
        state.f64("dissipated_string", &mut b.dissipated_string)?;
        state.f64("dissipated_rig", &mut b.dissipated_rig)?;
        state.f64("dissipated_shock_sub", &mut b.dissipated_shock_sub)?;
        state.f64("excitation_work", &mut b.excitation_work)?;
        if self.contact.is_some() {
            state.f64("dissipated_contact", &mut b.dissipated_contact)?;
            state.f64("interface_error", &mut b.interface_error)?;
            state.f64("kink_bound", &mut b.kink_bound)?;
            // The unsplit account's rock at n−1 and n (NaN: not yet seen).
            let mut rock = self.rock_levels.unwrap_or([f64::NAN; 2]);
            state.f64s("rock_levels", &mut rock)?;
            self.rock_levels = (!rock[0].is_nan()).then_some(rock);
        }
        self.persist_implicit(state)?;
        Ok(())
    }
}
