//! Shadows in the rasterizer and the path tracer through the scene format: analytic shadow
//! discs, no acne, the local/global intensity mapping, determinism and a furnace.

use std::path::Path;

use glam::Vec3;
use illum_image::Image;
use illum_raster::Renderer;
use illum_scene::{LightSpec, Normalization, Overrides, Prepared, RenderMethod, Scene};
use illum_trace::{PathCamera, Ray};

fn scene(text: &str) -> Scene {
    Scene::from_toml_str(text, Path::new("global.toml")).unwrap()
}

fn render(scene: &Scene) -> Image {
    Prepared::new(scene)
        .unwrap()
        .render(&mut Renderer::new())
        .unwrap()
}

fn rgb(p: [f32; 4]) -> Vec3 {
    Vec3::new(p[0], p[1], p[2])
}

/// The camera ray through each pixel centre, as the rasterizer's camera defines it.
fn pixel_rays(prepared: &Prepared) -> Vec<Ray> {
    let (w, h) = (prepared.width(), prepared.height());
    let cam = prepared.camera();
    let camera = PathCamera::new(cam.eye, cam.view_projection(w as f32 / h as f32), w, h).unwrap();
    let mut rays = Vec::with_capacity((w * h) as usize);
    for j in 0..h {
        for i in 0..w {
            rays.push(camera.ray(i as f32 + 0.5, j as f32 + 0.5));
        }
    }
    rays
}

/// The `t` at which `ray` meets the sphere `|p - c| = r`, if it does.
fn hit_sphere(ray: &Ray, c: Vec3, r: f32) -> Option<f32> {
    let d = ray.direction.normalize();
    let oc = ray.origin - c;
    let b = oc.dot(d);
    let disc = b * b - (oc.length_squared() - r * r);
    (disc >= 0.0).then(|| (-b - disc.sqrt()) / ray.direction.length())
}

/// The point where `ray` meets the plane `y = 0` from above.
fn hit_floor(ray: &Ray) -> Option<Vec3> {
    let t = -ray.origin.y / ray.direction.y;
    (t > 0.0).then(|| ray.at(t))
}

/// A unit sphere resting on the floor `y = 0` (a plane of half-size 4) under a directional light
/// travelling straight down: the analytic shadow is the disc `x^2 + z^2 < 1` of the floor.
const SPHERE_ON_PLANE: &str = r#"
[image]
width = 96
height = 72
[camera]
eye = [0.0, 7.0, 5.0]
target = [0.0, 0.3, 0.0]
fov_y = 50
[shading]
mode = "MODE"
shadows = SHADOWS
[ambient]
intensity = 0.2
[[light]]
kind = "directional"
direction = [0.0, -1.0, 0.0]
intensity = 0.8
[[object]]
mesh = "FLOOR"
segments = 16
scale = 4
material = { ka = 1.0, kd = 0.7, ks = 0.0, n = 1 }
[[object]]
mesh = "sphere"
translate = [0.0, 1.0, 0.0]
material = { ka = 0.5, kd = [0.2, 0.4, 0.8], ks = 0.3, n = 30 }
"#;

fn sphere_on_plane(mode: &str, shadows: bool, floor: &str) -> Scene {
    scene(
        &SPHERE_ON_PLANE
            .replace("MODE", mode)
            .replace("SHADOWS", &shadows.to_string())
            .replace("FLOOR", floor),
    )
}

/// Which floor pixels the analytic shadow decides: `Some(true)` inside the disc of radius 0.95,
/// `Some(false)` outside radius 1.05, `None` in the band between, on the sphere (the view ray
/// meets the sphere of radius 1.02) or off the floor.
fn floor_pixels(prepared: &Prepared) -> Vec<Option<(bool, Vec3)>> {
    pixel_rays(prepared)
        .iter()
        .map(|ray| {
            if hit_sphere(ray, Vec3::Y, 1.02).is_some() {
                return None;
            }
            let p = hit_floor(ray)?;
            if p.x.abs() > 3.95 || p.z.abs() > 3.95 {
                return None;
            }
            let r = p.x.hypot(p.z);
            if r < 0.95 {
                Some((true, p))
            } else if r > 1.05 {
                Some((false, p))
            } else {
                None
            }
        })
        .collect()
}

#[test]
fn the_shadow_of_a_sphere_on_a_plane_is_the_analytic_disc() {
    // Floor: Ka Ia = 0.2 in shadow, Ka Ia + Kd Il (N.L = 1) = 0.2 + 0.56 = 0.76 in the light.
    let s = sphere_on_plane("phong", true, "plane");
    let prepared = Prepared::new(&s).unwrap();
    let image = prepared.render(&mut Renderer::new()).unwrap();
    let (mut inside, mut outside) = (0, 0);
    for (k, expect) in floor_pixels(&prepared).into_iter().enumerate() {
        let Some((shadowed, p)) = expect else {
            continue;
        };
        let got = rgb(image.pixels()[k]);
        let want = Vec3::splat(if shadowed { 0.2 } else { 0.76 });
        assert!(
            (got - want).abs().max_element() < 1e-5,
            "floor point {p}: got {got}, want {want}"
        );
        if shadowed {
            inside += 1;
        } else {
            outside += 1;
        }
    }
    // The disc is seen around the sphere (its front part) and the lit floor all around.
    assert!(inside > 40 && outside > 2000, "{inside} {outside}");
}

#[test]
fn shadows_change_the_floor_only_inside_the_disc_and_leave_the_lit_floor_bit_identical() {
    // (Flat decides a polygon at its centroid: the one-quad floor is wholly in the shadow;
    // the grid test below covers it.)
    for mode in ["phong", "gouraud"] {
        let off = render(&sphere_on_plane(mode, false, "plane"));
        let s = sphere_on_plane(mode, true, "plane");
        let prepared = Prepared::new(&s).unwrap();
        let on = prepared.render(&mut Renderer::new()).unwrap();
        let mut lit = 0;
        for (k, expect) in floor_pixels(&prepared).into_iter().enumerate() {
            match expect {
                // No acne: a lit floor pixel is exactly the unshadowed value.
                Some((false, _)) => {
                    assert_eq!(on.pixels()[k], off.pixels()[k], "{mode} pixel {k}");
                    lit += 1;
                }
                Some((true, p)) if mode == "phong" => {
                    assert!(
                        on.pixels()[k][0] < off.pixels()[k][0] - 0.5,
                        "{mode} {p}: no shadow"
                    );
                }
                _ => {}
            }
        }
        assert!(lit > 2000, "{mode} {lit}");
        // Everywhere else on the image, only pixels of the floor near the disc or of the
        // sphere's terminator band may change.
        let rays = pixel_rays(&prepared);
        for (k, ray) in rays.iter().enumerate() {
            if on.pixels()[k] == off.pixels()[k] {
                continue;
            }
            if let Some(t) = hit_sphere(ray, Vec3::Y, 1.0) {
                // On the sphere: the light is straight above, N.L = n.y; the single-facet band
                // (32 segments: the band's n.y <= sin(2 pi / 32) ~ 0.2) may self-shadow.
                let n = (ray.at(t) - Vec3::Y).normalize();
                assert!(
                    n.y < 0.25,
                    "{mode}: sphere point with n.y = {} changed",
                    n.y
                );
            } else if let Some(p) = hit_floor(ray) {
                assert!(p.x.hypot(p.z) < 1.06, "{mode}: floor point {p} changed");
            }
        }
    }
}

#[test]
fn gouraud_and_flat_shadows_are_decided_at_vertices_and_centroids() {
    // The floor is a 16 x 16 grid of cells 0.5 wide. Flat: a cell is wholly shadowed (0.2)
    // iff its centroid lies in the disc; Gouraud: the colour interpolates vertex values that
    // are 0.2 inside the disc and 0.76 outside, so a cell with every corner in the light is
    // exactly lit, and one with every corner in the shadow is exactly dark.
    let cell = |p: Vec3| ((p.x + 4.0) / 0.5).floor().clamp(0.0, 15.0);
    for mode in ["flat", "gouraud"] {
        let s = sphere_on_plane(mode, true, "grid");
        let prepared = Prepared::new(&s).unwrap();
        let image = prepared.render(&mut Renderer::new()).unwrap();
        let mut checked = 0;
        for (k, ray) in pixel_rays(&prepared).iter().enumerate() {
            if hit_sphere(ray, Vec3::Y, 1.02).is_some() {
                continue;
            }
            let Some(p) = hit_floor(ray) else { continue };
            if p.x.abs() > 3.9 || p.z.abs() > 3.9 {
                continue;
            }
            let (i, j) = (cell(p), ((p.z + 4.0) / 0.5).floor().clamp(0.0, 15.0));
            let (x0, z0) = (-4.0 + 0.5 * i, -4.0 + 0.5 * j);
            // Stay away from cell edges, where a pixel may belong to the neighbour.
            if (p.x - x0).min(x0 + 0.5 - p.x) < 0.03 || (p.z - z0).min(z0 + 0.5 - p.z) < 0.03 {
                continue;
            }
            let corners = [
                (x0, z0),
                (x0 + 0.5, z0),
                (x0, z0 + 0.5),
                (x0 + 0.5, z0 + 0.5),
            ];
            let inside = |(x, z): (f32, f32)| x.hypot(z) < 1.0;
            let want = if mode == "flat" {
                Some(if inside((x0 + 0.25, z0 + 0.25)) {
                    0.2
                } else {
                    0.76
                })
            } else if corners.iter().all(|&c| inside(c)) {
                Some(0.2)
            } else if corners.iter().all(|&c| !inside(c)) {
                Some(0.76)
            } else {
                None
            };
            // Corners within 0.02 of the disc's edge are ambiguous for the tessellated sphere.
            if corners
                .iter()
                .chain(&[(x0 + 0.25, z0 + 0.25)])
                .any(|&(x, z)| (x.hypot(z) - 1.0).abs() < 0.02)
            {
                continue;
            }
            let Some(want) = want else { continue };
            let got = image.pixels()[k][0];
            assert!(
                (got - want).abs() < 1e-5,
                "{mode} {p}: got {got}, want {want}"
            );
            checked += 1;
        }
        assert!(checked > 1000, "{mode} {checked}");
    }
}

/// A floor lit from above left and a face-normal sphere to its right: the sphere's shadow falls
/// away from the floor and nothing stands between a point and a light it faces.
const UNSHADOWED: &str = r#"
[image]
width = 120
height = 90
background = [0.1, 0.2, 0.3]
[camera]
eye = [0.0, 3.0, 9.0]
target = [0.0, 0.5, 0.0]
fov_y = 45
[shading]
shadows = true
[render]
bounces = 0
normalization = "lecture"
[ambient]
intensity = [0.2, 0.25, 0.3]
[[light]]
position = [-3.0, 5.0, 2.0]
intensity = [0.9, 0.8, 0.7]
attenuation = { p = 1.0, k = 1.0 }
[[light]]
kind = "directional"
direction = [0.5, -1.0, 0.3]
intensity = 0.4
[[object]]
mesh = "plane"
scale = [3.0, 1.0, 2.0]
translate = [-2.5, 0.0, 0.0]
material = { ka = 0.5, kd = [0.6, 0.5, 0.4], ks = 0.2, n = 8 }
[[object]]
mesh = "sphere"
normals = "NORMALS"
translate = [2.0, 1.0, 0.0]
material = { ka = [0.4, 0.3, 0.2], kd = [0.3, 0.5, 0.6], ks = 0.5, n = 25 }
"#;

#[test]
fn path_with_no_bounces_in_lecture_normalization_equals_raster_phong_with_shadows() {
    // The mapping: lecture normalization, f cos = Kd cos + Ks spec, with the local Ka Ia added
    // at the first hit, is the local model term for term; with bounces = 0 only next-event
    // estimation remains (one deterministic shadow ray per light), so the two renderers agree
    // at every pixel both cover wholly, up to the rasterizer's fixed-point vertex snapping
    // (positions and normals interpolated at 1/256 of a pixel): tolerance 2e-3, except at pixel
    // centres within 2e-3 (barycentric) of a facet edge, where the face normal jumps.
    let mut s = scene(&UNSHADOWED.replace("NORMALS", "face"));
    let raster = render(&s);
    s.apply(&Overrides {
        method: Some(RenderMethod::Path),
        spp: Some(1),
        ..Overrides::default()
    });
    assert_eq!(s.render.normalization, Normalization::Lecture);
    assert_agree(&raster, &s);
}

#[test]
fn physical_normalization_with_lights_times_pi_equals_the_rasterized_diffuse_term() {
    // Physical: f cos = Kd cos / pi, so a light of intensity pi Il gives Kd Il cos, the raster's
    // diffuse term; with bounces = 0 the environment is never seen, so the raster is rendered
    // with Ka = 0 and both with Ks = 0.
    let text = UNSHADOWED
        .replace("NORMALS", "face")
        .replace(
            "normalization = \"lecture\"",
            "normalization = \"physical\"",
        )
        .replace("ks = 0.2", "ks = 0.0")
        .replace("ks = 0.5", "ks = 0.0")
        .replace("ka = 0.5", "ka = 0.0")
        .replace("ka = [0.4, 0.3, 0.2]", "ka = 0.0");
    let raster = render(&scene(&text));
    let mut s = scene(&text);
    s.render.method = RenderMethod::Path;
    s.render.spp = 1;
    for light in &mut s.lights {
        match light {
            LightSpec::Point { intensity, .. } | LightSpec::Directional { intensity, .. } => {
                *intensity *= std::f32::consts::PI;
            }
            LightSpec::Spot { .. } => unreachable!(),
        }
    }
    assert_agree(&raster, &s);
}

/// The path-traced render of `s` agrees with `raster` at every pixel both cover wholly, within
/// 2e-3, except at pixel centres within 2e-3 (barycentric) of a facet edge; uncovered pixels
/// are the background in both.
fn assert_agree(raster: &Image, s: &Scene) {
    let prepared = Prepared::new(s).unwrap();
    let rays = pixel_rays(&prepared);
    let path = prepared.render(&mut Renderer::new()).unwrap();
    let (mut both, mut on_edges) = (0, 0);
    let mut worst = 0.0_f32;
    for (k, (r, p)) in raster.pixels().iter().zip(path.pixels()).enumerate() {
        if r[3] == 0.0 && p[3] == 0.0 {
            // Neither covers: both are the background.
            assert_eq!(rgb(*p), Vec3::new(0.1, 0.2, 0.3), "pixel {k}");
            assert_eq!(r, p, "pixel {k}");
            continue;
        }
        if r[3] < 1.0 || p[3] < 1.0 {
            continue;
        }
        both += 1;
        let d = (rgb(*r) - rgb(*p)).abs().max_element();
        worst = worst.max(d);
        if d >= 2e-3 {
            // A pixel centre on a facet edge (the face normal jumps there) may fall on either
            // facet: the rasterizer snaps vertices to 1/256 of a pixel, the ray does not.
            let hit = prepared.bvh().unwrap().closest_hit(&rays[k]).unwrap();
            let edge = hit.u.min(hit.v).min(1.0 - hit.u - hit.v);
            assert!(edge < 2e-3, "pixel {k}: raster {r:?}, path {p:?}, {hit:?}");
            on_edges += 1;
        }
    }
    assert!(both > 1000, "{both}");
    assert!(
        on_edges * 200 < both,
        "{on_edges} of {both} pixels on facet edges differ"
    );
    assert!(worst > 0.0, "the two renderers cannot be bit-identical");
}

#[test]
fn smooth_normals_self_shadow_the_same_terminator_band_in_both_renderers() {
    // Smooth shading normals: facets that face away from a light (Ng.L < 0 < N.L) are shadowed
    // by the mesh itself in both renderers; the raster offsets the shadow ray along N, the path
    // tracer along Ng, so single pixels of that band may disagree. Elsewhere the two agree.
    let mut s = scene(&UNSHADOWED.replace("NORMALS", "smooth"));
    let raster = render(&s);
    s.apply(&Overrides {
        method: Some(RenderMethod::Path),
        spp: Some(1),
        ..Overrides::default()
    });
    let path = render(&s);
    let (mut both, mut differ) = (0, 0);
    for (r, p) in raster.pixels().iter().zip(path.pixels()) {
        if r[3] < 1.0 || p[3] < 1.0 {
            continue;
        }
        both += 1;
        if (rgb(*r) - rgb(*p)).abs().max_element() >= 2e-3 {
            differ += 1;
        }
    }
    assert!(both > 1000, "{both}");
    assert!(differ * 100 < both, "{differ} of {both} pixels differ");
}

#[test]
fn renders_are_deterministic_and_the_seed_matters() {
    let s = sphere_on_plane("phong", true, "plane");
    assert_eq!(render(&s).pixels(), render(&s).pixels());
    let mut p = s.clone();
    p.apply(&Overrides {
        method: Some(RenderMethod::Path),
        spp: Some(2),
        width: Some(40),
        height: Some(30),
        ..Overrides::default()
    });
    let a = render(&p);
    assert_eq!(a.pixels(), render(&p).pixels());
    p.render.seed = 7;
    assert_ne!(a.pixels(), render(&p).pixels());
}

const FURNACE: &str = r#"
[image]
width = 48
height = 48
[camera]
eye = [0.0, 0.0, 3.0]
fov_y = 45
[render]
method = "path"
spp = SPP
bounces = 3
[ambient]
intensity = 1
[[light]]
position = [0.0, 0.0, 5.0]
intensity = 0
[[object]]
mesh = "sphere"
normals = "NORMALS"
material = { ka = 0.9, kd = [0.2, 0.5, 0.8], ks = 0, n = 1 }
"#;

#[test]
fn furnace_a_lambertian_sphere_in_a_unit_environment_renders_its_albedo() {
    // L = int Kd / pi * 1 * cos dw = Kd, whatever Ka (the physical mode has no Ka Ia term).
    // Face normals: every cosine-weighted sample leaves the convex polyhedron with weight
    // exactly Kd, so each covered pixel is Kd up to rounding.
    let rho = Vec3::new(0.2, 0.5, 0.8);
    let image = render(&scene(
        &FURNACE.replace("SPP", "4").replace("NORMALS", "face"),
    ));
    let mut covered = 0;
    for p in image.pixels().iter().filter(|p| p[3] == 1.0) {
        assert!((rgb(*p) - rho).abs().max_element() < 1e-5, "{p:?}");
        covered += 1;
    }
    assert!(covered > 500, "{covered}");
    // Smooth normals: a sample below the facet (w.Ng <= 0) ends its path, so a pixel is rho times
    // the fraction of samples above the facet, an unbiased MC estimate of slightly less than rho;
    // the mean over the disc is within 2% of it.
    let image = render(&scene(
        &FURNACE.replace("SPP", "16").replace("NORMALS", "smooth"),
    ));
    let inner: Vec<Vec3> = image
        .pixels()
        .iter()
        .filter(|p| p[3] == 1.0)
        .map(|p| rgb(*p))
        .collect();
    let mean = inner.iter().sum::<Vec3>() / inner.len() as f32;
    assert!(
        (mean - rho).abs().max_element() < 0.02 * rho.max_element() && mean.x <= rho.x + 1e-5,
        "{mean} vs {rho}"
    );
}

#[test]
fn render_keys_are_parsed_validated_and_placed() {
    let s = scene(
        "[render]\nmethod = \"path\"\nspp = 3\nbounces = 0\nseed = 9\nnormalization = \"lecture\"\n",
    );
    assert_eq!(s.render.method, RenderMethod::Path);
    assert_eq!((s.render.spp, s.render.bounces, s.render.seed), (3, 0, 9));
    assert_eq!(s.render.normalization, Normalization::Lecture);
    let d = scene("");
    assert_eq!(d.render.method, RenderMethod::Raster);
    assert_eq!((d.render.spp, d.render.bounces, d.render.seed), (16, 4, 0));
    assert!(!d.shading.shadows);
    for (text, message) in [
        (
            "[render]\nmethod = \"ray\"\n",
            "2:10: unknown render method \"ray\", expected raster or path",
        ),
        ("[render]\nspp = 0\n", "2:7: spp 0 is outside"),
        ("[render]\nbounces = 65\n", "2:11: bounces 65 exceeds"),
        (
            "[render]\nnormalization = \"pi\"\n",
            "expected physical or lecture",
        ),
        ("[render]\nsamples = 2\n", "unknown field"),
    ] {
        let e = Scene::from_toml_str(text, Path::new("r.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(message), "{e}");
    }
    // An override out of range is caught at prepare.
    let mut s = scene("[image]\nwidth = 8\nheight = 8\n");
    s.apply(&Overrides {
        spp: Some(0),
        ..Overrides::default()
    });
    let e = Prepared::new(&s).unwrap_err().to_string();
    assert!(e.contains("spp 0"), "{e}");
}

#[test]
fn the_bvh_is_built_only_when_asked_for() {
    let base = "[image]\nwidth = 8\nheight = 8\n";
    assert!(Prepared::new(&scene(base)).unwrap().bvh().is_none());
    let shadows = Prepared::new(&scene(&format!("{base}[shading]\nshadows = true\n"))).unwrap();
    assert_eq!(
        shadows.bvh().unwrap().triangle_count(),
        shadows.triangle_count()
    );
    let path = Prepared::new(&scene(&format!("{base}[render]\nmethod = \"path\"\n"))).unwrap();
    assert!(path.bvh().is_some() && path.render_path(&|_, _| {}).is_some());
    // Scanline polygons are triangulated for the BVH only.
    let scan = Prepared::new(&scene(&format!(
        "{base}[shading]\nshadows = true\npolygons = \"scanline\"\n"
    )))
    .unwrap();
    assert_eq!(scan.bvh().unwrap().triangle_count(), scan.triangle_count());
}
