//! What writing a run costs (issue 14 item 6): the feet string
//! (`configs/seed-table1-feet.toml`, 1000 elements) for 120 s simulated, with
//! 1 ms samples stored under each candidate filter and chunk length, against
//! the same run with no output (the recorder still builds every sample; only
//! the file is missing) and with 1 s samples. 120 s is 14 chunks of 8192
//! samples, long enough for the writer thread to be in its steady rhythm,
//! and 0.1–0.5 s of wall time a run.
//!
//! Criterion reports the wall time of each; the table printed at the end
//! adds the medians of wall and CPU time (`getrusage` of the whole process,
//! so the writer thread's deflate counts) as ratios to the run with no
//! output, and the file size per simulated hour. Target (issue 14): ≤ 1.05×
//! wall and ≤ 1.3× CPU at 1 ms samples. `Storage::RUN` is what `run` writes.
//!
//! `BITBOUNCE_BENCH_DURATION=1200` (seconds) runs the issue's own 20 min case
//! instead, where the per-file costs (creating the file, `/summary`,
//! `/restart`, the closing fsync) weigh a tenth as much. Deleting each file
//! happens outside the measured time.

use bitbounce::commands::run::execute;
use bitbounce::prepare::{prepare, Prepared};
use bitbounce::recorder::run_series;
use bitbounce::simulation::{simulate, Until};
use bitbounce_store::{Compression, RunStatus, RunWriter, Storage};
use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// Simulated time of every run, s: `BITBOUNCE_BENCH_DURATION`, else 120.
fn duration() -> f64 {
    std::env::var("BITBOUNCE_BENCH_DURATION")
        .ok()
        .and_then(|s| s.parse().ok())
        .filter(|d: &f64| *d > 0.0)
        .unwrap_or(120.0)
}

/// One measured run: wall and process CPU time, s, and the file's size, bytes.
#[derive(Clone, Copy)]
struct Sample {
    wall: f64,
    cpu: f64,
    bytes: u64,
}

thread_local! {
    /// Every run of every variant, by its id, in the order they ran.
    static SAMPLES: RefCell<BTreeMap<String, Vec<Sample>>> = const { RefCell::new(BTreeMap::new()) };
}

fn config() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/seed-table1-feet.toml")
}

fn prepared(interval: &str) -> Prepared {
    let overrides =
        vec![format!("simulation.duration={} s", duration()), format!("simulation.output_interval={interval}")];
    prepare(&config(), &overrides).unwrap_or_else(|e| panic!("{}", e.message()))
}

/// User + system CPU time of this process so far, s.
fn process_cpu() -> f64 {
    // SAFETY: getrusage fills the struct we own; RUSAGE_SELF is always valid.
    let usage = unsafe {
        let mut usage = std::mem::zeroed::<libc::rusage>();
        libc::getrusage(libc::RUSAGE_SELF, &mut usage);
        usage
    };
    let seconds = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    seconds(usage.ru_utime) + seconds(usage.ru_stime)
}

/// Runs `body` (returning the bytes written) once, recording it under `id`.
fn measure(id: &str, body: impl FnOnce() -> u64) -> Duration {
    let (cpu0, start) = (process_cpu(), Instant::now());
    let bytes = body();
    let wall = start.elapsed();
    let sample = Sample { wall: wall.as_secs_f64(), cpu: process_cpu() - cpu0, bytes };
    SAMPLES.with(|s| s.borrow_mut().entry(id.to_string()).or_default().push(sample));
    wall
}

/// A 1 ms run into a file written with `storage`, through the run's own
/// series and recorder ([`simulate`]); the file's size.
fn run_with_storage(prepared: &Prepared, path: &Path, storage: Storage) -> u64 {
    let series = run_series(&prepared.mesh, prepared.model());
    let root = bitbounce::root_attributes(&prepared.config.resolved);
    let writer = RunWriter::create_with(path, &root, &series, storage).expect("create");
    let simulated = simulate(prepared, Some(writer), true, Until { stop: None, settled: false });
    simulated.outcome.expect("stable run");
    let path = simulated.writer.expect("writer").finish(RunStatus::Complete).expect("finish");
    std::fs::metadata(&path).map_or(0, |m| m.len())
}

/// The candidates: no filter, deflate 1/4/6 with and without shuffle at
/// the 8192-sample chunk, and the chunk length for the cheap ones.
fn candidates() -> Vec<Storage> {
    let deflate = |level, shuffle| Compression::Deflate { level, shuffle };
    let mut list = vec![Storage { chunk_len: 8192, compression: Compression::None }];
    for level in [1, 4, 6] {
        for shuffle in [true, false] {
            list.push(Storage { chunk_len: 8192, compression: deflate(level, shuffle) });
        }
    }
    for chunk_len in [1024, 65536] {
        list.push(Storage { chunk_len, compression: Compression::None });
        list.push(Storage { chunk_len, compression: deflate(1, true) });
    }
    list
}

fn storage_id(storage: Storage) -> String {
    format!("1ms_{}_chunk{}", storage.compression.label(), storage.chunk_len)
}

fn output(c: &mut Criterion) {
    let (fine, coarse) = (prepared("1 ms"), prepared("1 s"));
    let dir = tempfile::tempdir().expect("temp dir");
    let mut group = c.benchmark_group(format!("output_feet_{}s", duration()));
    // Flat sampling: runs of seconds each need no growing iteration counts.
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    let stop = AtomicBool::new(false);
    group.bench_function("1ms_no_output", |b| {
        b.iter_custom(|iters| {
            (0..iters)
                .map(|_| {
                    measure("1ms_no_output", || {
                        let simulated = simulate(&fine, None, true, Until { stop: None, settled: false });
                        simulated.outcome.expect("stable run");
                        0
                    })
                })
                .sum()
        })
    });
    let mut count = 0;
    let mut file = || {
        count += 1;
        dir.path().join(format!("run{count}.h5"))
    };
    for (id, prepared) in [("1s_samples_run", &coarse), ("1ms_run", &fine)] {
        group.bench_function(id, |b| {
            b.iter_custom(|iters| {
                (0..iters)
                    .map(|_| {
                        let path = file();
                        let wall = measure(id, || {
                            execute(prepared, &path, true, &stop).unwrap_or_else(|e| panic!("{}", e.message()));
                            std::fs::metadata(&path).map_or(0, |m| m.len())
                        });
                        std::fs::remove_file(&path).ok();
                        wall
                    })
                    .sum()
            })
        });
    }
    for storage in candidates() {
        let id = storage_id(storage);
        group.bench_function(&id, |b| {
            b.iter_custom(|iters| {
                (0..iters)
                    .map(|_| {
                        let path = file();
                        let wall = measure(&id, || run_with_storage(&fine, &path, storage));
                        std::fs::remove_file(&path).ok();
                        wall
                    })
                    .sum()
            })
        });
    }
    group.finish();
    print_table();
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

/// Medians of every variant, as ratios to the run without output.
fn print_table() {
    SAMPLES.with(|samples| {
        let samples = samples.borrow();
        let medians = |id: &str| {
            let runs = &samples[id];
            (median(runs.iter().map(|s| s.wall).collect()), median(runs.iter().map(|s| s.cpu).collect()), runs)
        };
        let (wall0, cpu0, _) = medians("1ms_no_output");
        println!(
            "\noutput cost, feet string, 1000 elements, {} s simulated (medians; ratios to 1ms_no_output)",
            duration()
        );
        println!("| setting | runs | wall s | CPU s | wall ratio | CPU ratio | MB per simulated hour |");
        println!("|---|---|---|---|---|---|---|");
        for id in samples.keys() {
            let (wall, cpu, runs) = medians(id);
            let mb_per_hour = runs.last().map_or(0.0, |s| s.bytes as f64 / 1e6 * 3600.0 / duration());
            println!(
                "| {id} | {} | {wall:.3} | {cpu:.3} | {:.3} | {:.3} | {mb_per_hour:.1} |",
                runs.len(),
                wall / wall0,
                cpu / cpu0
            );
        }
    });
}

criterion_group!(benches, output);
criterion_main!(benches);
