//! Whole-file writes that a kill cannot leave half done: the bytes go to a temporary file
//! beside the target, are synced, and replace the target by a rename.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{file_error, Result};

/// The temporary file `write_atomically` writes before the rename: `.NAME.tmp` beside `path`.
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp"))
}

/// Writes `bytes` to `path` so that, whenever the process dies, `path` holds either its old
/// content or all of `bytes` (a stale temporary file may be left; the next write replaces it).
/// Creates the parent directory. `Err` naming the file that could not be written.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomically_then(path, bytes, || Ok(()))
}

/// [`write_atomically`], calling `before_rename` once the temporary file is synced and before
/// it replaces `path` (an `Err` from it leaves `path` untouched).
pub fn write_atomically_then(
    path: &Path,
    bytes: &[u8],
    before_rename: impl FnOnce() -> Result<()>,
) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| file_error(dir, e))?;
    }
    let tmp = temporary_path(path);
    let mut file = std::fs::File::create(&tmp).map_err(|e| file_error(&tmp, e))?;
    file.write_all(bytes).map_err(|e| file_error(&tmp, e))?;
    file.sync_all().map_err(|e| file_error(&tmp, e))?;
    drop(file);
    before_rename()?;
    std::fs::rename(&tmp, path).map_err(|e| file_error(path, e))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn replaces_the_whole_file_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("atomic-file-{}", std::process::id()));
        let path = dir.join("sub").join("out.json");
        write_atomically(&path, b"first, longer content").unwrap();
        write_atomically(&path, b"second").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        assert!(!temporary_path(&path).exists());
        // A stale temporary file from a killed write is replaced, and the target is untouched
        // until the rename.
        std::fs::write(temporary_path(&path), b"half a wri").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        write_atomically(&path, b"third").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"third");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
