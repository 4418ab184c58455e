//! Parallel time-domain sweeps: every case of a cartesian product of config
//! values, each run from rest until its steady state has settled (or a
//! maximum duration), reduced to one row of figures, with the analytic
//! values beside them on request. Cases run in parallel (rayon); each is
//! deterministic, so results are bit-identical whatever the thread count.
//! Nothing touches HDF5 here: the command writes the table from one place.

pub mod cases;
pub mod journal;
pub mod onset;
pub mod shard;
pub mod slurm;
pub mod spec;

use crate::failure::{Classify, Failure};
use crate::prepare::{check_memory, prepare_loaded, Prepared};
use crate::simulation::{simulate_observed, Until};
use bitbounce_analytic::steady_state;
use bitbounce_coupling::{transient_decay_time, MIN_SAMPLES_PER_PERIOD};
use bitbounce_integrator::{Observer, ObserverError, RunError, RunOutcome, Scheduled, StateView, StepPlan};
use bitbounce_mesh::Mesh;
use bitbounce_model::{load_str_in, Contact, LoadedConfig, Scheme};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// The time-domain figures of a case, with their units, in column order.
pub const QUANTITIES: [(&str, &str); 34] = [
    ("amplitude_top", "m"),
    ("amplitude_collar_bottom", "m"),
    ("amplitude_bit", "m"),
    ("wob_fluctuation", "N"),
    ("wob_fluctuation_percent", "%"),
    ("hook_load_fluctuation", "N"),
    ("hook_load_scenario1_fluctuation", "N"),
    ("hook_load_scenario2_fluctuation", "N"),
    ("acceleration_top", "m/s^2"),
    ("acceleration_collar_bottom", "m/s^2"),
    ("lift_off_fraction", "1"),
    ("settled", "1"),
    ("simulated_time", "s"),
    ("rop_mean", "m/s"),
    ("rop_static", "m/s"),
    ("rop_reduction_percent", "%"),
    ("decay_rate", "1/s"),
    ("transient_decay_time", "s"),
    // Extremes over every step of the whole run (start-up included), and
    // the bounces of its steady part (unilateral; NaN when bonded).
    ("peak_wob", "N"),
    ("min_wob", "N"),
    ("peak_contact_force", "N"),
    ("peak_bit_acceleration", "m/s^2"),
    ("bounces_per_second", "1/s"),
    ("mean_flight_time", "s"),
    ("peak_hook_load", "N"),
    // `[torsion]` (explicit): the bit's rotation over the second half of
    // the run (NaN without the torsional field) — RPM × WOB stick-slip maps.
    ("stick_fraction", "1"),
    ("stick_slip_severity", "1"),
    ("bit_rpm_min", "rpm"),
    ("bit_rpm_max", "rpm"),
    // `bit.model = "rgd"`: the law over the same steps, as the run summary
    // has them (`RgdStatistics::figures`; NaN for another bit): the
    // fraction of steps off the rock, Teale's MSE (NaN when the mean ROP
    // is not positive) and the mean ROP (slope of the bit's advance).
    ("bit_bounce_fraction", "1"),
    ("mse", "Pa"),
    ("rgd_rop_mean", "m/s"),
    // The case's dimensionless groups of the 2007 paper, as `check` prints
    // them (`RgdReport`, NaN for another bit): the scaled speed ω₀t_* and
    // the scaled depth of cut δ₀ = d₀/L_* of its steady drilling — the
    // axes of the dimensionless regime map (`plot --dimensionless`).
    ("scaled_speed", "1"),
    ("scaled_depth_of_cut", "1"),
];

/// The analytic figures, with their units, in column order.
pub const ANALYTIC_QUANTITIES: [(&str, &str); 7] = [
    ("amplitude_top", "m"),
    ("amplitude_collar_bottom", "m"),
    ("wob_fluctuation", "N"),
    ("hook_load_fluctuation", "N"),
    ("hook_load_scenario1_fluctuation", "N"),
    ("hook_load_scenario2_fluctuation", "N"),
    ("acceleration_top", "m/s^2"),
];

/// How each case runs.
#[derive(Debug, Clone, Copy)]
pub struct SweepSettings {
    /// Longest a case may run, s.
    pub max_duration: f64,
    /// No `--max-duration` given: a bonded case runs at least until its
    /// start-up transient has decayed (past `max_duration` if need be).
    pub extend_to_decay: bool,
    /// Period-to-period change at which a case has settled.
    pub tolerance: f64,
    pub analytic: bool,
}

/// One case's row.
#[derive(Debug, Clone)]
pub struct CaseResult {
    pub time_domain: [f64; QUANTITIES.len()],
    pub analytic: Option<[f64; ANALYTIC_QUANTITIES.len()]>,
    /// Why the case failed, if it did (its figures are then NaN).
    pub failure: Option<String>,
}

/// The base of every case, read once: the config text (plus `--set`), to
/// which each case adds its `--vary` values. Cases are made from it one at a
/// time, so a sweep's memory does not grow with its case count.
pub struct SweepBase<'a> {
    pub text: String,
    pub origin: String,
    /// Where the config's relative file names (a survey) are.
    pub dir: std::path::PathBuf,
    pub overrides: &'a [String],
}

impl<'a> SweepBase<'a> {
    pub fn read(config: &Path, overrides: &'a [String]) -> Result<Self, Failure> {
        let text = bitbounce_model::read_config_text(config).bad_input()?;
        Ok(SweepBase {
            text,
            origin: config.display().to_string(),
            dir: config.parent().unwrap_or(Path::new("")).to_path_buf(),
            overrides,
        })
    }
}

/// Loads one case (`case`: its `--set` values): bad input names the case.
/// The memory guard comes before any mesh is built.
pub fn load_case(base: &SweepBase<'_>, case: &[String], settings: &SweepSettings) -> Result<LoadedConfig, Failure> {
    let all: Vec<String> = base.overrides.iter().chain(case).cloned().collect();
    let context = || format!("sweep case {}", case.join(" "));
    let mut loaded = load_str_in(&base.text, &base.origin, &base.dir, &all).bad_input_with(context())?;
    loaded.model.simulation.duration = settings.max_duration;
    loaded.model.simulation.steady_tolerance = settings.tolerance;
    check_memory(&loaded.model).map_err(|f| Failure::BadInput(anyhow::anyhow!("{}: {}", context(), f.message())))?;
    // A sweep stores no series: the output interval only samples the
    // steady-state fit, so where a case's step (a deeper string, a
    // coarser mesh) exceeds it, it takes the step instead of failing.
    let simulation = &loaded.model.simulation;
    let dt = match simulation.scheme {
        Scheme::Explicit => {
            let mesh = Mesh::new(&loaded.model.sections, simulation.elements).bad_input_with(context())?;
            simulation.courant * mesh.wave_time_step()
        }
        Scheme::Implicit => simulation.time_step.unwrap_or(0.0),
    };
    // The fit is sampled at least MIN_SAMPLES_PER_PERIOD times a period.
    let omega = loaded.model.bit.excitation_angular_frequency();
    let fine = if omega > 0.0 { std::f64::consts::TAU / omega / MIN_SAMPLES_PER_PERIOD } else { f64::INFINITY };
    loaded.model.simulation.output_interval = simulation.output_interval.min(fine).max(dt);
    Ok(loaded)
}

/// Loads and prepares one case (mesh, plan, factorisation).
pub fn prepare_case(base: &SweepBase<'_>, case: &[String], settings: &SweepSettings) -> Result<Prepared, Failure> {
    prepare_loaded_case(load_case(base, case, settings)?, case, settings)
}

/// Checks a case loaded by [`load_case`] as [`prepare_loaded_case`] would
/// prepare it (mesh, plan, an implicit case's factorisation), without its
/// decay rate: the checking pass keeps nothing of it.
pub fn check_loaded_case(loaded: LoadedConfig, case: &[String]) -> Result<(), Failure> {
    let options = crate::prepare::PrepareOptions { skip_decay_rate: true, ..Default::default() };
    crate::prepare::prepare_loaded_with(loaded, options).map(drop).map_err(|f| named_case(case, f))
}

/// A failure of `case`, with the case named.
fn named_case(case: &[String], f: Failure) -> Failure {
    let message = format!("sweep case {}: {}", case.join(" "), f.message());
    match f {
        Failure::BadInput(_) => Failure::BadInput(anyhow::anyhow!(message)),
        Failure::Runtime(_) => Failure::Runtime(anyhow::anyhow!(message)),
    }
}

/// Prepares a case loaded by [`load_case`]; errors name the case. With
/// [`SweepSettings::extend_to_decay`] a bonded case's duration is raised to
/// its [`transient_decay_time`] plus the fit window and two periods, so it
/// can settle.
pub fn prepare_loaded_case(
    loaded: LoadedConfig,
    case: &[String],
    settings: &SweepSettings,
) -> Result<Prepared, Failure> {
    let named = |f: Failure| named_case(case, f);
    let mut prepared = prepare_loaded(loaded).map_err(named)?;
    let model = prepared.model();
    let omega = model.bit.excitation_angular_frequency();
    if settings.extend_to_decay && model.bit.contact == Contact::Bonded && model.rop.is_none() && omega > 0.0 {
        if let Some(rate) = prepared.decay_rate {
            let periods = (model.simulation.steady_periods + 2) as f64 * std::f64::consts::TAU / omega;
            let needed = transient_decay_time(rate, model.bit.ramp, settings.tolerance) + periods;
            if needed.is_finite() && needed > model.simulation.duration {
                prepared.config.model.simulation.duration = needed;
                prepared.plan = StepPlan::of(prepared.model(), &prepared.mesh, false).bad_input().map_err(named)?;
            }
        }
    }
    Ok(prepared)
}

/// Raises a case's own stop flag when the process is asked to stop, so a
/// signal ends the running cases at their next few steps.
struct InterruptRelay<'a> {
    interrupt: &'a AtomicBool,
    stop: &'a AtomicBool,
}

impl Observer for InterruptRelay<'_> {
    fn observe(&mut self, _: &StateView<'_>) -> Result<(), ObserverError> {
        if self.interrupt.load(Ordering::Relaxed) {
            self.stop.store(true, Ordering::Relaxed);
        }
        Ok(())
    }
}

/// Steps between two looks at the interrupt flag.
const INTERRUPT_EVERY: u64 = 256;

/// Runs one case to its steady state (bonded), or for its whole maximum
/// duration (unilateral contact or `[rop]`: the lift-off fraction and the
/// mean ROP are those of the second half of the run, which a settled stop
/// could leave empty).
/// `None` when `interrupt` was raised before the case finished (its figures
/// would not be those of a whole run).
pub fn run_case(prepared: &Prepared, settings: &SweepSettings, interrupt: &AtomicBool) -> Option<CaseResult> {
    let stop = AtomicBool::new(false);
    let model = prepared.model();
    // The axial settling says nothing of the torsional steady state: a
    // torsional case runs its whole duration, its figures are those of the
    // second half (like a bounce's).
    let settled = model.bit.contact == Contact::Bonded && model.rop.is_none() && model.torsion.is_none();
    let mut relay = InterruptRelay { interrupt, stop: &stop };
    let simulated = simulate_observed(
        prepared,
        None,
        true,
        Until { stop: Some(&stop), settled },
        &mut [Scheduled { every: INTERRUPT_EVERY, observer: &mut relay }],
    );
    if interrupt.load(Ordering::Relaxed) {
        return None;
    }
    let failure = match &simulated.outcome {
        Ok(RunOutcome::Complete { .. } | RunOutcome::Interrupted { .. }) => None,
        Err(e @ (RunError::Unstable { .. } | RunError::Observer { .. } | RunError::Failed { .. })) => {
            Some(e.to_string())
        }
    };
    let amplitude = |series: &str| if failure.is_some() { f64::NAN } else { simulated.steady_amplitude(series) };
    let wob = amplitude("wob");
    let wob_mean = model.bit.wob;
    let extreme = |value: f64| if failure.is_some() { f64::NAN } else { value };
    // NaN without the torsional field, on failure, or with no step in the steady part.
    let torsion = |figure: fn(&crate::recorder::TorsionStatistics) -> f64| match &simulated.torsion {
        Some(t) if failure.is_none() && t.steps > 0 => figure(t),
        _ => f64::NAN,
    };
    let time_domain = [
        amplitude("displacement_top"),
        amplitude("displacement_collar_bottom"),
        model.bit.amplitude,
        wob,
        100.0 * wob / wob_mean,
        amplitude("hook_load"),
        amplitude("hook_load_scenario1"),
        amplitude("hook_load_scenario2"),
        amplitude("acceleration_top"),
        amplitude("acceleration_collar_bottom"),
        match &simulated.bounce {
            Some(bounce) if failure.is_none() => bounce.lift_off_fraction(),
            Some(_) => f64::NAN,
            None => lift_off_fraction(wob_mean, wob),
        },
        if simulated.steady.settled { 1.0 } else { 0.0 },
        simulated.simulated,
        // `[rop]`: mean ROP over the second half of the run, the law at WOB0
        // and the reduction (NaN without one).
        match &simulated.rop {
            Some(rop) if failure.is_none() => rop.steady.mean_rop(),
            _ => f64::NAN,
        },
        simulated.rop.as_ref().map_or(f64::NAN, |rop| rop.rop_at(wob_mean)),
        match &simulated.rop {
            Some(rop) if failure.is_none() => rop.reduction_percent(wob_mean),
            _ => f64::NAN,
        },
        prepared.decay_rate.unwrap_or(f64::NAN),
        prepared.decay_rate.map_or(f64::NAN, |rate| transient_decay_time(rate, model.bit.ramp, settings.tolerance)),
        extreme(simulated.statistics.wob.max),
        extreme(simulated.statistics.wob.min),
        // The largest force of any landing (unilateral), NaN when bonded or without one.
        match &simulated.bounce {
            Some(bounce) if failure.is_none() => {
                bounce.bounces().map(|b| b.peak_impact_force).filter(|f| f.is_finite()).fold(f64::NAN, f64::max)
            }
            _ => f64::NAN,
        },
        extreme(simulated.statistics.acceleration_bit.peak_magnitude()),
        match &simulated.bounce {
            Some(bounce) if failure.is_none() => bounce.bounces_per_second(),
            _ => f64::NAN,
        },
        match &simulated.bounce {
            Some(bounce) if failure.is_none() => mean_flight_time(bounce),
            _ => f64::NAN,
        },
        extreme(simulated.statistics.hook_load.max),
        torsion(|t| t.stick_fraction()),
        torsion(|t| t.severity()),
        torsion(|t| t.omega_min * RAD_PER_S_TO_RPM),
        torsion(|t| t.omega_max * RAD_PER_S_TO_RPM),
        torsion(|t| t.rgd.as_ref().map_or(f64::NAN, |rgd| rgd.figures(t.omega_mean()).bit_bounce_fraction)),
        torsion(|t| t.rgd.as_ref().map_or(f64::NAN, |rgd| rgd.figures(t.omega_mean()).mse)),
        torsion(|t| t.rgd.as_ref().map_or(f64::NAN, |rgd| rgd.figures(t.omega_mean()).rop_mean)),
        rgd_group(model, "scaled speed"),
        rgd_group(model, "scaled depth of cut"),
    ];
    let analytic = settings.analytic.then(|| {
        let omega = model.bit.excitation_angular_frequency();
        match steady_state(model, omega) {
            Ok(exact) => [
                exact.amplitude_top(),
                exact.amplitude_collar_bottom(),
                exact.wob().amplitude(),
                exact.hook_load().amplitude(),
                exact.hook_load_scenario1().amplitude(),
                exact.hook_load_scenario2().amplitude(),
                exact.acceleration_top().amplitude(),
            ],
            Err(_) => [f64::NAN; ANALYTIC_QUANTITIES.len()],
        }
    });
    Some(CaseResult { time_domain, analytic, failure })
}

/// The dimensionless group `name` of an RGD case's steady drilling, as
/// `check` prints it; NaN for another bit or one with no steady state.
fn rgd_group(model: &bitbounce_model::Model, name: &str) -> f64 {
    let torsion = crate::commands::torsion_report::torsion_of(model).ok().flatten();
    let report = torsion.and_then(|t| crate::commands::rgd_report::RgdReport::of(model, &t)).and_then(Result::ok);
    report.map_or(f64::NAN, |r| r.group(name))
}

/// rad/s to rpm.
const RAD_PER_S_TO_RPM: f64 = 60.0 / std::f64::consts::TAU;

/// Mean duration of the finished flights of the steady part, s (NaN: none).
fn mean_flight_time(bounce: &bitbounce_coupling::bounce::BounceTracker) -> f64 {
    let flights: Vec<f64> = bounce.steady_bounces().map(|b| b.flight_duration()).filter(|d| d.is_finite()).collect();
    if flights.is_empty() {
        f64::NAN
    } else {
        flights.iter().sum::<f64>() / flights.len() as f64
    }
}

/// Fraction of a period a bonded WOB `mean + A sin(ωt + φ)` is tensile —
/// the linear model's would-be lift-off: `acos(mean/A)/π` when `A > mean`.
pub fn lift_off_fraction(mean: f64, amplitude: f64) -> f64 {
    if amplitude.is_nan() || amplitude <= mean {
        0.0
    } else {
        (mean / amplitude).acos() / std::f64::consts::PI
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lift_off_fraction_of_a_sine() {
        assert_eq!(lift_off_fraction(100.0, 50.0), 0.0);
        // Zero mean: tensile half the time.
        assert!((lift_off_fraction(0.0, 1.0) - 0.5).abs() < 1e-15);
        // mean = A/2: tensile while sin < −1/2, a third of the period.
        assert!((lift_off_fraction(1.0, 2.0) - 1.0 / 3.0).abs() < 1e-15);
    }
}
