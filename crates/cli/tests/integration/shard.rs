//! Sweeps past one machine (issue 16): `sweep --shard`, `merge` against the
//! same sweep run unsharded (bit for bit, attributes too), `merge --missing`,
//! `sweep --slurm` without Slurm, and bad input. The real Slurm run is
//! validation/slurm/sweep_test.sh (in `make test`).

use super::{bitbounce, config};
use bitbounce_store::RunReader;
use std::path::{Path, PathBuf};

/// A 2 × 3 sweep whose cases differ in contact: shards holding only bonded
/// cases must still write the onset ratio the unilateral ones make the
/// whole sweep carry, and only shard 0 the whole-sweep onset grid.
const SWEEP: &[&str] = &[
    "--vary",
    "bit.contact=bonded,unilateral",
    "--vary",
    "bit.rpm=80,110,140",
    "--set",
    "bit.rock_stiffness=1e10 N/m",
    "--set",
    "bit.mass=100 kg",
    "--set",
    "simulation.elements=100",
    "--max-duration",
    "2 s",
];

fn sweep_cmd(out: &Path, extra: &[&str]) -> assert_cmd::Command {
    let mut cmd = bitbounce();
    cmd.args(["sweep", "--quiet", "-o"]).arg(out).arg(config("seed-table1-feet.toml")).args(SWEEP).args(extra);
    cmd
}

/// Shards K of `count`, on 1 and 2 threads by turns (the thread count is
/// not part of a sweep).
fn shards(dir: &Path, count: usize, extra: &[&str]) -> Vec<PathBuf> {
    (0..count)
        .map(|k| {
            let out = dir.join(format!("shard-{k}.h5"));
            let threads = if k % 2 == 0 { "1" } else { "2" };
            let shard = ["--shard", &format!("{k}/{count}"), "--threads", threads];
            sweep_cmd(&out, &[&shard[..], extra].concat()).assert().success();
            out
        })
        .collect()
}

fn stderr_of(assert: &assert_cmd::assert::Assert) -> String {
    String::from_utf8_lossy(&assert.get_output().stderr).into_owned()
}

/// Every attribute of one object, as text (f64 bits compared through Debug),
/// but `/sweep`'s `threads`: the threads a file was computed with are recorded
/// and may differ, its results may not.
fn attributes(file: &RunReader, path: &str) -> Vec<(String, String)> {
    let names = file.attribute_names(path).unwrap();
    let names = names.into_iter().filter(|n| !(path == "/sweep" && n == "threads"));
    names.map(|n| (n.clone(), format!("{:?}", file.attribute(path, &n).unwrap()))).collect()
}

/// Bit-identical datasets and identical attributes of every object.
fn assert_same_file(a: &Path, b: &Path) {
    let (a, b) = (RunReader::open(a).unwrap(), RunReader::open(b).unwrap());
    let datasets = a.dataset_paths().unwrap();
    assert_eq!(datasets, b.dataset_paths().unwrap());
    for path in &datasets {
        let (x, y) = (a.series_f64(path).unwrap(), b.series_f64(path).unwrap());
        assert_eq!(x.len(), y.len(), "{path}");
        assert!(x.iter().zip(&y).all(|(p, q)| p.to_bits() == q.to_bits()), "{path}: {x:?} vs {y:?}");
        assert_eq!(a.dataset_type(path).unwrap(), b.dataset_type(path).unwrap(), "{path}");
    }
    let groups = a.group_paths().unwrap();
    assert_eq!(groups, b.group_paths().unwrap());
    for path in datasets.iter().chain(&groups).map(String::as_str).chain(["/"]) {
        assert_eq!(attributes(&a, path), attributes(&b, path), "attributes of {path}");
    }
}

/// 6 cases in 4 shards (1, 2, 1, 2 cases: uneven, and shards 0-1 all
/// bonded), merged in shuffled order, equal the unsharded sweep bit for
/// bit — the oracle is the single-machine run, not the merge's own output.
#[test]
fn merged_shards_are_the_single_machine_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let single = dir.path().join("single.h5");
    sweep_cmd(&single, &[]).assert().success();
    let parts = shards(dir.path(), 4, &[]);
    let file = RunReader::open(&single).unwrap();
    assert_eq!(file.attribute_f64("/sweep", "case_count").unwrap(), 6.0);
    assert!(file.dataset_paths().unwrap().iter().any(|d| d.starts_with("/sweep/analytic/onset_grid/")));
    let first = RunReader::open(&parts[1]).unwrap();
    assert_eq!(first.series_f64("/sweep/parameters/bit.rpm").unwrap(), [110.0, 140.0]);
    assert!(first.series_f64("/sweep/analytic/liftoff_onset_ratio").is_ok(), "a bonded-only shard has the ratio");
    assert!(!first.dataset_paths().unwrap().iter().any(|d| d.contains("onset_grid")), "only shard 0 has the grid");

    let merged = dir.path().join("merged.h5");
    let shuffled = [&parts[2], &parts[0], &parts[3], &parts[1]];
    let out = bitbounce().arg("merge").args(shuffled).arg("-o").arg(&merged).assert().success();
    assert!(String::from_utf8_lossy(&out.get_output().stdout).contains("4 shards, 6 cases"));
    assert_same_file(&single, &merged);
}

/// `auto/N` takes K from SLURM_ARRAY_TASK_ID; `merge --missing` prints the
/// absent indices as sbatch --array takes them.
#[test]
fn auto_shards_and_missing_ones() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("auto.h5");
    sweep_cmd(&out, &["--shard", "auto/5"]).env("SLURM_ARRAY_TASK_ID", "2").assert().success();
    let file = RunReader::open(&out).unwrap();
    assert_eq!(file.attribute_f64("/sweep", "shard_index").unwrap(), 2.0);
    assert_eq!(file.attribute_f64("/sweep", "case_start").unwrap(), 2.0);
    assert_eq!(file.attribute_f64("/sweep", "case_end").unwrap(), 3.0);
    let listed = bitbounce().args(["merge", "--missing"]).arg(&out).assert().success();
    assert_eq!(String::from_utf8_lossy(&listed.get_output().stdout).trim(), "0-1,3-4");
}

/// Bad shards and bad merges exit 2 naming the problem and write nothing.
#[test]
fn bad_shards_and_merges_exit_2_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bad.h5");
    for (shard, says) in [
        ("5/4", "K = 5 is not below N = 4"),
        ("x/y", "--shard \"x/y\": N = \"y\" is not a whole number"),
        ("auto/4", "SLURM_ARRAY_TASK_ID is not set"),
        ("0/7", "7 shards for a sweep of 6 cases"),
    ] {
        let run = sweep_cmd(&out, &["--shard", shard]).env_remove("SLURM_ARRAY_TASK_ID").assert().code(2);
        assert!(stderr_of(&run).contains(says), "--shard {shard}: {}", stderr_of(&run));
        assert!(!out.exists());
    }

    let parts = shards(dir.path(), 3, &[]);
    let merged = dir.path().join("merged.h5");
    let merge = |files: &[&Path]| bitbounce().arg("merge").args(files).arg("-o").arg(&merged).assert().code(2);
    let run = merge(&[&parts[0], &parts[2]]);
    assert!(stderr_of(&run).contains("missing shard 1 of 3"), "{}", stderr_of(&run));
    let run = merge(&[&parts[0], &parts[1], &parts[1], &parts[2]]);
    assert!(stderr_of(&run).contains("shard 1 given twice"), "{}", stderr_of(&run));

    // A shard of another sweep (another settling tolerance) is named.
    let other = dir.path().join("other-1.h5");
    sweep_cmd(&other, &["--shard", "1/3", "--tolerance", "1e-4"]).assert().success();
    let run = merge(&[&parts[0], &other, &parts[2]]);
    let err = stderr_of(&run);
    assert!(err.contains("other-1.h5 belongs to another sweep than") && err.contains("fingerprint"), "{err}");
    // The same sweep split two ways.
    let halves = dir.path().join("halves");
    std::fs::create_dir(&halves).unwrap();
    let half = shards(&halves, 2, &[]);
    let run = merge(&[&parts[0], &half[1]]);
    assert!(stderr_of(&run).contains("is one of 2 shards"), "{}", stderr_of(&run));
    // An unsharded sweep file is not a shard.
    let single = dir.path().join("single.h5");
    sweep_cmd(&single, &[]).assert().success();
    let run = merge(&[&single]);
    assert!(stderr_of(&run).contains("single.h5 is not a shard"), "{}", stderr_of(&run));
    assert!(!merged.exists() && !dir.path().join("merged.h5.partial").exists(), "nothing half written");

    // A shard file a crash left unfinished (status "running", as a killed
    // writer leaves it) is refused by merge and counted missing by --missing.
    let crashed = dir.path().join("crashed.h5");
    let root =
        bitbounce_store::RootAttributes { software: "bitbounce".into(), version: "0".into(), config: String::new() };
    drop(bitbounce_store::RunWriter::create(&crashed, &root, &[], 1).unwrap());
    std::fs::rename(bitbounce_store::partial_path(&crashed), &crashed).unwrap();
    let run = merge(&[&parts[0], &crashed, &parts[2]]);
    assert!(stderr_of(&run).contains("crashed.h5 is not complete (status \"running\")"), "{}", stderr_of(&run));
    let listed = bitbounce().args(["merge", "--missing"]).args([&parts[0], &crashed, &parts[2]]).assert().success();
    assert_eq!(String::from_utf8_lossy(&listed.get_output().stdout).trim(), "1");

    // An existing output is never replaced.
    std::fs::write(&merged, b"keep me").unwrap();
    let run = merge(&[&parts[0], &parts[1], &parts[2]]);
    assert!(stderr_of(&run).contains("exists"), "{}", stderr_of(&run));
    assert_eq!(std::fs::read(&merged).unwrap(), b"keep me");
}

/// `--slurm` writes both scripts wherever it runs; `--submit` without
/// sbatch on PATH exits 2 saying there is no Slurm, scripts still written.
#[test]
fn slurm_scripts_without_slurm() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("map.h5");
    let empty = dir.path().join("no-bin");
    std::fs::create_dir(&empty).unwrap();
    let slurm = ["--slurm", "3", "--time", "10", "--cpus-per-task", "2", "--mem", "2G", "--partition", "short"];
    let run = sweep_cmd(&out, &[&slurm[..], &["--submit"]].concat()).env("PATH", &empty).assert().code(2);
    assert!(stderr_of(&run).contains("no Slurm on this machine"), "{}", stderr_of(&run));
    let array = std::fs::read_to_string(dir.path().join("map.array.sbatch")).unwrap();
    let merge = std::fs::read_to_string(dir.path().join("map.merge.sbatch")).unwrap();
    assert!(dir.path().join("map.logs").is_dir());
    for line in ["#SBATCH --array=0-2", "#SBATCH --cpus-per-task=2", "#SBATCH --mem=2G", "--shard auto/3", "map.logs/"]
    {
        assert!(array.contains(line), "{line} not in\n{array}");
    }
    assert!(merge.contains(" merge -o ") && merge.contains("map.shard-'*'.h5"), "{merge}");
    // Written again alike: fine; another sweep onto the same scripts: refused.
    sweep_cmd(&out, &slurm).assert().success();
    let run = sweep_cmd(&out, &[&slurm[..], &["--analytic"]].concat()).assert().code(2);
    assert!(stderr_of(&run).contains("map.array.sbatch exists and is not the script"), "{}", stderr_of(&run));
    // Shard files of an earlier run would be overwritten: refused.
    std::fs::write(dir.path().join("map.shard-1.h5"), b"earlier").unwrap();
    std::fs::remove_file(dir.path().join("map.array.sbatch")).unwrap();
    let run = sweep_cmd(&out, &slurm).assert().code(2);
    assert!(stderr_of(&run).contains("map.shard-1.h5 (and maybe more shard files) exists"), "{}", stderr_of(&run));
    assert!(!dir.path().join("map.array.sbatch").exists());
    // Bad Slurm options and bad values are named before anything is written.
    for (extra, says) in [
        (&["--slurm", "7"][..], "7 array tasks for a sweep of 6 cases"),
        (&["--slurm", "2", "--time", "1h"][..], "--time \"1h\""),
        (&["--slurm", "2", "--vary", "bit.mass=100 kg,-5 kg"][..], "bit.mass=-5 kg"),
    ] {
        let out = dir.path().join("other.h5");
        let run = sweep_cmd(&out, extra).assert().code(2);
        assert!(stderr_of(&run).contains(says), "{extra:?}: {}", stderr_of(&run));
        assert!(!dir.path().join("other.array.sbatch").exists());
    }
}

/// A shard task killed (SIGKILL) at moments spread over its run leaves
/// either no shard file (at most a `.partial`, which the shard glob does not
/// match) or the complete one; `merge --missing` lists it until it is rerun,
/// and the merge then equals the single-machine sweep.
#[test]
fn killed_shards_are_missing_until_rerun() {
    let dir = tempfile::tempdir().unwrap();
    let single = dir.path().join("single.h5");
    sweep_cmd(&single, &[]).assert().success();
    let parts = shards(dir.path(), 3, &[]);
    let binary = assert_cmd::cargo::cargo_bin("bitbounce");
    for delay_ms in [0, 5, 10, 20, 40, 80, 160] {
        std::fs::remove_file(&parts[1]).unwrap();
        let mut child = std::process::Command::new(&binary)
            .args(["sweep", "--quiet", "-o"])
            .arg(&parts[1])
            .arg(config("seed-table1-feet.toml"))
            .args(SWEEP)
            .args(["--shard", "1/3"])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        child.kill().ok(); // SIGKILL; the task may have finished already
        child.wait().unwrap();
        if parts[1].exists() {
            // Finished before the kill: a complete shard.
            let file = RunReader::open(&parts[1]).unwrap();
            assert_eq!(file.root_attribute("status").unwrap(), "complete", "killed after {delay_ms} ms");
        } else {
            let listed = bitbounce().args(["merge", "--missing"]).args([&parts[0], &parts[2]]).assert().success();
            assert_eq!(String::from_utf8_lossy(&listed.get_output().stdout).trim(), "1");
            // As the refusal of a plain rerun says: a table killed while being
            // written leaves a stale `.partial` to remove, and finished cases
            // in the journal, which --resume keeps.
            let partial = bitbounce_store::partial_path(&parts[1]);
            if partial.exists() {
                sweep_cmd(&parts[1], &["--shard", "1/3"]).assert().code(2);
                std::fs::remove_file(&partial).unwrap();
            }
            let journal = parts[1].with_extension("h5.journal");
            let resume: &[&str] = if journal.exists() { &["--shard", "1/3", "--resume"] } else { &["--shard", "1/3"] };
            sweep_cmd(&parts[1], resume).assert().success();
            assert!(!journal.exists(), "a finished sweep removes its journal");
        }
        let merged = dir.path().join("merged.h5");
        std::fs::remove_file(&merged).ok();
        bitbounce().arg("merge").args(&parts).arg("-o").arg(&merged).assert().success();
        assert_same_file(&single, &merged);
    }
}
