//! The wave field the transfer matrices carry, independent of what the
//! wave is: a chain of uniform segments, each with a stiffness `S` (EA, N;
//! or GJ, N·m²/rad), an inertia per length `I` (ρA, kg/m; or ρJ, kg·m) and
//! a damping per length `C` (c, N·s/m²; or c_t, N·m·s/rad per m), so that
//! `I q_tt + C q_t = (S q_x)_x`, with the "force" `F = S q_x` (N = EA u_x;
//! GJ φ_x), and an end condition at each side.
//!
//! An end is either held (`q = 0`: a rigid bottom, a stiff top drive) or a
//! lumped mass–dashpot–spring on the end, `F = Z q` at the top and
//! `F = −Z q` at the bottom with `Z(ω) = k + iωc − mω²`: the rig (M, c_r,
//! k), the shock sub (0, c_s, K), the top drive under PI control
//! (J_td, k_p, k_i: the velocity impedance `J_td s + k_p + k_i/s` times
//! `s = iω`), the bit (J_bit, −dT/dω … as a dashpot, 0). The axial model
//! and the torsional model are two instances of this; every root search,
//! mode shape and steady state is written once over it.

use crate::transfer::{state_at_bottom, Damping, WaveState};
use num_complex::Complex64;

/// One uniform segment of a wave field, SI.
pub(crate) trait WaveSegment {
    /// Length, m.
    fn length(&self) -> f64;
    /// `S`: EA (N) or GJ (N·m²/rad).
    fn stiffness(&self) -> f64;
    /// `I`: ρA (kg/m) or ρJ (kg·m).
    fn inertia(&self) -> f64;
    /// `C`: c (N·s/m²) or c_t (N·m·s/rad per m).
    fn damping(&self) -> f64;
    /// Wave speed `√(S/I)`, m/s (computed as the material's √(E/ρ) or
    /// √(G/ρ), which is what the scan step of the root search uses).
    fn wave_speed(&self) -> f64;
}

/// A mass–dashpot–spring on an end of the field, in the field's units:
/// mass kg or kg·m², dashpot N·s/m or N·m·s/rad, spring N/m or N·m/rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Lumped {
    pub mass: f64,
    pub damping: f64,
    pub stiffness: f64,
}

impl Lumped {
    /// End impedance `Z(ω) = k + iωc − mω²` at real ω (rad/s), in force per
    /// displacement; the dashpot dropped when `damping` is ignored.
    pub fn impedance(&self, omega: f64, damping: Damping) -> Complex64 {
        let c = match damping {
            Damping::Included => self.damping,
            Damping::Ignored => 0.0,
        };
        // No mass term when there is no mass, so the shock sub's value is
        // exactly `K + iωc_s` as before the field was generalised.
        let real = if self.mass == 0.0 { self.stiffness } else { self.stiffness - self.mass * omega * omega };
        Complex64::new(real, omega * c)
    }

    /// `Z(ω)` at complex ω (rad/s) with the dashpot scaled by `scale`.
    pub fn impedance_complex(&self, omega: Complex64, scale: f64) -> Complex64 {
        let i = Complex64::i();
        let z = self.stiffness + i * omega * (scale * self.damping);
        if self.mass == 0.0 {
            z
        } else {
            z - self.mass * omega * omega
        }
    }
}

/// An end condition of the field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum End {
    /// `q = 0`.
    Held,
    /// `F = Z q` (top) or `F = −Z q` (bottom).
    Lumped(Lumped),
}

/// A wave field: segments top to bottom and the two ends.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Field<'a, S> {
    pub segments: &'a [S],
    pub top: End,
    pub bottom: End,
}

impl<S: WaveSegment> Field<'_, S> {
    /// Total length, m.
    pub fn length(&self) -> f64 {
        self.segments.iter().map(WaveSegment::length).sum()
    }

    /// Whether the field can turn as a rigid body: no end held and no
    /// spring at either end (a PI top drive without its integral gain over
    /// a free bit). The characteristic function then has a trivial root at
    /// ω = 0 (a constant offset of q), divided out by the damped search.
    pub fn has_rigid_body_mode(&self) -> bool {
        matches!((self.top, self.bottom), (End::Lumped(t), End::Lumped(b)) if t.stiffness == 0.0 && b.stiffness == 0.0)
    }

    /// The state at the top of the one-dimensional family that satisfies
    /// the top condition: `[1, Z_top]` (lumped) or `[0, 1]` (held).
    pub fn unit_top(&self, omega: f64, damping: Damping) -> WaveState {
        match &self.top {
            End::Held => WaveState { displacement: Complex64::new(0.0, 0.0), force: Complex64::new(1.0, 0.0) },
            End::Lumped(top) => {
                WaveState { displacement: Complex64::new(1.0, 0.0), force: top.impedance(omega, damping) }
            }
        }
    }

    /// What the bottom condition leaves of a state at the bottom: `q(L)`
    /// (held) or `F(L) + Z_bottom q(L)` (lumped); zero when it holds unforced.
    pub fn bottom_residual(&self, bottom: WaveState, omega: f64, damping: Damping) -> Complex64 {
        match &self.bottom {
            End::Held => bottom.displacement,
            End::Lumped(end) => bottom.force + end.impedance(omega, damping) * bottom.displacement,
        }
    }

    /// The characteristic function of the undamped field (real): the bottom
    /// residual of [`Field::unit_top`] carried down. Its roots are the
    /// natural frequencies (rad/s).
    pub fn characteristic(&self, omega: f64) -> f64 {
        let bottom = state_at_bottom(self.segments, omega, Damping::Ignored, self.unit_top(omega, Damping::Ignored));
        self.bottom_residual(bottom, omega, Damping::Ignored).re
    }

    /// The damped free solution carried from the top to the bottom at
    /// complex `omega` (rad/s), every dashpot scaled by `scale`:
    /// `(q(L), residual)`, the residual being what
    /// [`Field::bottom_residual`] leaves, i.e. the generalised force an
    /// outside agent must apply at the bottom to keep this motion. Both are
    /// entire in ω; their ratio is the bottom's dynamic stiffness.
    pub fn damped_bottom(&self, omega: Complex64, scale: f64) -> (Complex64, Complex64) {
        let i = Complex64::i();
        let (mut u, mut n) = match &self.top {
            End::Held => (Complex64::new(0.0, 0.0), Complex64::new(1.0, 0.0)),
            End::Lumped(top) => (Complex64::new(1.0, 0.0), top.impedance_complex(omega, scale)),
        };
        for segment in self.segments {
            let stiffness = segment.stiffness();
            let lambda2 = (segment.inertia() * omega * omega - i * omega * (scale * segment.damping())) / stiffness;
            let l = segment.length();
            let (cos, sinc) = crate::transfer::cos_sinc(lambda2 * (l * l));
            let next_u = cos * u + sinc * (l / stiffness) * n;
            n = -(lambda2 * sinc) * (stiffness * l) * u + cos * n;
            u = next_u;
        }
        let residual = match &self.bottom {
            End::Held => u,
            End::Lumped(end) => n + end.impedance_complex(omega, scale) * u,
        };
        (u, residual)
    }

    /// The damped characteristic function at complex `omega` (rad/s), every
    /// dashpot (segments and ends) scaled by `scale`: zero exactly at the
    /// complex natural frequencies of free vibration `q = Re(Q e^{iωt})`.
    /// With a rigid-body mode its trivial root ω = 0 is divided out.
    pub fn damped_characteristic(&self, omega: Complex64, scale: f64) -> Complex64 {
        let (_, residual) = self.damped_bottom(omega, scale);
        if self.has_rigid_body_mode() {
            // f(ω)/ω; at ω = 0 its limit f'(0), taken at a tiny ω (the
            // next terms are O(ω) relative, far below rounding).
            if omega == Complex64::new(0.0, 0.0) {
                return self.damped_characteristic(Complex64::new(1e-150, 0.0), scale);
            }
            residual / omega
        } else {
            residual
        }
    }
}
