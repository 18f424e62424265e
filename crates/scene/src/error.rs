//! The one error type of the crate: every variant names the file and, where it is known, the place.

use std::fmt;
use std::path::{Path, PathBuf};

/// A 1-based line and column in a scene file (columns count characters, not bytes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Place {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1, in characters.
    pub column: usize,
}

impl Place {
    /// The line and column of byte offset `offset` in `text` (clamped to the text, and to a
    /// character boundary, so any offset is safe).
    #[must_use]
    pub fn from_offset(text: &str, offset: usize) -> Self {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &text[..offset];
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        Self {
            line: before.matches('\n').count() + 1,
            column: before[line_start..].chars().count() + 1,
        }
    }
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

/// Why a scene could not be loaded, prepared or rendered.
///
/// The message is one line that starts with the file, then the place where there is one:
/// `scene.toml:12:8: unknown shading mode "gourad", expected flat, gouraud or phong`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SceneError {
    /// Bad input at a known place of the scene file: TOML syntax, a wrong type, an unknown key or
    /// a value out of range.
    #[error("{}:{place}: {message}", file.display())]
    Invalid {
        /// The scene file.
        file: PathBuf,
        /// Where in it.
        place: Place,
        /// What is wrong.
        message: String,
    },
    /// Bad input where no place in the scene file applies (an override, a model without normals).
    #[error("{}: {message}", file.display())]
    Input {
        /// The scene (or model) file.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file that failed.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// A mesh could not be built or loaded; `prefix` names the scene file and the object's place.
    #[error("{prefix}{source}")]
    Mesh {
        /// `scene.toml:14:8: ` (empty when the scene is the model itself, whose error names it).
        prefix: String,
        /// The mesh crate's error, which names the model file and the element.
        #[source]
        source: illum_mesh::MeshError,
    },
    /// The rasterizer refused the frame.
    #[error("{}: {source}", file.display())]
    Raster {
        /// The scene file.
        file: PathBuf,
        /// The rasterizer's error.
        #[source]
        source: illum_raster::RasterError,
    },
}

impl SceneError {
    /// True for I/O failures (a missing or unreadable file): the CLI exits 1 for these and 2 for bad input.
    #[must_use]
    pub fn is_io(&self) -> bool {
        match self {
            Self::Io { .. } => true,
            Self::Mesh { source, .. } => mesh_error_is_io(source),
            _ => false,
        }
    }

    pub(crate) fn invalid(
        file: &Path,
        text: &str,
        offset: usize,
        message: impl Into<String>,
    ) -> Self {
        Self::Invalid {
            file: file.to_path_buf(),
            place: Place::from_offset(text, offset),
            message: message.into(),
        }
    }

    pub(crate) fn input(file: &Path, message: impl Into<String>) -> Self {
        Self::Input {
            file: file.to_path_buf(),
            message: message.into(),
        }
    }
}

fn mesh_error_is_io(error: &illum_mesh::MeshError) -> bool {
    match error {
        illum_mesh::MeshError::Io { .. } => true,
        illum_mesh::MeshError::InFile { source, .. } => mesh_error_is_io(source),
        _ => false,
    }
}
