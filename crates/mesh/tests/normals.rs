//! Face normals, smooth normals, triangulation, welding and transforms.

use glam::{Mat4, Quat, Vec3};
use illum_mesh::{FALLBACK_NORMAL, Mesh, Transform, WeldMap, shapes};
use proptest::prelude::*;

fn close(a: Vec3, b: Vec3, eps: f32) -> bool {
    (a - b).abs().max_element() <= eps
}

#[test]
fn cube_smooth_normals_are_diagonals() {
    let m = shapes::cube();
    let n = m.smooth_normals();
    for (p, n) in m.positions.iter().zip(&n) {
        // Three unit squares meet at each corner with equal weights: normalize(+-1, +-1, +-1).
        assert!(close(*n, *p / 3f32.sqrt(), 1e-6), "{p}: {n}");
    }
    // Without welding each face keeps its own normal.
    let flat = m.smooth_normals_welded(&WeldMap::identity(m.vertex_count()));
    assert_eq!(&flat, m.normals.as_ref().unwrap());
}

#[test]
fn grid_normals_are_up() {
    let g = shapes::grid(7, 3).unwrap();
    assert!(g.smooth_normals().iter().all(|&n| n == Vec3::Y));
}

#[test]
fn sphere_smooth_normals_match_the_analytic_normal() {
    // Per ring the corner terms are symmetric about the meridian, so the error is the tilt from
    // the unequal areas above and below a ring: second order in the stack angle h = pi / t.
    for s in [16u32, 64] {
        let m = shapes::sphere(s).unwrap();
        let h = std::f32::consts::PI / (s / 2) as f32;
        let worst = m
            .smooth_normals()
            .iter()
            .zip(&m.positions)
            .map(|(n, p)| n.angle_between(p.normalize()))
            .fold(0.0f32, f32::max);
        assert!(
            worst < 0.5 * h * h,
            "s = {s}: worst angle {worst}, h^2 / 2 = {}",
            0.5 * h * h
        );
        assert!(worst < 0.02);
    }
}

/// A cylinder side (radius 1, height 1) of `s` quads whose seam column is duplicated.
fn seam_cylinder(s: u32) -> Mesh {
    let mut pos = Vec::new();
    for y in [0.0f32, 1.0] {
        for j in 0..=s {
            let ph = std::f32::consts::TAU * j as f32 / s as f32;
            let (sn, c) = if j == s { (0.0, 1.0) } else { ph.sin_cos() };
            pos.push(Vec3::new(c, y, -sn));
        }
    }
    let mut m = Mesh::new(pos);
    let row = s + 1;
    for j in 0..s {
        m.push_face(&[j, j + 1, row + j + 1, row + j]);
    }
    m
}

#[test]
fn welded_seams_are_smooth_unwelded_are_not() {
    let m = seam_cylinder(12);
    let welded = m.smooth_normals();
    let seam = [0usize, 12];
    for &v in &seam {
        // Welded: the two seam copies share the sum of both neighbours: exactly +X.
        assert!(close(welded[v], Vec3::X, 1e-6), "{}", welded[v]);
    }
    let unwelded = m.smooth_normals_welded(&WeldMap::identity(m.vertex_count()));
    // Unwelded: each copy sees one face only, tilted by half a segment (15 degrees).
    let tilt = unwelded[0].angle_between(Vec3::X).to_degrees();
    assert!((tilt - 15.0).abs() < 1e-3, "{tilt}");
    assert!(unwelded[0].dot(unwelded[12]) < 0.9);
}

#[test]
fn face_normal_is_newell_and_triangle_cross_product() {
    let (a, b, c) = (
        Vec3::new(0.3, -1.0, 2.0),
        Vec3::new(2.0, 0.5, 1.0),
        Vec3::new(-1.0, 0.7, 0.2),
    );
    let m = Mesh::from_triangles(vec![a, b, c], &[[0, 1, 2]]);
    assert!(close(
        m.face_normal(0),
        (b - a).cross(c - a).normalize(),
        1e-7
    ));
    // A non-planar quad: Newell's sum of (y_i - y_j)(z_i + z_j), ... by hand.
    let q = [
        Vec3::new(0., 0., 0.),
        Vec3::new(1., 0., 0.),
        Vec3::new(1., 1., 0.5),
        Vec3::new(0., 1., 0.),
    ];
    let mut newell = Vec3::ZERO;
    for i in 0..4 {
        let (u, v) = (q[i], q[(i + 1) % 4]);
        newell += Vec3::new(
            (u.y - v.y) * (u.z + v.z),
            (u.z - v.z) * (u.x + v.x),
            (u.x - v.x) * (u.y + v.y),
        );
    }
    let mut m = Mesh::new(q.to_vec());
    m.push_face(&[0, 1, 2, 3]);
    assert!(close(m.face_normal(0), newell.normalize(), 1e-6));
}

#[test]
fn degenerate_faces_never_give_nan() {
    // 0: a collinear triangle alone; 1..: a proper triangle sharing vertex 4 with a degenerate one.
    let p = vec![
        Vec3::ZERO,
        Vec3::X,
        Vec3::X * 2.0,
        Vec3::new(5.0, 0.0, 0.0),
        Vec3::new(6.0, 0.0, 0.0),
        Vec3::new(5.0, 0.0, -1.0),
        Vec3::new(6.0, 0.0, 0.0),
    ];
    let m = Mesh::from_triangles(p, &[[0, 1, 2], [3, 4, 5], [4, 6, 6]]);
    assert_eq!(m.face_normal(0), Vec3::ZERO);
    assert_eq!(m.face_normal(2), Vec3::ZERO);
    let n = m.smooth_normals();
    for v in &n {
        assert!(v.is_finite() && (v.length() - 1.0).abs() < 1e-6);
    }
    assert_eq!(n[0], FALLBACK_NORMAL);
    // Vertex 6 has the position of vertex 4, so it shares its (non-degenerate) sum.
    assert_eq!(n[6], Vec3::Y);
    // Degenerate triangles stay in the triangulation.
    assert_eq!(m.triangulate().triangles.len(), 3);
    // Back-to-back triangles: their sums cancel, so the first face's normal is used.
    let q = vec![Vec3::ZERO, Vec3::X, Vec3::NEG_Z];
    let m = Mesh::from_triangles(q, &[[0, 1, 2], [0, 2, 1]]);
    assert!(m.smooth_normals().iter().all(|&n| n == Vec3::Y));
}

#[test]
fn convex_faces_fan_exactly_concave_faces_ear_clip() {
    // A convex hexagon in XZ (counter-clockwise from +Y).
    let hex: Vec<Vec3> = (0..6)
        .map(|k| {
            let a = std::f32::consts::TAU * k as f32 / 6.0;
            Vec3::new(a.cos(), 0.0, -a.sin())
        })
        .collect();
    let mut m = Mesh::new(hex);
    m.push_face(&[0, 1, 2, 3, 4, 5]);
    // An L-shaped (concave) hexagon with its reflex corner at vertex 9, after 6 hexagon vertices.
    let l = [(0., 0.), (2., 0.), (2., 1.), (1., 1.), (1., 2.), (0., 2.)];
    m.positions
        .extend(l.iter().map(|&(x, y)| Vec3::new(x, y, 0.0)));
    m.push_face_with_material(&[6, 7, 8, 9, 10, 11], 3);
    let t = m.triangulate();
    assert_eq!(
        &t.triangles[..4],
        &[[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5]]
    );
    assert_eq!(t.source_face, vec![0, 0, 0, 0, 1, 1, 1, 1]);
    // Ear clipping: the same area (3) and every triangle counter-clockwise about +Z.
    let p = &m.positions;
    let mut area = 0.0;
    for tri in &t.triangles[4..] {
        let n = (p[tri[1] as usize] - p[tri[0] as usize])
            .cross(p[tri[2] as usize] - p[tri[0] as usize]);
        assert!(n.z >= 0.0, "{tri:?} is clockwise");
        area += 0.5 * n.z;
    }
    assert!((area - 3.0).abs() < 1e-6, "{area}");
    assert_eq!(m.triangle_count(), 8);
}

#[test]
fn concave_arrow_is_not_fanned_through_the_notch() {
    // Arrow (chevron) with its reflex vertex at index 2. The face starts at vertex 1, whose fan
    // (1, 2, 3), (1, 3, 0) would contain the clockwise triangle (1, 2, 3) outside the polygon.
    let p = vec![
        Vec3::new(0., 0., 0.),
        Vec3::new(2., 1., 0.),
        Vec3::new(0., 0.5, 0.),
        Vec3::new(-2., 1., 0.),
    ];
    let mut m = Mesh::new(p.clone());
    m.push_face(&[1, 2, 3, 0]);
    let t = m.triangulate();
    let mut area = 0.0;
    for tri in &t.triangles {
        let n = (p[tri[1] as usize] - p[tri[0] as usize])
            .cross(p[tri[2] as usize] - p[tri[0] as usize]);
        assert!(n.z > 0.0, "{tri:?} faces the wrong way or is outside");
        area += 0.5 * n.z;
    }
    // Shoelace area of the arrow: 1 (triangles (0,1,2) and (0,2,3), 0.5 each).
    assert!((area - 1.0).abs() < 1e-6, "{area}");
    assert!(t.triangles.iter().all(|tri| tri.contains(&2)));
}

#[test]
fn transform_order_is_t_rz_ry_rx_s() {
    let t = Transform {
        scale: Vec3::new(2.0, 1.0, 1.0),
        rotate_deg: Vec3::new(90.0, 90.0, 0.0),
        translate: Vec3::new(0.0, 0.0, 5.0),
    };
    let m = t.matrix();
    // X: S -> (2,0,0), Rx -> same, Ry(90) -> (0,0,-2), then +5 z.
    assert!(close(
        m.transform_point3(Vec3::X),
        Vec3::new(0.0, 0.0, 3.0),
        1e-6
    ));
    // Y: S -> (0,1,0), Rx(90) -> (0,0,1), Ry(90) -> (1,0,0).
    assert!(close(
        m.transform_point3(Vec3::Y),
        Vec3::new(1.0, 0.0, 5.0),
        1e-6
    ));
    let rz = Transform {
        rotate_deg: Vec3::new(0.0, 0.0, 90.0),
        ..Transform::default()
    }
    .matrix();
    assert!(close(rz.transform_point3(Vec3::X), Vec3::Y, 1e-6));
    assert_eq!(Transform::default().matrix(), Mat4::IDENTITY);
}

#[test]
fn normals_follow_the_inverse_transpose() {
    // A quad in the plane x + y = 0 ... its normal (1,1,0)/sqrt2; scale x by 2: the plane becomes
    // x/2 + y = 0 with normal (1/2, 1, 0) normalized.
    let p = vec![
        Vec3::new(0., 0., 0.),
        Vec3::new(0., 0., -1.),
        Vec3::new(-1., 1., -1.),
        Vec3::new(-1., 1., 0.),
    ];
    let mut m = Mesh::new(p);
    m.push_face(&[0, 1, 2, 3]);
    let n0 = m.face_normal(0);
    assert!(close(n0, Vec3::new(1., 1., 0.).normalize(), 1e-6));
    m.normals = Some(vec![n0; 4]);
    m.transform(Mat4::from_scale(Vec3::new(2.0, 1.0, 1.0)));
    let expect = Vec3::new(0.5, 1.0, 0.0).normalize();
    assert!(close(m.normals.as_ref().unwrap()[0], expect, 1e-6));
    assert!(close(m.face_normal(0), expect, 1e-6));
}

#[test]
fn mirroring_keeps_faces_outward() {
    let mut m = shapes::cube();
    m.transform(Mat4::from_scale(Vec3::new(-1.0, 2.0, 1.0)));
    for f in 0..m.face_count() {
        let c = m.face_centroid(f);
        assert!(m.face_normal(f).dot(c) > 0.0, "face {f}");
        let n = m.normals.as_ref().unwrap()[m.face(f)[0] as usize];
        assert!(
            close(n, m.face_normal(f), 1e-6),
            "face {f}: file normal {n}"
        );
        // Corner 0 stays first.
        assert_eq!(m.face(f)[0] as usize, 4 * f);
    }
}

#[test]
fn weld_crease_face_normals_append() {
    let c = shapes::cube();
    assert_eq!(c.weld().vertex_count(), 24, "normals differ per face");
    let mut bare = shapes::cube();
    bare.normals = None;
    let w = bare.weld();
    assert_eq!(w.vertex_count(), 8);
    assert_eq!(w.face_count(), 6);
    for f in 0..6 {
        assert_eq!(w.face_normal(f), c.face_normal(f));
    }
    // Crease 30 degrees on the welded cube: every corner gets its face normal (split to 24).
    let cr = w.clone().with_crease_normals(30.0);
    assert_eq!(cr.vertex_count(), 24);
    for f in 0..6 {
        for &v in cr.face(f) {
            assert_eq!(cr.normals.as_ref().unwrap()[v as usize], c.face_normal(f));
        }
    }
    // Crease 120 degrees: 90-degree edges are smooth, so the diagonals come back (8 vertices).
    let sm = w.clone().with_crease_normals(120.0);
    assert_eq!(sm.vertex_count(), 8);
    for (p, n) in sm.positions.iter().zip(sm.normals.as_ref().unwrap()) {
        assert!(close(*n, p.normalize(), 1e-6));
    }
    // A crease wider than any dihedral angle of a sphere changes nothing.
    let sph = shapes::sphere(16).unwrap();
    let smooth = sph.smooth_normals();
    let creased = sph.clone().with_crease_normals(60.0);
    assert_eq!(creased.vertex_count(), sph.vertex_count());
    for (p, n) in creased
        .positions
        .iter()
        .zip(creased.normals.as_ref().unwrap())
    {
        let v = sph.positions.iter().position(|q| q == p).unwrap();
        assert!(close(*n, smooth[v], 1e-6));
    }
    // Face normals: one vertex per corner.
    let fl = shapes::sphere(8).unwrap().with_face_normals();
    assert_eq!(fl.vertex_count(), fl.indices().len());
    // Append shifts indices and materials.
    let mut a = shapes::plane();
    let mut b = shapes::plane();
    b.set_face_material(0, 1);
    a.append(&b, 2);
    assert_eq!(a.face(1), &[4, 5, 6, 7]);
    assert_eq!(a.face_materials(), &[0, 3]);
    assert_eq!(a.normals.as_ref().unwrap().len(), 8);
    a.validate().unwrap();
}

#[test]
fn validate_reports_the_element() {
    let mut m = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y]);
    m.push_face(&[0, 1, 2]);
    m.push_face(&[0, 1, 9]);
    assert_eq!(
        m.validate().unwrap_err().to_string(),
        "face 1: index 9 out of range (3 vertices)"
    );
    let mut m = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::new(f32::NAN, 0.0, 0.0)]);
    m.push_face(&[0, 1]);
    assert!(
        m.validate()
            .unwrap_err()
            .to_string()
            .starts_with("vertex 2: position")
    );
    m.positions[2] = Vec3::Y;
    assert_eq!(
        m.validate().unwrap_err().to_string(),
        "face 0: 2 corners (at least 3 needed)"
    );
    let mut c = shapes::cube();
    c.uvs = Some(vec![glam::Vec2::ZERO; 3]);
    assert_eq!(
        c.validate().unwrap_err().to_string(),
        "uvs: 3 values for 24 vertices"
    );
}

fn arb_vec() -> impl Strategy<Value = Vec3> {
    (-10.0f32..10.0, -10.0f32..10.0, -10.0f32..10.0).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

proptest! {
    #[test]
    fn smooth_normals_are_unit(points in prop::collection::vec(arb_vec(), 3..40), picks in prop::collection::vec((0usize..1000, 0usize..1000, 0usize..1000, 0usize..1000), 1..40)) {
        let n = points.len();
        let mut m = Mesh::new(points);
        for (a, b, c, d) in picks {
            if d % 2 == 0 {
                m.push_face(&[(a % n) as u32, (b % n) as u32, (c % n) as u32]);
            } else {
                m.push_face(&[(a % n) as u32, (b % n) as u32, (c % n) as u32, (d % n) as u32]);
            }
        }
        for v in m.smooth_normals() {
            prop_assert!(v.is_finite());
            prop_assert!((v.length() - 1.0).abs() < 1e-5);
        }
        let _ = m.triangulate();
    }

    #[test]
    fn smooth_normals_rotate_with_the_mesh(axis in arb_vec(), angle in -3.1f32..3.1, seg in 4u32..20) {
        prop_assume!(axis.length() > 0.1);
        let q = Quat::from_axis_angle(axis.normalize(), angle);
        let m = shapes::torus(seg + 2).unwrap();
        let before = m.smooth_normals();
        let mut r = m.clone();
        r.transform(Mat4::from_quat(q));
        let after = r.smooth_normals();
        for (b, a) in before.iter().zip(&after) {
            prop_assert!((q * *b - *a).length() < 1e-4, "{} vs {}", q * *b, a);
        }
    }
}

proptest! {
    #[test]
    fn triangulation_covers_star_polygons(radii in prop::collection::vec(0.2f32..1.0, 3..24), tilt in -1.5f32..1.5) {
        // A star-shaped polygon around the origin in a tilted plane: counter-clockwise, often concave.
        let n = radii.len();
        let rot = Quat::from_rotation_x(tilt);
        let pts: Vec<Vec3> = radii.iter().enumerate().map(|(k, &r)| {
            let a = std::f32::consts::TAU * k as f32 / n as f32;
            rot * Vec3::new(r * a.cos(), r * a.sin(), 0.0)
        }).collect();
        let shoelace: f32 = (0..n).map(|k| {
            let (a, b) = (radii[k], radii[(k + 1) % n]);
            0.5 * a * b * (std::f32::consts::TAU / n as f32).sin()
        }).sum();
        let mut m = Mesh::new(pts);
        m.push_face(&(0..n as u32).collect::<Vec<_>>());
        let t = m.triangulate();
        prop_assert_eq!(t.triangles.len(), n - 2);
        let normal = rot * Vec3::Z;
        let mut area = 0.0;
        for tri in &t.triangles {
            let p = |i: u32| m.positions[i as usize];
            let c = (p(tri[1]) - p(tri[0])).cross(p(tri[2]) - p(tri[0]));
            prop_assert!(c.dot(normal) >= -1e-5, "clockwise triangle {:?}", tri);
            area += 0.5 * c.dot(normal);
        }
        prop_assert!((area - shoelace).abs() < 1e-4 * shoelace.max(1.0), "area {} vs {}", area, shoelace);
    }
}
