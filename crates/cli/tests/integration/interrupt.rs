//! Ctrl-C (SIGINT) stops a run cleanly with a readable file marked interrupted.

use bitbounce_store::RunReader;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[test]
fn ctrl_c_leaves_a_readable_file_marked_interrupted() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("long.h5");
    let partial = dir.path().join("long.h5.partial");
    let child = Command::new(assert_cmd::cargo::cargo_bin("bitbounce"))
        .args(["run", "--quiet", "-o"])
        .arg(&out)
        .arg(super::config("seed-table1-feet.toml"))
        .args(["--set", "simulation.duration=10 h"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the run has started writing, then a little longer.
    let start = Instant::now();
    while !partial.exists() && start.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(partial.exists(), "the run never created its .partial file");
    std::thread::sleep(Duration::from_millis(700));
    let status = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("interrupted at t ="), "{stderr}");
    assert!(!partial.exists());
    let file = RunReader::open(&out).unwrap();
    assert_eq!(file.root_attribute("status").unwrap(), "interrupted");
    let time = file.series_f64("/time").unwrap();
    let wob = file.series_f64("/forces/wob").unwrap();
    assert!(!time.is_empty() && time.len() == wob.len(), "{} times, {} wob", time.len(), wob.len());
    assert!(wob.iter().all(|w| w.is_finite()));
}
