//! A scratch folder per fuzzing process, for the loaders that read files.

use std::path::PathBuf;
use std::sync::OnceLock;

/// `/dev/shm/illum-fuzz-<pid>` (or the same under the temp folder), created once.
pub fn scratch() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let base = if std::path::Path::new("/dev/shm").is_dir() {
            PathBuf::from("/dev/shm")
        } else {
            std::env::temp_dir()
        };
        let dir = base.join(format!("illum-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("scratch folder");
        dir
    })
}
