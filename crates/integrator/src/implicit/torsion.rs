//! The torsional field in the implicit scheme (issue 18): generalized-α on
//! the torsional chain, built, assembled and factorised by the same
//! [`Chain`] and [`Factorization`] code as the axial field (the second of
//! the "two tridiagonal systems"); the axial step is untouched.
//!
//! Ends. Stiff top drive: node 0 is prescribed like the axial scheme's
//! fixed top — its row of `S` decoupled, its angle, speed and acceleration
//! the set ones after each step, its neighbour's spring seeing
//! `(1−αf) θⁿ⁺¹ + αf θⁿ` (θ = ∫Ω_set dt). PI: `T_m = k_p (Ω_set − φ̇₀) +
//! k_i I` with `I = I₀ + (θ − θ₀) − (φ₀ − φ₀(0))` is linear in φ₀ and φ̇₀,
//! so it is a dashpot k_p and a spring k_i from node 0 to the moving set
//! point, both inside `S`: the controller is as implicit as the string.
//!
//! Torque limit: `S` keeps the PI terms. When the step's solution `a`
//! (bit solve included) has a PI torque at n+1−αf, `T_PI(a) = T_p − σ a₀`
//! (T_p the torque at the predictor, `σ = η k_p + κ k_i`), beyond
//! `torque_limit`, the step is redone with the motor torque the constant
//! `T_lim = ±limit`, i.e. with `S₀ = S − σ e₀e₀ᵀ` and `T_lim e₀` for the PI
//! terms. Sherman–Morrison with `g = S⁻¹ e₀` (one solve per step size)
//! gives it exactly from the solution `x` of `S x = r`: `x_c = x + (T_lim −
//! T_PI(x)) g / (1 − σ g₀)`, and the bit's influence column becomes
//! `z_c = z + σ g_bit g / (1 − σ g₀)` (1 − σ g₀ = det S₀ / det S > 0), so
//! the bit's law is solved again on the clipped step (the two ends are
//! coupled through the string within a step). The integral is held while
//! clipped (anti-windup, as in the explicit field): the PI offset moves
//! with `φ₀ − θ`. A limit never reached changes no operation of a step.
//!
//! Bit: J_b on the last node, loaded by `−TOB`. TOB is one unknown per
//! step, the torque at n+1−αf (where generalized-α balances its forces),
//! and it enters the step through the bit's row only, so (as for the axial
//! unilateral contact) with `S x = r` (the step without it) and
//! `S z = e_bit` (once per step size), `aⁿ⁺¹ = x − TOB z` and the bit's new
//! speed is `ωⁿ⁺¹ = ω₀ − TOB / (γ dt z_bit)`: linear in TOB, the same form
//! as the explicit step's. The set-valued Coulomb–Stribeck law is then
//! solved exactly at ωⁿ⁺¹ by the same function
//! ([`crate::torsion::bit_torque`]): the torque that gives `ωⁿ⁺¹ = 0` is
//! applied if it is within `μ_s W r_b` (stick: ωⁿ⁺¹ = 0 exactly, a true
//! stick phase, no regularisation), else the kinetic torque of the slip
//! speed it produces. Why one unknown and not the split `(1−αf) TOBⁿ⁺¹ +
//! αf TOBⁿ` the other forces get: a holding torque is a reaction, and with
//! the split each step's reaction must undo `αf/(1−αf)` of the last one's —
//! an alternating sequence (ratio −0.9 at ρ∞ = 0.9) whose peaks broke the
//! bit loose spuriously (measured: the stick flag chattering every step
//! through the slip phases, 6 % less stick than the explicit scheme). The
//! cost: the law's speed dependence is taken at n+1, not n+1−αf, first
//! order in dt in slip (the stick–slip transitions are first order in any
//! scheme); a constant law's prescribed ripple is taken at n+1−αf, second
//! order. On a sticking step the bit's acceleration is set to 0 with its
//! velocity: the drop to rest is an impulse, not a smooth acceleration (as
//! in the nonsmooth generalized-α of Brüls, Acary & Cardona, CMAME 2014),
//! and held from rest `aⁿ⁺¹ = 0` is what the holding torque gives.
//! W is the axial field's WOB at tⁿ (the only coupling).

use super::chain::Chain;
use super::linear::Factorization;
use super::ImplicitError;
use crate::alpha::GeneralizedAlpha;
use crate::torsion::{bit_torque, TopDriveLaw, TorsionSetup, TorsionView, TorsionalField};
use bitbounce_mesh::TorsionalMesh;
use bitbounce_model::LinearSolver;
use bitbounce_state::{StateError, StateVisitor, VisitorExt};

/// The set speed at the three times a step needs, rad/s.
#[derive(Debug, Clone, Copy)]
pub(super) struct SetSpeeds {
    /// At tⁿ, tⁿ + dt/2 and tⁿ⁺¹.
    pub now: f64,
    pub mid: f64,
    pub next: f64,
}

/// The bit's response over a step to its torque TOB (N·m, at n+1−αf):
/// `ωⁿ⁺¹ = free_speed − TOB/scale` (rad/s; scale N·m·s/rad) and
/// `φⁿ⁺¹ = free_angle − compliance·TOB` (rad; compliance rad/(N·m)).
#[derive(Debug, Clone, Copy)]
pub(super) struct BitResponse {
    pub free_speed: f64,
    pub scale: f64,
    pub free_angle: f64,
    pub compliance: f64,
}

/// The torsional field's generalized-α state and operators.
#[derive(Debug)]
pub(super) struct ImplicitTorsion {
    dt: f64,
    setup: TorsionSetup,
    chain: Chain,
    solver: Factorization,
    /// `S⁻¹ e_bit`, rad/s² per N·m.
    influence: Vec<f64>,
    /// `S⁻¹ e₀` (PI with a torque limit, else empty), rad/s² per N·m.
    top_influence: Vec<f64>,
    /// Whether node 0 is prescribed (stiff top drive).
    stiff: bool,
    /// φⁿ (rad), φ̇ⁿ (rad/s), the method's aⁿ (rad/s²); then the step's
    /// right-hand side and aⁿ⁺¹.
    d: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    rhs: Vec<f64>,
    /// Mesh values, for the views.
    node_inertia: Vec<f64>,
    node_damping: Vec<f64>,
    element_stiffness: Vec<f64>,
    /// The wall's friction torque on each node against the rotation, N·m
    /// (empty: none), as the explicit field's static state sets it.
    wall_load: Vec<f64>,
    /// θⁿ (rad), Ω_set at tⁿ and its rate (rad/s, rad/s²).
    set_angle: f64,
    set_speed: f64,
    set_acceleration: f64,
    /// PI: `I − θ + φ₀` (constant), rad.
    offset: f64,
    /// TOB of the step to tⁿ (N·m, at n−αf), whether the bit stuck in it.
    torque_on_bit: f64,
    stick: bool,
    /// The motor torque of the step to tⁿ when it was clipped to the
    /// limit (N·m, at n−αf), else `None`.
    clipped: Option<f64>,
}

impl ImplicitTorsion {
    /// The field on `mesh` at step `dt` with `params`, in the static state
    /// of rotation at `speed` (rad/s) under WOB `wob` (N).
    pub fn new(
        mesh: &TorsionalMesh,
        setup: TorsionSetup,
        params: GeneralizedAlpha,
        dt: f64,
        speed: f64,
        wob: f64,
    ) -> Result<Self, ImplicitError> {
        let n = mesh.node_inertia.len();
        let mut chain = Chain::of_field(&mesh.node_inertia, &mesh.node_damping, &mesh.element_stiffness);
        let stiff = match setup.top_drive {
            TopDriveLaw::Stiff => true,
            TopDriveLaw::Pi { inertia, gain_p, gain_i, .. } => {
                chain.mass[0] += inertia;
                chain.ground_damping[0] += gain_p;
                chain.ground_spring[0] += gain_i;
                false
            }
        };
        chain.mass[n - 1] += setup.bit_inertia;
        // The static state of rotation: the explicit field's (one definition).
        let mut start = TorsionalField::new(mesh, setup, dt);
        let torque_on_bit = start.start_rotating(speed, wob);
        let mut field = ImplicitTorsion {
            dt,
            setup,
            solver: Factorization::new(LinearSolver::default(), &[1.0], &[])
                .map_err(|source| ImplicitError::Singular { dt, source })?,
            chain,
            influence: vec![0.0; n],
            top_influence: Vec::new(),
            stiff,
            d: start.angles().to_vec(),
            v: vec![speed; n],
            a: vec![0.0; n],
            rhs: vec![0.0; n],
            node_inertia: mesh.node_inertia.clone(),
            node_damping: mesh.node_damping.clone(),
            element_stiffness: mesh.element_stiffness.clone(),
            wall_load: start.wall_load().to_vec(),
            set_angle: 0.0,
            set_speed: speed,
            set_acceleration: 0.0,
            offset: start.integral() + start.angles()[0],
            torque_on_bit,
            stick: false,
            clipped: None,
        };
        field.set_time_step(params, dt)?;
        for i in 0..n {
            field.a[i] = field.equilibrium_acceleration(i);
        }
        Ok(field)
    }

    /// Refactorises `S` and the bit's influence column for step `dt`.
    pub fn set_time_step(&mut self, params: GeneralizedAlpha, dt: f64) -> Result<(), ImplicitError> {
        let (mut diagonal, mut off_diagonal) = self.chain.effective_matrix(params.effective_weights(dt), self.d.len());
        if self.stiff {
            diagonal[0] = self.chain.mass[0];
            if let Some(first) = off_diagonal.first_mut() {
                *first = 0.0;
            }
        }
        self.solver = Factorization::new(LinearSolver::default(), &diagonal, &off_diagonal)
            .map_err(|source| ImplicitError::Singular { dt, source })?;
        self.influence.iter_mut().for_each(|z| *z = 0.0);
        let last = self.influence.len() - 1;
        self.influence[last] = 1.0;
        self.solver.solve_in_place(&mut self.influence);
        if let TopDriveLaw::Pi { torque_limit: Some(_), .. } = self.setup.top_drive {
            self.top_influence.clear();
            self.top_influence.resize(self.d.len(), 0.0);
            self.top_influence[0] = 1.0;
            self.solver.solve_in_place(&mut self.top_influence);
        }
        self.dt = dt;
        Ok(())
    }

    /// The external torque on chain node i at set angle `angle` and speed
    /// `speed`, N·m: the PI's `k_p Ω + k_i (θ + offset)` on node 0, −TOB
    /// (`torque_on_bit`) on the bit, the wall's friction torque against the
    /// rotation on every node.
    fn external(&self, i: usize, (angle, speed): (f64, f64), torque_on_bit: f64) -> f64 {
        let last = self.d.len() - 1;
        let wall = self.wall_load.get(i).copied().unwrap_or(0.0);
        let mut torque = if i == last { -torque_on_bit - wall } else { -wall };
        if let (0, TopDriveLaw::Pi { gain_p, gain_i, .. }) = (i, self.setup.top_drive) {
            torque += gain_p * speed + gain_i * (angle + self.offset);
        }
        torque
    }

    /// The equation of motion at tⁿ solved for node i's acceleration, rad/s².
    fn equilibrium_acceleration(&self, i: usize) -> f64 {
        if i == 0 && self.stiff {
            return self.set_acceleration;
        }
        let restoring = self.chain.restoring_force(|j| self.d[j], |j| self.v[j], i);
        let acceleration =
            (self.external(i, (self.set_angle, self.set_speed), self.torque_on_bit) - restoring) / self.chain.mass[i];
        match (i, self.clipped) {
            // The clipped motor torque in place of the PI's.
            (0, Some(motor)) => acceleration + (motor - self.pi_torque()) / self.chain.mass[0],
            _ => acceleration,
        }
    }

    /// The PI torque `k_p (Ω_set − φ̇₀) + k_i I` at tⁿ, N·m (0 when stiff).
    fn pi_torque(&self) -> f64 {
        match self.setup.top_drive {
            TopDriveLaw::Stiff => 0.0,
            TopDriveLaw::Pi { gain_p, gain_i, .. } => {
                gain_p * (self.set_speed - self.v[0]) + gain_i * (self.set_angle + self.offset - self.d[0])
            }
        }
    }

    /// One step from tⁿ (`time`, s) with the set speeds and the WOB at tⁿ
    /// (N): the right-hand side, the solve, the bit's torque law at n+1
    /// (module doc), Newmark's update.
    pub fn advance(&mut self, params: GeneralizedAlpha, time: f64, set: SetSpeeds, wob: f64) {
        let (law, late) = (self.setup.law, 1.0 - params.alpha_f);
        let extra = self
            .setup
            .fluctuation
            .map_or(0.0, |(amplitude, omega)| amplitude * (omega * (time + late * self.dt)).sin());
        self.advance_with(params, set, |bit| bit_torque(&law, wob.max(0.0), bit.free_speed, bit.scale, extra));
    }

    /// The step of [`Self::advance`] with the bit's torque from `law`:
    /// given the bit's response to its torque over the step (with or
    /// without the torque limit's clip), the TOB at n+1−αf and whether the
    /// bit sticks. `law` is called once, and once more when the motor
    /// torque is clipped (the RGD coupling, [`super::rgd`], solves the
    /// axial law inside it).
    pub fn advance_with(
        &mut self,
        params: GeneralizedAlpha,
        set: SetSpeeds,
        mut law: impl FnMut(BitResponse) -> (f64, bool),
    ) {
        let GeneralizedAlpha { alpha_m, alpha_f, gamma, beta, .. } = params;
        let (dt, n) = (self.dt, self.d.len());
        let last = n - 1;
        let late = 1.0 - alpha_f;
        let half_dt2 = dt * dt * (0.5 - beta);
        let angle_next = self.set_angle + dt * set.mid;
        let set_acceleration = (set.next - set.now) / dt;
        let late_set = (angle_next * late + alpha_f * self.set_angle, set.next * late + alpha_f * set.now);
        // The displacements and velocities the springs and dashpots see at n+1−αf.
        let w = |j: usize| {
            if j == 0 && self.stiff {
                late_set.0
            } else {
                self.d[j] + late * (dt * self.v[j] + half_dt2 * self.a[j])
            }
        };
        let y = |j: usize| self.v[j] + late * (1.0 - gamma) * dt * self.a[j];
        let mut rhs = std::mem::take(&mut self.rhs);
        for (i, r) in rhs.iter_mut().enumerate() {
            *r = if i == 0 && self.stiff {
                self.chain.mass[0] * set_acceleration
            } else {
                // TOB follows the solve; the PI's set point at n+1−αf.
                let external = self.external(i, late_set, 0.0);
                external - alpha_m * self.chain.mass[i] * self.a[i] - self.chain.restoring_force(w, y, i)
            };
        }
        self.solver.solve_in_place(&mut rhs);
        // The bit: ωⁿ⁺¹ = ω₀ − TOB / scale, φⁿ⁺¹ = φ₀ − c TOB.
        let free_speed = self.v[last] + dt * ((1.0 - gamma) * self.a[last] + gamma * rhs[last]);
        let scale = 1.0 / (gamma * dt * self.influence[last]);
        let (beta_dt2, base_angle) = (beta * dt * dt, self.d[last] + dt * self.v[last] + half_dt2 * self.a[last]);
        let (mut tob, mut stick) = law(BitResponse {
            free_speed,
            scale,
            free_angle: base_angle + beta_dt2 * rhs[last],
            compliance: beta_dt2 * self.influence[last],
        });
        // The torque limit (module doc): the PI torque at n+1−αf of this
        // solution, and when beyond the limit the step with the limit.
        let mut clipped = None;
        if let TopDriveLaw::Pi { gain_p, gain_i, torque_limit: Some(limit), .. } = self.setup.top_drive {
            let (_, eta, kappa) = params.effective_weights(dt);
            let sigma = eta * gain_p + kappa * gain_i;
            let predicted = gain_p * (late_set.1 - y(0)) + gain_i * (late_set.0 + self.offset - w(0));
            let pi = |a0: f64| predicted - sigma * a0;
            let motor = pi(rhs[0] - tob * self.influence[0]);
            if motor.abs() > limit {
                let motor = limit.copysign(motor);
                let g = &self.top_influence;
                let denominator = 1.0 - sigma * g[0];
                let shift = (motor - pi(rhs[0])) / denominator;
                let bit_shift = sigma * g[last] / denominator;
                let clipped_free = free_speed + dt * gamma * shift * g[last];
                let clipped_scale = 1.0 / (gamma * dt * (self.influence[last] + bit_shift * g[last]));
                (tob, stick) = law(BitResponse {
                    free_speed: clipped_free,
                    scale: clipped_scale,
                    free_angle: base_angle + beta_dt2 * (rhs[last] + shift * g[last]),
                    compliance: beta_dt2 * (self.influence[last] + bit_shift * g[last]),
                });
                // a = x_c − TOB z_c = x − TOB z + (shift − TOB σ g_bit/(1 − σ g₀)) g.
                let along = shift - tob * bit_shift;
                for (a, g) in rhs.iter_mut().zip(g) {
                    *a += along * g;
                }
                clipped = Some(motor);
            }
        }
        for (a, z) in rhs.iter_mut().zip(&self.influence) {
            *a -= tob * z;
        }
        let top_before = self.d[0];
        // Newmark.
        for (((d, v), a), next) in self.d.iter_mut().zip(&mut self.v).zip(&self.a).zip(&rhs) {
            *d += dt * *v + half_dt2 * a + beta * dt * dt * next;
            *v += dt * ((1.0 - gamma) * a + gamma * next);
        }
        self.rhs = std::mem::replace(&mut self.a, rhs);
        if stick {
            // At rest and held: the jump to rest was an impulse, the smooth
            // acceleration is zero (module doc).
            (self.v[last], self.a[last]) = (0.0, 0.0);
        }
        if self.stiff {
            (self.d[0], self.v[0], self.a[0]) = (angle_next, set.next, set_acceleration);
        }
        if clipped.is_some() {
            // Anti-windup: I = θ + offset − φ₀ held.
            self.offset += (self.d[0] - top_before) - (angle_next - self.set_angle);
        }
        self.clipped = clipped;
        self.set_angle = angle_next;
        self.set_speed = set.next;
        self.set_acceleration = set_acceleration;
        self.torque_on_bit = tob;
        self.stick = stick;
    }

    /// The motor torque at tⁿ, N·m (stiff: the surface torque; clipped:
    /// the limit the step to tⁿ applied).
    fn motor_torque(&self, view: &TorsionView<'_>) -> f64 {
        match (self.setup.top_drive, self.clipped) {
            (TopDriveLaw::Stiff, _) => view.surface_torque(),
            (_, Some(motor)) => motor,
            _ => self.pi_torque(),
        }
    }

    /// The view at level n: the implicit scheme's own rates.
    pub fn view(&self) -> TorsionView<'_> {
        let last = self.d.len() - 1;
        let view = TorsionView {
            dt: self.dt,
            phi_prev: &self.d,
            phi: &self.d,
            phi_next: &self.d,
            node_inertia: &self.node_inertia,
            node_damping: &self.node_damping,
            element_stiffness: &self.element_stiffness,
            wall_load: &self.wall_load,
            motor_torque: 0.0,
            torque_on_bit: self.torque_on_bit,
            stick: self.stick,
            set_speed: self.set_speed,
            equilibrium: Some((&self.v, [self.equilibrium_acceleration(0), self.equilibrium_acceleration(last)])),
        };
        TorsionView { motor_torque: self.motor_torque(&view), ..view }
    }

    /// The bit's angle φ_bⁿ (rad) and angular velocity φ̇_bⁿ (rad/s).
    pub fn bit_levels(&self) -> (f64, f64) {
        let last = self.d.len() - 1;
        (self.d[last], self.v[last])
    }

    /// φⁿ, rad.
    pub fn angles(&self) -> &[f64] {
        &self.d
    }

    /// The state between steps: φⁿ, φ̇ⁿ, aⁿ, the set point, the PI offset,
    /// the last step's TOB, stick flag and clipped motor torque.
    pub fn persist(&mut self, state: &mut dyn StateVisitor) -> Result<(), StateError> {
        state.f64s("torsion/d", &mut self.d)?;
        state.f64s("torsion/v", &mut self.v)?;
        state.f64s("torsion/a", &mut self.a)?;
        let mut scalars = [self.set_angle, self.set_speed, self.set_acceleration, self.offset, self.torque_on_bit];
        state.f64s("torsion/set_angle_speed_acceleration_offset_tob", &mut scalars)?;
        [self.set_angle, self.set_speed, self.set_acceleration, self.offset, self.torque_on_bit] = scalars;
        state.bool("torsion/stick", &mut self.stick)?;
        state.option_f64("torsion/clipped_motor_torque", &mut self.clipped)?;
        Ok(())
    }
}
