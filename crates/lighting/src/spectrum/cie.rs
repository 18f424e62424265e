//! The CIE's published colorimetric data at 5 nm (the 1931 2-degree observer, illuminant D65),
//! illuminant A from its defining formula, and Planck's law for blackbody lights.
//!
//! The tables are copied from the CIE's publications (freely available from the CIE), rows 360 to
//! 830 nm at 5 nm; `colorimetry` would supply them but pulls in nalgebra and geo, and no lighter
//! crate ships them.

// The tables are printed as the CIE prints them, digit for digit.
#![allow(clippy::unreadable_literal)]

#[cfg(test)]
use super::wavelength;
use super::{SAMPLES, Spectrum, SpectrumError, check_positive};

/// The CIE 1931 2-degree colour-matching functions `(x(lambda), y(lambda), z(lambda))` at 5 nm from
/// 360 to 830 nm (row `i` is `360 + 5 i` nm).
///
/// Source: CIE 015:2018 *Colorimetry*, table 1 (the CIE 1931 standard colorimetric observer, as in
/// ISO/CIE 11664-1), the 5 nm rows of the 1 nm table, as the CIE publishes it and CVRL's
/// `ciexyz31_5.csv` distributes it.
pub(super) const CMF_1931: [[f64; 3]; SAMPLES] = [
    [0.0001299, 0.000003917, 0.0006061], // 360
    [0.0002321, 0.000006965, 0.001086],  // 365
    [0.0004149, 0.00001239, 0.001946],   // 370
    [0.0007416, 0.00002202, 0.003486],   // 375
    [0.001368, 0.000039, 0.006450001],   // 380
    [0.002236, 0.000064, 0.01054999],    // 385
    [0.004243, 0.00012, 0.02005001],     // 390
    [0.00765, 0.000217, 0.03621],        // 395
    [0.01431, 0.000396, 0.06785001],     // 400
    [0.02319, 0.00064, 0.1102],          // 405
    [0.04351, 0.00121, 0.2074],          // 410
    [0.07763, 0.00218, 0.3713],          // 415
    [0.13438, 0.004, 0.6456],            // 420
    [0.21477, 0.0073, 1.0390501],        // 425
    [0.2839, 0.0116, 1.3856],            // 430
    [0.3285, 0.01684, 1.62296],          // 435
    [0.34828, 0.023, 1.74706],           // 440
    [0.34806, 0.0298, 1.7826],           // 445
    [0.3362, 0.038, 1.77211],            // 450
    [0.3187, 0.048, 1.7441],             // 455
    [0.2908, 0.06, 1.6692],              // 460
    [0.2511, 0.0739, 1.5281],            // 465
    [0.19536, 0.09098, 1.28764],         // 470
    [0.1421, 0.1126, 1.0419],            // 475
    [0.09564, 0.13902, 0.8129501],       // 480
    [0.05795001, 0.1693, 0.6162],        // 485
    [0.03201, 0.20802, 0.46518],         // 490
    [0.0147, 0.2586, 0.3533],            // 495
    [0.0049, 0.323, 0.272],              // 500
    [0.0024, 0.4073, 0.2123],            // 505
    [0.0093, 0.503, 0.1582],             // 510
    [0.0291, 0.6082, 0.1117],            // 515
    [0.06327, 0.71, 0.07824999],         // 520
    [0.1096, 0.7932, 0.05725001],        // 525
    [0.1655, 0.862, 0.04216],            // 530
    [0.2257499, 0.9148501, 0.02984],     // 535
    [0.2904, 0.954, 0.0203],             // 540
    [0.3597, 0.9803, 0.0134],            // 545
    [0.4334499, 0.9949501, 0.008749999], // 550
    [0.5120501, 1.0, 0.005749999],       // 555
    [0.5945, 0.995, 0.0039],             // 560
    [0.6784, 0.9786, 0.002749999],       // 565
    [0.7621, 0.952, 0.0021],             // 570
    [0.8425, 0.9154, 0.0018],            // 575
    [0.9163, 0.87, 0.001650001],         // 580
    [0.9786, 0.8163, 0.0014],            // 585
    [1.0263, 0.757, 0.0011],             // 590
    [1.0567, 0.6949, 0.001],             // 595
    [1.0622, 0.631, 0.0008],             // 600
    [1.0456, 0.5668, 0.0006],            // 605
    [1.0026, 0.503, 0.00034],            // 610
    [0.9384, 0.4412, 0.00024],           // 615
    [0.8544499, 0.381, 0.00019],         // 620
    [0.7514, 0.321, 0.0001],             // 625
    [0.6424, 0.265, 0.00005],            // 630
    [0.5419, 0.217, 0.00003],            // 635
    [0.4479, 0.175, 0.00002],            // 640
    [0.3608, 0.1382, 0.00001],           // 645
    [0.2835, 0.107, 0.0],                // 650
    [0.2187, 0.0816, 0.0],               // 655
    [0.1649, 0.061, 0.0],                // 660
    [0.1212, 0.04458, 0.0],              // 665
    [0.0874, 0.032, 0.0],                // 670
    [0.0636, 0.0232, 0.0],               // 675
    [0.04677, 0.017, 0.0],               // 680
    [0.0329, 0.01192, 0.0],              // 685
    [0.0227, 0.00821, 0.0],              // 690
    [0.01584, 0.005723, 0.0],            // 695
    [0.01135916, 0.004102, 0.0],         // 700
    [0.008110916, 0.002929, 0.0],        // 705
    [0.005790346, 0.002091, 0.0],        // 710
    [0.004109457, 0.001484, 0.0],        // 715
    [0.002899327, 0.001047, 0.0],        // 720
    [0.00204919, 0.00074, 0.0],          // 725
    [0.001439971, 0.00052, 0.0],         // 730
    [0.0009999493, 0.0003611, 0.0],      // 735
    [0.0006900786, 0.0002492, 0.0],      // 740
    [0.0004760213, 0.0001719, 0.0],      // 745
    [0.0003323011, 0.00012, 0.0],        // 750
    [0.0002348261, 0.0000848, 0.0],      // 755
    [0.0001661505, 0.00006, 0.0],        // 760
    [0.000117413, 0.0000424, 0.0],       // 765
    [0.0000830753, 0.00003, 0.0],        // 770
    [0.0000587065, 0.0000212, 0.0],      // 775
    [0.0000415099, 0.00001499, 0.0],     // 780
    [0.0000293533, 0.0000106, 0.0],      // 785
    [0.0000206738, 0.0000074657, 0.0],   // 790
    [0.0000145598, 0.0000052578, 0.0],   // 795
    [0.000010254, 0.0000037029, 0.0],    // 800
    [0.0000072215, 0.0000026078, 0.0],   // 805
    [0.0000050859, 0.0000018366, 0.0],   // 810
    [0.0000035817, 0.0000012934, 0.0],   // 815
    [0.0000025225, 0.0000009109, 0.0],   // 820
    [0.0000017765, 0.0000006415, 0.0],   // 825
    [0.0000012511, 0.0000004518, 0.0],   // 830
];

/// The relative spectral power distribution of CIE standard illuminant D65 at 5 nm from 360 to
/// 830 nm (100 at 560 nm).
///
/// Source: CIE S 014-2/E:2006 (ISO 11664-2) *CIE standard illuminants for colorimetry*, table 1,
/// the 5 nm rows from 360 nm.
pub(super) const D65: [f64; SAMPLES] = [
    46.6383, 49.3637, 52.0891, 51.0323, 49.9755, 52.3118, 54.6482, 68.7015, 82.7549, 87.1204,
    91.486, 92.4589, 93.4318, 90.057, 86.6823, 95.7736, 104.865, 110.936, 117.008, 117.41, 117.812,
    116.336, 114.861, 115.392, 115.923, 112.367, 108.811, 109.082, 109.354, 108.578, 107.802,
    106.296, 104.79, 106.239, 107.689, 106.047, 104.405, 104.225, 104.046, 102.023, 100.0, 98.1671,
    96.3342, 96.0611, 95.788, 92.2368, 88.6856, 89.3459, 90.0062, 89.8026, 89.5991, 88.6489,
    87.6987, 85.4936, 83.2886, 83.4939, 83.6992, 81.863, 80.0268, 80.1207, 80.2146, 81.2462,
    82.2778, 80.281, 78.2842, 74.0027, 69.7213, 70.6652, 71.6091, 72.979, 74.349, 67.9765, 61.604,
    65.7448, 69.8856, 72.4863, 75.087, 69.3398, 63.5927, 55.0054, 46.4182, 56.6118, 66.8054,
    65.0941, 63.3828, 63.8434, 64.304, 61.8779, 59.4519, 55.7054, 51.959, 54.6998, 57.4406,
    58.8765, 60.3125,
];

/// The second radiation constant used in the definition of illuminant A, `c2 = 1.435e-2 m K`
/// (CIE S 014-2; the current value is `1.438777e-2`, but A is defined with this one).
const C2_ILLUMINANT_A: f64 = 1.435e-2;

/// Planck's constant `h`, in J s (SI 2019, exact).
const PLANCK: f64 = 6.626_070_15e-34;
/// The speed of light in vacuum `c`, in m/s (exact).
const LIGHT_SPEED: f64 = 299_792_458.0;
/// Boltzmann's constant `k`, in J/K (SI 2019, exact).
const BOLTZMANN: f64 = 1.380_649e-23;

/// The colour-matching functions `(x, y, z)` at sample `i` (`360 + 5 i` nm).
#[must_use]
pub fn cmf(i: usize) -> [f64; 3] {
    CMF_1931[i]
}

/// CIE standard illuminant D65, relative (100 at 560 nm).
#[must_use]
pub fn d65() -> Spectrum {
    Spectrum::from_samples(D65)
}

/// CIE standard illuminant A (a tungsten filament lamp at 2856 K), relative, from its defining
/// formula (CIE S 014-2, eq. 1):
///
/// `S_A(lambda) = 100 (560 / lambda)^5 (exp(c2 / (2848 * 560e-9)) - 1) / (exp(c2 / (2848 lambda)) - 1)`
///
/// with `lambda` in metres and `c2 = 1.435e-2 m K`.
#[must_use]
pub fn illuminant_a() -> Spectrum {
    let t = 2848.0;
    let at_560 = (C2_ILLUMINANT_A / (t * 560e-9)).exp_m1();
    Spectrum::from_fn(|lambda| {
        100.0 * (560.0 / lambda).powi(5) * at_560 / (C2_ILLUMINANT_A / (t * lambda * 1e-9)).exp_m1()
    })
}

/// Planck's law, the spectral radiance of a blackbody at temperature `t` (kelvin) and wavelength
/// `lambda_nm` (nanometres), in W sr^-1 m^-3:
///
/// `B(lambda, T) = 2 h c^2 / lambda^5 / (exp(h c / (lambda k T)) - 1)`.
#[must_use]
pub fn planck(lambda_nm: f64, t: f64) -> f64 {
    let lambda = lambda_nm * 1e-9;
    2.0 * PLANCK * LIGHT_SPEED * LIGHT_SPEED
        / lambda.powi(5)
        / (PLANCK * LIGHT_SPEED / (lambda * BOLTZMANN * t)).exp_m1()
}

/// A blackbody light at temperature `t` (kelvin): [`planck`] at each wavelength, relative, 100 at
/// 560 nm (as the CIE normalises illuminant A).
pub fn blackbody(t: f64) -> Result<Spectrum, SpectrumError> {
    check_positive("blackbody", t)?;
    let at_560 = planck(560.0, t);
    if !(at_560 > 0.0 && at_560.is_finite()) {
        // So cold that the radiance at 560 nm underflows: no visible light to normalise by.
        return Err(SpectrumError::NotPositive {
            field: "blackbody radiance at 560 nm".to_owned(),
            value: at_560,
        });
    }
    let s = Spectrum::from_fn(|lambda| 100.0 * planck(lambda, t) / at_560);
    if s.samples().iter().all(|v| v.is_finite()) {
        Ok(s)
    } else {
        Err(SpectrumError::NotFinite {
            field: "blackbody".to_owned(),
            value: t,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The index of the sample at `lambda` nm.
    fn index_of(lambda: f64) -> usize {
        (0..SAMPLES)
            .find(|&i| wavelength(i) == lambda)
            .expect("a sampled wavelength")
    }

    #[test]
    fn the_tables_have_the_cie_values_at_their_landmarks() {
        // CIE 015:2018 table 1: y(555) = 1 exactly; x(600) = 1.0622; z(445) = 1.7826.
        assert_eq!(cmf(index_of(555.0))[1], 1.0);
        assert_eq!(cmf(index_of(600.0))[0], 1.0622);
        assert_eq!(cmf(index_of(445.0))[2], 1.7826);
        // CIE S 014-2: D65 is 100 at 560 nm, 117.812 at 460 nm, 49.9755 at 380 nm.
        let d65 = d65();
        assert_eq!(d65.samples()[index_of(560.0)], 100.0);
        assert_eq!(d65.samples()[index_of(460.0)], 117.812);
        assert_eq!(d65.samples()[index_of(380.0)], 49.9755);
    }

    #[test]
    fn the_y_function_sums_to_the_published_total() {
        // The 5 nm sum of y-bar times 5 nm is 106.857 (CIE 015: the observer's luminous area,
        // 106.86 to the 1 nm table's 106.857).
        let sum: f64 = (0..SAMPLES).map(|i| cmf(i)[1]).sum::<f64>() * 5.0;
        assert!((sum - 106.857).abs() < 0.01, "{sum}");
    }

    #[test]
    fn illuminant_a_matches_the_cie_table() {
        // CIE S 014-2 table 1 (illuminant A): 9.7951 at 380, 59.8611 at 500, 129.043 at 600,
        // 241.675 at 780 nm; 100 at 560 nm by definition.
        let a = illuminant_a();
        for (lambda, published) in [
            (380.0, 9.7951),
            (500.0, 59.8611),
            (560.0, 100.0),
            (600.0, 129.043),
            (780.0, 241.675),
        ] {
            let v = a.samples()[index_of(lambda)];
            assert!(
                (v - published).abs() < 1e-3,
                "A({lambda}) = {v}, CIE {published}"
            );
        }
    }

    #[test]
    fn planck_peaks_at_wiens_wavelength() {
        // Wien's displacement law: lambda_max = b / T, b = 2.897771955e-3 m K. At 5000 K, 579.55 nm.
        let t = 5000.0;
        let peak = 2.897_771_955e-3 / t * 1e9;
        let at = |lambda: f64| planck(lambda, t);
        assert!(at(peak) > at(peak - 0.5) && at(peak) > at(peak + 0.5));
        // The spectral radiance of the Sun's 5778 K blackbody at 500 nm: 2.6376e13 W sr^-1 m^-3.
        assert!((planck(500.0, 5778.0) / 2.6376e13 - 1.0).abs() < 1e-4);
    }

    #[test]
    fn a_blackbody_at_2848_k_is_illuminant_a_up_to_its_older_c2() {
        // A is Planck's law at 2848 K with c2 = 1.435e-2 instead of 1.438777e-2; the two differ by
        // under 2 % across the visible range, and agree at 560 nm where both are 100.
        let a = illuminant_a();
        let b = blackbody(2848.0).unwrap();
        assert!((b.samples()[index_of(560.0)] - 100.0).abs() < 1e-9);
        for i in 0..SAMPLES {
            let ratio = b.samples()[i] / a.samples()[i];
            assert!((ratio - 1.0).abs() < 0.02, "{} nm: {ratio}", wavelength(i));
        }
    }

    #[test]
    fn blackbodies_reject_bad_temperatures() {
        assert!(blackbody(0.0).is_err());
        assert!(blackbody(-10.0).is_err());
        assert!(blackbody(f64::NAN).is_err());
        assert!(blackbody(1.0).is_err());
        assert!(blackbody(1e9).is_ok());
    }
}
