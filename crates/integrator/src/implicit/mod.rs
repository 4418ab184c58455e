//! The implicit stepper: generalized-α ([`crate::alpha`]) on the same
//! lumped-mass mesh and boundary conditions as the explicit scheme,
//! unconditionally stable at any step.
//!
//! `M ü + C u̇ + K u = F(t)` on the lumped chain of [`chain`]: M, C and K
//! tridiagonal at most (C diagonal but for a shock-sub dashpot to a bit
//! body). The bonded shock sub drives the collar bottom with
//! `F = K s(t) + c_s ṡ(t)`. A rigid bottom is a prescribed displacement
//! `u(L) = s(t)`, handled exactly by partitioning: the collar-bottom node is
//! not an unknown, its displacement, velocity and acceleration are
//! `s, ṡ, s̈` at every level, and its spring to the free node above moves to
//! the right-hand side.
//!
//! Each step solves `S a_{n+1} = r` with the effective matrix
//! `S = (1−αm) M + (1−αf) γ dt C + (1−αf) β dt² K` (symmetric positive
//! definite: M > 0), factorised once per step size with faer
//! ([`crate::cholesky`]); nothing is allocated per step. Observers see
//! `dⁿ`, `vⁿ` and the acceleration that satisfies the equation of motion at
//! tⁿ, `M⁻¹(F − C vⁿ − K dⁿ)`, computed on demand for the nodes they probe
//! ([`Rates::Equilibrium`]) — second order at tⁿ itself (the method's own
//! `aⁿ` approximates ü at `tⁿ + (αm − αf) dt`).
//!
//! Unilateral contact ([`BitContact`]): the bit is one more unknown (below
//! the shock sub) or lumped on the collar bottom (no shock sub), loaded by
//! `−(F − WOB0)` with `F = max(0, WOB0 + k_r δ + c_r δ̇)` at n+1−αf. The
//! contact force enters the step through the bit's unknown only, so with
//! `S x = r` (the step without the new contact force) and the influence
//! `S z = e_bit` (once per step size), `aⁿ⁺¹ = x − (1−αf)(Fⁿ⁺¹ − WOB0) z`
//! and Fⁿ⁺¹ solves a scalar piecewise-linear equation, strictly monotone,
//! whose one root is found exactly by an active set of one: the contact
//! branch, or flight when that branch's force would be tensile. No
//! iteration, no chattering; the residual of the contact law is tracked
//! ([`ImplicitStepper::contact_residual`]).
//!
//! The operation ([`Operation`]): the moving block loads node 0 with
//! `k z_d + c_r ż_d` at n+1−αf like any external force; a fixed or
//! velocity top is prescribed like a rigid bottom — its row of `S` is
//! decoupled (diagonal M₀, no off-diagonal) and its d, v, a are the block's
//! after each step, its neighbour's spring seeing `(1−αf) z_dⁿ⁺¹ + αf z_dⁿ`.

mod chain;
mod linear;
mod rgd;
mod subcycled;
mod torsion;

use crate::alpha::{AlphaError, GeneralizedAlpha};
use crate::boundary::{
    persist_surface, shifted, BitContact, BitView, Bottom, DrilledSurface, Drilling, RockMotion, RockSurface, Top,
};
use crate::cholesky::FactorizationError;
use crate::explicit::RPM_TO_RAD_PER_S;
use crate::operation::{BlockMotion, FluidFlowLoad, Operation};
use crate::rgd::{RgdDrilling, RgdLaw};
use crate::run::Stepper;
use crate::state::{Rates, StateView};
use crate::torsion::TorsionSetup;
use bitbounce_mesh::{Mesh, TorsionalMesh};
use bitbounce_model::LinearSolver;
use bitbounce_state::{Persist, StateError, StateVisitor, VisitorExt};
use chain::Chain;
use linear::Factorization;
use rgd::{AxialResponse, ImplicitRgd};
use subcycled::SubcycledBit;
use torsion::{ImplicitTorsion, SetSpeeds};

/// Why an implicit stepper could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImplicitError {
    #[error("time step {0} s: must be positive and finite")]
    TimeStep(f64),
    #[error(transparent)]
    Alpha(#[from] AlphaError),
    #[error("the implicit system matrix (mass, damping and stiffness at dt = {dt:e} s) cannot be factorised")]
    Singular { dt: f64, source: FactorizationError },
}

/// The implicit stepper's state at one level and its constant operators.
#[derive(Debug)]
pub struct ImplicitStepper {
    dt: f64,
    step: u64,
    /// Level `origin_step` is at `time_origin`; later ones follow every dt.
    origin_step: u64,
    time_origin: f64,
    params: GeneralizedAlpha,
    top: Top,
    bottom: Bottom,
    rock: RockSurface,
    /// The rock surface at tⁿ and tⁿ⁺¹.
    rock_now: RockMotion,
    rock_next: RockMotion,
    /// String nodes (the chain may hold one more: the bit body).
    nodes: usize,
    /// Unknowns per step: the chain but a rigid bottom's prescribed collar bottom.
    free: usize,
    chain: Chain,
    /// dⁿ, vⁿ and the method's aⁿ, one per chain node (the prescribed node's: s, ṡ, s̈).
    d: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    /// `wⁿ = dⁿ + (1−αf) qⁿ`, the displacement the stiffness sees at
    /// `n+1−αf` before the new acceleration is added, m (prescribed node:
    /// `(1−αf) sⁿ⁺¹ + αf sⁿ`).
    late: Vec<f64>,
    /// `αm Mᵢ + (1−αf)(1−γ) dt Cᵢ`, the weight of aⁿ in the right-hand side
    /// of a node with dashpots to ground only, kg.
    inertia: Vec<f64>,
    /// Whether the interior rows of the next step's right-hand side are
    /// already in `rhs` (computed by the last step's update, chunk by chunk).
    interior_ready: bool,
    /// The step's right-hand side, then `aⁿ⁺¹` (free nodes; one per chain
    /// node, so it and `a` trade buffers at the end of a step).
    rhs: Vec<f64>,
    /// Mesh values, for the observers' views.
    node_mass: Vec<f64>,
    node_damping: Vec<f64>,
    element_stiffness: Vec<f64>,
    solver: Factorization,
    contact: Option<ImplicitContact>,
    /// The schedule, the top boundary and the autodriller.
    operation: Operation,
    /// The drawworks block at tⁿ and tⁿ⁺¹.
    block_now: BlockMotion,
    block_next: BlockMotion,
    /// The RPM applied at tⁿ and tⁿ⁺¹ (for observers).
    rpm_now: f64,
    rpm_next: f64,
    /// A scheduled pressure gradient's nodal load (seed eq. 2).
    fluid_flow: Option<FluidFlowLoad>,
    /// A unilateral bit below a shock sub whose contact the step does not
    /// resolve: sub-cycled outside the system ([`subcycled`]).
    subcycled: Option<SubcycledBit>,
    /// `[torsion]`: the torsional field and the static WOB0 (N) its bit
    /// law sees beside the dynamic axial force.
    torsion: Option<(ImplicitTorsion, f64)>,
    /// `bit.model = "rgd"`: the bit–rock law on the free collar-bottom node
    /// and the torsional bit ([`rgd`]).
    rgd: Option<ImplicitRgd>,
}

/// Nodes updated at a time before their right-hand side rows are computed:
/// the chunk's arrays (about ten of them) fit the first-level cache.
const UPDATE_CHUNK: usize = 256;

/// The unilateral bit in the implicit step.
#[derive(Debug, Clone)]
struct ImplicitContact {
    law: BitContact,
    /// The bit's chain node (the collar bottom when lumped).
    index: usize,
    /// `z = S⁻¹ e_bit`, m/s² per N.
    influence: Vec<f64>,
    /// Fⁿ, N.
    force: f64,
    /// Largest |F − max(0, WOB0 + k_r δ + c_r δ̇)| after a step, N.
    worst_residual: f64,
    /// `[rop]`: the rock surface advanced by the drilled depth.
    surface: Option<DrilledSurface>,
}

impl ImplicitStepper {
    /// Starts from rest at static equilibrium, `u = 0`, at t = 0, with step
    /// `dt` (s) and high-frequency spectral radius `rho_infinity`.
    pub fn new(
        mesh: &Mesh,
        top: Top,
        bottom: Bottom,
        rock: RockSurface,
        dt: f64,
        rho_infinity: f64,
    ) -> Result<Self, ImplicitError> {
        Self::with_bit(mesh, top, bottom, rock, dt, rho_infinity, None)
    }

    /// As [`Self::new`], with the bit on a unilateral contact when `bit` is
    /// given (at rest on the rock with the static WOB0).
    pub fn with_bit(
        mesh: &Mesh,
        top: Top,
        bottom: Bottom,
        rock: RockSurface,
        dt: f64,
        rho_infinity: f64,
        bit: Option<BitContact>,
    ) -> Result<Self, ImplicitError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(ImplicitError::TimeStep(dt));
        }
        let params = GeneralizedAlpha::new(rho_infinity)?;
        let nodes = mesh.nodes();
        // Below a shock sub, a bit the step does not resolve is sub-cycled:
        // the system is then the bonded shock-sub chain.
        let subcycled = match (bottom, bit) {
            (Bottom::ShockSub { stiffness, damping }, Some(law)) => {
                let substeps = crate::substeps_for(dt, law.mass, law.rock_stiffness + stiffness);
                (substeps > 1).then(|| SubcycledBit::new(law, stiffness, damping, substeps))
            }
            _ => None,
        };
        let bit = if subcycled.is_some() { None } else { bit };
        let chain = Chain::new(mesh, top, bottom, bit);
        let size = chain.len();
        let free = if bottom == Bottom::Rigid && bit.is_none() { nodes - 1 } else { size };
        let (diagonal, off_diagonal) = chain.effective_matrix(params.effective_weights(dt), free);
        let solver = Factorization::new(LinearSolver::default(), &diagonal, &off_diagonal)
            .map_err(|source| ImplicitError::Singular { dt, source })?;
        let contact = bit.map(|law| ImplicitContact {
            law,
            index: size - 1,
            influence: vec![0.0; free],
            force: law.static_wob,
            worst_residual: 0.0,
            surface: None,
        });
        let mut stepper = ImplicitStepper {
            dt,
            step: 0,
            origin_step: 0,
            time_origin: 0.0,
            params,
            top,
            bottom,
            rock,
            rock_now: RockMotion::of(&rock, 0.0),
            rock_next: RockMotion::of(&rock, dt),
            nodes,
            free,
            chain,
            d: vec![0.0; size],
            v: vec![0.0; size],
            a: vec![0.0; size],
            late: vec![0.0; size],
            inertia: vec![0.0; size],
            interior_ready: false,
            rhs: vec![0.0; size],
            node_mass: mesh.node_mass.clone(),
            node_damping: mesh.node_damping.clone(),
            element_stiffness: mesh.element_stiffness.clone(),
            solver,
            contact,
            operation: Operation::default(),
            block_now: BlockMotion::default(),
            block_next: BlockMotion::default(),
            rpm_now: 0.0,
            rpm_next: 0.0,
            fluid_flow: None,
            subcycled,
            torsion: None,
            rgd: None,
        };
        stepper.set_influence();
        stepper.set_prescribed(stepper.rock_now);
        stepper.set_inertia();
        stepper.start_from_equilibrium();
        Ok(stepper)
    }

    /// Solves each step with `kind` (refactorises now; the default is
    /// [`LinearSolver::Partitioned`]).
    pub fn with_linear_solver(mut self, kind: LinearSolver) -> Result<Self, ImplicitError> {
        if kind != self.solver.kind() {
            let (diagonal, off_diagonal) = self.system_matrix(self.dt);
            let dt = self.dt;
            self.solver = Factorization::new(kind, &diagonal, &off_diagonal)
                .map_err(|source| ImplicitError::Singular { dt, source })?;
            self.set_influence();
        }
        Ok(self)
    }

    /// Lets a unilateral bit drill: the rock surface advances by the drilled
    /// depth less the fed length ([`DrilledSurface`]). No effect when bonded.
    pub fn with_drilling(mut self, drilling: Option<Drilling>) -> Self {
        if let Some(bit) = self.subcycled.as_mut() {
            bit.surface = drilling.map(DrilledSurface::new);
        }
        if let Some(contact) = self.contact.as_mut() {
            contact.surface = drilling.map(DrilledSurface::new);
        }
        self
    }

    /// Applies a scheduled pressure gradient's fluid-flow load (seed eq. 2,
    /// [`FluidFlowLoad`]) at every step, at n+1−αf like any external
    /// force; none when `None`.
    pub fn with_fluid_flow(mut self, load: Option<FluidFlowLoad>) -> Self {
        self.fluid_flow = load.filter(|l| l.nodes() == self.nodes);
        self
    }

    /// Applies `operation` from the current level on: the scheduled
    /// excitation, the moving block or the autodriller, a fixed or
    /// velocity-driven top (its row of the system decoupled and its motion
    /// prescribed, like a rigid bottom's: one refactorisation).
    pub fn with_operation(mut self, operation: Operation) -> Result<Self, ImplicitError> {
        self.operation = operation;
        let (now, next) = (self.time(), self.time_of(self.step + 1));
        (self.rock_now, self.rpm_now) = self.operation.rock_and_rpm(&self.rock, now);
        (self.rock_next, self.rpm_next) = self.operation.rock_and_rpm(&self.rock, next);
        self.block_now = self.operation.scheduled_block(now);
        self.block_next = self.operation.scheduled_block(next);
        if self.operation.top_prescribed() {
            let (diagonal, off_diagonal) = self.system_matrix(self.dt);
            let dt = self.dt;
            self.solver
                .refactorize(&diagonal, &off_diagonal)
                .map_err(|source| ImplicitError::Singular { dt, source })?;
            self.set_influence();
            self.d[0] = self.block_now.position;
            self.v[0] = self.block_now.velocity;
        }
        self.set_prescribed(self.rock_now);
        self.start_from_equilibrium();
        self.drive_block();
        Ok(self)
    }

    /// Adds the torsional field on `mesh` (`[torsion]`, [`torsion`]),
    /// started in the static state of rotation at the set speed of the
    /// current level under the static WOB `static_wob` (N); call after
    /// [`Self::with_operation`].
    pub fn with_torsion(
        mut self,
        mesh: &TorsionalMesh,
        setup: TorsionSetup,
        static_wob: f64,
    ) -> Result<Self, ImplicitError> {
        let speed = self.operation.rpm(self.time()) * RPM_TO_RAD_PER_S;
        let field = ImplicitTorsion::new(mesh, setup, self.params, self.dt, speed, static_wob)?;
        self.torsion = Some((field, static_wob));
        Ok(self)
    }

    /// Puts the bit under the RGD law ([`rgd`], [`crate::rgd`]) in steady
    /// drilling at the current level: WOB `static_wob` (N), the frame's
    /// feed `feed_rate` V₀ (m/s, the law's steady rate of penetration at the
    /// torsional field's speed), the bit's past the steady motion. The
    /// collar-bottom node becomes free and carries the bit (a rigid bottom
    /// without a unilateral bit is assumed: the law is the contact); one
    /// factorisation. Call after [`Self::with_torsion`] (without it, no
    /// effect).
    pub fn with_rgd(mut self, law: RgdLaw, static_wob: f64, feed_rate: f64) -> Result<Self, ImplicitError> {
        let Some((field, _)) = self.torsion.as_ref() else { return Ok(self) };
        let (angle, omega) = field.bit_levels();
        let last = self.nodes - 1;
        self.free = self.chain.len();
        let (diagonal, off_diagonal) = self.system_matrix(self.dt);
        let dt = self.dt;
        self.solver = Factorization::new(self.solver.kind(), &diagonal, &off_diagonal)
            .map_err(|source| ImplicitError::Singular { dt, source })?;
        // The node is no longer the rock's: it starts at its static place.
        (self.d[last], self.v[last]) = (0.0, 0.0);
        let drilling = RgdDrilling::steady(law, static_wob, feed_rate, self.time(), dt, angle, omega);
        self.rgd = Some(ImplicitRgd { drilling, influence: vec![0.0; self.free] });
        self.set_influence();
        self.start_from_equilibrium();
        Ok(self)
    }

    /// The RGD law's state at the current level, if any.
    pub fn rgd(&self) -> Option<&RgdDrilling> {
        self.rgd.as_ref().map(|r| &r.drilling)
    }

    /// The torsional field's angles φⁿ (rad), if any.
    pub fn torsion_angles(&self) -> Option<&[f64]> {
        self.torsion.as_ref().map(|(field, _)| field.angles())
    }

    /// The torsional field's step from tⁿ, under the axial field's WOB at
    /// tⁿ: the contact force of a unilateral bit, else WOB0 less the
    /// dynamic axial force at the collar bottom.
    fn advance_torsion(&mut self) {
        let Some(static_wob) = self.torsion.as_ref().map(|(_, w)| *w) else { return };
        let wob = match self.bit_view() {
            Some(bit) => bit.contact_force,
            None => static_wob - self.view().end_forces().bottom,
        };
        let (t, dt) = (self.time(), self.dt);
        let rpm = |time: f64| self.operation.rpm(time) * RPM_TO_RAD_PER_S;
        let set = SetSpeeds { now: rpm(t), mid: rpm(t + 0.5 * dt), next: rpm(t + dt) };
        let params = self.params;
        if let Some((field, _)) = self.torsion.as_mut() {
            field.advance(params, t, set, wob);
        }
    }

    /// The autodriller's block at tⁿ⁺¹ from level n (none: the schedule's).
    fn drive_block(&mut self) {
        let (t, dt) = (self.time(), self.dt);
        if let Some(next) = self.operation.drive(t, self.d[0], self.v[0], self.block_now, dt) {
            self.block_next = next;
        }
    }

    /// The effective matrix at step `dt`, with a prescribed top's row
    /// decoupled (its diagonal the node mass, so `a₀ = r₀/M₀`).
    fn system_matrix(&self, dt: f64) -> (Vec<f64>, Vec<f64>) {
        let (mut diagonal, mut off_diagonal) =
            self.chain.effective_matrix(self.params.effective_weights(dt), self.free);
        if self.operation.top_prescribed() {
            diagonal[0] = self.chain.mass[0];
            if let Some(first) = off_diagonal.first_mut() {
                *first = 0.0;
            }
        }
        (diagonal, off_diagonal)
    }

    pub fn dt(&self) -> f64 {
        self.dt
    }

    pub fn step_index(&self) -> u64 {
        self.step
    }

    /// Time of the current level, s.
    pub fn time(&self) -> f64 {
        self.time_of(self.step)
    }

    /// Time of level `step`, s.
    fn time_of(&self, step: u64) -> f64 {
        self.time_origin + (step - self.origin_step) as f64 * self.dt
    }

    /// String nodes (the bit body not counted).
    pub fn nodes(&self) -> usize {
        self.nodes
    }

    pub fn parameters(&self) -> GeneralizedAlpha {
        self.params
    }

    /// Current displacements dⁿ of the string's nodes, m.
    pub fn displacement(&self) -> &[f64] {
        &self.d[..self.nodes]
    }

    /// Current velocities vⁿ of the string's nodes, m/s.
    pub fn velocity(&self) -> &[f64] {
        &self.v[..self.nodes]
    }

    /// Unilateral contact: the largest residual of the contact law after a
    /// step so far, N (rounding only: the contact is solved exactly).
    pub fn contact_residual(&self) -> Option<f64> {
        self.contact.as_ref().map(|c| c.worst_residual)
    }

    /// The effective matrix `S` on the free nodes, (diagonal, super-diagonal),
    /// kg: what the stepper factorises (for benches and checks).
    pub fn effective_matrix(&self) -> (Vec<f64>, Vec<f64>) {
        self.system_matrix(self.dt)
    }

    /// Changes the step size: one numeric refactorisation (the symbolic
    /// analysis is kept); the state carries over.
    pub fn set_time_step(&mut self, dt: f64) -> Result<(), ImplicitError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(ImplicitError::TimeStep(dt));
        }
        let (diagonal, off_diagonal) = self.system_matrix(dt);
        self.solver.refactorize(&diagonal, &off_diagonal).map_err(|source| ImplicitError::Singular { dt, source })?;
        // Later levels are tⁿ + k·dt.
        self.time_origin = self.time();
        self.origin_step = self.step;
        if let (Some(bit), Bottom::ShockSub { stiffness, .. }) = (self.subcycled.as_mut(), self.bottom) {
            let substeps = crate::substeps_for(dt, bit.law.mass, bit.law.rock_stiffness + stiffness).max(1);
            bit.set_time_step(self.dt, dt, substeps);
        }
        self.dt = dt;
        (self.rock_next, self.rpm_next) = self.operation.rock_and_rpm(&self.rock, self.time_of(self.step + 1));
        self.block_next = match self.operation.autodriller {
            Some(_) => {
                BlockMotion { position: self.block_now.position + dt * self.block_next.velocity, ..self.block_next }
            }
            None => self.operation.scheduled_block(self.time_of(self.step + 1)),
        };
        if let Some((field, _)) = self.torsion.as_mut() {
            field.set_time_step(self.params, dt)?;
        }
        self.set_influence();
        self.set_inertia();
        self.set_predictor();
        Ok(())
    }

    /// A free initial displacement at rest (the prescribed node keeps s(t)).
    pub fn set_initial_displacement(&mut self, shape: &[f64]) {
        let free = self.free.min(self.nodes);
        self.d[..free].copy_from_slice(&shape[..free]);
        self.v.iter_mut().take(free).for_each(|v| *v = 0.0);
        self.start_from_equilibrium();
    }

    /// Any initial displacement and velocity of the free string nodes.
    pub fn set_initial_state(&mut self, displacement: &[f64], velocity: &[f64]) {
        let free = self.free.min(self.nodes);
        self.d[..free].copy_from_slice(&displacement[..free]);
        self.v[..free].copy_from_slice(&velocity[..free]);
        self.start_from_equilibrium();
    }

    /// The mechanical energy `½ vᵀ M v + ½ dᵀ K d` (rig and shock-sub springs
    /// and a bit's contact potential included, the rock at rest), J.
    /// Undamped and unforced, the trapezoidal rule (ρ∞ = 1) conserves it;
    /// with ρ∞ < 1 it never exceeds its initial value from a start with
    /// velocity only, but from an initial displacement with modes at
    /// ω dt ≫ 1 it overshoots for a few steps (the method's start-up
    /// overshoot) before it decays.
    pub fn energy(&self) -> f64 {
        let contact = self
            .contact
            .as_ref()
            .map_or(0.0, |c| c.law.potential(self.d[c.index] - shifted(&c.surface, self.rock_now).displacement));
        self.chain.energy(&self.d, &self.v) + contact
    }

    /// Whether every node's displacement is finite.
    pub fn is_finite(&self) -> bool {
        self.d.iter().all(|v| v.is_finite())
    }

    /// One whole step.
    pub fn advance(&mut self) {
        self.prepare_step();
        self.complete_step();
    }

    /// The prescribed collar-bottom node follows the rock (rigid bottom).
    fn set_prescribed(&mut self, rock: RockMotion) {
        if self.free < self.nodes {
            let last = self.nodes - 1;
            self.d[last] = rock.displacement;
            self.v[last] = rock.velocity;
            self.a[last] = rock.acceleration;
        }
    }

    /// `z = S⁻¹ e_bit` for the current step size.
    fn set_influence(&mut self) {
        if let Some(contact) = self.contact.as_mut() {
            contact.influence.iter_mut().for_each(|z| *z = 0.0);
            contact.influence[contact.index] = 1.0;
            self.solver.solve_in_place(&mut contact.influence);
        }
        if let Some(rgd) = self.rgd.as_mut() {
            rgd.influence.iter_mut().for_each(|z| *z = 0.0);
            rgd.influence[self.nodes - 1] = 1.0;
            self.solver.solve_in_place(&mut rgd.influence);
        }
    }

    /// The method's aⁿ from the equation of motion at the current level.
    fn start_from_equilibrium(&mut self) {
        for i in 0..self.free {
            self.a[i] = self.equilibrium_acceleration(i);
        }
        if self.operation.top_prescribed() {
            self.a[0] = self.block_now.acceleration;
        }
        self.set_predictor();
    }

    /// `αm Mᵢ + (1−αf)(1−γ) dt Cᵢ` for the current step.
    fn set_inertia(&mut self) {
        let GeneralizedAlpha { alpha_m, alpha_f, gamma, .. } = self.params;
        let damping_lead = (1.0 - alpha_f) * (1.0 - gamma) * self.dt;
        for ((w, m), c) in self.inertia.iter_mut().zip(&self.chain.mass).zip(&self.chain.ground_damping) {
            *w = alpha_m * m + damping_lead * c;
        }
    }

    /// `qⁿ = dt vⁿ + dt² (½ − β) aⁿ` and `wⁿ = dⁿ + (1−αf) qⁿ` on the free nodes.
    fn set_predictor(&mut self) {
        self.interior_ready = false;
        let (dt, half_dt2) = (self.dt, self.dt * self.dt * (0.5 - self.params.beta));
        let late = 1.0 - self.params.alpha_f;
        for i in 0..self.free {
            self.late[i] = self.d[i] + late * (dt * self.v[i] + half_dt2 * self.a[i]);
        }
        self.prescribe_top_late();
    }

    /// A prescribed top's displacement at n+1−αf, `(1−αf) z_dⁿ⁺¹ + αf z_dⁿ`,
    /// for its neighbour's spring.
    fn prescribe_top_late(&mut self) {
        if self.operation.top_prescribed() {
            let alpha_f = self.params.alpha_f;
            self.late[0] = (1.0 - alpha_f) * self.block_next.position + alpha_f * self.block_now.position;
        }
    }

    /// External force on chain node i at a rock state, block state and
    /// contact force, N: the bonded shock sub's [`Bottom::rock_force`] on the
    /// collar bottom, `−(F − WOB0)` on a unilateral bit, the moving block's
    /// `k z_d + c_r ż_d` through the rig on node 0, zero elsewhere; `ahead`
    /// (s) past tⁿ for a sub-cycled bit's extrapolation.
    fn external_force(&self, i: usize, rock: RockMotion, block: BlockMotion, contact_force: f64, ahead: f64) -> f64 {
        let drawworks =
            if i == 0 { self.top.stiffness * block.position + self.top.damping * block.velocity } else { 0.0 };
        drawworks
            + match &self.contact {
                Some(c) if i == c.index => c.law.static_wob - contact_force,
                Some(_) => 0.0,
                None if i == self.nodes - 1 => match &self.subcycled {
                    // The shock sub's far end is the sub-cycled bit, from its
                    // level n (`ahead` later, extrapolated linearly).
                    Some(bit) => self.bottom.rock_force(bit.anchor(self.dt, ahead)),
                    None => self.bottom.rock_force(rock),
                },
                None => 0.0,
            }
    }

    /// The equation of motion at tⁿ solved for chain node i's acceleration, m/s².
    fn equilibrium_acceleration(&self, i: usize) -> f64 {
        let force = self.contact.as_ref().map_or(0.0, |c| c.force);
        let restoring = self.chain.restoring_force(|j| self.d[j], |j| self.v[j], i);
        let fluid_flow = match &self.fluid_flow {
            Some(load) if i < self.nodes => load.force(i, load.gradient(self.time())),
            _ => 0.0,
        };
        let law = match &self.rgd {
            // The law's WOB at tⁿ about the static one.
            Some(rgd) if i == self.nodes - 1 => rgd.drilling.static_wob - rgd.drilling.last.wob,
            _ => 0.0,
        };
        (self.external_force(i, self.rock_now, self.block_now, force, 0.0) + fluid_flow + law - restoring)
            / self.chain.mass[i]
    }

    /// Rows `start..end` (interior string nodes, clipped to `1..nodes−1`) of
    /// the step's right-hand side `−(αm M + (1−αf)(1−γ) dt C) aⁿ − C vⁿ − K wⁿ`:
    /// element springs and dashpots to ground only.
    fn interior_rhs(&mut self, start: usize, end: usize) {
        interior_rhs(self.nodes, &self.chain, &self.late, &self.v, &self.a, &self.inertia, &mut self.rhs, start, end);
    }

    /// The step's right-hand side
    /// `r = F_{n+1−αf} − αm M aⁿ − C (vⁿ + (1−αf)(1−γ) dt aⁿ) − K wⁿ`, N,
    /// with `wⁿ = dⁿ + (1−αf) qⁿ` from [`Self::set_predictor`]; a unilateral
    /// bit's `(1−αf)(WOB0 − Fⁿ⁺¹)` follows the solve ([`Self::solve_contact`]).
    fn prepare_step(&mut self) {
        let n = self.nodes;
        let last = n - 1;
        let GeneralizedAlpha { alpha_m, alpha_f, gamma, .. } = self.params;
        let late = 1.0 - alpha_f;
        if !self.interior_ready {
            // (After a step the update has done this, chunk by chunk.)
            if self.free < n {
                self.late[last] = late * self.rock_next.displacement + alpha_f * self.rock_now.displacement;
            }
            self.interior_rhs(1, last);
        }
        // The chain's ends: node 0, the collar bottom and a bit body, when free.
        let lead = late * (1.0 - gamma) * self.dt;
        let force_now = self.contact.as_ref().map_or(0.0, |c| c.force);
        let ends = [0, last, self.chain.len() - 1];
        for (k, &i) in ends.iter().enumerate() {
            if i >= self.free || ends[..k].contains(&i) {
                continue;
            }
            if i == 0 && self.operation.top_prescribed() {
                self.rhs[0] = self.chain.mass[0] * self.block_next.acceleration;
                continue;
            }
            let external_now = self.external_force(i, self.rock_now, self.block_now, force_now, 0.0);
            let external_late = match &self.contact {
                Some(c) if i == c.index => alpha_f * external_now,
                _ => {
                    let external_next = self.external_force(i, self.rock_next, self.block_next, force_now, self.dt);
                    external_now + late * (external_next - external_now)
                }
            };
            let restoring = self.chain.restoring_force(|j| self.late[j], |j| self.v[j] + lead * self.a[j], i);
            self.rhs[i] = external_late - alpha_m * self.chain.mass[i] * self.a[i] - restoring;
        }
        if let Some(rgd) = &self.rgd {
            // The law's known part on the bit (module doc of [`rgd`]): W₀
            // less the old half of the split cutting force, αf W_cⁿ.
            let drilling = &rgd.drilling;
            let cutting_now = drilling.law.cutting_stiffness() / f64::from(drilling.law.parameters.blades)
                * drilling.last.depth.max(0.0);
            self.rhs[last] += drilling.static_wob - alpha_f * cutting_now;
        }
        // Seed eq. 2's load at n+1−αf on every free string node (the
        // schedule's gradient interpolated linearly across the step).
        if let Some(load) = &self.fluid_flow {
            let (now, next) = (load.gradient(self.time()), load.gradient(self.time_of(self.step + 1)));
            let gradient = now + late * (next - now);
            let start = usize::from(self.operation.top_prescribed());
            for i in start..self.free.min(self.nodes) {
                self.rhs[i] += load.force(i, gradient);
            }
        }
    }

    /// Unilateral contact: `Fⁿ⁺¹` and the new accelerations from the solve
    /// without it (`rhs` = x on entry): `aⁿ⁺¹ = x − (1−αf)(Fⁿ⁺¹ − WOB0) z`,
    /// with `Fⁿ⁺¹ = max(0, WOB0 + k_r δⁿ⁺¹ + c_r δ̇ⁿ⁺¹)` and δⁿ⁺¹, δ̇ⁿ⁺¹
    /// linear in the bit's `aⁿ⁺¹` (Newmark's update).
    fn solve_contact(&mut self) {
        let GeneralizedAlpha { alpha_f, gamma, beta, .. } = self.params;
        let dt = self.dt;
        let t = self.time();
        let Some(contact) = self.contact.as_mut() else { return };
        if let Some(surface) = contact.surface.as_mut() {
            // Drilled at Fⁿ over the step (at tⁿ's RPM): the surface at n+1.
            surface.drilling.rpm = self.operation.scheduled_rpm(t).unwrap_or(surface.drilling.rpm);
            surface.advance(contact.force, dt);
        }
        let rock = shifted(&contact.surface, self.rock_next);
        let (b, law) = (contact.index, contact.law);
        // δⁿ⁺¹ = (dⁿ + qⁿ − sⁿ⁺¹) + β dt² aⁿ⁺¹,  δ̇ⁿ⁺¹ = (vⁿ + (1−γ) dt aⁿ − ṡⁿ⁺¹) + γ dt aⁿ⁺¹.
        let predictor = dt * self.v[b] + dt * dt * (0.5 - beta) * self.a[b];
        let penetration = self.d[b] + predictor - rock.displacement;
        let rate = self.v[b] + (1.0 - gamma) * dt * self.a[b] - rock.velocity;
        let (x, z, share) = (self.rhs[b], contact.influence[b], 1.0 - alpha_f);
        let base = law.static_wob + law.rock_stiffness * penetration + law.rock_damping * rate;
        let slope = law.rock_stiffness * beta * dt * dt + law.rock_damping * gamma * dt;
        // The contact branch F = base + slope (x − share (F − WOB0) z); z > 0
        // (S is positive definite), so when it is tensile flight is the root.
        let force = ((base + slope * (x + share * law.static_wob * z)) / (1.0 + slope * share * z)).max(0.0);
        let correction = share * (force - law.static_wob);
        for (a, z) in self.rhs[..self.free].iter_mut().zip(&contact.influence) {
            *a -= correction * z;
        }
        let acceleration = self.rhs[b];
        let law_force =
            law.contact_force(penetration + beta * dt * dt * acceleration, rate + gamma * dt * acceleration);
        contact.worst_residual = contact.worst_residual.max((force - law_force).abs());
        contact.force = force;
    }

    /// Solves for `aⁿ⁺¹` and updates `d = dⁿ + qⁿ + β dt² aⁿ⁺¹`,
    /// `v = vⁿ + dt ((1−γ) aⁿ + γ aⁿ⁺¹)` and the next predictor: level n+1
    /// becomes current.
    fn complete_step(&mut self) {
        if self.rgd.is_some() {
            self.solver.solve_in_place(&mut self.rhs[..self.free]);
            self.solve_rgd();
        } else {
            self.advance_torsion();
            self.solver.solve_in_place(&mut self.rhs[..self.free]);
            self.solve_contact();
        }
        let (collar_now, rocks, t) = (self.d[self.nodes - 1], (self.rock_now, self.rock_next), self.time());
        self.step += 1;
        self.rock_now = self.rock_next;
        self.rpm_now = self.rpm_next;
        (self.rock_next, self.rpm_next) = self.operation.rock_and_rpm(&self.rock, self.time_of(self.step + 1));
        self.block_now = self.block_next;
        self.block_next = self.operation.scheduled_block(self.time_of(self.step + 1));
        let GeneralizedAlpha { alpha_f, .. } = self.params;
        if self.free < self.nodes {
            let last = self.nodes - 1;
            self.late[last] = (1.0 - alpha_f) * self.rock_next.displacement + alpha_f * self.rock_now.displacement;
        }
        // Chunk by chunk, so the next step's interior rows read what the
        // update just wrote from the first-level cache: a row is ready once
        // its right neighbour is updated.
        let free = self.free;
        let mut start = 0;
        while start < free {
            let end = (start + UPDATE_CHUNK).min(free);
            self.update(start, end);
            if start == 0 && self.operation.top_prescribed() {
                // The prescribed top's exact motion, not Newmark's.
                (self.d[0], self.v[0], self.rhs[0]) =
                    (self.block_now.position, self.block_now.velocity, self.block_now.acceleration);
                self.prescribe_top_late();
            }
            // The next right-hand side goes into aⁿ's buffer (consumed by the
            // update), from aⁿ⁺¹ in `rhs`; the two trade places below.
            let rows = (start.saturating_sub(1), if end == free { free } else { end - 1 });
            interior_rhs(
                self.nodes,
                &self.chain,
                &self.late,
                &self.v,
                &self.rhs,
                &self.inertia,
                &mut self.a,
                rows.0,
                rows.1,
            );
            start = end;
        }
        std::mem::swap(&mut self.a, &mut self.rhs);
        self.set_prescribed(self.rock_now);
        self.interior_ready = true;
        if let Some(bit) = self.subcycled.as_mut() {
            let rpm = self.operation.scheduled_rpm(t);
            bit.advance((collar_now, self.d[self.nodes - 1]), rocks, self.dt, rpm);
        }
        let time = self.time_of(self.step);
        if let (Some(rgd), Some((field, _))) = (self.rgd.as_mut(), self.torsion.as_ref()) {
            let last = self.nodes - 1;
            rgd.record(time, (self.d[last], self.v[last]), field.bit_levels());
        }
        self.drive_block();
    }

    /// The RGD law's step (module doc of [`rgd`]): with the axial solve
    /// without the law's load in `rhs`, the torsional field's step with the
    /// law solved inside its bit solve, then the axial load along the
    /// influence column. A delay the history cannot give stops the run
    /// ([`Stepper::failure`]) with the bit's level not finite.
    fn solve_rgd(&mut self) {
        let params = self.params;
        let GeneralizedAlpha { beta, .. } = params;
        let (t, dt, last) = (self.time(), self.dt, self.nodes - 1);
        let time_next = self.time_of(self.step + 1);
        let rpm = |time: f64| self.operation.rpm(time) * RPM_TO_RAD_PER_S;
        let set = SetSpeeds { now: rpm(t), mid: rpm(t + 0.5 * dt), next: rpm(t + dt) };
        let (Some(rgd), Some((field, _))) = (self.rgd.as_mut(), self.torsion.as_mut()) else { return };
        let axial = AxialResponse {
            predicted: rgd.drilling.feed_rate * time_next
                + self.d[last]
                + dt * self.v[last]
                + dt * dt * (0.5 - beta) * self.a[last]
                + beta * dt * dt * self.rhs[last],
            compliance: beta * dt * dt * rgd.influence[last],
        };
        let mut outcome = None;
        field.advance_with(params, set, |bit| match rgd.solve(params, time_next, axial, bit) {
            Ok((step, load)) => {
                outcome = Some(Ok((step, load)));
                (step.tob, step.stick)
            }
            Err(error) => {
                outcome = Some(Err(error));
                (f64::NAN, false)
            }
        });
        match outcome {
            Some(Ok((step, load))) => {
                for (a, z) in self.rhs[..self.free].iter_mut().zip(&rgd.influence) {
                    *a -= load * z;
                }
                rgd.drilling.last = step;
            }
            Some(Err(error)) => {
                rgd.drilling.failure = Some(error);
                self.rhs[last] = f64::NAN;
            }
            None => {}
        }
    }

    /// The bit's sub-steps per string step (1 when it is in the system).
    pub fn bit_substeps(&self) -> u32 {
        self.subcycled.as_ref().map_or(1, |b| b.substeps)
    }

    /// The Newmark update of free nodes `start..end` with `aⁿ⁺¹` in `rhs`:
    /// `d += dt vⁿ + dt² (½ − β) aⁿ + β dt² aⁿ⁺¹`, `v += dt ((1−γ) aⁿ + γ aⁿ⁺¹)`,
    /// and the next `w = d + (1−αf)(dt v + dt² (½ − β) aⁿ⁺¹)`; `aⁿ⁺¹` stays
    /// in `rhs` (the buffers trade places after the step).
    fn update(&mut self, start: usize, end: usize) {
        let GeneralizedAlpha { alpha_f, gamma, beta, .. } = self.params;
        let dt = self.dt;
        let (beta_dt2, old_weight, new_weight) = (beta * dt * dt, (1.0 - gamma) * dt, gamma * dt);
        let (half_dt2, late) = (dt * dt * (0.5 - beta), 1.0 - alpha_f);
        let (d, v, a) = (&mut self.d[start..end], &mut self.v[start..end], &self.a[start..end]);
        let (w, new) = (&mut self.late[start..end], &self.rhs[start..end]);
        for i in 0..new.len() {
            d[i] += dt * v[i] + half_dt2 * a[i] + beta_dt2 * new[i];
            v[i] += old_weight * a[i] + new_weight * new[i];
            w[i] = d[i] + late * (dt * v[i] + half_dt2 * new[i]);
        }
    }

    /// The unilateral bit at the current level.
    fn bit_view(&self) -> Option<BitView> {
        if let Some(bit) = &self.subcycled {
            let last = self.nodes - 1;
            return Some(bit.view(self.dt, (self.d[last], self.v[last]), shifted(&bit.surface, self.rock_now)));
        }
        self.contact.as_ref().map(|c| BitView {
            displacement: self.d[c.index],
            velocity: self.v[c.index],
            acceleration: self.equilibrium_acceleration(c.index),
            contact_force: c.force,
            in_contact: c.force > 0.0,
            drilled_depth: c.surface.map_or(0.0, |s| s.drilled),
            substeps: None,
            levels: None,
            energy: None,
        })
    }
}

// ---- state persistence (checkpoints): one function, every time level ----

impl Persist for ImplicitStepper {
    /// The state between two steps (level n current, before
    /// [`Stepper::prepare`]): the step index and time origin, dⁿ, vⁿ, aⁿ,
    /// the predictor wⁿ, the right-hand side rows the last update already
    /// computed (and whether it did), the bit's contact force, its worst
    /// residual, the drilled surface, the block's levels, the applied RPMs
    /// and the autodriller's state. The factorisation, the influence
    /// column and the inertia weights depend on dt only (checked equal);
    /// the rock motion at n and n+1 is recomputed from the config's rock
    /// surface at the same times (the same bits).
    fn persist(&mut self, state: &mut dyn StateVisitor) -> Result<(), StateError> {
        state.constant("dt", self.dt)?;
        state.u64("step", &mut self.step)?;
        state.u64("origin_step", &mut self.origin_step)?;
        state.f64("time_origin", &mut self.time_origin)?;
        state.f64s("d", &mut self.d)?;
        state.f64s("v", &mut self.v)?;
        state.f64s("a", &mut self.a)?;
        state.f64s("late", &mut self.late)?;
        state.f64s("rhs", &mut self.rhs)?;
        state.bool("interior_ready", &mut self.interior_ready)?;
        if let Some(contact) = self.contact.as_mut() {
            let mut values = [contact.force, contact.worst_residual];
            state.f64s("bit/force_worst_residual", &mut values)?;
            [contact.force, contact.worst_residual] = values;
            persist_surface(state, &mut contact.surface)?;
        }
        if let Some(bit) = self.subcycled.as_mut() {
            bit.persist(state)?;
        }
        if let Some((field, _)) = self.torsion.as_mut() {
            field.persist(state)?;
        }
        if let Some(rgd) = self.rgd.as_mut() {
            rgd.persist(state)?;
        }
        let mut unused = crate::operation::BlockMotion::default();
        crate::operation::persist_operation(
            state,
            &mut self.operation,
            [&mut unused, &mut self.block_now, &mut self.block_next],
            [&mut self.rpm_now, &mut self.rpm_next],
        )?;
        self.rock_now = self.operation.rock(&self.rock, self.time_of(self.step));
        self.rock_next = self.operation.rock(&self.rock, self.time_of(self.step + 1));
        Ok(())
    }
}

/// Rows `start..end` (interior string nodes, clipped to `1..nodes−1`, of a
/// string of `nodes`) of the step's right-hand side
/// `−(αm M + (1−αf)(1−γ) dt C) a − C v − K w` into `rhs`, from the accelerations `a`: element springs and dashpots to
/// ground only (`inertia` holds the first bracket).
#[allow(clippy::too_many_arguments)]
fn interior_rhs(
    nodes: usize,
    chain: &Chain,
    late: &[f64],
    v: &[f64],
    a: &[f64],
    inertia: &[f64],
    rhs: &mut [f64],
    start: usize,
    end: usize,
) {
    let (start, end) = (start.max(1), end.min(nodes - 1));
    if start >= end {
        return;
    }
    let (w, k) = (late, &chain.link_spring);
    let (w_left, w_centre, w_right) = (&w[start - 1..end - 1], &w[start..end], &w[start + 1..end + 1]);
    let (k_left, k_right) = (&k[start - 1..end - 1], &k[start..end]);
    let (v, a) = (&v[start..end], &a[start..end]);
    let (inertia, damping) = (&inertia[start..end], &chain.ground_damping[start..end]);
    let rhs = &mut rhs[start..end];
    for j in 0..rhs.len() {
        let spring = k_left[j] * (w_centre[j] - w_left[j]) + k_right[j] * (w_centre[j] - w_right[j]);
        rhs[j] = -inertia[j] * a[j] - damping[j] * v[j] - spring;
    }
}

impl Stepper for ImplicitStepper {
    fn step_index(&self) -> u64 {
        self.step
    }

    fn dt(&self) -> f64 {
        self.dt
    }

    fn time(&self) -> f64 {
        ImplicitStepper::time(self)
    }

    /// The step's right-hand side (level n's rates need nothing more).
    fn prepare(&mut self) {
        self.prepare_step();
    }

    fn view(&self) -> StateView<'_> {
        StateView {
            step: self.step,
            time: self.time(),
            dt: self.dt,
            u: &self.d[..self.nodes],
            rates: Rates::Equilibrium { velocity: &self.v[..self.nodes] },
            top: self.top,
            bottom: self.bottom,
            rock: self.contact.as_ref().map_or(self.rock_now, |c| shifted(&c.surface, self.rock_now)),
            node_mass: &self.node_mass,
            node_damping: &self.node_damping,
            element_stiffness: &self.element_stiffness,
            bit: self.bit_view(),
            operation: self.operation.view(self.time(), self.block_now, self.rpm_now),
            torsion: self.torsion.as_ref().map(|(field, _)| field.view()),
            rgd: self.rgd.as_ref().map(|rgd| rgd.drilling.view(self.time(), self.d[self.nodes - 1])),
        }
    }

    fn newest(&self) -> (u64, &[f64]) {
        (self.step, &self.d)
    }

    fn complete(&mut self) {
        self.complete_step();
    }

    fn contact_residual(&self) -> Option<f64> {
        ImplicitStepper::contact_residual(self)
    }

    fn failure(&self) -> Option<String> {
        self.rgd.as_ref().and_then(|rgd| rgd.drilling.failure).map(|error| error.to_string())
    }
}
