//! How output files are created, replaced and finished (issue 12's defect
//! table, rows 2–4, 6 and 7): a live run's `.partial` is never taken over
//! or deleted, links and special files are refused, inputs and existing
//! outputs are not overwritten without `--overwrite`, the output path is
//! checked before computing, and a full disk is exit 1 with the checkpoint
//! intact and `--resume` completing once there is space.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bitbounce() -> Command {
    let mut cmd = Command::new(assert_cmd::cargo::cargo_bin("bitbounce"));
    cmd.stdout(Stdio::null()).stderr(Stdio::piped());
    cmd
}

fn output(mut cmd: Command) -> (Option<i32>, String) {
    let Output { status, stderr, .. } = cmd.output().expect("bitbounce runs");
    (status.code(), String::from_utf8_lossy(&stderr).into_owned())
}

fn feet() -> PathBuf {
    super::config("seed-table1-feet.toml")
}

/// `run feet.toml -o OUT --quiet` with a short, small run and `extra`.
fn run(out: &Path, duration: &str, extra: &[&str]) -> Command {
    let mut cmd = bitbounce();
    cmd.args(["run", "--quiet", "-o"]).arg(out).arg(feet());
    cmd.args(["--set", "simulation.elements=300", "--set", "simulation.output_interval=4 ms"]);
    cmd.args(["--set", &format!("simulation.duration={duration}")]).args(extra);
    cmd
}

/// Row 2: a second run on the same output while the first is writing it
/// exits 2 and leaves the first run's `.partial` alone; the first finishes.
#[test]
fn a_second_run_never_takes_over_a_live_partial() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.h5");
    let partial = dir.path().join("o.h5.partial");
    let first = run(&out, "1500 s", &[]).spawn().unwrap();
    let since = Instant::now();
    while !partial.exists() && since.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(5));
    }
    let (code, stderr) = output(run(&out, "10 s", &[]));
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("o.h5.partial"), "{stderr}");
    // Nor with --resume or --overwrite: it is in use.
    let (code, stderr) = output(run(&out, "1500 s", &["--overwrite"]));
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("running bitbounce"), "{stderr}");
    assert!(partial.exists(), "the live .partial was deleted");
    let done = first.wait_with_output().unwrap();
    assert!(done.status.success(), "the first run failed: {}", String::from_utf8_lossy(&done.stderr));
    assert!(out.exists() && !partial.exists());
}

/// Row 3: a `.partial` or output that is a symbolic link is not followed,
/// and a device node is not replaced.
#[test]
fn links_and_device_nodes_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let victim = dir.path().join("victim.txt");
    std::fs::write(&victim, "precious").unwrap();
    let out = dir.path().join("o.h5");
    std::os::unix::fs::symlink(&victim, dir.path().join("o.h5.partial")).unwrap();
    let (code, stderr) = output(run(&out, "1 s", &[]));
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("not a regular file"), "{stderr}");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    assert!(std::fs::symlink_metadata(dir.path().join("o.h5.partial")).unwrap().file_type().is_symlink());

    let link = dir.path().join("link.h5");
    std::os::unix::fs::symlink(&victim, &link).unwrap();
    let (code, stderr) = output(run(&link, "1 s", &["--overwrite"]));
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("symbolic link"), "{stderr}");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");

    for command in [&["torque-drag"][..], &["modes"], &["analytic", "--rpm", "100"]] {
        let mut cmd = bitbounce();
        cmd.args(command).arg(feet()).args(["-o", "/dev/null", "--overwrite"]);
        let (code, stderr) = output(cmd);
        assert_eq!(code, Some(2), "{command:?}: {stderr}");
        assert!(stderr.contains("not a regular file"), "{command:?}: {stderr}");
    }
    let (code, stderr) = output(run(Path::new("/dev/null"), "1 s", &["--overwrite"]));
    assert_eq!(code, Some(2), "{stderr}");
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device(), "/dev/null was replaced");
}

/// Row 4: the config is never the output; an existing output is replaced
/// only with `--overwrite` (even a read-only one then).
#[test]
fn inputs_and_existing_outputs_are_not_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("c.toml");
    std::fs::copy(feet(), &config).unwrap();
    let text = std::fs::read(&config).unwrap();
    let mut cmd = bitbounce();
    cmd.args(["run", "--quiet", "--overwrite"]).arg(&config).arg("-o").arg(&config);
    let (code, stderr) = output(cmd);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("is the input"), "{stderr}");
    assert_eq!(std::fs::read(&config).unwrap(), text);

    let out = dir.path().join("o.h5");
    std::fs::write(&out, "an earlier result").unwrap();
    let (code, stderr) = output(run(&out, "1 s", &[]));
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("exists") && stderr.contains("--overwrite"), "{stderr}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "an earlier result");
    for (command, file) in
        [(&["analytic", "--rpm", "100"][..], "a.h5"), (&["modes"], "m.h5"), (&["torque-drag"], "t.h5")]
    {
        let path = dir.path().join(file);
        std::fs::write(&path, "keep").unwrap();
        let mut cmd = bitbounce();
        cmd.args(command).arg(feet()).arg("-o").arg(&path);
        let (code, stderr) = output(cmd);
        assert_eq!(code, Some(2), "{command:?}: {stderr}");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "keep");
    }

    let mut permissions = std::fs::metadata(&out).unwrap().permissions();
    std::os::unix::fs::PermissionsExt::set_mode(&mut permissions, 0o444);
    std::fs::set_permissions(&out, permissions).unwrap();
    let (code, stderr) = output(run(&out, "1 s", &["--overwrite"]));
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(bitbounce_store::RunReader::open(&out).unwrap().root_attribute("status").unwrap(), "complete");
}

/// Row 6: an output that is a directory is refused before computing, by
/// every command, and nothing (no `someDir.partial`, no `..partial`) is left.
#[test]
fn the_output_path_is_checked_before_computing() {
    let dir = tempfile::tempdir().unwrap();
    let some_dir = dir.path().join("someDir");
    std::fs::create_dir(&some_dir).unwrap();
    let started = Instant::now();
    // A run that would take minutes if it were computed first.
    let (code, stderr) = output(run(&some_dir, "100000 s", &[]));
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("directory"), "{stderr}");
    assert!(started.elapsed() < Duration::from_secs(10), "computed before checking: {:?}", started.elapsed());
    assert!(!dir.path().join("someDir.partial").exists());
    let commands: [&[&str]; 4] =
        [&["analytic", "--rpm", "100"], &["modes"], &["torque-drag"], &["sweep", "--vary", "bit.rpm=100,110"]];
    for command in commands {
        let mut cmd = bitbounce();
        cmd.current_dir(dir.path()).args(command).arg(feet()).args(["-o", "."]);
        let (code, stderr) = output(cmd);
        assert_eq!(code, Some(2), "{command:?}: {stderr}");
        assert!(!dir.path().join("..partial").exists() && !dir.path().join(".partial").exists(), "{command:?}");
    }
    let mut cmd = bitbounce();
    cmd.args(["validate", "--quick", "--report"]).arg(&some_dir);
    let (code, stderr) = output(cmd);
    assert_eq!(code, Some(2), "{stderr}");
    let mut cmd = bitbounce();
    cmd.args(["run", "--quiet"]).arg(feet()).arg("-o").arg(dir.path().join("missing/o.h5"));
    let (code, stderr) = output(cmd);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("does not exist"), "{stderr}");
}

/// A 2 MB tmpfs mounted for the test, unmounted when dropped.
struct SmallDisk {
    dir: tempfile::TempDir,
}

impl SmallDisk {
    fn mount() -> Result<Self, String> {
        let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
        let status = Command::new("mount")
            .args(["-t", "tmpfs", "-o", "size=2m", "tmpfs"])
            .arg(dir.path())
            .stderr(Stdio::piped())
            .output()
            .map_err(|e| format!("cannot run mount: {e}"))?;
        if !status.status.success() {
            return Err(format!("mount -t tmpfs failed: {}", String::from_utf8_lossy(&status.stderr).trim()));
        }
        Ok(SmallDisk { dir })
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }

    fn grow(&self) {
        let status = Command::new("mount").args(["-o", "remount,size=256m"]).arg(self.path()).status().unwrap();
        assert!(status.success(), "remount failed");
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(self.dir.path()).status();
    }
}

/// Row 7 and crash safety: a run that fills a 2 MB disk exits 1 saying so,
/// its checkpoint intact and its `.partial` readable; once there is space
/// `--resume` completes it to the uninterrupted run's file. The table
/// commands exit 1 (an I/O failure) and leave no unreadable `.partial`.
#[test]
fn a_full_disk_is_exit_1_and_resume_completes_once_space_is_freed() {
    let disk = match SmallDisk::mount() {
        Ok(disk) => disk,
        Err(reason) => {
            eprintln!("skipped: no small disk to fill ({reason}; the test needs root to mount a tmpfs)");
            return;
        }
    };
    let out = disk.path().join("o.h5");
    // About 6 MB of samples compressed: three times the disk.
    let args = ["--checkpoint-interval", "20 s"];
    let (code, stderr) = output(run(&out, "500 s", &args));
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("No space left on device") || stderr.contains("space"), "{stderr}");
    assert!(stderr.contains("--resume"), "{stderr}");
    let checkpoint = disk.path().join("o.h5.checkpoint");
    let saved = bitbounce_store::read_state(&checkpoint).expect("the checkpoint is intact and readable");
    assert!(saved.u64("step").unwrap() > 0);
    assert!(!out.exists(), "a closed-looking o.h5 after a failed run");
    // The .partial kept for --resume is a readable file (the samples of its whole chunks).
    let partial = bitbounce_store::RunReader::open(&disk.path().join("o.h5.partial")).expect("a readable .partial");
    assert_eq!(partial.root_attribute("status").unwrap(), "running");
    assert!(!partial.series_f64("/time").unwrap().is_empty());
    drop(partial);

    disk.grow();
    let (code, stderr) = output(run(&out, "500 s", &[&args[..], &["--resume"]].concat()));
    assert_eq!(code, Some(0), "{stderr}");
    let scratch = tempfile::tempdir().unwrap();
    let reference = scratch.path().join("reference.h5");
    let (code, stderr) = output(run(&reference, "500 s", &args));
    assert_eq!(code, Some(0), "{stderr}");
    let have_h5py =
        Command::new("python3").args(["-c", "import h5py"]).output().map(|o| o.status.success()).unwrap_or(false);
    if have_h5py {
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../validation/compare.py");
        let same = Command::new("python3").arg(script).arg(&reference).arg(&out).output().unwrap();
        assert!(same.status.success(), "{}", String::from_utf8_lossy(&same.stdout));
    }

    // The table commands on a full disk: exit 1, nothing half written.
    let filler = disk.path().join("filler");
    let _ = std::fs::write(&filler, vec![0u8; 255 << 20]);
    for (command, file) in [(&["analytic", "--rpm", "1:200:0.01"][..], "a.h5"), (&["torque-drag"], "t.h5")] {
        let path = disk.path().join(file);
        let mut cmd = bitbounce();
        cmd.args(command).arg(feet()).arg("-o").arg(&path).stdout(Stdio::null());
        let (code, stderr) = output(cmd);
        assert_eq!(code, Some(1), "{command:?}: {stderr}");
        assert!(!path.exists() && !disk.path().join(format!("{file}.partial")).exists(), "{command:?}");
    }
}
