//! The metallic-roughness BRDF of glTF 2.0 (specification, Appendix B), term by term.
//!
//! Notation is the specification's: unit vectors `N` (normal), `V` (towards the viewer), `L`
//! (towards the light), the half vector `H = normalize(L + V)`, `alpha = roughness^2`, and the
//! step function `chi+(x)` (1 for `x > 0`, else 0).

use std::f32::consts::PI;

use glam::Vec3;

/// `F0` of the dielectric layer: `((ior - 1) / (ior + 1))^2 = 0.04` for the specification's
/// `ior = 1.5`.
pub const DIELECTRIC_F0: f32 = 0.04;

/// The smallest `alpha` the material evaluators use: below it the GGX distribution is a spike
/// narrower than `f32` can integrate (`D(N.H = 1) = 1 / (pi alpha^2)` overflows the sums at
/// `alpha = 0`). `1e-3` is roughness 0.032, as sharp as any glTF viewer draws.
pub const MIN_ALPHA: f32 = 1e-3;

/// Which form of the Smith joint masking-shadowing function the specular lobe uses.
///
/// The specification's Appendix B writes the separable form. The Khronos sample viewer, Filament
/// and three.js use the height-correlated form of Heitz 2014 (eq. 99), which loses a little less
/// energy at grazing angles. Both are offered so that images can be compared with the viewers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SmithForm {
    /// `G = G1(L) G1(V)` (Appendix B).
    #[default]
    Separable,
    /// `G = 1 / (1 + Lambda(L) + Lambda(V))` (Heitz 2014).
    HeightCorrelated,
}

/// `alpha = roughness^2`, the GGX width (Appendix B: "alpha = roughness ^ 2").
#[inline]
#[must_use]
pub fn alpha_from_roughness(roughness: f32) -> f32 {
    roughness * roughness
}

/// Schlick's Fresnel, per channel (Appendix B, `fresnel_mix` / `conductor_fresnel`):
///
/// `F = F0 + (1 - F0) (1 - |V.H|)^5`
#[inline]
#[must_use]
pub fn fresnel_schlick(f0: Vec3, v_dot_h: f32) -> Vec3 {
    f0 + (Vec3::ONE - f0) * schlick_weight(v_dot_h)
}

/// `(1 - |V.H|)^5`, the weight Schlick's Fresnel gives `1 - F0`.
#[inline]
#[must_use]
pub fn schlick_weight(v_dot_h: f32) -> f32 {
    let m = (1.0 - v_dot_h.abs()).clamp(0.0, 1.0);
    let m2 = m * m;
    m2 * m2 * m
}

/// The Trowbridge-Reitz / GGX microfacet distribution (Appendix B):
///
/// `D = alpha^2 chi+(N.H) / (pi ((N.H)^2 (alpha^2 - 1) + 1)^2)`
#[inline]
#[must_use]
pub fn ggx_distribution(alpha: f32, n_dot_h: f32) -> f32 {
    if n_dot_h <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    let d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    a2 / (PI * d * d)
}

/// One direction's factor of the separable Smith function (Appendix B):
///
/// `G1(X) = 2 |N.X| chi+(H.X) / (|N.X| + sqrt(alpha^2 + (1 - alpha^2) (N.X)^2))`
///
/// (also the masking function of GGX's visible normals, Heitz 2018 eq. 2, with `chi+(H.X) = 1`).
#[inline]
#[must_use]
pub fn smith_g1(alpha: f32, n_dot_x: f32, h_dot_x: f32) -> f32 {
    if h_dot_x <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    let c = n_dot_x.abs();
    let denominator = c + (a2 + (1.0 - a2) * c * c).sqrt();
    if denominator > 0.0 {
        2.0 * c / denominator
    } else {
        0.0
    }
}

/// The visibility function `V = G / (4 |N.L| |N.V|)` with the separable Smith `G` (Appendix B):
///
/// `V = chi+(H.L) / (|N.L| + sqrt(alpha^2 + (1 - alpha^2) (N.L)^2))
///    * chi+(H.V) / (|N.V| + sqrt(alpha^2 + (1 - alpha^2) (N.V)^2))`
#[inline]
#[must_use]
pub fn visibility_separable(
    alpha: f32,
    n_dot_l: f32,
    n_dot_v: f32,
    h_dot_l: f32,
    h_dot_v: f32,
) -> f32 {
    if h_dot_l <= 0.0 || h_dot_v <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    let half = |c: f32| {
        let c = c.abs();
        c + (a2 + (1.0 - a2) * c * c).sqrt()
    };
    let denominator = half(n_dot_l) * half(n_dot_v);
    if denominator > 0.0 {
        1.0 / denominator
    } else {
        0.0
    }
}

/// The visibility function `V = G / (4 |N.L| |N.V|)` with the height-correlated Smith `G`
/// (Heitz 2014, eq. 99; the Khronos sample viewer's `V_GGX`):
///
/// `V = chi+(H.L) chi+(H.V) 0.5 / (|N.L| sqrt(alpha^2 + (1 - alpha^2) (N.V)^2)
///                                + |N.V| sqrt(alpha^2 + (1 - alpha^2) (N.L)^2))`
#[inline]
#[must_use]
pub fn visibility_height_correlated(
    alpha: f32,
    n_dot_l: f32,
    n_dot_v: f32,
    h_dot_l: f32,
    h_dot_v: f32,
) -> f32 {
    if h_dot_l <= 0.0 || h_dot_v <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    let (l, v) = (n_dot_l.abs(), n_dot_v.abs());
    let denominator = l * (a2 + (1.0 - a2) * v * v).sqrt() + v * (a2 + (1.0 - a2) * l * l).sqrt();
    if denominator > 0.0 {
        0.5 / denominator
    } else {
        0.0
    }
}

/// [`visibility_separable`] or [`visibility_height_correlated`].
#[inline]
#[must_use]
pub fn visibility(
    form: SmithForm,
    alpha: f32,
    n_dot_l: f32,
    n_dot_v: f32,
    h_dot_l: f32,
    h_dot_v: f32,
) -> f32 {
    match form {
        SmithForm::Separable => visibility_separable(alpha, n_dot_l, n_dot_v, h_dot_l, h_dot_v),
        SmithForm::HeightCorrelated => {
            visibility_height_correlated(alpha, n_dot_l, n_dot_v, h_dot_l, h_dot_v)
        }
    }
}

/// The microfacet specular BRDF without Fresnel (Appendix B, `specular_brdf(alpha)`):
///
/// `MicrofacetBRDF = G D / (4 |N.L| |N.V|) = V D`
#[inline]
#[must_use]
pub fn specular_brdf(form: SmithForm, alpha: f32, n: Vec3, v: Vec3, l: Vec3) -> f32 {
    let h = (l + v).normalize_or_zero();
    if h == Vec3::ZERO {
        return 0.0;
    }
    ggx_distribution(alpha, n.dot(h))
        * visibility(form, alpha, n.dot(l), n.dot(v), h.dot(l), h.dot(v))
}

/// The Lambertian diffuse BRDF (Appendix B, `diffuse_brdf(color)`): `color / pi`.
#[inline]
#[must_use]
pub fn lambert_brdf(color: Vec3) -> Vec3 {
    color * (1.0 / PI)
}
