//! Explicit central differences on the lumped-mass mesh, second order in
//! space and time:
//!
//! `m (uⁿ⁺¹ − 2uⁿ + uⁿ⁻¹)/dt² + c (uⁿ⁺¹ − uⁿ⁻¹)/(2dt) + K_e uⁿ + K_b (uⁿ⁺¹ + uⁿ⁻¹)/2 = fⁿ`
//!
//! The damping is centred in time. The element springs `K_e` are explicit,
//! so the step is wave-limited, `dt ≤ min dx/a`; at Courant number 1 a
//! uniform undamped string is advanced exactly (`uᵢⁿ⁺¹ = uᵢ₊₁ⁿ + uᵢ₋₁ⁿ − uᵢⁿ⁻¹`).
//! The boundary springs `K_b` (rig k on node 0, shock sub K on the collar
//! bottom) are averaged over `n±1` — implicit at their own node only, which
//! costs nothing (the system stays diagonal) and keeps any boundary spring
//! from lowering the stable step: the scheme is stable for Courant ≤ 1 with
//! any k, K and M ≥ 0. It conserves the discrete energy of
//! [`ExplicitStepper::discrete_energy`] exactly when undamped and unforced.
//!
//! Unilateral contact ([`BitContact`]): the bit is a body of its own below
//! the shock sub (or lumped with the collar-bottom node when there is none)
//! on the one-sided rock spring `F = max(0, WOB0 + k_r δ + c_r δ̇)`,
//! δ = u_bit − s. The dynamic equation is about static equilibrium, so the
//! bit feels `F − WOB0`. The shock sub and the contact are averaged over
//! `n±1` like the boundary springs: each step solves the collar-bottom node
//! and the bit together, a piecewise-linear scalar equation in the bit's new
//! position solved exactly (the contact branch first, flight when that
//! branch's force would be tensile), so k_r does not limit the step either.
//!
//! The operation ([`Operation`]): the rig spring's far end follows the
//! block, `k (z_dⁿ⁺¹ + z_dⁿ⁻¹)/2 + c_r ż_dⁿ` on node 0 (averaged like the
//! spring); a fixed or velocity top is a prescribed node, `u₀ⁿ⁺¹ = z_d(tⁿ⁺¹)`.

//!
//! Sub-cycling (below a shock sub): where the string's step does not
//! resolve the bit's own oscillation (`dt` above a tenth of
//! `2√(m_b/(k_r + K))`), the bit body advances with a step of its own,
//! `h = dt/M`, M sub-steps per string step chosen so that `2√(m_b/(k_r + K))`
//! spans at least [`SUBSTEPS_PER_CONTACT_STEP`] of them. Each sub-step is the
//! same averaged central-difference equation as the unsplit step: the shock
//! sub's K and c_s averaged over the sub-levels `j±1`, the collar bottom
//! interpolated linearly across the string's step, the rock's motion
//! between levels the cubic Hermite interpolant of s and ṡ, the contact
//! solved exactly ([`contact_step`]). The string sees the bit at its own
//! levels (the shock sub's force on the collar bottom from `uⁿ_bit`, `u̇ⁿ_bit`,
//! the collar node averaged over n±1 as before), so the string's step is
//! unchanged. The split is no longer the single exactly energy-balanced
//! step: its energy account closes to O(dt²) like the continuous one (the
//! energy-balance tests, 1e-3 of the input work); `M = 1`
//! ([`ExplicitStepper::with_bit_substeps`]) is exactly the coupled step.
//!
//! Sub-cycling a bit lumped with the collar bottom: its contact
//! oscillation is the collar-bottom node's on the last element and the
//! rock together (EA/dx ≈ 1.3e9 N/m in the feet collars, as stiff as the
//! rock), so the string's last [`END_REGION_ELEMENTS`] elements advance at
//! the sub-step `h = dt/M`, M the fewest for which
//! `2√((m_node + m_b)/(k_r + EA/dx))` spans [`SUBSTEPS_PER_CONTACT_STEP`]:
//! the same central differences at Courant 1/M, the region's first node
//! (the string's, from the region's level n) interpolated linearly across
//! the string's step, the contact solved exactly at each sub-step. The
//! interface is kept a few elements away from the contact: on the last
//! element itself (one node sub-cycled) the Courant-1 landings chatter
//! (+15 % bounces a second on the feet case); from two elements up they
//! do not (the measured table is in the closing note of issue 11).
//!
//! With `[torsion]` ([`ExplicitStepper::with_torsion`]) the stepper also
//! advances the torsional field ([`crate::torsion`]) at the same step, after
//! the axial one, with the same chain code ([`crate::chain`]); the WOB its
//! bit torque law sees is the axial field's at that level.
//!
//! With the RGD bit–rock law ([`ExplicitStepper::with_rgd`], after
//! `with_torsion`) the collar-bottom node is free and carries the bit: each
//! step computes both fields' updates without the bit's loads, then solves
//! the law with both bit nodes' new levels ([`crate::rgd`]): the WOB and TOB
//! of that solve drive both waves in the same step.

use crate::boundary::{
    persist_surface, shifted, BitContact, BitSubsteps, BitView, Bottom, DrilledSurface, Drilling, RockMotion,
    RockSurface, Top,
};
use crate::chain::{node_coefficients, ChainCoefficients};
use crate::energy::{contact_terms, RegionEnergy};
use crate::operation::{BlockMotion, FluidFlowLoad, Operation};
use crate::rgd::{NodeUpdate, RgdDrilling, RgdLaw};
use crate::run::Stepper;
use crate::state::{Rates, StateView};
use crate::subcycle::{subcycle_bit, RockCubic, SubcycleStart, SubcycledBody, SubstepEnergy};
use crate::torsion::{TorsionSetup, TorsionalField};
use bitbounce_mesh::{Mesh, TorsionalMesh};

/// rpm to rad/s.
pub(crate) const RPM_TO_RAD_PER_S: f64 = std::f64::consts::TAU / 60.0;
use bitbounce_state::{Persist, StateError, StateVisitor, VisitorExt};

/// The explicit stepper: per-node update coefficients and three time levels.
#[derive(Debug, Clone)]
pub struct ExplicitStepper {
    dt: f64,
    step: u64,
    top: Top,
    bottom: Bottom,
    rock: RockSurface,
    /// `uⁿ⁺¹ᵢ = a uⁿᵢ + l uⁿᵢ₋₁ + r uⁿᵢ₊₁ − d uⁿ⁻¹ᵢ (+ f)` for every free node.
    chain: ChainCoefficients,
    /// Shock sub: scale of the bottom node's forcing by the rock.
    bottom_force_scale: f64,
    /// Rock surface (s, ṡ, s̈) at levels n−1, n, n+1: one evaluation per step.
    rock_prev: RockMotion,
    rock_now: RockMotion,
    rock_next: RockMotion,
    u_prev: Vec<f64>,
    u: Vec<f64>,
    u_next: Vec<f64>,
    // Kept for forces and energy.
    node_mass: Vec<f64>,
    node_damping: Vec<f64>,
    element_stiffness: Vec<f64>,
    /// Unilateral contact: the bit body.
    bit: Option<BitBody>,
    /// A bit lumped with the collar bottom, sub-cycled: the string's last
    /// nodes at the bit's sub-step.
    end: Option<EndRegion>,
    /// The schedule, the top boundary and the autodriller.
    operation: Operation,
    /// Scale of node 0's forcing by the moving block (`1/denominator`).
    top_force_scale: f64,
    /// The drawworks block at levels n−1, n, n+1.
    block_prev: BlockMotion,
    block_now: BlockMotion,
    block_next: BlockMotion,
    /// The RPM applied at levels n and n+1 (for observers).
    rpm_now: f64,
    rpm_next: f64,
    /// A scheduled pressure gradient's nodal load and each node's
    /// `1/(m/dt² + c/(2dt) + K_b/2)`, the scale of a force in its update.
    fluid_flow: Option<(FluidFlowLoad, Vec<f64>)>,
    /// `[torsion]`: the torsional field, and the static WOB0 (N) its bit
    /// torque law sees with the axial field's dynamic WOB added.
    torsion: Option<(TorsionalField, f64)>,
    /// Whether a sub-cycled bit keeps its sub-steps' energy for observers.
    energy_account: bool,
    /// `bit.model = "rgd"`: the bit–rock law and the bit's history.
    rgd: Option<RgdDrilling>,
}

/// Sub-steps the bit body's own contact step `2√(m/(k_r + κ))` spans at
/// least when sub-cycled.
pub const SUBSTEPS_PER_CONTACT_STEP: f64 = 20.0;

/// Most sub-steps per string step. A bit whose contact step would need more
/// (`2√(m_b/(k_r + K))` below a third of dt: a bit body of grams on the
/// rock, quasi-static at the string's step) is not sub-cycled — the unsplit
/// step is stable at any k_r and such a bit's own oscillation carries no
/// momentum worth resolving — which keeps a sub-step's cost bounded (about
/// 5 ns each, against ~0.7 ns per string node).
pub const MAX_SUBSTEPS: u32 = 64;

/// Elements at the string's bottom end advanced at a lumped bit's sub-step.
pub const END_REGION_ELEMENTS: usize = 4;

/// The string's end next to a sub-cycled lumped bit: nodes `first..=last`
/// (local 0 the interface, interpolated; local K the collar bottom with the
/// bit), their update coefficients at the sub-step and their sub-levels.
#[derive(Debug, Clone)]
struct EndRegion {
    first: usize,
    coef_self: Vec<f64>,
    coef_left: Vec<f64>,
    coef_right: Vec<f64>,
    coef_prev: Vec<f64>,
    /// The bit node's `m/h² + c/(2h)`.
    bit_denominator: f64,
    /// Every node's `m/h² + c/(2h)`, its scaled eq. 2 load of the step, and
    /// the load itself (N, for the energy account).
    denominator: Vec<f64>,
    load: Vec<f64>,
    force: Vec<f64>,
    /// The region at `tⁿ − h`, and at `tⁿ⁺¹ − h` (the next step's).
    sub_prev: Vec<f64>,
    sub_before_next: Vec<f64>,
    /// Work levels of the sub-steps.
    y_prev: Vec<f64>,
    y: Vec<f64>,
    y_next: Vec<f64>,
}

/// The bit body of the unilateral contact: its contact law and three levels.
#[derive(Debug, Clone, Copy)]
struct BitBody {
    contact: BitContact,
    /// u_bit at n−1, n, n+1, m (the collar-bottom node's when lumped with it).
    prev: f64,
    now: f64,
    next: f64,
    /// Contact force at level n, N, and whether the bit touches the rock.
    force: f64,
    in_contact: bool,
    /// `[rop]`: the rock surface advanced by the drilled depth.
    surface: Option<DrilledSurface>,
    /// Sub-steps per string step (1: the bit moves with the string's step,
    /// solved with the collar-bottom node).
    substeps: u32,
    /// u_bit at the sub-levels next to level n, `tⁿ − h` and `tⁿ + h`, and at
    /// `tⁿ⁺¹ − h` (the next level's `sub_prev`), m.
    sub_prev: f64,
    sub_next: f64,
    sub_before_next: f64,
    /// Whether the last sub-level was in contact (for lift-off counts).
    sub_in_contact: bool,
    /// The bit's acceleration at level n, m/s² (from its own equation).
    acceleration: f64,
    /// What the sub-steps of `[tⁿ, tⁿ⁺¹)` saw.
    interval: BitSubsteps,
    /// Sub-cycled with `[rop]`: the drilled surface at n+1, advanced at
    /// every sub-step by its own contact force (the string's levels would
    /// sample the bit's fast oscillation and bias the drilled depth).
    surface_next: Option<DrilledSurface>,
    /// The energy account ([`ExplicitStepper::with_energy_account`]) of a
    /// sub-cycled bit: the rock at the sub-levels `tⁿ − h`, `tⁿ` as its
    /// penetrations took them (m), and the sub-steps' energy of `[tⁿ, tⁿ⁺¹)`.
    account_rock: [f64; 2],
    energy: SubstepEnergy,
}

impl ExplicitStepper {
    /// Starts from rest at static equilibrium, `u = 0`, at t = 0.
    pub fn new(mesh: &Mesh, top: Top, bottom: Bottom, rock: RockSurface, dt: f64) -> Self {
        Self::with_bit(mesh, top, bottom, rock, dt, None)
    }

    /// As [`Self::new`], with the bit on a unilateral contact when `bit` is
    /// given (at rest on the rock with the static WOB0).
    pub fn with_bit(
        mesh: &Mesh,
        top: Top,
        bottom: Bottom,
        rock: RockSurface,
        dt: f64,
        bit: Option<BitContact>,
    ) -> Self {
        let n = mesh.nodes();
        let last = n - 1;
        let inv_dt2 = 1.0 / (dt * dt);
        let half_inv_dt = 0.5 / dt;
        let mut stepper = ExplicitStepper {
            dt,
            step: 0,
            top,
            bottom,
            rock,
            chain: ChainCoefficients::zeros(n),
            bottom_force_scale: 0.0,
            rock_prev: RockMotion::of(&rock, -dt),
            rock_now: RockMotion::of(&rock, 0.0),
            rock_next: RockMotion::of(&rock, dt),
            u_prev: vec![0.0; n],
            u: vec![0.0; n],
            u_next: vec![0.0; n],
            node_mass: mesh.node_mass.clone(),
            node_damping: mesh.node_damping.clone(),
            element_stiffness: mesh.element_stiffness.clone(),
            end: None,
            bit: bit.map(|contact| BitBody {
                contact,
                prev: 0.0,
                now: 0.0,
                next: 0.0,
                force: contact.static_wob,
                in_contact: true,
                surface: None,
                substeps: 1,
                sub_prev: 0.0,
                sub_next: 0.0,
                sub_before_next: 0.0,
                sub_in_contact: true,
                acceleration: 0.0,
                interval: BitSubsteps::default(),
                surface_next: None,
                account_rock: [RockMotion::of(&rock, 0.0).displacement; 2],
                energy: SubstepEnergy::default(),
            }),
            operation: Operation::default(),
            top_force_scale: 0.0,
            block_prev: BlockMotion::default(),
            block_now: BlockMotion::default(),
            block_next: BlockMotion::default(),
            rpm_now: 0.0,
            rpm_next: 0.0,
            fluid_flow: None,
            torsion: None,
            energy_account: false,
            rgd: None,
        };
        let lumped_bit_mass = match (bottom, bit) {
            (Bottom::Rigid, Some(b)) => b.mass,
            _ => 0.0,
        };
        for i in 0..n {
            let k_left = if i > 0 { mesh.element_stiffness[i - 1] } else { 0.0 };
            let k_right = if i < last { mesh.element_stiffness[i] } else { 0.0 };
            let (mut mass, mut damping, mut spring) = (mesh.node_mass[i], mesh.node_damping[i], 0.0);
            if i == 0 {
                mass += top.mass;
                damping += top.damping;
                spring += top.stiffness;
            }
            if i == last {
                if let Bottom::ShockSub { stiffness, damping: c_s } = bottom {
                    damping += c_s;
                    spring += stiffness;
                }
                mass += lumped_bit_mass;
            }
            let node = node_coefficients((mass, damping, spring), (k_left, k_right), (inv_dt2, half_inv_dt));
            stepper.chain.set(i, node);
            if i == last {
                stepper.bottom_force_scale = 1.0 / node.denominator;
            }
            if i == 0 {
                stepper.top_force_scale = 1.0 / node.denominator;
            }
        }
        let body = stepper.subcycled_body();
        if let (Some(b), Some(body)) = (stepper.bit.as_mut(), body) {
            b.substeps = substeps_for(dt, body.mass, b.contact.rock_stiffness + body.spring);
        }
        if let (Bottom::Rigid, Some(b)) = (bottom, bit) {
            // The collar-bottom node with the bit on the last element and the rock.
            let k_last = if last > 0 { mesh.element_stiffness[last - 1] } else { 0.0 };
            let substeps = substeps_for(dt, mesh.node_mass[last] + b.mass, b.rock_stiffness + k_last);
            stepper.set_end_region(substeps);
        }
        if bottom == Bottom::Rigid && bit.is_none() {
            // Prescribed node: its history is the rock's (u⁻¹ = s(−dt)).
            stepper.u_prev[last] = stepper.rock_prev.displacement;
            stepper.u[last] = stepper.rock_now.displacement;
        }
        stepper
    }

    /// Lets a unilateral bit drill: the rock surface advances by the drilled
    /// depth less the fed length ([`DrilledSurface`]). No effect when bonded.
    pub fn with_drilling(mut self, drilling: Option<Drilling>) -> Self {
        if let Some(bit) = self.bit.as_mut() {
            bit.surface = drilling.map(DrilledSurface::new);
        }
        self
    }

    /// Applies `operation`: the scheduled excitation, the moving block or
    /// the autodriller, a fixed or velocity-driven top (from t = 0; call
    /// before the first step).
    pub fn with_operation(mut self, operation: Operation) -> Self {
        self.operation = operation;
        let dt = self.dt;
        self.rock_prev = self.operation.rock(&self.rock, -dt);
        (self.rock_now, self.rpm_now) = self.operation.rock_and_rpm(&self.rock, 0.0);
        (self.rock_next, self.rpm_next) = self.operation.rock_and_rpm(&self.rock, dt);
        let last = self.u.len() - 1;
        if self.bottom == Bottom::Rigid && self.bit.is_none() {
            self.u_prev[last] = self.rock_prev.displacement;
            self.u[last] = self.rock_now.displacement;
        }
        self.block_prev = self.operation.scheduled_block(-dt);
        self.block_now = self.operation.scheduled_block(0.0);
        self.block_next = self.operation.scheduled_block(dt);
        if self.operation.top_prescribed() {
            self.u_prev[0] = self.block_prev.position;
            self.u[0] = self.block_now.position;
        }
        self
    }

    /// Applies a scheduled pressure gradient's fluid-flow load (seed eq. 2,
    /// [`FluidFlowLoad`]) at every step; none when `None`.
    pub fn with_fluid_flow(mut self, load: Option<FluidFlowLoad>) -> Self {
        self.fluid_flow = load.filter(|l| l.nodes() == self.u.len()).map(|load| {
            let scale = (0..self.u.len()).map(|i| 1.0 / self.denominator(i, self.dt)).collect();
            (load, scale)
        });
        self
    }

    /// Node i's `m/dt² + c/(2dt) + K_b/2` at a step `dt` (s): its update's
    /// divisor, with the rig on node 0 and the shock sub or a lumped bit on
    /// the last node, as in [`Self::with_bit`].
    fn denominator(&self, i: usize, dt: f64) -> f64 {
        let last = self.u.len() - 1;
        let (mut mass, mut damping, mut spring) = (self.node_mass[i], self.node_damping[i], 0.0);
        if i == 0 {
            mass += self.top.mass;
            damping += self.top.damping;
            spring += self.top.stiffness;
        }
        if i == last {
            match (self.bottom, self.bit) {
                (Bottom::ShockSub { stiffness, damping: c_s }, _) => {
                    damping += c_s;
                    spring += stiffness;
                }
                (Bottom::Rigid, Some(bit)) => mass += bit.contact.mass,
                (Bottom::Rigid, None) => {}
            }
        }
        mass / (dt * dt) + damping * 0.5 / dt + 0.5 * spring
    }

    /// Sets the bit's sub-steps per string step (1: no sub-cycling, the
    /// bit and the collar bottom solved together at the string's step).
    /// The default is the fewest for [`SUBSTEPS_PER_CONTACT_STEP`].
    pub fn with_bit_substeps(mut self, substeps: u32) -> Self {
        if let Some(bit) = self.bit.as_mut() {
            bit.substeps = substeps.max(1);
        }
        if self.bottom == Bottom::Rigid {
            self.set_end_region(substeps.max(1));
        }
        self
    }

    /// Keeps a sub-cycled bit's own energy at its sub-steps
    /// ([`SubstepEnergy`], in [`BitView::energy`]) for `output.energy`:
    /// a few sums a sub-step, off by default.
    pub fn with_energy_account(mut self) -> Self {
        self.energy_account = true;
        self
    }

    /// A lumped bit sub-cycled `substeps` times a string step: the last
    /// [`END_REGION_ELEMENTS`] elements' nodes get their update
    /// coefficients at `h = dt/M` (no region when M = 1).
    fn set_end_region(&mut self, substeps: u32) {
        let Some(bit) = self.bit.as_mut() else { return };
        bit.substeps = substeps;
        self.end = None;
        let last = self.u.len() - 1;
        if substeps <= 1 || last == 0 {
            return;
        }
        let first = last.saturating_sub(END_REGION_ELEMENTS);
        let h = self.dt / f64::from(substeps);
        let (inv_h2, half_inv_h) = (1.0 / (h * h), 0.5 / h);
        let nodes = last - first + 1;
        let mut region = EndRegion {
            first,
            coef_self: vec![0.0; nodes],
            coef_left: vec![0.0; nodes],
            coef_right: vec![0.0; nodes],
            coef_prev: vec![0.0; nodes],
            bit_denominator: 0.0,
            denominator: vec![1.0; nodes],
            load: vec![0.0; nodes],
            force: vec![0.0; nodes],
            sub_prev: self.u_prev[first..].to_vec(),
            sub_before_next: self.u_prev[first..].to_vec(),
            y_prev: vec![0.0; nodes],
            y: vec![0.0; nodes],
            y_next: vec![0.0; nodes],
        };
        for j in 1..nodes {
            let i = first + j;
            let k_left = self.element_stiffness[i - 1];
            let k_right = if i < last { self.element_stiffness[i] } else { 0.0 };
            let mass = self.node_mass[i] + if i == last { bit.contact.mass } else { 0.0 };
            let damping = self.node_damping[i];
            let node = node_coefficients((mass, damping, 0.0), (k_left, k_right), (inv_h2, half_inv_h));
            let denominator = node.denominator;
            region.coef_self[j] = node.centre;
            region.coef_left[j] = node.left;
            region.coef_right[j] = node.right;
            region.coef_prev[j] = node.prev;
            region.denominator[j] = denominator;
            if i == last {
                region.bit_denominator = denominator;
            }
        }
        self.end = Some(region);
    }

    /// The bit's sub-steps per string step (1 without a sub-cycled bit).
    pub fn bit_substeps(&self) -> u32 {
        self.bit.map_or(1, |b| b.substeps)
    }

    /// The body a sub-cycled bit is below a shock sub: its mass, the shock
    /// sub K, c_s to the collar bottom. A bit lumped with the collar bottom
    /// is sub-cycled with the string's end instead ([`EndRegion`]).
    fn subcycled_body(&self) -> Option<SubcycledBody> {
        let bit = self.bit?;
        match self.bottom {
            Bottom::ShockSub { stiffness, damping } => {
                Some(SubcycledBody { mass: bit.contact.mass, ground_damping: 0.0, spring: stiffness, dashpot: damping })
            }
            Bottom::Rigid => None,
        }
    }

    pub fn dt(&self) -> f64 {
        self.dt
    }

    pub fn step_index(&self) -> u64 {
        self.step
    }

    /// Time of the current level `uⁿ`, s.
    pub fn time(&self) -> f64 {
        self.step as f64 * self.dt
    }

    pub fn nodes(&self) -> usize {
        self.u.len()
    }

    /// Adds the torsional field on `mesh` (`[torsion]`), started in the
    /// static state of rotation at the set speed of t = 0 under the static
    /// WOB `static_wob` (N); call after [`Self::with_operation`]. The field
    /// is stepped at this stepper's dt, which must be within its own wave
    /// limit (see [`crate::StepPlan`]).
    pub fn with_torsion(mut self, mesh: &TorsionalMesh, setup: TorsionSetup, static_wob: f64) -> Self {
        let mut field = TorsionalField::new(mesh, setup, self.dt);
        field.start_rotating(self.operation.rpm(0.0) * RPM_TO_RAD_PER_S, static_wob);
        self.torsion = Some((field, static_wob));
        self
    }

    /// Puts the bit under the RGD law ([`crate::rgd`]), in steady drilling
    /// at t = 0: WOB `static_wob` (N, the axial static state's), the feed
    /// `feed_rate` V₀ (m/s, the law's steady rate of penetration at the
    /// torsional field's start speed), the bit's past the steady motion.
    /// Call after [`Self::with_torsion`] (without it, no effect). The bit
    /// lumped with the collar bottom (no unilateral contact body, rigid
    /// bottom) is assumed: the collar-bottom node is free.
    pub fn with_rgd(mut self, law: RgdLaw, static_wob: f64, feed_rate: f64) -> Self {
        let last = self.u.len() - 1;
        let Some((field, _)) = self.torsion.as_ref() else { return self };
        let [prev, now, _] = field.node_levels(last);
        let omega = (now - prev) / self.dt;
        // The node is no longer the rock's: it starts at its static place.
        self.u_prev[last] = 0.0;
        self.u[last] = 0.0;
        self.rgd = Some(RgdDrilling::steady(law, static_wob, feed_rate, self.time(), self.dt, now, omega));
        self
    }

    /// The RGD law's state, if any.
    pub fn rgd(&self) -> Option<&RgdDrilling> {
        self.rgd.as_ref()
    }

    /// The torsional field, if any.
    pub fn torsion(&self) -> Option<&TorsionalField> {
        self.torsion.as_ref().map(|(field, _)| field)
    }

    /// Mutable access to the torsional field (initial states in tests).
    pub fn torsion_mut(&mut self) -> Option<&mut TorsionalField> {
        self.torsion.as_mut().map(|(field, _)| field)
    }

    /// The WOB at level n, N: the contact force of a unilateral bit, else
    /// WOB0 less the dynamic axial force at the collar bottom (valid once
    /// uⁿ⁺¹ is computed: the force is second order in the levels n±1).
    fn dynamic_wob(&self, static_wob: f64) -> f64 {
        if let Some(rgd) = self.rgd.as_ref() {
            return rgd.last.wob;
        }
        match self.bit {
            Some(bit) => bit.force,
            None => static_wob - self.view().end_forces().bottom,
        }
    }

    /// Computes `uⁿ⁺¹` (and φⁿ⁺¹ with `[torsion]`) from levels n and n−1
    /// into the next level (not yet current: see [`Self::view`] and
    /// [`Self::rotate`]).
    pub fn compute_next(&mut self) {
        self.compute_axial_next();
        if let Some(static_wob) = self.torsion.as_ref().map(|(_, w)| *w) {
            let wob = self.dynamic_wob(static_wob);
            let t = self.time();
            let set = self.operation.rpm(t) * RPM_TO_RAD_PER_S;
            let mid = self.operation.rpm(t + 0.5 * self.dt) * RPM_TO_RAD_PER_S;
            if let Some((field, _)) = self.torsion.as_mut() {
                field.compute_next(t, set, mid, wob);
            }
        }
        self.compute_rgd_next();
    }

    /// The RGD bit's levels n+1 (both fields' bit nodes), from the updates
    /// [`Self::compute_axial_next`] and the torsional field left there
    /// without the bit's loads. A delay the history cannot give stops the
    /// run ([`Stepper::failure`]) with the bit's level not finite.
    fn compute_rgd_next(&mut self) {
        let (Some(rgd), Some((field, _))) = (self.rgd.as_mut(), self.torsion.as_mut()) else { return };
        let last = self.u.len() - 1;
        let axial = NodeUpdate { free: self.u_next[last], denominator: 1.0 / self.bottom_force_scale };
        let (free, denominator) = field.bit_node_update();
        let [_, angle_now, _] = field.node_levels(last);
        let (time, dt) = (self.step as f64 * self.dt, self.dt);
        match rgd.advance(time, dt, axial, self.u_prev[last], NodeUpdate { free, denominator }, angle_now) {
            Ok((u, step)) => {
                self.u_next[last] = u;
                field.set_bit_next(step.angle, step.tob, step.stick);
            }
            Err(error) => {
                rgd.failure = Some(error);
                self.u_next[last] = f64::NAN;
            }
        }
    }

    /// The axial field's `uⁿ⁺¹`.
    fn compute_axial_next(&mut self) {
        let n = self.u.len();
        let last = n - 1;
        self.block_next = self.next_block();
        let (u, u_prev, u_next) = (&self.u, &self.u_prev, &mut self.u_next);
        // Node 0 has no left neighbour.
        u_next[0] = if self.operation.top_prescribed() {
            self.block_next.position
        } else {
            // The rig spring's far end at the block, averaged over n±1 like the
            // spring itself; the dashpot's at ż_d(tⁿ).
            let (k, c) = (self.top.stiffness, self.top.damping);
            let block = k * 0.5 * (self.block_next.position + self.block_prev.position) + c * self.block_now.velocity;
            self.chain.coef_self[0] * u[0] - self.chain.coef_prev[0] * u_prev[0]
                + if n > 1 { self.chain.coef_right[0] * u[1] } else { 0.0 }
                + self.top_force_scale * block
        };
        self.chain.interior_update(u_next, u, u_prev);
        (self.rock_next, self.rpm_next) = self.operation.rock_and_rpm(&self.rock, (self.step + 1) as f64 * self.dt);
        // Seed eq. 2's load at tⁿ on every free node; the last node's goes
        // into its own update below.
        let mut last_load = 0.0;
        if let Some((load, scale)) = self.fluid_flow.as_ref() {
            let gradient = load.gradient(self.step as f64 * self.dt);
            let start = usize::from(self.operation.top_prescribed());
            for i in start..last {
                u_next[i] += scale[i] * load.force(i, gradient);
            }
            last_load = scale[last] * load.force(last, gradient);
        }
        if self.rgd.is_some() {
            // The bit's node without the law's load; the law is solved with
            // the torsional field's (compute_rgd_next).
            u_next[last] = self.chain.coef_self[last] * u[last]
                + if last > 0 { self.chain.coef_left[last] * u[last - 1] } else { 0.0 }
                - self.chain.coef_prev[last] * u_prev[last]
                + last_load;
            return;
        }
        if let Some(bit) = self.bit {
            if self.end.is_some() {
                self.compute_end_region_next();
            } else if bit.substeps > 1 {
                self.compute_subcycled_bit_next(last_load);
            } else {
                self.compute_bit_next(last_load);
            }
            return;
        }
        match self.bottom {
            Bottom::Rigid => u_next[last] = self.rock_next.displacement,
            Bottom::ShockSub { stiffness, damping } => {
                let rock_velocity = self.rock_now.velocity;
                let rock_mean = 0.5 * (self.rock_next.displacement + self.rock_prev.displacement);
                u_next[last] = self.chain.coef_self[last] * u[last] + self.chain.coef_left[last] * u[last - 1]
                    - self.chain.coef_prev[last] * u_prev[last]
                    + self.bottom_force_scale * (stiffness * rock_mean + damping * rock_velocity)
                    + last_load;
            }
        }
    }

    /// The block at n+1: the schedule's closed form, or the autodriller's
    /// PI step from level n (the top's velocity a backward difference: uⁿ⁺¹
    /// is not known yet). With the autodriller ż_d(tⁿ) is taken centred,
    /// `(z_dⁿ⁺¹ − z_dⁿ⁻¹)/(2dt)`, for the rig dashpot.
    fn next_block(&mut self) -> BlockMotion {
        let t = self.time();
        if self.operation.autodriller.is_none() {
            return self.operation.scheduled_block(t + self.dt);
        }
        let top_velocity = (self.u[0] - self.u_prev[0]) / self.dt;
        let next = self.operation.drive(t, self.u[0], top_velocity, self.block_now, self.dt).unwrap_or_default();
        self.block_now.velocity = (next.position - self.block_prev.position) / (2.0 * self.dt);
        next
    }

    /// Unilateral contact: the collar-bottom node and the bit at n+1.
    ///
    /// Both reduce to `α y = R − (F(y) − WOB0)` for the bit's new position
    /// y, with `F(y) = max(0, f₀ + f₁ y)` the contact law at the averaged
    /// penetration `(yⁿ⁺¹ + yⁿ⁻¹)/2 − (sⁿ⁺¹ + sⁿ⁻¹)/2` and the rate
    /// `(yⁿ⁺¹ − yⁿ⁻¹)/(2dt) − ṡⁿ`; α > 0 and f₁ ≥ 0 make the root unique.
    /// `load` is the last node's scaled eq. 2 load (m, 0 without one).
    fn compute_bit_next(&mut self, load: f64) {
        let last = self.u.len() - 1;
        let (inv_dt2, half_inv_dt) = (1.0 / (self.dt * self.dt), 0.5 / self.dt);
        let Some(bit) = self.bit.as_mut() else { return };
        let left = if last > 0 { self.chain.coef_left[last] * self.u[last - 1] } else { 0.0 };
        let free =
            self.chain.coef_self[last] * self.u[last] + left - self.chain.coef_prev[last] * self.u_prev[last] + load;
        let (alpha, rhs, collar) = match self.bottom {
            // Lumped: the node's own update, `D y = D·free − (F − WOB0)`.
            Bottom::Rigid => {
                let d = 1.0 / self.bottom_force_scale;
                (d, d * free, None)
            }
            // Collar node `x = A + B y` (the shock sub to the bit averaged over n±1),
            // then the bit's equation with x substituted.
            Bottom::ShockSub { stiffness, damping } => {
                let h = 0.5 * stiffness + damping * half_inv_dt;
                let h_prev = 0.5 * stiffness - damping * half_inv_dt;
                let a = free + self.bottom_force_scale * h_prev * bit.prev;
                let b = self.bottom_force_scale * h;
                let m = bit.contact.mass;
                let alpha = m * inv_dt2 + h * (1.0 - b);
                let rhs = h * a - m * inv_dt2 * (bit.prev - 2.0 * bit.now) - h_prev * (bit.prev - self.u_prev[last]);
                (alpha, rhs, Some((a, b)))
            }
        };
        let c = bit.contact;
        let (offset, offset_rate) = bit.surface.map_or((0.0, 0.0), |s| (s.offset(), s.rate));
        let rock_mean = 0.5 * (self.rock_next.displacement + self.rock_prev.displacement) + offset;
        let rock_velocity = self.rock_now.velocity + offset_rate;
        let f1 = 0.5 * c.rock_stiffness + c.rock_damping * half_inv_dt;
        let f0 = c.static_wob + c.rock_stiffness * (0.5 * bit.prev - rock_mean)
            - c.rock_damping * (bit.prev * half_inv_dt + rock_velocity);
        let (y, force) = contact_step(alpha, rhs, c.static_wob, f0, f1);
        bit.next = y;
        bit.force = force;
        bit.in_contact = force > 0.0;
        bit.sub_next = y;
        bit.sub_before_next = bit.now;
        bit.acceleration = (y - 2.0 * bit.now + bit.prev) * inv_dt2;
        self.u_next[last] = match collar {
            None => y,
            Some((a, b)) => a + b * y,
        };
    }

    /// A bit lumped with the collar bottom, sub-cycled: the end region's
    /// nodes over M sub-steps of `h = dt/M` from n to n+1, the same
    /// central differences as the string's at their own step; the
    /// interface node (the string's, computed above from the region's
    /// level n) interpolated linearly across the string's step; the bit's
    /// node solved with the contact exactly at each sub-step
    /// ([`contact_step`], as the unsplit lumped step).
    fn compute_end_region_next(&mut self) {
        let dt = self.dt;
        let Some(region) = self.end.as_mut() else { return };
        let Some(bit) = self.bit.as_mut() else { return };
        let m_sub = bit.substeps;
        let h = dt / f64::from(m_sub);
        let first = region.first;
        let k = region.y.len() - 1;
        region.y.copy_from_slice(&self.u[first..]);
        region.y_prev.copy_from_slice(&region.sub_prev);
        let (x0, x1) = (self.u[first], self.u_next[first]);
        // Seed eq. 2's load at tⁿ, scaled for the sub-step's update.
        region.load.fill(0.0);
        region.force.fill(0.0);
        if let Some((load, _)) = self.fluid_flow.as_ref() {
            let gradient = load.gradient(self.step as f64 * dt);
            for (j, scaled) in region.load.iter_mut().enumerate().skip(1) {
                region.force[j] = load.force(first + j, gradient);
                *scaled = region.force[j] / region.denominator[j];
            }
        }
        let account = self.energy_account;
        let mut energy = SubstepEnergy { region: Some(first), ..SubstepEnergy::default() };
        let mut account_rock = bit.account_rock;
        let (masses, stiffness) = (&self.node_mass[first..], &self.element_stiffness[first..]);
        let region_energy =
            RegionEnergy { masses, damping: &self.node_damping[first..], stiffness, bit: bit.contact, h };
        if account {
            let x_minus = region.sub_prev[0];
            energy.before = region_energy.pair(&region.y_prev, &region.y, (x_minus, x0), account_rock);
        }
        let c = bit.contact;
        let mut surface = bit.surface;
        let rock_cubic = RockCubic::new(self.rock_now, self.rock_next, dt);
        let half_inv_h = 0.5 / h;
        let inv_h2 = 1.0 / (h * h);
        let d = region.bit_denominator;
        let f1 = 0.5 * c.rock_stiffness + c.rock_damping * half_inv_h;
        let inv_count = 1.0 / f64::from(m_sub);
        let mut interval = BitSubsteps::starting(m_sub);
        let mut in_contact = bit.sub_in_contact;
        for j in 0..m_sub {
            let tau = f64::from(j) * inv_count;
            region.y[0] = x0 + tau * (x1 - x0);
            let (y, y_prev, y_next) = (&region.y, &region.y_prev, &mut region.y_next);
            for i in 1..k {
                y_next[i] =
                    region.coef_self[i] * y[i] + region.coef_left[i] * y[i - 1] + region.coef_right[i] * y[i + 1]
                        - region.coef_prev[i] * y_prev[i]
                        + region.load[i];
            }
            let free = region.coef_self[k] * y[k] + region.coef_left[k] * y[k - 1] - region.coef_prev[k] * y_prev[k]
                + region.load[k];
            let (s, s_rate, s_accel) = rock_cubic.at(tau);
            let (offset, offset_rate) = surface.map_or((0.0, 0.0), |s| (s.offset(), s.rate));
            // (s(t+h) + s(t−h))/2 = s + h² s̈/2 to O(h⁴).
            let rock_mean = s + 0.5 * h * h * s_accel + offset;
            let rock_velocity = s_rate + offset_rate;
            let f0 = c.static_wob + c.rock_stiffness * (0.5 * y_prev[k] - rock_mean)
                - c.rock_damping * (y_prev[k] * half_inv_h + rock_velocity);
            let (bit_next, force) = contact_step(d, d * free, c.static_wob, f0, f1);
            y_next[k] = bit_next;
            if account {
                // The sub-step's equations times (y⁺ − y⁻)/2 ([`SubstepEnergy`]).
                let tau_next = f64::from(j + 1) * inv_count;
                let x_plus = if j + 1 == m_sub { x1 } else { x0 + tau_next * (x1 - x0) };
                for i in 1..=k {
                    let travel = y_next[i] - y_prev[i];
                    energy.dissipated_ground += h * region_energy.damping[i] * (travel * half_inv_h).powi(2);
                    energy.load_work += region.force[i] * 0.5 * travel;
                }
                energy.interface_work += 0.5 * stiffness[0] * (y[1] - y[0]) * (x_plus - y_prev[0]);
                // The rock at j+1 as this sub-step's contact sees it (the drilled offset of j).
                let s_plus = rock_cubic.at(tau_next).0 + offset;
                energy.rock_work += -(force - c.static_wob) * 0.5 * (s_plus - account_rock[0]);
                let terms = contact_terms(&c, force, y_prev[k] - account_rock[0], bit_next - s_plus);
                energy.dissipated_contact += terms.0;
                energy.kink_bound += terms.1;
                account_rock = [account_rock[1], s_plus];
            }
            let acceleration = (bit_next - 2.0 * y[k] + y_prev[k]) * inv_h2;
            interval.force_max = interval.force_max.max(force);
            interval.acceleration_min = interval.acceleration_min.min(acceleration);
            interval.acceleration_max = interval.acceleration_max.max(acceleration);
            if let Some(drilled) = surface.as_mut() {
                drilled.advance(force, h);
            }
            let touching = force > 0.0;
            if !touching {
                interval.flight_time += h;
                if in_contact {
                    interval.lift_offs += 1;
                }
            }
            in_contact = touching;
            if j == 0 {
                bit.force = force;
                bit.in_contact = touching;
                bit.sub_next = bit_next;
                bit.acceleration = acceleration;
            }
            std::mem::swap(&mut region.y_prev, &mut region.y);
            std::mem::swap(&mut region.y, &mut region.y_next);
        }
        if account {
            // The pair (tⁿ⁺¹ − h, tⁿ⁺¹), the interface at its last two sub-levels.
            let [kinetic, strain, contact] =
                region_energy.parts(&region.y_prev, &region.y, (region.y_prev[0], x1), account_rock);
            (energy.kinetic, energy.strain, energy.contact) = (kinetic, strain, contact);
            energy.string_force = stiffness[0] * (self.u[first + 1] - x0);
            bit.energy = energy;
            bit.account_rock = account_rock;
        }
        // The string's n+1 at the region's last sub-level (the interface is the string's own).
        self.u_next[first + 1..].copy_from_slice(&region.y[1..]);
        region.sub_before_next.copy_from_slice(&region.y_prev);
        bit.sub_in_contact = in_contact;
        bit.sub_before_next = region.y_prev[k];
        bit.next = region.y[k];
        bit.interval = interval;
        bit.surface_next = surface;
    }

    /// Unilateral contact below a shock sub, sub-cycled: the collar bottom
    /// first (under the shock sub's force from the bit at level n), then the
    /// bit body over M sub-steps of `h = dt/M` to n+1.
    ///
    /// Each sub-step solves `α y = R − (F(y) − WOB0)` for the body's next
    /// sub-level y: `m (y⁺ − 2y + y⁻)/h² + (c₀ + η)(y⁺ − y⁻)/(2h) +
    /// κ ((y⁺ + y⁻)/2 − x) − η ẋ = −(F − WOB0)`, F the contact law at the
    /// averaged penetration, exactly as the unsplit step ([`contact_step`]).
    /// `load` is the collar node's scaled eq. 2 load (m, 0 without one).
    fn compute_subcycled_bit_next(&mut self, load: f64) {
        let last = self.u.len() - 1;
        let Some(body) = self.subcycled_body() else { return };
        let dt = self.dt;
        let Some(bit) = self.bit.as_mut() else { return };
        let m_sub = bit.substeps;
        let h = dt / f64::from(m_sub);
        // The collar bottom first, under the shock sub's force from the bit at level n.
        let Bottom::ShockSub { stiffness, damping: dashpot } = self.bottom else { return };
        let bit_velocity = (bit.now - bit.sub_prev) / h;
        let left = if last > 0 { self.chain.coef_left[last] * self.u[last - 1] } else { 0.0 };
        self.u_next[last] = self.chain.coef_self[last] * self.u[last] + left
            - self.chain.coef_prev[last] * self.u_prev[last]
            + self.bottom_force_scale * (stiffness * bit.now + dashpot * bit_velocity)
            + load;
        let (x0, x1) = (self.u[last], self.u_next[last]);
        let out = subcycle_bit(
            body,
            SubcycleStart {
                contact: bit.contact,
                sub_prev: bit.sub_prev,
                now: bit.now,
                in_contact: bit.sub_in_contact,
                x_prev: self.u_prev[last],
                account_rock: bit.account_rock,
            },
            bit.surface,
            (x0, x1),
            (self.rock_now, self.rock_next),
            dt,
            m_sub,
            self.energy_account,
        );
        bit.energy = out.energy;
        bit.energy.string_force = stiffness * bit.now + dashpot * bit_velocity;
        bit.account_rock = out.account_rock;
        bit.force = out.first_force;
        bit.in_contact = out.first_in_contact;
        bit.sub_next = out.sub_next;
        bit.acceleration = out.first_acceleration;
        bit.sub_in_contact = out.in_contact;
        bit.sub_before_next = out.sub_before_next;
        bit.next = out.next;
        bit.interval = out.interval;
        bit.surface_next = out.surface;
    }

    /// The state at the current level n, with its neighbours n−1 and n+1
    /// (valid after [`Self::compute_next`]).
    pub fn view(&self) -> StateView<'_> {
        StateView {
            step: self.step,
            time: self.time(),
            dt: self.dt,
            u: &self.u,
            rates: Rates::CentralDifferences { u_prev: &self.u_prev, u_next: &self.u_next },
            top: self.top,
            bottom: self.bottom,
            rock: shifted(&self.bit.and_then(|b| b.surface), self.rock_now),
            node_mass: &self.node_mass,
            node_damping: &self.node_damping,
            element_stiffness: &self.element_stiffness,
            bit: self.bit.map(|b| {
                // Central differences at the bit's own step (the string's when not sub-cycled).
                let h = self.dt / f64::from(b.substeps);
                BitView {
                    displacement: b.now,
                    velocity: (b.sub_next - b.sub_prev) / (2.0 * h),
                    acceleration: b.acceleration,
                    contact_force: b.force,
                    in_contact: b.in_contact,
                    drilled_depth: b.surface.map_or(0.0, |s| s.drilled),
                    substeps: (b.substeps > 1).then_some(b.interval),
                    levels: Some((b.prev, b.next)),
                    energy: (self.energy_account && b.substeps > 1).then_some(b.energy),
                }
            }),
            operation: self.operation.view(self.time(), self.block_now, self.rpm_now),
            torsion: self.torsion.as_ref().map(|(field, _)| field.view()),
            rgd: self.rgd.as_ref().map(|rgd| rgd.view(self.time(), self.u[self.u.len() - 1])),
        }
    }

    /// Makes `uⁿ⁺¹` current: n → n+1 (no copying).
    pub fn rotate(&mut self) {
        if let (Some(rgd), Some((field, _))) = (self.rgd.as_mut(), self.torsion.as_ref()) {
            // The bit's level n+1 into its history, with its levels n−1, n.
            let last = self.u.len() - 1;
            let axial = [self.u_prev[last], self.u[last], self.u_next[last]];
            rgd.record((self.step + 1) as f64 * self.dt, self.dt, axial, field.node_levels(last));
        }
        std::mem::swap(&mut self.u_prev, &mut self.u);
        std::mem::swap(&mut self.u, &mut self.u_next);
        self.rock_prev = self.rock_now;
        self.rock_now = self.rock_next;
        self.block_prev = self.block_now;
        self.block_now = self.block_next;
        self.rpm_now = self.rpm_next;
        if let Some((field, _)) = self.torsion.as_mut() {
            field.rotate();
        }
        if let Some(region) = self.end.as_mut() {
            std::mem::swap(&mut region.sub_prev, &mut region.sub_before_next);
        }
        let t = self.time();
        if let Some(bit) = self.bit.as_mut() {
            bit.prev = bit.now;
            bit.now = bit.next;
            bit.sub_prev = bit.sub_before_next;
            // The drilling RPM of the step ahead: the schedule's at tⁿ.
            let rpm = self.operation.scheduled_rpm(t);
            if bit.substeps > 1 {
                bit.surface = bit.surface_next;
                if let (Some(surface), Some(rpm)) = (bit.surface.as_mut(), rpm) {
                    surface.drilling.rpm = rpm;
                }
            } else if let Some(surface) = bit.surface.as_mut() {
                surface.drilling.rpm = rpm.unwrap_or(surface.drilling.rpm);
                surface.advance(bit.force, self.dt);
            }
        }
        self.step += 1;
    }

    /// One whole step.
    pub fn advance(&mut self) {
        self.compute_next();
        self.rotate();
    }

    /// Sets a free initial displacement `u⁰ = u⁻¹ = shape` (zero velocity to
    /// first order), for free-vibration studies.
    pub fn set_initial_displacement(&mut self, shape: &[f64]) {
        self.u.copy_from_slice(shape);
        self.u_prev.copy_from_slice(shape);
        self.interpolate_end_sub_prev();
    }

    /// A sub-cycled end region's level `tⁿ − h`, interpolated linearly
    /// between uⁿ⁻¹ and uⁿ (a start that has only the string's levels).
    fn interpolate_end_sub_prev(&mut self) {
        let Some(bit) = self.bit.as_mut() else { return };
        let Some(region) = self.end.as_mut() else { return };
        let weight = 1.0 / f64::from(bit.substeps);
        for (j, level) in region.sub_prev.iter_mut().enumerate() {
            let i = region.first + j;
            *level = self.u[i] + weight * (self.u_prev[i] - self.u[i]);
        }
        bit.sub_prev = *region.sub_prev.last().unwrap_or(&bit.sub_prev);
    }

    /// Sets `u⁰` and `u⁻¹` separately (any initial velocity).
    pub fn set_initial_levels(&mut self, previous: &[f64], current: &[f64]) {
        self.u_prev.copy_from_slice(previous);
        self.u.copy_from_slice(current);
        self.interpolate_end_sub_prev();
    }

    /// Current displacements `uⁿ`, m.
    pub fn displacement(&self) -> &[f64] {
        &self.u
    }

    /// The discrete energy at n−½ that the undamped, unforced scheme conserves
    /// exactly: `½ vᵀ M v + ½ Σ k_e Δuⁿ Δuⁿ⁻¹ + ¼ Σ K_b ((uⁿ)² + (uⁿ⁻¹)²)`,
    /// `v = (uⁿ − uⁿ⁻¹)/dt`, J. With the rock at rest (`s = 0`).
    pub fn discrete_energy(&self) -> f64 {
        let (u, p) = (&self.u, &self.u_prev);
        let last = u.len() - 1;
        let mut kinetic = 0.0;
        for i in 0..u.len() {
            let mass = self.node_mass[i] + if i == 0 { self.top.mass } else { 0.0 };
            let v = (u[i] - p[i]) / self.dt;
            kinetic += 0.5 * mass * v * v;
        }
        let strain: f64 = self
            .element_stiffness
            .iter()
            .enumerate()
            .map(|(e, k)| 0.5 * k * (u[e + 1] - u[e]) * (p[e + 1] - p[e]))
            .sum();
        let mut springs = 0.25 * self.top.stiffness * (u[0] * u[0] + p[0] * p[0]);
        if let Bottom::ShockSub { stiffness, .. } = self.bottom {
            springs += 0.25 * stiffness * (u[last] * u[last] + p[last] * p[last]);
        }
        kinetic + strain + springs
    }

    /// Whether every node's displacement is finite.
    pub fn is_finite(&self) -> bool {
        self.u.iter().all(|v| v.is_finite())
    }
}

impl Stepper for ExplicitStepper {
    fn step_index(&self) -> u64 {
        self.step
    }

    fn dt(&self) -> f64 {
        self.dt
    }

    /// Computes `uⁿ⁺¹`, which the central differences of level n need.
    fn prepare(&mut self) {
        self.compute_next();
    }

    fn view(&self) -> StateView<'_> {
        ExplicitStepper::view(self)
    }

    fn newest(&self) -> (u64, &[f64]) {
        (self.step + 1, &self.u_next)
    }

    fn complete(&mut self) {
        self.rotate();
    }

    fn failure(&self) -> Option<String> {
        self.rgd.as_ref().and_then(|rgd| rgd.failure).map(|error| error.to_string())
    }
}

// ---- state persistence (checkpoints): one function, every time level ----

impl Persist for ExplicitStepper {
    /// The state between two steps (level n current, before
    /// [`Stepper::prepare`]): the step index, the levels uⁿ⁻¹ and uⁿ, the
    /// bit body's levels, force and contact flag, the drilled surface, the
    /// block's levels, the applied RPMs and the autodriller's state.
    /// uⁿ⁺¹ and the bit's next level are recomputed by the next `prepare`;
    /// the rock motion at n−1, n, n+1 is recomputed from the config's rock
    /// surface (the same expressions as the run, so the same bits).
    fn persist(&mut self, state: &mut dyn StateVisitor) -> Result<(), StateError> {
        state.constant("dt", self.dt)?;
        state.u64("step", &mut self.step)?;
        state.f64s("u_prev", &mut self.u_prev)?;
        state.f64s("u", &mut self.u)?;
        if let Some(bit) = self.bit.as_mut() {
            let mut levels = [bit.prev, bit.now, bit.next, bit.force];
            state.f64s("bit/prev_now_next_force", &mut levels)?;
            [bit.prev, bit.now, bit.next, bit.force] = levels;
            state.bool("bit/in_contact", &mut bit.in_contact)?;
            persist_surface(state, &mut bit.surface)?;
            // Sub-cycling: the sub-level before n and whether it touched
            // (the next step's first sub-step and lift-off count need them).
            state.constant("bit/substeps", f64::from(bit.substeps))?;
            state.f64("bit/sub_prev", &mut bit.sub_prev)?;
            state.bool("bit/sub_in_contact", &mut bit.sub_in_contact)?;
            if let Some(region) = self.end.as_mut() {
                state.f64s("bit/end_region_sub_prev", &mut region.sub_prev)?;
            }
            if self.energy_account && bit.substeps > 1 {
                // The energy account's rock at the sub-levels before and at n.
                state.f64s("bit/account_rock", &mut bit.account_rock)?;
            }
        }
        crate::operation::persist_operation(
            state,
            &mut self.operation,
            [&mut self.block_prev, &mut self.block_now, &mut self.block_next],
            [&mut self.rpm_now, &mut self.rpm_next],
        )?;
        if let Some((field, _)) = self.torsion.as_mut() {
            field.persist(state)?;
        }
        if let Some(rgd) = self.rgd.as_mut() {
            rgd.persist(state)?;
        }
        let dt = self.dt;
        let at = |step: u64| step as f64 * dt;
        // The same calls as the run makes (the schedule's integrated phase
        // when there is one), so the same bits.
        self.rock_prev = if self.step == 0 {
            self.operation.rock(&self.rock, -dt)
        } else {
            self.operation.rock(&self.rock, at(self.step - 1))
        };
        self.rock_now = self.operation.rock(&self.rock, at(self.step));
        self.rock_next = self.operation.rock(&self.rock, at(self.step + 1));
        Ok(())
    }
}

/// The fewest sub-steps of `dt` (s) for which the contact step
/// `2√(mass/stiffness)` (kg, N/m) spans [`SUBSTEPS_PER_CONTACT_STEP`] of
/// them; 1 when dt already does, or when more than [`MAX_SUBSTEPS`] would
/// be needed (a quasi-static bit).
pub fn substeps_for(dt: f64, mass: f64, stiffness: f64) -> u32 {
    if !(stiffness > 0.0 && mass > 0.0) {
        return 1;
    }
    let wanted = (dt * SUBSTEPS_PER_CONTACT_STEP / (2.0 * (mass / stiffness).sqrt())).ceil();
    if wanted.is_finite() && wanted <= f64::from(MAX_SUBSTEPS) {
        wanted.max(1.0) as u32
    } else {
        1
    }
}

/// The bit's new position y and contact force F from the piecewise-linear
/// `α y = R − (F − WOB0)`, `F = max(0, f₀ + f₁ y)` (N, m): the contact
/// branch `y = (R + WOB0 − f₀)/(α + f₁)` if its force is not tensile, else
/// flight, `y = (R + WOB0)/α` with F = 0.
#[inline]
fn contact_step(alpha: f64, rhs: f64, static_wob: f64, f0: f64, f1: f64) -> (f64, f64) {
    let y = (rhs + static_wob - f0) / (alpha + f1);
    let force = f0 + f1 * y;
    if force >= 0.0 {
        (y, force)
    } else {
        ((rhs + static_wob) / alpha, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rock's cubic between two levels meets both levels' s and ṡ, and
    /// reproduces a cubic exactly (s = t³ over [1, 1.5]).
    #[test]
    fn rock_cubic_interpolates_the_levels() {
        let motion = |t: f64| RockMotion { displacement: t * t * t, velocity: 3.0 * t * t, acceleration: 6.0 * t };
        let (dt, t0) = (0.5, 1.0);
        let cubic = RockCubic::new(motion(t0), motion(t0 + dt), dt);
        for tau in [0.0, 0.3, 0.5, 1.0] {
            let (s, rate, accel) = cubic.at(tau);
            let exact = motion(t0 + tau * dt);
            assert!((s - exact.displacement).abs() < 1e-14, "{tau}: {s}");
            assert!((rate - exact.velocity).abs() < 1e-13, "{tau}: {rate}");
            // s̈ is linear for a cubic, so exact too.
            assert!((accel - exact.acceleration).abs() < 1e-13, "{tau}: {accel}");
        }
    }

    /// Sub-steps: the fewest for 20 per contact step, 1 when resolved or
    /// beyond the cap.
    #[test]
    fn substeps_resolve_the_contact_step() {
        // 2√(136/1e9) = 0.7378 ms; dt = 0.6 ms → ceil(0.6·20/0.7378) = 17.
        assert_eq!(substeps_for(0.6e-3, 136.0, 1e9), 17);
        assert_eq!(substeps_for(1e-5, 136.0, 1e9), 1);
        assert_eq!(substeps_for(0.6e-3, 1e-3, 1e11), 1);
    }
}
