//! What a schedule costs: the same bouncing run (seed Table 1 in feet,
//! unilateral contact, 1000 elements) without a schedule and with one that
//! applies the same operation through every closed form each step (RPM
//! track, block-velocity track, the integrated excitation phase, the moving
//! drawworks term and the `/schedule` values the recorder reads). Both
//! schemes; the physics is identical (RPM 126 and the block at rest), so
//! the difference is the schedule's evaluation alone. Target: ≤ 3 %.

use bitbounce::prepare::{prepare, Prepared};
use bitbounce::simulation::{simulate, Until};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::{Path, PathBuf};

fn base() -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/seed-table1-feet.toml");
    std::fs::read_to_string(path).expect("shipped config").replacen(
        "contact = \"bonded\"",
        "contact = \"unilateral\"",
        1,
    )
}

/// The same points twice per key so the tracks are evaluated as segments and holds.
const SCHEDULE: &str = "[schedule]\npoints = [\n  { time = \"0 s\", rpm = 126, block_velocity = \"0 m/s\" },\n  \
                        { time = \"5 s\", rpm = 126, block_velocity = \"0 m/s\" },\n  \
                        { time = \"1 h\", rpm = 126, block_velocity = \"0 m/s\" },\n]\n";

fn prepared(dir: &Path, name: &str, scheduled: bool, scheme: &[&str]) -> Prepared {
    let mut text = base();
    if scheduled {
        text = text.replacen("rpm = 126", "", 1).replacen("[fluid]", &format!("{SCHEDULE}\n[fluid]"), 1);
    }
    let path = dir.join(name);
    std::fs::write(&path, text).expect("temp config");
    let overrides: Vec<String> = scheme.iter().map(|s| s.to_string()).collect();
    prepare(&path, &overrides).unwrap_or_else(|e| panic!("{}", e.message()))
}

fn schedule(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    for (scheme, overrides) in [
        ("explicit_20s", &["simulation.duration=20 s"][..]),
        (
            "implicit_60s",
            &["simulation.duration=60 s", "simulation.scheme=implicit", "simulation.time_step=0.5 ms"][..],
        ),
    ] {
        let mut group = c.benchmark_group(format!("schedule_feet_unilateral_{scheme}"));
        group.sample_size(10);
        for (name, scheduled) in [("constant", false), ("scheduled", true)] {
            let prepared = prepared(dir.path(), &format!("{scheme}-{name}.toml"), scheduled, overrides);
            group.bench_function(name, |b| {
                b.iter(|| {
                    let simulated = simulate(&prepared, None, true, Until::default());
                    assert!(simulated.outcome.is_ok());
                    black_box(simulated.statistics.wob.mean())
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, schedule);
criterion_main!(benches);
