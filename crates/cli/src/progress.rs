//! Progress on stderr for work that passes about a second, only when stderr is a terminal: a
//! spinner, or a bar once the work reports how far it is (the path tracer counts rows).

use std::io::IsTerminal;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::thread::JoinHandle;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// How long work runs before the progress line appears.
const DELAY: Duration = Duration::from_secs(1);
/// How often the line is redrawn.
const TICK: Duration = Duration::from_millis(100);

/// A progress line that shows itself after [`DELAY`]; dropping it (or [`Progress::finish`])
/// clears it.
pub struct Progress {
    done: Option<mpsc::Sender<()>>,
    thread: Option<JoinHandle<()>>,
    /// Work done and total, packed as `done << 32 | total`, so one atomic load sees a consistent pair.
    counts: Arc<AtomicU64>,
}

impl Progress {
    /// Starts the clock for `message`; silent when stderr is not a terminal.
    pub fn start(message: String) -> Self {
        let counts = Arc::new(AtomicU64::new(0));
        if !std::io::stderr().is_terminal() {
            return Self {
                done: None,
                thread: None,
                counts,
            };
        }
        let (tx, rx) = mpsc::channel::<()>();
        let shared = Arc::clone(&counts);
        let thread = std::thread::spawn(move || {
            if rx.recv_timeout(DELAY) != Err(RecvTimeoutError::Timeout) {
                return;
            }
            // Count the second already spent before the line appeared.
            let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr())
                .with_elapsed(DELAY)
                .with_message(message);
            let mut showing_bar = false;
            apply_style(&bar, "{spinner} {msg} {elapsed}");
            loop {
                let packed = shared.load(Ordering::Relaxed);
                let (done, total) = (packed >> 32, packed & u64::from(u32::MAX));
                if total > 0 {
                    if !showing_bar {
                        apply_style(&bar, "{msg} [{bar:30}] {percent}% {elapsed} (eta {eta})");
                        showing_bar = true;
                    }
                    bar.set_length(total);
                    bar.set_position(done);
                } else {
                    bar.tick();
                }
                if rx.recv_timeout(TICK) != Err(RecvTimeoutError::Timeout) {
                    break;
                }
            }
            bar.finish_and_clear();
        });
        Self {
            done: Some(tx),
            thread: Some(thread),
            counts,
        }
    }

    /// Records that `done` of `total` units of work are finished; cheap enough to call per row.
    pub fn update(&self, done: usize, total: usize) {
        let clamp = |n: usize| {
            u64::try_from(n)
                .unwrap_or(u64::MAX)
                .min(u64::from(u32::MAX))
        };
        self.counts
            .store(clamp(done) << 32 | clamp(total), Ordering::Relaxed);
    }

    /// Stops and clears the progress line.
    pub fn finish(mut self) {
        self.stop();
    }

    fn stop(&mut self) {
        drop(self.done.take());
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

fn apply_style(bar: &ProgressBar, template: &str) {
    if let Ok(style) = ProgressStyle::with_template(template) {
        bar.set_style(style.progress_chars("=> "));
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.stop();
    }
}
