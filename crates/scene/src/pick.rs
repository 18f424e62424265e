//! Picking: the surface under a pixel, found by a ray through the pixel's centre against the
//! scene's world-space triangles, with the normal and position interpolated as the rasterizer
//! interpolates them.
//!
//! [`Picker`] rebuilds the scene's geometry the way [`Prepared::new`] does (the builtin shapes or
//! the model files, the object transforms, the normals mode, triangulation, the object or file
//! materials) and puts a [`TriangleBvh`] over it. Not reproduced: faces that a glTF material
//! hides (alpha mode MASK with a constant alpha under the cutoff, or the texels a texture masks
//! out) and the mean of a metallic-roughness texture (a picked glTF material uses its factors).

use std::collections::HashMap;
use std::path::PathBuf;

use glam::{Vec2, Vec3, Vec4Swizzles};
use illum_lighting::Material;
use illum_mesh::{LoadOptions, Mesh, Model, ModelMaterial, shapes};
use illum_raster::{Interpolation, Settings};
use illum_trace::{PathCamera, Ray, TriangleBvh};

use crate::prepare::material::{gltf_material, mtl_material};
use crate::spec::{Builtin, MeshSource, NormalsMode, default_material};
use crate::{Prepared, Scene, SceneError};

/// One corner of a picked polygon or triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Corner {
    /// World-space position.
    pub position: Vec3,
    /// Unit vertex normal (the rasterizer's, after the normals mode).
    pub normal: Vec3,
    /// Window position in pixels: x right, y down, `(0, 0)` the image's top-left corner.
    pub window: Vec2,
}

/// The surface under one pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Pick {
    /// The object's index in the scene.
    pub object: usize,
    /// The source polygon's index in the object's mesh.
    pub face: usize,
    /// Where the ray through the pixel's centre meets the surface.
    pub hit: Vec3,
    /// The weights of the triangle's three corners at the pixel's centre, as the rasterizer
    /// interpolates: the ray's barycentrics (perspective-correct), or the window-space
    /// barycentrics of the projected corners (screen-linear).
    pub weights: [f32; 3],
    /// `sum w_i p_i`: the position Phong shading evaluates the model at.
    pub position: Vec3,
    /// `normalize(sum w_i n_i)`: the normal Phong shading evaluates the model with.
    pub normal: Vec3,
    /// The source polygon's face normal (flat shading's normal).
    pub face_normal: Vec3,
    /// The mean of the source polygon's corners (flat shading's point).
    pub centroid: Vec3,
    /// The triangle's corners, in the order of `weights`.
    pub triangle: [Corner; 3],
    /// The source polygon's corners, in order.
    pub polygon: Vec<Corner>,
    /// The polygon's material.
    pub material: Material,
}

/// One object's world-space geometry.
struct Part {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    source_face: Vec<u32>,
    mesh: Mesh,
    face_normals: Vec<Vec3>,
    face_centroids: Vec<Vec3>,
    face_materials: Vec<u32>,
    materials: Vec<Material>,
}

/// The scene's triangles in a BVH, with what a pick reports about each.
pub struct Picker {
    parts: Vec<Part>,
    /// For each BVH triangle: its object and its index among the object's triangles.
    owners: Vec<(u32, u32)>,
    bvh: TriangleBvh,
    camera: PathCamera,
    view_projection: glam::Mat4,
    settings: Settings,
}

impl std::fmt::Debug for Picker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Picker")
            .field("triangles", &self.owners.len())
            .finish_non_exhaustive()
    }
}

fn builtin_mesh(b: Builtin, segments: u32) -> Result<Mesh, illum_mesh::MeshError> {
    match b {
        Builtin::Sphere => shapes::sphere(segments),
        Builtin::Cube => Ok(shapes::cube()),
        Builtin::Torus => shapes::torus(segments),
        Builtin::Plane => Ok(shapes::plane()),
        Builtin::Teapot => shapes::teapot(segments),
        Builtin::Grid => shapes::grid(segments, segments),
    }
}

/// One object of `scene` in world space, as `Prepared::new` builds it.
fn part(
    scene: &Scene,
    index: usize,
    cache: &mut HashMap<PathBuf, Model>,
) -> Result<Part, SceneError> {
    let spec = &scene.objects[index];
    let mesh_err = |source| SceneError::Mesh {
        prefix: format!("{}: object {}: ", scene.origin.display(), index + 1),
        source,
    };
    let (mut mesh, model) = match &spec.mesh {
        MeshSource::Builtin(b) => (builtin_mesh(*b, spec.segments).map_err(mesh_err)?, None),
        MeshSource::File(path) => {
            if !cache.contains_key(path) {
                let model = illum_mesh::load(path, &LoadOptions::default()).map_err(mesh_err)?;
                cache.insert(path.clone(), model);
            }
            let model = &cache[path];
            (model.mesh.clone(), Some(model))
        }
    };
    mesh.validate().map_err(mesh_err)?;
    mesh.transform(spec.transform.matrix());
    let is_file = matches!(spec.mesh, MeshSource::File(_));
    mesh = match spec.normals {
        NormalsMode::Auto | NormalsMode::File if is_file && mesh.normals.is_some() => mesh,
        NormalsMode::Face => mesh.with_face_normals(),
        _ => mesh.with_smooth_normals(),
    };
    let normals: Vec<Vec3> = mesh
        .normals
        .take()
        .unwrap_or_default()
        .into_iter()
        .map(Vec3::normalize_or_zero)
        .collect();
    let (face_materials, materials) = if let Some(m) = spec.material {
        (vec![0; mesh.face_count()], vec![m])
    } else {
        let mut materials: Vec<Material> = model
            .map(|m| {
                m.materials
                    .iter()
                    .map(|m| match m {
                        ModelMaterial::Mtl(m) => mtl_material(m),
                        ModelMaterial::Gltf(g) => gltf_material(g, None),
                    })
                    .collect()
            })
            .unwrap_or_default();
        let face_materials = mesh.face_materials().to_vec();
        let needed = face_materials.iter().max().map_or(1, |&m| m as usize + 1);
        if materials.len() < needed {
            materials.resize(needed, default_material());
        }
        (face_materials, materials)
    };
    let t = mesh.triangulate();
    Ok(Part {
        positions: mesh.positions.clone(),
        normals,
        triangles: t.triangles,
        source_face: t.source_face,
        face_normals: mesh.face_normals(),
        face_centroids: mesh.face_centroids(),
        face_materials,
        materials,
        mesh,
    })
}

impl Picker {
    /// The geometry of `scene` seen through the camera and frame settings of `prepared` (which
    /// must have been prepared from the same scene).
    pub fn new(scene: &Scene, prepared: &Prepared) -> Result<Self, SceneError> {
        let origin = &scene.origin;
        let mut cache = HashMap::new();
        let parts = (0..scene.objects.len())
            .map(|i| part(scene, i, &mut cache))
            .collect::<Result<Vec<_>, _>>()?;
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        let mut owners = Vec::new();
        for (i, p) in parts.iter().enumerate() {
            let base = positions.len() as u32;
            positions.extend_from_slice(&p.positions);
            triangles.extend(p.triangles.iter().map(|t| t.map(|v| v + base)));
            owners.extend((0..p.triangles.len() as u32).map(|t| (i as u32, t)));
        }
        let to_error = |e: illum_trace::TraceError| SceneError::input(origin, e.to_string());
        let bvh = TriangleBvh::new(&positions, &triangles).map_err(to_error)?;
        let settings = *prepared.settings();
        let aspect = settings.width as f32 / settings.height as f32;
        let view_projection = prepared.camera().view_projection(aspect);
        let camera = PathCamera::new(
            prepared.camera().eye,
            view_projection,
            settings.width,
            settings.height,
        )
        .map_err(to_error)?;
        Ok(Self {
            parts,
            owners,
            bvh,
            camera,
            view_projection,
            settings,
        })
    }

    /// The window position of a world point: `clip = VP p`, `x = (ndc_x + 1) / 2 W`,
    /// `y = (1 - ndc_y) / 2 H` (the rasterizer's viewport transform; y down).
    #[must_use]
    pub fn window(&self, p: Vec3) -> Vec2 {
        let clip = self.view_projection * p.extend(1.0);
        let ndc = clip.xy() / clip.w;
        Vec2::new(
            (ndc.x + 1.0) * 0.5 * self.settings.width as f32,
            (1.0 - ndc.y) * 0.5 * self.settings.height as f32,
        )
    }

    /// The surface the rasterizer draws at pixel `(x, y)` (row 0 on top), or `None` where the
    /// ray through the pixel's centre `(x + 0.5, y + 0.5)` meets nothing. With back-face culling
    /// (the scene's default) a triangle seen from behind is passed through, as the rasterizer
    /// does not draw it.
    #[must_use]
    pub fn pick(&self, x: u32, y: u32) -> Option<Pick> {
        if x >= self.settings.width || y >= self.settings.height {
            return None;
        }
        let centre = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
        let mut ray = self.camera.ray(centre.x, centre.y);
        let hit = loop {
            let hit = self.bvh.closest_hit(&ray)?;
            if !self.settings.cull_backfaces || hit.normal.dot(ray.direction) < 0.0 {
                break hit;
            }
            // A back face: look past it.
            ray = Ray::segment(
                ray.origin,
                ray.direction,
                hit.t * (1.0 + 1e-6) + 1e-6,
                f32::INFINITY,
            );
        };
        let (object, local) = self.owners[hit.triangle as usize];
        let part = &self.parts[object as usize];
        let tri = part.triangles[local as usize];
        let face = part.source_face[local as usize] as usize;
        let corner = |v: u32| Corner {
            position: part.positions[v as usize],
            normal: part.normals[v as usize],
            window: self.window(part.positions[v as usize]),
        };
        let triangle = tri.map(corner);
        let weights = match self.settings.interpolation {
            Interpolation::Perspective => [1.0 - hit.u - hit.v, hit.u, hit.v],
            Interpolation::Screen => screen_weights(triangle.map(|c| c.window), centre),
        };
        let mix = |f: fn(&Corner) -> Vec3| {
            weights[0] * f(&triangle[0])
                + weights[1] * f(&triangle[1])
                + weights[2] * f(&triangle[2])
        };
        Some(Pick {
            object: object as usize,
            face,
            hit: ray.at(hit.t),
            weights,
            position: mix(|c| c.position),
            normal: mix(|c| c.normal).normalize_or_zero(),
            face_normal: part.face_normals[face],
            centroid: part.face_centroids[face],
            triangle,
            polygon: part.mesh.face(face).iter().map(|&v| corner(v)).collect(),
            material: part.materials[part.face_materials[face] as usize],
        })
    }
}

/// The barycentric weights of `p` in the window-space triangle `w`:
/// `w_0 = E(p, w_1, w_2) / E(w_0, w_1, w_2)` and so on, with
/// `E(a, b, c) = (b - a) x (c - a)` twice the signed area (Pineda 1988's edge functions).
fn screen_weights(w: [Vec2; 3], p: Vec2) -> [f32; 3] {
    let area = |a: Vec2, b: Vec2, c: Vec2| (b - a).perp_dot(c - a);
    let total = area(w[0], w[1], w[2]);
    if total == 0.0 {
        return [1.0 / 3.0; 3];
    }
    [
        area(p, w[1], w[2]) / total,
        area(w[0], p, w[2]) / total,
        area(w[0], w[1], p) / total,
    ]
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    fn scene(extra: &str) -> Scene {
        let text =
            format!("[image]\nwidth = 64\nheight = 48\n[camera]\neye = [0.0, 0.0, 4.0]\n{extra}");
        Scene::from_toml_str(&text, Path::new("pick.toml")).unwrap()
    }

    #[test]
    fn centre_of_the_default_sphere_faces_the_eye() {
        let s = scene("");
        let prepared = Prepared::new(&s).unwrap();
        let picker = Picker::new(&s, &prepared).unwrap();
        let p = picker.pick(32, 24).unwrap();
        // The ray through the pixel just right of and below the centre meets the unit sphere
        // (32 segments: a polygon a little inside it) near (0, 0, 1).
        assert!((p.hit - Vec3::Z).length() < 0.05, "{:?}", p.hit);
        assert!(p.normal.dot(Vec3::Z) > 0.99, "{:?}", p.normal);
        assert!((p.weights.iter().sum::<f32>() - 1.0).abs() < 1e-5);
        assert!((p.position - p.hit).length() < 1e-4);
        assert_eq!(p.material, default_material());
        // Each corner projects where the camera sees it: the hit point projects to the pixel.
        let w = picker.window(p.hit);
        assert!((w - Vec2::new(32.5, 24.5)).length() < 1e-3, "{w}");
        // A corner pixel sees nothing; outside the image is nothing.
        assert!(picker.pick(0, 0).is_none());
        assert!(picker.pick(64, 0).is_none());
    }

    #[test]
    fn screen_weights_reproduce_the_point() {
        let w = [
            Vec2::new(0.0, 0.0),
            Vec2::new(10.0, 0.0),
            Vec2::new(0.0, 20.0),
        ];
        let p = Vec2::new(2.5, 5.0);
        let b = screen_weights(w, p);
        assert_eq!(b, [0.5, 0.25, 0.25]);
        let back = b[0] * w[0] + b[1] * w[1] + b[2] * w[2];
        assert_eq!(back, p);
    }

    #[test]
    fn screen_and_perspective_weights_differ_on_a_tilted_plane() {
        let extra = "[shading]\ninterpolation = \"screen\"\n[[object]]\nmesh = \"plane\"\nscale = [3.0, 3.0, 3.0]\nrotate = [60.0, 0.0, 0.0]\n";
        let s = scene(extra);
        let prepared = Prepared::new(&s).unwrap();
        let screen = Picker::new(&s, &prepared).unwrap().pick(20, 30).unwrap();
        let mut s2 = s.clone();
        s2.shading.interpolation = Interpolation::Perspective;
        let prepared2 = Prepared::new(&s2).unwrap();
        let persp = Picker::new(&s2, &prepared2).unwrap().pick(20, 30).unwrap();
        assert_eq!(screen.hit, persp.hit);
        // Perspective-correct weights put the position on the ray; screen-linear ones do not.
        assert!((persp.position - persp.hit).length() < 1e-4);
        assert!((screen.position - screen.hit).length() > 1e-3);
        // Both reproduce the pixel's centre in window space (screen weights exactly so).
        let c = screen.triangle.map(|c| c.window);
        let back = screen.weights[0] * c[0] + screen.weights[1] * c[1] + screen.weights[2] * c[2];
        assert!((back - Vec2::new(20.5, 30.5)).length() < 1e-3, "{back}");
    }
}
