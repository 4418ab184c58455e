//! Sweeps past one machine (issue 16): what a shard pays before its first
//! case runs, and what `bitbounce merge` costs for 10⁴ shard files.
//!
//! - `shard_startup/fixed_1e6_cases`: what every shard of a 10⁶-case sweep
//!   (two keys of 1000 values) does once, whatever its size: parse the
//!   `--vary`s, load and check the base config, fingerprint the sweep.
//! - `shard_startup/load_check_mesh_100_cases`: load, check and mesh 100
//!   cases of it at the lift-off map's 2000 elements (per case: / 100).
//! - `merge/10000_shards`: merge 10⁴ one-case shard files of a 10⁴-case
//!   sweep (100 elements, 50 ms simulated each), generated here first by the
//!   sweep command itself (`--shard K/10000`).

use bitbounce::commands::merge::merge;
use bitbounce::commands::sweep::{sweep, SweepRequest};
use bitbounce::sweep::shard::{fingerprint, shard_range};
use bitbounce::sweep::spec::{case_count, case_overrides, parse_vary};
use bitbounce::sweep::{prepare_case, SweepBase, SweepSettings};
use bitbounce_model::load_file;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

fn config() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/seed-table1-feet.toml")
}

const MAP: [&str; 2] = ["bit.rpm=40:239.8:0.2", "bit.wob=20:419.6:0.4 kN"];

fn shard_startup(c: &mut Criterion) {
    let overrides = vec!["simulation.elements=2000".to_string(), "bit.contact=unilateral".to_string()];
    let mut group = c.benchmark_group("shard_startup");
    group.bench_function("fixed_1e6_cases", |b| {
        b.iter(|| {
            let varied: Vec<_> = MAP.iter().map(|v| parse_vary(v).expect("vary")).collect();
            let count = case_count(&varied).expect("count");
            assert_eq!(count, 1_000_000);
            let base = load_file(&config(), &overrides).expect("config");
            let settings =
                SweepSettings { max_duration: 30.0, extend_to_decay: false, tolerance: 1e-4, analytic: false };
            black_box(fingerprint(&base.resolved, &varied, &settings))
        })
    });
    let varied: Vec<_> = MAP.iter().map(|v| parse_vary(v).expect("vary")).collect();
    let settings = SweepSettings { max_duration: 30.0, extend_to_decay: false, tolerance: 1e-4, analytic: false };
    // Shard 4321 of 10⁴: cases 432100…432199.
    let cases: Vec<Vec<String>> = shard_range(4321, 10_000, 1_000_000).map(|i| case_overrides(&varied, i)).collect();
    group.sample_size(10);
    group.bench_function("load_check_mesh_100_cases", |b| {
        b.iter(|| {
            let base = SweepBase::read(&config(), &overrides).unwrap_or_else(|e| panic!("{}", e.message()));
            let prepared: Vec<_> = cases
                .iter()
                .map(|case| prepare_case(&base, case, &settings).unwrap_or_else(|e| panic!("{}", e.message())))
                .collect();
            black_box(prepared.len())
        })
    });
    group.finish();
}

/// 10⁴ shard files of one 10⁴-case sweep, one case each.
fn make_shards(dir: &Path, count: usize) -> Vec<PathBuf> {
    let vary = ["bit.rpm=60:159:1".to_string(), "bit.wob=100:199:1 kN".to_string()];
    let overrides = ["simulation.elements=100".to_string()];
    (0..count)
        .map(|k| {
            let output = dir.join(format!("map.shard-{k}.h5"));
            sweep(SweepRequest {
                config: &config(),
                overrides: &overrides,
                vary: &vary,
                output: output.clone(),
                overwrite: false,
                analytic: false,
                threads: Some(1),
                max_duration: Some("50 ms".into()),
                tolerance: None,
                quiet: true,
                shard: Some(format!("{k}/{count}")),
                slurm: None,
                resume: false,
            })
            .unwrap_or_else(|e| panic!("shard {k}: {}", e.message()));
            output
        })
        .collect()
}

fn merging(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let shards = make_shards(dir.path(), 10_000);
    let out = dir.path().join("map.h5");
    let mut group = c.benchmark_group("merge");
    group.sample_size(10).warm_up_time(Duration::from_millis(1)).measurement_time(Duration::from_secs(150));
    group.bench_function("10000_shards", |b| {
        b.iter(|| {
            std::fs::remove_file(&out).ok();
            merge(&shards, Some(&out), false).unwrap_or_else(|e| panic!("{}", e.message()));
        })
    });
    group.finish();
    let shard_bytes: u64 = shards.iter().map(|s| std::fs::metadata(s).expect("shard").len()).sum();
    let merged = std::fs::metadata(&out).expect("merged").len();
    println!(
        "file sizes: merged 10000 cases {merged} B ({:.1} B a case); 10000 one-case shards {shard_bytes} B",
        merged as f64 / 1e4
    );
}

criterion_group!(benches, shard_startup, merging);
criterion_main!(benches);
