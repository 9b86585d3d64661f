//! Whole-file writes that a kill cannot leave half done, and the check that an output path
//! can be written before any work is done for it.
//!
//! What a path gets, by what it is:
//! - a regular file, or nothing: the bytes go to `.NAME.tmp` beside it, are synced, and
//!   replace it by a rename, so after a kill, a full disk or an I/O error the path holds its
//!   old content or all the new bytes (a stale temporary file may be left; the next write
//!   replaces it). Two writers of one path each replace it whole: the last rename wins.
//! - a symbolic link: it is followed (through every link) to its target, which is replaced as
//!   above, the temporary file beside the target; the link stays a link.
//! - a character device, FIFO or socket (`/dev/stdout`, `/dev/null`, a named pipe): written
//!   in place, never replaced (no rename, no temporary file), so the device stays a device.
//! - a directory: an error naming it.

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
/// content or all of `bytes` (see the module's page for links, devices and directories).
/// Creates the parent directory. `Err` naming the file that could not be written.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomically_then(path, bytes, || Ok(()))
}

/// What writing a path means (see the module's page).
enum Destination {
    /// Replace this regular file (or create it) by a rename.
    Replace(PathBuf),
    /// Write into this existing non-regular file (a device, FIFO or socket) as it is.
    InPlace(PathBuf),
}

/// Where the bytes for `path` go: its final target through every link, and how.
fn destination(path: &Path) -> Result<Destination> {
    let mut target = path.to_path_buf();
    for _ in 0..40 {
        let Ok(meta) = std::fs::symlink_metadata(&target) else {
            return Ok(Destination::Replace(target)); // nothing there yet
        };
        let kind = meta.file_type();
        if kind.is_symlink() {
            let link = std::fs::read_link(&target).map_err(|e| file_error(&target, e))?;
            target = match target.parent() {
                Some(dir) => dir.join(link),
                None => link,
            };
        } else if kind.is_dir() {
            return Err(file_error(path, "is a directory, not a file"));
        } else if kind.is_file() {
            return Ok(Destination::Replace(target));
        } else {
            return Ok(Destination::InPlace(target));
        }
    }
    Err(file_error(path, "too many levels of symbolic links"))
}

/// [`write_atomically`], calling `before_rename` once the temporary file is synced and before
/// it replaces the target (an `Err` from it leaves the target untouched). A device, FIFO or
/// socket is written in place after `before_rename`.
pub fn write_atomically_then(
    path: &Path,
    bytes: &[u8],
    before_rename: impl FnOnce() -> Result<()>,
) -> Result<()> {
    let target = match destination(path)? {
        Destination::InPlace(target) => {
            before_rename()?;
            let mut file = std::fs::OpenOptions::new()
                .write(true)
                .open(&target)
                .map_err(|e| file_error(path, e))?;
            return file.write_all(bytes).map_err(|e| file_error(path, e));
        }
        Destination::Replace(target) => target,
    };
    if let Some(dir) = target.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| file_error(dir, e))?;
    }
    let tmp = temporary_path(&target);
    let mut file = std::fs::File::create(&tmp).map_err(|e| file_error(&tmp, e))?;
    file.write_all(bytes).map_err(|e| file_error(&tmp, e))?;
    file.sync_all().map_err(|e| file_error(&tmp, e))?;
    drop(file);
    before_rename()?;
    std::fs::rename(&tmp, &target).map_err(|e| file_error(path, e))
}

/// `Ok` if [`write_atomically`] could write `path` now: not a directory, and its (final)
/// directory exists or can be made and takes a new file; a device, FIFO or socket is taken
/// as it is (opening a FIFO would wait for its reader). Run it before the work whose result
/// goes there, so a bad output path is refused before anything runs. It leaves no file
/// behind (a directory it had to make stays).
pub fn check_writable(path: &Path) -> Result<()> {
    match destination(path)? {
        Destination::InPlace(_) => Ok(()),
        Destination::Replace(target) => {
            if let Some(dir) = target.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir).map_err(|e| file_error(dir, e))?;
            }
            let probe = temporary_path(&target);
            std::fs::File::create(&probe).map_err(|e| file_error(path, e))?;
            std::fs::remove_file(&probe).map_err(|e| file_error(&probe, e))
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("atomic-file-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn replaces_the_whole_file_and_leaves_no_temporary() {
        let dir = temp_dir("replace");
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

    #[test]
    fn a_symlink_is_followed_to_its_target_which_is_replaced_beside_itself() {
        let dir = temp_dir("link");
        std::fs::create_dir_all(dir.join("data")).unwrap();
        let target = dir.join("data").join("real.json");
        std::fs::write(&target, b"old").unwrap();
        let link = dir.join("link.json");
        std::os::unix::fs::symlink("data/real.json", &link).unwrap();
        write_atomically(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        assert!(!temporary_path(&link).exists() && !temporary_path(&target).exists());
        // A dangling link makes its target.
        let dangling = dir.join("dangling.json");
        std::os::unix::fs::symlink("data/later.json", &dangling).unwrap();
        write_atomically(&dangling, b"made").unwrap();
        assert_eq!(std::fs::read(dir.join("data/later.json")).unwrap(), b"made");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_device_or_a_fifo_is_written_in_place_and_stays_what_it_is() {
        use std::os::unix::fs::FileTypeExt;
        let null = Path::new("/dev/null");
        write_atomically(null, b"into the void").unwrap();
        assert!(std::fs::metadata(null)
            .unwrap()
            .file_type()
            .is_char_device());
        check_writable(null).unwrap();
        // /dev/full takes no bytes: an error naming it, and it stays a device.
        let full = Path::new("/dev/full");
        if full.exists() {
            let err = write_atomically(full, b"x").unwrap_err().to_string();
            assert!(err.contains("/dev/full"), "{err}");
            assert!(std::fs::metadata(full)
                .unwrap()
                .file_type()
                .is_char_device());
        }
        let dir = temp_dir("fifo");
        let fifo = dir.join("pipe");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let reader = {
                let fifo = fifo.clone();
                std::thread::spawn(move || std::fs::read(fifo).unwrap())
            };
            write_atomically(&fifo, b"through the pipe").unwrap();
            assert_eq!(reader.join().unwrap(), b"through the pipe");
            assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_directory_is_refused_and_a_writable_path_leaves_nothing_behind() {
        let dir = temp_dir("dir");
        let err = write_atomically(&dir, b"x").unwrap_err().to_string();
        assert!(err.contains("is a directory"), "{err}");
        assert!(check_writable(&dir).is_err());
        let fresh = dir.join("new").join("out.json");
        check_writable(&fresh).unwrap();
        assert!(!fresh.exists() && !temporary_path(&fresh).exists());
        assert!(check_writable(Path::new("/proc/definitely/not/here.json")).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
