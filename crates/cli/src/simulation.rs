//! One time-domain simulation of a prepared model: stepper, recorder
//! (coupling, statistics, steady state, optional HDF5 samples) and progress
//! bar, run to the end or until stopped. Commands decide what to do with it.

use crate::prepare::Prepared;
use crate::progress::Progress;
use crate::recorder::{Recorder, STEADY_SERIES};
use bitbounce_coupling::{RunStatistics, SteadyState, SteadyStateTracker};
use bitbounce_integrator::{run, Bottom, ExplicitStepper, RockSurface, RunError, RunOutcome, Scheduled, Top};
use bitbounce_store::RunWriter;
use std::sync::atomic::AtomicBool;

/// What a simulation produced.
pub struct Simulated {
    pub outcome: Result<RunOutcome, RunError>,
    pub statistics: RunStatistics,
    /// The periodic steady state at the end, of [`STEADY_SERIES`].
    pub steady: SteadyState,
    /// Time of the last stored sample, s.
    pub simulated: f64,
    /// The writer it was given, with every sample pushed, not yet finished.
    pub writer: Option<RunWriter>,
}

impl Simulated {
    /// First-harmonic amplitude of a steady series by name (NaN if none).
    pub fn steady_amplitude(&self, series: &str) -> f64 {
        STEADY_SERIES
            .iter()
            .position(|s| *s == series)
            .and_then(|i| self.steady.harmonics[i])
            .map_or(f64::NAN, |h| h.amplitude)
    }
}

/// How a simulation ends besides running its full duration.
#[derive(Debug, Clone, Copy, Default)]
pub struct Until<'a> {
    /// Stop when this flag is raised (Ctrl-C).
    pub stop: Option<&'a AtomicBool>,
    /// Stop as soon as the steady state has settled (raising `stop`, which
    /// must then be given).
    pub settled: bool,
}

/// Runs `prepared` from rest, storing samples in `writer` when given.
pub fn simulate(prepared: &Prepared, writer: Option<RunWriter>, quiet: bool, until: Until<'_>) -> Simulated {
    let (model, mesh, plan) = (prepared.model(), &prepared.mesh, prepared.plan);
    let mut stepper = ExplicitStepper::new(
        mesh,
        Top::from_model(model),
        Bottom::from_model(model),
        RockSurface::from_model(model),
        plan.dt,
    );
    let steady = SteadyStateTracker::new(
        STEADY_SERIES.len(),
        model.bit.excitation_angular_frequency(),
        model.simulation.steady_periods,
        model.simulation.steady_tolerance,
    );
    let mut recorder = Recorder::new(writer, prepared.statics.clone(), plan.output_stride, steady);
    if until.settled {
        recorder.stop_when_settled(until.stop);
    }
    let mut progress = Progress::new(plan.steps, mesh.nodes(), quiet);
    let outcome = run(
        &mut stepper,
        plan.steps,
        &mut [
            Scheduled { every: 1, observer: &mut recorder },
            Scheduled { every: Progress::every(plan.steps), observer: &mut progress },
        ],
        until.stop,
    );
    progress.finish();
    Simulated {
        outcome,
        statistics: recorder.statistics.clone(),
        steady: recorder.steady.result(),
        simulated: recorder.last_time,
        writer: recorder.into_writer(),
    }
}
