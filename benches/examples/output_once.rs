//! One run of the output bench's case (`benches/benches/output.rs`: the feet
//! string, 1000 elements, 1 ms samples), once, for counting work rather
//! than timing it on a shared machine:
//!
//! ```text
//! cargo build --release -p bitbounce-benches --example output_once
//! valgrind --tool=callgrind --separate-threads=yes \
//!     target/release/examples/output_once none|file|run [SECONDS]
//! ```
//!
//! `none`: no file (the recorder still builds every sample); `file`: into a
//! file written as `Storage::RUN`, through the run's series and recorder;
//! `run`: `bitbounce run` as shipped (summary and all). Each thread's
//! instructions are callgrind's `Ir` per thread; the wall and CPU times
//! (process, `getrusage`) are printed as well.

use bitbounce::commands::run::execute;
use bitbounce::prepare::prepare;
use bitbounce::recorder::run_series;
use bitbounce::simulation::{simulate, Until};
use bitbounce_store::{RunStatus, RunWriter, Storage};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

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

/// Each live thread's id, name and CPU time, ns (`/proc/self/task/*/schedstat`).
fn thread_ticks() -> Vec<(u64, String, u64)> {
    let mut threads = Vec::new();
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else { return threads };
    for task in tasks.flatten() {
        let Ok(name) = std::fs::read_to_string(task.path().join("comm")) else { continue };
        let Ok(stat) = std::fs::read_to_string(task.path().join("schedstat")) else { continue };
        let ticks = stat.split(' ').next().and_then(|t| t.parse().ok()).unwrap_or(0);
        let name = name.trim().to_string();
        let tid = task.file_name().to_string_lossy().parse().unwrap_or(0);
        threads.push((tid, name, ticks));
    }
    threads
}

fn main() {
    // The last CPU time seen of every thread (a writer thread is gone at the end).
    let seen = std::sync::Arc::new(std::sync::Mutex::new(std::collections::BTreeMap::new()));
    let watching = std::sync::Arc::new(AtomicBool::new(true));
    let watcher = {
        let (seen, watching) = (seen.clone(), watching.clone());
        std::thread::Builder::new()
            .name("watcher".into())
            .spawn(move || {
                while watching.load(std::sync::atomic::Ordering::Relaxed) {
                    for (tid, name, ticks) in thread_ticks() {
                        seen.lock().unwrap().insert(tid, (name, ticks));
                    }
                    std::thread::sleep(std::time::Duration::from_millis(5));
                }
            })
            .expect("watcher")
    };
    let mut args = std::env::args().skip(1);
    let mode = args.next().unwrap_or_else(|| "none".into());
    let seconds: f64 = args.next().map_or(120.0, |s| s.parse().expect("SECONDS is a number"));
    let config = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/seed-table1-feet.toml");
    let overrides = vec![format!("simulation.duration={seconds} s"), "simulation.output_interval=1 ms".to_string()];
    let prepared = prepare(&config, &overrides).unwrap_or_else(|e| panic!("{}", e.message()));
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("run.h5");
    let (cpu0, start) = (process_cpu(), Instant::now());
    match mode.as_str() {
        "none" => {
            simulate(&prepared, None, true, Until { stop: None, settled: false }).outcome.expect("stable run");
        }
        "file" => {
            let series = run_series(&prepared.mesh, prepared.model());
            let root = bitbounce::root_attributes(&prepared.config.resolved);
            let writer = RunWriter::create_with(&path, &root, &series, Storage::RUN).expect("create");
            let simulated = simulate(&prepared, Some(writer), true, Until { stop: None, settled: false });
            simulated.outcome.expect("stable run");
            simulated.writer.expect("writer").finish(RunStatus::Complete).expect("finish");
        }
        "run" => {
            execute(&prepared, &path, true, &AtomicBool::new(false)).unwrap_or_else(|e| panic!("{}", e.message()));
        }
        other => panic!("mode {other}: none, file or run"),
    }
    let (wall, cpu) = (start.elapsed().as_secs_f64(), process_cpu() - cpu0);
    let bytes = std::fs::metadata(&path).map_or(0, |m| m.len());
    println!("{mode} {seconds} s simulated: wall {wall:.4} s, CPU {cpu:.4} s, file {bytes} bytes");
    for (tid, name, ticks) in thread_ticks() {
        seen.lock().unwrap().insert(tid, (name, ticks));
    }
    watching.store(false, std::sync::atomic::Ordering::Relaxed);
    watcher.join().ok();
    for (tid, (name, ticks)) in seen.lock().unwrap().iter() {
        println!("  thread {tid} {name}: CPU {:.3} s (last seen)", *ticks as f64 * 1e-9);
    }
}
