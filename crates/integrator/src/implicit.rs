//! The implicit stepper: generalized-α ([`crate::alpha`]) on the same
//! lumped-mass mesh and boundary conditions as the explicit scheme,
//! unconditionally stable at any step.
//!
//! `M ü + C u̇ + K u = F(t)` with M, C diagonal (lumped node masses and
//! damping, the rig mass M and dashpot c_r at node 0, the shock-sub dashpot
//! c_s at the collar bottom) and K tridiagonal (element springs EA/dx, the
//! rig spring k at node 0, the shock-sub spring K at the collar bottom). The
//! shock sub drives the collar bottom with `F = K s(t) + c_s ṡ(t)`. A rigid
//! bottom is a prescribed displacement `u(L) = s(t)`, handled exactly by
//! partitioning: the collar-bottom node is not an unknown, its displacement,
//! velocity and acceleration are `s, ṡ, s̈` at every level, and its spring
//! to the free node above moves to the right-hand side.
//!
//! Each step solves `S a_{n+1} = r` with the effective matrix
//! `S = (1−αm) M + (1−αf) γ dt C + (1−αf) β dt² K` (symmetric positive
//! definite: M > 0), factorised once per step size with faer
//! ([`crate::cholesky`]); nothing is allocated per step. Observers see
//! `dⁿ`, `vⁿ` and the acceleration that satisfies the equation of motion at
//! tⁿ, `M⁻¹(F − C vⁿ − K dⁿ)`, computed on demand for the nodes they probe
//! ([`Rates::Equilibrium`]) — second order at tⁿ itself (the method's own
//! `aⁿ` approximates ü at `tⁿ + (αm − αf) dt`).

use crate::alpha::{AlphaError, GeneralizedAlpha};
use crate::boundary::{spring_force, Bottom, RockMotion, RockSurface, Top};
use crate::cholesky::{FactorizationError, SparseCholesky};
use crate::run::Stepper;
use crate::state::{Rates, StateView};
use bitbounce_mesh::Mesh;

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
    /// Unknowns per step: every node (shock sub) or all but the collar bottom (rigid).
    free: usize,
    /// dⁿ, vⁿ and the method's aⁿ, one per node (the prescribed node's: s, ṡ, s̈).
    d: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    /// The predictor `qⁿ = dt vⁿ + dt² (½ − β) aⁿ`, m (free nodes).
    predictor: Vec<f64>,
    /// `wⁿ = dⁿ + (1−αf) qⁿ`, the displacement the stiffness sees at
    /// `n+1−αf` before the new acceleration is added, m (prescribed node:
    /// `(1−αf) sⁿ⁺¹ + αf sⁿ`).
    late: Vec<f64>,
    /// `αm Mᵢ + (1−αf)(1−γ) dt Cᵢ`, the weight of aⁿ in the right-hand side, kg.
    inertia: Vec<f64>,
    /// The step's right-hand side, then `aⁿ⁺¹` (free nodes).
    rhs: Vec<f64>,
    /// Node mass with the rig mass at node 0 and node damping with the
    /// boundary dashpots: kg, N·s/m.
    mass: Vec<f64>,
    damping: Vec<f64>,
    /// Mesh values, for the end forces and the effective matrix.
    node_mass: Vec<f64>,
    node_damping: Vec<f64>,
    element_stiffness: Vec<f64>,
    /// Shock-sub spring at the collar bottom, N/m (0 for a rigid bottom).
    bottom_spring: f64,
    solver: SparseCholesky,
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
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(ImplicitError::TimeStep(dt));
        }
        let params = GeneralizedAlpha::new(rho_infinity)?;
        let n = mesh.nodes();
        let last = n - 1;
        let (free, bottom_spring, bottom_dashpot) = match bottom {
            Bottom::Rigid => (n - 1, 0.0, 0.0),
            Bottom::ShockSub { damping, .. } => (n, bottom.spring(), damping),
        };
        let mut mass = mesh.node_mass.clone();
        let mut damping = mesh.node_damping.clone();
        mass[0] += top.mass;
        damping[0] += top.damping;
        damping[last] += bottom_dashpot;
        let (diagonal, off_diagonal) =
            effective_matrix(&params, dt, &mass, &damping, &mesh.element_stiffness, top.stiffness, bottom_spring, free);
        let solver =
            SparseCholesky::new(&diagonal, &off_diagonal).map_err(|source| ImplicitError::Singular { dt, source })?;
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
            free,
            d: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            predictor: vec![0.0; n],
            late: vec![0.0; n],
            inertia: vec![0.0; n],
            rhs: vec![0.0; free],
            mass,
            damping,
            node_mass: mesh.node_mass.clone(),
            node_damping: mesh.node_damping.clone(),
            element_stiffness: mesh.element_stiffness.clone(),
            bottom_spring,
            solver,
        };
        stepper.set_prescribed(stepper.rock_now);
        stepper.set_inertia();
        stepper.start_from_equilibrium();
        Ok(stepper)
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

    pub fn nodes(&self) -> usize {
        self.d.len()
    }

    pub fn parameters(&self) -> GeneralizedAlpha {
        self.params
    }

    /// Current displacements dⁿ, m.
    pub fn displacement(&self) -> &[f64] {
        &self.d
    }

    /// Current velocities vⁿ, m/s.
    pub fn velocity(&self) -> &[f64] {
        &self.v
    }

    /// The effective matrix `S` on the free nodes, (diagonal, super-diagonal),
    /// kg: what the stepper factorises (for benches and checks).
    pub fn effective_matrix(&self) -> (Vec<f64>, Vec<f64>) {
        effective_matrix(
            &self.params,
            self.dt,
            &self.mass,
            &self.damping,
            &self.element_stiffness,
            self.top.stiffness,
            self.bottom_spring,
            self.free,
        )
    }

    /// Changes the step size: one numeric refactorisation (the symbolic
    /// analysis is kept); the state carries over.
    pub fn set_time_step(&mut self, dt: f64) -> Result<(), ImplicitError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(ImplicitError::TimeStep(dt));
        }
        let old_dt = std::mem::replace(&mut self.dt, dt);
        let (diagonal, off_diagonal) = self.effective_matrix();
        self.dt = old_dt;
        self.solver.refactorize(&diagonal, &off_diagonal).map_err(|source| ImplicitError::Singular { dt, source })?;
        // Later levels are tⁿ + k·dt.
        self.time_origin = self.time();
        self.origin_step = self.step;
        self.dt = dt;
        self.rock_next = RockMotion::of(&self.rock, self.time_of(self.step + 1));
        self.set_inertia();
        self.set_predictor();
        Ok(())
    }

    /// A free initial displacement at rest (the prescribed node keeps s(t)).
    pub fn set_initial_displacement(&mut self, shape: &[f64]) {
        self.d[..self.free].copy_from_slice(&shape[..self.free]);
        self.v.iter_mut().take(self.free).for_each(|v| *v = 0.0);
        self.start_from_equilibrium();
    }

    /// Any initial displacement and velocity of the free nodes.
    pub fn set_initial_state(&mut self, displacement: &[f64], velocity: &[f64]) {
        self.d[..self.free].copy_from_slice(&displacement[..self.free]);
        self.v[..self.free].copy_from_slice(&velocity[..self.free]);
        self.start_from_equilibrium();
    }

    /// The mechanical energy `½ vᵀ M v + ½ dᵀ K d` (rig and shock-sub springs
    /// included, the rock at rest), J. Undamped and unforced, the trapezoidal
    /// rule (ρ∞ = 1) conserves it; with ρ∞ < 1 it never exceeds its initial
    /// value from a start with velocity only, but from an initial
    /// displacement with modes at ω dt ≫ 1 it overshoots for a few steps
    /// (the method's start-up overshoot) before it decays.
    pub fn energy(&self) -> f64 {
        let last = self.d.len() - 1;
        let kinetic: f64 = self.mass.iter().zip(&self.v).map(|(m, v)| 0.5 * m * v * v).sum();
        let strain: f64 =
            self.element_stiffness.iter().enumerate().map(|(e, k)| 0.5 * k * (self.d[e + 1] - self.d[e]).powi(2)).sum();
        let springs = 0.5 * self.top.stiffness * self.d[0].powi(2) + 0.5 * self.bottom_spring * self.d[last].powi(2);
        kinetic + strain + springs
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
        if self.bottom == Bottom::Rigid {
            let last = self.d.len() - 1;
            self.d[last] = rock.displacement;
            self.v[last] = rock.velocity;
            self.a[last] = rock.acceleration;
        }
    }

    /// The method's aⁿ from the equation of motion at the current level.
    fn start_from_equilibrium(&mut self) {
        for i in 0..self.free {
            self.a[i] = self.equilibrium_acceleration(i);
        }
        self.set_predictor();
    }

    /// `αm Mᵢ + (1−αf)(1−γ) dt Cᵢ` for the current step.
    fn set_inertia(&mut self) {
        let GeneralizedAlpha { alpha_m, alpha_f, gamma, .. } = self.params;
        let damping_lead = (1.0 - alpha_f) * (1.0 - gamma) * self.dt;
        for ((w, m), c) in self.inertia.iter_mut().zip(&self.mass).zip(&self.damping) {
            *w = alpha_m * m + damping_lead * c;
        }
    }

    /// `qⁿ = dt vⁿ + dt² (½ − β) aⁿ` and `wⁿ = dⁿ + (1−αf) qⁿ` on the free nodes.
    fn set_predictor(&mut self) {
        let (dt, half_dt2) = (self.dt, self.dt * self.dt * (0.5 - self.params.beta));
        let late = 1.0 - self.params.alpha_f;
        for i in 0..self.free {
            self.predictor[i] = dt * self.v[i] + half_dt2 * self.a[i];
            self.late[i] = self.d[i] + late * self.predictor[i];
        }
    }

    /// `(K x)ᵢ`, N, with the neighbours' values of `x` (the prescribed node's included).
    fn spring_force(&self, x: &[f64], i: usize) -> f64 {
        spring_force(&self.element_stiffness, self.top.stiffness, self.bottom_spring, x, i)
    }

    /// External force on node i at a rock state, N: the shock sub's
    /// [`Bottom::rock_force`] on the collar bottom, zero elsewhere.
    fn external_force(&self, i: usize, rock: RockMotion) -> f64 {
        if i == self.d.len() - 1 {
            self.bottom.rock_force(rock)
        } else {
            0.0
        }
    }

    /// The equation of motion at tⁿ solved for node i's acceleration, m/s².
    fn equilibrium_acceleration(&self, i: usize) -> f64 {
        Stepper::view(self).equilibrium_acceleration(i)
    }

    /// The step's right-hand side
    /// `r = F_{n+1−αf} − αm M aⁿ − C (vⁿ + (1−αf)(1−γ) dt aⁿ) − K wⁿ`, N,
    /// with `wⁿ = dⁿ + (1−αf) qⁿ` from [`Self::set_predictor`].
    fn prepare_step(&mut self) {
        let n = self.d.len();
        let last = n - 1;
        let late = 1.0 - self.params.alpha_f;
        if self.bottom == Bottom::Rigid {
            self.late[last] = late * self.rock_next.displacement + self.params.alpha_f * self.rock_now.displacement;
        }
        if n > 2 {
            let m = last - 1;
            let (w, k) = (&self.late, &self.element_stiffness);
            let (w_left, w_centre, w_right) = (&w[..m], &w[1..m + 1], &w[2..m + 2]);
            let (k_left, k_right) = (&k[..m], &k[1..m + 1]);
            let (v, a) = (&self.v[1..m + 1], &self.a[1..m + 1]);
            let (inertia, damping) = (&self.inertia[1..m + 1], &self.damping[1..m + 1]);
            let rhs = &mut self.rhs[1..m + 1];
            for j in 0..m {
                let spring = k_left[j] * (w_centre[j] - w_left[j]) + k_right[j] * (w_centre[j] - w_right[j]);
                rhs[j] = -inertia[j] * a[j] - damping[j] * v[j] - spring;
            }
        }
        // The boundary nodes: node 0, and the collar bottom when it is free.
        for i in [0, last] {
            if i >= self.free || (i == last && last == 0) {
                continue;
            }
            let force_now = self.external_force(i, self.rock_now);
            let force_late = force_now + late * (self.external_force(i, self.rock_next) - force_now);
            self.rhs[i] = force_late
                - self.inertia[i] * self.a[i]
                - self.damping[i] * self.v[i]
                - self.spring_force(&self.late, i);
        }
    }

    /// Solves for `aⁿ⁺¹` and updates `d = dⁿ + qⁿ + β dt² aⁿ⁺¹`,
    /// `v = vⁿ + dt ((1−γ) aⁿ + γ aⁿ⁺¹)` and the next predictor: level n+1
    /// becomes current.
    fn complete_step(&mut self) {
        self.solver.solve_in_place(&mut self.rhs);
        let GeneralizedAlpha { alpha_f, gamma, beta, .. } = self.params;
        let dt = self.dt;
        let (beta_dt2, old_weight, new_weight) = (beta * dt * dt, (1.0 - gamma) * dt, gamma * dt);
        let (half_dt2, late) = (dt * dt * (0.5 - beta), 1.0 - alpha_f);
        let free = self.free;
        let (d, v, a) = (&mut self.d[..free], &mut self.v[..free], &mut self.a[..free]);
        let (q, w) = (&mut self.predictor[..free], &mut self.late[..free]);
        let new = &self.rhs[..free];
        for i in 0..free {
            d[i] += q[i] + beta_dt2 * new[i];
            v[i] += old_weight * a[i] + new_weight * new[i];
            a[i] = new[i];
            q[i] = dt * v[i] + half_dt2 * new[i];
            w[i] = d[i] + late * q[i];
        }
        self.step += 1;
        self.rock_now = self.rock_next;
        self.rock_next = RockMotion::of(&self.rock, self.time_of(self.step + 1));
        self.set_prescribed(self.rock_now);
    }
}

/// The effective matrix `S = μ M + η C + κ K` on the free nodes (diagonal
/// and super-diagonal), with the weights of [`GeneralizedAlpha::effective_weights`];
/// K holds the element springs, the rig spring at node 0 and the shock-sub
/// spring at the collar bottom (a rigid bottom's last element ties the last
/// free node to the prescribed one), N/m·s² = kg.
#[allow(clippy::too_many_arguments)]
fn effective_matrix(
    params: &GeneralizedAlpha,
    dt: f64,
    mass: &[f64],
    damping: &[f64],
    element_stiffness: &[f64],
    top_spring: f64,
    bottom_spring: f64,
    free: usize,
) -> (Vec<f64>, Vec<f64>) {
    let (mu, eta, kappa) = params.effective_weights(dt);
    let last = mass.len() - 1;
    let diagonal = (0..free)
        .map(|i| {
            let mut stiffness = 0.0;
            if i > 0 {
                stiffness += element_stiffness[i - 1];
            }
            if i < last {
                stiffness += element_stiffness[i];
            }
            if i == 0 {
                stiffness += top_spring;
            }
            if i == last {
                stiffness += bottom_spring;
            }
            mu * mass[i] + eta * damping[i] + kappa * stiffness
        })
        .collect();
    let off_diagonal = (0..free.saturating_sub(1)).map(|i| -kappa * element_stiffness[i]).collect();
    (diagonal, off_diagonal)
}

impl Stepper for ImplicitStepper {
    fn step_index(&self) -> u64 {
        self.step
    }

    fn dt(&self) -> f64 {
        self.dt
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
            u: &self.d,
            rates: Rates::Equilibrium { velocity: &self.v },
            top: self.top,
            bottom: self.bottom,
            rock: self.rock_now,
            node_mass: &self.node_mass,
            node_damping: &self.node_damping,
            element_stiffness: &self.element_stiffness,
            bit: None,
        }
    }

    fn newest(&self) -> (u64, &[f64]) {
        (self.step, &self.d)
    }

    fn complete(&mut self) {
        self.complete_step();
    }
}
