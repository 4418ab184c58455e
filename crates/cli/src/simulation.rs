//! One time-domain simulation of a prepared model: stepper (explicit or
//! implicit, as the config says), recorder (coupling, statistics, steady
//! state, optional HDF5 samples) and progress bar, run to the end or until
//! stopped. Commands decide what to do with it.

use crate::checkpoint::{Checkpointer, Start};
use crate::prepare::Prepared;
use crate::progress::Progress;
use crate::recorder::{Recorder, STEADY_SERIES};
use bitbounce_analytic::{steady_drilling, SteadyDrilling};
use bitbounce_coupling::bounce::BounceTracker;
use bitbounce_coupling::rop::RopTracker;
use bitbounce_coupling::{RunStatistics, SteadyState, SteadyStateTracker};
use bitbounce_integrator::{
    run_span, BitContact, Bottom, Drilling, ExplicitStepper, FluidFlowLoad, ImplicitError, ImplicitStepper, Operation,
    RockSurface, RunError, RunOutcome, Scheduled, Stepper, Top,
};
use bitbounce_integrator::{BitTorqueLaw, RgdLaw, TopDriveLaw, TorsionSetup};
use bitbounce_mesh::TorsionalMesh;
use bitbounce_model::{BitModel, Contact, Scheme, TopDriveControl, TorqueLaw};
use bitbounce_state::{restore, scoped, Save, StateRecord};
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
    /// The state where it stopped (stepper, recorder, samples written), to
    /// continue it or start another run from; `None` after a failure.
    pub end_state: Option<StateRecord>,
    /// Whether a continued run's steady part (second half) could not be
    /// moved to its new duration's half: it stays the first run's.
    pub kept_steady_part: bool,
    /// `[torsion]`: the bit's speed and stick statistics (steady part).
    pub torsion: Option<crate::recorder::TorsionStatistics>,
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

/// Where the last constant stretch of the operation begins, s: the
/// schedule's last point (0 without a schedule). The steady state is
/// fitted only after it.
pub fn last_constant_stretch(model: &bitbounce_model::Model) -> f64 {
    model.schedule.as_ref().map_or(0.0, |s| s.last_change())
}

/// Where the steady part of the bounce and ROP statistics begins, s: the
/// second half of the run, and not before the last constant stretch.
pub fn steady_part_start(model: &bitbounce_model::Model) -> f64 {
    (0.5 * model.simulation.duration).max(last_constant_stretch(model))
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

/// How a run persists itself: where it starts and its checkpoints.
pub struct Persistence<'a> {
    pub start: Start<'a>,
    pub checkpoints: Option<&'a mut Checkpointer>,
}

impl Default for Persistence<'_> {
    fn default() -> Self {
        Persistence { start: Start::Rest, checkpoints: None }
    }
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
    .map(|stepper| stepper.with_fluid_flow(FluidFlowLoad::from_model(model, &prepared.mesh)))
    .and_then(|stepper| stepper.with_operation(Operation::from_model(model)))
    .and_then(|stepper| match torsion_of(prepared) {
        Some((chain, setup)) => stepper.with_torsion(&chain, setup, model.bit.wob),
        None => Ok(stepper),
    })
    .and_then(|stepper| match rgd_of(model) {
        Some((law, steady)) => {
            let kick = law.parameters.initial_kick;
            let mut stepper = stepper.with_rgd(law, model.bit.wob, steady.rop)?;
            // `bit.rgd.initial_kick`: the whole string moving down at the kick.
            if kick != 0.0 {
                let displacement = stepper.displacement().to_vec();
                stepper.set_initial_state(&displacement, &vec![kick; displacement.len()]);
            }
            Ok(stepper)
        }
        None => Ok(stepper),
    })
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
    simulate_persisted(prepared, writer, quiet, until, extra, Persistence::default())
}

/// [`simulate_observed`] from a saved state and with checkpoints.
pub fn simulate_persisted(
    prepared: &Prepared,
    writer: Option<RunWriter>,
    quiet: bool,
    until: Until<'_>,
    extra: &mut [Scheduled<'_>],
    persistence: Persistence<'_>,
) -> Simulated {
    let model = prepared.model();
    match model.simulation.scheme {
        Scheme::Explicit => {
            let mut stepper = explicit_stepper(prepared);
            simulate_with(&mut stepper, prepared, writer, quiet, until, extra, persistence)
        }
        Scheme::Implicit => match implicit_stepper(prepared) {
            Ok(mut stepper) => simulate_with(&mut stepper, prepared, writer, quiet, until, extra, persistence),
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
                end_state: None,
                kept_steady_part: false,
                torsion: None,
            },
        },
    }
}

/// The explicit stepper of a prepared model, at rest in its static state
/// (with `[torsion]` rotating; with `bit.model = "rgd"` drilling steadily).
pub fn explicit_stepper(prepared: &Prepared) -> ExplicitStepper {
    let (model, mesh, plan) = (prepared.model(), &prepared.mesh, prepared.plan);
    let mut stepper = ExplicitStepper::with_bit(
        mesh,
        Top::from_model(model),
        Bottom::from_model(model),
        RockSurface::from_model(model),
        plan.dt,
        BitContact::from_model(model),
    )
    .with_drilling(Drilling::from_model(model))
    .with_fluid_flow(FluidFlowLoad::from_model(model, mesh))
    .with_operation(Operation::from_model(model));
    if let Some((chain, setup)) = torsion_of(prepared) {
        stepper = stepper.with_torsion(&chain, setup, model.bit.wob);
        if let Some((law, steady)) = rgd_of(model) {
            stepper = stepper.with_rgd(law, model.bit.wob, steady.rop);
            // `bit.rgd.initial_kick`: the whole string moving down at the kick.
            let kick = law.parameters.initial_kick;
            if kick != 0.0 {
                let current = stepper.displacement().to_vec();
                let previous: Vec<f64> = current.iter().map(|u| u - kick * plan.dt).collect();
                stepper.set_initial_levels(&previous, &current);
            }
        }
    }
    if model.output.energy {
        // A sub-cycled bit's energy at its own sub-steps.
        stepper = stepper.with_energy_account();
    }
    stepper
}

/// The torsional chain and its ends of a model with `[torsion]` (`None`
/// without, or when a section's J cannot be formed — refused at load).
pub fn torsion_of(prepared: &Prepared) -> Option<(TorsionalMesh, TorsionSetup)> {
    let model = prepared.model();
    let torsion = model.torsion.as_ref()?;
    let sections: Vec<_> =
        model.sections.iter().enumerate().map(|(i, s)| torsion.section(s, i)).collect::<Result<_, _>>().ok()?;
    let mut chain = TorsionalMesh::new(&prepared.mesh, &model.sections, &sections);
    if model.well.survey.is_some() {
        // The static state is the torque & drag profile: its wall friction
        // (independent of the bit torque) as a load on the nodes.
        chain.lump_wall_torque(&prepared.mesh, bitbounce_coupling::torque_drag::rotating_torque(model, 0.0));
    }
    let top_drive = match torsion.top_drive.control {
        TopDriveControl::Stiff => TopDriveLaw::Stiff,
        TopDriveControl::Pi { gain_p, gain_i } => TopDriveLaw::Pi {
            inertia: torsion.top_drive.inertia,
            gain_p,
            gain_i,
            torque_limit: torsion.top_drive.torque_limit,
        },
        // `prepare` turns soft_speed into its PI gains before any run is built.
        TopDriveControl::SoftSpeed => unreachable!("top_drive.control = \"soft_speed\" is resolved in prepare"),
    };
    let law = match model.bit.torque_law {
        // The RGD law: the torsional field starts in its steady TOB; the law
        // replaces the bit's torque every step.
        _ if rgd_of(model).is_some() => BitTorqueLaw::Constant { torque: rgd_of(model).map_or(0.0, |(_, s)| s.tob) },
        TorqueLaw::Constant { torque } => BitTorqueLaw::Constant { torque },
        TorqueLaw::CoulombStribeck { static_friction, dynamic_friction, stribeck_velocity } => {
            BitTorqueLaw::CoulombStribeck {
                static_friction,
                dynamic_friction,
                stribeck_velocity,
                radius: model.bit.radius.unwrap_or(0.0),
            }
        }
    };
    Some((chain, TorsionSetup { top_drive, bit_inertia: model.bit.inertia, law, fluctuation: None }))
}

/// `bit.model = "rgd"`: the law and its steady drilling at the set WOB and
/// speed (`check`'s; `None` for the lobed bit or when it has none — a
/// non-turning bit is refused at load).
pub fn rgd_of(model: &bitbounce_model::Model) -> Option<(RgdLaw, SteadyDrilling)> {
    let BitModel::Rgd(parameters) = model.bit.model else { return None };
    let bit = crate::commands::rgd_report::rgd_bit(model)?;
    let steady = steady_drilling(&bit, model.bit.wob, crate::commands::torsion_report::set_speed(model)).ok()?;
    Some((RgdLaw { parameters, radius: bit.radius }, steady))
}

/// Steps between looks at the wall clock for a checkpoint: about 2²⁴
/// node-updates, some 10–50 ms of stepping.
fn wall_check_steps(nodes: usize) -> u64 {
    ((1u64 << 24) / nodes.max(1) as u64).max(1)
}

/// The run of one stepper with the recorder, the progress bar and `extra`,
/// from `persistence.start`, in spans between checkpoints.
fn simulate_with<S: Stepper>(
    stepper: &mut S,
    prepared: &Prepared,
    writer: Option<RunWriter>,
    quiet: bool,
    until: Until<'_>,
    extra: &mut [Scheduled<'_>],
    persistence: Persistence<'_>,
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
    let mut recorder = Recorder::new(writer, prepared.statics.clone(), plan.output_stride, steady, mesh, model);
    if let Some(interval) = model.output.profile_interval {
        // A whole number of output strides, so every snapshot is also a sample.
        let strides = (interval / (plan.dt * plan.output_stride as f64)).round().max(1.0) as u64;
        recorder.record_profiles(strides * plan.output_stride);
    }
    if until.settled {
        recorder.stop_when_settled(until.stop);
    }
    let mut outcome = Ok(RunOutcome::Complete { steps: plan.steps });
    let restored = match persistence.start {
        Start::Rest => Ok(()),
        Start::Resume(record) | Start::Initial(record) => restore(stepper, &record.subset("stepper")),
    };
    if let Err(error) = restored {
        outcome = Err(RunError::Observer { step: 0, time: 0.0, source: Box::new(error) });
    }
    // A run from another run's end state keeps that run's clock: its own
    // duration and second half count from there.
    let (first_level, t0) = match persistence.start {
        Start::Initial(_) => (stepper.step_index(), stepper.time()),
        _ => (0, 0.0),
    };
    // The steady part of the bounce and ROP statistics: the second half of
    // the run, and not before the schedule's last constant stretch.
    let half = t0 + steady_part_start(model);
    recorder.operation = crate::recorder::stores_operation(model);
    recorder.steady_from = t0 + last_constant_stretch(model);
    if model.bit.contact == Contact::Unilateral {
        recorder.track_bounces(BitContact::from_model(model), half);
    }
    recorder.rop = model.rop.as_ref().map(|r| RopTracker::new(*r, model.bit.rpm, half));
    if model.torsion.is_some() {
        let mut statistics = crate::recorder::TorsionStatistics::new(half);
        if crate::recorder::stores_rgd(model) {
            statistics.rgd = Some(crate::recorder::RgdStatistics::new(model.bit.radius.unwrap_or(0.0)));
        }
        recorder.torsion = Some(statistics);
    }
    recorder.start_at(first_level);
    let mut kept_steady_part = false;
    if let (Start::Resume(record), Ok(_)) = (persistence.start, &outcome) {
        if let Err(error) = restore(&mut recorder, &record.subset("recorder")) {
            outcome = Err(RunError::Observer { step: 0, time: 0.0, source: Box::new(error) });
        }
        // A continuation to a longer duration: its second half, if still ahead, is the new one's.
        let reached = recorder.last_time;
        let moved_bounce = recorder.bounce.as_mut().is_none_or(|b| b.restart_steady_part(half));
        let moved_rop = recorder.rop.as_mut().is_none_or(|r| r.restart_steady_part(half, reached));
        kept_steady_part = !(moved_bounce && moved_rop);
    }
    if let (Start::Resume(record), Ok(_)) = (persistence.start, &outcome) {
        // The rows the checkpoint kept rather than the file.
        if let Some(bitbounce_state::StateArray::F64(rows)) = record.entries.get("writer/rows") {
            if let Err(error) = recorder.push_rows(rows) {
                outcome = Err(RunError::Observer { step: 0, time: 0.0, source: Box::new(error) });
            }
        }
    }
    let end = first_level + plan.steps + 1;
    let mut progress = Progress::new(plan.steps, mesh.nodes(), quiet);
    let mut checkpoints = persistence.checkpoints;
    let wall_steps = wall_check_steps(mesh.nodes());
    while outcome.is_ok() && stepper.step_index() < end {
        let level = stepper.step_index();
        let next_checkpoint = checkpoints.as_ref().map_or(u64::MAX, |c| c.next_level(level));
        let span_end = match &checkpoints {
            Some(_) => end.min(next_checkpoint).min(level + wall_steps),
            None => end,
        };
        let mut observers = vec![
            Scheduled { every: 1, observer: &mut recorder as &mut dyn bitbounce_integrator::Observer },
            Scheduled { every: Progress::every(plan.steps), observer: &mut progress },
        ];
        observers.extend(extra.iter_mut().map(|o| Scheduled { every: o.every, observer: &mut *o.observer }));
        outcome = run_span(stepper, span_end, &mut observers, until.stop);
        drop(observers);
        let reached = stepper.step_index();
        let due = match (&outcome, &checkpoints) {
            // Interrupted (Ctrl-C, a signal): always saved, so it can be resumed.
            (Ok(RunOutcome::Interrupted { .. }), Some(_)) => !until.settled,
            (Ok(RunOutcome::Complete { .. }), Some(c)) => reached < end && (reached == next_checkpoint || c.wall_due()),
            _ => false,
        };
        if due {
            if let Some(checkpointer) = checkpoints.as_deref_mut() {
                if let Err(error) = write_checkpoint(stepper, &mut recorder, checkpointer) {
                    outcome = Err(RunError::Observer { step: reached, time: stepper.time(), source: error });
                }
            }
        }
        if matches!(outcome, Ok(RunOutcome::Interrupted { .. })) {
            break;
        }
    }
    if let Ok(RunOutcome::Complete { .. }) = outcome {
        outcome = Ok(RunOutcome::Complete { steps: plan.steps });
    }
    progress.finish();
    let (writer, written) = recorder.take_writer();
    if let (Ok(_), Err(error)) = (&outcome, written) {
        // The writer thread's error, found when it was joined: reported at
        // the last level observed (the run's last step, or where it stopped).
        let step = stepper.step_index().min(end).saturating_sub(1);
        outcome = Err(RunError::Observer { step, time: step as f64 * plan.dt, source: Box::new(error) });
    }
    // The end state, for a run that has a file to keep it in; it counts every
    // sample as in the file (it is, once finished).
    let end_state = match (&outcome, &writer) {
        (Ok(_), Some(_)) => {
            let samples = recorder.samples();
            save_state(stepper, &mut recorder, (samples, Vec::new())).ok()
        }
        _ => None,
    };
    Simulated {
        outcome,
        statistics: recorder.statistics.clone(),
        steady: recorder.steady.result(),
        simulated: recorder.last_time,
        bounce: recorder.bounce.take(),
        rop: recorder.rop,
        contact_residual: stepper.contact_residual(),
        writer,
        end_state,
        kept_steady_part,
        torsion: recorder.torsion.take(),
    }
}

/// The whole state between two steps: the stepper's, the recorder's and
/// the number of samples in the file.
fn save_state<S: Stepper>(
    stepper: &mut S,
    recorder: &mut Recorder<'_>,
    (samples, rows): (usize, Vec<f64>),
) -> Result<StateRecord, bitbounce_state::StateError> {
    let mut save = Save::default();
    scoped(&mut save, "stepper", stepper)?;
    scoped(&mut save, "recorder", recorder)?;
    save.record.entries.insert("writer/samples".into(), bitbounce_state::StateArray::U64(vec![samples as u64]));
    save.record.entries.insert("writer/rows".into(), bitbounce_state::StateArray::F64(rows));
    Ok(save.record)
}

/// One checkpoint: the samples so far made durable in the file first, then
/// the state written atomically beside it (so the checkpoint never names
/// samples the file may have lost).
fn write_checkpoint<S: Stepper>(
    stepper: &mut S,
    recorder: &mut Recorder<'_>,
    checkpointer: &mut Checkpointer,
) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let samples = recorder.sync_writer()?;
    let record = save_state(stepper, recorder, samples)?;
    checkpointer.save(&record, stepper.step_index(), stepper.time())?;
    Ok(())
}
