//! Ray/triangle and BVH queries.

mod common;

use common::{Rand, floor, uv_sphere};
use glam::Vec3;
use illum_trace::{BuildQuality, Ray, TraceError, TriangleBvh, intersect_triangle};
use proptest::prelude::*;

#[test]
fn hand_computed_hits() {
    // Triangle (1,0,0), (0,1,0), (0,0,1): the plane x + y + z = 1.
    let tri = [Vec3::X, Vec3::Y, Vec3::Z];
    // From the origin along (1,1,1): hits the centroid (1/3, 1/3, 1/3) at t = 1/3.
    let (t, u, v) = intersect_triangle(Vec3::ZERO, Vec3::ONE, 0.0, f32::INFINITY, tri).unwrap();
    assert!((t - 1.0 / 3.0).abs() < 1e-6, "{t}");
    assert!(
        (u - 1.0 / 3.0).abs() < 1e-6 && (v - 1.0 / 3.0).abs() < 1e-6,
        "{u} {v}"
    );
    // From (0, 0, 5) straight down: hits (0, 0, 1) = v2 at t = 4, u = 0, v = 1.
    let (t, u, v) = intersect_triangle(5.0 * Vec3::Z, -Vec3::Z, 0.0, 10.0, tri).unwrap();
    assert_eq!((t, u, v), (4.0, 0.0, 1.0));
    // From behind (two-sided): (0.5, 0.25, -1) along +z hits (0.5, 0.25, 0.25) at t = 1.25,
    // with weights u = 0.25 (v1 = Y), v = 0.25 (v2 = Z).
    let (t, u, v) =
        intersect_triangle(Vec3::new(0.5, 0.25, -1.0), Vec3::Z, 0.0, 10.0, tri).unwrap();
    assert!((t - 1.25).abs() < 1e-6 && (u - 0.25).abs() < 1e-6 && (v - 0.25).abs() < 1e-6);
    // A non-unit direction: t is in units of its length.
    let (t, ..) = intersect_triangle(Vec3::ZERO, Vec3::splat(3.0), 0.0, 1.0, tri).unwrap();
    assert!((t - 1.0 / 9.0).abs() < 1e-6);
    // The range is inclusive and respected.
    assert!(intersect_triangle(5.0 * Vec3::Z, -Vec3::Z, 0.0, 3.999, tri).is_none());
    assert!(intersect_triangle(5.0 * Vec3::Z, -Vec3::Z, 4.0, 4.0, tri).is_some());
    assert!(intersect_triangle(5.0 * Vec3::Z, -Vec3::Z, 4.001, 9.0, tri).is_none());
    // Misses: outside the edge x + y + z = 1 with y < 0, parallel, pointing away.
    assert!(intersect_triangle(Vec3::new(0.5, -0.1, 5.0), -Vec3::Z, 0.0, 9.0, tri).is_none());
    assert!(intersect_triangle(Vec3::ZERO, Vec3::new(1.0, -1.0, 0.0), 0.0, 9.0, tri).is_none());
    assert!(intersect_triangle(Vec3::ZERO, -Vec3::ONE, 0.0, 9.0, tri).is_none());
}

#[test]
fn degenerate_and_invalid_inputs_never_hit_or_panic() {
    let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
    let origin = Vec3::new(0.2, 0.2, 1.0);
    for (o, d, lo, hi) in [
        (Vec3::NAN, -Vec3::Z, 0.0, 9.0),
        (origin, Vec3::new(f32::NAN, 0.0, -1.0), 0.0, 9.0),
        (origin, Vec3::ZERO, 0.0, 9.0),
        (origin, Vec3::new(0.0, 0.0, f32::NEG_INFINITY), 0.0, 9.0),
        (origin, -Vec3::Z, f32::NAN, 9.0),
        (origin, -Vec3::Z, 0.0, f32::NAN),
        (origin, -Vec3::Z, 5.0, 1.0),
    ] {
        assert!(intersect_triangle(o, d, lo, hi, tri).is_none());
        let bvh = TriangleBvh::new(&tri, &[[0, 1, 2]]).unwrap();
        let ray = Ray::segment(o, d, lo, hi);
        assert!(bvh.closest_hit(&ray).is_none() && !bvh.any_hit(&ray));
    }
    // Zero-area triangles: collinear and coincident vertices.
    let flat = [Vec3::ZERO, Vec3::X, 2.0 * Vec3::X];
    let point = [Vec3::X; 3];
    for tri in [flat, point] {
        assert!(intersect_triangle(Vec3::new(0.5, 0.0, 1.0), -Vec3::Z, 0.0, 9.0, tri).is_none());
        let bvh = TriangleBvh::new(&tri, &[[0, 1, 2]]).unwrap();
        assert!(
            bvh.closest_hit(&Ray::new(Vec3::new(1.0, 0.0, 1.0), -Vec3::Z))
                .is_none()
        );
    }
}

#[test]
fn empty_scene_and_bad_indices() {
    let bvh = TriangleBvh::new(&[], &[]).unwrap();
    assert_eq!((bvh.triangle_count(), bvh.diagonal()), (0, 0.0));
    assert!(bvh.closest_hit(&Ray::new(Vec3::ZERO, Vec3::X)).is_none());
    assert!(!bvh.any_hit(&Ray::new(Vec3::ZERO, Vec3::X)));
    let err = TriangleBvh::new(&[Vec3::ZERO; 3], &[[0, 1, 2], [0, 3, 1]]).unwrap_err();
    assert!(matches!(
        err,
        TraceError::IndexOutOfRange {
            triangle: 1,
            corner: 1,
            index: 3,
            vertex_count: 3
        }
    ));
    assert_eq!(
        err.to_string(),
        "triangle 1, corner 1: vertex index 3 is out of range (3 positions)"
    );
    let err = TriangleBvh::new(&[Vec3::ZERO, Vec3::X, Vec3::INFINITY], &[[0, 1, 2]]).unwrap_err();
    assert!(matches!(
        err,
        TraceError::NonFinitePosition { vertex: 2, .. }
    ));
}

#[test]
fn single_triangle_and_sphere_queries() {
    let bvh = TriangleBvh::new(&[Vec3::ZERO, Vec3::X, Vec3::Y], &[[0, 1, 2]]).unwrap();
    let hit = bvh
        .closest_hit(&Ray::new(Vec3::new(0.25, 0.5, -3.0), Vec3::Z))
        .unwrap();
    assert_eq!((hit.t, hit.triangle, hit.normal), (3.0, 0, Vec3::Z));
    assert_eq!((hit.u, hit.v), (0.25, 0.5));

    // A unit sphere at the origin: a ray from (0.01, 0.02, 5) down hits the polar cap, whose
    // facets lie below the pole by at most rho tan(pi / 32) ~ 0.0022 at the radial offset
    // rho ~ 0.022, and the hit point lies on the hit triangle.
    let sphere = uv_sphere(Vec3::ZERO, 1.0, 32, 16);
    let bvh = TriangleBvh::new(&sphere.positions, &sphere.triangles).unwrap();
    let ray = Ray::new(Vec3::new(0.01, 0.02, 5.0), -Vec3::Z);
    let hit = bvh.closest_hit(&ray).unwrap();
    assert!(hit.t >= 4.0 && hit.t < 4.0023, "{}", hit.t);
    let [a, b, c] = sphere.triangles[hit.triangle as usize].map(|i| sphere.positions[i as usize]);
    let p = (1.0 - hit.u - hit.v) * a + hit.u * b + hit.v * c;
    assert!((p - ray.at(hit.t)).length() < 1e-5);
    // Starting the segment at t = 4.5 skips the near side: the far pole is at t = 6.
    let hit = bvh
        .closest_hit(&Ray::segment(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z, 4.5, 9.0))
        .unwrap();
    assert!((hit.t - 6.0).abs() < 1e-5, "{}", hit.t);
    assert!(!bvh.any_hit(&Ray::segment(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z, 0.0, 3.9)));
    assert!(bvh.any_hit(&Ray::segment(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z, 0.0, 4.1)));
    // A ray that passes beside the sphere.
    assert!(
        bvh.closest_hit(&Ray::new(Vec3::new(1.01, 0.0, 5.0), -Vec3::Z))
            .is_none()
    );
}

/// A noisy height field over `[0, n]^2`, two triangles per cell sharing every interior edge.
fn height_field(n: u32, rand: &mut Rand) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut positions = vec![];
    for y in 0..=n {
        for x in 0..=n {
            positions.push(Vec3::new(x as f32, y as f32, rand.range(-0.3, 0.3)));
        }
    }
    let mut triangles = vec![];
    let row = n + 1;
    for y in 0..n {
        for x in 0..n {
            let a = y * row + x;
            if (x + y) % 2 == 0 {
                triangles.extend([[a, a + 1, a + row + 1], [a, a + row + 1, a + row]]);
            } else {
                triangles.extend([[a, a + 1, a + row], [a + 1, a + row + 1, a + row]]);
            }
        }
    }
    (positions, triangles)
}

#[test]
fn rays_at_shared_edges_and_vertices_never_slip_through() {
    // Rays from random origins above the surface aimed exactly at interior vertices and at
    // points on interior edges must hit, both brute force and through the BVH.
    let mut rand = Rand(0x1234_5678);
    let n = 12;
    let (positions, triangles) = height_field(n, &mut rand);
    let bvh = TriangleBvh::new(&positions, &triangles).unwrap();
    let mut targets = vec![];
    for t in &triangles {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        for (p, q) in [(a, b), (b, c), (c, a)] {
            let interior = |v: Vec3| v.x > 0.0 && v.y > 0.0 && v.x < n as f32 && v.y < n as f32;
            if interior(p) && interior(q) {
                targets.push(p);
                targets.push(p + 0.5 * (q - p));
                targets.push(p.lerp(q, rand.f32()));
            }
        }
    }
    let mut count = 0;
    for target in targets {
        for _ in 0..4 {
            let origin = target + Vec3::new(rand.range(-3.0, 3.0), rand.range(-3.0, 3.0), 3.0);
            let direction = target - origin;
            let ray = Ray::segment(origin, direction, 0.0, 2.0);
            let brute = triangles.iter().any(|t| {
                intersect_triangle(
                    origin,
                    direction,
                    0.0,
                    2.0,
                    t.map(|i| positions[i as usize]),
                )
                .is_some()
            });
            assert!(
                brute,
                "ray {origin} -> {target} slipped through (brute force)"
            );
            assert!(
                bvh.closest_hit(&ray).is_some(),
                "ray {origin} -> {target} slipped through"
            );
            assert!(bvh.any_hit(&ray));
            count += 1;
        }
    }
    assert!(count > 2000, "{count}");
}

#[test]
fn axis_aligned_rays_on_box_faces_hit_the_floor() {
    // Rays along -z aimed exactly at the diagonal and the corners of a floor, and grazing rays
    // with zero direction components, exercise the slab test's 0 * (1/0) corner cases.
    let f = floor(1.0, 0.0);
    let bvh = TriangleBvh::new(&f.positions, &f.triangles).unwrap();
    for s in [-1.0, -0.5, 0.0, 0.3, 1.0] {
        for (x, y) in [(s, s), (s, 1.0), (1.0, s), (-1.0, s), (s, -1.0)] {
            let hit = bvh.closest_hit(&Ray::new(Vec3::new(x, y, 2.0), -Vec3::Z));
            assert_eq!(hit.map(|h| h.t), Some(2.0), "at ({x}, {y})");
        }
    }
    let down = Ray::new(Vec3::new(0.5, 0.5, 1e-3), Vec3::new(-0.0, -0.0, -1.0));
    assert!(bvh.any_hit(&down));
    // Hits very close to the origin are found (obvhs's node test alone drops t < 1e-4).
    let close = Ray::new(Vec3::new(0.5, 0.5, 1e-6), -Vec3::Z);
    assert!((bvh.closest_hit(&close).unwrap().t - 1e-6).abs() < 1e-9);
}

fn brute_force(positions: &[Vec3], triangles: &[[u32; 3]], ray: &Ray) -> Option<(f32, usize)> {
    let mut best: Option<(f32, usize)> = None;
    for (i, t) in triangles.iter().enumerate() {
        let hit = intersect_triangle(
            ray.origin,
            ray.direction,
            ray.t_min,
            ray.t_max,
            t.map(|i| positions[i as usize]),
        );
        if let Some((t, ..)) = hit
            && best.is_none_or(|(b, _)| t < b)
        {
            best = Some((t, i));
        }
    }
    best
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn bvh_equals_brute_force(seed in any::<u64>(), count in 1_usize..400, quality in 0_u8..3) {
        let mut rand = Rand(seed | 1);
        let mut positions = vec![];
        let mut triangles = vec![];
        for i in 0..count as u32 {
            let centre = rand.vec(-10.0, 10.0);
            let size = rand.range(0.05, 3.0);
            positions.extend((0..3).map(|_| centre + rand.vec(-size, size)));
            triangles.push([3 * i, 3 * i + 1, 3 * i + 2]);
        }
        let quality = [BuildQuality::Fastest, BuildQuality::Fast, BuildQuality::Medium][quality as usize];
        let bvh = TriangleBvh::with_quality(&positions, &triangles, quality).unwrap();
        prop_assert_eq!(bvh.triangle_count(), count);
        for _ in 0..200 {
            let origin = rand.vec(-12.0, 12.0);
            let mut direction = rand.vec(-1.0, 1.0);
            // Some axis-aligned directions.
            if rand.f32() < 0.2 { direction.x = 0.0; }
            if rand.f32() < 0.2 { direction.y = 0.0; }
            let t_min = if rand.f32() < 0.5 { 0.0 } else { rand.range(0.0, 5.0) };
            let t_max = if rand.f32() < 0.5 { f32::INFINITY } else { t_min + rand.range(0.0, 20.0) };
            let ray = Ray::segment(origin, direction, t_min, t_max);
            let expected = brute_force(&positions, &triangles, &ray);
            let got = bvh.closest_hit(&ray);
            prop_assert_eq!(got.map(|h| h.t), expected.map(|e| e.0), "ray {:?}", ray);
            if let Some(hit) = got {
                // Ties may pick another triangle, but it must be hit at the same t.
                let tri = triangles[hit.triangle as usize].map(|i| positions[i as usize]);
                let own = intersect_triangle(origin, direction, t_min, t_max, tri).unwrap();
                prop_assert_eq!((own.0, own.1, own.2), (hit.t, hit.u, hit.v));
            }
            prop_assert_eq!(bvh.any_hit(&ray), expected.is_some());
        }
    }
}
