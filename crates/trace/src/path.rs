//! A path tracer: the global-illumination reference for the local models.

use std::f32::consts::{FRAC_1_PI, PI, TAU};
use std::sync::atomic::{AtomicUsize, Ordering};

use glam::{Mat4, Vec3};
use illum_lighting::{Lighting, Material, SpecularModel, blinn_specular, phong_specular, reflect};
use rayon::prelude::*;

use crate::rng::Pcg32;
use crate::{Ray, ShadowTester, TraceError, TriangleBvh};

/// How the lecture's coefficients become a BRDF `f(L, V)`.
///
/// `alpha` is the angle between `V` and the mirror direction `R = 2 (N.L) N - L`, `theta` the
/// angle between `N` and `L`; `(N.H)^n` replaces `cos^n alpha` with [`SpecularModel::Blinn`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Normalization {
    /// The physically plausible BRDF of Lafortune and Willems (1994), "Using the modified Phong
    /// reflectance model for physically based rendering":
    /// `f = Kd / pi + Ks (n + 2) / (2 pi) cos^n alpha` (Blinn: `Ks (n + 8) / (8 pi) (N.H)^n`,
    /// the usual normalisation of the half-vector lobe). Reciprocal, and energy conserving where
    /// `Kd + Ks <= 1`. A delta light of intensity `Il` then gives `L = f Il cos theta`: the
    /// rasterizer's diffuse term divided by `pi` and its specular term times
    /// `(n + 2) cos theta / (2 pi)`.
    #[default]
    Physical,
    /// The local model read literally: the BRDF above with its diffuse lobe scaled by `pi` and
    /// its specular lobe by `2 pi / (n + 2)` and divided by `cos theta` (Phong's specular term
    /// has no `cos theta` factor), i.e. `f cos theta = Kd cos theta + Ks cos^n alpha`.
    ///
    /// A delta light then gives exactly `Il (Kd max(N.L, 0) + Ks spec)`, the rasterizer's terms,
    /// so that with `max_bounces = 0` and [`PathSettings::local_ambient`] a path-traced image
    /// equals the rasterizer's Phong-shaded one with shadows. Not energy conserving: the diffuse
    /// albedo is `pi Kd`.
    Lecture,
}

/// The sampling settings of [`render_path`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathSettings {
    /// `S`: each pixel is covered by `S x S` sub-samples at the rasterizer's positions.
    pub samples_per_axis: u32,
    /// Paths traced per sub-sample.
    pub spp: u32,
    /// The most indirect bounces a path makes after its first hit; 0 is direct light only.
    pub max_bounces: u32,
    /// Russian roulette starts at this bounce.
    pub roulette_after: u32,
    /// The seed of every pixel's random streams.
    pub seed: u64,
    /// How the material becomes a BRDF.
    pub normalization: Normalization,
    /// `false` (the default): the ambient `Ia` (or, with [`Lighting::environment`], its map's
    /// radiance from the ray's direction) is seen by every ray that escapes after a bounce (the
    /// global counterpart of `Ka Ia`). `true`: the local model's `Ka Ia` is added at the first
    /// hit and the environment is black.
    pub local_ambient: bool,
    /// Whether shadow rays are cast for next-event estimation (`false`: every light reaches
    /// every point it faces).
    pub shadows: bool,
}

impl Default for PathSettings {
    fn default() -> Self {
        Self {
            samples_per_axis: 1,
            spp: 16,
            max_bounces: 6,
            roulette_after: 3,
            seed: 0,
            normalization: Normalization::Physical,
            local_ambient: false,
            shadows: true,
        }
    }
}

/// A pinhole (or orthographic) camera given by its OpenGL-style matrices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathCamera {
    eye: Vec3,
    inverse_view_projection: Mat4,
    width: u32,
    height: u32,
}

impl PathCamera {
    /// The camera at `eye` whose `view_projection` maps world space to OpenGL clip space
    /// (NDC `x, y, z` in `[-1, 1]`, `y` up), for a `width x height` image.
    pub fn new(
        eye: Vec3,
        view_projection: Mat4,
        width: u32,
        height: u32,
    ) -> Result<Self, TraceError> {
        let det = view_projection.determinant();
        if !(det.is_finite() && det != 0.0) {
            return Err(TraceError::Camera("the view-projection matrix is singular"));
        }
        Self::from_inverse(eye, view_projection.inverse(), width, height)
    }

    /// As [`PathCamera::new`], from the inverse of the view-projection matrix.
    pub fn from_inverse(
        eye: Vec3,
        inverse_view_projection: Mat4,
        width: u32,
        height: u32,
    ) -> Result<Self, TraceError> {
        if width == 0 || height == 0 {
            return Err(TraceError::Camera("the image has no pixels"));
        }
        if !(eye.is_finite() && inverse_view_projection.is_finite()) {
            return Err(TraceError::Camera("the eye or the matrix is not finite"));
        }
        Ok(Self {
            eye,
            inverse_view_projection,
            width,
            height,
        })
    }

    /// The image size `(width, height)`.
    #[must_use]
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The eye position, from which the first hit's `V` is taken.
    #[must_use]
    pub fn eye(&self) -> Vec3 {
        self.eye
    }

    /// The camera ray through the image position `(x, y)` in pixels (`(0, 0)` is the top-left
    /// corner, pixel centres at `+0.5`): from the point of NDC `(2x/w - 1, 1 - 2y/h, -1)` on the
    /// near plane towards the point of NDC depth 0, unit direction. Starting on the near plane
    /// clips what lies before it, as the rasterizer does.
    #[must_use]
    pub fn ray(&self, x: f32, y: f32) -> Ray {
        let ndc_x = 2.0 * x / self.width as f32 - 1.0;
        let ndc_y = 1.0 - 2.0 * y / self.height as f32;
        let near = self
            .inverse_view_projection
            .project_point3(Vec3::new(ndc_x, ndc_y, -1.0));
        let mid = self
            .inverse_view_projection
            .project_point3(Vec3::new(ndc_x, ndc_y, 0.0));
        Ray::new(near, (mid - near).normalize_or_zero())
    }
}

/// Everything the path tracer needs: geometry, shading normals, materials and lighting.
#[derive(Clone, Debug)]
pub struct PathScene {
    bvh: TriangleBvh,
    triangles: Vec<[u32; 3]>,
    normals: Vec<Vec3>,
    triangle_materials: Vec<u32>,
    materials: Vec<Material>,
    lighting: Lighting,
    epsilon: f32,
}

impl PathScene {
    /// The scene of `triangles` over world-space `positions`, with one unit shading `normals`
    /// per position, one material index per triangle into `materials`, and `lighting` (its
    /// lights, its ambient `Ia` and its specular model).
    ///
    /// Validates every index, normal, material and light. The ray offset is
    /// [`ShadowTester::RELATIVE_EPSILON`] times the scene's diagonal.
    pub fn new(
        positions: &[Vec3],
        triangles: Vec<[u32; 3]>,
        normals: Vec<Vec3>,
        triangle_materials: Vec<u32>,
        materials: Vec<Material>,
        lighting: Lighting,
    ) -> Result<Self, TraceError> {
        let bvh = TriangleBvh::new(positions, &triangles)?;
        Self::with_bvh(
            bvh,
            triangles,
            normals,
            triangle_materials,
            materials,
            lighting,
        )
    }

    /// As [`PathScene::new`], reusing a BVH built from the same positions and `triangles`.
    pub fn with_bvh(
        bvh: TriangleBvh,
        triangles: Vec<[u32; 3]>,
        mut normals: Vec<Vec3>,
        triangle_materials: Vec<u32>,
        materials: Vec<Material>,
        lighting: Lighting,
    ) -> Result<Self, TraceError> {
        let check_len = |what, actual, expected| {
            if actual == expected {
                Ok(())
            } else {
                Err(TraceError::LengthMismatch {
                    what,
                    actual,
                    expected,
                })
            }
        };
        check_len("triangles", triangles.len(), bvh.triangle_count())?;
        check_len("normals", normals.len(), bvh.vertex_count())?;
        check_len(
            "triangle_materials",
            triangle_materials.len(),
            triangles.len(),
        )?;
        for (vertex, normal) in normals.iter_mut().enumerate() {
            let unit = normal.normalize_or_zero();
            if unit == Vec3::ZERO {
                return Err(TraceError::BadNormal {
                    vertex,
                    normal: *normal,
                });
            }
            *normal = unit;
        }
        for (triangle, &index) in triangle_materials.iter().enumerate() {
            if index as usize >= materials.len() {
                return Err(TraceError::MaterialOutOfRange {
                    triangle,
                    index,
                    material_count: materials.len(),
                });
            }
        }
        for (index, material) in materials.iter().enumerate() {
            material
                .validate()
                .map_err(|source| TraceError::Material { index, source })?;
        }
        for (index, light) in lighting.lights.iter().enumerate() {
            light
                .validate()
                .map_err(|source| TraceError::Light { index, source })?;
        }
        let ambient = lighting.ambient;
        if !(ambient.is_finite() && ambient.min_element() >= 0.0) {
            return Err(TraceError::Ambient(ambient));
        }
        let epsilon = ShadowTester::RELATIVE_EPSILON * bvh.diagonal();
        Ok(Self {
            bvh,
            triangles,
            normals,
            triangle_materials,
            materials,
            lighting,
            epsilon,
        })
    }

    /// The BVH (for the rasterizer's shadows, or other queries).
    #[must_use]
    pub fn bvh(&self) -> &TriangleBvh {
        &self.bvh
    }

    /// The lights, the ambient radiance and the specular model.
    #[must_use]
    pub fn lighting(&self) -> &Lighting {
        &self.lighting
    }

    /// The world-space offset of secondary and shadow rays off a surface.
    #[must_use]
    pub fn epsilon(&self) -> f32 {
        self.epsilon
    }

    /// The radiance leaving the first surface hit by `ray` towards its origin, estimated with one
    /// path, and whether the ray hit anything. `eye` gives the first hit's `V`.
    ///
    /// The estimator of the rendering equation `L_o = sum_l f(L_l, V) Il cos theta_l vis_l +
    /// int f(w, V) L_i(w) cos theta dw` (Kajiya 1986) with next-event estimation for the delta
    /// lights, the indirect integral sampled from the BRDF (a mixture of the cosine-weighted
    /// diffuse lobe and the Phong lobe around the mirror direction), and Russian roulette.
    #[must_use]
    pub(crate) fn trace(
        &self,
        ray: &Ray,
        eye: Vec3,
        settings: &PathSettings,
        rng: &mut Pcg32,
    ) -> (Vec3, bool) {
        let shadows = ShadowTester {
            bvh: &self.bvh,
            epsilon: self.epsilon,
        };
        let mut ray = *ray;
        let mut throughput = Vec3::ONE;
        let mut radiance = Vec3::ZERO;
        for bounce in 0..=settings.max_bounces {
            let Some(hit) = self.bvh.closest_hit(&ray) else {
                if bounce > 0 && !settings.local_ambient {
                    // The environment's radiance from the ray's direction (uniform `Ia`
                    // without a map), reached by BRDF sampling alone.
                    let sky = match &self.lighting.environment {
                        Some(environment) => environment.radiance(ray.direction),
                        None => self.lighting.ambient,
                    };
                    radiance += throughput * sky;
                }
                return (radiance, bounce > 0);
            };
            let p = ray.at(hit.t);
            // Two-sided surfaces: both normals face the side the ray came from.
            let ng = if hit.normal.dot(ray.direction) > 0.0 {
                -hit.normal
            } else {
                hit.normal
            };
            let [i0, i1, i2] = self.triangles[hit.triangle as usize].map(|i| i as usize);
            let interpolated = (1.0 - hit.u - hit.v) * self.normals[i0]
                + hit.u * self.normals[i1]
                + hit.v * self.normals[i2];
            let mut ns = interpolated.try_normalize().unwrap_or(ng);
            if ns.dot(ng) < 0.0 {
                ns = -ns;
            }
            let material = &self.materials[self.triangle_materials[hit.triangle as usize] as usize];
            let v = if bounce == 0 {
                (eye - p).normalize_or_zero()
            } else {
                -ray.direction
            };
            if bounce == 0 && settings.local_ambient {
                radiance += material.ka * self.lighting.ambient;
            }
            radiance += throughput * self.direct(material, p, ng, ns, v, settings, &shadows);
            if bounce == settings.max_bounces {
                break;
            }
            if bounce >= settings.roulette_after {
                // Continue with probability q = min(max channel of the throughput, 0.95);
                // dividing by q keeps the estimator unbiased.
                let q = throughput.max_element().min(0.95);
                if rng.next_f32() >= q {
                    break;
                }
                throughput /= q;
            }
            let Some((w, weight)) = self.sample_brdf(material, ns, v, settings.normalization, rng)
            else {
                break;
            };
            if w.dot(ng) <= 0.0 {
                // Below the geometric surface (possible with shading normals): end the path rather
                // than leak through the surface.
                break;
            }
            throughput *= weight;
            ray = Ray::new(p + self.epsilon * ng, w);
        }
        (radiance, true)
    }

    /// Next-event estimation: `sum_l f(L, V) cos theta Il_eff vis`, where `f cos theta` is
    /// `reflectance` and `Il_eff = att spot Il` is the light's
    /// [`illum_lighting::Light::incidence`].
    #[inline]
    fn direct(
        &self,
        material: &Material,
        p: Vec3,
        ng: Vec3,
        ns: Vec3,
        v: Vec3,
        settings: &PathSettings,
        shadows: &ShadowTester<'_>,
    ) -> Vec3 {
        let mut sum = Vec3::ZERO;
        for (index, light) in self.lighting.lights.iter().enumerate() {
            let Some(incidence) = light.incidence(p) else {
                continue;
            };
            if ns.dot(incidence.l) <= 0.0 {
                continue;
            }
            if settings.shadows && !shadows.visible(p, ng, index, &incidence) {
                continue;
            }
            sum += incidence.radiance
                * self.reflectance(material, ns, incidence.l, v, settings.normalization);
        }
        sum
    }

    /// `f(L, V) max(N.L, 0)` per channel for the chosen [`Normalization`]:
    /// `Kd cos / pi + Ks (n + 2) / (2 pi) cos^n alpha cos` (physical) or
    /// `Kd cos + Ks cos^n alpha` (lecture), with `(N.H)^n` and `(n + 8) / (8 pi)` for Blinn.
    #[inline]
    fn reflectance(
        &self,
        material: &Material,
        n: Vec3,
        l: Vec3,
        v: Vec3,
        normalization: Normalization,
    ) -> Vec3 {
        let cos = n.dot(l);
        if cos <= 0.0 {
            return Vec3::ZERO;
        }
        let exponent = material.n;
        let (spec, norm) = match self.lighting.specular {
            SpecularModel::Phong => (phong_specular(n, l, v, exponent), (exponent + 2.0) / TAU),
            SpecularModel::Blinn => (
                blinn_specular(n, l, v, exponent),
                (exponent + 8.0) / (8.0 * PI),
            ),
        };
        match normalization {
            Normalization::Physical => {
                material.kd * (cos * FRAC_1_PI) + material.ks * (norm * spec * cos)
            }
            Normalization::Lecture => material.kd * cos + material.ks * spec,
        }
    }

    /// Samples an incident direction `w` for the outgoing `v` and returns it with the weight
    /// `f(w, v) cos theta / pdf(w)`.
    ///
    /// One-sample mixture of the two lobes, chosen with probabilities proportional to the mean of
    /// `Kd` and of `Ks`: a cosine-weighted hemisphere around `N` (pdf `cos theta / pi`) and the
    /// Phong lobe around the mirror direction `R_v` of `v` (pdf `(n + 1) / (2 pi) cos^n alpha`,
    /// Lafortune and Willems 1994); the weight divides by the mixture's pdf, so either lobe may
    /// produce any direction. `None` where the material reflects nothing or `w` falls below `N`.
    #[inline]
    fn sample_brdf(
        &self,
        material: &Material,
        n: Vec3,
        v: Vec3,
        normalization: Normalization,
        rng: &mut Pcg32,
    ) -> Option<(Vec3, Vec3)> {
        let diffuse = material.kd.element_sum();
        let specular = material.ks.element_sum();
        let total = diffuse + specular;
        if total <= 0.0 {
            return None;
        }
        let p_diffuse = diffuse / total;
        let mirror = reflect(v, n);
        let exponent = material.n;
        let (u0, u1, u2) = (rng.next_f32(), rng.next_f32(), rng.next_f32());
        let w = if u0 < p_diffuse {
            // Malley's method: a uniform disc point lifted onto the hemisphere.
            let r = u1.sqrt();
            let phi = TAU * u2;
            frame(
                n,
                Vec3::new(r * phi.cos(), r * phi.sin(), (1.0 - u1).max(0.0).sqrt()),
            )
        } else {
            let cos_a = u1.powf(1.0 / (exponent + 1.0));
            let sin_a = (1.0 - cos_a * cos_a).max(0.0).sqrt();
            let phi = TAU * u2;
            frame(
                mirror,
                Vec3::new(sin_a * phi.cos(), sin_a * phi.sin(), cos_a),
            )
        };
        let cos = n.dot(w);
        if cos <= 0.0 {
            return None;
        }
        let cos_a = mirror.dot(w).max(0.0);
        let pdf = p_diffuse * cos * FRAC_1_PI
            + (1.0 - p_diffuse) * (exponent + 1.0) / TAU * cos_a.powf(exponent);
        if pdf.is_nan() || pdf <= 0.0 {
            return None;
        }
        let weight = self.reflectance(material, n, w, v, normalization) / pdf;
        weight.is_finite().then_some((w, weight))
    }
}

/// `local` expressed in an orthonormal frame whose z axis is the unit `z` (the branchless basis of
/// Duff et al. 2017, "Building an Orthonormal Basis, Revisited").
#[inline]
fn frame(z: Vec3, local: Vec3) -> Vec3 {
    let sign = 1.0_f32.copysign(z.z);
    let a = -1.0 / (sign + z.z);
    let b = z.x * z.y * a;
    let x = Vec3::new(1.0 + sign * z.x * z.x * a, sign * b, -sign * z.x);
    let y = Vec3::new(b, sign + z.y * z.y * a, -z.y);
    (local.x * x + local.y * y + local.z * z).normalize_or_zero()
}

/// Renders `scene` through `camera`: RGBA, rows top to bottom, in linear radiance.
///
/// Each pixel `(i, j)` averages `S x S` sub-samples at `(i + (kx + 0.5) / S, j + (ky + 0.5) / S)`
/// (the rasterizer's positions), each the mean of `spp` paths (`PathScene::trace`). RGB is the
/// average over sub-samples of the radiance, 0 where the camera ray escapes (premultiplied by the
/// coverage); alpha is the fraction of sub-samples whose camera ray hits a surface.
///
/// Sub-sample `k = ky S + kx` of pixel `j w + i` draws from `Pcg32::for_sample(seed, j w + i, k)`,
/// so the image depends on the seed only, not on the number of threads. Rows run in parallel
/// with rayon; `progress(rows_done, rows)` is called after each row.
#[must_use]
pub fn render_path(
    scene: &PathScene,
    camera: &PathCamera,
    settings: &PathSettings,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Vec<[f32; 4]> {
    let (width, height) = (camera.width as usize, camera.height as usize);
    let s = settings.samples_per_axis.max(1);
    let spp = settings.spp.max(1);
    let sub_samples = (s * s) as f32;
    let inv_paths = 1.0 / (sub_samples * spp as f32);
    let done = AtomicUsize::new(0);
    let mut image = vec![[0.0_f32; 4]; width * height];
    image
        .par_chunks_mut(width)
        .enumerate()
        .for_each(|(j, row)| {
            for (i, out) in row.iter_mut().enumerate() {
                let pixel = (j * width + i) as u64;
                let mut sum = Vec3::ZERO;
                let mut covered = 0_u32;
                for ky in 0..s {
                    for kx in 0..s {
                        let x = i as f32 + (kx as f32 + 0.5) / s as f32;
                        let y = j as f32 + (ky as f32 + 0.5) / s as f32;
                        let ray = camera.ray(x, y);
                        let mut rng = Pcg32::for_sample(settings.seed, pixel, (ky * s + kx) as u64);
                        let (first, hit) = scene.trace(&ray, camera.eye, settings, &mut rng);
                        if !hit {
                            // A camera ray that escapes escapes on every path.
                            continue;
                        }
                        covered += 1;
                        sum += first;
                        for _ in 1..spp {
                            sum += scene.trace(&ray, camera.eye, settings, &mut rng).0;
                        }
                    }
                }
                let rgb = sum * inv_paths;
                *out = [rgb.x, rgb.y, rgb.z, covered as f32 / sub_samples];
            }
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, height);
        });
    image
}
