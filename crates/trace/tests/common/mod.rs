//! Geometry shared by the integration tests.
#![allow(dead_code)]

use glam::Vec3;

/// A triangle soup: positions, triangles and per-vertex normals.
pub struct Mesh {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
    pub normals: Vec<Vec3>,
}

impl Mesh {
    pub fn append(&mut self, other: &Mesh) {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.normals.extend_from_slice(&other.normals);
        self.triangles
            .extend(other.triangles.iter().map(|t| t.map(|i| i + base)));
    }

    /// The same surface with unshared vertices and per-face normals (flat shading).
    pub fn flat(&self) -> Mesh {
        let mut out = Mesh {
            positions: vec![],
            triangles: vec![],
            normals: vec![],
        };
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| self.positions[i as usize]);
            let n = (b - a).cross(c - a).normalize();
            let base = out.positions.len() as u32;
            out.positions.extend([a, b, c]);
            out.normals.extend([n, n, n]);
            out.triangles.push([base, base + 1, base + 2]);
        }
        out
    }
}

/// A UV sphere, counter-clockwise seen from outside, smooth radial normals.
pub fn uv_sphere(center: Vec3, radius: f32, segments: u32, rings: u32) -> Mesh {
    let mut positions = vec![];
    let mut normals = vec![];
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            let n = Vec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            positions.push(center + radius * n);
            normals.push(n);
        }
    }
    let mut triangles = vec![];
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let a = r * row + s;
            let b = a + row;
            if r != 0 {
                triangles.push([a, b, a + 1]);
            }
            if r != rings - 1 {
                triangles.push([a + 1, b, b + 1]);
            }
        }
    }
    Mesh {
        positions,
        triangles,
        normals,
    }
}

/// The square `[-h, h]^2` in the plane `z = z0`, facing +z.
pub fn floor(h: f32, z0: f32) -> Mesh {
    Mesh {
        positions: vec![
            Vec3::new(-h, -h, z0),
            Vec3::new(h, -h, z0),
            Vec3::new(h, h, z0),
            Vec3::new(-h, h, z0),
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        normals: vec![Vec3::Z; 4],
    }
}

/// An axis-aligned box `[min, max]`, outward faces, flat normals.
pub fn cuboid(min: Vec3, max: Vec3) -> Mesh {
    let p = |x: bool, y: bool, z: bool| {
        Vec3::new(
            if x { max.x } else { min.x },
            if y { max.y } else { min.y },
            if z { max.z } else { min.z },
        )
    };
    let corners: Vec<Vec3> = (0..8)
        .map(|i| p(i & 1 != 0, i & 2 != 0, i & 4 != 0))
        .collect();
    let faces = [
        [0, 2, 3, 1], // -z
        [4, 5, 7, 6], // +z
        [0, 1, 5, 4], // -y
        [2, 6, 7, 3], // +y
        [0, 4, 6, 2], // -x
        [1, 3, 7, 5], // +x
    ];
    let mut triangles = vec![];
    for f in faces {
        triangles.push([f[0], f[1], f[2]]);
        triangles.push([f[0], f[2], f[3]]);
    }
    Mesh {
        positions: corners,
        triangles,
        normals: vec![Vec3::Z; 8],
    }
    .flat()
}

/// A small deterministic generator for test inputs (xorshift64*).
pub struct Rand(pub u64);

impl Rand {
    pub fn f32(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 40) as f32) / (1u64 << 24) as f32
    }
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.f32()
    }
    pub fn vec(&mut self, lo: f32, hi: f32) -> Vec3 {
        Vec3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }
}
