//! The run loop: advances the stepper and calls each observer every so many
//! steps (output, progress, summaries), stops cleanly when asked, and stops
//! with the step and time when the solution blows up.

use crate::explicit::ExplicitStepper;
use crate::state::StateView;
use std::sync::atomic::{AtomicBool, Ordering};

/// What an observer may fail with (I/O, typically); passed through.
pub type ObserverError = Box<dyn std::error::Error + Send + Sync>;

/// Something that looks at the state on a schedule. It must not change it.
pub trait Observer {
    fn observe(&mut self, state: &StateView<'_>) -> Result<(), ObserverError>;
}

/// An observer and how often it is called (every `every` steps, from step 0).
pub struct Scheduled<'a> {
    pub every: u64,
    pub observer: &'a mut dyn Observer,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RunOutcome {
    /// Every step was taken.
    Complete { steps: u64 },
    /// The stop flag was raised; the last observed step and its time.
    Interrupted { step: u64, time: f64 },
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("the solution became unstable at step {step} (t = {time:.6} s): displacement {value:e} m")]
    Unstable { step: u64, time: f64, value: f64 },
    #[error("at step {step} (t = {time:.6} s): {source}")]
    Observer { step: u64, time: f64, source: ObserverError },
}

/// Displacements beyond this (m) mean the run has blown up.
pub const BLOW_UP_DISPLACEMENT: f64 = 1e6;

/// Finite and below [`BLOW_UP_DISPLACEMENT`].
fn is_sane(displacement: f64) -> bool {
    displacement.is_finite() && displacement.abs() <= BLOW_UP_DISPLACEMENT
}

/// How often every node (not just the ends) is checked for blow-up, steps.
const FULL_CHECK_EVERY: u64 = 4096;

/// Advances `stepper` from its current level through `steps` more steps,
/// observing levels `0 ..= steps` on their schedules. `stop` is polled at
/// every observed step.
pub fn run(
    stepper: &mut ExplicitStepper,
    steps: u64,
    observers: &mut [Scheduled<'_>],
    stop: Option<&AtomicBool>,
) -> Result<RunOutcome, RunError> {
    let poll_every = observers.iter().map(|o| o.every.max(1)).min().unwrap_or(1024);
    let first = stepper.step_index();
    // Next step at which each observer is due; counting avoids a division per step.
    let mut due = vec![0u64; observers.len()];
    let mut next_poll = 0;
    let mut next_full_check = 0;
    for n in 0..=steps {
        stepper.compute_next();
        let view = stepper.view();
        let ends = [view.u_next[0], view.u_next[view.collar_bottom()]];
        let full_check = n == next_full_check;
        if full_check {
            next_full_check += FULL_CHECK_EVERY;
        }
        if !ends.iter().all(|v| is_sane(*v)) || (full_check && !view.u_next.iter().all(|v| is_sane(*v))) {
            let value = view.u_next.iter().copied().find(|v| !is_sane(*v)).unwrap_or(f64::NAN);
            return Err(RunError::Unstable { step: first + n + 1, time: (first + n + 1) as f64 * view.dt, value });
        }
        for (scheduled, due) in observers.iter_mut().zip(due.iter_mut()) {
            if n == *due {
                *due += scheduled.every.max(1);
                scheduled.observer.observe(&view).map_err(|source| RunError::Observer {
                    step: view.step,
                    time: view.time,
                    source,
                })?;
            }
        }
        if n == next_poll {
            next_poll += poll_every;
            if stop.is_some_and(|flag| flag.load(Ordering::Relaxed)) {
                return Ok(RunOutcome::Interrupted { step: view.step, time: view.time });
            }
        }
        stepper.rotate();
    }
    Ok(RunOutcome::Complete { steps })
}
