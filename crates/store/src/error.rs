//! The error type of the store crate.
//!
//! Every variant carries the path of the file concerned, and where relevant the
//! HDF5 object (dataset or group path) and attribute name, so that a message
//! read by a user says exactly which file and which object went wrong.

use std::path::PathBuf;

/// Everything that can go wrong while writing or reading a bitbounce HDF5 file.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// An operating-system level failure (creating, renaming or removing a file).
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// What was being attempted, e.g. "create run file".
        action: &'static str,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },

    /// Renaming the finished `.partial` file to its final name failed.
    #[error("cannot rename {} to {}: {source}", from.display(), to.display())]
    Rename {
        /// The `.partial` file.
        from: PathBuf,
        /// The final path.
        to: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },

    /// A call into the HDF5 library failed.
    #[error("HDF5 error in {} while {context}: {source}", path.display())]
    Hdf5 {
        /// The file concerned.
        path: PathBuf,
        /// What was being attempted, naming the object, e.g. "creating dataset /forces/wob".
        context: String,
        /// The error reported by the HDF5 bindings.
        #[source]
        source: hdf5::Error,
    },

    /// The caller asked for something that cannot be stored (bad path, duplicate
    /// series, reserved attribute name, string with an interior NUL byte, ...).
    #[error("invalid request for {}, object {object}: {reason}", path.display())]
    Invalid {
        /// The file concerned.
        path: PathBuf,
        /// The HDF5 object (dataset or group path) concerned.
        object: String,
        /// Why the request was refused.
        reason: String,
    },

    /// `push` was given a row whose length differs from the number of series.
    #[error(
        "row of {got} values pushed to {}, which has {expected} series",
        path.display()
    )]
    RowLength {
        /// The file concerned.
        path: PathBuf,
        /// Number of series declared at creation.
        expected: usize,
        /// Number of values in the row.
        got: usize,
    },

    /// The background writer's thread ended before the run did (it panicked).
    #[error("the writer thread of {} stopped before the run ended", path.display())]
    WriterStopped {
        /// The file concerned.
        path: PathBuf,
    },

    /// A file that must not exist does (it is never replaced or deleted).
    #[error("{} already exists", path.display())]
    Exists {
        /// The existing file.
        path: PathBuf,
    },

    /// A file another process has locked (a run writing it).
    #[error("{} is in use by another process (a run writing it, or a program reading it)", path.display())]
    Busy {
        /// The locked file.
        path: PathBuf,
    },

    /// A path that is not a regular file where one is written.
    #[error("{} is {what}; bitbounce writes regular files only", path.display())]
    NotRegular {
        /// The path.
        path: PathBuf,
        /// What it is instead.
        what: &'static str,
    },

    /// A dataset or group that was asked for does not exist.
    #[error("{} has no object {object}", path.display())]
    MissingObject {
        /// The file concerned.
        path: PathBuf,
        /// The missing object path.
        object: String,
    },

    /// An attribute that was asked for does not exist on its object.
    #[error("{}: object {object} has no attribute {name:?}", path.display())]
    MissingAttribute {
        /// The file concerned.
        path: PathBuf,
        /// The object that was searched.
        object: String,
        /// The missing attribute name.
        name: String,
    },

    /// A dataset or attribute exists but holds a type that the request cannot use.
    #[error("{}: {what} has type {found}, expected {expected}", path.display())]
    WrongType {
        /// The file concerned.
        path: PathBuf,
        /// The dataset or attribute concerned, e.g. "attribute \"units\" of /forces/wob".
        what: String,
        /// The type found in the file.
        found: String,
        /// The kind of type that was expected.
        expected: &'static str,
    },
}
