//! Shadow rays against analytic shadows.

mod common;

use common::{Mesh, cuboid, floor, uv_sphere};
use glam::Vec3;
use illum_lighting::Light;
use illum_trace::{ShadowTester, TriangleBvh};

fn sphere_over_floor() -> (Mesh, TriangleBvh) {
    let mut mesh = floor(10.0, 0.0);
    mesh.append(&uv_sphere(Vec3::new(0.0, 0.0, 2.0), 1.0, 64, 32));
    let bvh = TriangleBvh::new(&mesh.positions, &mesh.triangles).unwrap();
    (mesh, bvh)
}

fn lit(shadows: &ShadowTester<'_>, light: &Light, p: Vec3) -> bool {
    shadows.visible(p, Vec3::Z, 0, &light.incidence(p).unwrap())
}

#[test]
fn point_light_casts_the_analytic_disc() {
    // Sphere of radius r = 1 centred at height h = 2, point light at height H = 6 above its
    // centre: the tangent cone has sin(beta) = r / D with D = H - h = 4, and by similar triangles
    // the shadow on the floor is the disc of radius R = H tan(beta) = H r / sqrt(D^2 - r^2)
    // = 6 / sqrt(15) ~ 1.549. The inscribed 64 x 32 mesh is up to 1 - cos(pi/64) ~ 0.12% smaller.
    let (_, bvh) = sphere_over_floor();
    let shadows = ShadowTester::new(&bvh);
    let light = Light::point(Vec3::new(0.0, 0.0, 6.0), Vec3::ONE);
    let radius = 6.0 / 15.0_f32.sqrt();
    let (mut inside, mut outside) = (0, 0);
    for k in 0..90 {
        let phi = k as f32 * std::f32::consts::TAU / 90.0 + 0.01;
        let dir = Vec3::new(phi.cos(), phi.sin(), 0.0);
        for s in 0..60 {
            let rho = radius * (s as f32 / 30.0);
            let p = rho * dir;
            if rho < 0.99 * radius {
                assert!(
                    !lit(&shadows, &light, p),
                    "lit inside the disc at rho = {rho}"
                );
                inside += 1;
            } else if rho > 1.005 * radius {
                assert!(
                    lit(&shadows, &light, p),
                    "shadowed outside the disc at rho = {rho}"
                );
                outside += 1;
            }
        }
    }
    assert!(inside > 2000 && outside > 2000);
}

#[test]
fn directional_light_casts_the_analytic_ellipse() {
    // Light travelling at 30 degrees from the vertical: the cylinder of rays tangent to the
    // sphere meets the floor in the ellipse centred at x = h tan(30) with semi-axes r / cos(30)
    // along x and r along y.
    let (_, bvh) = sphere_over_floor();
    let shadows = ShadowTester::new(&bvh);
    let theta = 30.0_f32.to_radians();
    let light = Light::directional(Vec3::new(theta.sin(), 0.0, -theta.cos()), Vec3::ONE);
    let centre = 2.0 * theta.tan();
    let mut counted = 0;
    for i in 0..120 {
        for j in 0..120 {
            let p = Vec3::new(
                centre - 1.5 + 3.0 * i as f32 / 119.0,
                -1.5 + 3.0 * j as f32 / 119.0,
                0.0,
            );
            let e = ((p.x - centre) * theta.cos()).powi(2) + p.y * p.y;
            if e < 0.98 {
                assert!(!lit(&shadows, &light, p), "lit inside the ellipse at {p}");
                counted += 1;
            } else if e > 1.01 {
                assert!(
                    lit(&shadows, &light, p),
                    "shadowed outside the ellipse at {p}"
                );
                counted += 1;
            }
        }
    }
    assert!(counted > 13_000, "{counted}");
}

#[test]
fn no_acne_and_no_leaks_at_a_contact() {
    // A unit cube standing on the floor, lit by a low directional light from +x (elevation
    // atan(0.5)): its shadow on the floor reaches from the cube's -x face to 2 units behind it.
    let mut mesh = floor(10.0, 0.0);
    mesh.append(&cuboid(
        Vec3::new(-0.5, -0.5, 0.0),
        Vec3::new(0.5, 0.5, 1.0),
    ));
    let bvh = TriangleBvh::new(&mesh.positions, &mesh.triangles).unwrap();
    let shadows = ShadowTester::new(&bvh);
    let light = Light::directional(Vec3::new(-2.0, 0.0, -1.0), Vec3::ONE);
    let l = light.incidence(Vec3::ZERO).unwrap();
    for delta in [1e-6, 1e-5, 1e-4, 1e-3, 0.1, 1.0, 1.9] {
        // Behind the cube, right up to the contact line: shadowed.
        let p = Vec3::new(-0.5 - delta, 0.0, 0.0);
        assert!(
            !shadows.visible(p, Vec3::Z, 0, &l),
            "leak at {delta} behind the cube"
        );
        // In front of the lit face: lit, and the lit face itself right above the floor.
        assert!(shadows.visible(Vec3::new(0.5 + delta, 0.0, 0.0), Vec3::Z, 0, &l));
        assert!(
            shadows.visible(Vec3::new(0.5, 0.0, delta), Vec3::X, 0, &l),
            "acne at {delta}"
        );
    }
    assert!(shadows.visible(Vec3::new(-2.6, 0.0, 0.0), Vec3::Z, 0, &l));
    // The top face is lit everywhere (its own triangles do not shadow it), the unlit face is dark.
    for (x, y) in [(0.0, 0.0), (0.49, 0.49), (-0.49, 0.2), (0.3, -0.49)] {
        assert!(shadows.visible(Vec3::new(x, y, 1.0), Vec3::Z, 0, &l));
    }
    // On the -x face the light is behind: the ray starts inside the cube and leaves through +x.
    assert!(!shadows.visible(Vec3::new(-0.5, 0.0, 0.5), -Vec3::X, 0, &l));

    // A point light sitting on the floor is not shadowed by the floor it sits on.
    let bulb = Light::point(Vec3::new(3.0, 0.0, 0.0), Vec3::ONE);
    let p = Vec3::new(5.0, 0.0, 0.0);
    assert!(shadows.visible(p, Vec3::Z, 0, &bulb.incidence(p).unwrap()));
    let behind = Vec3::new(-3.0, 0.0, 0.5);
    assert!(!shadows.visible(behind, -Vec3::X, 0, &bulb.incidence(behind).unwrap()));
}
