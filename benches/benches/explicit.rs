//! Explicit stepping throughput, single thread: node-updates per second for
//! strings of 10³, 10⁴ and 10⁵ nodes (seed Table 1 steel, Courant 1, shock
//! sub bottom, damping on). Target ≥ 5·10⁸, aim 10⁹.

use bitbounce_integrator::{Bottom, ExplicitStepper, RockSurface, Top};
use bitbounce_mesh::Mesh;
use bitbounce_model::Section;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;

const STEPS_PER_ITERATION: u64 = 200;

fn stepper(nodes: usize) -> ExplicitStepper {
    let sections = [
        Section {
            name: "pipe".into(),
            length: 2865.0,
            area: 3.787e-3,
            youngs_modulus: 2.068e11,
            density: 7801.4,
            damping: 61.2,
        },
        Section {
            name: "collars".into(),
            length: 183.0,
            area: 1.9097e-2,
            youngs_modulus: 2.068e11,
            density: 7801.4,
            damping: 91.8,
        },
    ];
    let mesh = Mesh::new(&sections, nodes - 1).expect("mesh");
    let top = Top { mass: 6812.0, stiffness: 1.138e7, damping: 0.0 };
    let bottom = Bottom::ShockSub { stiffness: 7.0e6, damping: 0.0 };
    let rock = RockSurface { amplitude: 0.0254, angular_frequency: 39.58, ramp: 0.0, offset: 0.0 };
    ExplicitStepper::new(&mesh, top, bottom, rock, mesh.wave_time_step())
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
