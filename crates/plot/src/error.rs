//! The error type of the plot crate.
//!
//! Every variant names the file concerned. Those that are the user's doing (a
//! file that is not a bitbounce file, a quantity the file does not have, a time
//! window outside the run, an output name without `.png` or `.svg`) say what the
//! file has or what would be accepted; [`PlotError::is_bad_input`] tells them
//! apart from failures while drawing or writing.

use std::path::PathBuf;

use bitbounce_store::StoreError;

/// Everything that can go wrong while turning files into a figure.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The input cannot be opened: missing, unreadable, or not an HDF5 file.
    #[error("{}", open_message(path, cause))]
    Open {
        /// The input file.
        path: PathBuf,
        /// What the store reported.
        cause: Box<StoreError>,
    },

    /// The file is HDF5 but holds none of the layouts bitbounce writes.
    #[error(
        "{} is not a bitbounce run, frequency-response, sweep, modes or torque-drag file; it has {contents}",
        path.display()
    )]
    UnknownContent {
        /// The input file.
        path: PathBuf,
        /// The datasets it has (or "no datasets").
        contents: String,
    },

    /// Files of different kinds were given to overlay.
    #[error("cannot overlay {} ({first}) and {} ({second}): give files of one kind", first_path.display(), second_path.display())]
    MixedKinds {
        /// The first file.
        first_path: PathBuf,
        /// Its kind.
        first: &'static str,
        /// The file of another kind.
        second_path: PathBuf,
        /// Its kind.
        second: &'static str,
    },

    /// The file lacks what was asked (`--what`, a varied parameter, a dataset).
    #[error("{} is a {kind} file without {asked}; it has {available}", path.display())]
    Missing {
        /// The input file.
        path: PathBuf,
        /// The kind of file it is.
        kind: &'static str,
        /// What was asked, e.g. "--what amplitude_top".
        asked: String,
        /// What it does have, e.g. "--what wob, hook_load, forces".
        available: String,
    },

    /// A dataset or attribute exists but cannot be read as expected.
    #[error("cannot read {} from {}: {cause}", object, path.display())]
    Read {
        /// The input file.
        path: PathBuf,
        /// The dataset or attribute concerned.
        object: String,
        /// What the store reported (its message names the file and object).
        cause: Box<StoreError>,
    },

    /// The file's contents are inconsistent (series of different lengths, a sweep
    /// shape that does not match its tables, …).
    #[error("{}: {reason}", path.display())]
    Malformed {
        /// The input file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },

    /// An option is out of range or does not fit the file (time window, size, …).
    #[error("{0}")]
    Option(String),

    /// The output name does not end in `.png` or `.svg`.
    #[error("cannot tell the image format of {}: the output name must end in .png or .svg", path.display())]
    Format {
        /// The output path given.
        path: PathBuf,
    },

    /// Drawing failed inside plotters.
    #[error("cannot draw {}: {message}", path.display())]
    Render {
        /// The output file.
        path: PathBuf,
        /// What plotters reported.
        message: String,
    },

    /// The figure could not be written.
    #[error("cannot write {}: {message}", path.display())]
    Write {
        /// The output file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },

    /// The bundled font could not be loaded (a build defect).
    #[error("the bundled font cannot be loaded")]
    Font,
}

/// "cannot open x.h5: No such file …", or "x.h5 is not an HDF5 file (…)" with
/// the HDF5 library's own reason, said once.
fn open_message(path: &std::path::Path, cause: &StoreError) -> String {
    match cause {
        StoreError::Io { source, .. } => format!("cannot open {}: {source}", path.display()),
        // HDF5's file lock: another process has the file open for writing
        // (a run still going, h5py in "r+" or "a" mode). The file is fine.
        StoreError::Hdf5 { source, .. } if source.to_string().contains("unable to lock file") => format!(
            "{} is locked by another process that has it open for writing (a run still going, or h5py in \"r+\"/\"a\" mode): close it and plot again, or set HDF5_USE_FILE_LOCKING=FALSE to read it anyway",
            path.display()
        ),
        StoreError::Hdf5 { source, .. } => {
            format!("{} is not an HDF5 file, or is damaged: {source}", path.display())
        }
        other => format!("cannot read {}: {other}", path.display()),
    }
}

impl PlotError {
    /// True when the user's input is at fault (files, options, output name):
    /// the command line exits 2 for these and 1 for the others.
    pub fn is_bad_input(&self) -> bool {
        match self {
            PlotError::Open { .. }
            | PlotError::UnknownContent { .. }
            | PlotError::MixedKinds { .. }
            | PlotError::Missing { .. }
            | PlotError::Read { .. }
            | PlotError::Malformed { .. }
            | PlotError::Option(_)
            | PlotError::Format { .. }
            | PlotError::Write { .. } => true,
            PlotError::Render { .. } | PlotError::Font => false,
        }
    }
}
