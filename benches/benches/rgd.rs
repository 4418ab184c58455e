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

/// rgd-vertical.toml with the lobed bit and a Coulomb–Stribeck torque law
/// in place of the RGD law (its `[bit.rgd]` table and `model` key dropped).
fn stribeck_config(dir: &std::path::Path) -> PathBuf {
    let text = std::fs::read_to_string(config()).expect("shipped config");
    let mut out = String::new();
    let mut in_rgd = false;
    for line in text.lines() {
        let header = line.trim_start().starts_with('[');
        if header {
            in_rgd = line.trim() == "[bit.rgd]";
        }
        if in_rgd || line.trim_start().starts_with("model =") {
            continue;
        }
        out.push_str(line);
        out.push('\n');
        if line.trim() == "[bit]" {
            out.push_str(
                "torque_law = \"coulomb_stribeck\"\nstatic_friction = 0.8\ndynamic_friction = 0.5\nstribeck_velocity = 40\n",
            );
        }
    }
    let path = dir.join("stribeck.toml");
    std::fs::write(&path, out).expect("temp config");
    path
}

/// The bench's two runs: (name, prepared), at 60 rpm for 10 s.
fn cases(dir: &std::path::Path) -> [(&'static str, Prepared); 2] {
    let sets: Vec<String> = ["bit.rpm=60", "simulation.duration=10 s"].map(String::from).to_vec();
    let load = |path: &std::path::Path| prepare(path, &sets).unwrap_or_else(|e| panic!("{}", e.message()));
    [("axial+torsional (Stribeck)", load(&stribeck_config(dir))), ("rgd", load(&config()))]
}

fn rgd_against_stribeck(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let cases = cases(dir.path());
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
