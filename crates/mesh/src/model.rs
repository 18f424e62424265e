//! What a file gives: world-space geometry, materials, cameras and lights.

use std::path::{Path, PathBuf};

use glam::Vec3;

use crate::{ExtraAttributes, Mesh, MeshError, NormalMap, OcclusionMap, TextureTransform};

/// What a file gives: geometry in world space (node transforms applied) with per-face material indices.
///
/// Face material `k` indexes [`Model::materials`]; every face's material exists.
#[derive(Clone, Debug, Default)]
pub struct Model {
    /// All geometry, in world space.
    pub mesh: Mesh,
    /// Tangents and the second UV set of `mesh`'s vertices, where the file gives them.
    pub extra_attributes: ExtraAttributes,
    /// The materials the faces refer to.
    pub materials: Vec<ModelMaterial>,
    /// Perspective cameras found in the file.
    pub cameras: Vec<ModelCamera>,
    /// Punctual lights found in the file.
    pub lights: Vec<ModelLight>,
    /// Things the loader read but skipped (points and lines primitives, orthographic cameras, ...),
    /// one short sentence each, for the caller to show or ignore.
    pub notes: Vec<String>,
}

/// Limits for loading untrusted files.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LoadOptions {
    /// More triangles than this is an error, raised before the big allocations. Default 50,000,000.
    pub max_triangles: usize,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            max_triangles: 50_000_000,
        }
    }
}

/// A material as the file format describes it, for the scene crate to map.
#[derive(Clone, Debug, PartialEq)]
// A model has a handful of materials, each built once: the size of the glTF variant costs
// nothing worth a box (and a box would change every match on it).
#[allow(clippy::large_enum_variant)]
pub enum ModelMaterial {
    /// From an OBJ's MTL library.
    Mtl(MtlMaterial),
    /// From a glTF file.
    Gltf(GltfMaterial),
}

/// An MTL material; fields absent from the file are `None`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MtlMaterial {
    /// `newmtl` name (`"default"` for the material given to faces without one).
    pub name: String,
    /// `Ka`, ambient reflectance.
    pub ka: Option<[f32; 3]>,
    /// `Kd`, diffuse reflectance.
    pub kd: Option<[f32; 3]>,
    /// `Ks`, specular reflectance.
    pub ks: Option<[f32; 3]>,
    /// `Ke`, emission.
    pub ke: Option<[f32; 3]>,
    /// `Ns`, specular exponent.
    pub ns: Option<f32>,
    /// `d`, dissolve (opacity); `1 - Tr` when the file gives only `Tr` (transparency).
    pub d: Option<f32>,
    /// `illum`, the illumination model number.
    pub illum: Option<u8>,
    /// `map_Kd`, resolved against the OBJ's folder.
    pub map_kd: Option<PathBuf>,
}

/// A glTF metallic-roughness material as the file gives it.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfMaterial {
    /// Its name.
    pub name: Option<String>,
    /// `baseColorFactor`, linear RGBA.
    pub base_color: [f32; 4],
    /// `baseColorTexture`.
    pub base_color_texture: Option<TextureRef>,
    /// `metallicFactor`.
    pub metallic: f32,
    /// `roughnessFactor`.
    pub roughness: f32,
    /// `metallicRoughnessTexture`: linear data, blue = metallic and green = roughness, each
    /// multiplying its factor.
    pub metallic_roughness_texture: Option<TextureRef>,
    /// `emissiveFactor` (times `KHR_materials_emissive_strength` when present).
    pub emissive: [f32; 3],
    /// `emissiveTexture`: sRGB, multiplying `emissive`.
    pub emissive_texture: Option<TextureRef>,
    /// `normalTexture` with its `scale`.
    pub normal_texture: Option<NormalMap>,
    /// `occlusionTexture` with its `strength`.
    pub occlusion_texture: Option<OcclusionMap>,
    /// KHR_materials_unlit: the colour is `baseColor` (times texture and vertex colour), no
    /// lighting.
    pub unlit: bool,
    /// `alphaMode`.
    pub alpha_mode: AlphaMode,
    /// `alphaCutoff` (0.5 unless given).
    pub alpha_cutoff: f32,
    /// `doubleSided`.
    pub double_sided: bool,
}

impl Default for GltfMaterial {
    /// The glTF default material: white, fully metallic and rough, opaque, single-sided.
    fn default() -> Self {
        Self {
            name: None,
            base_color: [1.0; 4],
            base_color_texture: None,
            metallic: 1.0,
            roughness: 1.0,
            metallic_roughness_texture: None,
            emissive: [0.0; 3],
            emissive_texture: None,
            normal_texture: None,
            occlusion_texture: None,
            unlit: false,
            alpha_mode: AlphaMode::Opaque,
            alpha_cutoff: 0.5,
            double_sided: false,
        }
    }
}

/// A texture: the image and how it is sampled.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureRef {
    /// Where the pixels are.
    pub image: ImageSource,
    /// Which `TEXCOORD_n` set, after KHR_texture_transform's override (set 0 is
    /// [`Mesh::uvs`], set 1 [`ExtraAttributes::uvs1`]).
    pub tex_coord: u32,
    /// KHR_texture_transform, applied to the coordinates before sampling.
    pub transform: Option<TextureTransform>,
    /// Wrapping along u.
    pub wrap_s: Wrap,
    /// Wrapping along v.
    pub wrap_t: Wrap,
}

/// An image file or encoded image bytes.
#[derive(Clone, Debug, PartialEq)]
pub enum ImageSource {
    /// A file, resolved against the model's folder.
    Path(PathBuf),
    /// Encoded bytes (PNG, JPEG, ...) from a data URI or a buffer view.
    Bytes {
        /// The encoded file.
        data: Vec<u8>,
        /// Its MIME type when given.
        mime: Option<String>,
    },
}

/// Texture wrapping mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    /// Tile.
    Repeat,
    /// Clamp to the edge texel.
    ClampToEdge,
    /// Tile, mirroring every other copy.
    MirroredRepeat,
}

/// glTF alpha mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AlphaMode {
    /// Alpha ignored.
    Opaque,
    /// Alpha tested against the cutoff.
    Mask,
    /// Alpha blended.
    Blend,
}

/// A perspective camera from the file, in world space.
///
/// glTF cameras look down their node's -Z with +Y up; `forward` and `up` are those axes mapped
/// through the node's world matrix and normalized.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelCamera {
    /// Its name.
    pub name: Option<String>,
    /// Position.
    pub eye: Vec3,
    /// Unit view direction.
    pub forward: Vec3,
    /// Unit up vector.
    pub up: Vec3,
    /// Vertical field of view in degrees.
    pub yfov_deg: f32,
    /// Width / height when the file gives it.
    pub aspect: Option<f32>,
    /// Near plane distance.
    pub znear: f32,
    /// Far plane distance (`None`: infinite).
    pub zfar: Option<f32>,
}

/// A KHR_lights_punctual light in world space, as the file gives it (candela / lux, radians).
#[derive(Clone, Debug, PartialEq)]
pub struct ModelLight {
    /// Its name.
    pub name: Option<String>,
    /// Point, directional or spot.
    pub kind: ModelLightKind,
    /// Linear RGB colour.
    pub color: [f32; 3],
    /// Intensity: candela (point, spot) or lux (directional).
    pub intensity: f32,
    /// Range of influence (`None`: infinite).
    pub range: Option<f32>,
    /// Position (meaningless for directional lights).
    pub position: Vec3,
    /// Unit direction the light shines along: the node's -Z in world space.
    pub direction: Vec3,
}

/// The kind of a punctual light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ModelLightKind {
    /// Shines in all directions.
    Point,
    /// Parallel light along `direction`.
    Directional,
    /// A cone around `direction`; angles in radians from the axis.
    Spot {
        /// Full intensity inside this angle.
        inner_cone: f32,
        /// Zero intensity outside this angle.
        outer_cone: f32,
    },
}

/// Loads `.obj`, `.gltf` or `.glb` by extension (case-insensitive).
///
/// ```no_run
/// let model = illum_mesh::load("bunny.obj".as_ref(), &illum_mesh::LoadOptions::default())?;
/// println!("{} triangles", model.mesh.triangle_count());
/// # Ok::<(), illum_mesh::MeshError>(())
/// ```
pub fn load(path: &Path, options: &LoadOptions) -> Result<Model, MeshError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let _ = options;
    match ext.as_deref() {
        #[cfg(feature = "obj")]
        Some("obj") => crate::load_obj(path, options),
        #[cfg(feature = "gltf")]
        Some("gltf" | "glb") => crate::load_gltf(path, options),
        _ => Err(MeshError::UnsupportedFormat {
            path: path.to_path_buf(),
        }),
    }
}

/// Reads a whole file, naming it in the error.
#[cfg(any(feature = "obj", feature = "gltf"))]
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>, MeshError> {
    std::fs::read(path).map_err(|source| MeshError::Io {
        path: path.to_path_buf(),
        source,
    })
}
