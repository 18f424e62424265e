//! Importance sampling of the PBR material for a path tracer: GGX visible normals (Heitz 2018)
//! for the specular lobe, cosine-weighted directions for the diffuse one, mixed.
//!
//! Local frames have the normal on +Z.

use std::f32::consts::PI;

use glam::Vec3;

use super::{PbrMaterial, SmithForm, brdf};

/// One sampled direction with its density and `f cos / pdf`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrdfSample {
    /// Unit direction towards the light (world space).
    pub l: Vec3,
    /// Its density per steradian under [`PbrMaterial::pdf`].
    pub pdf: f32,
    /// `f(N, V, L) (N.L) / pdf`, per channel: what the sampled radiance is multiplied by.
    pub weight: Vec3,
}

/// The `i`-th of `n` Hammersley points `(i / n, radical_inverse_2(i))` in `[0, 1)^2`.
#[inline]
#[must_use]
pub fn hammersley(i: u32, n: u32) -> [f32; 2] {
    let radical = f64::from(i.reverse_bits()) / 4_294_967_296.0;
    [(f64::from(i) / f64::from(n)) as f32, radical as f32]
}

/// A cosine-weighted direction about +Z (Malley's method: a uniform disk point lifted to the
/// hemisphere), density `cos(theta) / pi`.
#[inline]
#[must_use]
pub fn sample_cosine(u: [f32; 2]) -> Vec3 {
    let r = u[0].sqrt();
    let phi = 2.0 * PI * u[1];
    let (s, c) = phi.sin_cos();
    Vec3::new(r * c, r * s, (1.0 - u[0]).max(0.0).sqrt())
}

/// A microfacet normal drawn from GGX's distribution of normals visible from `v` (unit, local
/// frame, `v.z > 0`), isotropic `alpha` (Heitz 2018, "Sampling the GGX Distribution of Visible
/// Normals", JCGT 7(4), listing 1):
///
/// ```text
/// Vh = normalize(alpha Vx, alpha Vy, Vz)                   (the view in the hemisphere frame)
/// T1 = (Vh.z < 1) ? normalize(-Vh.y, Vh.x, 0) : (1, 0, 0), T2 = Vh x T1
/// r = sqrt(u1), phi = 2 pi u2, t1 = r cos phi, t2 = r sin phi
/// s = (1 + Vh.z) / 2, t2 = (1 - s) sqrt(1 - t1^2) + s t2
/// Nh = t1 T1 + t2 T2 + sqrt(max(0, 1 - t1^2 - t2^2)) Vh
/// Ne = normalize(alpha Nh.x, alpha Nh.y, max(0, Nh.z))
/// ```
///
/// Its density is [`ggx_vndf_pdf`].
#[must_use]
pub fn sample_ggx_vndf(alpha: f32, v: Vec3, u: [f32; 2]) -> Vec3 {
    let vh = Vec3::new(alpha * v.x, alpha * v.y, v.z).normalize_or(Vec3::Z);
    let len2 = vh.x * vh.x + vh.y * vh.y;
    let t1 = if len2 > 0.0 {
        Vec3::new(-vh.y, vh.x, 0.0) / len2.sqrt()
    } else {
        Vec3::X
    };
    let t2 = vh.cross(t1);
    let r = u[0].sqrt();
    let (s_phi, c_phi) = (2.0 * PI * u[1]).sin_cos();
    let p1 = r * c_phi;
    let s = 0.5 * (1.0 + vh.z);
    let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * r * s_phi;
    let nh = p1 * t1 + p2 * t2 + (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt() * vh;
    Vec3::new(alpha * nh.x, alpha * nh.y, nh.z.max(0.0)).normalize_or(Vec3::Z)
}

/// The density of [`sample_ggx_vndf`]'s normal `h` (Heitz 2018, eq. 3):
///
/// `D_V(H) = G1(V) max(V.H, 0) D(H) / (N.V)`,
///
/// local frame (`N = +Z`), zero where `V.z <= 0`.
#[inline]
#[must_use]
pub fn ggx_vndf_pdf(alpha: f32, v: Vec3, h: Vec3) -> f32 {
    if v.z <= 0.0 {
        return 0.0;
    }
    let v_dot_h = v.dot(h);
    brdf::smith_g1(alpha, v.z, v_dot_h) * v_dot_h.max(0.0) * brdf::ggx_distribution(alpha, h.z)
        / v.z
}

impl PbrMaterial {
    /// The probability of drawing from the specular lobe: the specular share of the
    /// directional albedo estimated by Schlick's Fresnel at `N.V`, mean over channels.
    fn specular_probability(&self, n_dot_v: f32) -> f32 {
        let s = brdf::schlick_weight(n_dot_v);
        let m = self.metallic;
        let dielectric = super::DIELECTRIC_F0 + (1.0 - super::DIELECTRIC_F0) * s;
        let specular = (1.0 - m) * dielectric
            + m * brdf::fresnel_schlick(self.base_color, n_dot_v).element_sum() / 3.0;
        let diffuse = (1.0 - m) * (1.0 - dielectric) * self.base_color.element_sum() / 3.0;
        let total = specular + diffuse;
        if total > 0.0 { specular / total } else { 1.0 }
    }

    /// The density [`PbrMaterial::sample`] draws `l` with, per steradian:
    ///
    /// `pdf(L) = p_s D_V(H) / (4 V.H) + (1 - p_s) max(N.L, 0) / pi`
    ///
    /// where `p_s` is the specular lobe's probability and `D_V(H) / (4 V.H)` the visible-normal
    /// density moved from `H` to `L` by the reflection's Jacobian `1 / (4 V.H)`.
    #[must_use]
    pub fn pdf(&self, n: Vec3, v: Vec3, l: Vec3) -> f32 {
        let (t, b) = n.any_orthonormal_pair();
        let local = |x: Vec3| Vec3::new(x.dot(t), x.dot(b), x.dot(n));
        let (vl, ll) = (local(v), local(l));
        if vl.z <= 0.0 || ll.z <= 0.0 {
            return 0.0;
        }
        self.pdf_local(vl, ll)
    }

    fn pdf_local(&self, v: Vec3, l: Vec3) -> f32 {
        let p_s = self.specular_probability(v.z);
        let h = (v + l).normalize_or(Vec3::Z);
        let v_dot_h = v.dot(h);
        let specular = if v_dot_h > 0.0 {
            ggx_vndf_pdf(self.alpha(), v, h) / (4.0 * v_dot_h)
        } else {
            0.0
        };
        p_s * specular + (1.0 - p_s) * l.z.max(0.0) / PI
    }

    /// Draws a direction `L` for unit `n` and `v` (towards the viewer) from three uniform
    /// numbers in `[0, 1)`: `u[0]` picks the lobe (specular with the probability `p_s` of
    /// [`PbrMaterial::pdf`]), `u[1], u[2]` the direction, by [`sample_ggx_vndf`] reflected
    /// about the drawn normal (`L = 2 (V.H) H - V`) or by [`sample_cosine`].
    ///
    /// The returned weight `f (N.L) / pdf` uses the density of the mixture, so the estimator is
    /// unbiased for the whole BRDF whichever lobe was drawn. `None` where `N.V <= 0` (the viewer
    /// is below the shading normal's horizon) or the direction falls below the surface.
    #[must_use]
    pub fn sample(&self, form: SmithForm, n: Vec3, v: Vec3, u: [f32; 3]) -> Option<BrdfSample> {
        let (t, b) = n.any_orthonormal_pair();
        let vl = Vec3::new(v.dot(t), v.dot(b), v.dot(n));
        if vl.z <= 0.0 {
            return None;
        }
        let ll = if u[0] < self.specular_probability(vl.z) {
            let h = sample_ggx_vndf(self.alpha(), vl, [u[1], u[2]]);
            2.0 * vl.dot(h) * h - vl
        } else {
            sample_cosine([u[1], u[2]])
        };
        if ll.z <= 0.0 {
            return None;
        }
        let pdf = self.pdf_local(vl, ll);
        if !(pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        let l = (t * ll.x + b * ll.y + n * ll.z).normalize_or(n);
        let weight = self.eval(form, n, v, l) * (ll.z / pdf);
        Some(BrdfSample { l, pdf, weight })
    }
}
