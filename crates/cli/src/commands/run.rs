//! `bitbounce run CONFIG [-o OUT.h5] [--set K=V]… [--quiet]`: a time-domain
//! run, written to HDF5 as it goes, with a summary at the end; checkpointed
//! (`--checkpoint-interval`), resumed or continued (`--resume`), or started
//! from another run's end state (`--initial-state`).

use crate::checkpoint::{check_initial_state, check_resumable, Checkpointer, Start};
use crate::failure::{Classify, Failure, SimulationFailure};
use crate::output_file::{check_no_partial, check_resume_target, check_run_output, config_inputs, store_failure};
use crate::prepare::{prepare_with, PrepareOptions, Prepared};
use crate::recorder::{float_type, run_series};
use crate::recorder::{tracks_bounces, EVENT_BLOCK};
use crate::simulation::{simulate_persisted, Persistence, Simulated, Until};
use crate::summary::EVENT_COLUMNS;
use crate::summary::{
    bounce_attributes, print_bounce, print_rop, print_steady_state, print_summary, print_tensile_wob, rop_attributes,
    steady_attributes, steady_part, summary_attributes, write_bottom_events, write_events,
};
use anyhow::anyhow;
use bitbounce_coupling::bounce::BounceTracker;
use bitbounce_coupling::rop::RopTracker;
use bitbounce_coupling::{RunStatistics, SteadyState};
use bitbounce_integrator::{RunError, RunOutcome};
use bitbounce_state::{StateArray, StateRecord};
use bitbounce_store::{
    checkpoint_path, partial_path, read_state, AttrValue, Checkpoint, RunStatus, RunWriter, Storage,
};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// Samples buffered per series before they are appended to the file
/// (the chunk of [`Storage::RUN`], chosen with its filter by measurement).
const CHUNK_SAMPLES: usize = Storage::RUN.chunk_len;

/// Default output: the config's file name with `.h5`, in the current directory.
fn default_output(config: &Path) -> PathBuf {
    let stem = config.file_stem().map(|s| s.to_os_string()).unwrap_or_else(|| "run".into());
    PathBuf::from(stem).with_extension("h5")
}

/// What a finished (or stopped) run produced.
pub struct RunReport {
    pub path: PathBuf,
    pub statistics: RunStatistics,
    /// The periodic steady state at the end, of [`STEADY_SERIES`].
    pub steady: SteadyState,
    /// Time of the last stored sample, s.
    pub simulated: f64,
    /// Unilateral contact: the bounces and their steady statistics.
    pub bounce: Option<BounceTracker>,
    /// `[rop]`: drilled depth and ROP.
    pub rop: Option<RopTracker>,
    /// Implicit unilateral contact: the contact law's largest residual, N.
    pub contact_residual: Option<f64>,
    /// `[torsion]`: the bit's rotation (stick-slip severity, stick fraction).
    pub torsion: Option<crate::recorder::TorsionStatistics>,
}

/// What `bitbounce run` was asked besides the config.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    pub output: Option<PathBuf>,
    pub overrides: Vec<String>,
    /// No progress bar and no summary.
    pub quiet: bool,
    /// Accept an implicit time step above a quarter of the excitation period.
    pub force: bool,
    /// Replace an existing output file.
    pub overwrite: bool,
    /// Continue from the newest checkpoint, or a finished or interrupted run's end.
    pub resume: bool,
    /// `--checkpoint-interval T|off`: `simulation.checkpoint_interval`.
    pub checkpoint_interval: Option<String>,
    /// Start from the end state of this run file (or checkpoint).
    pub initial_state: Option<PathBuf>,
}

/// `bitbounce run`.
pub fn run(config: &Path, options: RunOptions) -> Result<(), Failure> {
    let mut overrides = options.overrides.clone();
    if let Some(interval) = &options.checkpoint_interval {
        overrides.push(format!("simulation.checkpoint_interval={interval}"));
    }
    let prepared =
        prepare_with(config, &overrides, PrepareOptions { force: options.force, ..PrepareOptions::default() })?;
    let output = options.output.clone().unwrap_or_else(|| default_output(config));
    let mut inputs = config_inputs(config);
    inputs.extend(options.initial_state.iter().cloned());
    let start = if options.resume {
        if options.initial_state.is_some() {
            return Err(anyhow!(
                "--resume continues OUT.h5 itself; --initial-state starts a new run from another: give one"
            ))
            .bad_input();
        }
        check_resume_target(&output, &inputs)?;
        StartFrom::Resume(find_resume(&output, &prepared)?)
    } else {
        let hint = format!("bitbounce run {} -o {}", config.display(), output.display());
        check_run_output(&output, &inputs, options.overwrite, &hint)?;
        // After the path checks (an input, an existing file), before anything is written.
        crate::commands::export::require_hdf5_output(&output)?;
        let checkpoint = checkpoint_path(&output);
        if std::fs::symlink_metadata(&checkpoint).is_ok() {
            return Err(anyhow!(
                "{} exists: the checkpoint of an unfinished run of {}; `{hint} --resume` continues it, or remove it to start again",
                checkpoint.display(),
                output.display()
            ))
            .bad_input();
        }
        match &options.initial_state {
            Some(old) => {
                let saved =
                    read_state(old).bad_input_with(format!("cannot read the initial state from {}", old.display()))?;
                check_initial_state(&saved, &prepared).bad_input()?;
                StartFrom::Initial(saved)
            }
            None => StartFrom::Rest,
        }
    };
    for warning in prepared.warnings() {
        errln!("warning: {warning}");
    }
    // Ctrl-C, SIGTERM and SIGHUP raise the flag; the run stops at its next step.
    crate::interrupt::poll();
    let report = execute_from(&prepared, &output, options.quiet, crate::interrupt::flag(), &start, options.overwrite)?;
    if !options.quiet {
        let (mesh, plan) = (&prepared.mesh, prepared.plan);
        outln!("bitbounce run: {}", prepared.model().title);
        outln!(
            "{} elements, {} scheme, dt = {:.4e} s (Courant {:.3}), {} steps, {} samples every {:.4e} s → {}",
            mesh.elements(),
            prepared.model().simulation.scheme.as_str(),
            plan.dt,
            plan.courant,
            plan.steps,
            plan.samples(),
            plan.output_interval(),
            report.path.display()
        );
        print_summary(&report.statistics, &prepared.statics, report.simulated);
        let model = prepared.model();
        let part = steady_part(crate::simulation::steady_part_start(model), model.simulation.duration);
        if model.schedule.is_some() {
            outln!(
                "  (the whole run, every change of the schedule included; the schedule is constant from t = {:.3} s)",
                crate::simulation::last_constant_stretch(model)
            );
        }
        match &report.bounce {
            Some(bounce) => print_bounce(bounce, report.contact_residual, &part),
            None => print_tensile_wob(&report.statistics),
        }
        if let Some(rop) = &report.rop {
            print_rop(rop, prepared.statics.wob, feed_rate(prepared.model()), &part);
        }
        if let Some(torsion) = &report.torsion {
            crate::summary::print_torsion(torsion, &part);
        }
        print_steady_state(
            &report.steady,
            prepared.model().simulation.steady_periods,
            crate::simulation::last_constant_stretch(prepared.model()),
        );
    }
    Ok(())
}

/// Where a run starts, with what it was read from.
pub enum StartFrom {
    Rest,
    /// The newest saved state of OUT.h5 itself.
    Resume(Resumed),
    /// Another run's end state.
    Initial(Checkpoint),
}

/// The state `--resume` continues, and where it came from.
pub struct Resumed {
    pub saved: Checkpoint,
    /// From `OUT.h5.checkpoint` (the `.partial` goes on), or from a
    /// finished or interrupted `OUT.h5`'s end state (copied to a new `.partial`).
    pub from_checkpoint: bool,
}

/// The newest saved state of `output`: its checkpoint if there is one
/// (newer than any finished file, which removes it), else the end state
/// of a finished or interrupted `OUT.h5`. Checks the config against it.
fn find_resume(output: &Path, prepared: &Prepared) -> Result<Resumed, Failure> {
    let checkpoint = checkpoint_path(output);
    let (saved, from_checkpoint) = if std::fs::symlink_metadata(&checkpoint).is_ok() {
        let saved =
            read_state(&checkpoint).bad_input_with(format!("cannot read the checkpoint {}", checkpoint.display()))?;
        if std::fs::symlink_metadata(partial_path(output)).is_err() {
            return Err(anyhow!(
                "{} is there but the run's samples, {}, are gone: it cannot be resumed; remove the checkpoint to start again",
                checkpoint.display(),
                partial_path(output).display()
            ))
            .bad_input();
        }
        (saved, true)
    } else if output.is_file() {
        let saved = read_state(output).bad_input_with(format!(
            "nothing to resume: no checkpoint {} and no end state in {}",
            checkpoint.display(),
            output.display()
        ))?;
        check_no_partial(output, None)?;
        (saved, false)
    } else {
        let partial = partial_path(output);
        let leftover = if std::fs::symlink_metadata(&partial).is_ok() {
            format!(
                "; {} holds the samples of a run stopped before its first checkpoint: remove it and run without --resume to start again",
                partial.display()
            )
        } else {
            " (run without --resume to start)".to_string()
        };
        return Err(anyhow!(
            "nothing to resume: no checkpoint {} and no {}{leftover}",
            checkpoint.display(),
            output.display()
        ))
        .bad_input();
    };
    check_resumable(&saved, prepared).bad_input()?;
    let reached = saved.record.entries.get("stepper/step").and_then(|a| match a {
        StateArray::U64(v) => v.first().copied(),
        StateArray::F64(_) => None,
    });
    if let Some(reached) = reached {
        if reached > prepared.plan.steps + 1 {
            return Err(anyhow!(
                "{} already reached step {reached}, past this run's {} steps (`simulation.duration` = {} s): a run is continued to a longer duration only",
                saved.path.display(),
                prepared.plan.steps,
                prepared.model().simulation.duration
            ))
            .bad_input();
        }
    }
    Ok(Resumed { saved, from_checkpoint })
}

/// The samples a saved state's file holds.
fn saved_samples(record: &StateRecord) -> usize {
    match record.entries.get("writer/samples") {
        Some(StateArray::U64(v)) => v.first().copied().unwrap_or(0) as usize,
        _ => 0,
    }
}

/// Runs a prepared model from rest into an HDF5 file at `output` (written
/// as `.partial`, renamed when closed, replacing an existing file). Stops
/// cleanly when `stop` is raised.
pub fn execute(prepared: &Prepared, output: &Path, quiet: bool, stop: &AtomicBool) -> Result<RunReport, Failure> {
    execute_from(prepared, output, quiet, stop, &StartFrom::Rest, true)
}

/// The output file of a run: a new `.partial`, the checkpointed one going
/// on, or a copy of a finished file to continue.
fn open_writer(
    prepared: &Prepared,
    output: &Path,
    start: &StartFrom,
    overwrite: bool,
    storage: Storage,
) -> Result<RunWriter, Failure> {
    let (mesh, model) = (&prepared.mesh, prepared.model());
    let series = run_series(mesh, model);
    let fresh = || -> Result<RunWriter, Failure> {
        let root = crate::root_attributes(&prepared.config.resolved);
        let mut writer =
            RunWriter::create_with(output, &root, &series, storage).map_err(|e| store_failure(e, output))?;
        writer.write_array("/mesh/x", "m", &mesh.x).runtime()?;
        if model.output.profile_interval.is_some() {
            writer.with_profiles(mesh.nodes(), None, float_type(model)).runtime()?;
        }
        if tracks_bounces(model) {
            writer.with_events("/events", &EVENT_COLUMNS, EVENT_BLOCK, None).runtime()?;
        }
        writer.write_group_attributes("/", &[("kind".into(), AttrValue::Str("run".into()))]).runtime()?;
        Ok(writer.replacing(overwrite))
    };
    match start {
        StartFrom::Rest | StartFrom::Initial(_) => fresh(),
        StartFrom::Resume(Resumed { saved, from_checkpoint: true }) => {
            let mut writer = RunWriter::reopen(output, &series, CHUNK_SAMPLES, saved_samples(&saved.record))
                .map_err(|e| resume_failure(e, output))?;
            reopen_profiles(&mut writer, prepared, &saved.record).map_err(|e| resume_failure(e, output))?;
            reopen_events(&mut writer, prepared, &saved.record).map_err(|e| resume_failure(e, output))?;
            // A kill while the run was closing leaves what the close writes
            // in the partial file; the resumed run writes it again.
            remove_closing_objects(&mut writer, prepared).runtime()?;
            Ok(writer.replacing(true))
        }
        StartFrom::Resume(Resumed { saved, from_checkpoint: false }) => {
            let partial = partial_path(output);
            bitbounce_store::files::copy_to_new(output, &partial).map_err(|e| store_failure(e, output))?;
            let mut writer = RunWriter::reopen(output, &series, CHUNK_SAMPLES, saved_samples(&saved.record))
                .map_err(|e| resume_failure(e, output))?;
            reopen_profiles(&mut writer, prepared, &saved.record).map_err(|e| resume_failure(e, output))?;
            // The flights streamed before the end state stay; those it still
            // held (the rest of /events) are written again.
            reopen_events(&mut writer, prepared, &saved.record).map_err(|e| resume_failure(e, output))?;
            remove_closing_objects(&mut writer, prepared).runtime()?;
            // The resumed run's config (its new duration) is the file's.
            let root = crate::root_attributes(&prepared.config.resolved);
            writer.write_group_attributes("/", &[("config".into(), AttrValue::Str(root.config))]).runtime()?;
            Ok(writer.replacing(true))
        }
    }
}

/// Removes what closing a run writes (`/summary`, `/restart`, the
/// off-/on-bottom event lists) from a file being resumed, so the resumed
/// run's close writes them afresh.
fn remove_closing_objects(writer: &mut RunWriter, prepared: &Prepared) -> Result<(), bitbounce_store::StoreError> {
    // Only when there are events: removing a member creates its group.
    let bottom_events: &[&str] =
        if tracks_bounces(prepared.model()) { &["/events/off_bottom_time", "/events/on_bottom_time"] } else { &[] };
    for object in ["/summary", "/restart"].iter().chain(bottom_events) {
        writer.remove_object(object)?;
    }
    Ok(())
}

/// A resumed run's `/profiles`, cut to the snapshots its saved state had taken.
fn reopen_profiles(
    writer: &mut RunWriter,
    prepared: &Prepared,
    record: &StateRecord,
) -> Result<(), bitbounce_store::StoreError> {
    if prepared.model().output.profile_interval.is_none() {
        return Ok(());
    }
    let taken = match record.entries.get("recorder/profiles_taken") {
        Some(StateArray::U64(v)) => v.first().copied().unwrap_or(0) as usize,
        _ => 0,
    };
    writer.with_profiles(prepared.mesh.nodes(), Some(taken), float_type(prepared.model()))
}

/// A resumed run's `/events`, cut to the flights its saved state had streamed out.
fn reopen_events(
    writer: &mut RunWriter,
    prepared: &Prepared,
    record: &StateRecord,
) -> Result<(), bitbounce_store::StoreError> {
    if !tracks_bounces(prepared.model()) {
        return Ok(());
    }
    let taken = match record.entries.get("recorder/bounce/taken") {
        Some(StateArray::U64(v)) => v.first().copied().unwrap_or(0) as usize,
        _ => 0,
    };
    writer.with_events("/events", &EVENT_COLUMNS, EVENT_BLOCK, Some(taken))
}

fn resume_failure(error: bitbounce_store::StoreError, output: &Path) -> Failure {
    let partial = partial_path(output);
    Failure::BadInput(anyhow::Error::new(error).context(format!("cannot resume {}", partial.display())))
}

/// [`execute`] from a start (rest, a checkpoint, another run's end state);
/// `overwrite`: a new file may replace an existing one.
pub fn execute_from(
    prepared: &Prepared,
    output: &Path,
    quiet: bool,
    stop: &AtomicBool,
    start: &StartFrom,
    overwrite: bool,
) -> Result<RunReport, Failure> {
    execute_with(prepared, output, quiet, stop, start, overwrite, Storage::RUN)
}

/// [`execute`] into a new file that is read back once and removed (the
/// Python package's in-memory run): from rest, its datasets stored
/// uncompressed — the same values, written and read without deflate.
pub fn execute_uncompressed(
    prepared: &Prepared,
    output: &Path,
    quiet: bool,
    stop: &AtomicBool,
) -> Result<RunReport, Failure> {
    execute_with(prepared, output, quiet, stop, &StartFrom::Rest, false, Storage::UNFILTERED)
}

/// [`execute_from`] with the new file's datasets laid out as `storage` says.
fn execute_with(
    prepared: &Prepared,
    output: &Path,
    quiet: bool,
    stop: &AtomicBool,
    start: &StartFrom,
    overwrite: bool,
    storage: Storage,
) -> Result<RunReport, Failure> {
    let plan = prepared.plan;
    let writer = open_writer(prepared, output, start, overwrite, storage)?;
    let mut checkpointer = Checkpointer::of(prepared, output);
    let persistence = Persistence {
        start: match start {
            StartFrom::Rest => Start::Rest,
            StartFrom::Resume(resumed) => Start::Resume(&resumed.saved.record),
            StartFrom::Initial(saved) => Start::Initial(&saved.record),
        },
        checkpoints: checkpointer.as_mut(),
    };
    let Simulated {
        outcome,
        statistics,
        steady,
        simulated,
        bounce,
        rop,
        contact_residual,
        writer,
        end_state,
        kept_steady_part,
        torsion,
    } = simulate_persisted(
        prepared,
        Some(writer),
        quiet,
        Until { stop: Some(stop), settled: false },
        &mut [],
        persistence,
    );
    if kept_steady_part {
        errln!(
            "warning: the continued run's second half begins before the time its first part reached; its bounce and ROP steady statistics stay over the first run's second half"
        );
    }
    let newest = checkpointer.as_ref().and_then(|c| c.written);
    let Some(mut writer) = writer else {
        let cause = outcome.err().map_or(String::new(), |error| format!(": {error}"));
        return Err(anyhow!("the output file's writer stopped{cause}; {}", keep_advice(output, newest))).runtime();
    };
    // A failed write (a full disk) with a checkpoint on disk: keep the
    // `.partial` and the checkpoint as they are for `--resume`.
    if let Err(error @ RunError::Observer { .. }) = &outcome {
        if checkpoint_path(output).is_file() {
            drop(writer);
            return Err(SimulationFailure::of(error, format!("{error}; {}", keep_advice(output, newest)))).runtime();
        }
    }
    let mut summary = summary_attributes(&statistics, &prepared.statics, &plan);
    summary.push(("simulated_time".into(), AttrValue::F64(simulated)));
    summary.extend(steady_attributes(&steady));
    // The transient's decay rate behind the verdict (NaN: none was found).
    summary.push(("steady_decay_rate".into(), AttrValue::F64(prepared.decay_rate.unwrap_or(f64::NAN))));
    // Which part of the run the steady figures cover (the schedule's last
    // constant stretch; without a schedule 0 and the second half).
    let model = prepared.model();
    summary.push(("steady_state_from".into(), AttrValue::F64(crate::simulation::last_constant_stretch(model))));
    summary.push(("steady_part_from".into(), AttrValue::F64(crate::simulation::steady_part_start(model))));
    let closing = (|| -> Result<(), bitbounce_store::StoreError> {
        if let Some(bounce) = &bounce {
            summary.extend(bounce_attributes(bounce, contact_residual));
            write_events(&mut writer, bounce)?;
            let operation = bitbounce_integrator::Operation::from_model(model);
            let threshold =
                |t: f64| bitbounce_coupling::bounce::off_bottom_threshold(model.bit.lobes, operation.rpm(t));
            let (off, on) = write_bottom_events(&mut writer, bounce, threshold, simulated)?;
            summary.push(("off_bottom_events".into(), AttrValue::U64(off as u64)));
            summary.push(("on_bottom_events".into(), AttrValue::U64(on as u64)));
        }
        if let Some(rop) = &rop {
            summary.extend(rop_attributes(rop, prepared.statics.wob, feed_rate(prepared.model())));
        }
        if let Some(torsion) = &torsion {
            summary.extend(crate::summary::torsion_attributes(torsion));
        }
        if let Err(error) = &outcome {
            summary.push(("failure".into(), AttrValue::Str(error.to_string())));
        }
        writer.write_group_attributes("/summary", &summary)?;
        writer.write_group_attributes("/summary/units", &crate::summary::units_table(&summary))?;
        if let Some(state) = &end_state {
            // The end state, to continue this run (`--resume`) or start another from it (`--initial-state`).
            writer.write_state("/restart", state)?;
            writer.write_group_attributes(
                "/",
                &[("state_format".into(), AttrValue::U64(crate::checkpoint::STATE_FORMAT))],
            )?;
        }
        Ok(())
    })();
    if let Err(error) = closing {
        drop(writer);
        return Err(anyhow!("{error}; {}", unclosed(output, newest))).runtime();
    }
    let status = match outcome {
        Ok(RunOutcome::Complete { .. }) => RunStatus::Complete,
        _ => RunStatus::Interrupted,
    };
    let path = match writer.finish(status) {
        Ok(path) => path,
        Err(error) => return Err(anyhow!("{error}; {}", unclosed(output, newest))).runtime(),
    };
    // The closed file holds the end state now: its checkpoint has served
    // (and a `.tmp` a kill left mid-checkpoint with it).
    let _ = std::fs::remove_file(checkpoint_path(output));
    let _ = std::fs::remove_file(bitbounce_store::with_suffix(&checkpoint_path(output), ".tmp"));
    match outcome {
        Ok(RunOutcome::Complete { .. }) => Ok(RunReport { path, statistics, steady, simulated, bounce, rop, contact_residual, torsion }),
        Ok(RunOutcome::Interrupted { time, .. }) => Err(anyhow!(
            "interrupted at t = {time:.4} s; the samples so far are in {} (status = interrupted); `--resume` continues it",
            path.display()
        ))
        .runtime(),
        Err(error) => {
            let advice = match (&error, prepared.unresolved_implicit_contact()) {
                (RunError::Unstable { .. }, Some(advice)) => format!(" ({advice})"),
                _ => String::new(),
            };
            let message = format!("{error}{advice}; the samples before it are in {} (status = interrupted)", path.display());
            Err(SimulationFailure::of(&error, message)).runtime()
        }
    }
}

/// What is left after the output could not be written on, and what to do.
fn keep_advice(output: &Path, newest: Option<(u64, f64)>) -> String {
    let partial = partial_path(output);
    let checkpoint = checkpoint_path(output);
    let when = newest.map_or(String::new(), |(_, time)| format!(" (t = {time:.4} s)"));
    if checkpoint.is_file() {
        format!(
            "the samples are in {} and the checkpoint {}{when} is intact: once the cause is fixed (space freed), the same command with --resume completes the run",
            partial.display(),
            checkpoint.display()
        )
    } else {
        format!("the samples so far are in {} (no checkpoint was written, so it cannot be resumed)", partial.display())
    }
}

/// The output could not be closed: with a checkpoint the `.partial` stays
/// for `--resume`; without one it cannot be resumed and may not be a
/// readable file, so this run's own `.partial` is removed.
fn unclosed(output: &Path, newest: Option<(u64, f64)>) -> String {
    if checkpoint_path(output).is_file() {
        return keep_advice(output, newest);
    }
    let partial = partial_path(output);
    match std::fs::remove_file(&partial) {
        Ok(()) => format!(
            "the unfinished {} could not be closed and there is no checkpoint to resume it from, so it was removed",
            partial.display()
        ),
        Err(_) => keep_advice(output, newest),
    }
}

/// The block's feed when the drilled depth advances the rock surface, m/s.
fn feed_rate(model: &bitbounce_model::Model) -> Option<f64> {
    // A moving block (schedule or autodriller) is the feed itself: /schedule/block_velocity.
    if model.block_moves() {
        return None;
    }
    bitbounce_integrator::Drilling::from_model(model).map(|d| d.feed_rate)
}
