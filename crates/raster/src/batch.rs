//! The illumination model evaluated for eight points at once (structure of arrays).
//!
//! `I = Ka Ia + sum_l att_l Il (Kd max(N.L, 0) + Ks spec)` with `spec = max(R.V, 0)^n` or
//! `max(N.H, 0)^n`, exactly as [`illum_lighting::Lighting::shade`] computes it: the same
//! operations in the same order, so each lane is bit-identical to the scalar call (IEEE `sqrt`,
//! `/` and `*` round the same in vector registers). Lanes are independent, so the long
//! `sqrt`/`div`/`pow` dependency chains of neighbouring samples overlap instead of queueing.
//! Only point and directional lights take this path (spots and shadow tests use the scalar one).

use glam::Vec3;
use illum_lighting::{Light, Lighting, Material, SpecularModel};

/// Lanes per batch.
pub(crate) const LANES: usize = 8;

type L = [f32; LANES];

/// One light, prepared for the batch.
#[derive(Clone, Copy, Debug)]
enum FastLight {
    /// `att = 1 / (d^p + K)`; `p == 0` gives the constant `1 / (1 + K)` (`d^0 = 1`).
    Point {
        position: Vec3,
        intensity: Vec3,
        p: f32,
        k: f32,
    },
    /// `L = -direction`.
    Directional { l: Vec3, intensity: Vec3 },
}

/// The lights of a frame in the batch form, or `None` if some light needs the scalar path.
#[derive(Clone, Debug, Default)]
pub(crate) struct FastLights {
    lights: Vec<FastLight>,
    ambient: Vec3,
    blinn: bool,
}

impl FastLights {
    /// Fills `self` from `lighting`; false if a light kind is not supported here.
    pub fn prepare(&mut self, lighting: &Lighting) -> bool {
        self.lights.clear();
        self.ambient = lighting.ambient;
        self.blinn = lighting.specular == SpecularModel::Blinn;
        for light in &lighting.lights {
            self.lights.push(match *light {
                Light::Point {
                    position,
                    intensity,
                    attenuation,
                } => FastLight::Point {
                    position,
                    intensity,
                    p: attenuation.p,
                    k: attenuation.k,
                },
                Light::Directional {
                    direction,
                    intensity,
                } => FastLight::Directional {
                    l: -direction,
                    intensity,
                },
                Light::Spot { .. } => return false,
            });
        }
        true
    }
}

/// Up to [`LANES`] points waiting to be shaded, and where their colours go.
#[derive(Clone, Debug, Default)]
pub(crate) struct Batch {
    pub len: usize,
    pub slot: [u32; LANES],
    p: [L; 3],
    n: [L; 3],
    ka: [L; 3],
    kd: [L; 3],
    ks: [L; 3],
    e: L,
}

impl Batch {
    /// Adds a point with normal `n` (normalized here, zero if it cannot be); returns true when
    /// the batch is full.
    #[inline]
    pub fn push(&mut self, slot: u32, m: &Material, p: Vec3, n: Vec3) -> bool {
        let i = self.len;
        self.slot[i] = slot;
        for (c, (pc, nc)) in self.p.iter_mut().zip(&mut self.n).enumerate() {
            pc[i] = p[c];
            nc[i] = n[c];
        }
        for c in 0..3 {
            self.ka[c][i] = m.ka[c];
            self.kd[c][i] = m.kd[c];
            self.ks[c][i] = m.ks[c];
        }
        self.e[i] = m.n;
        self.len += 1;
        self.len == LANES
    }

    /// Shades the first `len` lanes (the rest are computed and ignored); colours in `out`.
    pub fn shade(&mut self, lights: &FastLights, eye: Vec3, out: &mut [Vec3; LANES]) {
        // Unused lanes repeat lane 0 so that they compute finite values.
        for i in self.len..LANES {
            for c in 0..3 {
                self.p[c][i] = self.p[c][0];
                self.n[c][i] = self.n[c][0];
            }
        }
        let [px, py, pz] = self.p;
        // N = normalize_or_zero(n), as the scalar path does before calling the model.
        let [mut nx, mut ny, mut nz] = self.n;
        for i in 0..LANES {
            let (x, y, z) = (nx[i], ny[i], nz[i]);
            let rcp = 1.0 / ((x * x) + (y * y) + (z * z)).sqrt();
            let ok = rcp.is_finite() && rcp > 0.0;
            nx[i] = if ok { x * rcp } else { 0.0 };
            ny[i] = if ok { y * rcp } else { 0.0 };
            nz[i] = if ok { z * rcp } else { 0.0 };
        }
        // V = normalize_or_zero(eye - p).
        let (mut vx, mut vy, mut vz) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
        for i in 0..LANES {
            let (x, y, z) = (eye.x - px[i], eye.y - py[i], eye.z - pz[i]);
            let rcp = 1.0 / ((x * x) + (y * y) + (z * z)).sqrt();
            let ok = rcp.is_finite() && rcp > 0.0;
            vx[i] = if ok { x * rcp } else { 0.0 };
            vy[i] = if ok { y * rcp } else { 0.0 };
            vz[i] = if ok { z * rcp } else { 0.0 };
        }
        // I = Ka Ia.
        let mut acc = [[0.0; LANES]; 3];
        for (c, a) in acc.iter_mut().enumerate() {
            for (a, ka) in a.iter_mut().zip(&self.ka[c]) {
                *a = ka * lights.ambient[c];
            }
        }
        let mut lx = [0.0; LANES];
        let mut ly = [0.0; LANES];
        let mut lz = [0.0; LANES];
        let mut dist = [0.0; LANES];
        let mut base = [0.0; LANES];
        let mut ndl = [0.0; LANES];
        let mut live = [false; LANES];
        for light in &lights.lights {
            let (intensity, att_p) = match *light {
                FastLight::Point {
                    position,
                    intensity,
                    p,
                    ..
                } => {
                    for i in 0..LANES {
                        let (x, y, z) =
                            (position.x - px[i], position.y - py[i], position.z - pz[i]);
                        let d = ((x * x) + (y * y) + (z * z)).sqrt();
                        dist[i] = d;
                        live[i] = d > 0.0 && d.is_finite();
                        lx[i] = x / d;
                        ly[i] = y / d;
                        lz[i] = z / d;
                    }
                    (intensity, Some(p))
                }
                FastLight::Directional { l, intensity } => {
                    lx = [l.x; LANES];
                    ly = [l.y; LANES];
                    lz = [l.z; LANES];
                    live = [true; LANES];
                    (intensity, None)
                }
            };
            // N.L and the specular base (R.V or N.H), clamped at 0.
            for i in 0..LANES {
                let d = (nx[i] * lx[i]) + (ny[i] * ly[i]) + (nz[i] * lz[i]);
                ndl[i] = d;
                live[i] &= d > 0.0;
                base[i] = if lights.blinn {
                    let (hx, hy, hz) = (lx[i] + vx[i], ly[i] + vy[i], lz[i] + vz[i]);
                    let rcp = 1.0 / ((hx * hx) + (hy * hy) + (hz * hz)).sqrt();
                    if rcp.is_finite() && rcp > 0.0 {
                        let (hx, hy, hz) = (hx * rcp, hy * rcp, hz * rcp);
                        ((nx[i] * hx) + (ny[i] * hy) + (nz[i] * hz)).max(0.0)
                    } else {
                        -1.0 // H undefined: no specular
                    }
                } else {
                    let s = 2.0 * d;
                    let (rx, ry, rz) = (s * nx[i] - lx[i], s * ny[i] - ly[i], s * nz[i] - lz[i]);
                    ((rx * vx[i]) + (ry * vy[i]) + (rz * vz[i])).max(0.0)
                };
            }
            // The powers: independent scalar calls, one per live lane.
            let mut spec = [0.0; LANES];
            let mut att = [1.0; LANES];
            for i in 0..LANES {
                if live[i] {
                    spec[i] = if base[i] < 0.0 {
                        0.0
                    } else {
                        base[i].powf(self.e[i])
                    };
                }
            }
            if let (Some(p), FastLight::Point { k, .. }) = (att_p, light) {
                if p == 0.0 {
                    // d^0 = 1 for every d (libm's powf too), so att = 1 / (1 + K) exactly.
                    att = [1.0 / (1.0 + k); LANES];
                } else {
                    for i in 0..LANES {
                        if live[i] {
                            att[i] = 1.0 / (dist[i].powf(p) + k);
                        }
                    }
                }
            }
            // I += (Il att) Kd (N.L) + (Il att) Ks spec.
            for (c, a) in acc.iter_mut().enumerate() {
                for i in 0..LANES {
                    let radiance = if att_p.is_some() {
                        intensity[c] * att[i]
                    } else {
                        intensity[c]
                    };
                    let diffuse = radiance * self.kd[c][i] * ndl[i];
                    let specular = radiance * self.ks[c][i] * spec[i];
                    if live[i] {
                        a[i] += diffuse + specular;
                    }
                }
            }
        }
        for (i, o) in out.iter_mut().enumerate() {
            let c = Vec3::new(acc[0][i], acc[1][i], acc[2][i]);
            *o = if c.is_finite() { c } else { Vec3::ZERO };
        }
        self.len = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use illum_lighting::Attenuation;
    use proptest::prelude::*;

    fn unit(v: (f32, f32, f32)) -> Vec3 {
        Vec3::new(v.0, v.1, v.2).normalize_or(Vec3::Z)
    }

    proptest! {
        /// Every lane equals the scalar `Lighting::shade` (given the renormalized normal) to the
        /// last bit.
        #[test]
        fn lanes_equal_scalar_shade(
            pts in prop::collection::vec(((-3.0f32..3.0, -3.0f32..3.0, -3.0f32..3.0), (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)), 1..=LANES),
            mat in (0.0f32..1.0, 0.0f32..1.0, 0.0f32..1.0, 0.0f32..300.0),
            light in ((-5.0f32..5.0, -5.0f32..5.0, -5.0f32..5.0), (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0), 0.0f32..3.0, 0.0f32..2.0),
            blinn in any::<bool>(),
            eye in (-5.0f32..5.0, -5.0f32..5.0, 2.0f32..6.0),
        ) {
            let lighting = Lighting {
                ambient: Vec3::new(0.2, 0.3, 0.4),
                lights: vec![
                    Light::point(Vec3::new(light.0.0, light.0.1, light.0.2), Vec3::new(1.0, 0.9, 0.8))
                        .with_attenuation(Attenuation { p: light.2, k: light.3 }),
                    Light::point(Vec3::new(1.0, 2.0, 3.0), Vec3::ONE),
                    Light::directional(unit(light.1), Vec3::new(0.5, 0.6, 0.7)),
                ],
                specular: if blinn { SpecularModel::Blinn } else { SpecularModel::Phong },
            };
            let m = Material::new(Vec3::new(mat.0, mat.1, 0.5), Vec3::splat(mat.1), Vec3::splat(mat.2), mat.3);
            let eye = Vec3::new(eye.0, eye.1, eye.2);
            let mut fast = FastLights::default();
            prop_assert!(fast.prepare(&lighting));
            let mut batch = Batch::default();
            let pts: Vec<(Vec3, Vec3)> = pts.iter().map(|(p, n)| (Vec3::new(p.0, p.1, p.2), unit(*n))).collect();
            for (i, (p, n)) in pts.iter().enumerate() {
                batch.push(i as u32, &m, *p, *n);
            }
            let mut out = [Vec3::ZERO; LANES];
            batch.shade(&fast, eye, &mut out);
            for (i, (p, n)) in pts.iter().enumerate() {
                let want = lighting.shade(&m, *p, n.normalize_or_zero(), eye);
                let want = if want.is_finite() { want } else { Vec3::ZERO };
                prop_assert_eq!(out[i].to_array().map(f32::to_bits), want.to_array().map(f32::to_bits), "{} vs {}", out[i], want);
            }
        }
    }

    #[test]
    fn spots_take_the_scalar_path() {
        let lighting = Lighting {
            lights: vec![Light::spot(Vec3::Z, Vec3::NEG_Z, Vec3::ONE, 30.0, 2.0)],
            ..Lighting::default()
        };
        assert!(!FastLights::default().prepare(&lighting));
    }
}
