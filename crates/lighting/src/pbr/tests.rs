//! Tests of the PBR model against hand-computed values, integrals and each other.

use std::f32::consts::PI;

use glam::Vec3;

use super::*;
use crate::LightingError;

/// SplitMix64 (Steele et al. 2014): uniform numbers for the Monte Carlo tests.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 40) as f32 / (1u64 << 24) as f32
    }
}

fn close(a: Vec3, b: [f64; 3], rel: f32) -> bool {
    let b = Vec3::new(b[0] as f32, b[1] as f32, b[2] as f32);
    (a - b).abs().max_element() <= rel * b.abs().max_element().max(1e-6)
}

fn view(n_dot_v: f32) -> Vec3 {
    Vec3::new((1.0 - n_dot_v * n_dot_v).sqrt(), 0.0, n_dot_v)
}

/// The mean and standard error of `f (N.L) / pdf` over `count` samples of [`PbrMaterial::sample`]
/// (rejected samples count as 0), per channel.
fn albedo_mc(m: &PbrMaterial, form: SmithForm, v: Vec3, count: u32, seed: u64) -> (Vec3, Vec3) {
    let mut rng = Rng(seed);
    let (mut sum, mut sum2) = (Vec3::ZERO, Vec3::ZERO);
    for _ in 0..count {
        let u = [rng.next(), rng.next(), rng.next()];
        if let Some(s) = m.sample(form, Vec3::Z, v, u) {
            sum += s.weight;
            sum2 += s.weight * s.weight;
        }
    }
    let n = count as f32;
    let mean = sum / n;
    let var = (sum2 / n - mean * mean).max(Vec3::ZERO);
    (mean, (var / n).powf(0.5))
}

/// `integral of f cos` over the hemisphere by the midpoint rule in `(theta, phi)`.
fn albedo_quadrature(m: &PbrMaterial, form: SmithForm, v: Vec3, steps: usize) -> Vec3 {
    let (dt, dp) = (0.5 * PI / steps as f32, 2.0 * PI / (2 * steps) as f32);
    let mut sum = Vec3::ZERO;
    for i in 0..steps {
        let theta = (i as f32 + 0.5) * dt;
        let (st, ct) = theta.sin_cos();
        for j in 0..2 * steps {
            let (sp, cp) = ((j as f32 + 0.5) * dp).sin_cos();
            let l = Vec3::new(st * cp, st * sp, ct);
            sum += m.eval(form, Vec3::Z, v, l) * (ct * st * dt * dp);
        }
    }
    sum
}

#[test]
fn normal_incidence_matches_the_formulas_by_hand() {
    // alpha = 0.25: D = 1 / (pi alpha^2) = 5.0929582, V = 1/4 (both forms), F = 0.04.
    let m = PbrMaterial::new(Vec3::new(0.8, 0.5, 0.2), 0.0, 0.5);
    for form in [SmithForm::Separable, SmithForm::HeightCorrelated] {
        let t = m.eval_terms(form, Vec3::Z, Vec3::Z, Vec3::Z);
        assert!(
            close(t.diffuse, [0.244_461_99, 0.152_788_75, 0.061_115_50], 1e-5),
            "{t:?}"
        );
        assert!(close(t.specular, [0.050_929_58; 3], 1e-5), "{t:?}");
    }
    assert!((brdf::ggx_distribution(0.25, 1.0) - 5.092_958).abs() < 1e-5);
}

#[test]
fn oblique_directions_match_the_formulas_by_hand() {
    // N = Z, V = (0, 0.6, 0.8), L = (-0.6, 0, 0.8); baseColor (0.9, 0.6, 0.3), metallic 0.3,
    // roughness 0.6: D = 0.40119573, V = 0.37700406 (separable), 0.37712074 (height-correlated).
    let m = PbrMaterial::new(Vec3::new(0.9, 0.6, 0.3), 0.3, 0.6);
    let (v, l) = (Vec3::new(0.0, 0.6, 0.8), Vec3::new(-0.6, 0.0, 0.8));
    let diffuse = [0.192_512_37, 0.128_341_58, 0.064_170_79];
    let sep = m.eval_terms(SmithForm::Separable, Vec3::Z, v, l);
    assert!(close(sep.diffuse, diffuse, 1e-5), "{sep:?}");
    assert!(
        close(
            sep.specular,
            [0.045_074_02, 0.031_461_40, 0.017_848_79],
            1e-5
        ),
        "{sep:?}"
    );
    let hc = m.eval_terms(SmithForm::HeightCorrelated, Vec3::Z, v, l);
    assert!(close(hc.diffuse, diffuse, 1e-5), "{hc:?}");
    assert!(
        close(
            hc.specular,
            [0.045_087_97, 0.031_471_14, 0.017_854_31],
            1e-5
        ),
        "{hc:?}"
    );
    let h = (v + l).normalize();
    let vis = brdf::visibility_separable(0.36, 0.8, 0.8, l.dot(h), v.dot(h));
    assert!((vis - 0.377_004_06).abs() < 1e-6);
}

#[test]
fn light_below_the_surface_gives_nothing() {
    let m = PbrMaterial::new(Vec3::ONE, 0.5, 0.5);
    let v = Vec3::new(0.0, 0.6, 0.8);
    assert_eq!(
        m.eval(SmithForm::Separable, Vec3::Z, v, Vec3::new(0.0, 0.6, -0.8)),
        Vec3::ZERO
    );
}

#[test]
fn brdf_is_reciprocal() {
    let mut rng = Rng(7);
    let direction = |rng: &mut Rng| sample_cosine([rng.next(), rng.next()]);
    for k in 0..500 {
        let m = PbrMaterial::new(
            Vec3::new(rng.next(), rng.next(), rng.next()),
            rng.next(),
            0.05 + 0.95 * rng.next(),
        );
        let (v, l) = (direction(&mut rng), direction(&mut rng));
        for form in [SmithForm::Separable, SmithForm::HeightCorrelated] {
            let (a, b) = (m.eval(form, Vec3::Z, v, l), m.eval(form, Vec3::Z, l, v));
            assert!(
                (a - b).abs().max_element() <= 1e-5 * a.max_element().max(1e-3),
                "case {k}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn ggx_distribution_projects_to_one() {
    // integral of D(h) (N.H) over the hemisphere of h = 1 (the microfacets cover the surface).
    for alpha in [0.2f32, 0.5, 1.0] {
        let steps = 4000;
        let dt = 0.5 * PI / steps as f32;
        let sum: f32 = (0..steps)
            .map(|i| {
                let (s, c) = ((i as f32 + 0.5) * dt).sin_cos();
                brdf::ggx_distribution(alpha, c) * c * s * dt * 2.0 * PI
            })
            .sum();
        assert!((sum - 1.0).abs() < 2e-3, "alpha {alpha}: {sum}");
    }
}

#[test]
fn visible_normal_density_integrates_to_one() {
    for (alpha, n_dot_v) in [(0.3f32, 0.9f32), (0.6, 0.4), (1.0, 0.15)] {
        let v = view(n_dot_v);
        let steps = 600;
        let (dt, dp) = (0.5 * PI / steps as f32, PI / steps as f32);
        let mut sum = 0.0f64;
        for i in 0..steps {
            let (st, ct) = ((i as f32 + 0.5) * dt).sin_cos();
            for j in 0..2 * steps {
                let (sp, cp) = ((j as f32 + 0.5) * dp).sin_cos();
                let h = Vec3::new(st * cp, st * sp, ct);
                sum += f64::from(ggx_vndf_pdf(alpha, v, h) * st * dt * dp);
            }
        }
        assert!(
            (sum - 1.0).abs() < 5e-3,
            "alpha {alpha}, N.V {n_dot_v}: {sum}"
        );
    }
}

#[test]
fn sampler_estimates_the_quadrature_albedo() {
    // Two independent evaluations of the directional albedo: the importance sampler's mean of
    // f cos / pdf and a deterministic quadrature of f cos.
    for (base, metallic, roughness, n_dot_v) in [
        (Vec3::new(0.9, 0.5, 0.1), 0.0, 0.5, 0.7),
        (Vec3::new(0.9, 0.5, 0.1), 1.0, 0.6, 0.5),
        (Vec3::new(0.3, 0.8, 0.6), 0.4, 1.0, 0.3),
    ] {
        let m = PbrMaterial::new(base, metallic, roughness);
        let v = view(n_dot_v);
        let exact = albedo_quadrature(&m, SmithForm::Separable, v, 400);
        let (mean, err) = albedo_mc(&m, SmithForm::Separable, v, 1 << 17, 11);
        let diff = (mean - exact).abs();
        assert!(
            diff.cmple(4.0 * err + Vec3::splat(2e-3)).all(),
            "{m:?} at N.V {n_dot_v}: mc {mean} +- {err}, quadrature {exact}"
        );
    }
}

#[test]
fn white_furnace_metal_loses_the_single_scatter_loss() {
    let lut = BrdfLut::with_resolution(SmithForm::Separable, 16, 4096);
    for roughness in [0.2f32, 0.5, 0.8, 1.0] {
        for n_dot_v in [0.2f32, 0.5, 0.9] {
            let v = view(n_dot_v);
            let metal = PbrMaterial::new(Vec3::ONE, 1.0, roughness);
            let (em, sm) = albedo_mc(&metal, SmithForm::Separable, v, 1 << 16, 3);
            let (em, sm) = (em.x, sm.x);
            // The single-scattering albedo of a white (F = 1) specular lobe: A + B.
            let [a, b] = integrate_brdf(SmithForm::Separable, n_dot_v, roughness, 1 << 14);
            let e_ss = a + b;
            let at = format!("roughness {roughness}, N.V {n_dot_v}");
            assert!(
                em <= 1.0 + 4.0 * sm && e_ss <= 1.0,
                "{at}: metal {em}, E_ss {e_ss}"
            );
            // A white metal loses exactly the single-scatter loss 1 - E_ss.
            assert!(
                (em - e_ss).abs() <= 4.0 * sm + 2e-3,
                "{at}: metal {em}, E_ss {e_ss}"
            );
            // Fdez-Aguera's compensation returns that loss: FssEss + FmsEms = 1 for F0 = 1.
            let w = metal.environment_weights(&lut, n_dot_v);
            assert!((w.specular.x - 1.0).abs() < 1e-4, "{at}: {w:?}");
            assert_eq!(w.diffuse, Vec3::ZERO);
        }
    }
    // At roughness 1 (alpha = 1, D = 1 / pi) the separable albedo has the closed form
    // (2 / (1 + N.V)) (1 - ln 2): 0.3230048 at N.V = 0.9.
    let [a, b] = integrate_brdf(SmithForm::Separable, 0.9, 1.0, 1 << 14);
    assert!((a + b - 0.323_004_8).abs() < 1e-3, "{}", a + b);
}

#[test]
fn white_furnace_dielectric_mix_exceeds_one_at_grazing_angles() {
    // Appendix B's fresnel_mix weighs the diffuse base by 1 - F(V.H) per light direction, not
    // by one minus the layer's albedo, so a white dielectric reflects more than it receives
    // where the view is grazing and the surface smooth. Reference values by midpoint quadrature
    // of the same formulas in double precision (300 x 600 cells): 1.26914 at roughness 0.2,
    // N.V 0.2; 1.01076 at 0.5, 0.5; 0.97271 at 1.0, 0.9.
    for (roughness, n_dot_v, reference) in [
        (0.2f32, 0.2f32, 1.269_14f32),
        (0.5, 0.5, 1.010_76),
        (1.0, 0.9, 0.972_71),
    ] {
        let dielectric = PbrMaterial::new(Vec3::ONE, 0.0, roughness);
        let (ed, sd) = albedo_mc(&dielectric, SmithForm::Separable, view(n_dot_v), 1 << 17, 5);
        let (ed, sd) = (ed.x, sd.x);
        let at = format!("roughness {roughness}, N.V {n_dot_v}");
        assert!(
            (ed - reference).abs() <= 4.0 * sd + 3e-3,
            "{at}: {ed} +- {sd}"
        );
        // Bounds: the diffuse base alone integrates to at most 1, so the excess is at most the
        // specular layer's albedo 0.04 A + B; the loss at most the white metal's 1 - (A + B).
        let [a, b] = integrate_brdf(SmithForm::Separable, n_dot_v, roughness, 1 << 14);
        assert!(ed <= 1.0 + 0.04 * a + b + 4.0 * sd, "{at}: {ed}");
        assert!(ed >= a + b - 4.0 * sd, "{at}: {ed}");
    }
}

#[test]
fn lut_agrees_with_visible_normal_monte_carlo() {
    // Karis's table (normals drawn from D(H) (N.H), Hammersley) against an independent estimate
    // with visible normals (Heitz 2018, pseudo-random): A + B weight G2 / G1(V) per sample.
    let lut = BrdfLut::new(SmithForm::Separable);
    assert_eq!(lut.size(), LUT_SIZE);
    let mut rng = Rng(99);
    for (n_dot_v, roughness) in [
        (0.95f32, 0.1f32),
        (0.7, 0.35),
        (0.4, 0.6),
        (0.15, 0.9),
        (0.5, 1.0),
    ] {
        let alpha = (roughness * roughness).max(MIN_ALPHA);
        let v = view(n_dot_v);
        let count = 1 << 16;
        let (mut a, mut b) = (0.0f64, 0.0f64);
        for _ in 0..count {
            let h = sample_ggx_vndf(alpha, v, [rng.next(), rng.next()]);
            let l = 2.0 * v.dot(h) * h - v;
            if l.z <= 0.0 {
                continue;
            }
            let g2 =
                brdf::visibility_separable(alpha, l.z, v.z, l.dot(h), v.dot(h)) * 4.0 * l.z * v.z;
            let w = g2 / brdf::smith_g1(alpha, v.z, v.dot(h));
            let fc = brdf::schlick_weight(v.dot(h));
            a += f64::from((1.0 - fc) * w);
            b += f64::from(fc * w);
        }
        let mc = [(a / f64::from(count)) as f32, (b / f64::from(count)) as f32];
        let table = lut.lookup(n_dot_v, roughness);
        for k in 0..2 {
            assert!(
                (mc[k] - table[k]).abs() < 0.01,
                "N.V {n_dot_v}, roughness {roughness}: table {table:?}, mc {mc:?}"
            );
        }
    }
}

#[test]
fn lut_is_exact_at_texels_and_known_at_the_corner() {
    let lut = BrdfLut::with_resolution(SmithForm::HeightCorrelated, 8, 256);
    let c = |i: usize| i as f32 / 7.0;
    let (got, want) = (
        lut.lookup(c(3), c(5)),
        integrate_brdf(SmithForm::HeightCorrelated, c(3), c(5), 256),
    );
    assert!((got[0] - want[0]).abs() < 1e-6 && (got[1] - want[1]).abs() < 1e-6);
    // A smooth surface seen head-on reflects F0: A = 1, B = 0 in the limit.
    let [a, b] = integrate_brdf(SmithForm::Separable, 1.0, 0.0, 64);
    assert!((a - 1.0).abs() < 1e-3 && b.abs() < 1e-3, "{a} {b}");
}

#[test]
fn environment_weights_mix_dielectric_and_metal() {
    let lut = BrdfLut::new(SmithForm::Separable);
    let base = Vec3::new(0.8, 0.4, 0.2);
    let (n_dot_v, roughness) = (0.6, 0.4);
    let ab = lut.lookup(n_dot_v, roughness);
    let fd = multiscatter_fresnel(Vec3::splat(0.04), 1.0, n_dot_v, roughness, ab);
    let fm = multiscatter_fresnel(base, 1.0, n_dot_v, roughness, ab);
    let w = PbrMaterial::new(base, 0.25, roughness).environment_weights(&lut, n_dot_v);
    assert!(
        (w.diffuse - 0.75 * (Vec3::ONE - fd) * base)
            .abs()
            .max_element()
            < 1e-6
    );
    assert!((w.specular - (0.75 * fd + 0.25 * fm)).abs().max_element() < 1e-6);
    // By hand from the formula with A = 0.5, B = 0.1, roughness 0.5, N.V = 1, F0 = 0.04:
    // Fr = 0.46, k_S = 0.04, FssEss = 0.12, Ems = 0.4, F_avg = 0.04 + 0.96 / 21 = 0.0857143,
    // FmsEms = 0.4 * 0.12 * 0.0857143 / (1 - 0.0342857) = 0.0042604.
    let f = multiscatter_fresnel(Vec3::splat(0.04), 1.0, 1.0, 0.5, [0.5, 0.1]);
    assert!((f.x - 0.124_260_4).abs() < 1e-6, "{f}");
}

#[test]
fn punctual_lights_follow_the_extension() {
    // Range window: 1 - (d / range)^4 = 1 - 0.5^4 = 0.9375 at d = 2, range = 4.
    assert!((range_window(2.0, Some(4.0)) - 0.9375).abs() < 1e-7);
    assert_eq!(range_window(4.0, Some(4.0)), 0.0);
    assert_eq!(range_window(100.0, None), 1.0);
    // Spot, inner 0, outer pi/4: t = (cos(pi/8) - cos(pi/4)) / (1 - cos(pi/4)) = 0.7401085.
    let t: f32 = 0.740_108_5;
    assert!((spot_attenuation((PI / 8.0).cos(), 0.0, PI / 4.0) - t * t).abs() < 1e-5);
    assert_eq!(spot_attenuation(1.0, 0.0, PI / 4.0), 1.0);
    assert_eq!(spot_attenuation(0.5, 0.0, PI / 4.0), 0.0);

    let point = PunctualLight {
        kind: PunctualKind::Point,
        color: Vec3::new(1.0, 0.5, 0.25),
        intensity: 40.0,
        range: Some(4.0),
        position: Vec3::new(0.0, 0.0, 2.0),
        direction: Vec3::NEG_Z,
    };
    point.validate().unwrap();
    let inc = point.incidence(Vec3::ZERO).unwrap();
    // E = 40 * 0.9375 / 4 = 9.375 lux, times the colour.
    assert!(
        close(inc.radiance, [9.375, 4.6875, 2.343_75], 1e-6),
        "{inc:?}"
    );
    assert_eq!(inc.l, Vec3::Z);
    assert!(point.incidence(Vec3::new(0.0, 0.0, -2.5)).is_none());

    // A white Lambertian-like dielectric lit head-on and seen head-on:
    // L = f E with f = diffuse + specular of the normal-incidence case.
    let m = PbrMaterial::new(Vec3::new(0.8, 0.5, 0.2), 0.0, 0.5);
    let f = m.eval(SmithForm::Separable, Vec3::Z, Vec3::Z, Vec3::Z);
    let eye = Vec3::new(0.0, 0.0, 3.0);
    let lo = shade_punctual(
        &m,
        SmithForm::Separable,
        &[point],
        Vec3::ZERO,
        Vec3::Z,
        eye,
        |_, _| true,
    );
    assert!((lo - f * inc.radiance).abs().max_element() < 1e-5, "{lo}");
    let none = shade_punctual(
        &m,
        SmithForm::Separable,
        &[point],
        Vec3::ZERO,
        Vec3::Z,
        eye,
        |_, _| false,
    );
    assert_eq!(none, Vec3::ZERO);

    let sun = PunctualLight {
        kind: PunctualKind::Directional,
        color: Vec3::ONE,
        intensity: 3.0,
        range: None,
        position: Vec3::ZERO,
        direction: Vec3::new(0.0, 0.0, -1.0),
    };
    let inc = sun.incidence(Vec3::splat(1e6)).unwrap();
    assert_eq!((inc.l, inc.radiance), (Vec3::Z, Vec3::splat(3.0)));

    let spot = PunctualLight {
        kind: PunctualKind::Spot {
            inner_cone: 0.0,
            outer_cone: PI / 4.0,
        },
        range: None,
        ..point
    };
    // Straight below the spot: full cone factor, inverse square only: 40 / 4 = 10.
    assert!(close(
        spot.incidence(Vec3::ZERO).unwrap().radiance,
        [10.0, 5.0, 2.5],
        1e-6
    ));
    // 60 degrees off the axis is outside the 45 degree cone.
    assert!(
        spot.incidence(Vec3::new(2.0 * 3f32.sqrt(), 0.0, 0.0))
            .is_none()
    );
}

#[test]
fn invalid_materials_and_lights_are_named() {
    let bad = PbrMaterial::new(Vec3::ONE, 1.5, 0.5);
    assert_eq!(
        bad.validate(),
        Err(LightingError::AboveOne {
            field: "metallic",
            value: 1.5
        })
    );
    assert!(
        PbrMaterial::new(Vec3::splat(f32::NAN), 0.0, 0.5)
            .validate()
            .is_err()
    );
    PbrMaterial::default().validate().unwrap();
    let light = PunctualLight {
        kind: PunctualKind::Directional,
        color: Vec3::ONE,
        intensity: 1.0,
        range: None,
        position: Vec3::ZERO,
        direction: Vec3::ZERO,
    };
    assert_eq!(
        light.validate(),
        Err(LightingError::ZeroDirection { field: "direction" })
    );
}
