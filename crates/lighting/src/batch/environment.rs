//! The environment term added to a batch's lanes, lane by lane in scalar code.

use glam::Vec3;

use super::{LANES, Lanes, MaterialBatch, PointBatch};
use crate::{Environment, Lighting, Material, SpecularModel};

/// Material `i` of a [`MaterialBatch`].
#[inline]
pub(super) fn lane_material(materials: &MaterialBatch, i: usize) -> Material {
    let at = |k: &[Lanes; 3]| Vec3::new(k[0][i], k[1][i], k[2][i]);
    Material::new(
        at(&materials.ka),
        at(&materials.kd),
        at(&materials.ks),
        materials.n[i],
    )
}

/// `I += Ka t E(N) / pi + Ks S_n(R)` in every lane, as [`Lighting::shade`] adds the environment
/// (last, with `N = normalize_or_zero(n)`, `V = normalize_or_zero(eye - p)` and `Ka` tinted),
/// lane by lane in scalar code: the map lookups do not vectorise, and the lanes without an
/// environment never come here.
#[inline(never)]
fn add_environment(
    environment: &Environment,
    model: SpecularModel,
    material: impl Fn(usize) -> Material,
    points: &PointBatch,
    eye: Vec3,
    out: &mut [Lanes; 3],
) {
    for i in 0..LANES {
        let p = PointBatch::lane(&points.p, i);
        let n = PointBatch::lane(&points.n, i).normalize_or_zero();
        let t = PointBatch::lane(&points.tint, i);
        let m = material(i);
        let tinted = Material {
            ka: m.ka * t,
            kd: m.kd * t,
            ..m
        };
        let v = (eye - p).normalize_or_zero();
        let (diffuse, reflected) = environment.terms(&tinted, n, v, model);
        let add = diffuse + reflected;
        for (o, a) in out.iter_mut().zip(add.to_array()) {
            o[i] += a;
        }
    }
}

impl Lighting {
    /// [`add_environment`] with this lighting's map and specular model, where it has a map;
    /// nothing otherwise (the branch is outside the lanes).
    #[inline]
    pub(super) fn add_environment_lanes(
        &self,
        material: impl Fn(usize) -> Material,
        points: &PointBatch,
        eye: Vec3,
        out: &mut [Lanes; 3],
    ) {
        if let Some(environment) = &self.environment {
            add_environment(environment, self.specular, material, points, eye, out);
        }
    }
}
