//! Atomic file replacement: write to a hidden temporary sibling, flush it to disk, rename it
//! over the destination, flush the directory. A process killed at any point leaves the old file
//! or the new one, never a partial one (rename(2) is atomic within a file system); at worst a
//! hidden `.NAME.PID.tmp` stays behind.

use std::path::{Path, PathBuf};

/// Hidden temporary sibling of `out` (same directory, so the rename stays on one file system).
pub fn temp_path(out: &Path) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    out.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Why an atomic write failed (`out` is unchanged, the temporary file removed).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AtomicWriteError<E: std::error::Error + 'static> {
    /// The caller's writer failed.
    #[error(transparent)]
    Write(E),
    /// Flushing or renaming the temporary file failed.
    #[error("{}: {source}", .path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// Calls `write` with a temporary path beside `out`, then makes that file `out` atomically.
pub fn write_atomic<E: std::error::Error + 'static>(
    out: &Path,
    write: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<(), AtomicWriteError<E>> {
    let tmp = temp_path(out);
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| AtomicWriteError::Io { path, source }
    };
    let result = write(&tmp).map_err(AtomicWriteError::Write).and_then(|()| {
        std::fs::File::open(&tmp)
            .and_then(|f| f.sync_all())
            .map_err(io(&tmp))?;
        std::fs::rename(&tmp, out).map_err(io(out))?;
        // Make the rename itself durable (best effort: not every file system can sync a
        // directory).
        if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
            let _ = std::fs::File::open(dir).and_then(|d| d.sync_all());
        }
        Ok(())
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
impl AtomicWriteError<std::io::Error> {
    /// The underlying I/O error, whichever step failed (for callers with their own error type).
    pub fn into_io(self) -> std::io::Error {
        match self {
            Self::Write(e) | Self::Io { source: e, .. } => e,
        }
    }
}

/// Writes `bytes` to `out` atomically (see [`write_atomic`]). Every write error reaches the
/// caller, a full disk (ENOSPC) among them: encode into memory first and write with this, rather
/// than through an encoder's buffered file writer, which may drop its final flush's error.
pub fn write_bytes_atomic(
    out: &Path,
    bytes: &[u8],
) -> Result<(), AtomicWriteError<std::io::Error>> {
    write_atomic(out, |tmp| std::fs::write(tmp, bytes))
}
