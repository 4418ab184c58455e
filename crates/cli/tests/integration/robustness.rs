//! Issue 12's defect table (rows 1 signals, 5, 8, 9, 10, 12, 14, 15 and
//! the "Also" paragraph): signals, full disks on stdout/stderr, memory,
//! interrupted sweeps and their resume, bounds and non-finite results.
//! Each test reproduced its defect before the fix.

use super::{bitbounce, config};
use bitbounce_store::RunReader;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn binary() -> PathBuf {
    assert_cmd::cargo::cargo_bin("bitbounce")
}

fn spawn(args: &[&str], dir: &Path) -> Child {
    Command::new(binary()).args(args).current_dir(dir).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap()
}

fn signal(child: &Child, name: &str) {
    let status = Command::new("kill").args([&format!("-{name}"), &child.id().to_string()]).status().unwrap();
    assert!(status.success());
}

fn wait_for(what: &str, limit: Duration, mut done: impl FnMut() -> bool) {
    let start = Instant::now();
    while !done() {
        assert!(start.elapsed() < limit, "{what} did not happen within {limit:?}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn finish(child: Child) -> (Option<i32>, String) {
    let output = child.wait_with_output().unwrap();
    (output.status.code(), String::from_utf8_lossy(&output.stderr).into_owned())
}

/// Row 1: SIGTERM and SIGHUP stop a run as Ctrl-C does (they lost every sample).
#[test]
fn term_and_hup_stop_a_run_like_ctrl_c() {
    for name in ["TERM", "HUP"] {
        let dir = tempfile::tempdir().unwrap();
        let feet = config("seed-table1-feet.toml");
        let args = ["run", "--quiet", "-o", "long.h5", feet.to_str().unwrap(), "--set", "simulation.duration=10 h"];
        let child = spawn(&args, dir.path());
        let partial = dir.path().join("long.h5.partial");
        wait_for("the .partial", Duration::from_secs(30), || partial.exists());
        std::thread::sleep(Duration::from_millis(700));
        signal(&child, name);
        let (code, stderr) = finish(child);
        assert_eq!(code, Some(1), "{name}: {stderr}");
        assert!(stderr.contains("interrupted at t ="), "{name}: {stderr}");
        let file = RunReader::open(&dir.path().join("long.h5")).unwrap();
        assert_eq!(file.root_attribute("status").unwrap(), "interrupted");
        let wob = file.series_f64("/forces/wob").unwrap();
        assert!(wob.len() > 100 && wob.iter().all(|w| w.is_finite()), "{name}: {} samples", wob.len());
    }
}

/// "Also": modes, analytic, validate and sweep died on the default action;
/// each now stops with exit 1, a message, and no output file (or, for a
/// signal after it was written, the complete file and a message saying so).
#[test]
fn every_long_command_stops_cleanly_on_a_signal() {
    let seed = config("seed-table1.toml");
    let seed = seed.to_str().unwrap();
    let commands: [(&str, Vec<&str>); 4] = [
        ("modes", vec!["modes", seed, "--set", "simulation.elements=2000000", "-n", "3", "-o", "out.h5"]),
        ("analytic", vec!["analytic", seed, "--rpm", "1:10000:0.01", "-o", "out.h5"]),
        ("validate", vec!["validate", "--quick", "--report", "out.md"]),
        ("sweep", vec!["sweep", seed, "--vary", "bit.rpm=60:200:1", "--quiet", "-o", "out.h5"]),
    ];
    for (name, args) in commands {
        for sig in ["INT", "TERM", "HUP"] {
            let dir = tempfile::tempdir().unwrap();
            let child = spawn(&args, dir.path());
            std::thread::sleep(Duration::from_millis(600));
            signal(&child, sig);
            let (code, stderr) = finish(child);
            assert_eq!(code, Some(1), "{name} {sig}: {stderr}");
            assert!(stderr.contains("interrupted by a signal"), "{name} {sig}: {stderr}");
            let left: Vec<String> = std::fs::read_dir(dir.path())
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .filter(|n| !n.ends_with(".journal"))
                .collect();
            // Either nothing, or (a signal while the table was printed) the
            // whole file, said so; never a .partial.
            let complete = left == ["out.h5"] && stderr.contains("the output file was complete before it");
            assert!(left.is_empty() || complete, "{name} {sig} left {left:?}: {stderr}");
            if complete {
                assert!(bitbounce_store::RunReader::open(&dir.path().join("out.h5")).is_ok());
            }
        }
    }
}

fn sweep_args<'a>(seed: &'a str, out: &'a str) -> Vec<&'a str> {
    // 12 cases of about 0.1 s each on one thread: a signal lands mid-sweep.
    vec!["sweep", seed, "--vary", "bit.rpm=60:170:10", "--analytic", "--threads", "1", "--quiet", "-o", out]
}

fn journal_rows(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    text.lines().skip_while(|l| *l != "rows").skip(1).count()
}

/// Every dataset and attribute of two HDF5 files, bit for bit (h5py).
fn assert_same_files(a: &Path, b: &Path) {
    let script = r#"
import sys, h5py, numpy as np
def items(path):
    out = {}
    with h5py.File(path, "r") as f:
        def attrs(name, obj):
            for k, v in obj.attrs.items():
                out[("attr", name, k)] = v if isinstance(v, (str, bytes)) else np.asarray(v).tobytes()
        attrs("/", f)
        def visit(name, obj):
            attrs(name, obj)
            if isinstance(obj, h5py.Dataset):
                out[("data", name)] = (obj.dtype.str, obj.shape, obj[()].tobytes())
        f.visititems(visit)
    return out
a, b = items(sys.argv[1]), items(sys.argv[2])
assert a.keys() == b.keys(), sorted(set(a) ^ set(b))
bad = [k for k in a if a[k] != b[k]]
assert not bad, bad
print(len(a))
"#;
    let out = Command::new("python3").arg("-c").arg(script).arg(a).arg(b).output().unwrap();
    assert!(out.status.success(), "{a:?} and {b:?} differ: {}", String::from_utf8_lossy(&out.stderr));
    let compared: usize = String::from_utf8_lossy(&out.stdout).trim().parse().unwrap();
    assert!(compared > 40, "only {compared} items compared");
}

/// "Also": an interrupted sweep keeps its finished cases (SIGTERM or
/// SIGKILL), `--resume` runs only the rest, and the table equals an
/// uninterrupted sweep's bit for bit in every dataset and attribute.
#[test]
fn an_interrupted_sweep_resumes_to_the_same_file() {
    let dir = tempfile::tempdir().unwrap();
    let seed = config("seed-table1.toml");
    let seed = seed.to_str().unwrap();
    bitbounce().current_dir(dir.path()).args(sweep_args(seed, "whole.h5")).assert().success();
    for sig in ["TERM", "KILL"] {
        let out = format!("resumed-{sig}.h5");
        let journal = dir.path().join(format!("{out}.journal"));
        let child = spawn(&sweep_args(seed, &out), dir.path());
        wait_for("two finished cases", Duration::from_secs(60), || journal_rows(&journal) >= 2);
        signal(&child, sig);
        let (code, stderr) = finish(child);
        let kept = journal_rows(&journal);
        assert!((2..12).contains(&kept), "{sig}: {kept} cases in the journal");
        assert!(!dir.path().join(&out).exists(), "{sig}: a table was written");
        if sig == "TERM" {
            assert_eq!(code, Some(1), "{stderr}");
            assert!(stderr.contains("--resume") && stderr.contains("of 12 cases finished"), "{stderr}");
        }
        // Without --resume the journal is not silently replaced.
        let again = bitbounce().current_dir(dir.path()).args(sweep_args(seed, &out)).assert().code(2);
        let message = String::from_utf8_lossy(&again.get_output().stderr).into_owned();
        assert!(message.contains("--resume") && message.contains(".journal"), "{message}");
        // Another sweep cannot resume it.
        let other: Vec<&str> = sweep_args(seed, &out)
            .into_iter()
            .map(|a| if a == "bit.rpm=60:170:10" { "bit.rpm=61:171:10" } else { a })
            .collect();
        let refused = bitbounce().current_dir(dir.path()).args(&other).arg("--resume").assert().code(2);
        let message = String::from_utf8_lossy(&refused.get_output().stderr).into_owned();
        assert!(message.contains("--vary differs"), "{message}");
        bitbounce().current_dir(dir.path()).args(sweep_args(seed, &out)).arg("--resume").assert().success();
        assert!(!journal.exists(), "the journal outlived the finished sweep");
        assert_same_files(&dir.path().join("whole.h5"), &dir.path().join(&out));
    }
    let none = bitbounce().current_dir(dir.path()).args(sweep_args(seed, "none.h5")).arg("--resume").assert().code(2);
    assert!(String::from_utf8_lossy(&none.get_output().stderr).contains("no journal"));
}

/// Row 5: stdout or stderr on /dev/full panicked (exit 101) in all 10
/// subcommands; now stdout lost is exit 1 with a message, and a full
/// stderr never panics.
#[test]
fn a_full_stdout_or_stderr_never_panics() {
    let dir = tempfile::tempdir().unwrap();
    let seed = config("seed-table1.toml");
    let seed = seed.to_str().unwrap();
    let run_file = dir.path().join("r.h5");
    bitbounce()
        .args(["run", seed, "--quiet", "--set", "simulation.duration=1 s", "-o"])
        .arg(&run_file)
        .assert()
        .success();
    let run_file = run_file.to_str().unwrap().to_string();
    let commands: Vec<Vec<&str>> = vec![
        vec!["run", seed, "--set", "simulation.duration=0.2 s", "-o", "run.h5"],
        vec!["check", seed],
        vec!["analytic", seed, "--rpm", "100:120:10"],
        vec!["modes", seed],
        vec!["sweep", seed, "--vary", "bit.rpm=100,110", "--set", "simulation.duration=1 s", "-o", "sweep.h5"],
        vec!["torque-drag", seed],
        vec!["validate", "--help"],
        vec!["plot", &run_file, "-o", "plot.png"],
        vec!["--help"],
        vec!["--version"],
    ];
    let full = || std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    for args in &commands {
        for f in ["run.h5", "sweep.h5", "plot.png"] {
            let _ = std::fs::remove_file(dir.path().join(f));
        }
        let out = Command::new(binary()).args(args).current_dir(dir.path()).stdout(full()).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?} stdout full: {stderr}");
        assert!(stderr.contains("cannot write to standard output"), "{args:?}: {stderr}");
        let out = Command::new(binary())
            .args(args)
            .current_dir(dir.path())
            .stdout(Stdio::null())
            .stderr(full())
            .output()
            .unwrap();
        let code = out.status.code();
        assert!(code == Some(0) || code == Some(1) || code == Some(2), "{args:?} stderr full: {code:?}");
        assert_ne!(code, Some(101), "{args:?} panicked");
    }
}

/// Row 8: sweep and modes allocated 24 GB / aborted where run and check
/// refused; now every command refuses with exit 2 before allocating.
/// (Also the parser fuzz's finding: 1.9e8 elements fit in memory but took
/// 20 s to mesh for `check`.)
#[test]
fn the_memory_guard_holds_in_every_command() {
    let seed = config("seed-table1.toml");
    let seed = seed.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    for args in [
        vec!["sweep", seed, "--vary", "simulation.elements=1000,1000000000", "-o", "s.h5"],
        vec!["modes", seed, "--set", "simulation.elements=1000000000"],
        vec!["check", seed, "--set", "simulation.elements=185602721"],
        vec!["run", seed, "--set", "simulation.elements=185602721", "-o", "r.h5"],
    ] {
        let start = Instant::now();
        let out = bitbounce().current_dir(dir.path()).args(&args).assert().code(2);
        let stderr = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
        assert!(stderr.contains("simulation.elements") && stderr.contains("GiB"), "{args:?}: {stderr}");
        // Refused before meshing: well under the seconds a 1e8 mesh takes.
        assert!(start.elapsed() < Duration::from_secs(5), "{args:?} took {:?}", start.elapsed());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "{args:?} wrote a file");
    }
}

fn peak_rss_kib(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    status
        .lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(0)
}

/// Row 9: the documented maximum, 10⁶ cases, took 10.5 GB in its first
/// minute (every case's mesh and plan held at once); the cases are now made
/// one at a time. Bound: the result table, ~250 B a case (250 MB at 10⁶),
/// plus the checking pass's 32 B a case; 300 MB is far below the old growth
/// (about 1.7 GB after 10 s) and above the table. A smaller sweep is also
/// followed into its running phase, where memory must stay flat.
#[test]
fn a_million_case_sweep_does_not_grow_with_its_cases() {
    let dir = tempfile::tempdir().unwrap();
    let seed = config("seed-table1.toml");
    let seed = seed.to_str().unwrap();
    let million = spawn(
        &["sweep", seed, "--vary", "bit.rpm=1:1000:1", "--vary", "bit.lobes=1:1000:1", "--quiet", "-o", "m.h5"],
        dir.path(),
    );
    std::thread::sleep(Duration::from_secs(8));
    let peak = peak_rss_kib(million.id());
    signal(&million, "TERM");
    let (code, stderr) = finish(million);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(peak > 0 && peak < 300 * 1024, "peak RSS {peak} kB after 8 s");

    let running = spawn(
        &["sweep", seed, "--vary", "bit.rpm=1:20000:1", "--max-duration", "0.05 s", "--quiet", "-o", "r.h5"],
        dir.path(),
    );
    let journal = dir.path().join("r.h5.journal");
    wait_for("the first cases", Duration::from_secs(60), || journal_rows(&journal) >= 100);
    let early = peak_rss_kib(running.id());
    let rows = journal_rows(&journal);
    wait_for("1000 more cases", Duration::from_secs(60), || journal_rows(&journal) >= rows + 1000);
    let late = peak_rss_kib(running.id());
    signal(&running, "TERM");
    let (code, stderr) = finish(running);
    assert_eq!(code, Some(1), "{stderr}");
    // 1000 cases of a 1000-element mesh held would be ~100 MB; a few MB of
    // allocator noise is allowed.
    assert!(late < early + 8 * 1024, "peak RSS grew from {early} kB to {late} kB over 1000 cases");
}

/// Row 10: `--threads 100000` did not finish in 288 s; threads are capped
/// to the cases and cores, and the sweep says so.
#[test]
fn threads_are_capped_to_cases_and_cores() {
    let dir = tempfile::tempdir().unwrap();
    let seed = config("seed-table1.toml");
    let start = Instant::now();
    let out = bitbounce()
        .current_dir(dir.path())
        .arg("sweep")
        .arg(&seed)
        .args(["--vary", "bit.rpm=100,110", "--set", "simulation.duration=2 s", "--threads", "100000", "--quiet"])
        .args(["-o", "t.h5"])
        .assert()
        .success();
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
    assert!(stderr.contains("worker threads instead of 100000") && stderr.contains("2 cases"), "{stderr}");
    assert!(start.elapsed() < Duration::from_secs(60));
    bitbounce()
        .current_dir(dir.path())
        .arg("sweep")
        .arg(&seed)
        .args(["--vary", "bit.rpm=1,2", "--threads", "0", "-o", "z.h5"])
        .assert()
        .code(2);
}

/// Row 14: a key varied twice and `validate --report .` computed
/// everything, then failed with an internal error: refused first.
#[test]
fn arguments_are_checked_before_computing() {
    let dir = tempfile::tempdir().unwrap();
    let seed = config("seed-table1.toml");
    let start = Instant::now();
    let out = bitbounce()
        .current_dir(dir.path())
        .arg("sweep")
        .arg(&seed)
        .args(["--vary", "bit.rpm=100,110", "--vary", "bit.rpm=120,130", "-o", "d.h5"])
        .assert()
        .code(2);
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
    assert!(stderr.contains("--vary bit.rpm is given twice"), "{stderr}");
    let out = bitbounce().current_dir(dir.path()).args(["validate", "--report", "."]).assert().code(2);
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
    assert!(stderr.contains("--report .") && stderr.contains("directory"), "{stderr}");
    let out = bitbounce()
        .current_dir(dir.path())
        .arg("sweep")
        .arg(&seed)
        .args(["--vary", "bit.rpm=1,2", "-o", "."])
        .assert()
        .code(2);
    assert!(String::from_utf8_lossy(&out.get_output().stderr).contains("directory"));
    assert!(start.elapsed() < Duration::from_secs(5), "computed before refusing: {:?}", start.elapsed());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

/// Row 12: an overflowing ROP law gave an all-inf drilled depth with status
/// complete, exit 0; torque-drag with friction 1e300 printed and wrote NaN.
#[test]
fn non_finite_results_fail_naming_the_cause() {
    let dir = tempfile::tempdir().unwrap();
    let feet = config("seed-table1-feet.toml");
    let rop = ["--set", "rop.law=bingham", "--set", "rop.bit_diameter=0.2 m", "--set", "rop.rpm_exponent=0"];
    // Refused up front: the law's ROP at WOB0 is infinite.
    let out = bitbounce()
        .current_dir(dir.path())
        .arg("run")
        .arg(&feet)
        .args(rop)
        .args(["--set", "rop.coefficient=1e300", "--set", "rop.wob_exponent=10", "-o", "a.h5"])
        .assert()
        .code(2);
    assert!(String::from_utf8_lossy(&out.get_output().stderr).contains("rop.coefficient"));
    // Finite at WOB0 (0.3 m/s), infinite once the WOB swings 20 % above it:
    // the run stops there, naming the series and the law.
    let out = bitbounce()
        .current_dir(dir.path())
        .arg("run")
        .arg(&feet)
        .args(rop)
        .args(["--set", "rop.coefficient=1e-306", "--set", "rop.wob_exponent=52", "--set", "simulation.duration=5 s"])
        .args(["--quiet", "-o", "b.h5"])
        .assert()
        .code(1);
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
    assert!(stderr.contains("/bit/drilled_depth became inf") && stderr.contains("[rop]"), "{stderr}");
    let file = RunReader::open(&dir.path().join("b.h5")).unwrap();
    assert_eq!(file.root_attribute("status").unwrap(), "interrupted");
    assert!(file.series_f64("/bit/drilled_depth").unwrap().iter().all(|d| d.is_finite()));
    let j = config("j-well.toml");
    let out = bitbounce()
        .arg("torque-drag")
        .arg(&j)
        .args(["--set", "well.friction=1e300", "-o"])
        .arg(dir.path().join("t.h5"))
        .assert()
        .code(2);
    assert!(String::from_utf8_lossy(&out.get_output().stderr).contains("well.friction"));
    assert!(!dir.path().join("t.h5").exists());
}

/// Row 15: a survey from /dev/zero was read without limit; a UTF-8 BOM was
/// "names no unit"; bit.amplitude = 1e300 m gave a summary of ±inf; a
/// duration shorter than one step ran 1 step "complete"; plot on a file
/// locked by a writer said "not an HDF5 file".
#[test]
fn odd_inputs_of_row_15() {
    let dir = tempfile::tempdir().unwrap();
    let j = config("j-well.toml");
    let start = Instant::now();
    let out = bitbounce().arg("check").arg(&j).args(["--set", "well.survey=/dev/zero"]).assert().code(2);
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
    assert!(stderr.contains("well.survey") && stderr.contains("larger than"), "{stderr}");
    assert!(start.elapsed() < Duration::from_secs(5));

    // The same survey with a byte-order mark gives the same torque & drag.
    let csv = std::fs::read(config("j-well-survey.csv")).unwrap();
    let bom = dir.path().join("bom.csv");
    std::fs::write(&bom, [&b"\xef\xbb\xbf"[..], &csv].concat()).unwrap();
    let plain = bitbounce().arg("torque-drag").arg(&j).arg("--json").assert().success();
    let with_bom = bitbounce()
        .arg("torque-drag")
        .arg(&j)
        .arg("--json")
        .args(["--set", &format!("well.survey={}", bom.display())])
        .assert()
        .success();
    let hook = |o: &assert_cmd::assert::Assert| {
        let v: serde_json::Value = serde_json::from_slice(&o.get_output().stdout).unwrap();
        v["hook_load"].clone()
    };
    assert_eq!(hook(&plain), hook(&with_bom));

    let seed = config("seed-table1.toml");
    for (set, key) in
        [("bit.amplitude=1e300 m", "bit.amplitude"), ("simulation.duration=1e-9 s", "simulation.duration")]
    {
        let out = bitbounce()
            .current_dir(dir.path())
            .arg("run")
            .arg(&seed)
            .args(["--set", set, "-o", "x.h5"])
            .assert()
            .code(2);
        let stderr = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
        assert!(stderr.contains(key), "{set}: {stderr}");
        assert!(!dir.path().join("x.h5").exists() && !dir.path().join("x.h5.partial").exists());
    }

    // A file another process holds open for writing (h5py "r+").
    let run = dir.path().join("r.h5");
    bitbounce()
        .arg("run")
        .arg(&seed)
        .args(["--quiet", "--set", "simulation.duration=1 s", "-o"])
        .arg(&run)
        .assert()
        .success();
    let script =
        "import h5py, sys, time\nf = h5py.File(sys.argv[1], 'r+')\nprint('open', flush=True)\ntime.sleep(30)\n";
    let mut holder = Command::new("python3").arg("-c").arg(script).arg(&run).stdout(Stdio::piped()).spawn().unwrap();
    let mut line = String::new();
    std::io::BufRead::read_line(&mut std::io::BufReader::new(holder.stdout.take().unwrap()), &mut line).unwrap();
    assert_eq!(line.trim(), "open");
    let out = bitbounce().arg("plot").arg(&run).arg("-o").arg(dir.path().join("f.png")).assert().code(2);
    holder.kill().unwrap();
    let _ = holder.wait();
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
    assert!(stderr.contains("is locked by another process") && !stderr.contains("not an HDF5 file"), "{stderr}");
}
