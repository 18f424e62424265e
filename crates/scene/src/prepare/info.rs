//! What `illum info` reports of a prepared scene: counts, bounds, and the materials, lights and
//! cameras chosen, each with its name.

use std::fmt;

use illum_lighting::{Light, Material};
use illum_mesh::Aabb;
use illum_raster::Camera;

/// A material of the prepared scene, for `illum info`.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialInfo {
    /// The object (0-based) that uses it.
    pub object: usize,
    /// Its name in the file, `scene` for an object's `material`, `default` otherwise.
    pub name: String,
    /// The coefficients used.
    pub material: Material,
}

/// A light of the prepared scene.
#[derive(Clone, Debug, PartialEq)]
pub struct LightInfo {
    /// `light 1` for scene lights, the file's name for KHR lights, `rig key` etc. for the rig.
    pub name: String,
    /// The light used.
    pub light: Light,
}

/// A camera found in a model file.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraInfo {
    /// Its name in the file, or `camera <index>`.
    pub name: String,
    /// As a look-at camera in world space.
    pub camera: Camera,
}

/// What `illum info` prints: counts, bounds, materials, lights and cameras.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneInfo {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Supersampling per axis.
    pub samples: u32,
    /// Number of objects.
    pub objects: usize,
    /// Number of vertices over all objects.
    pub vertices: usize,
    /// Triangles after triangulation.
    pub triangles: usize,
    /// Source polygons.
    pub polygons: usize,
    /// World-space bounds of all objects.
    pub bounds: Aabb,
    /// Materials per object.
    pub materials: Vec<MaterialInfo>,
    /// Lights used.
    pub lights: Vec<LightInfo>,
    /// Cameras found in model files.
    pub cameras: Vec<CameraInfo>,
    /// The camera used.
    pub camera: Camera,
    /// Where the camera comes from: `scene`, `file: <name>` or `automatic`.
    pub camera_source: String,
    /// What the loaders and the material mapping skipped or approximated, one sentence each.
    pub notes: Vec<String>,
}

impl fmt::Display for SceneInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "image: {}x{}, {} samples per axis",
            self.width, self.height, self.samples
        )?;
        writeln!(
            f,
            "objects: {}, vertices: {}, polygons: {}, triangles: {}",
            self.objects, self.vertices, self.polygons, self.triangles
        )?;
        writeln!(f, "bounds: {} .. {}", self.bounds.min, self.bounds.max)?;
        writeln!(f, "materials: {}", self.materials.len())?;
        for m in &self.materials {
            let mat = &m.material;
            writeln!(
                f,
                "  object {} {}: ka {} kd {} ks {} n {}",
                m.object + 1,
                m.name,
                mat.ka,
                mat.kd,
                mat.ks,
                mat.n
            )?;
        }
        writeln!(f, "lights: {}", self.lights.len())?;
        for l in &self.lights {
            writeln!(f, "  {}: {:?}", l.name, l.light)?;
        }
        writeln!(f, "cameras in files: {}", self.cameras.len())?;
        for c in &self.cameras {
            writeln!(
                f,
                "  {}: eye {} target {} fov_y {}",
                c.name, c.camera.eye, c.camera.target, c.camera.fov_y_deg
            )?;
        }
        for n in &self.notes {
            writeln!(f, "note: {n}")?;
        }
        let c = &self.camera;
        write!(
            f,
            "camera ({}): eye {} target {} up {} fov_y {} near {} far {}",
            self.camera_source, c.eye, c.target, c.up, c.fov_y_deg, c.near, c.far
        )
    }
}
