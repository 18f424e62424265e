//! Test geometry built in code.
#![allow(dead_code)]

use glam::{Mat4, Vec3, Vec4};
use illum_lighting::{Lighting, Material};
use illum_raster::{Camera, DrawMesh, Primitives};

/// Owned mesh data; `mesh()` borrows it as a [`DrawMesh`].
#[derive(Clone, Debug, Default)]
pub struct Geo {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub colors: Option<Vec<Vec3>>,
    pub triangles: Vec<[u32; 3]>,
    pub source_face: Vec<u32>,
    pub indices: Vec<u32>,
    pub offsets: Vec<u32>,
    pub face_normals: Vec<Vec3>,
    pub face_centroids: Vec<Vec3>,
    pub face_materials: Vec<u32>,
    pub materials: Vec<Material>,
    pub polygons: bool,
}

impl Geo {
    /// Triangles, each its own face; normals `normal` everywhere (or per vertex if given later).
    pub fn triangles(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>, material: Material) -> Self {
        let n = triangles.len();
        let mut g = Self {
            normals: vec![Vec3::Z; positions.len()],
            positions,
            source_face: (0..n as u32).collect(),
            triangles,
            face_materials: vec![0; n],
            materials: vec![material],
            ..Self::default()
        };
        g.faces_from_triangles();
        g
    }

    /// Polygons, each its own face.
    pub fn polygons(positions: Vec<Vec3>, polys: &[Vec<u32>], material: Material) -> Self {
        let mut indices = Vec::new();
        let mut offsets = vec![0];
        for p in polys {
            indices.extend_from_slice(p);
            offsets.push(indices.len() as u32);
        }
        let mut g = Self {
            normals: vec![Vec3::Z; positions.len()],
            positions,
            indices,
            offsets,
            face_materials: vec![0; polys.len()],
            materials: vec![material],
            polygons: true,
            ..Self::default()
        };
        g.face_normals.clear();
        g.face_centroids.clear();
        for p in polys {
            let c = p.iter().map(|&i| g.positions[i as usize]).sum::<Vec3>() / p.len() as f32;
            let [a, b, d] = [p[0], p[1], p[2]].map(|i| g.positions[i as usize]);
            g.face_normals
                .push((b - a).cross(d - a).normalize_or_zero());
            g.face_centroids.push(c);
        }
        g
    }

    pub fn faces_from_triangles(&mut self) {
        self.face_normals = self
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.positions[i as usize]);
                (b - a).cross(c - a).normalize_or_zero()
            })
            .collect();
        self.face_centroids = self
            .triangles
            .iter()
            .map(|t| t.iter().map(|&i| self.positions[i as usize]).sum::<Vec3>() / 3.0)
            .collect();
    }

    pub fn mesh(&self) -> DrawMesh<'_> {
        DrawMesh {
            positions: &self.positions,
            normals: &self.normals,
            colors: self.colors.as_deref(),
            primitives: if self.polygons {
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
            clusters: None,
        }
    }
}

/// UV sphere of radius 1 at the origin: `segments` around, `segments / 2` rings, poles on y,
/// outward counter-clockwise, vertex normals = positions.
pub fn uv_sphere(segments: u32, material: Material) -> Geo {
    let (s, t) = (segments, segments / 2);
    let mut pos = vec![Vec3::Y];
    for i in 1..t {
        let theta = std::f32::consts::PI * i as f32 / t as f32;
        for j in 0..s {
            let phi = std::f32::consts::TAU * j as f32 / s as f32;
            pos.push(Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            ));
        }
    }
    pos.push(Vec3::NEG_Y);
    let ring = |i: u32, j: u32| 1 + (i - 1) * s + j % s;
    let south = pos.len() as u32 - 1;
    let mut tris = Vec::new();
    for j in 0..s {
        tris.push([0, ring(1, j), ring(1, j + 1)]);
        tris.push([south, ring(t - 1, j + 1), ring(t - 1, j)]);
        for i in 1..t - 1 {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i, j + 1),
                ring(i + 1, j),
                ring(i + 1, j + 1),
            );
            tris.push([a, c, b]);
            tris.push([b, c, d]);
        }
    }
    for t in &mut tris {
        let [a, b, c] = t.map(|i| pos[i as usize]);
        if (b - a).cross(c - a).dot(a + b + c) < 0.0 {
            t.swap(1, 2);
        }
    }
    let mut g = Geo::triangles(pos.clone(), tris, material);
    g.normals = pos;
    g
}

/// Camera at the origin looking down -z with a 90 degree field of view: the plane z = -1 maps
/// to the image by [`world_at`].
pub fn flat_camera() -> Camera {
    Camera {
        eye: Vec3::ZERO,
        target: Vec3::NEG_Z,
        up: Vec3::Y,
        fov_y_deg: 90.0,
        near: 0.1,
        far: 10.0,
    }
}

/// The point of the plane z = -1 seen (by [`flat_camera`]) at window position `(x, y)` in a
/// `w x h` image.
pub fn world_at(x: f64, y: f64, w: u32, h: u32) -> Vec3 {
    let aspect = f64::from(w) / f64::from(h);
    Vec3::new(
        ((2.0 * x / f64::from(w) - 1.0) * aspect) as f32,
        (1.0 - 2.0 * y / f64::from(h)) as f32,
        -1.0,
    )
}

/// Window position of a world point.
pub fn window_of(vp: &Mat4, p: Vec3, w: u32, h: u32) -> (f32, f32) {
    let c = *vp * p.extend(1.0);
    let (x, y) = (c.x / c.w, c.y / c.w);
    ((x + 1.0) * 0.5 * w as f32, (1.0 - y) * 0.5 * h as f32)
}

/// The eye ray through window position `(x, y)`: origin and direction (world).
pub fn eye_ray(camera: &Camera, x: f32, y: f32, w: u32, h: u32) -> (Vec3, Vec3) {
    let inv = camera.view_projection(w as f32 / h as f32).inverse();
    let ndc = (2.0 * x / w as f32 - 1.0, 1.0 - 2.0 * y / h as f32);
    let far = inv * Vec4::new(ndc.0, ndc.1, 1.0, 1.0);
    let far = far.truncate() / far.w;
    (camera.eye, (far - camera.eye).normalize())
}

/// Lighting with ambient `Ia = 1` only: with `ka = 1, kd = ks = 0` a pixel shows its
/// interpolated vertex colour.
pub fn ambient_only() -> (Lighting, Material) {
    (
        Lighting {
            ambient: Vec3::ONE,
            ..Lighting::default()
        },
        Material::new(Vec3::ONE, Vec3::ZERO, Vec3::ZERO, 1.0),
    )
}

/// Even-odd point-in-polygon and the distance to its boundary.
pub fn inside_polygon(p: (f64, f64), poly: &[(f64, f64)]) -> (bool, f64) {
    let mut inside = false;
    let mut dist = f64::INFINITY;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        if (a.1 > p.1) != (b.1 > p.1) {
            let x = a.0 + (p.1 - a.1) * (b.0 - a.0) / (b.1 - a.1);
            if p.0 < x {
                inside = !inside;
            }
        }
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let t = (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        let (qx, qy) = (a.0 + t * dx - p.0, a.1 + t * dy - p.1);
        dist = dist.min((qx * qx + qy * qy).sqrt());
    }
    (inside, dist)
}
