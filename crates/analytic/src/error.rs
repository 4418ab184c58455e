//! Why an analytic solution could not be produced. Every entry point checks
//! the model first ([`check_model`]) so that a hand-built [`Model`] with a
//! zero length or a NaN gives an error here instead of a hang or a NaN
//! result; models from `bitbounce_model::load_*` always pass.

use bitbounce_mesh::MeshError;
use bitbounce_model::Model;

/// Errors of the analytic (frequency-domain) solvers.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum AnalyticError {
    #[error("invalid model: {reason}")]
    InvalidModel { reason: String },
    #[error("angular frequency {omega} rad/s: must be finite and not negative")]
    InvalidFrequency { omega: f64 },
    #[error("rpm {rpm}: must be finite and not negative")]
    InvalidRpm { rpm: f64 },
    #[error("the undamped string is exactly at resonance at {frequency_hz} Hz: the steady state is unbounded")]
    Resonance { frequency_hz: f64 },
    #[error("the {what} at {frequency_hz} Hz is not finite (overflow: damping or frequency too large)")]
    NonFinite { what: &'static str, frequency_hz: f64 },
    #[error("depth {depth} m is outside the string (0 … {length} m)")]
    DepthOutOfRange { depth: f64, length: f64 },
    #[error("asked for no natural frequencies")]
    NoModesRequested,
    #[error("no natural frequency below {max_frequency_hz} Hz (the characteristic function has no root in 0 … {max_frequency_hz} Hz)")]
    NoModesInBand { max_frequency_hz: f64 },
    #[error("found {found} of {requested} natural frequencies below {max_frequency_hz} Hz, where the min-max principle guarantees {requested}: two roots closer than the scan step")]
    MissedModes { requested: usize, found: usize, max_frequency_hz: f64 },
    #[error("the search band up to {max_frequency_hz} Hz needs more than {limit} scan steps")]
    BandTooWide { max_frequency_hz: f64, limit: usize },
    #[error("bit.lobes = 0: critical RPMs are undefined")]
    NoLobes,
    #[error("asked for {requested} discrete modes but the mesh has only {available} degrees of freedom")]
    TooManyModes { requested: usize, available: usize },
    #[error("{nodes} free nodes is too many for the dense eigensolver (at most {limit}; use EigenSolver::Sturm)")]
    DenseTooLarge { nodes: usize, limit: usize },
    #[error("the damped mode near {frequency_hz} Hz was lost while following it from the undamped root (Newton did not converge)")]
    DampedModeNotFound { frequency_hz: f64 },
    #[error("the dense eigensolver did not converge")]
    EigenNoConvergence,
    #[error(transparent)]
    Mesh(#[from] MeshError),
}

fn invalid(reason: String) -> AnalyticError {
    AnalyticError::InvalidModel { reason }
}

/// Checks what the analytic solvers rely on: at least one section, positive
/// finite lengths, areas, moduli and densities, finite non-negative damping,
/// rig values and shock-sub damping, and a positive finite shock-sub
/// stiffness. Allocates only on error.
pub fn check_model(model: &Model) -> Result<(), AnalyticError> {
    if model.sections.is_empty() {
        return Err(invalid("the string has no sections".into()));
    }
    let positive = |v: f64| v.is_finite() && v > 0.0;
    let non_negative = |v: f64| v.is_finite() && v >= 0.0;
    for (i, s) in model.sections.iter().enumerate() {
        for (name, value) in [
            ("length", s.length),
            ("area", s.area),
            ("youngs_modulus", s.youngs_modulus),
            ("density", s.density),
            ("mass per length", s.mass_per_length()),
        ] {
            if !positive(value) {
                return Err(invalid(format!("string.sections.{i}.{name} = {value}: must be positive and finite")));
            }
        }
        if !non_negative(s.damping) {
            return Err(invalid(format!(
                "string.sections.{i}.damping = {}: must be finite and not negative",
                s.damping
            )));
        }
    }
    let rig = &model.rig;
    for (name, value) in [("mass", rig.mass), ("stiffness", rig.stiffness), ("damping", rig.damping)] {
        if !non_negative(value) {
            return Err(invalid(format!("rig.{name} = {value}: must be finite and not negative")));
        }
    }
    if let Some(sub) = &model.shock_sub {
        if !positive(sub.stiffness) {
            return Err(invalid(format!("shock_sub.stiffness = {}: must be positive and finite", sub.stiffness)));
        }
        if !non_negative(sub.damping) {
            return Err(invalid(format!("shock_sub.damping = {}: must be finite and not negative", sub.damping)));
        }
    }
    if !model.bit.amplitude.is_finite() {
        return Err(invalid(format!("bit.amplitude = {}: must be finite", model.bit.amplitude)));
    }
    Ok(())
}
