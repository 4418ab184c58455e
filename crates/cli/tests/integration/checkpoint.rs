//! Runs that survive: kill -9 at random moments and `--resume` gives the
//! uninterrupted run's file bit for bit (every dataset and attribute, read
//! with h5py); a finished run continued to a longer duration; a run from
//! another's settled end state; and what is refused with exit 2.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant, SystemTime};

fn bitbounce_path() -> PathBuf {
    assert_cmd::cargo::cargo_bin("bitbounce")
}

fn have_h5py() -> bool {
    Command::new("python3").args(["-c", "import h5py"]).output().map(|o| o.status.success()).unwrap_or(false)
}

/// `validation/compare.py`: every object, dataset byte and attribute equal.
fn assert_same_files(a: &Path, b: &Path, context: &str) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../validation/compare.py");
    let out = Command::new("python3").arg(script).arg(a).arg(b).output().expect("python3");
    assert!(
        out.status.success(),
        "{context}: {} and {} differ:\n{}{}",
        a.display(),
        b.display(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A run's arguments (config, settings) and the output it goes to.
fn run_command(out: &Path, sets: &[&str], extra: &[&str]) -> Command {
    run_config(FEET, out, sets, extra)
}

const FEET: &str = "seed-table1-feet.toml";

/// [`run_command`] of another shipped config.
fn run_config(config: &str, out: &Path, sets: &[&str], extra: &[&str]) -> Command {
    let mut cmd = Command::new(bitbounce_path());
    cmd.args(["run", "--quiet", "-o"]).arg(out).arg(super::config(config));
    for set in sets {
        cmd.args(["--set", set]);
    }
    cmd.args(extra).stdout(Stdio::null()).stderr(Stdio::piped());
    cmd
}

fn finished(mut cmd: Command) -> Output {
    cmd.output().expect("bitbounce runs")
}

/// Small, fast cases (300 elements, samples every 4 ms) that still cover
/// what a checkpoint must carry: both schemes, bonded, and a unilateral
/// bit that bounces and drills (bounce events, ROP, drilled surface).
const EXPLICIT: &[&str] = &["simulation.elements=300", "simulation.output_interval=4 ms", "simulation.duration=1000 s"];
const IMPLICIT: &[&str] = &[
    "simulation.elements=300",
    "simulation.output_interval=4 ms",
    "simulation.duration=600 s",
    "simulation.scheme=implicit",
    "simulation.time_step=1 ms",
];
const UNILATERAL_ROP: &[&str] = &[
    "bit.contact=unilateral",
    "bit.amplitude=1.5 in",
    "rop.law=detournay",
    "rop.bit_diameter=8.5 in",
    "rop.intrinsic_specific_energy=1 GPa",
    "rop.cutting_ratio=0.6",
];

/// Deterministic pseudo-random numbers in [0, 1) (xorshift), seeded from the clock and printed.
struct Random(u64);

impl Random {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Kills the run `kills` times at random moments after its first
/// checkpoint, resumes each, and compares with the uninterrupted run.
fn kill_and_resume(dir: &Path, name: &str, sets: &[&str], kills: usize, random: &mut Random) -> usize {
    kill_and_resume_config(FEET, dir, name, sets, kills, random)
}

/// Kills a run, then its resumption, then that one's, `chain` times in all
/// at random moments, before letting the last resumption finish: every
/// kill after the first lands in a resumed run (a file cut back to its
/// checkpoint, chunks written again), and a 1 s checkpoint interval puts
/// a flush of the file every few milliseconds of wall time, so kills land
/// mid-flush and between flushes alike. The file must be the
/// uninterrupted run's, bit for bit. Returns the kills that hit a running
/// process.
fn kill_repeatedly_and_resume(
    config: &str,
    dir: &Path,
    name: &str,
    sets: &[&str],
    chain: usize,
    random: &mut Random,
) -> usize {
    let interval = ["--checkpoint-interval", "1 s"];
    let reference = dir.join(format!("{name}-reference.h5"));
    let started = Instant::now();
    let out = finished(run_config(config, &reference, sets, &interval));
    assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
    let wall = started.elapsed();
    let out = dir.join(format!("{name}.h5"));
    let checkpoint = dir.join(format!("{name}.h5.checkpoint"));
    let resume = [&interval[..], &["--resume"]].concat();
    let mut history = Vec::new();
    let mut hits = 0;
    for k in 0..chain {
        let mut child =
            run_config(config, &out, sets, if k == 0 { &interval } else { &resume }).spawn().expect("spawn");
        let since = Instant::now();
        while !checkpoint.exists() && since.elapsed() < Duration::from_secs(60) {
            std::thread::sleep(Duration::from_millis(1));
        }
        // A third of the run at most, so most of the chain lands before its end.
        let delay = wall.mul_f64(0.3 * random.next());
        std::thread::sleep(delay);
        let _ = child.kill(); // SIGKILL
        let status = child.wait().expect("wait");
        history.push(format!("{delay:?} ({status:?})"));
        hits += usize::from(status.code().is_none());
        if !checkpoint.exists() {
            break; // finished before the kill: nothing left to interrupt
        }
    }
    let context = format!("{name} killed after {}", history.join(", "));
    let resumed = finished(run_config(config, &out, sets, &resume));
    assert!(resumed.status.success(), "{context}: {}", String::from_utf8_lossy(&resumed.stderr));
    assert!(!checkpoint.exists(), "{context}: the checkpoint outlived the finished file");
    assert_same_files(&reference, &out, &context);
    hits
}

/// [`kill_and_resume`] of another shipped config.
fn kill_and_resume_config(
    config: &str,
    dir: &Path,
    name: &str,
    sets: &[&str],
    kills: usize,
    random: &mut Random,
) -> usize {
    let interval = ["--checkpoint-interval", "10 s"];
    let reference = dir.join(format!("{name}-reference.h5"));
    let started = Instant::now();
    let out = finished(run_config(config, &reference, sets, &interval));
    assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
    let wall = started.elapsed();
    let mut killed_mid_run = 0;
    for k in 0..kills {
        let out = dir.join(format!("{name}-{k}.h5"));
        let checkpoint = dir.join(format!("{name}-{k}.h5.checkpoint"));
        let mut child = run_config(config, &out, sets, &interval).spawn().expect("spawn");
        let since = Instant::now();
        while !checkpoint.exists() && since.elapsed() < Duration::from_secs(60) {
            std::thread::sleep(Duration::from_millis(2));
        }
        // Anywhere in the run after its first checkpoint: writing samples,
        // flushing, mid-checkpoint (a .tmp half written), or finishing.
        let delay = wall.mul_f64(0.9 * random.next());
        std::thread::sleep(delay);
        let _ = child.kill(); // SIGKILL
        let status = child.wait().expect("wait");
        let resumed = finished(run_config(config, &out, sets, &[&interval[..], &["--resume"]].concat()));
        let context = format!("{name} kill {k} after {delay:?} (exit {status:?})");
        assert!(resumed.status.success(), "{context}: {}", String::from_utf8_lossy(&resumed.stderr));
        assert!(!checkpoint.exists(), "{context}: the checkpoint outlived the finished file");
        assert_same_files(&reference, &out, &context);
        killed_mid_run += usize::from(status.code().is_none());
    }
    killed_mid_run
}

/// 28 kills: explicit and implicit bonded, explicit and implicit unilateral with ROP, a
/// scheduled run with the autodriller on both schemes, and a run with `[torsion]` on both.
#[test]
fn kill_9_at_random_moments_then_resume_gives_the_uninterrupted_file_bit_for_bit() {
    if !have_h5py() {
        eprintln!("h5py not available; skipping the bit-for-bit comparison");
        return;
    }
    let seed = SystemTime::now().duration_since(SystemTime::UNIX_EPOCH).unwrap().as_nanos() as u64 | 1;
    eprintln!("kill moments seeded with {seed}");
    let mut random = Random(seed);
    let dir = tempfile::tempdir().unwrap();
    let unilateral_explicit: Vec<&str> = EXPLICIT.iter().chain(UNILATERAL_ROP).copied().collect();
    // A near-massless bit: quasi-static on the rock, stable at the implicit 1 ms step
    // (a 100 kg bit's unresolved impacts can gain energy there, README "Unresolved impacts").
    let unilateral_implicit: Vec<&str> =
        IMPLICIT.iter().chain(UNILATERAL_ROP).copied().chain(["bit.mass=1 g"]).collect();
    let mut mid_run = 0;
    mid_run += kill_and_resume(dir.path(), "explicit", EXPLICIT, 6, &mut random);
    mid_run += kill_and_resume(dir.path(), "implicit", IMPLICIT, 4, &mut random);
    mid_run += kill_and_resume(dir.path(), "unilateral-explicit", &unilateral_explicit, 6, &mut random);
    mid_run += kill_and_resume(dir.path(), "unilateral-implicit", &unilateral_implicit, 4, &mut random);
    // A schedule (an RPM change) and the autodriller's PI state, both schemes.
    let autodriller = "autodriller.toml";
    let implicit_autodriller = ["simulation.scheme=implicit", "simulation.time_step=1 ms", "bit.mass=1 g"];
    mid_run += kill_and_resume_config(autodriller, dir.path(), "autodriller-explicit", &[], 2, &mut random);
    mid_run +=
        kill_and_resume_config(autodriller, dir.path(), "autodriller-implicit", &implicit_autodriller, 2, &mut random);
    // The torsional field (issue 18): its angles, the PI integral and set angle.
    let torsion = ["simulation.duration=40 s"];
    mid_run +=
        kill_and_resume_config("torsion-vertical.toml", dir.path(), "torsion-explicit", &torsion, 2, &mut random);
    // The implicit field's φ, φ̇ and a, the set point and the PI offset.
    let implicit_torsion = [
        "simulation.duration=40 s",
        "simulation.scheme=implicit",
        "simulation.time_step=2 ms",
        "simulation.output_interval=2 ms",
    ];
    mid_run += kill_and_resume_config(
        "torsion-vertical.toml",
        dir.path(),
        "torsion-implicit",
        &implicit_torsion,
        2,
        &mut random,
    );
    // Most kills land mid-run (a kill after the end just finds a finished file).
    assert!(mid_run >= 14, "only {mid_run} of 28 kills hit a running process (seed {seed})");
    // Chains of kills at 2 ms samples and a flush a second of simulated time.
    let samples = ["simulation.output_interval=2 ms"];
    let chained = kill_repeatedly_and_resume(autodriller, dir.path(), "chain-explicit", &samples, 12, &mut random)
        + kill_repeatedly_and_resume(
            autodriller,
            dir.path(),
            "chain-implicit",
            &[&implicit_autodriller[..], &["simulation.output_interval=1 ms"]].concat(),
            12,
            &mut random,
        );
    assert!(chained >= 6, "only {chained} of 24 chained kills hit a running process (seed {seed})");
}

/// A finished run continued in place to a longer duration equals a run of
/// that duration from the start, dataset for dataset; with the longer run's
/// second half still ahead even its bounce and ROP statistics do.
#[test]
fn a_finished_run_continues_to_a_longer_duration_in_place() {
    if !have_h5py() {
        eprintln!("h5py not available; skipping");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let base: Vec<&str> = ["simulation.elements=300", "simulation.output_interval=4 ms"]
        .into_iter()
        .chain(UNILATERAL_ROP.iter().copied())
        .collect();
    let with = |duration: &'static str| -> Vec<&str> { base.iter().copied().chain([duration]).collect() };
    let long = dir.path().join("long.h5");
    let out = finished(run_command(&long, &with("simulation.duration=60 s"), &[]));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let continued = dir.path().join("continued.h5");
    let out = finished(run_command(&continued, &with("simulation.duration=25 s"), &[]));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = finished(run_command(&continued, &with("simulation.duration=60 s"), &["--resume"]));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_same_files(&long, &continued, "25 s continued to 60 s");
    // Shorter than what the file already holds: refused, the file untouched.
    let out = finished(run_command(&continued, &with("simulation.duration=10 s"), &["--resume"]));
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("longer duration only"));
    assert_same_files(&long, &continued, "after a refused continuation");
}

/// The steady-state amplitude of the WOB after `skip` s of `file`, fitted
/// over whole excitation periods (least squares of mean + sine + cosine).
fn first_harmonic(file: &Path, from: f64, to: f64, omega: f64) -> f64 {
    let reader = bitbounce_store::RunReader::open(file).unwrap();
    let (time, wob) = (reader.series_f64("/time").unwrap(), reader.series_f64("/forces/wob").unwrap());
    let mut normal = [[0.0f64; 3]; 3];
    let mut rhs = [0.0f64; 3];
    for (t, w) in time.iter().zip(&wob).filter(|(t, _)| **t >= from && **t < to) {
        let basis = [1.0, (omega * t).sin(), (omega * t).cos()];
        for i in 0..3 {
            rhs[i] += basis[i] * w;
            for j in 0..3 {
                normal[i][j] += basis[i] * basis[j];
            }
        }
    }
    // Cramer's rule on the 3×3 normal equations.
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let coefficient = |col: usize| {
        let mut m = normal;
        (0..3).for_each(|row| m[row][col] = rhs[row]);
        det(&m) / det(&normal)
    };
    coefficient(1).hypot(coefficient(2))
}

/// A run started from another run's settled end state has no second
/// start-up transient: its first excitation period already has the
/// analytic steady amplitude to 1e-4, where a run from rest is far off.
#[test]
fn a_run_from_a_settled_end_state_starts_in_its_steady_state() {
    let dir = tempfile::tempdir().unwrap();
    // Seed Table 1 in feet at 100 RPM, 1000 elements: the analytic WOB amplitude from `analytic --json`.
    let sets = ["bit.rpm=100", "simulation.duration=150 s"];
    let settled = dir.path().join("settled.h5");
    let out = finished(run_command(&settled, &sets, &[]));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let analytic = Command::new(bitbounce_path())
        .args(["analytic", "--json", "--rpm", "100"])
        .arg(super::config("seed-table1-feet.toml"))
        .output()
        .unwrap();
    assert!(analytic.status.success());
    let points: serde_json::Value = serde_json::from_slice(&analytic.stdout).unwrap();
    let expected = points[0]["wob_amplitude"].as_f64().expect("wob_amplitude in analytic --json");
    let omega = 3.0 * 100.0 * std::f64::consts::TAU / 60.0;
    let period = std::f64::consts::TAU / omega;

    let branch = dir.path().join("branch.h5");
    let out = finished(run_command(
        &branch,
        &["bit.rpm=100", "simulation.duration=2 s"],
        &["--initial-state", settled.to_str().unwrap()],
    ));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let reader = bitbounce_store::RunReader::open(&branch).unwrap();
    let t0 = reader.series_f64("/time").unwrap()[0];
    assert!((t0 - 150.0).abs() < 1e-2, "the branch continues the clock at 150 s, starts at {t0}");
    let first = first_harmonic(&branch, t0, t0 + period, omega);
    // 1e-4: the settled run is within 1e-6 of the analytic state (validate's tolerance at
    // 1000 elements is 1e-3, typical 1e-6), and a second start-up transient would be O(1).
    assert!((first / expected - 1.0).abs() < 1e-4, "first period {first} N vs analytic {expected} N");
    let fresh = dir.path().join("fresh.h5");
    let out = finished(run_command(&fresh, &["bit.rpm=100", "simulation.duration=2 s"], &[]));
    assert!(out.status.success());
    let from_rest = first_harmonic(&fresh, 0.0, period, omega);
    assert!(
        (from_rest / expected - 1.0).abs() > 1e-2,
        "from rest the first period is a transient ({from_rest} vs {expected})"
    );

    // A different string or mesh is refused with exit 2, naming the key.
    let other = dir.path().join("other.h5");
    let out = finished(run_command(
        &other,
        &["simulation.elements=999", "simulation.duration=1 s"],
        &["--initial-state", settled.to_str().unwrap()],
    ));
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("simulation.elements"), "{stderr}");
    assert!(!other.exists() && !dir.path().join("other.h5.partial").exists());
}

/// `--resume` without a checkpoint, or with a config that differs, is exit
/// 2 saying so; a stale `.partial` is never overwritten without it.
#[test]
fn resume_refuses_what_it_cannot_continue() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("o.h5");
    let sets = ["simulation.elements=300", "simulation.output_interval=4 ms", "simulation.duration=300 s"];
    let out = finished(run_command(&out_path, &sets, &["--resume"]));
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("nothing to resume: no checkpoint"));

    // Interrupted by SIGKILL after its first checkpoint.
    let mut child = run_command(&out_path, &sets, &["--checkpoint-interval", "5 s"]).spawn().unwrap();
    let checkpoint = dir.path().join("o.h5.checkpoint");
    let since = Instant::now();
    while !checkpoint.exists() && since.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(2));
    }
    let _ = child.kill();
    child.wait().unwrap();
    let partial = dir.path().join("o.h5.partial");
    let before = std::fs::read(&partial).unwrap();
    // Without --resume: refused, named, untouched.
    let out = finished(run_command(&out_path, &sets, &[]));
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("o.h5.partial exists") && stderr.contains("--resume"), "{stderr}");
    assert_eq!(std::fs::read(&partial).unwrap(), before, "the stale .partial was touched");
    // A different config: the differing key is named.
    let changed: Vec<&str> = sets.iter().copied().chain(["bit.rpm=90"]).collect();
    let out = finished(run_command(&out_path, &changed, &["--resume"]));
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("`bit.rpm`"), "{stderr}");
    let out = finished(run_command(&out_path, &sets, &["--resume"]));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// Ctrl-C closes the file as interrupted with its end state; `--resume`
/// continues it to the uninterrupted run's file, bit for bit.
#[test]
fn an_interrupted_run_resumes_to_the_uninterrupted_file() {
    if !have_h5py() {
        eprintln!("h5py not available; skipping");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let sets: Vec<&str> = EXPLICIT.iter().copied().chain(UNILATERAL_ROP.iter().copied()).collect();
    let reference = dir.path().join("reference.h5");
    let out = finished(run_command(&reference, &sets, &[]));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let interrupted = dir.path().join("interrupted.h5");
    let child = run_command(&interrupted, &sets, &[]).spawn().unwrap();
    let partial = dir.path().join("interrupted.h5.partial");
    let since = Instant::now();
    while !partial.exists() && since.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(2));
    }
    std::thread::sleep(Duration::from_millis(150));
    assert!(Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap().success());
    let stopped = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&stopped.stderr);
    assert_eq!(stopped.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("--resume"), "{stderr}");
    let reader = bitbounce_store::RunReader::open(&interrupted).unwrap();
    assert_eq!(reader.root_attribute("status").unwrap(), "interrupted");
    drop(reader);
    let out = finished(run_command(&interrupted, &sets, &["--resume"]));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_same_files(&reference, &interrupted, "interrupted by SIGINT, resumed");
}

/// `/energy/<name>` of a run file, every dataset of the budget.
fn energy_series(file: &Path) -> Vec<(String, Vec<f64>)> {
    let reader = bitbounce_store::RunReader::open(file).expect("a run file");
    bitbounce_integrator::EnergyBudget::NAMES
        .iter()
        .map(|name| (name.to_string(), reader.series_f64(&format!("/energy/{name}")).expect("an /energy dataset")))
        .collect()
}

/// Unilateral runs with `output.energy = true`, killed (SIGKILL) at random
/// moments after their first checkpoint and resumed: the budget's running
/// integrals, its initial energy and the accounts' own levels (the
/// sub-cycled bit's rock at its sub-levels; the implicit account's level
/// n−1 with the bit) come back from the checkpoint, so every `/energy`
/// dataset equals the uninterrupted run's bit for bit (and, with h5py, the
/// whole file). Three accounts: the explicit bit below the shock sub
/// (sub-cycled, drilling), the explicit bit lumped with the collar bottom
/// (sub-cycled with the end region), and the implicit bit in its system.
#[test]
fn kill_9_with_the_energy_budget_then_resume_gives_the_same_budget_bit_for_bit() {
    let seed = SystemTime::now().duration_since(SystemTime::UNIX_EPOCH).unwrap().as_nanos() as u64 | 1;
    eprintln!("kill moments seeded with {seed}");
    let mut random = Random(seed);
    let dir = tempfile::tempdir().unwrap();
    let energy = ["output.energy=true", "simulation.duration=60 s"];
    let shock_sub: Vec<&str> = EXPLICIT.iter().chain(UNILATERAL_ROP).chain(&energy).copied().collect();
    let lumped: Vec<&str> = EXPLICIT.iter().chain(&["bit.contact=unilateral"]).chain(&energy).copied().collect();
    let implicit: Vec<&str> = IMPLICIT
        .iter()
        .chain(&["bit.contact=unilateral", "bit.amplitude=1.5 in", "bit.mass=1 g"])
        .chain(&energy)
        .copied()
        .collect();
    let cases: [(&str, &str, &[&str]); 3] = [
        (FEET, "energy-shock-sub", &shock_sub),
        ("seed-table1-no-shock-sub.toml", "energy-lumped", &lumped),
        (FEET, "energy-implicit", &implicit),
    ];
    let interval = ["--checkpoint-interval", "10 s"];
    let mut mid_run = 0;
    for (config, name, sets) in cases {
        let reference = dir.path().join(format!("{name}-reference.h5"));
        let started = Instant::now();
        let out = finished(run_config(config, &reference, sets, &interval));
        assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
        let wall = started.elapsed();
        let expected = energy_series(&reference);
        assert!(expected.iter().any(|(name, v)| name == "contact" && v.iter().any(|&c| c != 0.0)), "{name}: contact");
        for k in 0..2 {
            let out = dir.path().join(format!("{name}-{k}.h5"));
            let checkpoint = dir.path().join(format!("{name}-{k}.h5.checkpoint"));
            let mut child = run_config(config, &out, sets, &interval).spawn().expect("spawn");
            let since = Instant::now();
            while !checkpoint.exists() && since.elapsed() < Duration::from_secs(60) {
                std::thread::sleep(Duration::from_millis(2));
            }
            let delay = wall.mul_f64(0.8 * random.next());
            std::thread::sleep(delay);
            let _ = child.kill(); // SIGKILL
            let status = child.wait().expect("wait");
            mid_run += usize::from(status.code().is_none());
            let resumed = finished(run_config(config, &out, sets, &[&interval[..], &["--resume"]].concat()));
            let context = format!("{name} kill {k} after {delay:?} (exit {status:?}, seed {seed})");
            assert!(resumed.status.success(), "{context}: {}", String::from_utf8_lossy(&resumed.stderr));
            for ((dataset, want), (_, got)) in expected.iter().zip(energy_series(&out)) {
                let same = want.len() == got.len() && want.iter().zip(&got).all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(same, "{context}: /energy/{dataset} differs from the uninterrupted run's");
            }
            if have_h5py() {
                assert_same_files(&reference, &out, &context);
            }
        }
    }
    assert!(mid_run >= 3, "only {mid_run} of 6 kills hit a running process (seed {seed})");
}

/// The RGD law on the implicit scheme (issue 19): a run of
/// configs/rgd-vertical.toml at its unstable 120 rpm continued in place
/// from 8 s to 20 s equals the 20 s run bit for bit in every dataset — the
/// series and the saved end state of the stepper (both fields, the bit's
/// history, the law's level n that the next step's split cutting force
/// needs). Left out: the recorder's torsional statistics, which a
/// continuation to a longer duration does not yet re-window to the longer
/// run's second half (`/restart/recorder.torsion…` and the summary's
/// torsional attributes differ on either scheme; a kill-and-resume to the
/// same duration carries them, the test above).
#[test]
fn an_implicit_rgd_run_continues_to_a_longer_duration_in_place() {
    let dir = tempfile::tempdir().unwrap();
    let base = ["simulation.scheme=implicit", "simulation.time_step=1 ms", "simulation.output_interval=5 ms"];
    let with = |duration: &'static str| -> Vec<&str> { base.iter().copied().chain([duration]).collect() };
    let long = dir.path().join("long.h5");
    let out = finished(run_config("rgd-vertical.toml", &long, &with("simulation.duration=20 s"), &[]));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let continued = dir.path().join("continued.h5");
    let out = finished(run_config("rgd-vertical.toml", &continued, &with("simulation.duration=8 s"), &[]));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = finished(run_config("rgd-vertical.toml", &continued, &with("simulation.duration=20 s"), &["--resume"]));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (a, b) =
        (bitbounce_store::RunReader::open(&long).unwrap(), bitbounce_store::RunReader::open(&continued).unwrap());
    let paths = a.dataset_paths().unwrap();
    assert_eq!(paths, b.dataset_paths().unwrap());
    let mut compared = 0;
    for path in paths.iter().filter(|p| !p.starts_with("/restart/recorder.torsion")) {
        let (Ok(x), Ok(y)) = (a.series_f64(path), b.series_f64(path)) else { continue };
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&x), bits(&y), "{path}");
        compared += 1;
    }
    assert!(paths.iter().any(|p| p.starts_with("/restart/stepper")) && compared > 20, "{compared} of {paths:?}");
}
