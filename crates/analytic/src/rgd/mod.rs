//! The Richard–Germay–Detournay bit–rock law (J. Sound Vib. 2007) as an
//! analytic model: its parameters and the four equations of cutting and
//! frictional contact (`law.rs`), the steady drilling state they imply, the
//! linearisation about it with the regenerative delay, the characteristic
//! function of the rigid string (the 2007 paper's model, closed form) and
//! of the distributed axial–torsional string through the wave fields'
//! transfer matrices (`stability.rs`), a search for their rightmost roots
//! in the Laplace plane and an argument-principle count to check it
//! (`roots.rs`). No time-domain code: the integrator's RGD bit (issue 19
//! items 1–2) is not here.

mod law;
mod roots;
mod stability;

#[cfg(test)]
mod tests;

pub use law::{mechanical_specific_energy, steady_drilling, RgdBit, SteadyDrilling};
pub use roots::{laplace_roots, zeros_in_box, LaplaceRoot, RightHalfPlane};
pub use stability::{distributed_roots, Linearised, RigidString};
