//! The rate-of-penetration laws of `[rop]`: a Bingham/Maurer power law with
//! a threshold WOB and a Detournay–Defourny depth-of-cut law, as functions
//! of the instantaneous bit force. Part of the model's definition: the
//! steppers advance the rock surface with them under unilateral contact,
//! and the coupling reports them.

use crate::problem::RopModel;

/// Bingham/Maurer type law: `ROP = K · ((W − W_t)/d_b)^a · N^b`, m/s,
/// with W the bit force (N), d_b (m) and N in RPM.
pub fn bingham_rop(
    coefficient: f64,
    wob_exponent: f64,
    rpm_exponent: f64,
    threshold_wob: f64,
    bit_diameter: f64,
    wob: f64,
    rpm: f64,
) -> f64 {
    if wob <= threshold_wob || rpm <= 0.0 {
        return 0.0;
    }
    coefficient * ((wob - threshold_wob) / bit_diameter).powf(wob_exponent) * rpm.powf(rpm_exponent)
}

/// Detournay–Defourny depth-of-cut law: `δ = (W − W_f)/(ζ ε a)` per
/// revolution, `ROP = δ · N/60`, m/s, with a = d_b/2.
pub fn detournay_rop(
    intrinsic_specific_energy: f64,
    cutting_ratio: f64,
    friction_wob: f64,
    bit_diameter: f64,
    wob: f64,
    rpm: f64,
) -> f64 {
    if wob <= friction_wob || rpm <= 0.0 {
        return 0.0;
    }
    let depth_of_cut = (wob - friction_wob) / (cutting_ratio * intrinsic_specific_energy * 0.5 * bit_diameter);
    depth_of_cut * rpm / 60.0
}

impl RopModel {
    /// ROP at bit force `wob` (N, 0 in flight; negative counts as 0) and
    /// rotary speed `rpm`, m/s.
    pub fn rate(&self, wob: f64, rpm: f64) -> f64 {
        let wob = wob.max(0.0);
        match *self {
            RopModel::Bingham { coefficient, wob_exponent, rpm_exponent, threshold_wob, bit_diameter } => {
                bingham_rop(coefficient, wob_exponent, rpm_exponent, threshold_wob, bit_diameter, wob, rpm)
            }
            RopModel::Detournay { intrinsic_specific_energy, cutting_ratio, friction_wob, bit_diameter } => {
                detournay_rop(intrinsic_specific_energy, cutting_ratio, friction_wob, bit_diameter, wob, rpm)
            }
        }
    }
}
