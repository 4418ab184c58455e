//! One time-domain simulation of a prepared model: stepper (explicit or
//! implicit, as the config says), recorder (coupling, statistics, steady
//! state, optional HDF5 samples) and progress bar, run to the end or until
//! stopped. Commands decide what to do with it.

use crate::prepare::Prepared;
use crate::progress::Progress;
use crate::recorder::{Recorder, STEADY_SERIES};
use bitbounce_coupling::bounce::BounceTracker;
use bitbounce_coupling::rop::RopTracker;
use bitbounce_coupling::{RunStatistics, SteadyState, SteadyStateTracker};
use bitbounce_integrator::{
    run, BitContact, Bottom, Drilling, ExplicitStepper, ImplicitError, ImplicitStepper, RockSurface, RunError,
    RunOutcome, Scheduled, Stepper, Top,
};
use bitbounce_model::{Contact, Scheme};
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
    /// Unilateral contact: every bounce and the steady-part statistics
    /// (the second half of the run).
    pub bounce: Option<BounceTracker>,
    /// `[rop]`: the drilled depth and ROP (steady part: the second half).
    pub rop: Option<RopTracker>,
    /// Implicit unilateral contact: the largest residual of the contact law
    /// after a step, N (rounding: it is solved exactly).
    pub contact_residual: Option<f64>,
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
    simulate_observed(prepared, writer, quiet, until, &mut [])
}

/// The implicit stepper of a prepared model (`simulation.time_step`,
/// `simulation.rho_infinity`); [`crate::prepare`] builds one to refuse
/// systems that cannot be factorised before anything is written.
pub fn implicit_stepper(prepared: &Prepared) -> Result<ImplicitStepper, ImplicitError> {
    let model = prepared.model();
    ImplicitStepper::with_bit(
        &prepared.mesh,
        Top::from_model(model),
        Bottom::from_model(model),
        RockSurface::from_model(model),
        prepared.plan.dt,
        model.simulation.rho_infinity,
        BitContact::from_model(model),
    )
    .and_then(|stepper| stepper.with_linear_solver(model.simulation.linear_solver))
    .map(|stepper| stepper.with_drilling(Drilling::from_model(model)))
}

/// [`simulate`] with more observers beside the recorder and progress bar
/// (validation collects series this way).
pub fn simulate_observed(
    prepared: &Prepared,
    writer: Option<RunWriter>,
    quiet: bool,
    until: Until<'_>,
    extra: &mut [Scheduled<'_>],
) -> Simulated {
    let (model, mesh, plan) = (prepared.model(), &prepared.mesh, prepared.plan);
    match model.simulation.scheme {
        Scheme::Explicit => {
            let mut stepper = ExplicitStepper::with_bit(
                mesh,
                Top::from_model(model),
                Bottom::from_model(model),
                RockSurface::from_model(model),
                plan.dt,
                BitContact::from_model(model),
            )
            .with_drilling(Drilling::from_model(model));
            simulate_with(&mut stepper, prepared, writer, quiet, until, extra)
        }
        Scheme::Implicit => match implicit_stepper(prepared) {
            Ok(mut stepper) => simulate_with(&mut stepper, prepared, writer, quiet, until, extra),
            // Unreachable through `prepare`, which refuses such systems as bad
            // input; a hand-built `Prepared` gets the reason at step 0.
            Err(error) => Simulated {
                outcome: Err(RunError::Observer { step: 0, time: 0.0, source: Box::new(error) }),
                statistics: RunStatistics::default(),
                steady: SteadyStateTracker::new(STEADY_SERIES.len(), 1.0, 2, 1.0).result(),
                simulated: 0.0,
                bounce: None,
                rop: None,
                contact_residual: None,
                writer,
            },
        },
    }
}

/// The run of one stepper with the recorder, the progress bar and `extra`.
fn simulate_with<S: Stepper>(
    stepper: &mut S,
    prepared: &Prepared,
    writer: Option<RunWriter>,
    quiet: bool,
    until: Until<'_>,
    extra: &mut [Scheduled<'_>],
) -> Simulated {
    let (model, mesh, plan) = (prepared.model(), &prepared.mesh, prepared.plan);
    let mut steady = SteadyStateTracker::new(
        STEADY_SERIES.len(),
        model.bit.excitation_angular_frequency(),
        model.simulation.steady_periods,
        model.simulation.steady_tolerance,
    )
    .with_sample_interval(plan.output_interval());
    if let Some(rate) = prepared.decay_rate {
        steady = steady.with_transient_decay(rate, model.bit.ramp);
    }
    let mut recorder = Recorder::new(writer, prepared.statics.clone(), plan.output_stride, steady);
    if until.settled {
        recorder.stop_when_settled(until.stop);
    }
    if model.bit.contact == Contact::Unilateral {
        recorder.track_bounces(BitContact::from_model(model), 0.5 * model.simulation.duration);
    }
    recorder.rop = model.rop.as_ref().map(|r| RopTracker::new(*r, model.bit.rpm, 0.5 * model.simulation.duration));
    let mut progress = Progress::new(plan.steps, mesh.nodes(), quiet);
    let mut observers = vec![
        Scheduled { every: 1, observer: &mut recorder },
        Scheduled { every: Progress::every(plan.steps), observer: &mut progress },
    ];
    observers.extend(extra.iter_mut().map(|o| Scheduled { every: o.every, observer: &mut *o.observer }));
    let mut outcome = run(stepper, plan.steps, &mut observers, until.stop);
    drop(observers);
    progress.finish();
    let (writer, written) = recorder.take_writer();
    if let (Ok(_), Err(error)) = (&outcome, written) {
        // The writer thread's error, found when it was joined: reported at
        // the last level observed (the run's last step, or where it stopped).
        let step = stepper.step_index().min(plan.steps);
        outcome = Err(RunError::Observer { step, time: step as f64 * plan.dt, source: Box::new(error) });
    }
    Simulated {
        outcome,
        statistics: recorder.statistics.clone(),
        steady: recorder.steady.result(),
        simulated: recorder.last_time,
        bounce: recorder.bounce.take(),
        rop: recorder.rop,
        contact_residual: stepper.contact_residual(),
        writer,
    }
}
