//! The rasterizer fed arbitrary geometry: the bytes are a camera, frame settings, vertex
//! positions and normals (any f32: huge, tiny, NaN, inf, behind the eye) and triangle or polygon
//! indices. A frame that renders must have finite pixels with coverage in [0, 1].
#![no_main]

use glam::Vec3;
use illum_lighting::{Light, Lighting, Material};
use illum_raster::{
    Camera, ClusterBounds, DrawMesh, Interpolation, Primitives, Renderer, Settings, ShadingMode,
};
use libfuzzer_sys::fuzz_target;

struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn u8(&mut self) -> u8 {
        let (&b, rest) = self.0.split_first().unwrap_or((&0, &[]));
        self.0 = rest;
        b
    }
    fn f32(&mut self) -> f32 {
        f32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    fn vec3(&mut self) -> Vec3 {
        Vec3::new(self.f32(), self.f32(), self.f32())
    }
}

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes(data);
    let flags = b.u8();
    let size = b.u8();
    let camera = if flags & 1 == 0 {
        Camera::default()
    } else {
        Camera {
            eye: b.vec3(),
            target: b.vec3(),
            up: b.vec3(),
            fov_y_deg: b.f32(),
            near: b.f32(),
            far: b.f32(),
        }
    };
    let settings = Settings {
        width: 1 + u32::from(size & 15),
        height: 1 + u32::from(size >> 4),
        samples: 1 + u32::from((flags >> 1) & 3),
        background: Vec3::new(0.1, 0.2, 0.3),
        shading: match (flags >> 3) % 3 {
            0 => ShadingMode::Flat,
            1 => ShadingMode::Gouraud,
            _ => ShadingMode::Phong,
        },
        interpolation: if flags & 0x20 == 0 {
            Interpolation::Perspective
        } else {
            Interpolation::Screen
        },
        cull_backfaces: flags & 0x40 != 0,
    };
    let polygons = flags & 0x80 != 0;
    let nv = 1 + usize::from(b.u8() % 16);
    let positions: Vec<Vec3> = (0..nv).map(|_| b.vec3()).collect();
    let normals: Vec<Vec3> = (0..nv).map(|_| b.vec3()).collect();
    let light = b.vec3();
    // The rest: corner indices, each byte taken modulo the vertex count (so the mesh is valid
    // and only the geometry is hostile).
    let corners: Vec<u32> = b.0.iter().map(|&i| u32::from(i) % nv as u32).collect();
    let (triangles, source_face, indices, offsets);
    let faces;
    let primitives = if polygons {
        // Polygons of 3 to 6 corners.
        let mut off = vec![0u32];
        let mut at = 0usize;
        let mut k = 0usize;
        while at + 3 <= corners.len() {
            let n = (3 + k % 4).min(corners.len() - at);
            at += n;
            off.push(at as u32);
            k += 1;
        }
        indices = corners[..at].to_vec();
        offsets = off;
        faces = offsets.len() - 1;
        Primitives::Polygons {
            indices: &indices,
            offsets: &offsets,
        }
    } else {
        triangles = corners
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect::<Vec<_>>();
        faces = triangles.len();
        source_face = (0..faces as u32).collect::<Vec<_>>();
        Primitives::Triangles {
            triangles: &triangles,
            source_face: &source_face,
        }
    };
    let face_normals: Vec<Vec3> = (0..faces).map(|i| normals[i % nv]).collect();
    let face_centroids: Vec<Vec3> = (0..faces).map(|i| positions[i % nv]).collect();
    let face_materials: Vec<u32> = (0..faces).map(|i| (i % 2) as u32).collect();
    let materials = [
        Material::grey(0.2, 0.6, 0.3, 20.0),
        Material::grey(0.1, 0.8, 0.0, 1.0),
    ];
    let mesh = DrawMesh {
        positions: &positions,
        normals: &normals,
        colors: None,
        primitives,
        face_normals: &face_normals,
        face_centroids: &face_centroids,
        face_materials: &face_materials,
        materials: &materials,
        clusters: None,
    };
    let lighting = Lighting {
        ambient: Vec3::splat(0.3),
        lights: vec![
            Light::point(light, Vec3::ONE),
            Light::directional(Vec3::new(-1.0, -1.0, -1.0), Vec3::splat(0.5)),
        ],
        ..Lighting::default()
    };
    // Triangles render again with their clusters' bounds (culling a cluster at a time).
    let clusters = match mesh.primitives {
        Primitives::Triangles { triangles, .. } => {
            ClusterBounds::of_triangles(&positions, triangles)
        }
        Primitives::Polygons { .. } => Vec::new(),
    };
    let with_clusters = DrawMesh {
        clusters: Some(&clusters),
        ..mesh
    };
    let mut renderer = Renderer::new();
    for mesh in [mesh, with_clusters] {
        if let Ok(frame) = renderer.render(&camera, &lighting, &[mesh], &settings) {
            assert_eq!(
                frame.pixels().len(),
                (settings.width * settings.height) as usize
            );
            for p in frame.pixels() {
                assert!(p.iter().all(|v| v.is_finite()), "pixel {p:?}");
                assert!((0.0..=1.0).contains(&p[3]), "coverage {}", p[3]);
            }
        }
    }
});
