//! The run's main observer: each step it couples the end forces to WOB and
//! hook loads and updates the run statistics; every output stride it stores
//! one sample of every series of the HDF5 layout (design.md §3).

use bitbounce_coupling::bounce::{BounceTracker, ContactSample, SubstepContact};
use bitbounce_coupling::rop::RopTracker;
use bitbounce_coupling::{CoupledForces, ForceInputs, RunStatistics, StaticState, SteadyStateTracker};
use bitbounce_integrator::{BitContact, Observer, ObserverError, StateView};
use bitbounce_mesh::Mesh;
use bitbounce_store::{AttrValue, BackgroundWriter, RunWriter, SeriesSpec, SeriesType, StoreError};
use std::sync::atomic::{AtomicBool, Ordering};

/// Samples handed to the writer thread at a time (one HDF5 chunk's worth).
const HANDOVER_ROWS: usize = 8192;

/// The probes of a run: (name, what it is).
pub const PROBES: [&str; 3] = ["top", "collar_bottom", "bit"];

/// The series of a run, in the order [`Recorder`] pushes them; with `[rop]`
/// (`drilling`) also `/bit/drilled_depth`.
pub fn run_series(mesh: &Mesh, drilling: bool) -> Vec<SeriesSpec> {
    let f64_series = |path: &str, units: &str, attributes: Vec<(String, AttrValue)>| SeriesSpec {
        path: path.to_string(),
        units: units.to_string(),
        dtype: SeriesType::F64,
        attributes,
    };
    let bottom_depth = mesh.x[mesh.collar_bottom()];
    let mut series = vec![f64_series("/time", "s", vec![])];
    for (probe, depth) in PROBES.iter().zip([0.0, bottom_depth, bottom_depth]) {
        for (quantity, units) in [("displacement", "m"), ("velocity", "m/s"), ("acceleration", "m/s^2")] {
            let depth_attr = vec![("depth".to_string(), AttrValue::F64(depth))];
            series.push(f64_series(&format!("/probes/{probe}/{quantity}"), units, depth_attr));
        }
    }
    for force in ["wob", "hook_load", "hook_load_scenario1", "hook_load_scenario2"] {
        series.push(f64_series(&format!("/forces/{force}"), "N", vec![]));
    }
    series.push(SeriesSpec {
        path: "/bit/contact".into(),
        units: "1".into(),
        dtype: SeriesType::U8,
        attributes: vec![],
    });
    if drilling {
        series.push(f64_series("/bit/drilled_depth", "m", vec![]));
    }
    series
}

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

/// Number of series in [`run_series`] with `[rop]` (without: one fewer).
const SERIES: usize = 1 + 3 * 3 + 4 + 1 + 1;

pub struct Recorder<'a> {
    /// `None`: statistics and steady state only, nothing stored.
    writer: Option<BackgroundWriter>,
    statics: StaticState,
    output_stride: u64,
    next_sample: u64,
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
    contact: Option<BitContact>,
    /// `[rop]`: ROP from the bit force each step, drilled depth.
    pub rop: Option<RopTracker>,
}

impl<'a> Recorder<'a> {
    pub fn new(
        writer: Option<RunWriter>,
        statics: StaticState,
        output_stride: u64,
        steady: SteadyStateTracker,
    ) -> Self {
        Recorder {
            writer: writer.map(|w| BackgroundWriter::spawn(w, HANDOVER_ROWS)),
            statics,
            output_stride,
            next_sample: 0,
            statistics: RunStatistics::default(),
            steady,
            last_time: 0.0,
            settled_flag: None,
            periods_checked: 0,
            bounce: None,
            contact: None,
            rop: None,
        }
    }

    /// Unilateral contact: follow lift-offs and landings, with the steady
    /// statistics from `steady_from` (s) on.
    pub fn track_bounces(&mut self, contact: Option<BitContact>, steady_from: f64) {
        self.contact = contact;
        self.bounce = contact.map(|_| BounceTracker::new(steady_from));
    }

    /// Raise `flag` (the run loop's stop flag) as soon as the steady state
    /// has settled; checked once per excitation period.
    pub fn stop_when_settled(&mut self, flag: Option<&'a AtomicBool>) {
        self.settled_flag = flag;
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
        let (accel_top, accel_bottom) = (view.acceleration(0), view.acceleration(last));

        if let Some(rop) = self.rop.as_mut() {
            rop.push(view.time, forces.wob, view.dt);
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

        if view.step == self.next_sample {
            self.next_sample += self.output_stride;
            let row: [f64; SERIES] = [
                view.time,
                view.displacement(0),
                view.velocity(0),
                accel_top,
                view.displacement(last),
                view.velocity(last),
                accel_bottom,
                rock,
                rock_velocity,
                rock_acceleration,
                forces.wob,
                forces.hook_load,
                forces.hook_load_scenario1,
                forces.hook_load_scenario2,
                contact,
                // The surface's own drilled depth under unilateral contact (the stepper
                // advances the rock with it), the reported one when bonded.
                match (view.bit, &self.rop) {
                    (Some(bit), Some(_)) => bit.drilled_depth,
                    (_, rop) => rop.map_or(0.0, |r| r.total.depth),
                },
            ];
            if let Some(writer) = &mut self.writer {
                writer.push(&row[..SERIES - usize::from(self.rop.is_none())])?;
            }
            self.steady.push(
                view.time,
                &[
                    row[1],
                    row[4],
                    accel_top,
                    accel_bottom,
                    forces.wob,
                    forces.hook_load,
                    forces.hook_load_scenario1,
                    forces.hook_load_scenario2,
                ],
            );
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

/// Gap between the bit in flight and the rock, m: how far the bit sits
/// above the position where the rock spring would carry nothing,
/// `s − u_bit − WOB0/k_r` (≥ 0).
fn flight_gap(law: &BitContact, rock: f64, bit: f64) -> f64 {
    let unloaded = if law.rock_stiffness > 0.0 { law.static_wob / law.rock_stiffness } else { 0.0 };
    (rock - bit - unloaded).max(0.0)
}
