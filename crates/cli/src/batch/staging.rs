//! Outputs published whole: each is written (with illum-image's atomic write) into this
//! process's own staging folder, `OUT/.illum-staging/HOST-PID/`, then renamed onto its path, so
//! an output path holds a complete file or nothing, whenever the process dies.
//!
//! A SIGINT, SIGTERM or SIGHUP removes the staging folder and exits 130. After a SIGKILL the
//! folder stays: the next run on the same host removes the folders of its dead processes; a
//! folder of another host (a replaced pod) is removed once untouched for [`STALE_AFTER`].

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, PoisonError};
use std::time::Duration;

use crate::error::{CliError, EXIT_INTERRUPTED};

/// The staging folders' parent inside the output folder.
pub const STAGING: &str = ".illum-staging";

/// Age after which another host's staging folder is taken as abandoned.
pub const STALE_AFTER: Duration = Duration::from_hours(24);

/// The folder the signal handler removes.
static ACTIVE: Mutex<Option<PathBuf>> = Mutex::new(None);

/// This process's staging folder.
#[derive(Debug)]
pub struct Staging {
    dir: PathBuf,
    counter: AtomicU64,
}

impl Staging {
    /// Creates `out/.illum-staging/HOST-PID/` (after removing stale staging folders) and installs
    /// the signal handler that removes it.
    pub fn create(out: &Path, host: &str) -> Result<Self, CliError> {
        let root = out.join(STAGING);
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| CliError::Io { path, source }
        };
        fs::create_dir_all(&root).map_err(io(&root))?;
        clean_stale(&root, host);
        let dir = root.join(format!("{host}-{}", std::process::id()));
        // A folder of this name is a dead process's whose pid was reused.
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir(&dir).map_err(io(&dir))?;
        *ACTIVE.lock().unwrap_or_else(PoisonError::into_inner) = Some(dir.clone());
        let _ = ctrlc::set_handler(|| {
            if let Some(dir) = ACTIVE.lock().unwrap_or_else(PoisonError::into_inner).take() {
                let _ = fs::remove_dir_all(dir);
            }
            eprintln!("\rillum: interrupted");
            std::process::exit(EXIT_INTERRUPTED);
        });
        Ok(Self {
            dir,
            counter: AtomicU64::new(0),
        })
    }

    /// Writes `bytes` to `path` whole: through a staging file, then one rename. Creates the
    /// output's folders.
    pub fn publish(&self, path: &Path, bytes: &[u8]) -> Result<(), CliError> {
        if let Some(parent) = path.parent() {
            fs::create_dir_all(parent).map_err(|source| CliError::Io {
                path: parent.to_path_buf(),
                source,
            })?;
        }
        let n = self.counter.fetch_add(1, Ordering::Relaxed);
        let ext = path.extension().map(|e| e.to_string_lossy().into_owned());
        let staged = self
            .dir
            .join(format!("{n}.{}", ext.as_deref().unwrap_or("out")));
        illum_image::write_atomic(&staged, bytes).map_err(|source| CliError::Write {
            path: path.to_path_buf(),
            source,
        })?;
        fs::rename(&staged, path).map_err(|source| {
            let _ = fs::remove_file(&staged);
            CliError::Io {
                path: path.to_path_buf(),
                source,
            }
        })
    }

    /// Removes the staging folder (at the end of a run).
    pub fn remove(self) {
        ACTIVE.lock().unwrap_or_else(PoisonError::into_inner).take();
        let _ = fs::remove_dir_all(&self.dir);
        // The parent goes too when no other process is staging.
        if let Some(root) = self.dir.parent() {
            let _ = fs::remove_dir(root);
        }
    }
}

/// Removes the staging folders of this host's dead processes, and other hosts' folders not
/// touched for [`STALE_AFTER`].
fn clean_stale(root: &Path, host: &str) {
    let Ok(entries) = fs::read_dir(root) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some((owner, pid)) = name.rsplit_once('-') else {
            continue;
        };
        let dead = owner == host && pid.parse::<u32>().is_ok_and(|p| !process_alive(p));
        let old = entry
            .metadata()
            .and_then(|m| m.modified())
            .ok()
            .and_then(|t| t.elapsed().ok())
            .is_some_and(|age| age > STALE_AFTER);
        if dead || old {
            let _ = fs::remove_dir_all(entry.path());
        }
    }
}

/// Whether process `pid` runs on this host (Linux's /proc; elsewhere every process counts as
/// alive, so only the age rule removes folders).
fn process_alive(pid: u32) -> bool {
    if pid == std::process::id() {
        return true;
    }
    if !Path::new("/proc/self").exists() {
        return true;
    }
    Path::new(&format!("/proc/{pid}")).exists()
}

/// The host's name: Linux's /proc/sys/kernel/hostname, else `HOSTNAME`, else "localhost"
/// (std has no portable call, and a crate for one line of /proc is not worth it).
#[must_use]
pub fn host_name() -> String {
    let name = fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|s| s.trim().to_owned())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "localhost".to_owned());
    // The name goes into a folder name, before a '-pid' suffix.
    name.chars()
        .map(|c| if c == '/' || c == '\\' { '_' } else { c })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn publishes_whole_files_and_cleans_up() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path();
        // A dead process of this host left a folder with a half-written file.
        let dead = out.join(STAGING).join("testhost-4000000000");
        fs::create_dir_all(&dead).unwrap();
        fs::write(dead.join("0.png"), b"half").unwrap();
        let other = out.join(STAGING).join("otherhost-1");
        fs::create_dir_all(&other).unwrap();

        let staging = Staging::create(out, "testhost").unwrap();
        assert!(!dead.exists(), "a dead process's folder is removed");
        assert!(other.exists(), "another host's recent folder is kept");
        let target = out.join("a/b/c.png");
        staging.publish(&target, b"whole").unwrap();
        assert_eq!(fs::read(&target).unwrap(), b"whole");
        staging.publish(&target, b"again").unwrap();
        assert_eq!(fs::read(&target).unwrap(), b"again");
        let own = out
            .join(STAGING)
            .join(format!("testhost-{}", std::process::id()));
        assert_eq!(
            fs::read_dir(&own).unwrap().count(),
            0,
            "nothing staged is left"
        );
        staging.remove();
        assert!(!own.exists());
        assert!(other.exists());
    }

    #[test]
    fn liveness_and_host() {
        assert!(process_alive(std::process::id()));
        if Path::new("/proc/self").exists() {
            assert!(!process_alive(4_000_000_000));
        }
        let host = host_name();
        assert!(!host.is_empty() && !host.contains('/'));
    }
}
