//! The spectral module end to end: RGB reflectances through Jakob and Hanika's fit and back, and
//! the lecture's model 3 integrated per wavelength against the same model in RGB.

use glam::{DVec3, Vec3};
use illum_lighting::spectrum::color::{product_to_srgb, spectrum_to_srgb};
use illum_lighting::spectrum::fresnel::Interface;
use illum_lighting::spectrum::metal::Metal;
use illum_lighting::spectrum::table::ChannelTable;
use illum_lighting::spectrum::{Spectrum, cie, rgb2spec};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Any `Kd` in `[0, 1]^3` under D65 comes back within 0.01 per channel (pbrt-v4's tolerance),
    /// from a spectrum bounded to `[0, 1]`.
    #[test]
    fn any_kd_round_trips_under_d65(r in 0.0f64..=1.0, g in 0.0f64..=1.0, b in 0.0f64..=1.0) {
        let kd = DVec3::new(r, g, b);
        let s = rgb2spec::reflectance(kd).unwrap();
        prop_assert!(s.min_value() >= 0.0 && s.max_value() <= 1.0);
        let back = product_to_srgb(&s, &cie::d65());
        prop_assert!((back - kd).abs().max_element() < 0.01, "{kd} -> {back}");
    }
}

/// The lecture's model 3 at one point, `I = Ka Ia + Il (Kd cos(theta) + w cos^n(phi))`, in RGB.
fn model_rgb(ka: Vec3, kd: Vec3, ks: Vec3, ia: Vec3, il: Vec3, cos_t: f32, spec: f32) -> Vec3 {
    ka * ia + il * (kd * cos_t + ks * spec)
}

/// The same model per wavelength,
/// `I(lambda) = K(lambda) Ia(lambda) + Il(lambda) Kd(lambda) cos(theta) + Il(lambda) w(i, lambda) cos^n(phi)`,
/// integrated to linear sRGB term by term as the prepared products are: the ambient and diffuse
/// ones products of two spectra, the specular one a table over cos i.
fn model_spectral(
    ka: &Spectrum,
    kd: &Spectrum,
    w: &Interface,
    ia: &Spectrum,
    il: &Spectrum,
    cos_t: f32,
    spec: f32,
) -> Vec3 {
    let ambient = product_to_srgb(ka, ia).as_vec3();
    let diffuse = product_to_srgb(kd, il).as_vec3();
    let specular = ChannelTable::specular(w, il).eval(cos_t);
    ambient + diffuse * cos_t + specular * spec
}

#[test]
fn a_grey_scene_renders_spectrally_as_in_rgb() {
    // Grey materials under grey lights: each grey RGB becomes a constant reflectance, each grey
    // light D65 scaled, and D65 is the sRGB white, so the two modes agree to rounding.
    let (ka, kd) = (0.3, 0.5);
    let ia = 0.2;
    let il = 1.7;
    let glass = Interface::Dielectric { n: 1.5 };
    let ks = 0.04_f32; // glass at normal incidence, ((1.5 - 1) / (1.5 + 1))^2
    let ka_s = rgb2spec::reflectance(DVec3::splat(ka)).unwrap();
    let kd_s = rgb2spec::reflectance(DVec3::splat(kd)).unwrap();
    let ia_s = rgb2spec::illuminant(DVec3::splat(ia)).unwrap();
    let il_s = rgb2spec::illuminant(DVec3::splat(il)).unwrap();
    let (cos_t, spec) = (1.0, 0.6);
    let rgb = model_rgb(
        Vec3::splat(ka as f32),
        Vec3::splat(kd as f32),
        Vec3::splat(ks),
        Vec3::splat(ia as f32),
        Vec3::splat(il as f32),
        cos_t,
        spec,
    );
    let spectral = model_spectral(&ka_s, &kd_s, &glass, &ia_s, &il_s, cos_t, spec);
    assert!(
        (rgb - spectral).abs().max_element() < 1e-4,
        "{rgb} vs {spectral}"
    );
    // Both paths computed something: the total is the hand sum 0.06 + 0.85 + 0.0408.
    assert!((rgb.x - (0.3 * 0.2 + 1.7 * (0.5 + 0.04 * 0.6))).abs() < 1e-6);
}

#[test]
fn tungsten_and_daylight_make_the_same_paint_look_different() {
    // A blue paint, fitted once, under D65 and under illuminant A of the same luminance: under A
    // (reddish) its blue falls relative to its red, which an RGB renderer with a white light
    // cannot show.
    let paint = rgb2spec::reflectance(DVec3::new(0.1, 0.2, 0.6)).unwrap();
    let d65 = cie::d65();
    let a = cie::illuminant_a();
    let a = a * (spectrum_to_srgb(&d65).y / illum_lighting::spectrum::color::to_xyz(&a).y);
    let under_d65 = product_to_srgb(&paint, &d65);
    let under_a = product_to_srgb(&paint, &a);
    assert!(
        under_a.z / under_a.x < 0.5 * (under_d65.z / under_d65.x),
        "{under_d65} {under_a}"
    );
}

#[test]
fn gold_is_yellow_because_its_w_is() {
    // The rgb mode's per-channel w for gold against today's constant Ks: gold's blue is a third of
    // its red at normal incidence, and all three meet at 1 at grazing incidence.
    let gold = ChannelTable::ratio(&Interface::Conductor(Metal::Au));
    let f0 = gold.eval(1.0);
    assert!(f0.z < 0.4 * f0.x, "{f0}");
    assert!((gold.eval(0.0) - Vec3::ONE).abs().max_element() < 1e-3);
}
