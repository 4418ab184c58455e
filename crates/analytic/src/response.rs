//! Frequency response: the steady state swept over rotary speed, one
//! [`ResponsePoint`] per RPM, with exactly the columns of the HDF5 table
//! `/frequency_response/…` (docs/contract.md; amplitudes are peak values, SI),
//! plus the two seed hook-load scenarios and the top phase. Also the peak of
//! the damped top amplitude in an RPM range (the damped resonance).

use crate::error::AnalyticError;
use crate::roots::golden_section_minimum;
use crate::steady::steady_state;
use bitbounce_model::{Bit, Model};

/// The steady state at one rotary speed, reduced to the tabulated numbers.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ResponsePoint {
    /// Rotary speed, RPM.
    pub rpm: f64,
    /// Excitation frequency `lobes · RPM / 60`, Hz.
    pub frequency: f64,
    /// Peak displacement of the top of the pipe, m.
    pub amplitude_top: f64,
    /// Peak displacement of the collar bottom, m.
    pub amplitude_collar_bottom: f64,
    /// Peak dynamic WOB `|N(L)|`, N.
    pub wob_amplitude: f64,
    /// Peak dynamic deadline hook load `|(k + iωc_r) U(0)|`, N.
    pub hook_load_amplitude: f64,
    /// Peak dynamic scenario-1 hook load `|N(L)|`, N (seed eq. 9).
    pub hook_load_scenario1_amplitude: f64,
    /// Peak dynamic scenario-2 hook load `|N(L) + N(0)|`, N (seed eq. 11).
    pub hook_load_scenario2_amplitude: f64,
    /// Peak acceleration of the top `ω²|U(0)|`, m/s².
    pub acceleration_top: f64,
    /// Phase lead of the top over the rock motion, rad.
    pub phase_top: f64,
}

impl ResponsePoint {
    /// Column names and units, in the order of [`ResponsePoint::values`]:
    /// the first seven are the HDF5 `/frequency_response` datasets.
    pub const COLUMNS: [(&'static str, &'static str); 10] = [
        ("rpm", "rpm"),
        ("frequency", "Hz"),
        ("amplitude_top", "m"),
        ("amplitude_collar_bottom", "m"),
        ("wob_amplitude", "N"),
        ("hook_load_amplitude", "N"),
        ("acceleration_top", "m/s^2"),
        ("hook_load_scenario1_amplitude", "N"),
        ("hook_load_scenario2_amplitude", "N"),
        ("phase_top", "rad"),
    ];

    /// The values in the order of [`ResponsePoint::COLUMNS`].
    pub fn values(&self) -> [f64; 10] {
        [
            self.rpm,
            self.frequency,
            self.amplitude_top,
            self.amplitude_collar_bottom,
            self.wob_amplitude,
            self.hook_load_amplitude,
            self.acceleration_top,
            self.hook_load_scenario1_amplitude,
            self.hook_load_scenario2_amplitude,
            self.phase_top,
        ]
    }
}

/// The steady state of `model` at rotary speed `rpm` (≥ 0; 0 is the static
/// limit, every amplitude finite).
pub fn response_at_rpm(model: &Model, rpm: f64) -> Result<ResponsePoint, AnalyticError> {
    if !(rpm.is_finite() && rpm >= 0.0) {
        return Err(AnalyticError::InvalidRpm { rpm });
    }
    let bit = Bit { rpm, ..model.bit.clone() };
    let omega = bit.excitation_angular_frequency();
    let state = steady_state(model, omega)?;
    Ok(ResponsePoint {
        rpm,
        frequency: state.frequency(),
        amplitude_top: state.amplitude_top(),
        amplitude_collar_bottom: state.amplitude_collar_bottom(),
        wob_amplitude: state.wob().amplitude(),
        hook_load_amplitude: state.hook_load().amplitude(),
        hook_load_scenario1_amplitude: state.hook_load_scenario1().amplitude(),
        hook_load_scenario2_amplitude: state.hook_load_scenario2().amplitude(),
        acceleration_top: state.acceleration_top().amplitude(),
        phase_top: state.phase_top(),
    })
}

/// The steady state at every rotary speed in `rpms`, in order
/// (single-threaded; one allocation, the result).
pub fn frequency_response(model: &Model, rpms: &[f64]) -> Result<Vec<ResponsePoint>, AnalyticError> {
    rpms.iter().map(|&rpm| response_at_rpm(model, rpm)).collect()
}

/// The rotary speed in `rpm_min … rpm_max` where the damped top amplitude
/// `amplitude_top` peaks: a scan with `samples` points, then a
/// golden-section refinement around the largest sample (a smooth maximum
/// is defined to ~√ε relative, i.e. ~10⁻⁶ RPM).
/// Finds the largest local peak the scan resolves.
pub fn resonance_peak(
    model: &Model,
    rpm_min: f64,
    rpm_max: f64,
    samples: usize,
) -> Result<ResponsePoint, AnalyticError> {
    for rpm in [rpm_min, rpm_max] {
        if !(rpm.is_finite() && rpm >= 0.0) {
            return Err(AnalyticError::InvalidRpm { rpm });
        }
    }
    if rpm_max < rpm_min {
        return Err(AnalyticError::InvalidRpm { rpm: rpm_max });
    }
    let samples = samples.max(3);
    let step = (rpm_max - rpm_min) / (samples - 1) as f64;
    let mut best = (0, f64::NEG_INFINITY);
    for i in 0..samples {
        let amplitude = response_at_rpm(model, rpm_min + step * i as f64)?.amplitude_top;
        if amplitude > best.1 {
            best = (i, amplitude);
        }
    }
    let lo = (rpm_min + step * best.0.saturating_sub(1) as f64).max(rpm_min);
    let hi = (rpm_min + step * (best.0 + 1) as f64).min(rpm_max);
    let mut failure = None;
    let rpm = golden_section_minimum(
        |rpm| match response_at_rpm(model, rpm) {
            Ok(point) => -point.amplitude_top,
            Err(e) => {
                failure = Some(e);
                f64::INFINITY
            }
        },
        lo,
        hi,
    );
    if let Some(e) = failure {
        return Err(e);
    }
    response_at_rpm(model, rpm)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_models::config;

    /// RPM 0 is the static limit: finite, zero acceleration, the scenario-2
    /// hook load twice scenario 1 (N uniform, N(0) = N(L)).
    #[test]
    fn zero_rpm_is_the_static_limit() {
        for name in ["seed-table1.toml", "seed-table1-no-shock-sub.toml"] {
            let point = response_at_rpm(&config(name), 0.0).unwrap();
            assert!(point.values().iter().all(|v| v.is_finite()), "{point:?}");
            assert_eq!(point.acceleration_top, 0.0);
            assert!(
                (point.hook_load_scenario2_amplitude - 2.0 * point.hook_load_scenario1_amplitude).abs()
                    < 1e-9 * point.wob_amplitude
            );
            assert!((point.hook_load_amplitude - point.wob_amplitude).abs() < 1e-9 * point.wob_amplitude);
        }
    }

    #[test]
    fn sweep_has_the_hdf5_columns_and_rejects_bad_rpm() {
        let model = config("seed-table1.toml");
        let rpms: Vec<f64> = (0..=30).map(|i| f64::from(i) * 5.0).collect();
        let points = frequency_response(&model, &rpms).unwrap();
        assert_eq!(points.len(), rpms.len());
        let names: Vec<&str> = ResponsePoint::COLUMNS.iter().map(|c| c.0).collect();
        assert_eq!(
            names[..7],
            [
                "rpm",
                "frequency",
                "amplitude_top",
                "amplitude_collar_bottom",
                "wob_amplitude",
                "hook_load_amplitude",
                "acceleration_top"
            ]
        );
        let p = points[25];
        assert_eq!(p.values()[0], 125.0);
        assert!((p.frequency - 3.0 * 125.0 / 60.0).abs() < 1e-12);
        assert!(
            (p.acceleration_top - (p.frequency * std::f64::consts::TAU).powi(2) * p.amplitude_top).abs()
                < 1e-12 * p.acceleration_top
        );
        for rpm in [-1.0, f64::NAN] {
            assert!(matches!(frequency_response(&model, &[10.0, rpm]), Err(AnalyticError::InvalidRpm { .. })));
        }
    }
}
