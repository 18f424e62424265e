//! The spectral mode's products, integrated once per scene: each term of the lecture's model is a
//! spectrum times factors that do not depend on the wavelength, so
//!
//! `I = sum_lambda cbar(lambda) [K(lambda) Ia(lambda) + sum_l att_l Il(lambda) (Kd(lambda) cos(theta) + w(i, lambda) cos^n(phi))]`
//!
//! is `P_a + sum_l att_l (P_d,l cos(theta) + P_s,l(cos i) cos^n(phi))` with the RGB products
//! `P_a = rgb(K Ia)`, `P_d,l = rgb(Kd Il)` and `P_s,l(cos i) = rgb(w(i) Il)` (a [`ChannelTable`]),
//! and a renderer keeps its three channels and its per-sample cost.

use glam::{DVec3, Vec3};

use super::color::{luminance, product_to_srgb, to_xyz};
use super::fresnel::Interface;
use super::table::ChannelTable;
use super::{Spectrum, SpectrumError, cie, rgb2spec};

/// A reflection coefficient (`Ka`, `Kd`) given as RGB or as a spectrum.
#[derive(Clone, Debug, PartialEq)]
pub enum Coefficient {
    /// Linear sRGB, turned into a spectrum by [`rgb2spec`].
    Rgb(DVec3),
    /// A spectrum as given (boxed: 760 bytes against the RGB's 24).
    Spectrum(Box<Spectrum>),
}

impl Coefficient {
    /// The coefficient's spectrum: an RGB in `[0, 1]^3` as a bounded reflectance
    /// ([`rgb2spec::reflectance`]); one with a component above 1 (which the lecture advises
    /// against but the model allows) as an unbounded spectrum ([`rgb2spec::unbounded`]).
    pub fn spectrum(&self) -> Result<Spectrum, SpectrumError> {
        match self {
            Self::Rgb(rgb) if rgb.max_element() > 1.0 => rgb2spec::unbounded(*rgb),
            Self::Rgb(rgb) => rgb2spec::reflectance(*rgb),
            Self::Spectrum(s) => Ok(**s),
        }
    }
}

/// The lecture's specular ratio `w(i, lambda)`.
#[derive(Clone, Debug, PartialEq)]
pub enum SpecularRatio {
    /// The practice's constant `Ks`, per RGB channel.
    Constant(DVec3),
    /// The Fresnel reflectance of a smooth interface (a measured metal, a dielectric, a complex
    /// index).
    Fresnel(Interface),
}

impl SpecularRatio {
    /// The `rgb` mode's `w` per channel over `cos i`: `Ks` at every angle, or the Fresnel curve
    /// integrated against each sRGB channel under D65 ([`ChannelTable::ratio`]).
    #[must_use]
    pub fn rgb_table(&self) -> ChannelTable {
        match self {
            Self::Constant(ks) => ChannelTable::constant(ks.as_vec3()),
            Self::Fresnel(interface) => ChannelTable::ratio(interface),
        }
    }
}

/// Where a light's spectrum comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum LightSpectrum {
    /// The light's RGB intensity as a spectrum ([`rgb2spec::illuminant`]).
    Rgb,
    /// CIE illuminant D65 (daylight).
    D65,
    /// CIE illuminant A (tungsten).
    A,
    /// A blackbody at this temperature, in kelvin.
    Blackbody(f64),
    /// A tabulated relative spectral power distribution (boxed, as [`Coefficient::Spectrum`]).
    Tabulated(Box<Spectrum>),
}

impl LightSpectrum {
    /// The light's spectral intensity `Il(lambda)` for the RGB intensity `intensity`: the
    /// [`Rgb`](Self::Rgb) kind is `intensity`'s own spectrum; the others are the named spectrum
    /// `S` scaled so that its luminance equals the intensity's, `Il = S Y(intensity) / Y(S)`.
    pub fn spectrum(&self, intensity: DVec3) -> Result<Spectrum, SpectrumError> {
        let shape = match self {
            Self::Rgb => return rgb2spec::illuminant(intensity),
            Self::D65 => cie::d65(),
            Self::A => cie::illuminant_a(),
            Self::Blackbody(t) => cie::blackbody(*t)?,
            Self::Tabulated(s) => **s,
        };
        let target = luminance(intensity);
        if target == 0.0 {
            return Ok(Spectrum::constant(0.0));
        }
        let y = to_xyz(&shape).y;
        if !(y > 0.0 && y.is_finite()) {
            return Err(SpectrumError::NotPositive {
                field: "the light spectrum's luminance".to_owned(),
                value: y,
            });
        }
        Ok(shape * (target / y))
    }
}

/// One (material, light) pair's products in linear sRGB.
#[derive(Clone, Debug, PartialEq)]
pub struct PairProducts {
    /// `P_d = rgb(Kd(lambda) Il(lambda))`, which multiplies `cos(theta)` (and the attenuation).
    pub diffuse: Vec3,
    /// `P_s(cos i) = rgb(w(i, lambda) Il(lambda))`, which multiplies `cos^n(phi)`.
    pub specular: ChannelTable,
}

/// The ambient product `P_a = rgb(K(lambda) Ia(lambda))`.
#[must_use]
pub fn ambient(ka: &Spectrum, ia: &Spectrum) -> Vec3 {
    product_to_srgb(ka, ia).as_vec3()
}

/// One (material, light) pair's diffuse and specular products: `P_d = rgb(Kd Il)` and
/// `P_s(cos i) = rgb(w(i) Il)`, where a constant `Ks` is first made a spectrum like any RGB
/// coefficient ([`Coefficient::spectrum`]).
pub fn pair(
    kd: &Spectrum,
    w: &SpecularRatio,
    light: &Spectrum,
) -> Result<PairProducts, SpectrumError> {
    let specular = match w {
        SpecularRatio::Constant(ks) => {
            let ks = Coefficient::Rgb(*ks).spectrum()?;
            ChannelTable::constant(product_to_srgb(&ks, light).as_vec3())
        }
        SpecularRatio::Fresnel(interface) => {
            interface.validate()?;
            ChannelTable::specular(interface, light)
        }
    };
    Ok(PairProducts {
        diffuse: product_to_srgb(kd, light).as_vec3(),
        specular,
    })
}

#[cfg(test)]
mod tests {
    use super::super::color::spectrum_to_srgb;
    use super::super::metal::Metal;
    use super::*;

    #[test]
    fn named_lights_have_the_luminance_of_their_rgb_intensity() {
        let intensity = DVec3::new(0.8, 0.6, 0.4);
        let y = luminance(intensity);
        for kind in [
            LightSpectrum::D65,
            LightSpectrum::A,
            LightSpectrum::Blackbody(3200.0),
            LightSpectrum::Tabulated(Box::new(Spectrum::constant(1.0))),
        ] {
            let s = kind.spectrum(intensity).unwrap();
            assert!((to_xyz(&s).y - y).abs() < 1e-12, "{kind:?}");
        }
        // D65 at the luminance of white is the white.
        let white = LightSpectrum::D65.spectrum(DVec3::ONE).unwrap();
        assert!((spectrum_to_srgb(&white) - DVec3::ONE).abs().max_element() < 1e-9);
        // The RGB kind keeps the colour.
        let rgb = spectrum_to_srgb(&LightSpectrum::Rgb.spectrum(intensity).unwrap());
        assert!((rgb - intensity).abs().max_element() < 0.01, "{rgb}");
        // A black light is black; a light whose spectrum has no luminance is an error.
        let black = LightSpectrum::A.spectrum(DVec3::ZERO).unwrap();
        assert_eq!(black, Spectrum::constant(0.0));
        let dark = LightSpectrum::Tabulated(Box::new(Spectrum::constant(0.0)));
        assert!(dark.spectrum(DVec3::ONE).is_err());
        assert!(LightSpectrum::Blackbody(-1.0).spectrum(DVec3::ONE).is_err());
    }

    #[test]
    fn coefficients_above_one_are_unbounded_spectra() {
        let s = Coefficient::Rgb(DVec3::new(1.5, 0.5, 0.2))
            .spectrum()
            .unwrap();
        assert!(s.max_value() > 1.0);
        let back = product_to_srgb(&s, &cie::d65());
        assert!(
            (back - DVec3::new(1.5, 0.5, 0.2)).abs().max_element() < 0.02,
            "{back}"
        );
        let given = Spectrum::constant(0.25);
        assert_eq!(
            Coefficient::Spectrum(Box::new(given)).spectrum().unwrap(),
            given
        );
    }

    #[test]
    fn grey_products_are_the_rgb_model() {
        // Kd = 0.5, Ks = 0.2 under a grey light of 1.5: P_d = 0.75, P_s = 0.3 in every channel.
        let light = LightSpectrum::Rgb.spectrum(DVec3::splat(1.5)).unwrap();
        let kd = Coefficient::Rgb(DVec3::splat(0.5)).spectrum().unwrap();
        let p = pair(&kd, &SpecularRatio::Constant(DVec3::splat(0.2)), &light).unwrap();
        assert!((p.diffuse - Vec3::splat(0.75)).abs().max_element() < 1e-5);
        assert!(
            (p.specular.eval(0.7) - Vec3::splat(0.3))
                .abs()
                .max_element()
                < 1e-5
        );
        let ia = LightSpectrum::Rgb.spectrum(DVec3::splat(0.2)).unwrap();
        let ka = Coefficient::Rgb(DVec3::splat(0.6)).spectrum().unwrap();
        assert!((ambient(&ka, &ia) - Vec3::splat(0.12)).abs().max_element() < 1e-5);
    }

    #[test]
    fn gold_under_tungsten_is_redder_than_under_daylight() {
        let w = SpecularRatio::Fresnel(Interface::Conductor(Metal::Au));
        let kd = Spectrum::constant(0.0);
        let d65 = LightSpectrum::D65.spectrum(DVec3::ONE).unwrap();
        let a = LightSpectrum::A.spectrum(DVec3::ONE).unwrap();
        let under_d65 = pair(&kd, &w, &d65).unwrap().specular.eval(1.0);
        let under_a = pair(&kd, &w, &a).unwrap().specular.eval(1.0);
        assert!(
            under_a.z / under_a.x < under_d65.z / under_d65.x,
            "{under_d65} {under_a}"
        );
        // Under D65 the pair's table is the rgb mode's w.
        let rgb_mode = w.rgb_table().eval(1.0);
        assert!((under_d65 - rgb_mode).abs().max_element() < 1e-6);
        // A bad index is an error, not a table.
        let bad = SpecularRatio::Fresnel(Interface::Dielectric { n: -1.0 });
        assert!(pair(&kd, &bad, &d65).is_err());
    }
}
