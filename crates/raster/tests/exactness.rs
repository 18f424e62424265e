//! Exactness of scan conversion: watertightness, coverage, interpolation, clipping, determinism.

mod common;

use common::{
    Geo, ambient_only, eye_ray, flat_camera, inside_polygon, uv_sphere, window_of, world_at,
};
use glam::Vec3;
use illum_lighting::{Light, Lighting, Material};
use illum_raster::{Camera, FrameInput, Interpolation, Renderer, Settings, ShadingMode};
use proptest::prelude::*;

const W: u32 = 96;
const H: u32 = 64;

fn settings(samples: u32) -> Settings {
    Settings {
        width: W,
        height: H,
        samples,
        cull_backfaces: false,
        ..Settings::default()
    }
}

/// Screen-space triangles (window pixels) as a mesh in the plane z = -1 of [`flat_camera`].
fn screen_mesh(points: &[(f64, f64)], tris: Vec<[u32; 3]>) -> Geo {
    let positions = points.iter().map(|&(x, y)| world_at(x, y, W, H)).collect();
    Geo::triangles(positions, tris, Material::default())
}

/// Every sample farther than `margin` samples from `boundary` is covered once inside it and
/// never outside; no sample anywhere is covered twice.
fn assert_covers_once(counts: &[u32], s: u32, boundary: &[(f64, f64)], margin: f64) {
    let (ws, hs) = (W * s, H * s);
    assert_eq!(counts.len(), (ws * hs) as usize);
    for j in 0..hs {
        for k in 0..ws {
            let c = counts[(j * ws + k) as usize];
            assert!(c <= 1, "sample ({k}, {j}) covered {c} times");
            let p = (
                (f64::from(k) + 0.5) / f64::from(s),
                (f64::from(j) + 0.5) / f64::from(s),
            );
            let (inside, dist) = inside_polygon(p, boundary);
            if dist * f64::from(s) > margin {
                assert_eq!(
                    c,
                    u32::from(inside),
                    "sample ({k}, {j}) at {p:?}, inside {inside}"
                );
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Random star-shaped fans: every sample inside is covered exactly once.
    #[test]
    fn fans_are_watertight(
        cx in 30.0f64..66.0, cy in 25.0f64..40.0,
        rim in prop::collection::vec((1.0f64..1.9, 6.0f64..24.0), 3..14),
        s in 1u32..4,
    ) {
        let total: f64 = rim.iter().map(|r| r.0).sum();
        let mut angle = 0.0f64;
        let mut points = vec![(cx, cy)];
        for &(w, r) in &rim {
            points.push((cx + r * angle.cos(), cy + r * angle.sin()));
            angle += w / total * std::f64::consts::TAU;
        }
        let n = rim.len() as u32;
        let tris = (0..n).map(|i| [0, 1 + i, 1 + (i + 1) % n]).collect();
        let geo = screen_mesh(&points, tris);
        let mut r = Renderer::new();
        let counts = r.sample_coverage(&flat_camera(), &[geo.mesh()], &settings(s)).unwrap();
        assert_covers_once(counts, s, &points[1..], 0.01);
    }

    /// Random jittered grids with random diagonals.
    #[test]
    fn grids_are_watertight(
        x0 in 3.0f64..10.0, y0 in 3.0f64..10.0,
        nx in 1usize..7, ny in 1usize..6,
        cell in 4.0f64..11.0,
        jitter in prop::collection::vec((-0.24f64..0.24, -0.24f64..0.24), 64),
        diag in prop::collection::vec(any::<bool>(), 64),
        s in 1u32..4,
    ) {
        grid_covers_once((x0, y0), (nx, ny), cell, &jitter, &diag, s);
    }

    /// Grids of triangles a few samples across, as a fine mesh has: most take the
    /// one-mask path of boxes up to 4 x 4 samples, the others the edge-function loops.
    #[test]
    fn fine_grids_are_watertight(
        x0 in 3.0f64..10.0, y0 in 3.0f64..10.0,
        nx in 1usize..24, ny in 1usize..16,
        cell in 0.6f64..3.5,
        jitter in prop::collection::vec((-0.24f64..0.24, -0.24f64..0.24), 64),
        diag in prop::collection::vec(any::<bool>(), 64),
    ) {
        grid_covers_once((x0, y0), (nx, ny), cell, &jitter, &diag, 1);
    }
}

/// A grid of `nx x ny` cells of `cell` pixels from `(x0, y0)`, inner corners moved by
/// `jitter` (in cells) and each cell split along the diagonal `diag` picks, rendered with
/// `s x s` samples a pixel: every sample inside is covered exactly once.
fn grid_covers_once(
    (x0, y0): (f64, f64),
    (nx, ny): (usize, usize),
    cell: f64,
    jitter: &[(f64, f64)],
    diag: &[bool],
    s: u32,
) {
    // Jitter below a quarter cell: a corner's height over the opposite side of its triangle
    // is at least 1/sqrt(2) cells and moves by at most 2 sqrt(2) j, so no triangle flips and
    // the mesh stays a partition of the rectangle. At 0.3 a cell could fold over its
    // neighbour, and a sample there is rightly covered twice (proptest found one).
    let mut points = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let inner = i > 0 && j > 0 && i < nx && j < ny;
            let (dx, dy) = if inner {
                jitter[(j * 7 + i) % 64]
            } else {
                (0.0, 0.0)
            };
            points.push((x0 + (i as f64 + dx) * cell, y0 + (j as f64 + dy) * cell));
        }
    }
    let v = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
    let mut tris = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1));
            if diag[(j * nx + i) % 64] {
                tris.extend([[a, b, c], [a, c, d]]);
            } else {
                tris.extend([[a, b, d], [b, c, d]]);
            }
        }
    }
    let x1 = x0 + nx as f64 * cell;
    let y1 = y0 + ny as f64 * cell;
    let boundary = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
    let geo = screen_mesh(&points, tris);
    let mut r = Renderer::new();
    let counts = r
        .sample_coverage(&flat_camera(), &[geo.mesh()], &settings(s))
        .unwrap();
    assert_covers_once(counts, s, &boundary, 0.01);
}

/// A quad far larger than the image (past the integer guard band too, so it is clipped):
/// every sample of the image is covered exactly once, none lost or doubled at the border.
#[test]
fn image_border_loses_and_doubles_nothing() {
    for extent in [300.0, 1.0e7] {
        let p = [
            (-extent, -extent),
            (extent, -extent),
            (extent, extent),
            (-extent, extent),
        ];
        let geo = screen_mesh(&p, vec![[0, 1, 2], [0, 2, 3]]);
        let mut r = Renderer::new();
        for s in [1, 3] {
            let counts = r
                .sample_coverage(&flat_camera(), &[geo.mesh()], &settings(s))
                .unwrap();
            assert!(counts.iter().all(|&c| c == 1), "extent {extent}, S = {s}");
        }
    }
}

/// Sum of coverage of a square = its area, to within one sample row along its perimeter.
#[test]
fn square_coverage_equals_area() {
    let lighting = Lighting::default();
    let mut r = Renderer::new();
    for angle in [0.0f64, 0.3, std::f64::consts::FRAC_PI_4, 1.1] {
        for s in [1u32, 4] {
            let (cx, cy, half) = (47.3, 31.6, 17.2);
            let (sn, cs) = angle.sin_cos();
            let corners: Vec<(f64, f64)> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                .iter()
                .map(|&(u, v)| (cx + half * (u * cs - v * sn), cy + half * (u * sn + v * cs)))
                .collect();
            let geo = screen_mesh(&corners, vec![[0, 1, 2], [0, 2, 3]]);
            let f = r
                .render(&FrameInput::new(
                    &flat_camera(),
                    &lighting,
                    &[geo.mesh()],
                    &settings(s),
                ))
                .unwrap();
            let covered: f64 = f.pixels().iter().map(|p| f64::from(p[3])).sum();
            let area = (2.0 * half) * (2.0 * half);
            let perimeter = 8.0 * half;
            assert!(
                (covered - area).abs() <= perimeter / f64::from(s),
                "angle {angle}, S {s}: covered {covered}, area {area}"
            );
        }
    }
}

/// Screen mode reproduces a linear function of window position exactly at pixel centres,
/// on a tilted triangle (whose depth varies, so screen and perspective differ).
#[test]
fn screen_mode_is_linear_in_window_space() {
    let camera = Camera {
        eye: Vec3::new(0.3, 0.2, 2.0),
        target: Vec3::ZERO,
        ..Camera::default()
    };
    let positions = vec![
        Vec3::new(-1.0, -0.8, 0.6),
        Vec3::new(1.2, -0.5, -1.5),
        Vec3::new(0.1, 1.0, 0.0),
    ];
    let vp = camera.view_projection(W as f32 / H as f32);
    let f = |x: f32, y: f32| Vec3::new(0.01 * x + 0.1, 0.015 * y + 0.05, 0.2 + 0.004 * (x - y));
    let colors = positions
        .iter()
        .map(|&p| {
            let (x, y) = window_of(&vp, p, W, H);
            f(x, y)
        })
        .collect();
    let (lighting, material) = ambient_only();
    let mut geo = Geo::triangles(positions, vec![[0, 1, 2]], material);
    geo.colors = Some(colors);
    let mut r = Renderer::new();
    for shading in [ShadingMode::Gouraud, ShadingMode::Phong] {
        let s = Settings {
            shading,
            interpolation: Interpolation::Screen,
            ..settings(1)
        };
        let frame = r
            .render(&FrameInput::new(&camera, &lighting, &[geo.mesh()], &s))
            .unwrap();
        let mut seen = 0;
        for y in 0..H {
            for x in 0..W {
                let p = frame.pixel(x, y);
                if p[3] == 0.0 {
                    continue;
                }
                seen += 1;
                let want = f(x as f32 + 0.5, y as f32 + 0.5);
                let got = Vec3::new(p[0], p[1], p[2]);
                assert!(
                    (got - want).abs().max_element() < 2e-4,
                    "{shading:?} ({x}, {y}): {got} vs {want}"
                );
            }
        }
        assert!(seen > 500, "{seen} pixels");
    }
}

/// Perspective mode: texture coordinates on a ground plane seen at a grazing angle equal those
/// of the ray-plane intersection; screen mode visibly does not.
#[test]
fn perspective_mode_matches_ray_plane_intersection() {
    let camera = Camera {
        eye: Vec3::ZERO,
        target: Vec3::new(0.0, -0.15, -1.0),
        up: Vec3::Y,
        fov_y_deg: 60.0,
        near: 0.1,
        far: 100.0,
    };
    let (x0, x1, z0, z1) = (-20.0f32, 20.0f32, -1.0f32, -60.0f32);
    let uv = |p: Vec3| Vec3::new((p.x - x0) / (x1 - x0), (p.z - z0) / (z1 - z0), 0.0);
    let positions = vec![
        Vec3::new(x0, -1.0, z0),
        Vec3::new(x1, -1.0, z0),
        Vec3::new(x1, -1.0, z1),
        Vec3::new(x0, -1.0, z1),
    ];
    let (lighting, material) = ambient_only();
    let mut geo = Geo::triangles(positions.clone(), vec![[0, 1, 2], [0, 2, 3]], material);
    geo.colors = Some(positions.iter().map(|&p| uv(p)).collect());
    let mut r = Renderer::new();
    let mut worst_screen = 0.0f32;
    for interpolation in [Interpolation::Perspective, Interpolation::Screen] {
        let s = Settings {
            interpolation,
            shading: ShadingMode::Phong,
            ..settings(1)
        };
        let frame = r
            .render(&FrameInput::new(&camera, &lighting, &[geo.mesh()], &s))
            .unwrap()
            .clone();
        let mut seen = 0;
        for y in 0..H {
            for x in 0..W {
                let p = frame.pixel(x, y);
                let (o, d) = eye_ray(&camera, x as f32 + 0.5, y as f32 + 0.5, W, H);
                let t = (-1.0 - o.y) / d.y;
                let hit = o + d * t;
                let inside = t > 0.0 && hit.x > x0 && hit.x < x1 && hit.z < z0 && hit.z > z1;
                if p[3] == 0.0 || !inside {
                    continue;
                }
                seen += 1;
                let err = (Vec3::new(p[0], p[1], 0.0) - uv(hit)).abs().max_element();
                if interpolation == Interpolation::Perspective {
                    assert!(err < 2e-3, "({x}, {y}): {p:?} vs {}", uv(hit));
                } else {
                    worst_screen = worst_screen.max(err);
                }
            }
        }
        assert!(seen > 1000, "{seen}");
    }
    assert!(
        worst_screen > 0.05,
        "screen mode should differ: {worst_screen}"
    );
}

/// A ground triangle whose apex is behind the eye: only the part in front of the near plane
/// shows; every pixel agrees with the ray-triangle test except within 0.02 px of an edge.
#[test]
fn near_crossing_triangle_shows_only_its_visible_part() {
    let camera = Camera {
        eye: Vec3::ZERO,
        target: Vec3::NEG_Z,
        up: Vec3::Y,
        fov_y_deg: 90.0,
        near: 2.0,
        far: 50.0,
    };
    let tri = [
        Vec3::new(-8.0, -1.0, -20.0),
        Vec3::new(8.0, -1.0, -20.0),
        Vec3::new(0.5, -1.0, 6.0),
    ];
    let geo = Geo::triangles(tri.to_vec(), vec![[0, 1, 2]], Material::default());
    let lighting = Lighting {
        ambient: Vec3::ONE,
        lights: vec![Light::point(Vec3::new(0.0, 3.0, 0.0), Vec3::ONE)],
        ..Lighting::default()
    };
    let covered_at = |x: f32, y: f32| {
        let (o, d) = eye_ray(&camera, x, y, W, H);
        let t = (-1.0 - o.y) / d.y;
        let p = o + d * t;
        let inside = (0..3).all(|i| {
            let (a, b) = (tri[i], tri[(i + 1) % 3]);
            let c = tri[(i + 2) % 3];
            let side = |q: Vec3| (b.x - a.x) * (q.z - a.z) - (b.z - a.z) * (q.x - a.x);
            side(p) * side(c) > 0.0
        });
        t > 0.0 && inside && -p.z >= camera.near
    };
    let mut r = Renderer::new();
    for shading in [ShadingMode::Flat, ShadingMode::Gouraud, ShadingMode::Phong] {
        let s = Settings {
            shading,
            ..settings(1)
        };
        let frame = r
            .render(&FrameInput::new(&camera, &lighting, &[geo.mesh()], &s))
            .unwrap();
        let mut n = 0;
        for y in 0..H {
            for x in 0..W {
                let p = frame.pixel(x, y);
                assert!(p.iter().all(|v| v.is_finite()), "NaN at ({x}, {y})");
                let (cx, cy) = (x as f32 + 0.5, y as f32 + 0.5);
                let want = covered_at(cx, cy);
                n += usize::from(want);
                if (p[3] == 1.0) != want {
                    let near_edge = [(0.02, 0.0), (-0.02, 0.0), (0.0, 0.02), (0.0, -0.02)]
                        .iter()
                        .any(|&(dx, dy)| covered_at(cx + dx, cy + dy) != want);
                    assert!(
                        near_edge,
                        "{shading:?} ({x}, {y}): got {}, want {want}",
                        p[3]
                    );
                }
            }
        }
        // The near plane cuts the ground at depth 2, i.e. 3/4 down the image.
        assert!(n > 200, "{n}");
        assert!((0..W).all(|x| frame.pixel(x, H - 1)[3] == 0.0));
        assert_eq!(r.stats().triangles_drawn, 1);
    }
}

/// A triangle behind the eye renders nothing; a NaN vertex drops its triangle and nothing else.
#[test]
fn behind_the_eye_and_nan_render_nothing() {
    let camera = flat_camera();
    let lighting = Lighting {
        ambient: Vec3::ONE,
        ..Lighting::default()
    };
    let behind = Geo::triangles(
        vec![
            Vec3::new(-1.0, -1.0, 1.0),
            Vec3::new(1.0, -1.0, 1.0),
            Vec3::new(0.0, 1.0, 2.0),
        ],
        vec![[0, 1, 2]],
        Material::default(),
    );
    let mut r = Renderer::new();
    for s in [1, 2] {
        let f = r
            .render(&FrameInput::new(
                &camera,
                &lighting,
                &[behind.mesh()],
                &settings(s),
            ))
            .unwrap();
        assert!(f.pixels().iter().all(|p| *p == [0.0; 4]));
        assert_eq!(r.stats().triangles_drawn, 0);
    }
    let mut nan = Geo::triangles(
        vec![
            Vec3::new(f32::NAN, 0.0, -1.0),
            Vec3::new(1.0, -1.0, -1.0),
            Vec3::new(0.0, 1.0, -1.0),
            Vec3::new(-0.5, -0.5, -1.0),
            Vec3::new(0.5, -0.5, -1.0),
            Vec3::new(0.0, 0.5, -1.0),
        ],
        vec![[0, 1, 2], [3, 4, 5]],
        Material::default(),
    );
    nan.normals[4] = Vec3::NAN;
    for shading in [ShadingMode::Flat, ShadingMode::Gouraud, ShadingMode::Phong] {
        let s = Settings {
            shading,
            ..settings(1)
        };
        let f = r
            .render(&FrameInput::new(&camera, &lighting, &[nan.mesh()], &s))
            .unwrap();
        assert!(
            f.pixels().iter().flatten().all(|v| v.is_finite()),
            "{shading:?}"
        );
        assert!(f.pixels().iter().any(|p| p[3] == 1.0));
        assert_eq!(r.stats().triangles_drawn, 1);
    }
}

/// Front faces are counter-clockwise in NDC (clockwise on the image); back faces are culled.
#[test]
fn back_faces_are_culled() {
    let camera = flat_camera();
    let lighting = Lighting {
        ambient: Vec3::ONE,
        ..Lighting::default()
    };
    let ccw = [
        Vec3::new(-0.5, -0.5, -1.0),
        Vec3::new(0.5, -0.5, -1.0),
        Vec3::new(0.0, 0.5, -1.0),
    ];
    let mut r = Renderer::new();
    for (tri, drawn) in [([0, 1, 2], 1), ([0, 2, 1], 0)] {
        let geo = Geo::triangles(ccw.to_vec(), vec![tri], Material::default());
        let s = Settings {
            cull_backfaces: true,
            ..settings(1)
        };
        let f = r
            .render(&FrameInput::new(&camera, &lighting, &[geo.mesh()], &s))
            .unwrap();
        let covered = f.pixels().iter().filter(|p| p[3] > 0.0).count();
        assert_eq!(r.stats().triangles_drawn, drawn);
        assert_eq!(covered > 0, drawn == 1);
    }
}

/// The image is bit-identical for 1 and 2 threads and for any tile size.
#[test]
fn output_is_independent_of_threads_and_tiles() {
    let sphere = uv_sphere(24, Material::grey(0.1, 0.6, 0.5, 30.0));
    let ground = Geo::triangles(
        vec![
            Vec3::new(-8.0, -1.0, -20.0),
            Vec3::new(8.0, -1.0, -20.0),
            Vec3::new(0.5, -1.0, 6.0),
        ],
        vec![[0, 1, 2]],
        Material::default(),
    );
    // A wall behind both, facing the camera, so that every tile has covered samples.
    let wall = Geo::triangles(
        vec![
            Vec3::new(-100.0, -100.0, -30.0),
            Vec3::new(100.0, -100.0, -30.0),
            Vec3::new(0.0, 100.0, -30.0),
        ],
        vec![[0, 1, 2]],
        Material::grey(0.3, 0.5, 0.2, 8.0),
    );
    let camera = Camera {
        eye: Vec3::new(0.4, 0.3, 3.0),
        near: 1.5,
        ..Camera::default()
    };
    let lighting = Lighting {
        ambient: Vec3::splat(0.2),
        lights: vec![Light::point(Vec3::new(2.0, 3.0, 4.0), Vec3::ONE)],
        ..Lighting::default()
    };
    // One sample per pixel takes the copy resolve (tile pixels streamed out), two the
    // averaging one. 150 columns leave a last column of tiles 6 or 22 samples wide, whose
    // rows end in a partial group of samples, at different places for each tile size.
    let modes = [ShadingMode::Flat, ShadingMode::Gouraud, ShadingMode::Phong];
    for (shading, samples) in modes.into_iter().flat_map(|m| [(m, 1), (m, 2)]) {
        let s = Settings {
            width: 150,
            height: 101,
            samples,
            shading,
            cull_backfaces: true,
            ..Settings::default()
        };
        let render = |threads: usize, tile: Option<(u32, u32)>| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut r = Renderer::new();
                if let Some((w, h)) = tile {
                    r.set_tile_size(w, h);
                }
                r.render(&FrameInput::new(
                    &camera,
                    &lighting,
                    &[sphere.mesh(), ground.mesh(), wall.mesh()],
                    &s,
                ))
                .unwrap()
                .clone()
            })
        };
        let reference = render(1, None);
        let covered = reference.pixels().iter().filter(|p| p[3] > 0.0).count();
        assert_eq!(covered, 150 * 101, "the wall covers every pixel");
        for (threads, tile) in [
            (2, None),
            (2, Some((8, 8))),
            (1, Some((128, 32))),
            (2, Some((24, 5))),
        ] {
            assert!(
                render(threads, tile) == reference,
                "{shading:?} {samples} samples, threads {threads} tile {tile:?}"
            );
        }
    }
}
