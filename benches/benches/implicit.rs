//! The implicit (generalized-α) stepper against the explicit one and its
//! linear algebra against a hand-written Thomas solver, single thread:
//!
//! - `step/{explicit,implicit}/N`: node-updates per second for strings of
//!   10³, 10⁴ and 10⁵ nodes (seed Table 1 steel, shock sub, damping on;
//!   explicit at Courant 1, implicit at 20× that step). Target: the
//!   implicit step (its default, partitioned solver) costs ≤ 4× the
//!   explicit step per node.
//! - `solve/{faer,partitioned,thomas}/N`: one solve of the implicit scheme's
//!   effective matrix in place: faer's sparse `LDLᵀ` (simplicial, both ends
//!   inwards, `Par::Seq`), the partitioned `LDLᵀ` the stepper uses, and the
//!   hand-written Thomas baseline. Target: faer within 2× of Thomas.

use bitbounce_benches::{seed_feet_mesh, BOTTOM, ROCK, TOP};
use bitbounce_integrator::{ExplicitStepper, ImplicitStepper, PartitionedLdlt, SparseCholesky, Thomas};
use bitbounce_mesh::Mesh;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;

const STEPS_PER_ITERATION: u64 = 200;
const SIZES: [usize; 3] = [1_000, 10_000, 100_000];

fn mesh(nodes: usize) -> Mesh {
    seed_feet_mesh(nodes)
}

fn implicit(mesh: &Mesh) -> ImplicitStepper {
    ImplicitStepper::new(mesh, TOP, BOTTOM, ROCK, 20.0 * mesh.wave_time_step(), 0.9).expect("implicit stepper")
}

fn stepping(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    for nodes in SIZES {
        let mesh = mesh(nodes);
        group.throughput(Throughput::Elements(nodes as u64 * STEPS_PER_ITERATION));
        let mut explicit = ExplicitStepper::new(&mesh, TOP, BOTTOM, ROCK, mesh.wave_time_step());
        group.bench_with_input(BenchmarkId::new("explicit", nodes), &nodes, |b, _| {
            b.iter(|| {
                for _ in 0..STEPS_PER_ITERATION {
                    explicit.advance();
                }
                black_box(explicit.displacement()[0])
            })
        });
        let mut implicit = implicit(&mesh);
        group.bench_with_input(BenchmarkId::new("implicit", nodes), &nodes, |b, _| {
            b.iter(|| {
                for _ in 0..STEPS_PER_ITERATION {
                    implicit.advance();
                }
                black_box(implicit.displacement()[0])
            })
        });
    }
    group.finish();
}

fn solving(c: &mut Criterion) {
    let mut group = c.benchmark_group("solve");
    for nodes in SIZES {
        let (diagonal, off) = implicit(&mesh(nodes)).effective_matrix();
        let rhs: Vec<f64> = (0..diagonal.len()).map(|i| (i as f64 * 0.01).sin()).collect();
        group.throughput(Throughput::Elements(diagonal.len() as u64));
        let mut faer = SparseCholesky::new(&diagonal, &off).expect("faer factorisation");
        let mut x = rhs.clone();
        group.bench_with_input(BenchmarkId::new("faer", nodes), &nodes, |b, _| {
            b.iter(|| {
                x.copy_from_slice(&rhs);
                faer.solve_in_place(&mut x);
                black_box(x[0])
            })
        });
        let mut partitioned = PartitionedLdlt::new(&diagonal, &off).expect("partitioned factorisation");
        group.bench_with_input(BenchmarkId::new("partitioned", nodes), &nodes, |b, _| {
            b.iter(|| {
                x.copy_from_slice(&rhs);
                partitioned.solve_in_place(&mut x);
                black_box(x[0])
            })
        });
        let thomas = Thomas::new(&diagonal, &off).expect("Thomas factorisation");
        group.bench_with_input(BenchmarkId::new("thomas", nodes), &nodes, |b, _| {
            b.iter(|| {
                x.copy_from_slice(&rhs);
                thomas.solve_in_place(&mut x);
                black_box(x[0])
            })
        });
    }
    group.finish();
}

criterion_group!(benches, stepping, solving);
criterion_main!(benches);
