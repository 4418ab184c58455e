//! Everything a command needs before it runs, checked up front so that bad
//! input fails with exit 2 before anything is written: the model, its mesh,
//! the time grid (for the implicit scheme also a factorisable system
//! matrix) and the static state.

use crate::failure::{Classify, Failure};
use crate::simulation::implicit_stepper;
use anyhow::anyhow;
use bitbounce_coupling::{StaticState, MIN_SAMPLES_PER_PERIOD};
use bitbounce_integrator::StepPlan;
use bitbounce_mesh::{memory_estimate, torsion_memory_estimate, Mesh};
use bitbounce_model::{load_file, LoadedConfig, Model, Scheme};
use std::path::Path;

pub struct Prepared {
    pub config: LoadedConfig,
    pub mesh: Mesh,
    pub plan: StepPlan,
    pub statics: StaticState,
    /// The slowest decay rate of the damped, bit-held (bonded) model's
    /// modes, 1/s ([`bitbounce_analytic::slowest_decay_rate`], computed once
    /// per case): the steady state does not settle before the start-up
    /// transient has decayed at this rate. `None` without an excitation or
    /// where the root search failed (the period change alone then decides).
    pub decay_rate: Option<f64>,
    /// `top_drive.control = "soft_speed"`: the gains it was resolved to
    /// (the model's control is then that PI).
    pub soft_speed: Option<bitbounce_analytic::SoftSpeedTuning>,
}

impl Prepared {
    pub fn model(&self) -> &Model {
        &self.config.model
    }

    /// Warnings about the input, one sentence each.
    pub fn warnings(&self) -> Vec<String> {
        // Forces in the output's units (kN or klbf); times and frequencies read the same in both.
        let force = |newtons: f64| crate::units::geometry(newtons, "N", 1);
        let mut warnings: Vec<String> = self.statics.warnings().iter().map(|w| w.describe(&force)).collect();
        let model = self.model();
        if model.bit.rpm == 0.0 || model.bit.amplitude == 0.0 {
            warnings.push("the excitation is zero (bit.rpm or bit.amplitude is 0): the string stays at rest".into());
        }
        if let (Scheme::Explicit, Some(dt)) = (model.simulation.scheme, model.simulation.time_step) {
            warnings.push(format!(
                "`simulation.time_step` = {dt:.4e} s is ignored by the explicit scheme, whose step is courant · min(dx/a) = {:.4e} s; set simulation.scheme = \"implicit\" to use it",
                self.plan.dt
            ));
        }
        if let Some(steps) = self.steps_per_excitation_period().filter(|&n| n < COARSE_STEPS_PER_PERIOD) {
            // Phase error per radian: generalized-α ≈ (ω dt)²/12, central differences (ω dt)²/24.
            let (scheme, divisor, remedy) = match model.simulation.scheme {
                Scheme::Implicit => ("implicit", 12.0, "100 steps a period give 1e-3 accuracy"),
                Scheme::Explicit => (
                    "explicit",
                    24.0,
                    "refine simulation.elements or lower simulation.courant (the explicit step is wave-limited)",
                ),
            };
            warnings.push(format!(
                "the {scheme} time step resolves the excitation period with only {steps:.1} steps (fewer than {COARSE_STEPS_PER_PERIOD:.0}): its phase is off by about (2π/{steps:.1})²/{divisor:.0} = {:.1e} a radian; {remedy}",
                (std::f64::consts::TAU / steps).powi(2) / divisor
            ));
        }
        warnings.extend(self.sampling_warning());
        if let Some(advice) = self.unresolved_implicit_contact() {
            let ringing = if model.simulation.rho_infinity == 1.0 {
                "; with rho_infinity = 1 (the trapezoidal rule) the contact force also rings undamped"
            } else {
                ""
            };
            warnings.push(format!("{advice}{ringing}"));
        }
        warnings
    }

    /// The implicit scheme on a unilateral contact its step does not resolve
    /// (dt above a tenth of `2√(m_b/k_r)`): what to say about it. A bit body
    /// with momentum that lands within one step can gain energy at each
    /// impact there (the explicit scheme's contact conserves it at any dt);
    /// a near-massless bit is quasi-static and unaffected.
    pub fn unresolved_implicit_contact(&self) -> Option<String> {
        let model = self.model();
        let bit = &model.bit;
        // Below a shock sub the implicit scheme sub-cycles a bit it does not resolve.
        let unresolved = model.simulation.scheme == Scheme::Implicit
            && bit.contact == bitbounce_model::Contact::Unilateral
            && bit.contact_stable_step() < 10.0 * self.plan.dt
            && self.bit_substeps() == 1;
        unresolved.then(|| {
            format!(
                "the implicit time step {:.3e} s does not resolve the bit–rock contact (2√(m_b/k_r) = {:.3e} s): impacts of the bit body within one step can gain energy, and a bouncing run may go unstable (it then stops with the step and time); use simulation.time_step ≤ {:.3e} s or the explicit scheme, whose contact conserves energy at any step",
                self.plan.dt,
                bit.contact_stable_step(),
                0.1 * bit.contact_stable_step()
            )
        })
    }

    /// Sub-steps per string step of the bit body (1: not sub-cycled —
    /// bonded, resolved by dt already, quasi-static beyond the sub-step
    /// cap, or lumped with the collar bottom on the implicit scheme). A bit
    /// lumped with the collar bottom (explicit) is the last node's mass on
    /// the last element and the rock.
    pub fn bit_substeps(&self) -> u32 {
        let model = self.model();
        let lumped_implicit = model.simulation.scheme == Scheme::Implicit && model.shock_sub.is_none();
        if model.bit.contact != bitbounce_model::Contact::Unilateral || lumped_implicit {
            return 1;
        }
        let (mass, stiffness) = self.bit_contact_body();
        bitbounce_integrator::substeps_for(self.plan.dt, mass, stiffness)
    }

    /// The body whose contact oscillation the sub-steps resolve: (mass kg,
    /// stiffness N/m) — the bit on the rock and the shock sub, or, lumped,
    /// the collar-bottom node with the bit on the rock and the last element.
    pub fn bit_contact_body(&self) -> (f64, f64) {
        let model = self.model();
        match &model.shock_sub {
            Some(sub) => (model.bit.mass, model.bit.rock_stiffness + sub.stiffness),
            None => {
                let last = self.mesh.node_mass.len() - 1;
                let k_last = self.mesh.element_stiffness.last().copied().unwrap_or(0.0);
                (self.mesh.node_mass[last] + model.bit.mass, model.bit.rock_stiffness + k_last)
            }
        }
    }

    /// Stored samples per excitation period `2π/(ω·interval)`, if there is
    /// an excitation.
    pub fn samples_per_excitation_period(&self) -> Option<f64> {
        let omega = self.model().bit.excitation_angular_frequency();
        (omega > 0.0).then(|| std::f64::consts::TAU / (omega * self.plan.output_interval()))
    }

    /// The output interval against the excitation: fewer than
    /// [`MIN_SAMPLES_PER_PERIOD`] samples a period are warned about (the
    /// steady state is then not claimed), fewer than two alias the
    /// excitation to a false frequency.
    pub fn sampling_warning(&self) -> Option<String> {
        let samples = self.samples_per_excitation_period().filter(|&n| n < MIN_SAMPLES_PER_PERIOD)?;
        let model = self.model();
        let excitation = model.bit.excitation_angular_frequency() / std::f64::consts::TAU;
        let interval = self.plan.output_interval();
        let rate = 1.0 / interval;
        let alias = if samples < 2.0 {
            // The frequency the samples show: the excitation folded into 0 … rate/2.
            let folded = (excitation - rate * (excitation / rate).round()).abs();
            format!(
                ": the {:.4} ms samples ({rate:.1} Hz, Nyquist {:.1} Hz) alias the {excitation:.1} Hz excitation, which shows as {folded:.2} Hz",
                interval * 1e3,
                rate / 2.0
            )
        } else {
            String::new()
        };
        Some(format!(
            "simulation.output_interval = {interval:.4e} s gives {samples:.2} samples per excitation period ({excitation:.2} Hz; at least {MIN_SAMPLES_PER_PERIOD:.0} needed){alias}; the steady state is not fitted from so few; use simulation.output_interval ≤ {:.3e} s",
            1.0 / (excitation * MIN_SAMPLES_PER_PERIOD)
        ))
    }

    /// Time steps per excitation period `2π/(ω dt)`, if there is an excitation.
    pub fn steps_per_excitation_period(&self) -> Option<f64> {
        let omega = self.model().bit.excitation_angular_frequency();
        (omega > 0.0).then(|| std::f64::consts::TAU / (omega * self.plan.dt))
    }
}

/// Below this many steps per excitation period a run is warned about: the
/// phase error (2π/N)²/12 (implicit; half that explicit) passes 1 % a radian.
pub const COARSE_STEPS_PER_PERIOD: f64 = 20.0;

/// What a command lets through that would otherwise be refused.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PrepareOptions {
    /// `--force`: an implicit `simulation.time_step` above a quarter of the
    /// excitation period.
    pub force: bool,
    /// Leave [`Prepared::decay_rate`] out (`None`): a sweep's checking pass
    /// only validates its cases, and the damped-mode search is most of a
    /// case's preparation (about 2 ms).
    pub skip_decay_rate: bool,
}

/// Loads, meshes and plans a config.
pub fn prepare(config_path: &Path, overrides: &[String]) -> Result<Prepared, Failure> {
    prepare_with(config_path, overrides, PrepareOptions::default())
}

/// [`prepare`] with options (`--force`).
pub fn prepare_with(config_path: &Path, overrides: &[String], options: PrepareOptions) -> Result<Prepared, Failure> {
    prepare_loaded_with(load_file(config_path, overrides).bad_input()?, options)
}

/// Meshes and plans a config already loaded (and possibly adjusted in code).
pub fn prepare_loaded(config: LoadedConfig) -> Result<Prepared, Failure> {
    prepare_loaded_with(config, PrepareOptions::default())
}

/// [`prepare_loaded`] with options (`--force`).
pub fn prepare_loaded_with(mut config: LoadedConfig, options: PrepareOptions) -> Result<Prepared, Failure> {
    // soft_speed becomes its PI here, before anything else reads the model.
    let soft_speed = bitbounce_analytic::resolve_soft_speed(&mut config.model).bad_input()?;
    let model = &config.model;
    check_memory(model)?;
    let mesh = Mesh::new(&model.sections, model.simulation.elements).bad_input()?;
    let plan = StepPlan::of(model, &mesh, options.force).bad_input()?;
    let statics = StaticState::from_model(model);
    let decay_rate = if options.skip_decay_rate { None } else { decay_rate(model) };
    let prepared = Prepared { config, mesh, plan, statics, decay_rate, soft_speed };
    let model = prepared.model();
    if model.output.energy
        && model.simulation.scheme == Scheme::Implicit
        && model.shock_sub.is_some()
        && prepared.bit_substeps() > 1
    {
        // The implicit scheme's sub-cycled bit is outside its system: no account yet.
        return Err(Failure::BadInput(anyhow!(
            "`output.energy`: on the implicit scheme the unilateral bit below the shock sub is sub-cycled outside the system at this step ({} sub-steps of simulation.time_step = {:.4e} s), which the energy account does not cover; use simulation.time_step ≤ {:.4e} s (the bit then stays in the system), the explicit scheme, or leave output.energy out",
            prepared.bit_substeps(),
            prepared.plan.dt,
            prepared.plan.dt / f64::from(prepared.bit_substeps())
        )));
    }
    if prepared.model().simulation.scheme == Scheme::Implicit {
        // Factorise once now, so a singular system is bad input before any file exists.
        implicit_stepper(&prepared).bad_input_with(format!(
            "`simulation.scheme` = \"implicit\" with `simulation.time_step` = {:.4e} s",
            prepared.plan.dt
        ))?;
    }
    Ok(prepared)
}

/// [`Prepared::decay_rate`] of a model.
pub fn decay_rate(model: &Model) -> Option<f64> {
    let omega = model.bit.excitation_angular_frequency();
    (omega > 0.0 && model.bit.amplitude != 0.0)
        .then(|| bitbounce_analytic::slowest_decay_rate(model, omega).ok())
        .flatten()
}

/// The implicit stepper holds about twice the explicit one's arrays per node
/// (its state, the sparse matrix, the factor and faer's workspace: measured
/// ~150 bytes a node at 10⁶ nodes against the explicit ~80).
pub const IMPLICIT_MEMORY_FACTOR: u128 = 2;

/// Memory the model's stepper needs, bytes (the torsional field's arrays
/// counted with `[torsion]`).
pub fn stepper_memory(model: &Model) -> u128 {
    let elements = model.simulation.elements;
    let torsion = if model.torsion.is_some() { torsion_memory_estimate(elements) } else { 0 };
    let explicit = memory_estimate(elements) + torsion;
    match model.simulation.scheme {
        Scheme::Explicit => explicit,
        Scheme::Implicit => IMPLICIT_MEMORY_FACTOR * explicit,
    }
}

/// Most elements a mesh may have: 1 mm elements on a 10 km string. Above
/// it a mesh of many GiB takes tens of seconds to build even for `check`
/// (found by the parser fuzz: 1.9e8 elements fit in memory and took 20 s).
pub const MAX_ELEMENTS: usize = 10_000_000;

/// Refuses meshes whose stepper arrays would not fit in memory, or are
/// larger than [`MAX_ELEMENTS`].
pub fn check_memory(model: &Model) -> Result<(), Failure> {
    let elements = model.simulation.elements;
    let needed = stepper_memory(model);
    if elements > MAX_ELEMENTS {
        return Err(anyhow!(
            "`simulation.elements` = {elements} is more than the {MAX_ELEMENTS} allowed (1 mm elements on a 10 km string); it would need about {:.1} GiB of memory for the stepper",
            needed as f64 / f64::from(1u32 << 30)
        ))
        .bad_input();
    }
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
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}
