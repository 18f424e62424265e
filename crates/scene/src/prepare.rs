//! The pipeline: meshes loaded, moved to world space, normals and materials resolved once, so
//! that [`Prepared::render`] only draws.

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3};
use illum_image::Image;
use illum_lighting::Incidence;
use illum_lighting::{Light, Lighting, Material};
use illum_mesh::{Aabb, LoadOptions, Mesh, Model, ModelMaterial, shapes};
use illum_raster::{
    Camera, ClusterBounds, DrawMesh, Framebuffer, MetalRough, Primitives, Renderer, Settings,
    Surface, Texture, Visibility,
};
use illum_trace::{Normalization, PathCamera, PathScene, PathSettings, ShadowTester, TriangleBvh};

use crate::model::{
    expose_file_lights, file_camera, file_light, frame_points, gltf_material, mtl_material,
    rig_lights, with_emission,
};
use crate::spec::{
    Builtin, LightSpec, MeshSource, NormalsMode, ObjectSpec, PolygonMode, RenderMethod, RenderSpec,
    default_material,
};
use crate::surface::{Extras, TextureCache};
use crate::{Scene, SceneError};

/// A metallic-roughness texture with the base colour (RGB), metallic and roughness factors.
type MetalRoughMap = (Arc<Texture>, Vec3, f32, f32);

/// One object ready to draw: world-space arrays in the layout the rasterizer reads.
struct Object {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    colors: Option<Vec<Vec3>>,
    triangles: Vec<[u32; 3]>,
    source_face: Vec<u32>,
    /// Polygon corners and offsets, kept only for `polygons = "scanline"`.
    indices: Vec<u32>,
    offsets: Vec<u32>,
    scanline: bool,
    face_normals: Vec<Vec3>,
    face_centroids: Vec<Vec3>,
    face_materials: Vec<u32>,
    materials: Vec<Material>,
    /// The bounds of the triangles' clusters, for culling back faces a cluster at a time
    /// (empty for `polygons = "scanline"`).
    clusters: Vec<ClusterBounds>,
    /// Texture coordinates (glTF's convention: v down the image), when the mesh has them.
    uvs: Option<Vec<Vec2>>,
    /// Diffuse texture per material.
    textures: Vec<Option<Arc<Texture>>>,
    /// Emitted colour `E` per material (empty: none).
    emissive: Vec<Vec3>,
    /// Emissive texture per material (empty: none).
    emissive_textures: Vec<Option<Arc<Texture>>>,
    /// Metallic-roughness texture and the base colour, metallic and roughness factors per
    /// material (empty: none).
    metal_rough: Vec<Option<MetalRoughMap>>,
    /// Alpha-mask threshold on the texture's alpha per material (0: opaque).
    alpha_cutoff: Vec<f32>,
    /// Per material: the opacity of a blended material, `None` for opaque ones.
    opacity: Vec<Option<f32>>,
    /// Vertex colour alpha, kept when a material is blended and some alpha is below 1.
    vertex_alpha: Option<Vec<f32>>,
    /// Faces `0..front_faces` are the file's; the rest are the back sides of double-sided ones
    /// (left out of the BVH, which needs each surface once).
    front_faces: u32,
    triangle_count: usize,
    polygon_count: usize,
}

impl Object {
    fn draw(&self) -> DrawMesh<'_> {
        DrawMesh {
            positions: &self.positions,
            normals: &self.normals,
            colors: self.colors.as_deref(),
            primitives: if self.scanline {
                Primitives::Polygons {
                    indices: &self.indices,
                    offsets: &self.offsets,
                }
            } else {
                Primitives::Triangles {
                    triangles: &self.triangles,
                    source_face: &self.source_face,
                }
            },
            face_normals: &self.face_normals,
            face_centroids: &self.face_centroids,
            face_materials: &self.face_materials,
            materials: &self.materials,
            clusters: (!self.scanline).then_some(&self.clusters[..]),
        }
    }
}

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

/// Meshes loaded, transformed to world space, normals computed, materials resolved: ready for
/// many frames.
pub struct Prepared {
    objects: Vec<Object>,
    camera: Camera,
    lighting: Lighting,
    settings: Settings,
    render: RenderSpec,
    shadows: bool,
    tracer: Tracer,
    origin: PathBuf,
    info: SceneInfo,
}

impl fmt::Debug for Prepared {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Prepared")
            .field("origin", &self.origin)
            .field("info", &self.info)
            .finish_non_exhaustive()
    }
}

/// The error prefix of an object: `scene.toml:14:8: `, or nothing for a model shown alone.
fn object_prefix(scene: &Scene, index: usize, object: &ObjectSpec) -> String {
    if let MeshSource::File(p) = &object.mesh
        && scene.model.is_some()
        && p == &scene.origin
    {
        return String::new();
    }
    match object.place {
        Some(place) => format!("{}:{place}: ", scene.origin.display()),
        None => format!("{}: object {}: ", scene.origin.display(), index + 1),
    }
}

/// `scene.toml:5:8: empty.obj: <what>`, placed at the object's mesh; just `empty.obj: <what>`
/// for a model shown alone.
fn empty_mesh_error(
    scene: &Scene,
    index: usize,
    spec: &ObjectSpec,
    path: &Path,
    what: &str,
) -> SceneError {
    if scene.model.is_some() && path == scene.origin {
        return SceneError::input(path, what);
    }
    let message = format!("{}: {what}", path.display());
    match spec.place {
        Some(place) => SceneError::Invalid {
            file: scene.origin.clone(),
            place,
            message,
        },
        None => SceneError::input(&scene.origin, format!("object {}: {message}", index + 1)),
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

/// The lecture's coefficients of a file's material (the emission is not among them: the
/// rasterizer adds it per sample, see [`Surface::emissive`]); `mr_mean` is the mean of its
/// metallic-roughness texture when it has one that is used.
fn model_material(m: &ModelMaterial, mr_mean: Option<glam::Vec4>) -> (String, Material) {
    match m {
        ModelMaterial::Mtl(m) => (m.name.clone(), mtl_material(m)),
        ModelMaterial::Gltf(g) => (
            g.name.clone().unwrap_or_else(|| "unnamed".to_owned()),
            gltf_material(g, mr_mean),
        ),
    }
}

/// Loads a model once per path.
fn load_model<'c>(
    cache: &'c mut HashMap<PathBuf, Model>,
    path: &Path,
) -> Result<&'c Model, illum_mesh::MeshError> {
    if !cache.contains_key(path) {
        let model = illum_mesh::load(path, &LoadOptions::default())?;
        cache.insert(path.to_path_buf(), model);
    }
    Ok(&cache[path])
}

/// Builds one object: geometry, world transform, normals, primitives, materials.
fn prepare_object(
    scene: &Scene,
    index: usize,
    spec: &ObjectSpec,
    cache: &mut HashMap<PathBuf, Model>,
    textures: &mut TextureCache,
    infos: &mut Vec<MaterialInfo>,
    notes: &mut Vec<String>,
    need_triangles: bool,
) -> Result<(Object, Option<Model>), SceneError> {
    let mesh_err = |source| SceneError::Mesh {
        prefix: object_prefix(scene, index, spec),
        source,
    };
    let (mut mesh, model) = match &spec.mesh {
        MeshSource::Builtin(b) => (builtin_mesh(*b, spec.segments).map_err(mesh_err)?, None),
        MeshSource::File(path) => {
            let model = load_model(cache, path).map_err(mesh_err)?;
            (model.mesh.clone(), Some(model.clone()))
        }
    };
    // The file's textures, alpha modes and sides; an object's `material` replaces them all.
    let extras = match (&model, spec.material) {
        (Some(model), None) => {
            let start = notes.len();
            notes.extend(model.notes.iter().cloned());
            let extras = textures.extras(&model.materials, mesh.uvs.is_some(), notes);
            let prefix = object_prefix(scene, index, spec);
            for n in &mut notes[start..] {
                n.insert_str(0, &prefix);
            }
            extras
        }
        _ => Extras::default(),
    };
    let file_materials: Vec<(String, Material)> = model.as_ref().map_or_else(Vec::new, |model| {
        model
            .materials
            .iter()
            .enumerate()
            .map(|(k, m)| {
                let mean = extras
                    .metal_rough
                    .get(k)
                    .cloned()
                    .flatten()
                    .map(|t| t.mean());
                model_material(m, mean)
            })
            .collect()
    });
    // OBJ's v runs up the image, glTF's (the rasterizer's) down.
    let is_obj = matches!(&spec.mesh, MeshSource::File(p)
        if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj")));
    if is_obj && let Some(uvs) = &mut mesh.uvs {
        for uv in uvs {
            uv.y = 1.0 - uv.y;
        }
    }
    // On "auto", builtins take smooth normals (their analytic ones only on "file").
    let is_file = matches!(spec.mesh, MeshSource::File(_));
    mesh.validate().map_err(mesh_err)?;
    if let MeshSource::File(path) = &spec.mesh {
        // A file with no faces (only vertices, points or lines) is a mistake, not a blank image.
        let n = mesh.face_count();
        if n == 0 {
            let what = "the mesh has no faces (nothing to draw)";
            return Err(empty_mesh_error(scene, index, spec, path, what));
        }
        // Zero-area faces are skipped when drawn; a file of nothing else draws nothing. The
        // first face with an area ends the scan.
        if (0..n).all(|f| mesh.face_normal(f) == Vec3::ZERO) {
            let what = format!("all {n} faces have zero area (nothing to draw)");
            return Err(empty_mesh_error(scene, index, spec, path, &what));
        }
    }
    mesh.transform(spec.transform.matrix());
    if extras.invisible.iter().any(|&i| i) {
        // MASK with a constant alpha under the cutoff: those faces are never drawn.
        let fm = mesh.face_materials().to_vec();
        mesh.retain_faces(|f, _| {
            !extras
                .invisible
                .get(fm[f] as usize)
                .copied()
                .unwrap_or(false)
        });
    }

    // Normals are computed in world space, after the transform, from the world-space geometry.
    mesh = match spec.normals {
        NormalsMode::Auto if is_file && mesh.normals.is_some() => mesh,
        NormalsMode::Auto | NormalsMode::Smooth => mesh.with_smooth_normals(),
        NormalsMode::Face => mesh.with_face_normals(),
        NormalsMode::File => {
            if mesh.normals.is_none() {
                let message = "the mesh has no normals (normals = \"file\"); use \"auto\", \"smooth\" or \"face\"";
                return Err(match spec.place {
                    Some(place) => SceneError::Invalid {
                        file: scene.origin.clone(),
                        place,
                        message: message.to_owned(),
                    },
                    None => SceneError::input(&scene.origin, message),
                });
            }
            mesh
        }
    };
    let (triangle_count, polygon_count) = (mesh.triangle_count(), mesh.face_count());
    let front_faces = mesh.face_count() as u32;
    if scene.shading.cull_backfaces && extras.double_sided.iter().any(|&d| d) {
        append_back_sides(&mut mesh, &extras.double_sided);
    }
    let normals: Vec<Vec3> = mesh
        .normals
        .take()
        .unwrap_or_default()
        .into_iter()
        .map(Vec3::normalize_or_zero)
        .collect();

    // Materials: the object's overrides all of the file's.
    let (face_materials, materials) = if let Some(m) = spec.material {
        infos.push(MaterialInfo {
            object: index,
            name: "scene".to_owned(),
            material: m,
        });
        (vec![0; mesh.face_count()], vec![m])
    } else {
        let mut materials: Vec<Material> = Vec::with_capacity(file_materials.len().max(1));
        for (name, m) in &file_materials {
            infos.push(MaterialInfo {
                object: index,
                name: name.clone(),
                material: *m,
            });
            materials.push(*m);
        }
        let face_materials = mesh.face_materials().to_vec();
        let needed = face_materials.iter().max().map_or(1, |&m| m as usize + 1);
        if materials.len() < needed {
            infos.push(MaterialInfo {
                object: index,
                name: "default".to_owned(),
                material: default_material(),
            });
            materials.resize(needed, default_material());
        }
        (face_materials, materials)
    };

    let scanline = scene.shading.polygons == PolygonMode::Scanline;
    // Scanline polygons are drawn whole; their triangles are kept only for the BVH.
    let (triangles, source_face) = if scanline && !need_triangles {
        (Vec::new(), Vec::new())
    } else {
        let t = mesh.triangulate();
        (t.triangles, t.source_face)
    };
    let (indices, offsets) = if scanline {
        (mesh.indices().to_vec(), mesh.face_offsets().to_vec())
    } else {
        (Vec::new(), Vec::new())
    };
    let colors = mesh
        .colors
        .as_ref()
        .map(|c| c.iter().map(|v| v.truncate()).collect());
    let nm = materials.len();
    let mut opacity = extras.opacity;
    opacity.resize(nm, None);
    if spec.material.is_some() {
        opacity = vec![None; nm];
    }
    let vertex_alpha = mesh
        .colors
        .as_ref()
        .filter(|c| opacity.iter().any(Option::is_some) && c.iter().any(|v| v.w != 1.0))
        .map(|c| c.iter().map(|v| v.w).collect());
    let pad = |mut v: Vec<f32>| {
        v.resize(nm, 0.0);
        v
    };
    let mut material_textures = extras.textures;
    material_textures.resize(nm, None);
    let (mut emissive, mut emissive_textures, mut metal_rough) =
        (Vec::new(), Vec::new(), Vec::new());
    if spec.material.is_some() {
        material_textures = vec![None; nm];
    } else if let Some(model) = &model {
        emissive = model.materials.iter().map(material_emission).collect();
        emissive.resize(nm, Vec3::ZERO);
        if emissive.iter().all(|e| *e == Vec3::ZERO) {
            emissive.clear();
        }
        emissive_textures = extras.emissive_textures;
        emissive_textures.resize(nm, None);
        metal_rough = model
            .materials
            .iter()
            .zip(extras.metal_rough)
            .map(|(m, t)| match (m, t) {
                (ModelMaterial::Gltf(g), Some(t)) => Some((
                    t,
                    Vec3::new(g.base_color[0], g.base_color[1], g.base_color[2]),
                    g.metallic,
                    g.roughness,
                )),
                _ => None,
            })
            .collect();
        metal_rough.resize(nm, None);
    }
    let textured = material_textures
        .iter()
        .chain(&emissive_textures)
        .any(Option::is_some)
        || metal_rough.iter().any(Option::is_some);
    let clusters = if scanline {
        Vec::new()
    } else {
        ClusterBounds::of_triangles(&mesh.positions, &triangles)
    };
    let object = Object {
        clusters,
        triangle_count,
        polygon_count,
        uvs: if textured { mesh.uvs.take() } else { None },
        textures: material_textures,
        emissive,
        emissive_textures,
        metal_rough,
        alpha_cutoff: if spec.material.is_some() {
            vec![0.0; nm]
        } else {
            pad(extras.alpha_cutoff)
        },
        opacity,
        vertex_alpha,
        front_faces,
        face_normals: mesh.face_normals(),
        face_centroids: mesh.face_centroids(),
        positions: std::mem::take(&mut mesh.positions),
        normals,
        colors,
        triangles,
        source_face,
        indices,
        offsets,
        scanline,
        face_materials,
        materials,
    };
    Ok((object, model))
}

/// The emitted colour of a file's material: glTF's `emissiveFactor` (times its strength),
/// negative or non-finite channels 0; MTL's `Ke` is not used.
fn material_emission(m: &ModelMaterial) -> Vec3 {
    match m {
        ModelMaterial::Gltf(g) => {
            let e = Vec3::from_array(g.emissive);
            Vec3::select(e.is_finite_mask(), e.max(Vec3::ZERO), Vec3::ZERO)
        }
        ModelMaterial::Mtl(_) => Vec3::ZERO,
    }
}

/// Appends the back side of every face whose material is double-sided: the same corners in
/// reverse order (so that culling keeps exactly one of the two sides) on copies of the vertices
/// with negated normals, so that a back face is lit with the flipped normal.
fn append_back_sides(mesh: &mut Mesh, double_sided: &[bool]) {
    let fm = mesh.face_materials().to_vec();
    let mut back = mesh.clone();
    back.retain_faces(|f, _| double_sided.get(fm[f] as usize).copied().unwrap_or(false));
    if back.face_count() == 0 {
        return;
    }
    back.reverse_winding();
    if let Some(n) = &mut back.normals {
        for n in n {
            *n = -*n;
        }
    }
    mesh.append(&back, 0);
}

/// The file camera `wanted` names (by name, else by 0-based index), or the first one.
fn choose_camera<'c>(
    cameras: &'c [(Option<String>, CameraInfo)],
    wanted: Option<&str>,
) -> Result<Option<&'c CameraInfo>, String> {
    let Some(w) = wanted else {
        return Ok(cameras.first().map(|(_, c)| c));
    };
    let found = cameras
        .iter()
        .position(|(name, _)| name.as_deref() == Some(w))
        .or_else(|| w.parse::<usize>().ok().filter(|&i| i < cameras.len()));
    if let Some(i) = found {
        return Ok(Some(&cameras[i].1));
    }
    let names: Vec<&str> = cameras.iter().map(|(_, c)| c.name.as_str()).collect();
    Err(format!(
        "no camera {w:?} in the model (it has {}: {})",
        cameras.len(),
        if names.is_empty() {
            "none".to_owned()
        } else {
            names.join(", ")
        }
    ))
}

/// The rasterizer's own limits, tighter than the format's in places: report them before any
/// loading rather than at the first frame.
fn check_raster_limits(scene: &Scene) -> Result<(), String> {
    let i = &scene.image;
    let extent = u64::from(i.width.max(i.height)) * u64::from(i.samples);
    if i.width > illum_raster::MAX_SIZE
        || i.height > illum_raster::MAX_SIZE
        || i.samples > illum_raster::MAX_SAMPLES
        || extent > u64::from(illum_raster::MAX_SAMPLE_EXTENT)
    {
        return Err(format!(
            "image {}x{} with {} samples per axis exceeds the rasterizer's limits ({} pixels a side, \
             {} samples per axis, {} samples a side)",
            i.width,
            i.height,
            i.samples,
            illum_raster::MAX_SIZE,
            illum_raster::MAX_SAMPLES,
            illum_raster::MAX_SAMPLE_EXTENT
        ));
    }
    Ok(())
}

/// The ray-traced part of a prepared scene.
enum Tracer {
    /// Neither shadows nor path tracing were asked for.
    None,
    /// The rasterizer's shadow rays.
    Shadows(TriangleBvh),
    /// The path tracer (its BVH also serves shadow rays).
    Path(Box<PathScene>, PathCamera),
}

/// The rasterizer's visibility hook over shadow rays.
///
/// The rasterizer passes the shading normal (interpolated in Phong mode, the vertex normal in
/// Gouraud, the face normal in flat). A light behind it contributes nothing (the model clamps
/// `N.L` to 0), so no ray is cast; otherwise `N.L > 0` and the shadow ray starts `epsilon`
/// along the shading normal, on the side that faces the light. Where a smooth-shaded facet
/// itself faces away from the light (`Ng.L < 0 < N.L`, the band of at most one facet along the
/// terminator) the facet or its neighbours occlude the ray: the geometry really is in shadow
/// there, as it is for the path tracer (the shadow-terminator problem, Hanika 2021). The light
/// lost there is at most `Kd Il sin(facet angle)`.
struct Shadows<'a>(ShadowTester<'a>);

impl Visibility for Shadows<'_> {
    #[inline]
    fn visible(&self, p: Vec3, n: Vec3, light: usize, incidence: &Incidence) -> bool {
        n.dot(incidence.l) <= 0.0 || self.0.visible(p, n, light, incidence)
    }
}

/// Concatenates every object's world-space triangles and builds the BVH, and for path tracing
/// the path scene and its camera.
fn build_tracer(
    objects: &[Object],
    lighting: &Lighting,
    camera: &Camera,
    settings: &Settings,
    path: bool,
) -> Result<Tracer, illum_trace::TraceError> {
    let vertices: usize = objects.iter().map(|o| o.positions.len()).sum();
    let count: usize = objects.iter().map(|o| o.triangles.len()).sum();
    let mut positions = Vec::with_capacity(vertices);
    let mut triangles = Vec::with_capacity(count);
    for o in objects {
        let base = positions.len() as u32;
        positions.extend_from_slice(&o.positions);
        triangles.extend(
            o.triangles
                .iter()
                .zip(&o.source_face)
                .filter(|&(_, &f)| f < o.front_faces)
                .map(|(t, _)| t.map(|i| i + base)),
        );
    }
    let bvh = TriangleBvh::new(&positions, &triangles)?;
    if !path {
        return Ok(Tracer::Shadows(bvh));
    }
    let mut normals = Vec::with_capacity(vertices);
    let mut triangle_materials = Vec::with_capacity(count);
    let mut materials = Vec::new();
    for o in objects {
        let base = materials.len() as u32;
        // The path tracer has no emissive textures: an emissive colour without one travels
        // through Ka (see `with_emission`), one with a texture is left out.
        materials.extend(
            o.materials
                .iter()
                .enumerate()
                .map(|(k, m)| match o.emissive.get(k) {
                    Some(e) if o.emissive_textures.get(k).is_none_or(Option::is_none) => {
                        with_emission(*m, e.to_array(), lighting.ambient)
                    }
                    _ => *m,
                }),
        );
        let first = normals.len();
        normals.extend_from_slice(&o.normals);
        // A vertex whose normal is zero (degenerate corners) takes the face normal of a triangle
        // that uses it: the path tracer wants a direction everywhere.
        let own = &mut normals[first..];
        for t in &o.triangles {
            // (Back sides included: their vertices are copies and need a direction too.)
            let [a, b, c] = t.map(|i| o.positions[i as usize]);
            let face = (b - a).cross(c - a).normalize_or_zero();
            for &i in t {
                if own[i as usize] == Vec3::ZERO {
                    own[i as usize] = face;
                }
            }
        }
        for n in own.iter_mut().filter(|n| **n == Vec3::ZERO) {
            *n = Vec3::Z;
        }
        triangle_materials.extend(
            o.source_face
                .iter()
                .filter(|&&f| f < o.front_faces)
                .map(|&f| base + o.face_materials[f as usize]),
        );
    }
    let scene = PathScene::with_bvh(
        bvh,
        triangles,
        normals,
        triangle_materials,
        materials,
        lighting.clone(),
    )?;
    let aspect = settings.width as f32 / settings.height as f32;
    let camera = PathCamera::new(
        camera.eye,
        camera.view_projection(aspect),
        settings.width,
        settings.height,
    )?;
    Ok(Tracer::Path(Box::new(scene), camera))
}

fn bounds_of(objects: &[Object]) -> Aabb {
    let mut min = Vec3::splat(f32::INFINITY);
    let mut max = Vec3::splat(f32::NEG_INFINITY);
    for p in objects.iter().flat_map(|o| o.positions.iter()) {
        min = min.min(*p);
        max = max.max(*p);
    }
    Aabb { min, max }
}

impl Prepared {
    /// Loads and prepares every object of `scene`, chooses the camera and the lights, and checks
    /// the frame's limits. All the work that does not depend on the frame happens here.
    pub fn new(scene: &Scene) -> Result<Self, SceneError> {
        let origin = &scene.origin;
        scene
            .image
            .check_limits()
            .map_err(|m| SceneError::input(origin, m))?;
        check_raster_limits(scene).map_err(|m| SceneError::input(origin, m))?;

        scene
            .render
            .check_limits()
            .map_err(|m| SceneError::input(origin, m))?;
        let path = scene.render.method == RenderMethod::Path;
        let needs_bvh = path || scene.shading.shadows;

        let mut cache = HashMap::new();
        let mut textures = TextureCache::default();
        let mut notes = Vec::new();
        let mut objects = Vec::with_capacity(scene.objects.len());
        let mut materials = Vec::new();
        // Model files with their object's matrix, for their cameras and lights.
        let mut models: Vec<(Model, Mat4)> = Vec::new();
        for (i, spec) in scene.objects.iter().enumerate() {
            let (object, model) = prepare_object(
                scene,
                i,
                spec,
                &mut cache,
                &mut textures,
                &mut materials,
                &mut notes,
                needs_bvh,
            )?;
            objects.push(object);
            if let Some(model) = model {
                models.push((model, spec.transform.matrix()));
            }
        }
        let bounds = bounds_of(&objects);
        let aspect = scene.image.width as f32 / scene.image.height as f32;

        let mut cameras = Vec::new();
        for (model, m) in &models {
            for (i, c) in model.cameras.iter().enumerate() {
                cameras.push((
                    c.name.clone(),
                    CameraInfo {
                        name: c.name.clone().unwrap_or_else(|| format!("camera {i}")),
                        camera: file_camera(c, *m, &bounds).to_camera(),
                    },
                ));
            }
        }
        let (camera, camera_source) = if let Some(c) = &scene.camera {
            (c.to_camera(), "scene".to_owned())
        } else {
            let wanted = scene.model.as_ref().and_then(|m| m.camera.as_deref());
            match choose_camera(&cameras, wanted).map_err(|m| SceneError::input(origin, m))? {
                Some(c) => (c.camera, format!("file: {}", c.name)),
                None => (
                    frame_points(
                        &bounds,
                        objects.iter().flat_map(|o| o.positions.iter()),
                        aspect,
                        crate::CameraSpec::default().fov_y,
                    )
                    .to_camera(),
                    "automatic".to_owned(),
                ),
            }
        };
        let cameras: Vec<CameraInfo> = cameras.into_iter().map(|(_, c)| c).collect();
        camera.validate().map_err(|source| SceneError::Raster {
            file: origin.clone(),
            source,
        })?;

        let mut lights: Vec<LightInfo> = scene
            .lights
            .iter()
            .enumerate()
            .map(|(i, l)| LightInfo {
                name: format!("light {}", i + 1),
                light: LightSpec::to_light(l),
            })
            .collect();
        if scene.model.is_some() && lights.is_empty() {
            for (model, m) in &models {
                for (i, l) in model.lights.iter().enumerate() {
                    if let Some(light) = file_light(l, *m) {
                        let name = l.name.clone().unwrap_or_else(|| format!("light {i}"));
                        lights.push(LightInfo {
                            name: format!("file {name}"),
                            light,
                        });
                    }
                }
            }
            if !lights.is_empty() {
                let mut ls: Vec<Light> = lights.iter().map(|l| l.light).collect();
                let k = expose_file_lights(&mut ls, &bounds);
                for (info, l) in lights.iter_mut().zip(ls) {
                    info.light = l;
                }
                if k != 1.0 {
                    notes.push(format!(
                        "file lights scaled by {k:.3e} (the brightest gives 1 at the model's centre)"
                    ));
                }
            }
            if lights.is_empty() {
                lights = rig_lights(camera.eye, camera.target, camera.up)
                    .into_iter()
                    .map(|(name, light)| LightInfo { name, light })
                    .collect();
            }
        }
        let lighting = Lighting {
            ambient: scene.ambient,
            lights: lights.iter().map(|l| l.light).collect(),
            specular: scene.shading.specular,
        };
        lighting
            .validate()
            .map_err(|e| SceneError::input(origin, e.to_string()))?;

        let settings = Settings {
            width: scene.image.width,
            height: scene.image.height,
            samples: scene.image.samples,
            background: scene.image.background,
            shading: scene.shading.mode,
            interpolation: scene.shading.interpolation,
            cull_backfaces: scene.shading.cull_backfaces,
        };
        let info = SceneInfo {
            width: settings.width,
            height: settings.height,
            samples: settings.samples,
            objects: objects.len(),
            vertices: objects.iter().map(|o| o.positions.len()).sum(),
            triangles: objects.iter().map(|o| o.triangle_count).sum(),
            polygons: objects.iter().map(|o| o.polygon_count).sum(),
            bounds,
            materials,
            lights,
            cameras,
            camera,
            camera_source,
            notes,
        };
        let tracer = if needs_bvh {
            build_tracer(&objects, &lighting, &camera, &settings, path)
                .map_err(|e| SceneError::input(origin, e.to_string()))?
        } else {
            Tracer::None
        };
        Ok(Self {
            objects,
            camera,
            lighting,
            settings,
            render: scene.render,
            shadows: scene.shading.shadows,
            tracer,
            origin: origin.clone(),
            info,
        })
    }

    /// Renders one frame: linear RGB with alpha = coverage, by the scene's `[render] method`.
    ///
    /// Raster: reuses `renderer`'s buffers (the only allocations are the list of draw calls and
    /// the returned image) and, with `[shading] shadows`, asks the BVH built by
    /// [`Prepared::new`] which lights each shaded point sees. Path: [`Prepared::render_path`].
    pub fn render(&self, renderer: &mut Renderer) -> Result<Image, SceneError> {
        self.render_with_progress(renderer, &|_, _| {})
    }

    /// As [`Prepared::render`], calling `progress(done, total)` as the frame advances: after each
    /// image row in path mode (from several threads), once at the end of a rasterized frame.
    pub fn render_with_progress(
        &self,
        renderer: &mut Renderer,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<Image, SceneError> {
        if let Tracer::Path(scene, camera) = &self.tracer
            && self.render.method == RenderMethod::Path
        {
            return self.trace(scene, camera, progress);
        }
        let frame = self.raster_frame(renderer)?;
        progress(1, 1);
        Image::from_pixels(frame.width(), frame.height(), frame.pixels().to_vec())
            .map_err(|e| SceneError::input(&self.origin, e.to_string()))
    }

    /// Rasterizes one frame, whatever the scene's `[render] method`, and lends `renderer`'s
    /// framebuffer: linear RGB with alpha = coverage, row 0 on top. Nothing is copied, so a
    /// caller that renders many frames (a benchmark, a preview loop) pays for the frame only.
    pub fn raster_frame<'r>(
        &self,
        renderer: &'r mut Renderer,
    ) -> Result<&'r Framebuffer, SceneError> {
        let meshes: Vec<DrawMesh<'_>> = self.objects.iter().map(Object::draw).collect();
        let bvh = match &self.tracer {
            Tracer::Shadows(bvh) => Some(bvh),
            Tracer::Path(scene, _) => Some(scene.bvh()),
            Tracer::None => None,
        };
        // Per object, the textures of its materials (references into the shared cache).
        let textures: Vec<Vec<Option<&Texture>>> = self
            .objects
            .iter()
            .map(|o| o.textures.iter().map(|t| t.as_deref()).collect())
            .collect();
        let emissive_textures: Vec<Vec<Option<&Texture>>> = self
            .objects
            .iter()
            .map(|o| o.emissive_textures.iter().map(|t| t.as_deref()).collect())
            .collect();
        let metal_rough: Vec<Vec<Option<MetalRough<'_>>>> = self
            .objects
            .iter()
            .map(|o| {
                o.metal_rough
                    .iter()
                    .map(|m| {
                        m.as_ref().map(|(t, c, metallic, roughness)| MetalRough {
                            texture: t,
                            base_color: *c,
                            metallic: *metallic,
                            roughness: *roughness,
                        })
                    })
                    .collect()
            })
            .collect();
        let surfaces: Vec<Option<Surface<'_>>> = self
            .objects
            .iter()
            .zip(&textures)
            .zip(emissive_textures.iter().zip(&metal_rough))
            .map(|((o, t), (et, mr))| {
                let blended = o.opacity.iter().any(Option::is_some);
                (o.uvs.is_some() || blended || !o.emissive.is_empty()).then(|| Surface {
                    uvs: o.uvs.as_deref().unwrap_or(&[]),
                    textures: t,
                    alpha_cutoff: &o.alpha_cutoff,
                    opacity: &o.opacity,
                    vertex_alpha: o.vertex_alpha.as_deref(),
                    emissive: &o.emissive,
                    emissive_textures: et,
                    metal_rough: mr,
                })
            })
            .collect();
        let shadows = bvh
            .filter(|_| self.shadows)
            .map(|bvh| Shadows(ShadowTester::new(bvh)));
        let frame = renderer
            .render_textured(
                &self.camera,
                &self.lighting,
                &meshes,
                &surfaces,
                &self.settings,
                shadows.as_ref().map(|s| s as &dyn Visibility),
            )
            .map_err(|source| SceneError::Raster {
                file: self.origin.clone(),
                source,
            })?;
        Ok(frame)
    }

    /// The path-traced frame, whatever the scene's method (the BVH and the path scene are built
    /// by [`Prepared::new`] only when the method is path; `None` otherwise).
    ///
    /// Each pixel averages the rasterizer's `S x S` sub-sample positions, `spp` paths each; a
    /// sub-sample whose camera ray escapes counts as the background, as in the rasterizer, so
    /// the two agree pixel by pixel wherever they agree on coverage (an escaped *secondary* ray
    /// sees the environment radiance `Ia` in the physical normalization).
    #[must_use]
    pub fn render_path(&self, progress: &(dyn Fn(usize, usize) + Sync)) -> Option<Image> {
        match &self.tracer {
            Tracer::Path(scene, camera) => self.trace(scene, camera, progress).ok(),
            _ => None,
        }
    }

    fn trace(
        &self,
        scene: &PathScene,
        camera: &PathCamera,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<Image, SceneError> {
        let r = &self.render;
        let settings = PathSettings {
            samples_per_axis: self.settings.samples,
            spp: r.spp,
            max_bounces: r.bounces,
            seed: r.seed,
            normalization: r.normalization,
            // The lecture's reading keeps its local ambient term Ka Ia (black environment); the
            // physical one makes Ia the environment's radiance.
            local_ambient: r.normalization == Normalization::Lecture,
            shadows: true,
            ..PathSettings::default()
        };
        let mut pixels = illum_trace::render_path(scene, camera, &settings, progress);
        let bg = self.settings.background;
        if bg != Vec3::ZERO {
            for p in &mut pixels {
                // render_path leaves escaped camera rays black (RGB premultiplied by coverage).
                let rest = 1.0 - p[3];
                p[0] += rest * bg.x;
                p[1] += rest * bg.y;
                p[2] += rest * bg.z;
            }
        }
        Image::from_pixels(self.settings.width, self.settings.height, pixels)
            .map_err(|e| SceneError::input(&self.origin, e.to_string()))
    }

    /// The scene's `[render]` settings.
    #[must_use]
    pub fn render_spec(&self) -> &RenderSpec {
        &self.render
    }

    /// The BVH over every world-space triangle, built when shadows or path tracing were asked
    /// for.
    #[must_use]
    pub fn bvh(&self) -> Option<&TriangleBvh> {
        match &self.tracer {
            Tracer::Shadows(bvh) => Some(bvh),
            Tracer::Path(scene, _) => Some(scene.bvh()),
            Tracer::None => None,
        }
    }

    /// Triangles drawn per frame (after triangulation; polygons of n corners count n - 2).
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.info.triangles
    }

    /// Source polygons over all objects.
    #[must_use]
    pub fn polygon_count(&self) -> usize {
        self.info.polygons
    }

    /// Counts, bounds, materials, lights and cameras, for `illum info`.
    #[must_use]
    pub fn info(&self) -> SceneInfo {
        self.info.clone()
    }

    /// What the loaders and the material mapping skipped or changed (unused primitives, textures
    /// that could not be used, ...), one sentence each; empty for most scenes.
    #[must_use]
    pub fn notes(&self) -> &[String] {
        &self.info.notes
    }

    /// Image width.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.settings.width
    }

    /// Image height.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.settings.height
    }

    /// The camera used.
    #[must_use]
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The lighting used (ambient, lights, specular model).
    #[must_use]
    pub fn lighting(&self) -> &Lighting {
        &self.lighting
    }

    /// The frame settings used.
    #[must_use]
    pub fn settings(&self) -> &Settings {
        &self.settings
    }
}
