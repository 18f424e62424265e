//! Polygon meshes, vertex normals by cross products, builtin shapes, OBJ and glTF loading.
//!
//! Everything about geometry before it reaches the rasterizer:
//! - [`Mesh`]: positions, faces of any length in a flat index buffer, optional per-vertex normals,
//!   texture coordinates and colours, a material per face;
//! - normals by the lecture's formulas: [`Mesh::face_normal`] (the Newell sum) and
//!   [`Mesh::smooth_normals`] (the sum of corner cross products over welded positions);
//! - [`Mesh::triangulate`] (fans for convex faces, ear clipping for concave ones);
//! - [`shapes`]: sphere, cube, plane, torus, grid and the Utah teapot with exact tessellations;
//! - [`load`]: OBJ/MTL (feature `obj`) and glTF 2.0 (feature `gltf`) into a [`Model`].
//!
//! Both loader features are on by default; `default-features = false` leaves only glam, rayon
//! and thiserror. Conventions: right-handed, Y up, faces counter-clockwise seen from outside.
//!
//! ```
//! use illum_mesh::shapes;
//! let sphere = shapes::sphere(32).unwrap().with_smooth_normals();
//! let n = sphere.normals.as_ref().unwrap();
//! assert!((n[0] - glam::Vec3::Y).length() < 1e-6);
//! ```

mod error;
mod mesh;
mod model;
pub mod shapes;
mod teapot_data;

#[cfg(feature = "gltf")]
mod gltf_load;
#[cfg(feature = "obj")]
mod obj;

pub use error::MeshError;
pub use mesh::{Aabb, FALLBACK_NORMAL, Mesh, Transform, Triangulation, WeldMap};
pub use model::{
    AlphaMode, GltfMaterial, ImageSource, LoadOptions, Model, ModelCamera, ModelLight,
    ModelLightKind, ModelMaterial, MtlMaterial, TextureRef, Wrap, load,
};

#[cfg(feature = "gltf")]
pub use gltf_load::load_gltf;
#[cfg(feature = "obj")]
pub use obj::load_obj;
