//! The one error type of the crate.

use std::path::PathBuf;

/// Everything that can go wrong building, checking or loading a mesh.
///
/// Each variant names the place: the file (for loaders), the face, vertex, line, accessor or
/// buffer, so that a user can find the culprit without a debugger.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// A face refers to a vertex that does not exist.
    #[error("face {face}: index {index} out of range ({vertex_count} vertices)")]
    IndexOutOfRange {
        /// Face number (0-based).
        face: usize,
        /// The offending index (0-based).
        index: u32,
        /// Number of vertices in the mesh.
        vertex_count: usize,
    },
    /// A face with fewer than three corners.
    #[error("face {face}: {corners} corners (at least 3 needed)")]
    FaceTooSmall {
        /// Face number (0-based).
        face: usize,
        /// Its corner count.
        corners: usize,
    },
    /// A vertex position with a NaN or infinite coordinate.
    #[error("vertex {vertex}: position {position:?} is not finite")]
    NonFinitePosition {
        /// Vertex number (0-based).
        vertex: usize,
        /// The position as stored.
        position: [f32; 3],
    },
    /// A per-vertex attribute whose length differs from the vertex count.
    #[error("{attribute}: {len} values for {expected} vertices")]
    AttributeLength {
        /// `normals`, `uvs`, `colors` or `face_materials`.
        attribute: &'static str,
        /// Its length.
        len: usize,
        /// The length it should have.
        expected: usize,
    },
    /// Face offsets that do not start at 0, decrease, or do not end at the index count.
    #[error("face offsets: {0}")]
    BadOffsets(String),
    /// A shape parameter outside its allowed range.
    #[error("{shape}: {parameter} = {value} outside {min}..={max}")]
    InvalidParameter {
        /// The shape (`sphere`, `torus`, ...).
        shape: &'static str,
        /// The parameter name.
        parameter: &'static str,
        /// The value given.
        value: u64,
        /// Smallest allowed value.
        min: u64,
        /// Largest allowed value.
        max: u64,
    },
    /// A file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The file extension is not one of `.obj`, `.gltf`, `.glb` (or its loader is not compiled in).
    #[error("{}: unsupported file type (expected .obj, .gltf or .glb with the matching feature)", path.display())]
    UnsupportedFormat {
        /// The file.
        path: PathBuf,
    },
    /// An OBJ/MTL parse error; `line` is 1-based when known.
    #[error("{}{}: {message}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    Obj {
        /// The file.
        path: PathBuf,
        /// 1-based line number, when it could be found.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// A glTF error; `element` names the JSON element (`accessor 3`, `buffer 0`, `node 2`, ...).
    #[error("{}: {element}: {message}", path.display())]
    Gltf {
        /// The file.
        path: PathBuf,
        /// The element (`accessor 3`, `buffer 0`, `mesh 1 primitive 0`, ...).
        element: String,
        /// What is wrong.
        message: String,
    },
    /// The glTF file lists required extensions that this loader does not implement.
    #[error("{}: unsupported required extensions: {}", path.display(), extensions.join(", "))]
    UnsupportedExtensions {
        /// The file.
        path: PathBuf,
        /// Every unsupported name in `extensionsRequired`.
        extensions: Vec<String>,
    },
    /// The file holds more triangles than [`LoadOptions::max_triangles`](crate::LoadOptions) allows.
    #[error("{}: {count} triangles exceed the limit of {limit}", path.display())]
    TooManyTriangles {
        /// The file.
        path: PathBuf,
        /// Triangles the file would produce.
        count: usize,
        /// The limit.
        limit: usize,
    },
    /// A mesh check ([`Mesh::validate`](crate::Mesh::validate)) failed on a loaded file.
    #[error("{}: {source}", path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// The mesh error.
        source: Box<MeshError>,
    },
}
