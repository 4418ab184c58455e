//! `bitbounce sweep … --slurm N`: the sweep as a Slurm job array of N shard
//! tasks (`--shard auto/N`) and a merge job that runs once every task has
//! succeeded (`--dependency=afterok:<array job>`). This module writes the two
//! sbatch scripts next to the output and, with `--submit`, hands them to
//! `sbatch`; nothing but the bitbounce binary is needed on the cluster.
//!
//! Layout for `-o DIR/NAME.h5`: the scripts `DIR/NAME.array.sbatch` and
//! `DIR/NAME.merge.sbatch`, the shard files `DIR/NAME.shard-K.h5`, the logs
//! in `DIR/NAME.logs/` (`shard-K-<job>.log`, `merge-<job>.log`).

use crate::failure::{Classify, Failure};
use anyhow::anyhow;
use std::path::{Path, PathBuf};
use std::process::Command;

/// What the command line asked of Slurm.
#[derive(Debug, Clone, Default)]
pub struct SlurmRequest {
    /// Array tasks (shards).
    pub shards: usize,
    pub partition: Option<String>,
    /// Wall-time limit of each task, in Slurm's format (`30`, `2:00:00`, `1-12`).
    pub time: Option<String>,
    pub cpus_per_task: Option<usize>,
    /// Memory per node, in Slurm's format (`2G`, `500M`).
    pub mem: Option<String>,
    /// Submit both jobs through `sbatch`.
    pub submit: bool,
}

/// The sweep as the array tasks re-run it: the user's own texts, so each task
/// computes the same fingerprint.
pub struct SweepCommand<'a> {
    pub config: &'a Path,
    pub overrides: &'a [String],
    pub vary: &'a [String],
    pub analytic: bool,
    pub max_duration: Option<&'a str>,
    pub tolerance: Option<f64>,
}

/// Where the job puts its files.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    pub output: PathBuf,
    pub array_script: PathBuf,
    pub merge_script: PathBuf,
    pub logs: PathBuf,
    /// The shard files' path with `{K}` where the index goes.
    dir: PathBuf,
    stem: String,
}

impl Layout {
    /// The layout of `output` (made absolute against the working directory).
    pub fn of(output: &Path) -> Result<Layout, Failure> {
        let output = std::path::absolute(output).bad_input_with(format!("-o {}", output.display()))?;
        let dir = output.parent().map(Path::to_path_buf).unwrap_or_default();
        let stem = output.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        if stem.is_empty() {
            return Err(anyhow!("-o {}: expected a file name such as sweep.h5", output.display())).bad_input();
        }
        Ok(Layout {
            array_script: dir.join(format!("{stem}.array.sbatch")),
            merge_script: dir.join(format!("{stem}.merge.sbatch")),
            logs: dir.join(format!("{stem}.logs")),
            output,
            dir,
            stem,
        })
    }

    /// Shard file K.
    pub fn shard(&self, index: usize) -> PathBuf {
        self.dir.join(format!("{}.shard-{index}.h5", self.stem))
    }

    /// Shard files already in the output's folder (`NAME.shard-*.h5`), which
    /// the array would overwrite and the merge job would pick up.
    pub fn existing_shards(&self) -> Vec<PathBuf> {
        let prefix = format!("{}.shard-", self.stem);
        let Ok(entries) = std::fs::read_dir(&self.dir) else { return Vec::new() };
        let mut found: Vec<PathBuf> = entries
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_str().is_some_and(|n| n.starts_with(&prefix) && n.ends_with(".h5")))
            .map(|e| e.path())
            .collect();
        found.sort();
        found
    }

    /// How the shard files are named, for messages: `DIR/NAME.shard-K.h5`.
    pub fn shard_pattern(&self) -> String {
        self.dir.join(format!("{}.shard-K.h5", self.stem)).display().to_string()
    }

    /// Shell words for shard file `$SLURM_ARRAY_TASK_ID`.
    fn shard_word(&self) -> String {
        let prefix = self.dir.join(format!("{}.shard-", self.stem));
        format!("{}\"$SLURM_ARRAY_TASK_ID\"'.h5'", quote(&prefix.to_string_lossy()))
    }

    /// Shell words that glob every shard file.
    fn shard_glob(&self) -> String {
        let prefix = self.dir.join(format!("{}.shard-", self.stem));
        format!("{}*'.h5'", quote(&prefix.to_string_lossy()))
    }
}

/// The job ids `--submit` got back.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Submitted {
    pub array: String,
    pub merge: String,
}

/// Refuses option values sbatch would choke on, naming the option.
pub fn check_request(request: &SlurmRequest, cases: usize) -> Result<(), Failure> {
    let n = request.shards;
    if n == 0 {
        return Err(anyhow!("--slurm 0: at least one array task")).bad_input();
    }
    if n > cases {
        return Err(anyhow!("--slurm {n}: {n} array tasks for a sweep of {cases} cases; at most one task per case"))
            .bad_input();
    }
    if let Some(p) = &request.partition {
        if p.is_empty() || !p.chars().all(|c| c.is_ascii_alphanumeric() || "_-.,".contains(c)) {
            return Err(anyhow!("--partition {p:?}: expected a partition name (letters, digits, _ - . ,)")).bad_input();
        }
    }
    if let Some(t) = &request.time {
        if !slurm_time(t) {
            return Err(anyhow!(
                "--time {t:?}: expected Slurm's time format: MINUTES, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS"
            ))
            .bad_input();
        }
    }
    if request.cpus_per_task == Some(0) {
        return Err(anyhow!("--cpus-per-task 0: at least one CPU")).bad_input();
    }
    if let Some(m) = &request.mem {
        let digits = m.trim_end_matches(['K', 'M', 'G', 'T']);
        if digits.is_empty() || !digits.chars().all(|c| c.is_ascii_digit()) || m.len() - digits.len() > 1 {
            return Err(anyhow!("--mem {m:?}: expected a size such as 4000M or 4G")).bad_input();
        }
    }
    Ok(())
}

/// Slurm's `--time` formats.
fn slurm_time(text: &str) -> bool {
    let numbers = |s: &str, most: usize| {
        let parts: Vec<&str> = s.split(':').collect();
        parts.len() <= most && parts.iter().all(|p| !p.is_empty() && p.chars().all(|c| c.is_ascii_digit()))
    };
    match text.split_once('-') {
        Some((days, rest)) => numbers(days, 1) && numbers(rest, 3),
        None => numbers(text, 3),
    }
}

/// Quotes one word for a POSIX shell.
fn quote(word: &str) -> String {
    format!("'{}'", word.replace('\'', r"'\''"))
}

/// The `#SBATCH` lines both jobs share.
fn resources(request: &SlurmRequest, lines: &mut Vec<String>) {
    if let Some(p) = &request.partition {
        lines.push(format!("#SBATCH --partition={p}"));
    }
    if let Some(t) = &request.time {
        lines.push(format!("#SBATCH --time={t}"));
    }
    if let Some(m) = &request.mem {
        lines.push(format!("#SBATCH --mem={m}"));
    }
}

/// The array job: task K runs shard K of N with the CPUs Slurm gave it.
pub fn array_script(binary: &Path, sweep: &SweepCommand<'_>, layout: &Layout, request: &SlurmRequest) -> String {
    let logs = layout.logs.to_string_lossy();
    let mut lines = vec![
        "#!/bin/bash".to_string(),
        format!(
            "# bitbounce {} sweep as a Slurm array: task K computes shard K of {} (written by sweep --slurm).",
            env!("CARGO_PKG_VERSION"),
            request.shards
        ),
        "#SBATCH --job-name=bitbounce-sweep".to_string(),
        format!("#SBATCH --array=0-{}", request.shards - 1),
        format!("#SBATCH --output={logs}/shard-%a-%A.log"),
    ];
    resources(request, &mut lines);
    if let Some(c) = request.cpus_per_task {
        lines.push(format!("#SBATCH --cpus-per-task={c}"));
    }
    // One option and its value a line.
    let mut words =
        vec![format!("{} sweep {}", quote(&binary.to_string_lossy()), quote(&sweep.config.to_string_lossy()))];
    words.extend(sweep.overrides.iter().map(|o| format!("--set {}", quote(o))));
    words.extend(sweep.vary.iter().map(|v| format!("--vary {}", quote(v))));
    if sweep.analytic {
        words.push("--analytic".into());
    }
    if let Some(d) = sweep.max_duration {
        words.push(format!("--max-duration {}", quote(d)));
    }
    if let Some(t) = sweep.tolerance {
        // Rust's shortest round-trip form: the task parses the same f64.
        words.push(format!("--tolerance {t:?}"));
    }
    words.extend([
        format!("--shard auto/{}", request.shards),
        "--threads \"${SLURM_CPUS_PER_TASK:-1}\"".into(),
        "--quiet".into(),
        format!("-o {}", layout.shard_word()),
        // A requeued or rerun task keeps the cases its killed run finished.
        "${resume[@]+\"${resume[@]}\"}".into(),
    ]);
    lines.extend([
        "set -euo pipefail".into(),
        "resume=()".into(),
        format!("if [ -e {}.journal ]; then resume=(--resume); fi", layout.shard_word()),
        format!("exec {}", words.join(" \\\n    ")),
    ]);
    lines.join("\n") + "\n"
}

/// The merge job (submitted with `--dependency=afterok:<array job>`).
pub fn merge_script(binary: &Path, layout: &Layout, request: &SlurmRequest) -> String {
    let logs = layout.logs.to_string_lossy();
    let mut lines = vec![
        "#!/bin/bash".to_string(),
        format!(
            "# bitbounce {} merge of the {} shards into one sweep file (after the array job: afterok).",
            env!("CARGO_PKG_VERSION"),
            request.shards
        ),
        "#SBATCH --job-name=bitbounce-merge".to_string(),
        format!("#SBATCH --output={logs}/merge-%j.log"),
    ];
    resources(request, &mut lines);
    lines.push("set -euo pipefail".into());
    lines.push(format!(
        "exec {} merge -o {} {}",
        quote(&binary.to_string_lossy()),
        quote(&layout.output.to_string_lossy()),
        layout.shard_glob()
    ));
    lines.join("\n") + "\n"
}

/// Writes a script, refusing to replace a different file of the same name.
pub fn write_script(path: &Path, text: &str) -> Result<(), Failure> {
    match std::fs::read_to_string(path) {
        Ok(existing) if existing == text => return Ok(()),
        Ok(_) => {
            return Err(anyhow!(
                "{} exists and is not the script this sweep writes; remove it or choose another -o",
                path.display()
            ))
            .bad_input()
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(anyhow!("cannot read {}: {e}", path.display())).bad_input(),
    }
    std::fs::write(path, text).bad_input_with(format!("cannot write {}", path.display()))
}

/// Submits the array job, then the merge job depending on it.
pub fn submit(layout: &Layout) -> Result<Submitted, Failure> {
    let array = sbatch(&[], &layout.array_script)?;
    let merge = sbatch(&[format!("--dependency=afterok:{array}")], &layout.merge_script)?;
    Ok(Submitted { array, merge })
}

/// `sbatch --parsable [ARGS] SCRIPT`, returning the job id.
fn sbatch(args: &[String], script: &Path) -> Result<String, Failure> {
    let written = format!("the scripts are written: {}", script.display());
    let output = match Command::new("sbatch").arg("--parsable").args(args).arg(script).output() {
        Ok(output) => output,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(anyhow!(
                "--submit: sbatch is not on PATH: no Slurm on this machine ({written}; submit them where Slurm runs)"
            ))
            .bad_input()
        }
        Err(e) => return Err(anyhow!("--submit: cannot run sbatch: {e}")).runtime(),
    };
    let stdout = String::from_utf8_lossy(&output.stdout);
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        return Err(anyhow!("sbatch {} refused it ({}): {}", script.display(), output.status, stderr.trim()))
            .bad_input();
    }
    // `--parsable` prints `<job id>[;<cluster>]`.
    let id = stdout.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        return Err(anyhow!("sbatch {} printed {:?}, not a job id", script.display(), stdout.trim())).runtime();
    }
    Ok(id)
}

/// Whether `sbatch` can be found on PATH.
pub fn sbatch_on_path() -> bool {
    std::env::var_os("PATH").is_some_and(|paths| std::env::split_paths(&paths).any(|dir| dir.join("sbatch").is_file()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoting_survives_the_shell() {
        assert_eq!(quote("a b"), "'a b'");
        assert_eq!(quote("it's"), r"'it'\''s'");
    }

    #[test]
    fn times_and_sizes() {
        for good in ["30", "30:00", "2:00:00", "1-12", "1-12:30", "1-12:30:00"] {
            assert!(slurm_time(good), "{good}");
        }
        for bad in ["", "1h", "1:2:3:4", "-1", "1-", "a-1"] {
            assert!(!slurm_time(bad), "{bad}");
        }
        let ok = SlurmRequest { shards: 4, mem: Some("4G".into()), time: Some("10".into()), ..Default::default() };
        assert!(check_request(&ok, 16).is_ok());
        for (bad, says) in [
            (SlurmRequest { shards: 17, ..ok.clone() }, "17 array tasks for a sweep of 16"),
            (SlurmRequest { shards: 0, ..ok.clone() }, "--slurm 0"),
            (SlurmRequest { mem: Some("4GB".into()), ..ok.clone() }, "--mem"),
            (SlurmRequest { time: Some("1h".into()), ..ok.clone() }, "--time"),
            (SlurmRequest { partition: Some("a b".into()), ..ok.clone() }, "--partition"),
            (SlurmRequest { cpus_per_task: Some(0), ..ok.clone() }, "--cpus-per-task"),
        ] {
            let err = check_request(&bad, 16).unwrap_err();
            assert_eq!(err.exit_code(), 2);
            assert!(err.message().contains(says), "{}", err.message());
        }
    }

    #[test]
    fn scripts_name_the_array_the_shards_and_the_logs() {
        let layout = Layout::of(Path::new("/data/run 1/map.h5")).unwrap();
        assert_eq!(layout.shard(3), Path::new("/data/run 1/map.shard-3.h5"));
        let request =
            SlurmRequest { shards: 4, partition: Some("short".into()), cpus_per_task: Some(2), ..Default::default() };
        let vary = ["bit.rpm=60:90:10".to_string()];
        let sweep = SweepCommand {
            config: Path::new("/c/feet.toml"),
            overrides: &[],
            vary: &vary,
            analytic: false,
            max_duration: Some("5 s"),
            tolerance: None,
        };
        let array = array_script(Path::new("/bin/bitbounce"), &sweep, &layout, &request);
        for line in [
            "#SBATCH --array=0-3",
            "#SBATCH --output=/data/run 1/map.logs/shard-%a-%A.log",
            "#SBATCH --partition=short",
            "#SBATCH --cpus-per-task=2",
            "--vary 'bit.rpm=60:90:10'",
            "--max-duration '5 s'",
            "--shard auto/4",
            "-o '/data/run 1/map.shard-'\"$SLURM_ARRAY_TASK_ID\"'.h5'",
        ] {
            assert!(array.contains(line), "{line} not in\n{array}");
        }
        assert!(array.contains(
            "if [ -e '/data/run 1/map.shard-'\"$SLURM_ARRAY_TASK_ID\"'.h5'.journal ]; then resume=(--resume); fi"
        ));
        let merge = merge_script(Path::new("/bin/bitbounce"), &layout, &request);
        assert!(merge.contains("merge -o '/data/run 1/map.h5' '/data/run 1/map.shard-'*'.h5'"), "{merge}");
        assert!(!merge.contains("--array"));
    }

    /// The array script run by bash with a stand-in binary that prints its
    /// arguments: `--resume` is passed exactly when the task's journal
    /// exists (a requeued task keeps the cases its killed run finished).
    #[test]
    fn a_rerun_task_resumes_from_its_journal() {
        let dir = tempfile::tempdir().unwrap();
        let stand_in = dir.path().join("bitbounce");
        std::fs::write(&stand_in, "#!/bin/sh\necho \"$@\"\n").unwrap();
        std::fs::set_permissions(&stand_in, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
        let layout = Layout::of(&dir.path().join("map.h5")).unwrap();
        let request =
            SlurmRequest { shards: 2, partition: None, time: None, cpus_per_task: None, mem: None, submit: false };
        let vary = vec!["bit.rpm=60:90:10".to_string()];
        let sweep = SweepCommand {
            config: Path::new("c.toml"),
            overrides: &[],
            vary: &vary,
            analytic: false,
            max_duration: None,
            tolerance: None,
        };
        let script = dir.path().join("array.sbatch");
        std::fs::write(&script, array_script(&stand_in, &sweep, &layout, &request)).unwrap();
        let run = || {
            let out = std::process::Command::new("bash").arg(&script).env("SLURM_ARRAY_TASK_ID", "1").output().unwrap();
            assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
            String::from_utf8_lossy(&out.stdout).into_owned()
        };
        let first = run();
        assert!(first.contains("map.shard-1.h5") && !first.contains("--resume"), "{first}");
        std::fs::write(dir.path().join("map.shard-1.h5.journal"), "").unwrap();
        assert!(run().contains("--resume"));
    }
}
