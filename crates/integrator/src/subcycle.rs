//! The sub-cycled bit body below a shock sub, shared by both schemes: M
//! sub-steps of `h = dt/M` of the averaged central-difference equation
//! `m (y⁺ − 2y + y⁻)/h² + (c₀ + η)(y⁺ − y⁻)/(2h) + κ ((y⁺ + y⁻)/2 − x) − η ẋ
//! = −(F − WOB0)` across one string step, the string's end point x
//! interpolated linearly between its levels n and n+1, the rock's motion
//! the cubic Hermite interpolant of s and ṡ, the contact law solved
//! exactly at each sub-step (the contact branch, else flight).

use crate::boundary::{BitContact, BitSubsteps, DrilledSurface, RockMotion};
use crate::energy::{contact_potential, contact_terms};

/// The sub-cycled bit body: mass m, damping to ground, and the spring κ
/// and dashpot η that tie it to the string's end point `x(t)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SubcycledBody {
    pub mass: f64,
    pub ground_damping: f64,
    pub spring: f64,
    pub dashpot: f64,
}

/// The rock surface between levels n (`a`, at τ = 0) and n+1 (`b`, τ = 1) of
/// a step dt (s): the cubic Hermite interpolant of s and ṡ as power-series
/// coefficients in τ (m), and s̈ at both ends (m/s²), evaluated by
/// [`RockCubic::at`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct RockCubic {
    c: [f64; 4],
    dt: f64,
    accel: (f64, f64),
}

impl RockCubic {
    pub(crate) fn new(a: RockMotion, b: RockMotion, dt: f64) -> Self {
        let (s0, s1, v0, v1) = (a.displacement, b.displacement, dt * a.velocity, dt * b.velocity);
        // s(τ) = s0 h00 + v0 h10 + s1 h01 + v1 h11, regrouped by powers of τ.
        let c = [s0, v0, 3.0 * (s1 - s0) - 2.0 * v0 - v1, 2.0 * (s0 - s1) + v0 + v1];
        RockCubic { c, dt, accel: (a.acceleration, b.acceleration) }
    }

    /// s, ṡ and s̈ (linear between the levels) at τ (m, m/s, m/s²).
    #[inline]
    pub(crate) fn at(&self, tau: f64) -> (f64, f64, f64) {
        let c = &self.c;
        let s = c[0] + tau * (c[1] + tau * (c[2] + tau * c[3]));
        let rate = (c[1] + tau * (2.0 * c[2] + tau * 3.0 * c[3])) / self.dt;
        (s, rate, self.accel.0 + tau * (self.accel.1 - self.accel.0))
    }
}

/// The sub-cycled bit at level n: its law, the sub-level before n and n
/// itself (m), and whether the last sub-level touched; for the energy
/// account, the string's end at n−1 (m) and the rock at the sub-levels
/// `tⁿ − h` and `tⁿ` as the account took them the step before (m).
#[derive(Debug, Clone, Copy)]
pub(crate) struct SubcycleStart {
    pub contact: BitContact,
    pub sub_prev: f64,
    pub now: f64,
    pub in_contact: bool,
    pub x_prev: f64,
    pub account_rock: [f64; 2],
}

/// The sub-cycled bit body's own discrete energy over one string step
/// `[tⁿ, tⁿ⁺¹)`, J: each sub-step's equation ([`subcycle_bit`]) times
/// `(y⁺ − y⁻)/2`, summed, as the explicit string's is at its levels.
///
/// Per sub-step, exactly: `ΔT + ΔS + ΔC + h c₀ ẏ² + h η (ẏ − ẋ)² + D_c + I
/// = R − e`, T the kinetic energy `½ m ((y⁺ − y)/h)²`, S the shock sub's
/// `¼ κ ((y − x)² + (y⁺ − x⁺)²)` (x the string's end, linear between its
/// levels), C the contact's `½ (V(δ) + V(δ⁺))` (V the contact potential
/// about static equilibrium, δ = y − s), `D_c = (F − F_el(δ̄))(δ⁺ − δ⁻)/2`
/// the contact's loss (its dashpot; with `[rop]` also the drilled surface's
/// move within the sub-step), `R = −(F − WOB0)(s⁺ − s⁻)/2` the rock's work,
/// `I` what the body gives the string's end, and `e` the midpoint rule's
/// error on the elastic contact force across its kink at δ* = −WOB0/k_r
/// (0 unless δ⁻ and δ⁺ straddle δ*, then |e| ≤ k_r (δ⁺ − δ⁻)²/16).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SubstepEnergy {
    /// T + S + C at the sub-pair `(tⁿ − h, tⁿ)`, before the step, J.
    pub before: f64,
    /// T, S and C at the sub-pair `(tⁿ⁺¹ − h, tⁿ⁺¹)`, J.
    pub kinetic: f64,
    pub shock_sub: f64,
    pub contact: f64,
    /// Σ h c₀ ẏ² and Σ h η (ẏ − ẋ)², J.
    pub dissipated_ground: f64,
    pub dissipated_shock_sub: f64,
    /// Σ D_c, J.
    pub dissipated_contact: f64,
    /// Σ R, J.
    pub rock_work: f64,
    /// Σ I = Σ [κ (ȳ − x̄)(x⁺ − x⁻)/2 + h η (ẏ − ẋ) ẋ + κ (x̄ − x)(y⁺ − y⁻)/2], J:
    /// the shock sub's work on the string's end as the sub-steps see it.
    pub interface_work: f64,
    /// Σ k_r (δ⁺ − δ⁻)²/16 over the sub-steps across the kink, J: |Σ e| is below it.
    pub kink_bound: f64,
    /// The force the string's end feels from the shock sub at level n,
    /// `K yⁿ + η (yⁿ − yⁿ⁻ʰ)/h` (N): the string's side of the interface.
    pub string_force: f64,
    /// A bit lumped with the collar bottom, sub-cycled with the string's
    /// end region (`None` below a shock sub): the region's first node (the
    /// interface, the string's); then `kinetic` is the region's nodes' and
    /// the bit's, `strain` its elements' `½ k Δʲ Δʲ⁺¹` (the interface at its
    /// interpolated sub-levels), `dissipated_ground` its nodes' dashpots,
    /// `load_work` a pressure gradient's eq. 2 load on its nodes, and
    /// `interface_work` the last element's `½ k (y₁ − x)ʲ (xʲ⁺¹ − xʲ⁻¹)`.
    pub region: Option<usize>,
    /// The region's element strain at the sub-pair `(tⁿ⁺¹ − h, tⁿ⁺¹)`, J.
    pub strain: f64,
    /// Σ f (y⁺ − y⁻)/2 of the region's eq. 2 load, J.
    pub load_work: f64,
}

/// What M sub-steps to level n+1 give: the first sub-step's force (N),
/// contact flag, sub-level (m) and acceleration (m/s²) — level n's, for
/// observers — the last sub-level's contact flag, the sub-level before
/// n+1 and n+1 itself (m), the interval's statistics and the drilled
/// surface at n+1.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SubcycleEnd {
    pub first_force: f64,
    pub first_in_contact: bool,
    pub sub_next: f64,
    pub first_acceleration: f64,
    pub in_contact: bool,
    /// The sub-levels `n+1 − 2h` and `n+1 − h`, m.
    pub sub_before_before_next: f64,
    pub sub_before_next: f64,
    pub next: f64,
    pub interval: BitSubsteps,
    pub surface: Option<DrilledSurface>,
    /// The energy account of the sub-steps (zero unless asked for), and the
    /// rock at the sub-levels `tⁿ⁺¹ − h` and `tⁿ⁺¹` it took, m.
    pub energy: SubstepEnergy,
    pub account_rock: [f64; 2],
}

/// The bit body over `m_sub` sub-steps of the string step `dt` (s) from
/// `start`, the string's end point at `x.0` (level n) and `x.1` (n+1), m,
/// and the rock at n and n+1.
///
/// Without a drilled surface the loop is compiled without one
/// ([`substeps`]`::<false>`): otherwise the compiler hoists the ROP law's
/// `powf` out of the loop and calls it every string step even when there
/// is no surface (a tenth of a bouncing run's cost, issue 11's bench).
///
/// `account`: whether to keep the sub-steps' energy ([`SubstepEnergy`]),
/// a loop of its own (its sums off the sub-steps' chain, but not free).
#[allow(clippy::too_many_arguments)]
pub(crate) fn subcycle_bit(
    body: SubcycledBody,
    start: SubcycleStart,
    surface: Option<DrilledSurface>,
    x: (f64, f64),
    rock: (RockMotion, RockMotion),
    dt: f64,
    m_sub: u32,
    account: bool,
) -> SubcycleEnd {
    match (surface, account) {
        (Some(_), false) => substeps::<true, false>(body, start, surface, x, rock, dt, m_sub),
        (None, false) => substeps::<false, false>(body, start, None, x, rock, dt, m_sub),
        (Some(_), true) => substeps::<true, true>(body, start, surface, x, rock, dt, m_sub),
        (None, true) => substeps::<false, true>(body, start, None, x, rock, dt, m_sub),
    }
}

/// [`subcycle_bit`]'s sub-steps; `DRILLING`: whether `surface` is `Some`;
/// `ACCOUNT`: whether to keep the energy account.
fn substeps<const DRILLING: bool, const ACCOUNT: bool>(
    body: SubcycledBody,
    start: SubcycleStart,
    mut surface: Option<DrilledSurface>,
    x: (f64, f64),
    rock: (RockMotion, RockMotion),
    dt: f64,
    m_sub: u32,
) -> SubcycleEnd {
    let (x0, x1) = x;
    let x_rate = (x1 - x0) / dt;
    let c = start.contact;
    let h = dt / f64::from(m_sub);
    let rock_cubic = RockCubic::new(rock.0, rock.1, dt);
    let (inv_h2, half_inv_h) = (1.0 / (h * h), 0.5 / h);
    let damping = body.ground_damping + body.dashpot;
    let alpha = body.mass * inv_h2 + damping * half_inv_h + 0.5 * body.spring;
    let f1 = 0.5 * c.rock_stiffness + c.rock_damping * half_inv_h;
    let (inv_contact, inv_alpha) = (1.0 / (alpha + f1), 1.0 / alpha);
    // The equation's weights on y and y⁻ (inertia, dashpots, the averaged
    // shock sub) and the averaged contact's on y⁻.
    let y_weight = 2.0 * body.mass * inv_h2;
    let prev_weight = -body.mass * inv_h2 + damping * half_inv_h - 0.5 * body.spring;
    let rock_weight = 0.5 * c.rock_stiffness - c.rock_damping * half_inv_h;
    let (mut y_prev, mut y) = (start.sub_prev, start.now);
    let inv_count = 1.0 / f64::from(m_sub);
    let mut interval = BitSubsteps::starting(m_sub);
    let mut in_contact = start.in_contact;
    let mut first = (0.0, false, 0.0, 0.0);
    let mut before = start.sub_prev;
    // The account: the string's end at the sub-levels (j−1 from the string's
    // previous step at j = 0), the rock at j−1 and j as δ took them.
    let x_at = |tau: f64| x0 + tau * (x1 - x0);
    let mut energy = SubstepEnergy::default();
    let mut account_rock = start.account_rock;
    let mut x_minus = x0 - (x0 - start.x_prev) * inv_count;
    let (mut x_last, mut x_before_last) = (x0, x_minus);
    if ACCOUNT {
        let slope = (start.now - start.sub_prev) / h;
        energy.before = 0.5 * body.mass * slope * slope
            + 0.25 * body.spring * ((start.sub_prev - x_minus).powi(2) + (start.now - x0).powi(2))
            + 0.5
                * (contact_potential(&c, start.sub_prev - account_rock[0])
                    + contact_potential(&c, start.now - account_rock[1]));
    }
    for j in 0..m_sub {
        let tau = f64::from(j) * inv_count;
        let x = x0 + tau * (x1 - x0);
        let (s, s_rate, s_accel) = rock_cubic.at(tau);
        // (s(t+h) + s(t−h))/2 = s + h² s̈/2 to O(h⁴); without a surface
        // the offset 0.0 is still added (the same bits as ever).
        let (offset, offset_rate) = match surface {
            Some(s) if DRILLING => (s.offset(), s.rate),
            _ => (0.0, 0.0),
        };
        let rock_mean = s + 0.5 * h * h * s_accel + offset;
        let rock_velocity = s_rate + offset_rate;
        // `contact_step`, regrouped so that only `free` waits on the
        // previous sub-step (the drive and the rock's terms do not) and
        // with its divisions hoisted: the sub-steps are a chain, and its
        // latency is their cost.
        let drive = body.spring * x + body.dashpot * x_rate + c.static_wob;
        let rock_term = c.static_wob - c.rock_stiffness * rock_mean - c.rock_damping * rock_velocity;
        let free = y_weight * y + prev_weight * y_prev;
        let contact_y = (free - rock_weight * y_prev + (drive - rock_term)) * inv_contact;
        let contact_force = rock_term + rock_weight * y_prev + f1 * contact_y;
        let flight_y = (free + drive) * inv_alpha;
        let touching = contact_force >= 0.0;
        let (y_next, force) = if touching { (contact_y, contact_force) } else { (flight_y, 0.0) };
        let acceleration = (y_next - 2.0 * y + y_prev) * inv_h2;
        interval.force_max = interval.force_max.max(force);
        interval.acceleration_min = interval.acceleration_min.min(acceleration);
        interval.acceleration_max = interval.acceleration_max.max(acceleration);
        if ACCOUNT {
            let tau_next = f64::from(j + 1) * inv_count;
            let x_plus = x_at(tau_next);
            let (dy, y_rate) = (y_next - y_prev, (y_next - y_prev) * half_inv_h);
            let (dx, x_mean, y_mean) = (x_plus - x_minus, 0.5 * (x_plus + x_minus), 0.5 * (y_next + y_prev));
            energy.dissipated_ground += h * body.ground_damping * y_rate * y_rate;
            energy.dissipated_shock_sub += h * body.dashpot * (y_rate - x_rate).powi(2);
            energy.interface_work += 0.5 * body.spring * (y_mean - x_mean) * dx
                + h * body.dashpot * (y_rate - x_rate) * x_rate
                + 0.5 * body.spring * (x_mean - x) * dy;
            // The rock at j+1 as this sub-step's contact sees it (the drilled offset of j).
            let s_plus = rock_cubic.at(tau_next).0 + offset;
            energy.rock_work += -(force - c.static_wob) * 0.5 * (s_plus - account_rock[0]);
            let terms = contact_terms(&c, force, y_prev - account_rock[0], y_next - s_plus);
            energy.dissipated_contact += terms.0;
            energy.kink_bound += terms.1;
            account_rock = [account_rock[1], s_plus];
            (x_before_last, x_last, x_minus) = (x, x_plus, x);
        }
        if let Some(drilled) = surface.as_mut().filter(|_| DRILLING) {
            drilled.advance(force, h);
        }
        let touching = touching && force > 0.0;
        if !touching {
            interval.flight_time += h;
            if in_contact {
                interval.lift_offs += 1;
            }
        }
        in_contact = touching;
        if j == 0 {
            first = (force, touching, y_next, acceleration);
        }
        before = y_prev;
        y_prev = y;
        y = y_next;
    }
    if ACCOUNT {
        let slope = (y - y_prev) / h;
        energy.kinetic = 0.5 * body.mass * slope * slope;
        energy.shock_sub = 0.25 * body.spring * ((y_prev - x_before_last).powi(2) + (y - x_last).powi(2));
        energy.contact =
            0.5 * (contact_potential(&c, y_prev - account_rock[0]) + contact_potential(&c, y - account_rock[1]));
    }
    SubcycleEnd {
        energy,
        account_rock,
        first_force: first.0,
        first_in_contact: first.1,
        sub_next: first.2,
        first_acceleration: first.3,
        in_contact,
        sub_before_before_next: before,
        sub_before_next: y_prev,
        next: y,
        interval,
        surface,
    }
}
