//! The RGD bit–rock law's cost (issue 19: an RGD run ≤ 1.3× the
//! axial–torsional run it builds on): configs/rgd-vertical.toml (3000 m,
//! 600 elements, PI top drive) under the RGD law at 60 rpm (the delay
//! t_n = 2π/(nω) = 0.25 s, some 250 steps of history searched back each
//! step: the law's costliest speed of the shipped maps) against the same
//! string with the lobed bit and a Coulomb–Stribeck torque law on its WOB
//! (`bit.model = "lobes"`). Measured twice: the explicit stepper alone
//! (2000 steps an iteration, from the same start each time) and the whole
//! `simulate` (statistics, steady-state fit, no output file) of 10 s.

use bitbounce::prepare::{prepare, Prepared};
use bitbounce::simulation::{explicit_stepper, simulate, Until};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::PathBuf;

const STEPS_PER_ITERATION: u64 = 2000;

fn config() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/rgd-vertical.toml")
}

/// The bench's two runs: (name, prepared).
fn cases() -> [(&'static str, Prepared); 2] {
    let common = ["bit.rpm=60", "simulation.duration=10 s"];
    let rgd: Vec<String> = common.iter().map(|s| s.to_string()).collect();
    let mut stribeck = rgd.clone();
    stribeck.extend(
        [
            "bit.model=\"lobes\"",
            "bit.torque_law=\"coulomb_stribeck\"",
            "bit.static_friction=0.8",
            "bit.dynamic_friction=0.5",
            "bit.stribeck_velocity=40",
        ]
        .map(String::from),
    );
    let load = |sets: &[String]| prepare(&config(), sets).unwrap_or_else(|e| panic!("{}", e.message()));
    [("axial+torsional (Stribeck)", load(&stribeck)), ("rgd", load(&rgd))]
}

fn rgd_against_stribeck(c: &mut Criterion) {
    let cases = cases();
    let mut group = c.benchmark_group("rgd_step");
    group.sample_size(20);
    for (name, prepared) in &cases {
        group.bench_function(*name, |b| {
            b.iter_batched(
                || explicit_stepper(prepared),
                |mut stepper| {
                    for _ in 0..STEPS_PER_ITERATION {
                        stepper.advance();
                    }
                    black_box(stepper.displacement()[0])
                },
                criterion::BatchSize::LargeInput,
            )
        });
    }
    group.finish();
    let mut group = c.benchmark_group("rgd_simulate_10s");
    group.sample_size(10);
    for (name, prepared) in &cases {
        group.bench_function(*name, |b| {
            b.iter(|| black_box(simulate(prepared, None, true, Until::default()).simulated))
        });
    }
    group.finish();
}

criterion_group!(benches, rgd_against_stribeck);
criterion_main!(benches);
