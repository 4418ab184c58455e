//! The run's main observer: each step it couples the end forces to WOB and
//! hook loads and updates the run statistics; every output stride it stores
//! one sample of every series of the HDF5 layout (docs/contract.md).

use crate::probes::{probes, push_probe, BitReading, NodalForces, Place, ProbeSampler, PROBE_QUANTITIES};
use crate::summary::event_row;
use bitbounce_coupling::bounce::{is_off_bottom, off_bottom_threshold, BounceTracker, ContactSample, SubstepContact};
use bitbounce_coupling::rop::RopTracker;
use bitbounce_coupling::{CoupledForces, ForceInputs, RunStatistics, StaticState, SteadyStateTracker};
use bitbounce_integrator::{
    BitContact, DiscreteEnergy, EnergyBudget, Observer, ObserverError, Operation, RockSurface, StateView, TorsionView,
};
use bitbounce_mesh::Mesh;
use bitbounce_model::Model;
use bitbounce_state::{scoped, Persist, StateError, StateVisitor, VisitorExt};
use bitbounce_store::{AttrValue, BackgroundWriter, RunWriter, SeriesSpec, SeriesType, StoreError};
use std::sync::atomic::{AtomicBool, Ordering};

/// Flights appended to `/events` at a time, and its chunk length: a block
/// is a chunk, so a chunk is never written partly and then rewritten.
pub const EVENT_BLOCK: usize = 4096;

/// Whether a run of `model` tracks bounces (and so writes `/events`).
pub fn tracks_bounces(model: &Model) -> bool {
    model.bit.contact == bitbounce_model::Contact::Unilateral && BitContact::from_model(model).is_some()
}

/// Samples handed to the writer thread at a time: a sixteenth of an HDF5
/// chunk. Up to 8 MiB of blocks may wait for the writer (the store's
/// `VALUES_IN_FLIGHT`, so the stepper does not wait on a slow `pwrite`);
/// unfiltered, a Ctrl-C writes what is queued at memory speed. (The
/// larger wait was HDF5's chunk cache, see the store's `series_access`.)
/// The file is the same.
const HANDOVER_ROWS: usize = 512;

/// The series of a run, in the order [`Recorder`] pushes them: `/time`,
/// each probe's [`PROBE_QUANTITIES`] (the three default probes, then
/// `[[output.probes]]`), the forces, `/bit/contact`; with `[rop]` also
/// `/bit/drilled_depth`; with a schedule or an autodriller the set points
/// applied, `/schedule/*`. Under `output.precision = "single"` every
/// float series but `/time` is f32 ([`float_type`]).
pub fn run_series(mesh: &Mesh, model: &Model) -> Vec<SeriesSpec> {
    let dtype = float_type(model);
    let f64_series = |path: &str, units: &str, attributes: Vec<(String, AttrValue)>| SeriesSpec {
        path: path.to_string(),
        units: units.to_string(),
        dtype,
        attributes,
    };
    // The time stays f64: an f32 time cannot tell 1 ms samples apart after 4.6 h (2^24 ms).
    let time = SeriesSpec { path: "/time".into(), units: "s".into(), dtype: SeriesType::F64, attributes: vec![] };
    let mut series = vec![time];
    for probe in probes(mesh, model) {
        for (quantity, units) in PROBE_QUANTITIES {
            let depth_attr = vec![("depth".to_string(), AttrValue::F64(probe.depth))];
            series.push(f64_series(&format!("/probes/{}/{quantity}", probe.name), units, depth_attr));
        }
    }
    for force in ["wob", "hook_load", "hook_load_scenario1", "hook_load_scenario2", "surface_wob"] {
        series.push(f64_series(&format!("/forces/{force}"), "N", vec![]));
    }
    series.push(SeriesSpec {
        path: "/bit/contact".into(),
        units: "1".into(),
        dtype: SeriesType::U8,
        attributes: vec![],
    });
    if model.rop.is_some() {
        series.push(f64_series("/bit/drilled_depth", "m", vec![]));
    }
    if stores_operation(model) {
        for (name, units) in OPERATION_SERIES {
            series.push(f64_series(&format!("/schedule/{name}"), units, vec![]));
        }
    }
    if model.output.energy {
        for name in EnergyBudget::NAMES {
            series.push(f64_series(&format!("/energy/{name}"), "J", vec![]));
        }
    }
    if stores_torsion(model) {
        for probe in probes(mesh, model) {
            for (quantity, units) in TORSION_PROBE_QUANTITIES {
                let depth_attr = vec![("depth".to_string(), AttrValue::F64(probe.depth))];
                series.push(f64_series(&format!("/probes/{}/{quantity}", probe.name), units, depth_attr));
            }
        }
        for (path, units) in TORSION_SERIES {
            series.push(f64_series(path, units, vec![]));
        }
        series.push(SeriesSpec {
            path: "/bit/stick".into(),
            units: "1".into(),
            dtype: SeriesType::U8,
            attributes: vec![],
        });
        if stores_rgd(model) {
            for (path, units) in RGD_SERIES {
                series.push(f64_series(path, units, vec![]));
            }
        }
    }
    series
}

/// Whether a run of `model` carries the RGD law's series (after the
/// torsional ones).
pub fn stores_rgd(model: &Model) -> bool {
    stores_torsion(model) && matches!(model.bit.model, bitbounce_model::BitModel::Rgd(_))
}

/// The RGD law's series: the depth of cut per revolution d = n d_n, the
/// WOB of the law, the delay t_n and the bit's advance u_b = V₀t + u_L.
pub const RGD_SERIES: [(&str, &str); 4] =
    [("/bit/depth_of_cut", "m"), ("/forces/rgd_wob", "N"), ("/bit/delay", "s"), ("/bit/advance", "m")];

/// The RGD law over the steady part: the bit's advance (fitted for the
/// mean ROP), the mean WOB and TOB (for the mechanical specific energy) and
/// the steps off the rock (bit bounce). The run summary and the sweep both
/// take their figures from [`RgdStatistics::figures`].
#[derive(Debug, Clone, PartialEq)]
pub struct RgdStatistics {
    /// A_bit = πa², m².
    pub area: f64,
    /// (t, u_b) of the first steady step, s and m: the origin of the fit.
    origin: [f64; 2],
    /// Σ τ, Σ v, Σ τ², Σ τv over the steady steps, τ = t − t₀, v = u_b − u₀.
    sums: [f64; 4],
    wob_sum: f64,
    tob_sum: f64,
    pub lift_off_steps: u64,
    /// Steps counted.
    steps: u64,
}

/// Why a run's MSE is NaN: its mean ROP is not positive.
pub const MSE_UNDEFINED: &str = "MSE undefined: the bit's mean rate of penetration over the steady part is not \
     positive (no rock removed, so no energy per volume)";

/// The RGD figures of a run's steady part: what `/summary` and a sweep's
/// row carry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RgdFigures {
    /// Mean ROP, m/s: the least-squares slope of the bit's advance u_b(t).
    pub rop_mean: f64,
    /// Teale's MSE from the means, Pa; NaN when `rop_mean ≤ 0` ([`MSE_UNDEFINED`]).
    pub mse: f64,
    /// Fraction of the steps the bit was off the rock (lift-off), 1.
    pub bit_bounce_fraction: f64,
}

impl RgdStatistics {
    pub fn new(radius: f64) -> Self {
        RgdStatistics {
            area: std::f64::consts::PI * radius * radius,
            origin: [f64::NAN; 2],
            sums: [0.0; 4],
            wob_sum: 0.0,
            tob_sum: 0.0,
            lift_off_steps: 0,
            steps: 0,
        }
    }

    fn push(&mut self, time: f64, view: &bitbounce_integrator::RgdView) {
        if self.origin[0].is_nan() {
            self.origin = [time, view.advance];
        }
        let (tau, v) = (time - self.origin[0], view.advance - self.origin[1]);
        for (sum, term) in self.sums.iter_mut().zip([tau, v, tau * tau, tau * v]) {
            *sum += term;
        }
        self.steps += 1;
        self.wob_sum += view.step.wob;
        self.tob_sum += view.step.tob;
        self.lift_off_steps += u64::from(view.step.contact == bitbounce_integrator::rgd::Contact::LiftOff);
    }

    /// Mean ROP over the steady part, m/s: the least-squares slope of the
    /// bit's advance `u_b(t) ≈ u₀ + V t`,
    /// `V = (N Στv − Στ Σv)/(N Στ² − (Στ)²)` (τ, v from the first steady
    /// step). Not the end-to-end difference `Δu_b/Δt`: under bit bounce
    /// and stick-slip u_b swings by far more than the window's advance
    /// (on rgd-vertical.toml at 50 rpm some 0.3 m against V₀ ≈ 2 cm/s),
    /// and the difference of two points of the swing, over a few
    /// periods, came out negative; the slope's error from a bounded swing
    /// falls as 1/T² instead of 1/T. NaN with fewer than two steps.
    pub fn rop_mean(&self) -> f64 {
        let n = self.steps as f64;
        let [st, sv, stt, stv] = self.sums;
        let spread = n * stt - st * st;
        if self.steps < 2 || spread <= 0.0 {
            return f64::NAN;
        }
        (n * stv - st * sv) / spread
    }

    /// The figures of the steady part with the bit's mean angular velocity
    /// `omega` (rad/s) over the same steps.
    pub fn figures(&self, omega: f64) -> RgdFigures {
        let n = self.steps as f64;
        let rop_mean = self.rop_mean();
        let (wob, tob) = (self.wob_sum / n, self.tob_sum / n);
        let mse = bitbounce_analytic::mechanical_specific_energy(wob, tob, omega, rop_mean, self.area);
        RgdFigures {
            rop_mean,
            mse: mse.unwrap_or(f64::NAN),
            bit_bounce_fraction: if self.steps == 0 { f64::NAN } else { self.lift_off_steps as f64 / n },
        }
    }
}

impl Persist for RgdStatistics {
    fn persist(&mut self, state: &mut dyn StateVisitor) -> Result<(), StateError> {
        let mut values = [self.origin[0], self.origin[1], self.wob_sum, self.tob_sum];
        state.f64s("origin_wob_tob", &mut values)?;
        [self.origin[0], self.origin[1], self.wob_sum, self.tob_sum] = values;
        state.f64s("advance_fit_sums", &mut self.sums)?;
        state.u64("steps", &mut self.steps)?;
        state.u64("lift_off_steps", &mut self.lift_off_steps)
    }
}

/// Whether a run of `model` carries the torsional field and its series
/// (`[torsion]`, either scheme).
pub fn stores_torsion(model: &Model) -> bool {
    model.torsion.is_some()
}

/// The torsional quantities of every probe, after the axial ones' series.
pub const TORSION_PROBE_QUANTITIES: [(&str, &str); 3] =
    [("angular_velocity", "rad/s"), ("twist", "rad"), ("torque", "N*m")];

/// The torsional series besides the probes' (then `/bit/stick`, 0/1).
pub const TORSION_SERIES: [(&str, &str); 5] = [
    ("/forces/surface_torque", "N*m"),
    ("/forces/torque_on_bit", "N*m"),
    ("/forces/motor_torque", "N*m"),
    ("/top_drive/rpm", "rpm"),
    ("/bit/rpm", "rpm"),
];

/// rad/s to rpm.
const RAD_PER_S_TO_RPM: f64 = 60.0 / std::f64::consts::TAU;

/// The bit's rotation over the steady part of a run (every step from
/// `steady_from`): its angular velocity's extremes and mean and the steps
/// it stuck.
#[derive(Debug, Clone, PartialEq)]
pub struct TorsionStatistics {
    /// s
    pub steady_from: f64,
    /// rad/s
    pub omega_min: f64,
    pub omega_max: f64,
    omega_sum: f64,
    /// Steps counted, and those the bit stuck in.
    pub steps: u64,
    pub stick_steps: u64,
    /// `bit.model = "rgd"`: the law's statistics over the same steps.
    pub rgd: Option<RgdStatistics>,
}

impl TorsionStatistics {
    pub fn new(steady_from: f64) -> Self {
        TorsionStatistics {
            steady_from,
            omega_min: f64::INFINITY,
            omega_max: f64::NEG_INFINITY,
            omega_sum: 0.0,
            steps: 0,
            stick_steps: 0,
            rgd: None,
        }
    }

    fn push(&mut self, time: f64, omega: f64, stick: bool, rgd: Option<&bitbounce_integrator::RgdView>) {
        if time < self.steady_from {
            return;
        }
        if let (Some(stats), Some(view)) = (self.rgd.as_mut(), rgd) {
            stats.push(time, view);
        }
        self.omega_min = self.omega_min.min(omega);
        self.omega_max = self.omega_max.max(omega);
        self.omega_sum += omega;
        self.steps += 1;
        self.stick_steps += u64::from(stick);
    }

    /// Mean bit angular velocity, rad/s.
    pub fn omega_mean(&self) -> f64 {
        self.omega_sum / self.steps as f64
    }

    /// Stick-slip severity `(ω_max − ω_min)/(2 ω_mean)` at the bit, 1.
    pub fn severity(&self) -> f64 {
        (self.omega_max - self.omega_min) / (2.0 * self.omega_mean())
    }

    /// Fraction of the steps the bit stuck, 1.
    pub fn stick_fraction(&self) -> f64 {
        self.stick_steps as f64 / self.steps as f64
    }
}

impl Persist for TorsionStatistics {
    fn persist(&mut self, state: &mut dyn StateVisitor) -> Result<(), StateError> {
        let mut values = [self.omega_min, self.omega_max, self.omega_sum];
        state.f64s("omega_min_max_sum", &mut values)?;
        [self.omega_min, self.omega_max, self.omega_sum] = values;
        state.u64("steps", &mut self.steps)?;
        state.u64("stick_steps", &mut self.stick_steps)?;
        if let Some(rgd) = self.rgd.as_mut() {
            scoped(state, "rgd", rgd)?;
        }
        Ok(())
    }
}

/// The storage type of a run's float series and profile fields:
/// `output.precision` (`"double"`: f64, `"single"`: f32).
pub fn float_type(model: &Model) -> SeriesType {
    match model.output.precision {
        bitbounce_model::Precision::Double => SeriesType::F64,
        bitbounce_model::Precision::Single => SeriesType::F32,
    }
}

/// The scheme's energy account of a run of `model` (`output.energy`).
fn energy_account(model: &Model, mesh: &Mesh) -> DiscreteEnergy {
    let account = DiscreteEnergy::new(RockSurface::from_model(model))
        .with_operation(Operation::from_model(model))
        .with_contact(BitContact::from_model(model))
        .with_fluid_flow(bitbounce_integrator::FluidFlowLoad::from_model(model, mesh));
    match model.simulation.scheme {
        // ρ∞ is checked at load; out of range the stepper is refused too.
        bitbounce_model::Scheme::Implicit => {
            match bitbounce_integrator::GeneralizedAlpha::new(model.simulation.rho_infinity) {
                Ok(params) => account.implicit(params),
                Err(_) => account,
            }
        }
        bitbounce_model::Scheme::Explicit => account,
    }
}

/// Whether a run of `model` stores `/schedule/*`.
pub fn stores_operation(model: &bitbounce_model::Model) -> bool {
    model.schedule.is_some() || model.autodriller.is_some()
}

/// The operation's series under `/schedule`, as applied at each sample.
pub const OPERATION_SERIES: [(&str, &str); 4] =
    [("rpm", "rpm"), ("block_position", "m"), ("block_velocity", "m/s"), ("wob_target", "N")];

/// The series whose periodic steady state a run reports, in the order the
/// recorder feeds them to its [`SteadyStateTracker`].
pub const STEADY_SERIES: [&str; 8] = [
    "displacement_top",
    "displacement_collar_bottom",
    "acceleration_top",
    "acceleration_collar_bottom",
    "wob",
    "hook_load",
    "hook_load_scenario1",
    "hook_load_scenario2",
];

pub struct Recorder<'a> {
    /// `None`: statistics and steady state only, nothing stored.
    writer: Option<BackgroundWriter>,
    statics: StaticState,
    output_stride: u64,
    next_sample: u64,
    /// Samples stored so far.
    stored: u64,
    pub statistics: RunStatistics,
    pub steady: SteadyStateTracker,
    /// Time of the last stored sample, s.
    pub last_time: f64,
    /// Raised once the steady state has settled, if asked.
    settled_flag: Option<&'a AtomicBool>,
    /// Whole periods seen at the last settledness check.
    periods_checked: usize,
    /// Unilateral contact: the bit's law and its bounces.
    pub bounce: Option<BounceTracker>,
    /// The RPM schedule and lobes behind the off-bottom threshold of a
    /// flight streamed out ([`bitbounce_coupling::bounce::off_bottom_threshold`]).
    spell_operation: Operation,
    lobes: u32,
    contact: Option<BitContact>,
    /// `[rop]`: ROP from the bit force each step, drilled depth.
    pub rop: Option<RopTracker>,
    /// Whether `/schedule/*` is stored (a schedule or an autodriller).
    pub operation: bool,
    /// The steady state is fitted from this time on (the last constant
    /// stretch of a schedule), s.
    pub steady_from: f64,
    /// Where each probe reads the string, in [`run_series`] order.
    probes: Vec<ProbeSampler>,
    /// The axial force at nodes.
    nodal_forces: NodalForces,
    /// The dataset of each stored column ([`run_series`]), for errors.
    names: Vec<String>,
    /// One sample, reused.
    row: Vec<f64>,
    /// `output.energy`: the scheme's energy account, fed every step.
    energy: Option<DiscreteEnergy>,
    /// `output.profile_interval` as steps: a `/profiles` snapshot every so many.
    profile_stride: Option<u64>,
    /// Snapshots taken so far.
    pub profiles_taken: u64,
    /// One snapshot, reused.
    snapshot: Vec<f64>,
    /// `[torsion]`: the bit's rotation statistics (and the series stored).
    pub torsion: Option<TorsionStatistics>,
}

impl<'a> Recorder<'a> {
    pub fn new(
        writer: Option<RunWriter>,
        statics: StaticState,
        output_stride: u64,
        steady: SteadyStateTracker,
        mesh: &Mesh,
        model: &Model,
    ) -> Self {
        let names: Vec<String> = run_series(mesh, model).into_iter().map(|s| s.path).collect();
        Recorder {
            writer: writer.map(|w| BackgroundWriter::spawn(w, HANDOVER_ROWS)),
            statics,
            output_stride,
            next_sample: 0,
            stored: 0,
            statistics: RunStatistics::default(),
            steady,
            last_time: 0.0,
            settled_flag: None,
            periods_checked: 0,
            bounce: None,
            spell_operation: Operation::from_model(model),
            lobes: model.bit.lobes,
            contact: None,
            rop: None,
            operation: false,
            steady_from: 0.0,
            probes: probes(mesh, model),
            nodal_forces: NodalForces::new(mesh, model),
            row: Vec::with_capacity(names.len()),
            names,
            energy: model.output.energy.then(|| energy_account(model, mesh)),
            profile_stride: None,
            profiles_taken: 0,
            snapshot: Vec::new(),
            torsion: None,
        }
    }

    /// Unilateral contact: follow lift-offs and landings, with the steady
    /// statistics from `steady_from` (s) on.
    pub fn track_bounces(&mut self, contact: Option<BitContact>, steady_from: f64) {
        self.contact = contact;
        self.bounce = contact.map(|_| BounceTracker::new(steady_from));
    }

    /// Stores a `/profiles` snapshot at every `stride`-th step (steps
    /// that are multiples of it), when there is a writer.
    pub fn record_profiles(&mut self, stride: u64) {
        self.profile_stride = Some(stride.max(1));
    }

    /// Raise `flag` (the run loop's stop flag) as soon as the steady state
    /// has settled; checked once per excitation period.
    pub fn stop_when_settled(&mut self, flag: Option<&'a AtomicBool>) {
        self.settled_flag = flag;
    }

    /// Starts the sampling at level `step` (a run from another run's end
    /// state): the first sample is that level's.
    pub fn start_at(&mut self, step: u64) {
        self.next_sample = step;
    }

    /// Makes the file durable for a checkpoint: the samples in it and the
    /// rows not yet in it (row-major), which the checkpoint keeps (nothing
    /// without a writer).
    pub fn sync_writer(&mut self) -> Result<(usize, Vec<f64>), StoreError> {
        self.writer.as_mut().map_or(Ok((0, Vec::new())), BackgroundWriter::sync)
    }

    /// Samples stored so far (pushed to the writer, if any).
    pub fn samples(&self) -> usize {
        self.stored as usize
    }

    /// Pushes rows a checkpoint kept back to the writer (a resumed run).
    pub fn push_rows(&mut self, rows: &[f64]) -> Result<(), StoreError> {
        if let Some(writer) = self.writer.as_mut() {
            let width = writer.width();
            for row in rows.chunks_exact(width.max(1)) {
                writer.push(row)?;
            }
        }
        Ok(())
    }

    /// Hands a block of finished flights to `/events` once one is waiting
    /// (with a writer): memory holds at most a block of them.
    fn stream_events(&mut self) -> Result<(), StoreError> {
        let (Some(tracker), Some(writer)) = (self.bounce.as_mut(), self.writer.as_mut()) else {
            return Ok(());
        };
        let (operation, lobes) = (&self.spell_operation, self.lobes);
        // Taken flights have landed, so the run's end does not matter.
        let is_spell = |b: &bitbounce_coupling::bounce::Bounce| {
            is_off_bottom(b, off_bottom_threshold(lobes, operation.rpm(b.lift_off_time)), f64::INFINITY)
        };
        match tracker.take_finished(EVENT_BLOCK, is_spell) {
            Some(block) => {
                let rows: Vec<f64> = block.iter().flat_map(event_row).collect();
                writer.push_events(&rows)
            }
            None => Ok(()),
        }
    }

    /// The writer back, every sample written, with the first error its
    /// thread met.
    pub fn take_writer(&mut self) -> (Option<RunWriter>, Result<(), StoreError>) {
        self.writer.take().map_or((None, Ok(())), BackgroundWriter::finish)
    }
}

impl Observer for Recorder<'_> {
    fn observe(&mut self, view: &StateView<'_>) -> Result<(), ObserverError> {
        let last = view.collar_bottom();
        let ends = view.end_forces();
        let mut forces =
            CoupledForces::new(&self.statics, ForceInputs { top: ends.top, bottom: ends.bottom, rig: ends.rig });
        let (mut rock, mut rock_velocity, mut rock_acceleration) = view.rock_motion();
        // The bonded bit rides the rock surface, so it is always in contact.
        let mut contact = 1.0;
        if let (Some(bit), Some(law), Some(tracker)) = (view.bit, self.contact, self.bounce.as_mut()) {
            // Unilateral: the WOB is the contact force; the bit probe is the bit body.
            forces.wob = bit.contact_force;
            contact = if bit.in_contact { 1.0 } else { 0.0 };
            let gap = if bit.in_contact { 0.0 } else { flight_gap(&law, rock, bit.displacement) };
            tracker.push(ContactSample {
                time: view.time,
                force: bit.contact_force,
                gap,
                closing_velocity: bit.velocity - rock_velocity,
                in_contact: bit.in_contact,
                substeps: bit.substeps.map(|sub| SubstepContact {
                    flight_fraction: sub.flight_time / view.dt,
                    lift_offs: sub.lift_offs,
                    force_max: sub.force_max,
                }),
            });
            (rock, rock_velocity, rock_acceleration) = (bit.displacement, bit.velocity, bit.acceleration);
        }
        self.stream_events()?;
        let (accel_top, accel_bottom) = (view.acceleration(0), view.acceleration(last));

        if let Some(rop) = self.rop.as_mut() {
            rop.push(view.time, forces.wob, view.dt);
        }
        if let Some(energy) = self.energy.as_mut() {
            energy.observe(view)?;
        }
        if let (Some(stats), Some(torsion)) = (self.torsion.as_mut(), view.torsion) {
            stats.push(view.time, torsion.bit_angular_velocity(), torsion.stick, view.rgd.as_ref());
        }
        let stats = &mut self.statistics;
        stats.push_wob(view.time, forces.wob);
        stats.hook_load.push(forces.hook_load);
        stats.hook_load_scenario1.push(forces.hook_load_scenario1);
        stats.hook_load_scenario2.push(forces.hook_load_scenario2);
        stats.acceleration_top.push(accel_top);
        stats.acceleration_collar_bottom.push(accel_bottom);
        stats.acceleration_bit.push(rock_acceleration);
        // A sub-cycled bit's peaks between the string's levels.
        if let Some(sub) = view.bit.and_then(|b| b.substeps) {
            stats.wob.include(sub.force_max);
            stats.acceleration_bit.include(sub.acceleration_min);
            stats.acceleration_bit.include(sub.acceleration_max);
        }

        if let (Some(stride), Some(writer)) = (self.profile_stride, self.writer.as_mut()) {
            if view.step % stride == 0 {
                let nodes = view.u.len();
                let snapshot = &mut self.snapshot;
                snapshot.clear();
                snapshot.push(view.time);
                snapshot.extend((0..nodes).map(|i| self.nodal_forces.at(view, ends.top, ends.bottom, i)));
                snapshot.extend_from_slice(view.u);
                snapshot.extend((0..nodes).map(|i| view.velocity(i)));
                writer.push_profile(snapshot)?;
                self.profiles_taken += 1;
            }
        }
        if view.step == self.next_sample {
            self.next_sample += self.output_stride;
            self.stored += 1;
            let bit = BitReading {
                displacement: rock,
                velocity: rock_velocity,
                acceleration: rock_acceleration,
                axial_force: self.statics.wob - forces.wob,
            };
            let mut row = std::mem::take(&mut self.row);
            row.clear();
            row.push(view.time);
            for probe in &self.probes {
                push_probe(&mut row, view, &self.nodal_forces, (ends.top, ends.bottom), &bit, probe.place);
            }
            row.extend([
                forces.wob,
                forces.hook_load,
                forces.hook_load_scenario1,
                forces.hook_load_scenario2,
                // HL_off_bottom − HL, the rig's WOB: the static hook load with WOB0 added back.
                self.statics.hook_load + self.statics.wob - forces.hook_load,
                contact,
            ]);
            if let Some(rop) = &self.rop {
                // The surface's own drilled depth under unilateral contact (the stepper
                // advances the rock with it), the reported one when bonded.
                row.push(view.bit.map_or(rop.total.depth, |bit| bit.drilled_depth));
            }
            if self.operation {
                let op = view.operation;
                row.extend([op.rpm, op.block.position, op.block.velocity, op.wob_target]);
            }
            if let Some(energy) = &self.energy {
                row.extend(energy.budget().values());
            }
            if let (Some(_), Some(torsion)) = (&self.torsion, view.torsion) {
                push_torsion(&mut row, &torsion, &self.probes);
                if let Some(rgd) = view.rgd {
                    row.extend([rgd.step.depth, rgd.step.wob, rgd.step.delay, rgd.advance]);
                }
            }
            self.row = row;
            let stored = self.row.as_slice();
            let len = stored.len();
            // NaN is the documented "no target" of /schedule/wob_target (no
            // autodriller); every other stored value must be finite.
            let torsion_columns = if self.torsion.is_some() {
                self.probes.len() * TORSION_PROBE_QUANTITIES.len()
                    + TORSION_SERIES.len()
                    + 1
                    + if view.rgd.is_some() { RGD_SERIES.len() } else { 0 }
            } else {
                0
            };
            let energy_columns = if self.energy.is_some() { EnergyBudget::NAMES.len() } else { 0 };
            let target = len - 1 - energy_columns - torsion_columns;
            let no_target = |i: usize, v: f64| self.operation && i == target && v.is_nan();
            if let Some(i) = stored.iter().enumerate().position(|(i, &v)| !v.is_finite() && !no_target(i, v)) {
                let name = self.names.get(i).map_or("a stored series", String::as_str);
                return Err(non_finite(name, stored[i]).into());
            }
            if let Some(writer) = &mut self.writer {
                writer.push(stored)?;
            }
            if view.time >= self.steady_from {
                self.steady.push(
                    view.time,
                    &[
                        view.displacement(0),
                        view.displacement(last),
                        accel_top,
                        accel_bottom,
                        forces.wob,
                        forces.hook_load,
                        forces.hook_load_scenario1,
                        forces.hook_load_scenario2,
                    ],
                );
            }
            if let Some(flag) = self.settled_flag {
                let periods = self.steady.whole_periods();
                if periods != self.periods_checked {
                    self.periods_checked = periods;
                    if self.steady.result().settled {
                        flag.store(true, Ordering::Relaxed);
                    }
                }
            }
            self.last_time = view.time;
        }
        Ok(())
    }
}

/// Appends the torsional columns of one sample ([`run_series`]' order):
/// each probe's angular velocity, twist and torque (interpolated like the
/// axial ones; a bit probe reads the bit node), the surface torque, TOB,
/// motor torque, surface and bit RPM, the stick flag.
fn push_torsion(row: &mut Vec<f64>, torsion: &TorsionView<'_>, probes: &[ProbeSampler]) {
    let last = torsion.phi.len() - 1;
    let at = |i: usize| [torsion.angular_velocity(i), torsion.twist(i), torsion.torque(i)];
    for probe in probes {
        match probe.place {
            Place::Bit => row.extend(at(last)),
            Place::String { node, weight } => {
                let here = at(node);
                if weight == 0.0 {
                    row.extend(here);
                } else {
                    let next = at(node + 1);
                    row.extend(here.iter().zip(next).map(|(a, b)| a + weight * (b - a)));
                }
            }
        }
    }
    row.extend([
        torsion.surface_torque(),
        torsion.torque_on_bit,
        torsion.motor_torque,
        torsion.surface_angular_velocity() * RAD_PER_S_TO_RPM,
        torsion.bit_angular_velocity() * RAD_PER_S_TO_RPM,
        if torsion.stick { 1.0 } else { 0.0 },
    ]);
}

/// A sample that is not a number stops the run, naming the series (and,
/// for the drilled depth, the law that made it).
fn non_finite(name: &str, value: f64) -> String {
    let cause = if name == "/bit/drilled_depth" {
        ": the [rop] law's rate overflows (rop.coefficient or an exponent far too large)"
    } else {
        ""
    };
    format!("{name} became {value}{cause}")
}

// ---- state persistence (checkpoints): the sampling position and every accumulator ----

impl Persist for Recorder<'_> {
    /// The output stride's position, the statistics, the steady-state
    /// tracker, the settledness check and the bounce and ROP trackers. The
    /// writer's position is saved beside it (the samples in the file).
    fn persist(&mut self, state: &mut dyn StateVisitor) -> Result<(), StateError> {
        state.constant("output_stride", self.output_stride as f64)?;
        state.u64("next_sample", &mut self.next_sample)?;
        state.u64("stored", &mut self.stored)?;
        if self.profile_stride.is_some() {
            state.u64("profiles_taken", &mut self.profiles_taken)?;
        }
        state.f64("last_time", &mut self.last_time)?;
        state.usize("periods_checked", &mut self.periods_checked)?;
        scoped(state, "statistics", &mut self.statistics)?;
        scoped(state, "steady", &mut self.steady)?;
        if let Some(bounce) = self.bounce.as_mut() {
            scoped(state, "bounce", bounce)?;
        }
        if let Some(rop) = self.rop.as_mut() {
            scoped(state, "rop", rop)?;
        }
        if let Some(energy) = self.energy.as_mut() {
            scoped(state, "energy", energy)?;
        }
        if let Some(torsion) = self.torsion.as_mut() {
            scoped(state, "torsion", torsion)?;
        }
        Ok(())
    }
}

/// Gap between the bit in flight and the rock, m: how far the bit sits
/// above the position where the rock spring would carry nothing,
/// `s − u_bit − WOB0/k_r` (≥ 0).
fn flight_gap(law: &BitContact, rock: f64, bit: f64) -> f64 {
    let unloaded = if law.rock_stiffness > 0.0 { law.static_wob / law.rock_stiffness } else { 0.0 };
    (rock - bit - unloaded).max(0.0)
}
