//! How files are created, locked, made durable and put in place: every
//! file bitbounce writes goes through here.
//!
//! - A `.partial` is created exclusively (`O_CREAT | O_EXCL | O_NOFOLLOW`:
//!   an existing file or a symbolic link is never followed, truncated or
//!   deleted) and locked (`flock`) for as long as it is written, so a
//!   second process finds it busy instead of taking it over.
//! - Durability is `fsync` of the file and, after a rename, of its directory.
//! - A finished file is renamed onto its final name without replacing an
//!   existing one unless asked (`renameat2(RENAME_NOREPLACE)`).
//!
//! HDF5's own file locking is turned off for the files we open (it would
//! conflict with our lock, held through another descriptor); ours covers
//! the whole life of the file being written.

use std::fs::{File, OpenOptions};
use std::io::ErrorKind;
use std::os::unix::fs::OpenOptionsExt;
use std::os::unix::io::AsRawFd;
use std::path::{Path, PathBuf};

use crate::StoreError;

/// A file this process created or opened for writing, locked until dropped.
#[derive(Debug)]
pub struct LockedFile {
    file: File,
    path: PathBuf,
}

impl LockedFile {
    /// Creates `path`, which must not exist (not even as a dangling link),
    /// and locks it.
    pub fn create_new(path: &Path) -> Result<Self, StoreError> {
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .create_new(true)
            .custom_flags(libc::O_NOFOLLOW | libc::O_CLOEXEC)
            .open(path)
            .map_err(|source| match source.kind() {
                ErrorKind::AlreadyExists => StoreError::Exists { path: path.to_path_buf() },
                _ => StoreError::Io { path: path.to_path_buf(), action: "create", source },
            })?;
        let locked = LockedFile { file, path: path.to_path_buf() };
        locked.lock()?;
        Ok(locked)
    }

    /// Opens an existing regular file for writing (never through a link)
    /// and locks it; a file another process holds is [`StoreError::Busy`].
    pub fn open_existing(path: &Path) -> Result<Self, StoreError> {
        refuse_special(path)?;
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .custom_flags(libc::O_NOFOLLOW | libc::O_CLOEXEC)
            .open(path)
            .map_err(|source| StoreError::Io { path: path.to_path_buf(), action: "open", source })?;
        let locked = LockedFile { file, path: path.to_path_buf() };
        locked.lock()?;
        Ok(locked)
    }

    fn lock(&self) -> Result<(), StoreError> {
        // SAFETY: flock on a descriptor we own.
        let locked = unsafe { libc::flock(self.file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
        if locked == 0 {
            return Ok(());
        }
        let source = std::io::Error::last_os_error();
        if source.kind() == ErrorKind::WouldBlock {
            Err(StoreError::Busy { path: self.path.clone() })
        } else {
            Err(StoreError::Io { path: self.path.clone(), action: "lock", source })
        }
    }

    /// Makes what was written to the file durable (`fsync`).
    pub fn sync(&self) -> Result<(), StoreError> {
        self.file.sync_all().map_err(|source| StoreError::Io { path: self.path.clone(), action: "sync", source })
    }

    /// Waits for the writes this started last time to reach the disk, then
    /// starts writing the pages dirtied since, without waiting for them
    /// (Linux `sync_file_range(SYNC_FILE_RANGE_WAIT_BEFORE |
    /// SYNC_FILE_RANGE_WRITE)`; nothing elsewhere). Called after each whole
    /// chunk (on the writer thread), it leaves the [`Self::sync`] that
    /// closes the file about one chunk to write instead of the whole run
    /// (an `fsync` of a 15 MB file took 10–15 ms here). Advisory: an error
    /// here is the `fsync`'s to report, so it is ignored.
    pub fn start_writeback(&self) {
        #[cfg(target_os = "linux")]
        // SAFETY: sync_file_range on a descriptor we own; offset 0, length 0: the whole file.
        unsafe {
            let flags = libc::SYNC_FILE_RANGE_WAIT_BEFORE | libc::SYNC_FILE_RANGE_WRITE;
            libc::sync_file_range(self.file.as_raw_fd(), 0, 0, flags);
        }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Refuses a path that is a symbolic link or not a regular file.
pub fn refuse_special(path: &Path) -> Result<(), StoreError> {
    match std::fs::symlink_metadata(path) {
        Ok(meta) if meta.file_type().is_symlink() => {
            Err(StoreError::NotRegular { path: path.to_path_buf(), what: "a symbolic link" })
        }
        Ok(meta) if meta.is_dir() => Err(StoreError::NotRegular { path: path.to_path_buf(), what: "a directory" }),
        Ok(meta) if !meta.is_file() => Err(StoreError::NotRegular {
            path: path.to_path_buf(),
            what: "not a regular file (a device, FIFO or socket)",
        }),
        _ => Ok(()),
    }
}

/// `fsync` of the directory holding `path`, so a rename or creation in it is durable.
pub fn sync_parent(path: &Path) -> Result<(), StoreError> {
    let dir = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    File::open(dir).and_then(|d| d.sync_all()).map_err(|source| StoreError::Io {
        path: dir.to_path_buf(),
        action: "sync the directory",
        source,
    })
}

/// Renames `from` onto `to`; an existing `to` is replaced only when
/// `replace` (never a directory, link or special file: those are refused).
pub fn rename_into_place(from: &Path, to: &Path, replace: bool) -> Result<(), StoreError> {
    let rename_error = |source| StoreError::Rename { from: from.to_path_buf(), to: to.to_path_buf(), source };
    refuse_special(to)?;
    if replace {
        std::fs::rename(from, to).map_err(rename_error)?;
    } else {
        no_replace_rename(from, to).map_err(|source| match source.kind() {
            ErrorKind::AlreadyExists => StoreError::Exists { path: to.to_path_buf() },
            _ => rename_error(source),
        })?;
    }
    sync_parent(to)
}

/// `renameat2(RENAME_NOREPLACE)`, or where the file system lacks it a
/// hard link and unlink (which fails the same way on an existing target).
fn no_replace_rename(from: &Path, to: &Path) -> std::io::Result<()> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let c =
        |p: &Path| CString::new(p.as_os_str().as_bytes()).map_err(|_| std::io::Error::from(ErrorKind::InvalidInput));
    let (cfrom, cto) = (c(from)?, c(to)?);
    // SAFETY: two valid NUL-terminated paths relative to the working directory.
    let done = unsafe {
        libc::renameat2(libc::AT_FDCWD, cfrom.as_ptr(), libc::AT_FDCWD, cto.as_ptr(), libc::RENAME_NOREPLACE)
    };
    if done == 0 {
        return Ok(());
    }
    let error = std::io::Error::last_os_error();
    if matches!(error.raw_os_error(), Some(libc::EINVAL) | Some(libc::ENOSYS)) {
        std::fs::hard_link(from, to)?;
        return std::fs::remove_file(from);
    }
    Err(error)
}

/// The HDF5 file-access settings for files we lock ourselves.
pub(crate) fn unlocked_access(builder: &mut hdf5::FileBuilder) -> &mut hdf5::FileBuilder {
    builder.with_fapl(|p| p.file_locking(false))
}

/// Copies `from` to `to`, which must not exist (created exclusively), and
/// makes the copy durable: a finished run file becomes the `.partial` of its
/// continuation while the original stays intact.
pub fn copy_to_new(from: &Path, to: &Path) -> Result<(), StoreError> {
    refuse_special(from)?;
    let target = LockedFile::create_new(to)?;
    let copied = File::open(from)
        .and_then(|mut source| std::io::copy(&mut source, &mut &target.file))
        .map_err(|source| StoreError::Io { path: to.to_path_buf(), action: "copy into", source });
    if let Err(error) = copied.and_then(|_| target.sync()) {
        drop(target);
        let _ = std::fs::remove_file(to);
        return Err(error);
    }
    Ok(())
}
