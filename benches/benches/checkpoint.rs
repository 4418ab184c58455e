//! What checkpoints cost: the same `run` (seed Table 1 in feet, 20 s
//! simulated, samples every 1 ms, HDF5 output) with checkpoints off and
//! with one every simulated second (20 checkpoints: each flushes and
//! `fsync`s the output, saves the whole state and writes it atomically —
//! write, `fsync`, rename, `fsync` of the directory), at 1000 and 10⁴
//! elements. The difference of the medians over 20 is one checkpoint's
//! cost; against the default interval (one a minute of wall time) it must
//! stay ≤ 2 % of the run time.

use bitbounce::commands::run::execute;
use bitbounce::prepare::prepare;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

fn config() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/seed-table1-feet.toml")
}

fn checkpoints(c: &mut Criterion) {
    let dir = tempfile::tempdir_in(env!("CARGO_MANIFEST_DIR")).expect("temp dir on the real disk");
    let stop = AtomicBool::new(false);
    for elements in [1000, 10_000] {
        let mut group = c.benchmark_group(format!("checkpoint_feet_20s_{elements}_elements"));
        group.sample_size(10);
        for interval in ["off", "1 s"] {
            let overrides = vec![
                "simulation.duration=20 s".to_string(),
                format!("simulation.elements={elements}"),
                format!("simulation.checkpoint_interval={interval}"),
            ];
            let prepared = prepare(&config(), &overrides).unwrap_or_else(|e| panic!("{}", e.message()));
            let name = if interval == "off" { "no_checkpoints" } else { "checkpoint_every_1s_x20" };
            let mut count = 0;
            group.bench_function(name, |b| {
                b.iter(|| {
                    count += 1;
                    let out = dir.path().join(format!("run-{elements}-{count}.h5"));
                    let report = execute(&prepared, &out, true, &stop).unwrap_or_else(|e| panic!("{}", e.message()));
                    std::fs::remove_file(&out).ok();
                    black_box(report.simulated)
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, checkpoints);
criterion_main!(benches);
