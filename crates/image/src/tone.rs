//! Display transform: exposure, tone map, sRGB transfer function, 8-bit quantisation.

use std::sync::LazyLock;

use crate::Image;

/// How values above 1 are brought into the displayable range [0, 1].
///
/// Each operator works per channel (not on luminance), so hues of bright colours shift towards
/// white as in film; all of them map NaN and negative values to 0 and +inf to 1.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ToneMap {
    /// `min(max(x, 0), 1)`: exact below 1, hard clip above.
    #[default]
    Clamp,
    /// Reinhard et al. 2002, the global operator `x / (1 + x)`.
    Reinhard,
    /// Narkowicz 2015, the fitted ACES filmic curve
    /// `x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14)`, clamped to [0, 1].
    Aces,
    /// Khronos PBR Neutral (KhronosGroup/ToneMapping, `PBR_Neutral/pbrNeutral.glsl`): on the RGB
    /// triple, see [`pbr_neutral`].
    PbrNeutral,
    /// Stephen Hill's fit of the ACES RRT and sRGB ODT, as the Khronos glTF sample viewer has it
    /// (`toneMapACES_Hill`): on the RGB triple, see [`aces_hill`].
    AcesHill,
}

/// How linear values become display values: exposure (stops, 2^exposure), tone map, sRGB, 8 bits.
///
/// The default is exposure 0, [`ToneMap::Clamp`], no alpha channel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Display {
    /// Exposure in stops: every linear value is multiplied by `2^exposure` before tone mapping.
    pub exposure: f32,
    /// The tone map applied after exposure.
    pub tone_map: ToneMap,
    /// Write the coverage channel as alpha (PNG only; JPEG has none). Alpha is linear, never sRGB encoded.
    pub alpha: bool,
}

/// The sRGB transfer function (IEC 61966-2-1), linear to encoded:
/// `V = 12.92 L` for `L <= 0.0031308`, else `V = 1.055 L^(1/2.4) - 0.055`.
///
/// Not clamped: values above 1 continue the curve, negative values the linear segment; NaN stays NaN.
#[inline]
#[must_use]
pub fn srgb_encode(linear: f32) -> f32 {
    if linear <= 0.003_130_8 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse sRGB transfer function (IEC 61966-2-1), encoded to linear:
/// `L = V / 12.92` for `V <= 0.04045`, else `L = ((V + 0.055) / 1.055)^2.4`.
///
/// Not clamped, like [`srgb_encode`].
#[inline]
#[must_use]
pub fn srgb_decode(encoded: f32) -> f32 {
    if encoded <= 0.040_45 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}

/// [`srgb_decode`] in `f64`, for the quantisation thresholds.
fn srgb_decode_f64(encoded: f64) -> f64 {
    if encoded <= 0.040_45 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}

/// Exact linear-to-8-bit sRGB quantiser.
///
/// `thresholds[k]` is the linear value whose sRGB encoding is `(k + 0.5) / 255`, the rounding boundary
/// between codes `k` and `k + 1` (decoded once, in `f64`). Since the encoding is monotonic, the code of
/// `L` is the number of thresholds at or below `L`. `start[i]` is that count at `L = i / BUCKETS`, so a
/// lookup starts there and steps over at most one threshold (the curve's steepest slope, 255 * 12.92
/// codes per unit near 0, is below one code per bucket).
struct Quantiser {
    thresholds: [f64; 255],
    start: Box<[u8]>,
}

const BUCKETS: usize = 4096;

static QUANTISER: LazyLock<Quantiser> = LazyLock::new(|| {
    let thresholds = std::array::from_fn(|k| srgb_decode_f64((k as f64 + 0.5) / 255.0));
    let start = (0..BUCKETS)
        .map(|i| {
            let x = i as f64 / BUCKETS as f64;
            thresholds.partition_point(|&t| t <= x) as u8
        })
        .collect();
    Quantiser { thresholds, start }
});

impl Quantiser {
    #[inline]
    fn code(&self, linear: f32) -> u8 {
        let x = f64::from(linear);
        if x.is_nan() || x <= 0.0 {
            return 0;
        }
        if x >= 1.0 {
            return 255;
        }
        let mut code = self.start[(x * BUCKETS as f64) as usize];
        while code < 255 && self.thresholds[code as usize] <= x {
            code += 1;
        }
        code
    }
}

/// Linear value to an 8-bit sRGB code: `round(255 * srgb_encode(min(max(L, 0), 1)))`, so 0.5 gives 188.
///
/// Computed exactly (halves round up) without `powf`, by comparing `L` with the 255 rounding
/// boundaries decoded to linear once. NaN gives 0, +inf gives 255.
#[inline]
#[must_use]
pub fn linear_to_srgb8(linear: f32) -> u8 {
    QUANTISER.code(linear)
}

/// The tone map `map` applied to one linear value; the result is in [0, 1] for every input.
///
/// - `Clamp`: `min(max(x, 0), 1)`.
/// - `Reinhard`: `x / (1 + x)` on `max(x, 0)`; +inf gives 1 (the limit), not inf/inf.
/// - `Aces`: `x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14)` on `max(x, 0)`, clamped to 1 (the fit
///   exceeds 1 above x ~ 7.2, its limit is 2.51 / 2.43). Inputs are capped at 64 first, where the curve
///   is already clamped, so `x^2` cannot overflow. Narkowicz fitted the curve for input pre-exposed
///   by 0.6; set [`Display::exposure`] to `log2(0.6)` to match the ACES reference.
///
/// NaN gives 0 (`f32::max` ignores NaN). Rational maps are evaluated in `f64` so that rounding cannot
/// break monotonicity. The maps on the RGB triple ([`ToneMap::PbrNeutral`], [`ToneMap::AcesHill`])
/// give here their value for the grey `(x, x, x)`; [`tone_map_rgb`] applies them to colours.
#[inline]
#[must_use]
pub fn tone_map(value: f32, map: ToneMap) -> f32 {
    let x = value.max(0.0);
    match map {
        ToneMap::PbrNeutral | ToneMap::AcesHill => tone_map_rgb([x; 3], map)[0],
        ToneMap::Clamp => x.min(1.0),
        ToneMap::Reinhard => {
            if x == f32::INFINITY {
                return 1.0;
            }
            let x = f64::from(x);
            (x / (1.0 + x)) as f32
        }
        ToneMap::Aces => {
            let x = f64::from(x.min(64.0));
            let y = x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14);
            y.min(1.0) as f32
        }
    }
}

/// The tone map `map` applied to a linear RGB colour; every channel of the result is in [0, 1].
///
/// The per-channel maps apply [`tone_map`] to each channel. [`pbr_neutral`] and [`aces_hill`]
/// take the triple, after replacing NaN and negative channels by 0 and capping them at 65504
/// (the largest half float: both maps are already at 1 there, and `inf` would give NaN).
#[inline]
#[must_use]
pub fn tone_map_rgb(rgb: [f32; 3], map: ToneMap) -> [f32; 3] {
    // Not clamp: NaN must become 0 (`f32::max` ignores NaN).
    #[allow(clippy::manual_clamp)]
    let clean = |v: f32| v.max(0.0).min(65_504.0);
    match map {
        ToneMap::PbrNeutral => pbr_neutral(rgb.map(clean)).map(|v| v.clamp(0.0, 1.0)),
        ToneMap::AcesHill => aces_hill(rgb.map(clean)),
        _ => rgb.map(|v| tone_map(v, map)),
    }
}

/// Khronos PBR Neutral, as `PBR_Neutral/pbrNeutral.glsl` of KhronosGroup/ToneMapping, in `f32`
/// (for non-negative linear Rec. 709 input):
///
/// ```text
/// x = min(r, g, b);  offset = x < 0.08 ? x - 6.25 x^2 : 0.04;  c = c - offset
/// peak = max(c);     if peak < 0.76: return c
/// d = 1 - 0.76;      newPeak = 1 - d^2 / (peak + d - 0.76);  c = c newPeak / peak
/// g = 1 - 1 / (0.15 (peak - newPeak) + 1);  return mix(c, newPeak (1, 1, 1), g)
/// ```
#[must_use]
pub fn pbr_neutral(rgb: [f32; 3]) -> [f32; 3] {
    const START_COMPRESSION: f32 = 0.8 - 0.04;
    const DESATURATION: f32 = 0.15;
    let x = rgb[0].min(rgb[1].min(rgb[2]));
    let offset = if x < 0.08 { x - 6.25 * x * x } else { 0.04 };
    let c = rgb.map(|v| v - offset);
    let peak = c[0].max(c[1].max(c[2]));
    if peak < START_COMPRESSION {
        return c;
    }
    let d = 1.0 - START_COMPRESSION;
    let new_peak = 1.0 - d * d / (peak + d - START_COMPRESSION);
    let c = c.map(|v| v * (new_peak / peak));
    let g = 1.0 - 1.0 / (DESATURATION * (peak - new_peak) + 1.0);
    // GLSL's mix(a, b, t) = a * (1 - t) + b * t.
    c.map(|v| v * (1.0 - g) + new_peak * g)
}

/// Stephen Hill's ACES fit, as `toneMapACES_Hill` of the Khronos glTF sample viewer: the input
/// matrix (sRGB to XYZ to D60 to AP1 with the RRT's saturation), the fitted RRT and ODT
/// `(c (c + 0.0245786) - 0.000090537) / (c (0.983729 c + 0.4329510) + 0.238081)` per channel,
/// the output matrix (the ODT's saturation, AP1 to XYZ to D65 to sRGB), clamped to [0, 1].
/// (The viewer's optional exposure boost, a division by 0.6 first, is not part of it: use
/// [`Display::exposure`].)
#[must_use]
pub fn aces_hill(rgb: [f32; 3]) -> [f32; 3] {
    const INPUT: [[f32; 3]; 3] = [
        [0.597_19, 0.354_58, 0.048_23],
        [0.076_00, 0.908_34, 0.015_66],
        [0.028_40, 0.133_83, 0.837_77],
    ];
    const OUTPUT: [[f32; 3]; 3] = [
        [1.604_75, -0.531_08, -0.073_67],
        [-0.102_08, 1.108_13, -0.006_05],
        [-0.003_27, -0.072_76, 1.076_02],
    ];
    let mul =
        |m: &[[f32; 3]; 3], v: [f32; 3]| m.map(|row| row[0] * v[0] + row[1] * v[1] + row[2] * v[2]);
    let fit = |c: f32| {
        let a = c * (c + 0.024_578_6) - 0.000_090_537;
        let b = c * (0.983_729 * c + 0.432_951) + 0.238_081;
        a / b
    };
    mul(&OUTPUT, mul(&INPUT, rgb).map(fit)).map(|v| v.clamp(0.0, 1.0))
}

/// Linear coverage to 8 bits: `round(255 min(max(a, 0), 1))`, NaN gives 0.
#[inline]
fn alpha8(a: f32) -> u8 {
    // `as` saturates and maps NaN to 0.
    (a.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// The image as 8-bit sRGB, `channels` = 3 (RGB) or 4 (RGBA) per pixel.
pub(crate) fn to_8bit(image: &Image, display: Display, channels: usize) -> Vec<u8> {
    debug_assert!(channels == 3 || channels == 4);
    let scale = display.exposure.exp2();
    let map = display.tone_map;
    let q = &*QUANTISER;
    let channel = |v: f32| q.code(tone_map(v * scale, map));
    let joint = matches!(map, ToneMap::PbrNeutral | ToneMap::AcesHill);
    let mut out = vec![0u8; image.pixels().len() * channels];
    for (dst, px) in out.chunks_exact_mut(channels).zip(image.pixels()) {
        if joint {
            let rgb = tone_map_rgb([px[0] * scale, px[1] * scale, px[2] * scale], map);
            dst[..3].copy_from_slice(&rgb.map(|v| q.code(v)));
        } else {
            dst[0] = channel(px[0]);
            dst[1] = channel(px[1]);
            dst[2] = channel(px[2]);
        }
        if channels == 4 {
            dst[3] = if display.alpha { alpha8(px[3]) } else { 255 };
        }
    }
    out
}

/// The image as 8-bit sRGB RGBA bytes (`width * height * 4`, row 0 first) for display or encoding.
///
/// Each colour channel goes through exposure (`x 2^exposure`), [`tone_map`] and
/// [`linear_to_srgb8`]. Alpha is the coverage quantised linearly when `display.alpha`, else 255.
#[must_use]
pub fn to_rgba8(image: &Image, display: &Display) -> Vec<u8> {
    to_8bit(image, *display, 4)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Reference: the textbook formula in `f64`.
    fn reference_srgb8(linear: f32) -> f64 {
        let l = f64::from(linear.clamp(0.0, 1.0));
        let v = if l <= 0.003_130_8 {
            12.92 * l
        } else {
            1.055 * l.powf(1.0 / 2.4) - 0.055
        };
        255.0 * v
    }

    #[test]
    fn known_srgb_codes() {
        assert_eq!(linear_to_srgb8(0.5), 188);
        assert_eq!(linear_to_srgb8(0.0), 0);
        assert_eq!(linear_to_srgb8(1.0), 255);
        assert_eq!(linear_to_srgb8(0.18), 118); // 255 * 0.4614 = 117.66
        assert_eq!(linear_to_srgb8(0.002), 7); // linear segment: 255 * 12.92 * 0.002 = 6.59
        assert_eq!(linear_to_srgb8(-3.0), 0);
        assert_eq!(linear_to_srgb8(7.0), 255);
        assert_eq!(linear_to_srgb8(f32::NAN), 0);
        assert_eq!(linear_to_srgb8(f32::INFINITY), 255);
        assert_eq!(linear_to_srgb8(f32::NEG_INFINITY), 0);
    }

    #[test]
    fn every_code_survives_decode_then_encode() {
        for code in 0..=255u8 {
            assert_eq!(linear_to_srgb8(srgb_decode(f32::from(code) / 255.0)), code);
        }
    }

    #[test]
    fn srgb_codes_match_formula_everywhere() {
        for i in 0..=100_000 {
            let l = i as f32 / 100_000.0;
            let r = reference_srgb8(l);
            let code = linear_to_srgb8(l);
            // Away from a rounding boundary the code must be the rounded formula exactly.
            if (r - r.floor() - 0.5).abs() > 1e-6 {
                assert_eq!(code, r.round() as u8, "linear {l}");
            } else {
                assert!((f64::from(code) - r).abs() <= 0.5 + 1e-6, "linear {l}");
            }
        }
    }

    #[test]
    fn srgb_encode_decode_known_values_and_inverse() {
        assert!((srgb_encode(0.5) - 0.735_357).abs() < 1e-5);
        assert_eq!(srgb_encode(0.0), 0.0);
        assert!((srgb_encode(1.0) - 1.0).abs() < 1e-6);
        assert!((srgb_decode(0.5) - 0.214_041).abs() < 1e-5);
        assert!((srgb_decode(0.02) - 0.02 / 12.92).abs() < 1e-9);
        for i in 0..=1000 {
            let l = i as f32 / 1000.0;
            assert!((srgb_decode(srgb_encode(l)) - l).abs() < 1e-5, "linear {l}");
        }
        // Both segments meet at the breakpoint (continuity of the standard's curve).
        let below = 12.92 * 0.003_130_8_f32;
        let above = 1.055 * 0.003_130_8_f32.powf(1.0 / 2.4) - 0.055;
        assert!((below - above).abs() < 1e-6);
    }

    #[test]
    fn tone_maps_known_values() {
        assert_eq!(tone_map(0.25, ToneMap::Clamp), 0.25);
        assert_eq!(tone_map(3.0, ToneMap::Clamp), 1.0);
        assert_eq!(tone_map(-1.0, ToneMap::Clamp), 0.0);
        assert_eq!(tone_map(1.0, ToneMap::Reinhard), 0.5);
        assert_eq!(tone_map(3.0, ToneMap::Reinhard), 0.75);
        // ACES at 1: 2.54 / 3.16.
        assert!((tone_map(1.0, ToneMap::Aces) - 2.54 / 3.16).abs() < 1e-6);
        assert_eq!(tone_map(0.0, ToneMap::Aces), 0.0);
        assert_eq!(tone_map(10.0, ToneMap::Aces), 1.0);
        for map in [ToneMap::Clamp, ToneMap::Reinhard, ToneMap::Aces] {
            assert_eq!(tone_map(f32::NAN, map), 0.0, "{map:?}");
            assert_eq!(tone_map(f32::INFINITY, map), 1.0, "{map:?}");
            assert_eq!(tone_map(f32::NEG_INFINITY, map), 0.0, "{map:?}");
            assert_eq!(tone_map(f32::MAX, map), 1.0, "{map:?}");
        }
    }

    #[test]
    fn pbr_neutral_known_values() {
        // Below the compression: only the offset. Grey 0.5: 0.5 - 0.04.
        assert_eq!(pbr_neutral([0.5; 3]), [0.5f32 - 0.04; 3]);
        // min 0.05 < 0.08: offset 0.05 - 6.25 * 0.05^2 = 0.034375.
        let c = pbr_neutral([0.05, 0.2, 0.3]);
        for (got, want) in c.iter().zip([0.015_625, 0.165_625, 0.265_625]) {
            assert!((got - want).abs() < 1e-6, "{c:?}");
        }
        // (2, 1, 0.5): offset 0.04, peak 1.96, newPeak = 1 - 0.24^2 / 1.44 = 0.96,
        // c = (1.96, 0.96, 0.46) * 0.96 / 1.96, g = 1 - 1 / 1.15, mix towards 0.96.
        let g = 1.0 - 1.0 / 1.15;
        let want = [1.96f64, 0.96, 0.46].map(|v| v * 0.96 / 1.96 * (1.0 - g) + 0.96 * g);
        let c = pbr_neutral([2.0, 1.0, 0.5]);
        for (got, want) in c.iter().zip(want) {
            assert!((f64::from(*got) - want).abs() < 1e-6, "{c:?} {want:?}");
        }
        assert!((want[0] - 0.96).abs() < 1e-12);
        assert!((want[1] - 0.534_090).abs() < 1e-6, "{want:?}");
        // Through the display transform, NaN and inf stay in range.
        let bad = tone_map_rgb([f32::NAN, f32::INFINITY, -1.0], ToneMap::PbrNeutral);
        assert!(bad.iter().all(|v| (0.0..=1.0).contains(v)), "{bad:?}");
        assert!(tone_map_rgb([f32::INFINITY; 3], ToneMap::PbrNeutral)[0] > 0.999);
    }

    #[test]
    fn aces_hill_known_values() {
        // The matrices' rows sum to 1 (to 1e-5), so a grey stays grey: at 1 the fit gives
        // (1.0245786 - 0.000090537) / (0.983729 + 0.4329510 + 0.238081).
        let fit1 = (1.024_578_6 - 0.000_090_537) / (0.983_729 + 0.432_951 + 0.238_081);
        for v in aces_hill([1.0; 3]) {
            assert!((f64::from(v) - fit1).abs() < 2e-5, "{v} {fit1}");
        }
        // Pure red: M_in (1, 0, 0) = (0.59719, 0.076, 0.0284), the fit per channel, M_out.
        let fit = |c: f64| {
            (c * (c + 0.024_578_6) - 0.000_090_537) / (c * (0.983_729 * c + 0.432_951) + 0.238_081)
        };
        let a = [fit(0.597_19), fit(0.076), fit(0.028_4)];
        let r = 1.604_75 * a[0] - 0.531_08 * a[1] - 0.073_67 * a[2];
        let got = aces_hill([1.0, 0.0, 0.0]);
        assert!((f64::from(got[0]) - r).abs() < 1e-5, "{got:?} {r}");
        assert_eq!(aces_hill([0.0; 3]), [0.0; 3]); // fit(0) < 0, clamped
        assert_eq!(aces_hill([1000.0; 3]).map(|v| v > 0.99), [true; 3]);
    }

    #[test]
    fn exposure_plus_one_of_a_quarter_equals_half() {
        let image = Image::filled(1, 1, [0.25, 0.25, 0.25, 1.0]);
        let bright = Display {
            exposure: 1.0,
            ..Display::default()
        };
        assert_eq!(to_rgba8(&image, &bright), [188, 188, 188, 255]);
        let dark = Display {
            exposure: -1.0,
            ..Display::default()
        };
        let half = Image::filled(1, 1, [1.0, 1.0, 1.0, 1.0]);
        assert_eq!(to_rgba8(&half, &dark), [188, 188, 188, 255]);
    }

    #[test]
    fn to_rgba8_alpha_only_on_request_and_never_panics_on_non_finite() {
        let image = Image::from_pixels(
            2,
            1,
            vec![
                [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 0.5],
                [0.5, 0.0, 1.0, f32::NAN],
            ],
        )
        .unwrap();
        let opaque = to_rgba8(&image, &Display::default());
        assert_eq!(opaque, [0, 255, 0, 255, 188, 0, 255, 255]);
        let with_alpha = Display {
            alpha: true,
            ..Display::default()
        };
        // 0.5 * 255 + 0.5 = 128.0 -> 128; NaN coverage -> 0.
        assert_eq!(
            to_rgba8(&image, &with_alpha),
            [0, 255, 0, 128, 188, 0, 255, 0]
        );
    }

    fn any_map() -> impl Strategy<Value = ToneMap> {
        prop_oneof![
            Just(ToneMap::Clamp),
            Just(ToneMap::Reinhard),
            Just(ToneMap::Aces)
        ]
    }

    proptest! {
        #[test]
        fn tone_maps_are_monotonic_and_bounded(
            map in any_map(),
            a in -10.0f32..1.0e6,
            b in -10.0f32..1.0e6,
        ) {
            let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
            let (tl, th) = (tone_map(lo, map), tone_map(hi, map));
            prop_assert!((0.0..=1.0).contains(&tl));
            prop_assert!((0.0..=1.0).contains(&th));
            prop_assert!(tl <= th, "{map:?}: f({lo}) = {tl} > f({hi}) = {th}");
        }

        #[test]
        fn tone_maps_are_monotonic_for_close_values(
            map in any_map(),
            a in 0.0f32..16.0,
            ulps in 1u32..64,
        ) {
            let b = f32::from_bits(a.to_bits() + ulps);
            prop_assert!(tone_map(a, map) <= tone_map(b, map));
        }

        #[test]
        fn tone_maps_bounded_for_any_bits(map in any_map(), bits in any::<u32>()) {
            let t = tone_map(f32::from_bits(bits), map);
            prop_assert!((0.0..=1.0).contains(&t));
        }

        #[test]
        fn srgb8_lookup_equals_full_search(bits in any::<u32>(), unit in 0.0f32..=1.0) {
            for x in [f32::from_bits(bits), unit] {
                let full = QUANTISER.thresholds.partition_point(|&t| t <= f64::from(x)) as u8;
                prop_assert_eq!(linear_to_srgb8(x), full, "{}", x);
            }
        }

        #[test]
        fn srgb8_is_monotonic(a in -1.0f32..2.0, b in -1.0f32..2.0) {
            let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
            prop_assert!(linear_to_srgb8(lo) <= linear_to_srgb8(hi));
        }
    }
}
