//! Atomic file output: temporary file in the same folder, fsync, rename.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::ImageError;

/// Distinguishes temporary files of concurrent writes within one process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes through a temporary file in the same folder, then renames: never a truncated file at `path`.
///
/// The bytes go to `.<name>.tmp-<pid>-<n>` next to `path`, which is flushed to disk (`fsync`) and then
/// renamed over `path` (atomic on POSIX file systems, so readers see the old file or the new one). On
/// any error the temporary file is removed and a previous file at `path` is left as it was.
///
/// Errors: [`ImageError::IsDirectory`] if `path` is a directory, [`ImageError::MissingFolder`] if its
/// folder does not exist, [`ImageError::Io`] for everything else (permission denied, disk full, ...).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ImageError> {
    write_atomic_with(path, |file| file.write_all(bytes))
}

/// [`write_atomic`] with the writing step supplied by the caller (tests inject failures here).
pub(crate) fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut File) -> io::Result<()>,
) -> Result<(), ImageError> {
    let (folder, name) = split(path)?;
    let (tmp, mut file) = create_temporary(path, &folder, &name)?;
    let result = write(&mut file)
        .map_err(|source| io_error(path, "write a temporary file next to it", source))
        .and_then(|()| {
            file.sync_all()
                .map_err(|source| io_error(path, "flush a temporary file to disk", source))
        });
    drop(file);
    let result = result.and_then(|()| {
        fs::rename(&tmp, path).map_err(|source| {
            if source.kind() == io::ErrorKind::IsADirectory {
                ImageError::IsDirectory {
                    path: path.to_path_buf(),
                }
            } else {
                io_error(path, "rename the temporary file onto it", source)
            }
        })
    });
    if result.is_err() {
        // Best effort: the temporary file may be gone already, and the first error matters.
        let _ = fs::remove_file(&tmp);
    } else {
        sync_folder(&folder);
    }
    result
}

/// The folder (`.` for a bare file name) and the file name of `path`, checked up front so that
/// common mistakes give precise errors.
fn split(path: &Path) -> Result<(PathBuf, String), ImageError> {
    if path.is_dir() {
        return Err(ImageError::IsDirectory {
            path: path.to_path_buf(),
        });
    }
    let Some(name) = path.file_name() else {
        // `..`, `/` and the empty path name no file.
        return Err(ImageError::IsDirectory {
            path: path.to_path_buf(),
        });
    };
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !folder.is_dir() {
        return Err(ImageError::MissingFolder {
            path: path.to_path_buf(),
            folder,
        });
    }
    Ok((folder, name.to_string_lossy().into_owned()))
}

/// Creates a fresh temporary file in `folder`; never reuses an existing one (a stale file left by a
/// killed process with the same pid is skipped).
fn create_temporary(path: &Path, folder: &Path, name: &str) -> Result<(PathBuf, File), ImageError> {
    let pid = std::process::id();
    let mut attempts = 0;
    loop {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = folder.join(format!(".{name}.tmp-{pid}-{n}"));
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(file) => return Ok((tmp, file)),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists && attempts < 64 => attempts += 1,
            Err(source) => {
                return Err(io_error(path, "create a temporary file next to it", source));
            }
        }
    }
}

/// Makes the rename durable where the platform allows opening a folder; failures are harmless.
fn sync_folder(folder: &Path) {
    if let Ok(dir) = File::open(folder) {
        let _ = dir.sync_all();
    }
}

fn io_error(path: &Path, action: &'static str, source: io::Error) -> ImageError {
    ImageError::Io {
        path: path.to_path_buf(),
        action,
        source,
    }
}

/// Reads a whole file, naming the path in the error.
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>, ImageError> {
    fs::read(path).map_err(|source| io_error(path, "read", source))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn leftovers(folder: &Path) -> Vec<String> {
        fs::read_dir(folder)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".tmp-"))
            .collect()
    }

    #[test]
    fn writes_and_replaces() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.bin");
        write_atomic(&path, b"first").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"first");
        write_atomic(&path, b"second, longer").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"second, longer");
        assert!(leftovers(dir.path()).is_empty());
    }

    #[test]
    fn failing_write_keeps_previous_file_and_removes_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.png");
        fs::write(&path, b"previous").unwrap();
        let err = write_atomic_with(&path, |f| {
            f.write_all(b"half of the new ")?;
            Err(io::Error::other("disk full"))
        })
        .unwrap_err();
        match &err {
            ImageError::Io {
                path: p, source, ..
            } => {
                assert_eq!(p, &path);
                assert_eq!(source.to_string(), "disk full");
            }
            other => panic!("unexpected {other:?}"),
        }
        assert!(err.to_string().contains("out.png"), "{err}");
        assert_eq!(fs::read(&path).unwrap(), b"previous");
        assert!(leftovers(dir.path()).is_empty());
    }

    #[test]
    fn directory_path_is_a_typed_error() {
        let dir = tempfile::tempdir().unwrap();
        let sub = dir.path().join("sub");
        fs::create_dir(&sub).unwrap();
        fs::write(sub.join("keep"), b"x").unwrap();
        let err = write_atomic(&sub, b"data").unwrap_err();
        assert!(matches!(&err, ImageError::IsDirectory { path } if path == &sub));
        assert_eq!(fs::read(sub.join("keep")).unwrap(), b"x");
        assert!(leftovers(dir.path()).is_empty());
        let err = write_atomic(Path::new(".."), b"data").unwrap_err();
        assert!(matches!(err, ImageError::IsDirectory { .. }));
    }

    #[test]
    fn missing_folder_is_a_typed_error() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("nope").join("a.png");
        let err = write_atomic(&path, b"data").unwrap_err();
        match &err {
            ImageError::MissingFolder { path: p, folder } => {
                assert_eq!(p, &path);
                assert_eq!(folder, &dir.path().join("nope"));
            }
            other => panic!("unexpected {other:?}"),
        }
        // A file where the folder should be is not a folder either.
        let file = dir.path().join("file");
        fs::write(&file, b"x").unwrap();
        let err = write_atomic(&file.join("a.png"), b"data").unwrap_err();
        assert!(matches!(err, ImageError::MissingFolder { .. }));
    }

    #[cfg(unix)]
    #[test]
    fn read_only_folder_is_an_error_and_keeps_previous_file() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let folder = dir.path().join("ro");
        fs::create_dir(&folder).unwrap();
        let path = folder.join("out.exr");
        fs::write(&path, b"previous").unwrap();
        fs::set_permissions(&folder, fs::Permissions::from_mode(0o555)).unwrap();
        // Root (and some sandboxes) ignore folder permissions; then the failure cannot be provoked.
        let probe = folder.join("probe");
        let enforced = fs::write(&probe, b"").is_err();
        let _ = fs::remove_file(&probe);
        let result = write_atomic(&path, b"new");
        fs::set_permissions(&folder, fs::Permissions::from_mode(0o755)).unwrap();
        if enforced {
            match result.unwrap_err() {
                ImageError::Io {
                    path: p, source, ..
                } => {
                    assert_eq!(p, path);
                    assert_eq!(source.kind(), io::ErrorKind::PermissionDenied);
                }
                other => panic!("unexpected {other:?}"),
            }
            assert_eq!(fs::read(&path).unwrap(), b"previous");
        } else {
            result.unwrap();
            assert_eq!(fs::read(&path).unwrap(), b"new");
        }
        assert!(leftovers(&folder).is_empty());
    }

    #[test]
    fn bare_file_name_uses_current_folder() {
        assert_eq!(
            split(Path::new("x.png")).unwrap(),
            (PathBuf::from("."), "x.png".to_string())
        );
    }
}
