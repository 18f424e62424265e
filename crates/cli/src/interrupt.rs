//! SIGINT: exit 130 at once, leaving no partial or staging file behind.
//!
//! The handler runs on its own thread. It takes the lock that the write phase holds for its whole
//! duration ([`lock`]), so it never exits while an output is half written; then it removes whatever
//! staging files are listed and exits. A render in progress is simply abandoned (it writes nothing).

use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard, PoisonError};

use crate::error::EXIT_INTERRUPTED;

/// Staging files of the write phase in progress (empty outside it).
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Installs the SIGINT handler. Failing to install it is not fatal: the default action (terminate)
/// also leaves no staging file in the common case, only without the cleanup guarantee.
pub fn install() {
    let _ = ctrlc::set_handler(|| {
        let pending = lock();
        for path in pending.iter() {
            let _ = std::fs::remove_file(path);
        }
        eprintln!("\rillum: interrupted");
        std::process::exit(EXIT_INTERRUPTED);
    });
}

/// The write phase's lock and its list of staging files to remove if interrupted.
pub fn lock() -> MutexGuard<'static, Vec<PathBuf>> {
    PENDING.lock().unwrap_or_else(PoisonError::into_inner)
}
