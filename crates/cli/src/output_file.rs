//! The output path of every command that writes a file (run, sweep,
//! analytic, modes, torque-drag, validate --report), checked before any
//! computing: not a directory, link or special file, not one of the
//! command's inputs, not an existing file unless `--overwrite`, in a
//! directory that exists, and no `OUT.partial` of another run in the way
//! (which is described and never touched). And the exit code of a store
//! error: 2 when the path was the problem, 1 when writing failed (a full
//! disk, an I/O error).

use crate::failure::Failure;
use anyhow::anyhow;
use bitbounce_store::files::LockedFile;
use bitbounce_store::{checkpoint_path, partial_path, StoreError};
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

/// Checks `output` before a command computes anything; `inputs` are the
/// files it reads (never overwritten), `overwrite` lets an existing output
/// be replaced.
pub fn check_output(output: &Path, inputs: &[PathBuf], overwrite: bool) -> Result<(), Failure> {
    check_target(output, inputs, overwrite, "--overwrite replaces it")?;
    check_no_partial(output, None)
}

/// [`check_output`] for `run`, whose partials may be resumed with `resume_hint --resume`.
pub fn check_run_output(output: &Path, inputs: &[PathBuf], overwrite: bool, resume_hint: &str) -> Result<(), Failure> {
    check_target(output, inputs, overwrite, "--overwrite replaces it, --resume continues it")?;
    check_no_partial(output, Some(resume_hint))
}

/// [`check_output`] without the existence and partial checks, for `run
/// --resume` (which continues those files) — the path must still be a
/// regular file or absent, and not an input.
pub fn check_resume_target(output: &Path, inputs: &[PathBuf]) -> Result<(), Failure> {
    check_target(output, inputs, true, "")
}

fn check_target(output: &Path, inputs: &[PathBuf], overwrite: bool, advice: &str) -> Result<(), Failure> {
    let shown = output.display();
    let bad = |reason: String| Err(Failure::BadInput(anyhow!("cannot write the output file {shown}: {reason}")));
    let name = output.file_name();
    if name.is_none() || output.as_os_str().to_string_lossy().ends_with('/') {
        return bad("it names a directory, not a file".into());
    }
    let dir = output.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return bad(format!("the directory {} does not exist", dir.display()));
    }
    let Ok(meta) = std::fs::symlink_metadata(output) else {
        return Ok(());
    };
    if meta.file_type().is_symlink() {
        return bad("it is a symbolic link; bitbounce does not write through links (name the target itself)".into());
    }
    if meta.is_dir() {
        return bad("it is a directory".into());
    }
    if !meta.is_file() {
        return bad("it is not a regular file (a device, FIFO or socket)".into());
    }
    for input in inputs {
        if let Ok(input_meta) = std::fs::metadata(input) {
            if input_meta.dev() == meta.dev() && input_meta.ino() == meta.ino() {
                return bad(format!("it is the input {}, which would be overwritten", input.display()));
            }
        }
    }
    if !overwrite {
        return bad(format!("it exists; {advice}"));
    }
    Ok(())
}

/// Refuses to start when `OUT.partial` exists: it is another run's, live
/// or stopped, and it says which and what to do. `resume_hint` is the
/// command that resumes it (for `run`).
pub fn check_no_partial(output: &Path, resume_hint: Option<&str>) -> Result<(), Failure> {
    let partial = partial_path(output);
    let Ok(meta) = std::fs::symlink_metadata(&partial) else {
        return Ok(());
    };
    let shown = partial.display();
    if meta.file_type().is_symlink() || !meta.is_file() {
        return Err(Failure::BadInput(anyhow!(
            "{shown} exists and is not a regular file (a link or special file); bitbounce writes neither through nor over it: remove it"
        )));
    }
    let state = match LockedFile::open_existing(&partial) {
        Err(StoreError::Busy { .. }) => {
            return Err(Failure::BadInput(anyhow!(
                "{shown} is being written by a running bitbounce (or held open by a reader): wait for it, or choose another output"
            )))
        }
        // Released at once: we only looked.
        _ => "the unfinished output of a run that stopped without closing it (killed, crashed, or out of disk space)",
    };
    let checkpoint = checkpoint_path(output);
    let advice = match (resume_hint, checkpoint.is_file()) {
        (Some(hint), true) => format!(
            "its checkpoint {} is beside it: `{hint} --resume` continues the run, or remove both files to start again",
            checkpoint.display()
        ),
        _ => format!("there is no checkpoint to resume it from: remove it to write {}", output.display()),
    };
    Err(Failure::BadInput(anyhow!("{shown} exists: {state}; {advice}")))
}

/// The files a config reads: itself and a survey CSV it names.
pub fn config_inputs(config: &Path) -> Vec<PathBuf> {
    let mut inputs = vec![config.to_path_buf()];
    let survey = std::fs::read_to_string(config).ok().and_then(|text| {
        let table: toml::Table = text.parse().ok()?;
        table.get("well")?.get("survey")?.as_str().map(PathBuf::from)
    });
    if let Some(survey) = survey {
        let base = config.parent().unwrap_or(Path::new(""));
        inputs.push(if survey.is_absolute() { survey } else { base.join(survey) });
    }
    inputs
}

/// The exit code of a store error while writing `output`: the path's
/// fault (exists, busy, a link, a missing or unwritable directory) is bad
/// input (2); a failed write (full disk, I/O error) is a failure (1).
pub fn store_failure(error: StoreError, output: &Path) -> Failure {
    let path_fault = match &error {
        StoreError::Exists { .. } | StoreError::Busy { .. } | StoreError::NotRegular { .. } => true,
        StoreError::Io { source, .. } => {
            matches!(source.kind(), std::io::ErrorKind::PermissionDenied | std::io::ErrorKind::NotFound)
        }
        _ => false,
    };
    let error = anyhow::Error::new(error).context(format!("cannot write the output file {}", output.display()));
    if path_fault {
        Failure::BadInput(error)
    } else {
        Failure::Runtime(error)
    }
}

/// Writes a text file the way run files are written: to `PATH.partial`
/// (created exclusively), `fsync`, renamed onto `path` (replacing it only
/// when `overwrite`). A failed write removes the `.partial` (ours) and is
/// exit 1.
pub fn write_text_file(path: &Path, text: &str, overwrite: bool) -> Result<(), Failure> {
    write_bytes_file(path, text.as_bytes(), overwrite)
}

/// [`write_text_file`] of bytes (an exported table).
pub fn write_bytes_file(path: &Path, bytes: &[u8], overwrite: bool) -> Result<(), Failure> {
    use std::io::Write;
    let partial = partial_path(path);
    let file = LockedFile::create_new(&partial).map_err(|e| store_failure(e, path))?;
    let written = std::fs::OpenOptions::new()
        .write(true)
        .open(file.path())
        .and_then(|mut out| out.write_all(bytes))
        .map_err(|source| StoreError::Io { path: partial.clone(), action: "write", source })
        .and_then(|()| file.sync())
        .and_then(|()| bitbounce_store::files::rename_into_place(&partial, path, overwrite));
    drop(file);
    if let Err(error) = written {
        let _ = std::fs::remove_file(&partial);
        return Err(store_failure(error, path));
    }
    Ok(())
}
