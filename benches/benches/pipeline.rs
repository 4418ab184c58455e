//! The full `run` pipeline (stepping + coupling + statistics + HDF5 output at
//! the default 1 ms interval) against bare stepping of the same steps (the
//! same run loop with no observer), on
//! seed Table 1 as printed (1000 elements) for 20 s simulated. Target: output
//! overhead ≤ 15 % of the bare stepping time.

use bitbounce::commands::run::execute;
use bitbounce::prepare::prepare;
use bitbounce_integrator::{run, Bottom, ExplicitStepper, RockSurface, Top};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

fn config() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/seed-table1.toml")
}

fn pipeline(c: &mut Criterion) {
    let overrides = vec!["simulation.duration=20 s".to_string()];
    let prepared = prepare(&config(), &overrides).unwrap_or_else(|e| panic!("{}", e.message()));
    let dir = tempfile::tempdir().expect("temp dir");
    let mut group = c.benchmark_group("pipeline_seed_table1_20s");
    group.sample_size(10);
    group.bench_function("bare_stepping", |b| {
        b.iter(|| {
            let model = prepared.model();
            let mut stepper = ExplicitStepper::new(
                &prepared.mesh,
                Top::from_model(model),
                Bottom::from_model(model),
                RockSurface::from_model(model),
                prepared.plan.dt,
            );
            // The same run loop as a real run, with no observer: stepping alone.
            let outcome = run(&mut stepper, prepared.plan.steps, &mut [], None).expect("stable");
            black_box((outcome, stepper.displacement()[0]))
        })
    });
    let stop = AtomicBool::new(false);
    let mut run = 0;
    group.bench_function("run_with_hdf5_output", |b| {
        b.iter(|| {
            run += 1;
            let out = dir.path().join(format!("run{run}.h5"));
            let report = execute(&prepared, &out, true, &stop).unwrap_or_else(|e| panic!("{}", e.message()));
            std::fs::remove_file(&out).ok();
            black_box(report.simulated)
        })
    });
    group.finish();
}

criterion_group!(benches, pipeline);
criterion_main!(benches);
