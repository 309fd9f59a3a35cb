//! Atomic file writes: the bytes go to a temporary file in the destination's folder, are
//! flushed to disk, and the temporary file is renamed over the destination. A reader sees
//! either the old file or the complete new one; a failed write leaves the old file intact and
//! removes the temporary file.

use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Error, Result};

/// Distinguishes temporary files of concurrent writes within one process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A temporary file beside the destination; removed on drop unless it was renamed into place.
pub(crate) struct TempFile {
    path: PathBuf,
    kept: bool,
}

impl TempFile {
    /// Creates a fresh temporary file in `dest`'s folder (never reusing an existing name) and
    /// fills it with `write`, then flushes it to disk.
    pub(crate) fn write(
        dest: &Path,
        write: impl FnOnce(&mut File) -> std::io::Result<()>,
    ) -> Result<TempFile> {
        let name = dest
            .file_name()
            .ok_or_else(|| Error::file(dest, "is not a file path"))?
            .to_string_lossy();
        let folder = match dest.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let (file, path) = loop {
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            let path = folder.join(format!(".{name}.{}.{n}.tmp", std::process::id()));
            match OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(f) => break (f, path),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(e) => {
                    return Err(Error::file(
                        dest,
                        format!("cannot create a temporary file: {e}"),
                    ))
                }
            }
        };
        let temp = TempFile { path, kept: false };
        let mut file = file;
        write(&mut file)
            .and_then(|()| file.flush())
            .and_then(|()| file.sync_all())
            .map_err(|e| Error::file(dest, format!("write failed: {e}")))?;
        drop(file);
        Ok(temp)
    }

    /// Renames the temporary file over `dest`.
    pub(crate) fn commit(mut self, dest: &Path) -> Result<()> {
        fs::rename(&self.path, dest)
            .map_err(|e| Error::file(dest, format!("cannot move the new file into place: {e}")))?;
        self.kept = true;
        Ok(())
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.kept {
            // Best effort: a leftover temporary file is harmless and hidden.
            let _ = fs::remove_file(&self.path);
        }
    }
}

/// Fails with a message naming `path` if it exists and `overwrite` is false.
pub(crate) fn check_overwrite(path: &Path, overwrite: bool) -> Result<()> {
    if !overwrite && path.exists() {
        return Err(Error::file(
            path,
            "already exists (pass overwrite / --force to replace it)",
        ));
    }
    Ok(())
}

/// Writes `bytes` to `path` atomically. An existing file is kept (and an error returned)
/// unless `overwrite` is true.
pub fn write_atomic(path: &Path, bytes: &[u8], overwrite: bool) -> Result<()> {
    check_overwrite(path, overwrite)?;
    TempFile::write(path, |f| f.write_all(bytes))?.commit(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn leftovers(dir: &Path) -> Vec<String> {
        fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp"))
            .collect()
    }

    #[test]
    fn existing_file_is_kept_unless_overwrite() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.bin");
        write_atomic(&path, b"old", false).unwrap();
        let e = write_atomic(&path, b"new", false).unwrap_err().to_string();
        assert!(e.contains("a.bin") && e.contains("already exists"), "{e}");
        assert_eq!(fs::read(&path).unwrap(), b"old");
        write_atomic(&path, b"new", true).unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"new");
        assert!(leftovers(dir.path()).is_empty());
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("b.bin");
        fs::write(&path, b"old").unwrap();
        let failed = TempFile::write(&path, |f| {
            f.write_all(b"half")?;
            Err(std::io::Error::other("disk full"))
        });
        let e = failed.err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("b.bin") && e.contains("disk full"), "{e}");
        assert_eq!(fs::read(&path).unwrap(), b"old");
        assert!(leftovers(dir.path()).is_empty());
    }

    #[test]
    fn a_missing_folder_is_reported_with_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no/such/folder/c.bin");
        let e = write_atomic(&path, b"x", true).unwrap_err().to_string();
        assert!(e.contains("c.bin"), "{e}");
    }
}
