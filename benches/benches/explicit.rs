//! Explicit stepping throughput, single thread: node-updates per second for
//! strings of 10³, 10⁴ and 10⁵ nodes (seed Table 1 steel, Courant 1, shock
//! sub bottom, damping on). Target ≥ 5·10⁸, aim 10⁹.

use bitbounce_benches::{seed_feet_mesh, BOTTOM, ROCK, TOP};
use bitbounce_integrator::ExplicitStepper;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;

const STEPS_PER_ITERATION: u64 = 200;

fn stepper(nodes: usize) -> ExplicitStepper {
    let mesh = seed_feet_mesh(nodes);
    ExplicitStepper::new(&mesh, TOP, BOTTOM, ROCK, mesh.wave_time_step())
}

fn explicit_stepping(c: &mut Criterion) {
    let mut group = c.benchmark_group("explicit_step");
    for nodes in [1_000usize, 10_000, 100_000] {
        group.throughput(Throughput::Elements(nodes as u64 * STEPS_PER_ITERATION));
        let mut stepper = stepper(nodes);
        group.bench_with_input(BenchmarkId::from_parameter(nodes), &nodes, |b, _| {
            b.iter(|| {
                for _ in 0..STEPS_PER_ITERATION {
                    stepper.advance();
                }
                black_box(stepper.displacement()[0])
            })
        });
    }
    group.finish();
}

criterion_group!(benches, explicit_stepping);
criterion_main!(benches);
