//! The path tracer against the local model, furnaces and its own convergence.

mod common;

use std::f32::consts::PI;

use common::{Mesh, floor, uv_sphere};
use glam::{Mat4, Vec3};
use illum_lighting::{Attenuation, Light, Lighting, Material};
use illum_trace::{Normalization, PathCamera, PathScene, PathSettings, Ray, render_path};

fn camera(eye: Vec3, target: Vec3, width: u32, height: u32) -> PathCamera {
    let view = glam::camera::rh::view::look_at_mat4(eye, target, Vec3::Y);
    let projection = glam::camera::rh::proj::opengl::perspective(
        50_f32.to_radians(),
        width as f32 / height as f32,
        0.1,
        100.0,
    );
    PathCamera::new(eye, projection * view, width, height).unwrap()
}

fn scene(mesh: &Mesh, material: Material, lighting: Lighting) -> PathScene {
    PathScene::new(
        &mesh.positions,
        mesh.triangles.clone(),
        mesh.normals.clone(),
        vec![0; mesh.triangles.len()],
        vec![material],
        lighting,
    )
    .unwrap()
}

fn quiet(_: usize, _: usize) {}

/// Per pixel centre, the first hit's point and normal facing the eye (`None` on a miss).
fn first_hits(scene: &PathScene, camera: &PathCamera) -> Vec<Option<(Vec3, Vec3)>> {
    let (w, h) = camera.size();
    let mut out = vec![];
    for j in 0..h {
        for i in 0..w {
            let ray = camera.ray(i as f32 + 0.5, j as f32 + 0.5);
            out.push(scene.bvh().closest_hit(&ray).map(|hit| {
                let n = if hit.normal.dot(ray.direction) > 0.0 {
                    -hit.normal
                } else {
                    hit.normal
                };
                (ray.at(hit.t), n)
            }));
        }
    }
    out
}

fn lit_sphere_lighting() -> Lighting {
    Lighting {
        ambient: Vec3::new(0.1, 0.2, 0.3),
        lights: vec![
            Light::point(Vec3::new(3.0, 2.0, 4.0), Vec3::new(20.0, 16.0, 12.0))
                .with_attenuation(Attenuation { p: 2.0, k: 1.0 }),
            Light::spot(
                Vec3::new(-2.0, 3.0, 3.0),
                Vec3::new(2.0, -3.0, -3.0),
                Vec3::ONE,
                40.0,
                2.0,
            ),
            Light::directional(Vec3::new(1.0, -1.0, -1.0), Vec3::new(0.3, 0.4, 0.5)),
        ],
        ..Lighting::default()
    }
}

#[test]
fn direct_light_in_lecture_normalization_equals_the_local_model() {
    // A convex, flat-shaded sphere: every light in front of a facet reaches it, so the local
    // model with shadows is the local model. With max_bounces = 0, the lecture normalization
    // (f cos = Kd cos + Ks (R.V)^n) and the local ambient Ka Ia, each pixel centre must be
    // exactly Lighting::shade at the same point.
    let mesh = uv_sphere(Vec3::ZERO, 1.0, 24, 12).flat();
    let material = Material::new(
        Vec3::new(0.2, 0.3, 0.1),
        Vec3::new(0.5, 0.4, 0.6),
        Vec3::splat(0.3),
        20.0,
    );
    let lighting = lit_sphere_lighting();
    let scene = scene(&mesh, material, lighting.clone());
    let eye = Vec3::new(0.3, 0.2, 4.0);
    let camera = camera(eye, Vec3::ZERO, 40, 30);
    let settings = PathSettings {
        spp: 1,
        max_bounces: 0,
        normalization: Normalization::Lecture,
        local_ambient: true,
        ..PathSettings::default()
    };
    let image = render_path(&scene, &camera, &settings, &quiet);
    let mut covered = 0;
    for (pixel, first) in image.iter().zip(first_hits(&scene, &camera)) {
        let Some((p, n)) = first else {
            assert_eq!(*pixel, [0.0; 4]);
            continue;
        };
        covered += 1;
        let expected = lighting.shade(&material, p, n, eye);
        for c in 0..3 {
            assert!(
                (pixel[c] - expected[c]).abs() <= 1e-5 * (1.0 + expected[c]),
                "{pixel:?} vs {expected}"
            );
        }
        assert_eq!(pixel[3], 1.0);
    }
    assert!(covered > 150, "{covered}");
}

#[test]
fn direct_light_in_physical_normalization_follows_the_stated_mapping() {
    // One point light: the physical BRDF gives Kd Il cos / pi + Ks Il (n + 2)/(2 pi) (R.V)^n cos,
    // the local model's diffuse term over pi plus its specular term times (n + 2) cos / (2 pi);
    // the environment is not seen without bounces.
    let mesh = uv_sphere(Vec3::ZERO, 1.0, 24, 12).flat();
    let material = Material::grey(0.2, 0.5, 0.3, 10.0);
    let position = Vec3::new(2.0, 3.0, 4.0);
    let lighting = Lighting {
        ambient: Vec3::splat(0.5),
        lights: vec![Light::point(position, Vec3::splat(10.0))],
        ..Lighting::default()
    };
    let scene = scene(&mesh, material, lighting.clone());
    let eye = Vec3::new(0.0, 0.0, 4.0);
    let camera = camera(eye, Vec3::ZERO, 32, 24);
    let settings = PathSettings {
        spp: 1,
        max_bounces: 0,
        ..PathSettings::default()
    };
    let image = render_path(&scene, &camera, &settings, &quiet);
    let mut checked = 0;
    for (pixel, first) in image.iter().zip(first_hits(&scene, &camera)) {
        let Some((p, n)) = first else { continue };
        let terms = lighting.shade_terms(&material, p, n, eye);
        let cos = n.dot((position - p).normalize()).max(0.0);
        let expected = terms.diffuse / PI + terms.specular * (12.0 * cos / (2.0 * PI));
        assert!(
            (pixel[0] - expected.x).abs() <= 1e-5 * (1.0 + expected.x),
            "{pixel:?} vs {expected}"
        );
        checked += 1;
    }
    assert!(checked > 100, "{checked}");
}

#[test]
fn open_furnace_renders_the_albedo() {
    // A convex Lambertian object of albedo rho in a uniform environment of radiance 1 and no
    // lights: L = int rho/pi * 1 * cos dw = rho. The cosine-weighted sample's weight is exactly
    // rho and a flat-shaded convex mesh never sees itself, so every path returns rho (zero
    // variance): RGB = rho * coverage in every pixel, edges included.
    let mesh = uv_sphere(Vec3::ZERO, 1.0, 16, 8).flat();
    let rho = Vec3::new(0.8, 0.5, 0.2);
    let scene = scene(
        &mesh,
        Material::new(Vec3::ZERO, rho, Vec3::ZERO, 1.0),
        Lighting {
            ambient: Vec3::ONE,
            ..Lighting::default()
        },
    );
    let camera = camera(Vec3::new(0.0, 0.0, 3.5), Vec3::ZERO, 24, 24);
    let settings = PathSettings {
        samples_per_axis: 2,
        spp: 4,
        ..PathSettings::default()
    };
    let image = render_path(&scene, &camera, &settings, &quiet);
    assert!(image.iter().filter(|p| p[3] == 1.0).count() > 150);
    assert!(
        image.iter().any(|p| p[3] > 0.0 && p[3] < 1.0),
        "no partially covered pixel"
    );
    for p in &image {
        for c in 0..3 {
            assert!((p[c] - rho[c] * p[3]).abs() < 1e-5, "{p:?}");
        }
    }
}

#[test]
fn glossy_open_furnace_conserves_energy() {
    // The normalised Phong lobe reflects at most Ks (Lafortune and Willems 1994): with Kd + Ks = 1
    // the radiance lies between Kd and 1.
    let mesh = uv_sphere(Vec3::ZERO, 1.0, 16, 8).flat();
    let scene = scene(
        &mesh,
        Material::grey(0.0, 0.4, 0.6, 30.0),
        Lighting {
            ambient: Vec3::ONE,
            ..Lighting::default()
        },
    );
    let camera = camera(Vec3::new(0.0, 0.0, 3.5), Vec3::ZERO, 16, 16);
    let settings = PathSettings {
        spp: 64,
        ..PathSettings::default()
    };
    let image = render_path(&scene, &camera, &settings, &quiet);
    let full: Vec<f32> = image.iter().filter(|p| p[3] == 1.0).map(|p| p[0]).collect();
    let mean = full.iter().sum::<f32>() / full.len() as f32;
    assert!(mean > 0.4 + 0.3 && mean < 1.0, "{mean}");
}

/// The inside of a closed sphere of albedo rho with a point light of intensity pi at its centre:
/// every wall point receives the direct radiance rho (cos = 1, no attenuation), and a uniform
/// radiance L solves L = rho + rho L. With at most k bounces, L_k = rho (1 + rho + ... + rho^k);
/// unbounded, L = rho / (1 - rho).
fn closed_furnace(rho: f32, settings: &PathSettings) -> f32 {
    let mesh = uv_sphere(Vec3::ZERO, 5.0, 48, 24);
    let scene = scene(
        &mesh,
        Material::new(Vec3::ZERO, Vec3::splat(rho), Vec3::ZERO, 1.0),
        Lighting {
            lights: vec![Light::point(Vec3::ZERO, Vec3::splat(PI))],
            ..Lighting::default()
        },
    );
    let camera = camera(Vec3::new(0.5, 0.2, 0.1), Vec3::new(3.0, 1.0, -2.0), 12, 12);
    let image = render_path(&scene, &camera, settings, &quiet);
    assert!(image.iter().all(|p| p[3] == 1.0));
    image.iter().map(|p| p[0]).sum::<f32>() / image.len() as f32
}

#[test]
fn closed_furnace_with_bounded_bounces_sums_the_series() {
    for (k, expected) in [(0, 0.5), (1, 0.75), (2, 0.875), (4, 0.968_75)] {
        let settings = PathSettings {
            spp: 2,
            max_bounces: k,
            roulette_after: 100,
            ..PathSettings::default()
        };
        let l = closed_furnace(0.5, &settings);
        assert!(
            (l - expected).abs() < 0.005 * expected,
            "k = {k}: {l} vs {expected}"
        );
    }
}

#[test]
fn closed_furnace_with_roulette_converges_to_rho_over_one_minus_rho() {
    // rho = 0.5: L = 1. Russian roulette from the second bounce keeps it unbiased.
    let settings = PathSettings {
        spp: 32,
        max_bounces: 200,
        roulette_after: 2,
        seed: 9,
        ..PathSettings::default()
    };
    let l = closed_furnace(0.5, &settings);
    assert!((l - 1.0).abs() < 0.03, "{l}");
}

fn convergence_scene() -> (PathScene, PathCamera) {
    let mut mesh = floor(4.0, 0.0);
    mesh.append(&uv_sphere(Vec3::new(0.0, 0.0, 1.0), 1.0, 24, 12));
    let scene = scene(
        &mesh,
        Material::grey(0.1, 0.6, 0.2, 15.0),
        Lighting {
            ambient: Vec3::splat(0.3),
            lights: vec![Light::point(Vec3::new(2.0, -2.0, 4.0), Vec3::splat(40.0))],
            ..Lighting::default()
        },
    );
    (
        scene,
        camera(Vec3::new(0.0, -5.0, 3.0), Vec3::new(0.0, 0.0, 0.8), 16, 12),
    )
}

#[test]
fn error_falls_as_one_over_sqrt_spp() {
    let (scene, camera) = convergence_scene();
    let render = |spp, seed| {
        let settings = PathSettings {
            spp,
            max_bounces: 3,
            seed,
            ..PathSettings::default()
        };
        render_path(&scene, &camera, &settings, &quiet)
    };
    let reference = render(2048, 1);
    let rmse = |spp| {
        let image = render(spp, 2);
        let sum: f32 = image
            .iter()
            .zip(&reference)
            .map(|(a, b)| (0..3).map(|c| (a[c] - b[c]).powi(2)).sum::<f32>())
            .sum();
        (sum / (3 * image.len()) as f32).sqrt()
    };
    let errors: Vec<f32> = [4, 16, 64].into_iter().map(rmse).collect();
    eprintln!("RMSE at 4, 16, 64 spp: {errors:?}");
    // Quadrupling spp halves the error: ratios near 2 (the reference's own error, 1/sqrt(32) of
    // the 64-spp error relative, barely matters).
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!((1.6..2.5).contains(&ratio), "errors {errors:?}");
    }
}

#[test]
fn same_seed_same_image_whatever_the_thread_count() {
    let (scene, camera) = convergence_scene();
    let settings = PathSettings {
        spp: 3,
        samples_per_axis: 2,
        max_bounces: 4,
        seed: 42,
        ..PathSettings::default()
    };
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let rows = std::sync::Mutex::new(vec![]);
    let record = |done: usize, total: usize| rows.lock().unwrap().push((done, total));
    let one = pool(1).install(|| render_path(&scene, &camera, &settings, &record));
    let three = pool(3).install(|| render_path(&scene, &camera, &settings, &quiet));
    assert_eq!(one, three);
    let other = render_path(
        &scene,
        &camera,
        &PathSettings {
            seed: 43,
            ..settings
        },
        &quiet,
    );
    assert_ne!(one, other);
    let mut rows = rows.into_inner().unwrap();
    rows.sort_unstable();
    assert_eq!(rows, (1..=12).map(|d| (d, 12)).collect::<Vec<_>>());
}

#[test]
fn camera_rays_go_through_pixel_centres() {
    // A 90-degree square frustum looking down -z from the origin: the top-left pixel's centre of
    // a 2 x 2 image is at NDC (-0.5, 0.5), i.e. direction (-0.5, 0.5, -1) normalised.
    let projection =
        glam::camera::rh::proj::opengl::perspective(90_f32.to_radians(), 1.0, 1.0, 10.0);
    let camera = PathCamera::new(Vec3::ZERO, projection, 2, 2).unwrap();
    let ray: Ray = camera.ray(0.5, 0.5);
    assert!((ray.direction - Vec3::new(-0.5, 0.5, -1.0).normalize()).length() < 1e-5);
    assert!((ray.origin - Vec3::new(-0.5, 0.5, -1.0)).length() < 1e-5);
    assert!(PathCamera::new(Vec3::ZERO, Mat4::ZERO, 2, 2).is_err());
    assert!(PathCamera::new(Vec3::ZERO, projection, 0, 2).is_err());
}

#[test]
fn scene_validation_names_the_culprit() {
    let mesh = floor(1.0, 0.0);
    let build = |normals: Vec<Vec3>, mats: Vec<u32>| {
        PathScene::new(
            &mesh.positions,
            mesh.triangles.clone(),
            normals,
            mats,
            vec![Material::grey(0.1, 0.5, 0.2, 5.0)],
            Lighting::default(),
        )
    };
    let err = build(vec![Vec3::Z; 3], vec![0, 0]).unwrap_err();
    assert_eq!(err.to_string(), "normals: 3 entries, expected 4");
    let err = build(vec![Vec3::Z, Vec3::Z, Vec3::ZERO, Vec3::Z], vec![0, 0]).unwrap_err();
    assert!(err.to_string().starts_with("normal of vertex 2"), "{err}");
    let err = build(vec![Vec3::Z; 4], vec![0, 1]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "triangle 1: material index 1 is out of range (1 materials)"
    );
}
