//! The command's errors and their exit codes.

use std::fmt;
use std::path::PathBuf;

use illum_image::ImageError;
use illum_scene::SceneError;

/// Exit code for bad usage or bad input (clap uses the same for its usage errors).
pub const EXIT_USAGE: i32 = 2;
/// Exit code for I/O failures (unreadable input, unwritable output).
pub const EXIT_IO: i32 = 1;
/// Exit code after SIGINT (128 + 2, as shells report it).
pub const EXIT_INTERRUPTED: i32 = 130;

/// Everything that ends a run early. Each variant's `Display` is one line that names the file.
#[derive(Debug)]
pub enum CliError {
    /// Bad usage or input found by the command itself (an output path, a limit).
    Usage(String),
    /// The scene or model could not be loaded, prepared or rendered.
    Scene(SceneError),
    /// An output could not be written.
    Write {
        /// The output the user asked for.
        path: PathBuf,
        /// What went wrong.
        source: ImageError,
    },
    /// Another I/O failure on a named path.
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
    /// The worker thread pool could not be built.
    Threads(String),
}

impl CliError {
    /// The process exit code: 2 for bad usage or input, 1 for I/O failures.
    #[must_use]
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Usage(_) => EXIT_USAGE,
            Self::Scene(e) if !e.is_io() => EXIT_USAGE,
            Self::Scene(_) | Self::Write { .. } | Self::Io { .. } | Self::Threads(_) => EXIT_IO,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Usage(message) | Self::Threads(message) => f.write_str(message),
            Self::Scene(e) => write!(f, "{e}"),
            Self::Write { path, source } => {
                let text = source.to_string();
                // The image crate's messages name the path already; name it only where they do not.
                if text.contains(&path.display().to_string()) {
                    f.write_str(&text)
                } else {
                    write!(f, "{}: {text}", path.display())
                }
            }
            Self::Io { path, source } => write!(f, "{}: {source}", path.display()),
        }
    }
}

impl From<SceneError> for CliError {
    fn from(e: SceneError) -> Self {
        Self::Scene(e)
    }
}

/// Squeezes a possibly multi-line message onto one line (the error contract is one line on stderr).
#[must_use]
pub fn one_line(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    for (i, line) in message
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .enumerate()
    {
        if i > 0 {
            out.push_str("; ");
        }
        out.push_str(line);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_line_joins_lines() {
        assert_eq!(one_line("a\n  b\n\nc  "), "a; b; c");
        assert_eq!(one_line("single"), "single");
    }

    #[test]
    fn exit_codes() {
        assert_eq!(CliError::Usage("x".into()).exit_code(), 2);
        let io = CliError::Io {
            path: "a".into(),
            source: std::io::Error::other("boom"),
        };
        assert_eq!(io.exit_code(), 1);
        assert_eq!(io.to_string(), "a: boom");
    }
}
