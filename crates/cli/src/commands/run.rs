//! `bitbounce run CONFIG [-o OUT.h5] [--set K=V]… [--quiet]`: a time-domain
//! run, written to HDF5 as it goes, with a summary at the end.

use crate::failure::{Classify, Failure};
use crate::prepare::{prepare_with, PrepareOptions, Prepared};
use crate::recorder::run_series;
use crate::simulation::{simulate, Simulated, Until};
use crate::summary::{
    bounce_attributes, print_bounce, print_rop, print_steady_state, print_summary, print_tensile_wob, rop_attributes,
    steady_attributes, summary_attributes, write_events,
};
use anyhow::anyhow;
use bitbounce_coupling::bounce::BounceTracker;
use bitbounce_coupling::rop::RopTracker;
use bitbounce_coupling::{RunStatistics, SteadyState};
use bitbounce_integrator::{RunError, RunOutcome};
use bitbounce_store::{AttrValue, RunStatus, RunWriter};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Samples buffered per series before they are appended to the file.
const CHUNK_SAMPLES: usize = 8192;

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
}

/// `force`: accept an implicit time step above a quarter of the excitation period.
pub fn run(
    config: &Path,
    output: Option<PathBuf>,
    overrides: &[String],
    quiet: bool,
    force: bool,
) -> Result<(), Failure> {
    let prepared = prepare_with(config, overrides, PrepareOptions { force })?;
    let output = output.unwrap_or_else(|| default_output(config));
    for warning in prepared.warnings() {
        eprintln!("warning: {warning}");
    }
    let stop = Arc::new(AtomicBool::new(false));
    let handler_flag = Arc::clone(&stop);
    // A second run in the same process (tests) finds the handler already set; that is fine.
    let _ = ctrlc::set_handler(move || handler_flag.store(true, Ordering::Relaxed));
    let report = execute(&prepared, &output, quiet, &stop)?;
    if !quiet {
        let (mesh, plan) = (&prepared.mesh, prepared.plan);
        println!("bitbounce run: {}", prepared.model().title);
        println!(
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
        match &report.bounce {
            Some(bounce) => print_bounce(bounce, report.contact_residual),
            None => print_tensile_wob(&report.statistics),
        }
        if let Some(rop) = &report.rop {
            print_rop(rop, prepared.statics.wob, feed_rate(prepared.model()));
        }
        print_steady_state(&report.steady, prepared.model().simulation.steady_periods);
    }
    Ok(())
}

/// Runs a prepared model into an HDF5 file at `output` (written as
/// `.partial`, renamed when closed). Stops cleanly when `stop` is raised.
pub fn execute(prepared: &Prepared, output: &Path, quiet: bool, stop: &AtomicBool) -> Result<RunReport, Failure> {
    let (mesh, plan) = (&prepared.mesh, prepared.plan);
    let root = crate::root_attributes(&prepared.config.resolved);
    let mut writer = RunWriter::create(output, &root, &run_series(mesh, prepared.model().rop.is_some()), CHUNK_SAMPLES)
        .bad_input_with(format!("cannot write the output file {}", output.display()))?;
    writer.write_array("/mesh/x", "m", &mesh.x).runtime()?;
    writer.write_group_attributes("/", &[("kind".into(), AttrValue::Str("run".into()))]).runtime()?;

    let Simulated { outcome, statistics, steady, simulated, bounce, rop, contact_residual, writer } =
        simulate(prepared, Some(writer), quiet, Until { stop: Some(stop), settled: false });
    let Some(mut writer) = writer else {
        let cause = outcome.err().map_or(String::new(), |error| format!(": {error}"));
        let partial = bitbounce_store::partial_path(output);
        return Err(anyhow!(
            "the output file's writer stopped{cause}; the samples so far are in {}",
            partial.display()
        ))
        .runtime();
    };
    let mut summary = summary_attributes(&statistics, &prepared.statics, &plan);
    summary.push(("simulated_time".into(), AttrValue::F64(simulated)));
    summary.extend(steady_attributes(&steady));
    // The transient's decay rate behind the verdict (NaN: none was found).
    summary.push(("steady_decay_rate".into(), AttrValue::F64(prepared.decay_rate.unwrap_or(f64::NAN))));
    if let Some(bounce) = &bounce {
        summary.extend(bounce_attributes(bounce, contact_residual));
        write_events(&mut writer, bounce).runtime()?;
    }
    if let Some(rop) = &rop {
        summary.extend(rop_attributes(rop, prepared.statics.wob, feed_rate(prepared.model())));
    }
    match outcome {
        Ok(RunOutcome::Complete { .. }) => {
            writer.write_group_attributes("/summary", &summary).runtime()?;
            let path = writer.finish(RunStatus::Complete).runtime()?;
            Ok(RunReport { path, statistics, steady, simulated, bounce, rop, contact_residual })
        }
        Ok(RunOutcome::Interrupted { time, .. }) => {
            writer.write_group_attributes("/summary", &summary).runtime()?;
            let path = writer.finish(RunStatus::Interrupted).runtime()?;
            Err(anyhow!(
                "interrupted at t = {time:.4} s; the samples so far are in {} (status = interrupted)",
                path.display()
            ))
            .runtime()
        }
        Err(error) => {
            summary.push(("failure".into(), AttrValue::Str(error.to_string())));
            writer.write_group_attributes("/summary", &summary).runtime()?;
            let path = writer.finish(RunStatus::Interrupted).runtime()?;
            let advice = match (&error, prepared.unresolved_implicit_contact()) {
                (RunError::Unstable { .. }, Some(advice)) => format!(" ({advice})"),
                _ => String::new(),
            };
            Err(anyhow!("{error}{advice}; the samples before it are in {} (status = interrupted)", path.display()))
                .runtime()
        }
    }
}

/// The block's feed when the drilled depth advances the rock surface, m/s.
fn feed_rate(model: &bitbounce_model::Model) -> Option<f64> {
    bitbounce_integrator::Drilling::from_model(model).map(|d| d.feed_rate)
}
