//! Issue 5 speed target: a bouncing run costs ≤ 1.3× the bonded run of the
//! same mesh and dt. Single thread, explicit scheme, Courant 1.
//!
//! - `bounce_explicit_step`: the stepper alone on the benchmark string (1000
//!   elements, shock sub), bonded (`ExplicitStepper::new`) against the bit on
//!   a unilateral contact (`with_bit`), both on the benches' rock (a0 = 1 in,
//!   some 3× the lift-off onset: the bit really flies).
//! - `bounce_pipeline`: what a user pays, `configs/seed-table1-feet.toml`
//!   (1000 elements, a0 = 1 in) for 10 s simulated, as shipped (bonded)
//!   against `bit.contact = "unilateral"` (default bit and rock): the
//!   simulation with the recorder (coupling, statistics, steady state, bounce
//!   tracking and events) and no file, and the whole `run` with HDF5 output.
//!
//! Criterion times the two of a pair one after the other, so load that comes
//! and goes on a shared machine can favour either; each group therefore also
//! prints the median ratio of interleaved timings (bonded, bouncing, bonded,
//! …), which such load hits alike.

use bitbounce::commands::run::execute;
use bitbounce::prepare::{prepare, Prepared};
use bitbounce::simulation::{simulate, Until};
use bitbounce_benches::{seed_feet_mesh, BOTTOM, ROCK, TOP};
use bitbounce_integrator::{BitContact, ExplicitStepper, RockSurface};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// 1000 elements.
const NODES: usize = 1001;
const STEPS_PER_ITERATION: u64 = 1000;
/// Steps taken before measuring (2 s simulated): past the start-up, into
/// steady bouncing.
const WARM_UP_STEPS: u64 = 3400;
/// The model's default bit and rock (100 kg, k_r = 1e9 N/m) under the seed's
/// 150 kN WOB0.
const BIT: BitContact = BitContact { mass: 100.0, rock_stiffness: 1e9, rock_damping: 0.0, static_wob: 150e3 };

fn stepper(rock: RockSurface, bit: Option<BitContact>) -> ExplicitStepper {
    let mesh = seed_feet_mesh(NODES);
    ExplicitStepper::with_bit(&mesh, TOP, BOTTOM, rock, mesh.wave_time_step(), bit)
}

/// The rock amplitude at which the bit starts to lift off, m: while it stays
/// on the rock the contact force swings linearly with a0, so a small probe
/// run gives it (lift-off where the swing reaches WOB0).
fn onset_amplitude() -> f64 {
    let probe = 1e-4;
    let mut stepper = stepper(RockSurface { amplitude: probe, ..ROCK }, Some(BIT));
    let mut minimum = f64::INFINITY;
    for _ in 0..WARM_UP_STEPS {
        stepper.compute_next();
        minimum = minimum.min(stepper.view().bit.map_or(f64::INFINITY, |b| b.contact_force));
        stepper.rotate();
    }
    assert!(minimum > 0.0, "the probe must stay on the rock");
    probe * BIT.static_wob / (BIT.static_wob - minimum)
}

/// Warms the bouncing stepper up and says how much it flies; refuses a
/// "bouncing" bench whose bit stays on the rock.
fn warm_up_bouncing(stepper: &mut ExplicitStepper) {
    let (mut flight, mut lift_offs, mut in_contact) = (0u64, 0u64, true);
    for _ in 0..WARM_UP_STEPS {
        stepper.compute_next();
        let now = stepper.view().bit.is_some_and(|b| b.in_contact);
        flight += u64::from(!now);
        lift_offs += u64::from(in_contact && !now);
        in_contact = now;
        stepper.rotate();
    }
    let fraction = flight as f64 / WARM_UP_STEPS as f64;
    let onset = onset_amplitude();
    eprintln!(
        "bouncing stepper: a0 = {:.1} mm = {:.2} × the lift-off onset {:.1} mm; warm-up {WARM_UP_STEPS} steps: \
         {lift_offs} lift-offs, {:.1} % in flight",
        1e3 * ROCK.amplitude,
        ROCK.amplitude / onset,
        1e3 * onset,
        100.0 * fraction
    );
    assert!(lift_offs >= 5 && fraction > 0.1, "the bit must really bounce");
}

/// Median over `rounds` of the time of `bouncing` ÷ that of `bonded`, the
/// two timed alternately.
fn interleaved_ratio(rounds: usize, mut bonded: impl FnMut(), mut bouncing: impl FnMut()) -> f64 {
    let time = |f: &mut dyn FnMut()| {
        let start = Instant::now();
        f();
        start.elapsed().as_secs_f64()
    };
    let mut ratios: Vec<f64> = (0..rounds).map(|_| time(&mut bonded).recip() * time(&mut bouncing)).collect();
    ratios.sort_by(f64::total_cmp);
    ratios[rounds / 2]
}

fn explicit_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("bounce_explicit_step");
    group.throughput(Throughput::Elements(NODES as u64 * STEPS_PER_ITERATION));
    let mut bonded = stepper(ROCK, None);
    for _ in 0..WARM_UP_STEPS {
        bonded.advance();
    }
    let mut bouncing = stepper(ROCK, Some(BIT));
    warm_up_bouncing(&mut bouncing);
    let rounds = 101;
    let ratio = interleaved_ratio(
        rounds,
        || {
            for _ in 0..STEPS_PER_ITERATION {
                bonded.advance();
            }
        },
        || {
            for _ in 0..STEPS_PER_ITERATION {
                bouncing.advance();
            }
        },
    );
    eprintln!(
        "stepping, {rounds} interleaved rounds of {STEPS_PER_ITERATION} steps: bouncing ÷ bonded = {ratio:.3} (median)"
    );
    for (name, stepper) in [("bonded", &mut bonded), ("bouncing", &mut bouncing)] {
        group.bench_function(BenchmarkId::new(name, NODES), |b| {
            b.iter(|| {
                for _ in 0..STEPS_PER_ITERATION {
                    stepper.advance();
                }
                black_box(stepper.displacement()[NODES - 1])
            })
        });
    }
    group.finish();
}

fn prepared(contact: &str) -> Prepared {
    let config = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/seed-table1-feet.toml");
    let overrides = ["simulation.duration=10 s", &format!("bit.contact={contact}")];
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    prepare(&config, &overrides).unwrap_or_else(|e| panic!("{}", e.message()))
}

fn pipeline(c: &mut Criterion) {
    let bonded = prepared("bonded");
    let bouncing = prepared("unilateral");
    assert_eq!(bonded.plan.dt, bouncing.plan.dt, "same dt");
    let check = simulate(&bouncing, None, true, Until::default());
    let bounce = check.bounce.expect("unilateral runs track bounces");
    eprintln!(
        "bouncing pipeline, {} steps: {} lift-offs, {:.1} % of the steady part in flight",
        bouncing.plan.steps,
        bounce.lift_offs(),
        100.0 * bounce.lift_off_fraction()
    );
    assert!(bounce.lift_offs() >= 10 && bounce.lift_off_fraction() > 0.1, "the bit must really bounce");
    let dir = tempfile::tempdir().expect("temp dir");
    let stop = AtomicBool::new(false);
    let rounds = 15;
    let simulate_once = |prepared: &Prepared| {
        black_box(simulate(prepared, None, true, Until::default()).simulated);
    };
    let ratio = interleaved_ratio(rounds, || simulate_once(&bonded), || simulate_once(&bouncing));
    eprintln!("simulate, {rounds} interleaved rounds: bouncing ÷ bonded = {ratio:.3} (median)");
    let run_once = |prepared: &Prepared| {
        let out = dir.path().join("interleaved.h5");
        let report = execute(prepared, &out, true, &stop).unwrap_or_else(|e| panic!("{}", e.message()));
        std::fs::remove_file(&out).ok();
        black_box(report.simulated);
    };
    let ratio = interleaved_ratio(rounds, || run_once(&bonded), || run_once(&bouncing));
    eprintln!("run with HDF5 output, {rounds} interleaved rounds: bouncing ÷ bonded = {ratio:.3} (median)");
    let mut group = c.benchmark_group("bounce_pipeline_feet_10s");
    group.sample_size(10);
    for (name, prepared) in [("bonded", &bonded), ("bouncing", &bouncing)] {
        group.bench_function(BenchmarkId::new("simulate", name), |b| {
            b.iter(|| black_box(simulate(prepared, None, true, Until::default()).simulated))
        });
    }
    let mut run = 0;
    for (name, prepared) in [("bonded", &bonded), ("bouncing", &bouncing)] {
        group.bench_function(BenchmarkId::new("run_with_hdf5_output", name), |b| {
            b.iter(|| {
                run += 1;
                let out = dir.path().join(format!("run{run}.h5"));
                let report = execute(prepared, &out, true, &stop).unwrap_or_else(|e| panic!("{}", e.message()));
                std::fs::remove_file(&out).ok();
                black_box(report.simulated)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, explicit_step, pipeline);
criterion_main!(benches);
