//! Everything a command needs before it runs, checked up front so that bad
//! input fails with exit 2 before anything is written: the model, its mesh,
//! the time grid and the static state.

use crate::failure::{Classify, Failure};
use anyhow::anyhow;
use bitbounce_coupling::StaticState;
use bitbounce_integrator::StepPlan;
use bitbounce_mesh::{memory_estimate, Mesh};
use bitbounce_model::{load_file, LoadedConfig, Model};
use std::path::Path;

pub struct Prepared {
    pub config: LoadedConfig,
    pub mesh: Mesh,
    pub plan: StepPlan,
    pub statics: StaticState,
}

impl Prepared {
    pub fn model(&self) -> &Model {
        &self.config.model
    }

    /// Warnings about the input, one sentence each.
    pub fn warnings(&self) -> Vec<String> {
        let mut warnings: Vec<String> = self.statics.warnings().iter().map(ToString::to_string).collect();
        let model = self.model();
        if model.bit.rpm == 0.0 || model.bit.amplitude == 0.0 {
            warnings.push("the excitation is zero (bit.rpm or bit.amplitude is 0): the string stays at rest".into());
        }
        warnings
    }
}

/// Loads, meshes and plans a config.
pub fn prepare(config_path: &Path, overrides: &[String]) -> Result<Prepared, Failure> {
    prepare_loaded(load_file(config_path, overrides).bad_input()?)
}

/// Meshes and plans a config already loaded (and possibly adjusted in code).
pub fn prepare_loaded(config: LoadedConfig) -> Result<Prepared, Failure> {
    let model = &config.model;
    check_memory(model.simulation.elements)?;
    let mesh = Mesh::new(&model.sections, model.simulation.elements).bad_input()?;
    let plan = StepPlan::explicit(model, &mesh).bad_input()?;
    let statics = StaticState::vertical(model);
    Ok(Prepared { config, mesh, plan, statics })
}

/// Refuses meshes whose stepper arrays would not fit in memory.
fn check_memory(elements: usize) -> Result<(), Failure> {
    let needed = memory_estimate(elements);
    let available = available_memory().unwrap_or(8 << 30);
    if needed > u128::from(available) {
        return Err(anyhow!(
            "`simulation.elements` = {elements} needs about {:.1} GiB for the stepper, more than the {:.1} GiB of memory available",
            needed as f64 / f64::from(1u32 << 30),
            available as f64 / f64::from(1u32 << 30)
        ))
        .bad_input();
    }
    Ok(())
}

/// `MemAvailable` from /proc/meminfo, bytes.
fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}
