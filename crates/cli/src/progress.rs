//! A progress bar over simulated time, shown on a terminal for runs that
//! take more than about a second, hidden with --quiet or when piped.

use bitbounce_integrator::{Observer, ObserverError, StateView};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

/// Node-updates per second the explicit stepper manages, roughly, for deciding
/// whether a run is long enough to deserve a bar.
const NODE_UPDATES_PER_SECOND: f64 = 3e8;

pub struct Progress {
    bar: ProgressBar,
}

impl Progress {
    pub fn new(steps: u64, nodes: usize, quiet: bool) -> Self {
        let expected_seconds = steps as f64 * nodes as f64 / NODE_UPDATES_PER_SECOND;
        let visible = !quiet && std::io::stderr().is_terminal() && expected_seconds > 1.0;
        let bar = ProgressBar::with_draw_target(
            Some(steps),
            if visible { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() },
        );
        bar.set_style(
            ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:40} {percent:>3}%  t = {msg}  eta {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        Progress { bar }
    }

    /// How often to update: a few hundred updates over the run.
    pub fn every(steps: u64) -> u64 {
        (steps / 500).max(1)
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Observer for Progress {
    fn observe(&mut self, view: &StateView<'_>) -> Result<(), ObserverError> {
        self.bar.set_position(view.step);
        self.bar.set_message(format!("{:.2} s", view.time));
        Ok(())
    }
}
