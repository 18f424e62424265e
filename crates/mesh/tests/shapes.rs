//! The builtin shapes' exact tessellations.

use glam::Vec3;
use illum_mesh::{MeshError, WeldMap, shapes};

fn close(a: Vec3, b: Vec3, eps: f32) -> bool {
    (a - b).abs().max_element() <= eps
}

#[test]
fn sphere4_is_the_octahedron_of_the_spec() {
    let m = shapes::sphere(4).unwrap();
    // s = 4, t = 2: 1 + (2 - 1) * 4 + 1 = 6 vertices; th = pi/2 so the ring is the equator.
    let expect = [
        Vec3::Y,
        Vec3::X,     // ph = 0: (1, 0, -0)
        Vec3::NEG_Z, // ph = pi/2: (cos, 0, -sin) = (0, 0, -1)
        Vec3::NEG_X, // ph = pi
        Vec3::Z,     // ph = 3 pi / 2: -sin = +1
        Vec3::NEG_Y,
    ];
    assert_eq!(m.vertex_count(), 6);
    for (p, e) in m.positions.iter().zip(expect) {
        assert!(close(*p, e, 1e-7), "{p} vs {e}");
    }
    let faces: Vec<Vec<u32>> = m.faces().map(<[u32]>::to_vec).collect();
    assert_eq!(
        faces,
        vec![
            vec![0, 1, 2],
            vec![0, 2, 3],
            vec![0, 3, 4],
            vec![0, 4, 1],
            vec![5, 2, 1],
            vec![5, 3, 2],
            vec![5, 4, 3],
            vec![5, 1, 4]
        ]
    );
    assert_eq!(m.normals.as_ref().unwrap(), &m.positions);
    // Counter-clockwise from outside: every face normal points away from the centre.
    for f in 0..m.face_count() {
        assert!(m.face_normal(f).dot(m.face_centroid(f)) > 0.5);
    }
}

#[test]
fn sphere_counts_order_and_positions() {
    for s in [5u32, 6, 7, 32] {
        let t = s / 2;
        let m = shapes::sphere(s).unwrap();
        assert_eq!(m.vertex_count() as u32, 2 + (t - 1) * s);
        assert_eq!(m.face_count() as u32, 2 * s + (t - 2) * s);
        let r = |i: u32, j: u32| 1 + (i - 1) * s + (j % s);
        // First quad (after s north triangles) and last south triangle, exactly as specified.
        if t > 2 {
            assert_eq!(m.face(s as usize), &[r(1, 0), r(2, 0), r(2, 1), r(1, 1)]);
        }
        let south = 1 + (t - 1) * s;
        assert_eq!(
            m.face(m.face_count() - 1),
            &[south, r(t - 1, s), r(t - 1, s - 1)]
        );
        // Vertex r(i, j) at (sin th cos ph, cos th, -sin th sin ph).
        let (i, j) = (1, 1);
        let th = std::f64::consts::PI * f64::from(i) / f64::from(t);
        let ph = 2.0 * std::f64::consts::PI * f64::from(j) / f64::from(s);
        let e = Vec3::new(
            (th.sin() * ph.cos()) as f32,
            th.cos() as f32,
            (-th.sin() * ph.sin()) as f32,
        );
        assert_eq!(m.positions[r(i, j) as usize], e);
        for f in 0..m.face_count() {
            assert!(
                m.face_normal(f).dot(m.face_centroid(f)) > 0.0,
                "face {f} faces inward"
            );
        }
        m.validate().unwrap();
    }
}

#[test]
fn cube_corner_order() {
    let m = shapes::cube();
    let c = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    let expect = [
        [
            c(1., -1., 1.),
            c(1., -1., -1.),
            c(1., 1., -1.),
            c(1., 1., 1.),
        ],
        [
            c(-1., -1., -1.),
            c(-1., -1., 1.),
            c(-1., 1., 1.),
            c(-1., 1., -1.),
        ],
        [
            c(-1., 1., 1.),
            c(1., 1., 1.),
            c(1., 1., -1.),
            c(-1., 1., -1.),
        ],
        [
            c(-1., -1., -1.),
            c(1., -1., -1.),
            c(1., -1., 1.),
            c(-1., -1., 1.),
        ],
        [
            c(-1., -1., 1.),
            c(1., -1., 1.),
            c(1., 1., 1.),
            c(-1., 1., 1.),
        ],
        [
            c(1., -1., -1.),
            c(-1., -1., -1.),
            c(-1., 1., -1.),
            c(1., 1., -1.),
        ],
    ];
    let normals = [
        Vec3::X,
        Vec3::NEG_X,
        Vec3::Y,
        Vec3::NEG_Y,
        Vec3::Z,
        Vec3::NEG_Z,
    ];
    assert_eq!(m.vertex_count(), 24);
    assert_eq!(m.face_count(), 6);
    for f in 0..6 {
        let corners: Vec<Vec3> = m.face(f).iter().map(|&i| m.positions[i as usize]).collect();
        assert_eq!(corners, expect[f]);
        assert_eq!(m.face_normal(f), normals[f]);
        for &i in m.face(f) {
            assert_eq!(m.normals.as_ref().unwrap()[i as usize], normals[f]);
        }
    }
}

#[test]
fn plane_and_grid() {
    let p = shapes::plane();
    assert_eq!(
        p.positions,
        vec![
            Vec3::new(-1., 0., 1.),
            Vec3::new(1., 0., 1.),
            Vec3::new(1., 0., -1.),
            Vec3::new(-1., 0., -1.)
        ]
    );
    assert_eq!(p.face(0), &[0, 1, 2, 3]);
    assert_eq!(p.face_normal(0), Vec3::Y);
    let g1 = shapes::grid(1, 1).unwrap();
    let corners = |m: &illum_mesh::Mesh| {
        m.face(0)
            .iter()
            .map(|&i| m.positions[i as usize])
            .collect::<Vec<_>>()
    };
    assert_eq!(corners(&g1), corners(&p));
    let g = shapes::grid(4, 2).unwrap();
    assert_eq!(g.vertex_count(), 15);
    assert_eq!(g.face_count(), 8);
    // Quad (i=1, j=1): v = j (n+1) + i = 6, then 7, 12, 11; corners 2/4 = 0.5 apart in x, 1 in z.
    assert_eq!(g.face(5), &[6, 7, 12, 11]);
    assert_eq!(g.positions[6], Vec3::new(-0.5, 0.0, 0.0));
    assert_eq!(g.positions[12], Vec3::new(0.0, 0.0, -1.0));
    assert_eq!(g.bounds().min, Vec3::new(-1.0, 0.0, -1.0));
    assert_eq!(g.bounds().max, Vec3::new(1.0, 0.0, 1.0));
    for f in 0..g.face_count() {
        assert_eq!(g.face_normal(f), Vec3::Y);
    }
}

#[test]
fn torus_indices_positions_normals() {
    let s = 8u32;
    let m = s / 2;
    let t = shapes::torus(s).unwrap();
    assert_eq!(t.vertex_count() as u32, s * m);
    assert_eq!(t.face_count() as u32, s * m);
    // j = 7 (last ring), i = 3 (last tube step): B and C wrap to ring 0, C and D to i = 0.
    let face = (7 * m + 3) as usize;
    assert_eq!(t.face(face), &[7 * m + 3, 3, 0, 7 * m]);
    assert_eq!(t.face(1), &[1, m + 1, m + 2, 2]);
    // Vertex j m + i with j = 2 (ph = pi/2), i = 1 (ps = pi/2): (0, 0.35, -1), normal (0, 1, 0).
    let v = (2 * m + 1) as usize;
    assert!(close(t.positions[v], Vec3::new(0.0, 0.35, -1.0), 1e-6));
    assert!(close(t.normals.as_ref().unwrap()[v], Vec3::Y, 1e-6));
    // Vertex 0: (R + r, 0, 0).
    assert_eq!(t.positions[0], Vec3::new(1.35, 0.0, 0.0));
    for f in 0..t.face_count() {
        let n = t.face_normal(f);
        let fn0 = t.normals.as_ref().unwrap()[t.face(f)[0] as usize];
        assert!(
            n.dot(fn0) > 0.0,
            "face {f} is not counter-clockwise from outside"
        );
    }
}

#[test]
fn parameters_out_of_range_are_errors() {
    assert!(matches!(
        shapes::sphere(3),
        Err(MeshError::InvalidParameter { min: 4, .. })
    ));
    assert!(shapes::sphere(shapes::MAX_SEGMENTS + 1).is_err());
    assert!(shapes::torus(5).is_err());
    assert!(shapes::grid(0, 3).is_err());
    assert!(shapes::teapot(0).is_err());
    let e = shapes::sphere(2).unwrap_err().to_string();
    assert_eq!(e, "sphere: segments = 2 outside 4..=4096");
}

#[test]
fn teapot_is_welded_closed_enough_and_outward() {
    for seg in [1u32, 4, 8] {
        let m = shapes::teapot(seg).unwrap();
        m.validate().unwrap();
        // Every face is a quad, or a triangle where a quad touched the lid or bottom pole.
        assert_eq!(m.face_count() as u32, 32 * seg * seg);
        let poles = m.faces().filter(|f| f.len() == 3).count() as u32;
        assert_eq!(
            poles,
            8 * seg,
            "4 lid + 4 bottom patches, one row of triangles each"
        );
        // Welded: no two vertices share a position.
        assert_eq!(WeldMap::new(&m).unique_count(), m.vertex_count());
        // Fits the unit box, spout along +X (the handle reaches x = -1), lid up.
        let b = m.bounds();
        assert!(
            b.min.cmpge(Vec3::splat(-1.0 - 1e-6)).all()
                && b.max.cmple(Vec3::splat(1.0 + 1e-6)).all(),
            "{b:?}"
        );
        assert!((b.min.x + 1.0).abs() < 1e-6);
        assert!(b.max.y > 0.45 && b.min.y < -0.45);
        // Outward: the signed volume (1/6) sum a . (b x c) is positive.
        let p = &m.positions;
        let vol: f32 = m
            .triangulate()
            .triangles
            .iter()
            .map(|t| p[t[0] as usize].dot(p[t[1] as usize].cross(p[t[2] as usize])))
            .sum::<f32>()
            / 6.0;
        assert!(vol > 0.3, "volume {vol}");
    }
    // Lid knob top normal is +Y, bottom centre is -Y.
    let m = shapes::teapot(8).unwrap().with_smooth_normals();
    let n = m.normals.as_ref().unwrap();
    let top = (0..m.vertex_count())
        .max_by(|&a, &b| m.positions[a].y.total_cmp(&m.positions[b].y))
        .unwrap();
    let bottom = (0..m.vertex_count())
        .min_by(|&a, &b| m.positions[a].y.total_cmp(&m.positions[b].y))
        .unwrap();
    assert!(n[top].dot(Vec3::Y) > 0.99, "{}", n[top]);
    assert!(n[bottom].dot(Vec3::NEG_Y) > 0.99, "{}", n[bottom]);
}

#[test]
fn teapot_transform_is_the_documented_one() {
    // Patch 0 corner (u, v) = (0, 0) is control point 1, (1.4, 0, 2.4) in Newell's Z-up data:
    // ((x - 0.2625), (z - 1.575), -y) / 3.2625.
    let m = shapes::teapot(4).unwrap();
    let e = Vec3::new(
        ((1.4 - 0.2625) / 3.2625) as f32,
        ((2.4 - 1.575) / 3.2625) as f32,
        0.0,
    );
    assert!(
        m.positions.iter().any(|&p| close(p, e, 1e-6)),
        "{e} missing"
    );
    // The bottom pole, control point 270 = (0, 0, 0), and the lid pole 204 = (0, 0, 3.15).
    let bottom = Vec3::new((-0.2625 / 3.2625) as f32, (-1.575 / 3.2625) as f32, 0.0);
    let lid = Vec3::new((-0.2625 / 3.2625) as f32, (1.575 / 3.2625) as f32, 0.0);
    assert_eq!(
        m.positions
            .iter()
            .filter(|&&p| close(p, bottom, 1e-6))
            .count(),
        1
    );
    assert_eq!(
        m.positions.iter().filter(|&&p| close(p, lid, 1e-6)).count(),
        1
    );
}
