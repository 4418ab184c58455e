//! The time grid of a run: step size, number of steps and output stride,
//! derived from the model and the mesh, with the errors a user can cause.

use bitbounce_mesh::Mesh;
use bitbounce_model::Model;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PlanError {
    #[error("`simulation.output_interval` = {interval:.3e} s is smaller than the time step dt = {dt:.3e} s; use at least dt")]
    OutputIntervalBelowStep { interval: f64, dt: f64 },
    #[error("`simulation.duration` = {duration} s needs {steps:.3e} steps of dt = {dt:.3e} s, more than the {limit:.0e} a run may take")]
    TooManySteps { duration: f64, dt: f64, steps: f64, limit: f64 },
}

/// Most steps a run may take (about 10 h of stepping at 10⁸ node-steps/s for
/// a thousand-element string); guards against a typo in `duration`.
pub const MAX_STEPS: f64 = 1e12;

/// The time grid of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepPlan {
    /// s
    pub dt: f64,
    /// The wave-limited step `min dx/a`, s (explicit stability limit).
    pub wave_time_step: f64,
    /// Largest Courant number `a·dt/dx` over the mesh.
    pub courant: f64,
    /// Steps to cover the duration.
    pub steps: u64,
    /// Steps between stored samples.
    pub output_stride: u64,
}

impl StepPlan {
    /// Explicit scheme: `dt = courant · min(dx/a)`; the boundary springs are
    /// implicit at their node and do not lower it.
    pub fn explicit(model: &Model, mesh: &Mesh) -> Result<Self, PlanError> {
        let wave_time_step = mesh.wave_time_step();
        let dt = model.simulation.courant * wave_time_step;
        let duration = model.simulation.duration;
        let steps = (duration / dt - 1e-9).ceil().max(1.0);
        if steps > MAX_STEPS {
            return Err(PlanError::TooManySteps { duration, dt, steps, limit: MAX_STEPS });
        }
        let interval = model.simulation.output_interval;
        if interval < dt * (1.0 - 1e-12) {
            return Err(PlanError::OutputIntervalBelowStep { interval, dt });
        }
        let output_stride = ((interval / dt).round() as u64).max(1);
        Ok(StepPlan { dt, wave_time_step, courant: mesh.max_courant(dt), steps: steps as u64, output_stride })
    }

    /// Stored samples: every `output_stride` steps from step 0 to `steps`.
    pub fn samples(&self) -> u64 {
        self.steps / self.output_stride + 1
    }

    /// The interval between stored samples actually used, s.
    pub fn output_interval(&self) -> f64 {
        self.output_stride as f64 * self.dt
    }
}
