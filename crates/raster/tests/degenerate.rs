//! Degenerate and hostile geometry renders what it can: zero-area triangles are skipped, zero
//! normals fall back, and no NaN or infinity ever reaches the framebuffer.

mod common;

use common::Geo;
use glam::Vec3;
use illum_lighting::{Light, Lighting, Material};
use illum_raster::{Camera, FrameInput, MAX_SIZE, RasterError, Renderer, Settings, ShadingMode};
use proptest::prelude::*;

fn lighting() -> Lighting {
    Lighting {
        ambient: Vec3::splat(0.2),
        lights: vec![
            Light::point(Vec3::new(0.0, 0.0, 4.0), Vec3::ONE),
            Light::directional(Vec3::new(-1.0, -1.0, -1.0), Vec3::splat(0.5)),
        ],
        ..Lighting::default()
    }
}

fn settings(shading: ShadingMode, samples: u32) -> Settings {
    Settings {
        width: 24,
        height: 16,
        samples,
        shading,
        background: Vec3::new(0.1, 0.2, 0.3),
        cull_backfaces: false,
        ..Settings::default()
    }
}

const MODES: [ShadingMode; 3] = [ShadingMode::Flat, ShadingMode::Gouraud, ShadingMode::Phong];

#[test]
fn zero_area_triangles_are_skipped() {
    let geo = Geo::triangles(
        vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            // Collinear, and a repeated vertex.
            Vec3::new(-1.0, 0.5, 0.0),
            Vec3::new(0.0, 0.5, 0.0),
            Vec3::new(1.0, 0.5, 0.0),
        ],
        vec![[0, 1, 2], [3, 4, 5], [0, 0, 1]],
        Material::grey(0.2, 0.6, 0.2, 10.0),
    );
    let mut r = Renderer::new();
    for shading in MODES {
        let f = r
            .render(&FrameInput::new(
                &Camera::default(),
                &lighting(),
                &[geo.mesh()],
                &settings(shading, 2),
            ))
            .unwrap();
        assert!(f.pixels().iter().flatten().all(|v| v.is_finite()));
        assert_eq!(r.stats().triangles_in, 3);
        assert_eq!(r.stats().triangles_drawn, 1, "{shading:?}");
    }
}

#[test]
fn zero_normals_fall_back_and_still_shade() {
    let mut geo = Geo::triangles(
        vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2]],
        Material::grey(0.2, 0.6, 0.0, 1.0),
    );
    geo.normals = vec![Vec3::ZERO; 3];
    geo.face_normals = vec![Vec3::ZERO];
    let mut r = Renderer::new();
    for shading in MODES {
        let f = r
            .render(&FrameInput::new(
                &Camera::default(),
                &lighting(),
                &[geo.mesh()],
                &settings(shading, 1),
            ))
            .unwrap();
        let centre = f.pixel(12, 8);
        assert!(
            centre.iter().all(|v| v.is_finite()),
            "{shading:?} {centre:?}"
        );
        assert_eq!(centre[3], 1.0);
        // At least the ambient term Ka Ia = 0.04; never the background.
        assert!(
            centre[0] >= 0.04 - 1e-6 && centre[..3] != [0.1, 0.2, 0.3],
            "{centre:?}"
        );
    }
}

#[test]
fn frame_sides_up_to_the_documented_limit() {
    assert_eq!(MAX_SIZE, 32_768);
    let geo = Geo::triangles(
        vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2]],
        Material::default(),
    );
    let mut r = Renderer::new();
    let wide = Settings {
        width: MAX_SIZE,
        height: 1,
        ..Settings::default()
    };
    let f = r
        .render(&FrameInput::new(
            &Camera::default(),
            &lighting(),
            &[geo.mesh()],
            &wide,
        ))
        .unwrap();
    assert_eq!(f.pixels().len(), MAX_SIZE as usize);
    let too_wide = Settings {
        width: MAX_SIZE + 1,
        ..wide
    };
    assert!(matches!(
        r.render(&FrameInput::new(
            &Camera::default(),
            &lighting(),
            &[geo.mesh()],
            &too_wide
        )),
        Err(RasterError::Size { width: 32_769, .. })
    ));
}

/// Coordinates that stress every stage: ordinary, huge, tiny, behind the eye, non-finite.
fn coordinate() -> impl Strategy<Value = f32> {
    prop_oneof![
        6 => -3.0f32..3.0,
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NEG_INFINITY),
        1 => prop_oneof![Just(1e30f32), Just(-1e30), Just(3e38), Just(1e-30), Just(-1e-38)],
        1 => 4.9f32..5.1, // around the eye at z = 5
        1 => 5.0f32..50.0, // behind the eye
    ]
}

fn vec3() -> impl Strategy<Value = Vec3> {
    (coordinate(), coordinate(), coordinate()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Random meshes with hostile positions and normals: every pixel is finite, coverage in
    /// [0, 1], and uncovered pixels are exactly the background.
    #[test]
    fn random_hostile_meshes_give_finite_pixels(
        positions in prop::collection::vec(vec3(), 3..12),
        normals in prop::collection::vec(vec3(), 12),
        corners in prop::collection::vec(0u32..12, 3..60),
        mode in 0usize..3,
        samples in 1u32..4,
        polygons in any::<bool>(),
    ) {
        let n = positions.len() as u32;
        let corners: Vec<u32> = corners.into_iter().map(|c| c % n).collect();
        let material = Material::grey(0.2, 0.6, 0.3, 20.0);
        let mut geo = if polygons {
            let polys: Vec<Vec<u32>> = corners.chunks(4).filter(|c| c.len() >= 3).map(<[u32]>::to_vec).collect();
            prop_assume!(!polys.is_empty());
            Geo::polygons(positions.clone(), &polys, material)
        } else {
            let tris: Vec<[u32; 3]> = corners.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
            Geo::triangles(positions.clone(), tris, material)
        };
        geo.normals = normals[..positions.len()].to_vec();
        let settings = settings(MODES[mode], samples);
        let mut r = Renderer::new();
        let f = r.render(&FrameInput::new(&Camera::default(), &lighting(), &[geo.mesh()], &settings)).unwrap();
        for p in f.pixels() {
            prop_assert!(p.iter().all(|v| v.is_finite()), "{:?}", p);
            prop_assert!((0.0..=1.0).contains(&p[3]), "{:?}", p);
            if p[3] == 0.0 {
                prop_assert_eq!(p[..3].to_vec(), vec![0.1f32, 0.2, 0.3]);
            }
        }
    }
}

/// Found by `cargo fuzz run raster`: flat-shaded polygons with a NaN vertex, huge and denormal
/// face normals and a light almost at the origin gave infinite pixels.
#[test]
// The fuzzer's values, kept to the digit that round-trips them.
#[allow(clippy::excessive_precision)]
fn fuzz_flat_polygons_with_hostile_normals_stay_finite() {
    let f = f32::from_bits;
    let positions = vec![
        Vec3::new(-1.0, -1.007_812_5, 1.504_632_8e-36),
        Vec3::new(f32::NAN, -1.007_812_4, -1.007_812_5),
        Vec3::new(2.0, f(0x0007_0000), 0.0),
        Vec3::new(0.0, 0.0, -0.0),
        Vec3::new(f(0x3f), 7.450_580_6e-9, -107_062_768.0),
    ];
    let normals = vec![
        Vec3::new(-131_072.95, 1.701_632_9e38, 0.0),
        Vec3::new(f(0x3f80), -8.002_044_4e30, -4.789_147_8e30),
        Vec3::new(f(0x4940), 2.369_355_8e-38, f(0x100)),
        Vec3::new(0.0, f(0x80), 1.0),
        Vec3::new(0.0, 45.000_668, f(0x0004_2942)),
    ];
    let mut geo = Geo::polygons(
        positions.clone(),
        &[vec![2, 0, 4], vec![0, 0, 4, 2], vec![3, 0, 1, 4, 2]],
        Material::grey(0.2, 0.6, 0.3, 20.0),
    );
    geo.materials.push(Material::grey(0.1, 0.8, 0.0, 1.0));
    geo.face_materials = vec![0, 1, 0];
    geo.normals = normals.clone();
    geo.face_normals = normals[..3].to_vec();
    geo.face_centroids = positions[..3].to_vec();
    let camera = Camera {
        eye: Vec3::new(2.350_988_7e-38, 0.0, 3.0),
        target: Vec3::ZERO,
        up: Vec3::X,
        fov_y_deg: 32.0,
        near: 0.1,
        far: 100.091_8,
    };
    let light = Vec3::splat(1.758_649_8e-38).with_z(0.0);
    let lighting = Lighting {
        ambient: Vec3::splat(0.3),
        lights: vec![
            Light::point(light, Vec3::ONE),
            Light::directional(Vec3::new(-1.0, -1.0, -1.0), Vec3::splat(0.5)),
        ],
        ..Lighting::default()
    };
    let settings = Settings {
        width: 16,
        height: 4,
        samples: 4,
        shading: ShadingMode::Flat,
        background: Vec3::new(0.1, 0.2, 0.3),
        cull_backfaces: false,
        ..Settings::default()
    };
    let mut r = Renderer::new();
    let frame = r
        .render(&FrameInput::new(
            &camera,
            &lighting,
            &[geo.mesh()],
            &settings,
        ))
        .unwrap();
    for p in frame.pixels() {
        assert!(p.iter().all(|v| v.is_finite()), "{p:?}");
    }
}

/// Found by `cargo fuzz run raster`: one Gouraud triangle from near the eye to a vertex at
/// 5.9e13 (clipped at the near plane) gave NaN in partly covered pixels.
#[test]
fn fuzz_gouraud_near_clipped_huge_triangle_stays_finite() {
    let v =
        |x: u32, y: u32, z: u32| Vec3::new(f32::from_bits(x), f32::from_bits(y), f32::from_bits(z));
    let positions = vec![
        v(0x5656_5656, 0x5656_5656, 0x5656_5656),
        v(0x5656_5656, 0x60f2_ca56, 0x8000_a242),
        v(0x0200_4040, 0x0403_022c, 0x0100_0100),
        v(0x022c_0200, 0x0100_0403, 0xca9a_3a01),
        v(0x00a2_4200, 0x0040_4080, 0x0302_2c02),
    ];
    let normals = vec![
        v(0x4260_f2ca, 0x4080_00a2, 0x2c02_0040),
        v(0x0004_0302, 0xf2ca_7101, 0x00a2_4260),
        v(0x0040_4080, 0x0302_2c02, 0x0001_0004),
        v(0x2c02_0001, 0x0004_0302, 0x9a3a_0101),
        v(0xa242_00ca, 0x4040_8000, 0x022c_0200),
    ];
    let mut geo = Geo::triangles(
        positions,
        vec![[3, 4, 0]],
        Material::grey(0.2, 0.6, 0.3, 20.0),
    );
    geo.normals = normals;
    let lighting = Lighting {
        ambient: Vec3::splat(0.3),
        lights: vec![
            Light::point(v(0xa242_60f2, 0x4040_8000, 0x022c_0200), Vec3::ONE),
            Light::directional(Vec3::new(-1.0, -1.0, -1.0), Vec3::splat(0.5)),
        ],
        ..Lighting::default()
    };
    let settings = Settings {
        width: 7,
        height: 6,
        samples: 4,
        shading: ShadingMode::Gouraud,
        background: Vec3::new(0.1, 0.2, 0.3),
        cull_backfaces: true,
        ..Settings::default()
    };
    let mut r = Renderer::new();
    let frame = r
        .render(&FrameInput::new(
            &Camera::default(),
            &lighting,
            &[geo.mesh()],
            &settings,
        ))
        .unwrap();
    for p in frame.pixels() {
        assert!(p.iter().all(|v| v.is_finite()), "{p:?}");
        assert!((0.0..=1.0).contains(&p[3]));
    }
}
