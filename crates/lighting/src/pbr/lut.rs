//! The split-sum BRDF table of Karis 2013 and the environment terms of the PBR material, with
//! the multiple-scattering compensation of Fdez-Aguera 2019 as the Khronos sample viewer applies
//! it (`getIBLGGXFresnel` in its `ibl.glsl`).
//!
//! The split sum approximates the specular environment integral by
//! `(integral of Li D cos) (integral of f cos) = prefiltered(R, roughness) (F0 A + B)`, where
//!
//! ```text
//! A = (1 / S) sum_k (1 - Fc_k) G_vis_k,   B = (1 / S) sum_k Fc_k G_vis_k,
//! Fc = (1 - V.H)^5,                        G_vis = G (V.H) / ((N.H) (N.V)) = 4 V (N.L) (V.H) / (N.H)
//! ```
//!
//! over `S` normals drawn from `D(H) (N.H)` (Karis 2013, "Real Shading in Unreal Engine 4",
//! `IntegrateBRDF`), with `V = (sqrt(1 - (N.V)^2), 0, N.V)`. The table is computed at start-up,
//! not loaded: [`LUT_SIZE`] x [`LUT_SIZE`] texels on the grid `i / (LUT_SIZE - 1)` of `N.V`
//! and the perceptual roughness (so that both ends, roughness 1 and `N.V = 1`, are texels
//! rather than clamped extrapolations), [`LUT_SAMPLES`] Hammersley points each.

use std::f32::consts::PI;

use glam::Vec3;

use super::sample::hammersley;
use super::{DIELECTRIC_F0, PbrMaterial, SmithForm, brdf};

/// Texels along each axis of [`BrdfLut::new`]'s table.
pub const LUT_SIZE: usize = 32;

/// Hammersley points per texel of [`BrdfLut::new`]'s table.
pub const LUT_SAMPLES: u32 = 1024;

/// Karis's `IntegrateBRDF(N.V, roughness)`: the scale `A` and bias `B` of `F0` in the
/// directional albedo `F0 A + B` of the specular lobe, by `samples` normals drawn from
/// `D(H) (N.H)` (see the module's equations). `alpha = roughness^2`, raised to [`super::MIN_ALPHA`].
#[must_use]
pub fn integrate_brdf(form: SmithForm, n_dot_v: f32, roughness: f32, samples: u32) -> [f32; 2] {
    let n_dot_v = n_dot_v.clamp(1e-4, 1.0);
    let alpha = brdf::alpha_from_roughness(roughness).max(super::MIN_ALPHA);
    let a2 = alpha * alpha;
    let v = Vec3::new((1.0 - n_dot_v * n_dot_v).sqrt(), 0.0, n_dot_v);
    let (mut a, mut b) = (0.0f64, 0.0f64);
    for i in 0..samples {
        let [u1, u2] = hammersley(i, samples);
        // Inverse of the CDF of D(H) (N.H) in cos(theta_H) (Karis's ImportanceSampleGGX).
        let cos_h = ((1.0 - u2) / (1.0 + (a2 - 1.0) * u2)).max(0.0).sqrt();
        let sin_h = (1.0 - cos_h * cos_h).max(0.0).sqrt();
        let (s, c) = (2.0 * PI * u1).sin_cos();
        let h = Vec3::new(sin_h * c, sin_h * s, cos_h);
        let v_dot_h = v.dot(h);
        let l = 2.0 * v_dot_h * h - v;
        if l.z <= 0.0 || v_dot_h <= 0.0 || cos_h <= 0.0 {
            continue;
        }
        let vis = brdf::visibility(form, alpha, l.z, n_dot_v, l.dot(h), v_dot_h);
        let g_vis = 4.0 * vis * l.z * v_dot_h / cos_h;
        let fc = brdf::schlick_weight(v_dot_h);
        a += f64::from((1.0 - fc) * g_vis);
        b += f64::from(fc * g_vis);
    }
    let n = f64::from(samples.max(1));
    [(a / n) as f32, (b / n) as f32]
}

/// The split-sum table `(A, B)` over `N.V` and perceptual roughness, bilinearly interpolated.
#[derive(Clone, Debug, PartialEq)]
pub struct BrdfLut {
    size: usize,
    form: SmithForm,
    /// Row-major: roughness rows, `N.V` columns.
    texels: Vec<[f32; 2]>,
}

impl BrdfLut {
    /// The table at [`LUT_SIZE`] x [`LUT_SIZE`] with [`LUT_SAMPLES`] samples per texel.
    #[must_use]
    pub fn new(form: SmithForm) -> Self {
        Self::with_resolution(form, LUT_SIZE, LUT_SAMPLES)
    }

    /// The table at `size` x `size` (at least 2) with `samples` per texel.
    #[must_use]
    pub fn with_resolution(form: SmithForm, size: usize, samples: u32) -> Self {
        let size = size.max(2);
        let node = |i: usize| i as f32 / (size - 1) as f32;
        let texels = (0..size * size)
            .map(|k| integrate_brdf(form, node(k % size), node(k / size), samples))
            .collect();
        Self { size, form, texels }
    }

    /// Texels along each axis.
    #[must_use]
    pub fn size(&self) -> usize {
        self.size
    }

    /// The Smith form the table was integrated with.
    #[must_use]
    pub fn form(&self) -> SmithForm {
        self.form
    }

    /// `(A, B)` at `n_dot_v` and perceptual `roughness`, both clamped to `[0, 1]`: bilinear
    /// between the grid's texels.
    #[must_use]
    pub fn lookup(&self, n_dot_v: f32, roughness: f32) -> [f32; 2] {
        let n = self.size;
        let coord = |t: f32| {
            let x = t.clamp(0.0, 1.0) * (n - 1) as f32;
            let i = (x as usize).min(n - 2);
            (i, x - i as f32)
        };
        let (x, fx) = coord(n_dot_v);
        let (y, fy) = coord(roughness);
        let at = |i: usize, j: usize| self.texels[j * n + i];
        let lerp =
            |p: [f32; 2], q: [f32; 2], t: f32| [p[0] + (q[0] - p[0]) * t, p[1] + (q[1] - p[1]) * t];
        lerp(
            lerp(at(x, y), at(x + 1, y), fx),
            lerp(at(x, y + 1), at(x + 1, y + 1), fx),
            fy,
        )
    }
}

/// The specular lobe's directional albedo with Fdez-Aguera's multiple-scattering term, as the
/// Khronos sample viewer's `getIBLGGXFresnel` computes it (Fdez-Aguera 2019, "A
/// Multiple-Scattering Microfacet Model for Real-Time Image-based Lighting", JCGT 8(1), with the
/// roughness-dependent Fresnel of its section 5):
///
/// ```text
/// Fr     = max(1 - roughness, F0) - F0
/// k_S    = F0 + Fr (1 - N.V)^5
/// FssEss = w (k_S A + B)
/// Ems    = 1 - (A + B)
/// F_avg  = w (F0 + (1 - F0) / 21)
/// FmsEms = Ems FssEss F_avg / (1 - F_avg Ems)
/// result = FssEss + FmsEms
/// ```
///
/// with `(A, B)` from the table at `(N.V, roughness)` and the specular weight `w` (1 without
/// KHR_materials_specular).
#[must_use]
pub fn multiscatter_fresnel(
    f0: Vec3,
    specular_weight: f32,
    n_dot_v: f32,
    roughness: f32,
    ab: [f32; 2],
) -> Vec3 {
    let n_dot_v = n_dot_v.clamp(0.0, 1.0);
    let fr = Vec3::splat(1.0 - roughness).max(f0) - f0;
    let k_s = f0 + fr * brdf::schlick_weight(n_dot_v);
    let fss_ess = specular_weight * (k_s * ab[0] + Vec3::splat(ab[1]));
    let ems = 1.0 - (ab[0] + ab[1]);
    let f_avg = specular_weight * (f0 + (Vec3::ONE - f0) / 21.0);
    let fms_ems = ems * fss_ess * f_avg / (Vec3::ONE - f_avg * ems);
    fss_ess + fms_ems
}

/// What the environment's two prefiltered lookups are multiplied by at one point.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct EnvironmentWeights {
    /// Times the diffuse lookup `E(N) / pi` (the cosine-weighted mean radiance about `N`).
    pub diffuse: Vec3,
    /// Times the specular lookup: the radiance prefiltered by GGX at the roughness, in the
    /// reflected direction `R = 2 (N.V) N - V`.
    pub specular: Vec3,
}

impl PbrMaterial {
    /// The split-sum weights of the environment at `n_dot_v`, as the Khronos sample viewer mixes
    /// them (`pbr.frag`, with [`multiscatter_fresnel`] as `getIBLGGXFresnel`):
    ///
    /// ```text
    /// F_d = multiscatter_fresnel(0.04, 1, N.V, roughness)      (dielectric)
    /// F_m = multiscatter_fresnel(baseColor, 1, N.V, roughness) (metal)
    /// L = mix(mix(baseColor E/pi, prefiltered, F_d), F_m prefiltered, metallic)
    /// diffuse  = (1 - metallic) (1 - F_d) baseColor
    /// specular = (1 - metallic) F_d + metallic F_m
    /// ```
    ///
    /// Occlusion multiplies both weights (glTF applies it to the environment term only).
    #[must_use]
    pub fn environment_weights(&self, lut: &BrdfLut, n_dot_v: f32) -> EnvironmentWeights {
        let roughness = self.roughness.clamp(0.0, 1.0);
        let ab = lut.lookup(n_dot_v, roughness);
        let dielectric =
            multiscatter_fresnel(Vec3::splat(DIELECTRIC_F0), 1.0, n_dot_v, roughness, ab);
        let metal = multiscatter_fresnel(self.base_color, 1.0, n_dot_v, roughness, ab);
        let m = self.metallic;
        EnvironmentWeights {
            diffuse: (1.0 - m) * (Vec3::ONE - dielectric) * self.base_color,
            specular: (1.0 - m) * dielectric + m * metal,
        }
    }
}
