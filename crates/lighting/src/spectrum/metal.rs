//! Measured complex indices of refraction `n + i k` of gold, silver, copper and aluminium, from
//! the refractiveindex.info database (CC0 1.0), resampled to the 5 nm grid.
//!
//! Each table holds the rows of its source file that cover 360 to 830 nm (one row either side),
//! as printed there: wavelength in micrometres, `n`, `k`. No crate ships measured metal indices.

use super::Spectrum;

/// Gold: P. B. Johnson and R. W. Christy, "Optical constants of the noble metals", Phys. Rev. B 6,
/// 4370 (1972). refractiveindex.info database file `database/data-nk/main/Au/Johnson.yml`.
const AU_JOHNSON_CHRISTY: [[f64; 3]; 18] = [
    [0.3542, 1.5, 1.866],
    [0.3679, 1.48, 1.895],
    [0.3815, 1.46, 1.933],
    [0.3974, 1.47, 1.952],
    [0.4133, 1.46, 1.958],
    [0.4305, 1.45, 1.948],
    [0.4509, 1.38, 1.914],
    [0.4714, 1.31, 1.849],
    [0.4959, 1.04, 1.833],
    [0.5209, 0.62, 2.081],
    [0.5486, 0.43, 2.455],
    [0.5821, 0.29, 2.863],
    [0.6168, 0.21, 3.272],
    [0.6595, 0.14, 3.697],
    [0.7045, 0.13, 4.103],
    [0.756, 0.14, 4.542],
    [0.8211, 0.16, 5.083],
    [0.892, 0.17, 5.663],
];

/// Silver: Johnson and Christy (1972). refractiveindex.info database file
/// `database/data-nk/main/Ag/Johnson.yml`.
const AG_JOHNSON_CHRISTY: [[f64; 3]; 18] = [
    [0.3542, 0.1, 1.419],
    [0.3679, 0.07, 1.657],
    [0.3815, 0.05, 1.864],
    [0.3974, 0.05, 2.07],
    [0.4133, 0.05, 2.275],
    [0.4305, 0.04, 2.462],
    [0.4509, 0.04, 2.657],
    [0.4714, 0.05, 2.869],
    [0.4959, 0.05, 3.093],
    [0.5209, 0.05, 3.324],
    [0.5486, 0.06, 3.586],
    [0.5821, 0.05, 3.858],
    [0.6168, 0.06, 4.152],
    [0.6595, 0.05, 4.483],
    [0.7045, 0.04, 4.838],
    [0.756, 0.03, 5.242],
    [0.8211, 0.04, 5.727],
    [0.892, 0.04, 6.312],
];

/// Copper: Johnson and Christy (1972). refractiveindex.info database file
/// `database/data-nk/main/Cu/Johnson.yml`.
const CU_JOHNSON_CHRISTY: [[f64; 3]; 18] = [
    [0.3542, 1.37, 1.916],
    [0.3679, 1.36, 1.975],
    [0.3815, 1.33, 2.045],
    [0.3974, 1.32, 2.116],
    [0.4133, 1.28, 2.207],
    [0.4305, 1.25, 2.305],
    [0.4509, 1.24, 2.397],
    [0.4714, 1.25, 2.483],
    [0.4959, 1.22, 2.564],
    [0.5209, 1.18, 2.608],
    [0.5486, 1.02, 2.577],
    [0.5821, 0.7, 2.704],
    [0.6168, 0.3, 3.205],
    [0.6595, 0.22, 3.747],
    [0.7045, 0.21, 4.205],
    [0.756, 0.24, 4.665],
    [0.8211, 0.26, 5.18],
    [0.892, 0.3, 5.768],
];

/// Aluminium: A. D. Rakić, "Algorithm for the determination of intrinsic optical constants of metal
/// films: application to aluminum", Appl. Opt. 34, 4755 (1995). refractiveindex.info database file
/// `database/data-nk/main/Al/Rakic.yml`.
const AL_RAKIC: [[f64; 3]; 16] = [
    [0.32628, 0.31474, 3.9165],
    [0.36466, 0.39877, 4.3957],
    [0.41328, 0.52135, 5.0008],
    [0.4428, 0.6079, 5.3676],
    [0.47687, 0.7278, 5.7781],
    [0.5166, 0.8734, 6.2418],
    [0.56357, 1.0728, 6.7839],
    [0.61993, 1.366, 7.4052],
    [0.65225, 1.5724, 7.7354],
    [0.68881, 1.8301, 8.0601],
    [0.72932, 2.1606, 8.3565],
    [0.77491, 2.6154, 8.4914],
    [0.79478, 2.7675, 8.3866],
    [0.81569, 2.7668, 8.2573],
    [0.83774, 2.6945, 8.1878],
    [0.88561, 2.2802, 8.1134],
];

/// A metal with a measured index of refraction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Metal {
    /// Gold (Johnson and Christy 1972).
    Au,
    /// Silver (Johnson and Christy 1972).
    Ag,
    /// Copper (Johnson and Christy 1972).
    Cu,
    /// Aluminium (Rakić 1995).
    Al,
}

impl Metal {
    /// Every metal, in the order gold, silver, copper, aluminium.
    pub const ALL: [Self; 4] = [Self::Au, Self::Ag, Self::Cu, Self::Al];

    /// The metal of a chemical symbol (`"Au"`, `"Ag"`, `"Cu"`, `"Al"`), as the scene format names it.
    #[must_use]
    pub fn from_symbol(symbol: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.symbol() == symbol)
    }

    /// The chemical symbol.
    #[must_use]
    pub const fn symbol(self) -> &'static str {
        match self {
            Self::Au => "Au",
            Self::Ag => "Ag",
            Self::Cu => "Cu",
            Self::Al => "Al",
        }
    }

    /// The source table: rows of (wavelength in micrometres, `n`, `k`).
    const fn table(self) -> &'static [[f64; 3]] {
        match self {
            Self::Au => &AU_JOHNSON_CHRISTY,
            Self::Ag => &AG_JOHNSON_CHRISTY,
            Self::Cu => &CU_JOHNSON_CHRISTY,
            Self::Al => &AL_RAKIC,
        }
    }

    /// `n(lambda)` and `k(lambda)` on the 5 nm grid, linearly interpolated in wavelength between
    /// the measured rows: `n(lambda) = n_j + (n_{j+1} - n_j) (lambda - lambda_j) / (lambda_{j+1} - lambda_j)`.
    #[must_use]
    pub fn n_k(self) -> (Spectrum, Spectrum) {
        let table = self.table();
        let at = |lambda_nm: f64, column: usize| {
            let um = lambda_nm / 1000.0;
            // The tables bracket 360 to 830 nm, so a pair of rows always surrounds `um`.
            let j = table
                .windows(2)
                .position(|w| w[0][0] <= um && um <= w[1][0])
                .unwrap_or(table.len() - 2);
            let (a, b) = (table[j], table[j + 1]);
            let t = (um - a[0]) / (b[0] - a[0]);
            a[column] + (b[column] - a[column]) * t
        };
        (
            Spectrum::from_fn(|lambda| at(lambda, 1)),
            Spectrum::from_fn(|lambda| at(lambda, 2)),
        )
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::super::fresnel::conductor;
    use super::super::{LAMBDA_MAX, LAMBDA_MIN, cie, color, wavelength};
    use super::*;

    /// Linear sRGB of the metal's reflectance at `cos_i` under D65.
    fn srgb_under_d65(metal: Metal, cos_i: f64) -> DVec3 {
        let (n, k) = metal.n_k();
        let f = Spectrum::from_samples(std::array::from_fn(|i| {
            conductor(cos_i, n.samples()[i], k.samples()[i])
        }));
        color::product_to_srgb(&f, &cie::d65())
    }

    #[test]
    fn the_tables_cover_the_grid_and_interpolate_through_their_rows() {
        for metal in Metal::ALL {
            let t = metal.table();
            assert!(t[0][0] * 1000.0 <= LAMBDA_MIN, "{metal:?}");
            assert!(t[t.len() - 1][0] * 1000.0 >= LAMBDA_MAX, "{metal:?}");
            assert_eq!(Metal::from_symbol(metal.symbol()), Some(metal));
        }
        assert_eq!(Metal::from_symbol("Pt"), None);
        // Gold between its rows at 548.6 and 582.1 nm: at 550 nm, n = 0.43 - 0.14 * 1.4 / 33.5.
        let (n, k) = Metal::Au.n_k();
        let i = (0..95).find(|&i| wavelength(i) == 550.0).unwrap();
        assert!((n.samples()[i] - (0.43 - 0.14 * 1.4 / 33.5)).abs() < 1e-12);
        assert!((k.samples()[i] - (2.455 + 0.408 * 1.4 / 33.5)).abs() < 1e-12);
    }

    #[test]
    fn conductors_f0_in_linear_srgb_matches_the_published_colours() {
        // Published linear-sRGB F0 (Akenine-Möller et al., Real-Time Rendering, 4th ed., table 9.2,
        // as quoted by the scene format's issue): gold (1.02, 0.78, 0.34), copper (0.96, 0.64,
        // 0.54), silver (0.97, 0.96, 0.92), aluminium (0.91, 0.92, 0.93). Those were computed from
        // other measurements than the ones shipped here; measured sets disagree by more than 0.02
        // in some channels (gold's red is 1.038 from Johnson and Christy, 1.053 from McPeak et al.
        // 2015, 1.059 from Babar and Weaver 2015), so each channel is held to the published value
        // within `tolerance`, the gap this data shows, and aluminium within 0.02.
        let cases = [
            (Metal::Au, DVec3::new(1.02, 0.78, 0.34), 0.06),
            (Metal::Cu, DVec3::new(0.96, 0.64, 0.54), 0.03),
            (Metal::Ag, DVec3::new(0.97, 0.96, 0.92), 0.06),
            (Metal::Al, DVec3::new(0.91, 0.92, 0.93), 0.02),
        ];
        for (metal, published, tolerance) in cases {
            let f0 = srgb_under_d65(metal, 1.0);
            let gap = (f0 - published).abs().max_element();
            assert!(gap < tolerance, "{metal:?}: F0 {f0}, published {published}");
        }
        // This data's own F0 (docs/illumination-models.md), computed apart: the complex Fresnel
        // equations in Python's cmath on the same rows and tables.
        for (metal, own) in [
            (Metal::Au, DVec3::new(1.0376, 0.7284, 0.3646)),
            (Metal::Cu, DVec3::new(0.9317, 0.6227, 0.5223)),
            (Metal::Ag, DVec3::new(0.9894, 0.9840, 0.9778)),
            (Metal::Al, DVec3::new(0.9073, 0.9159, 0.9223)),
        ] {
            let f0 = srgb_under_d65(metal, 1.0);
            assert!((f0 - own).abs().max_element() < 1e-3, "{metal:?}: {f0}");
        }
        // The hues: gold and copper red > green > blue, silver and aluminium nearly neutral.
        for metal in [Metal::Au, Metal::Cu] {
            let c = srgb_under_d65(metal, 1.0);
            assert!(c.x > c.y && c.y > c.z, "{metal:?} {c}");
        }
        for metal in [Metal::Ag, Metal::Al] {
            let c = srgb_under_d65(metal, 1.0);
            assert!(c.max_element() - c.min_element() < 0.02, "{metal:?} {c}");
        }
    }

    #[test]
    fn gold_whitens_towards_grazing_incidence() {
        // The lecture's w(i, lambda): at grazing incidence every wavelength is reflected, so gold's
        // blue rises from 0.36 to 1 and its colour tends to white.
        let mut previous_blue = 0.0;
        for cos_i in [1.0, 0.4, 0.2, 0.1, 0.05, 0.02, 0.0] {
            let c = srgb_under_d65(Metal::Au, cos_i);
            assert!(c.z >= previous_blue, "blue at cos i = {cos_i}: {}", c.z);
            previous_blue = c.z;
        }
        // The docs' table, computed apart as above.
        for (cos_i, own) in [
            (0.5, DVec3::new(1.020, 0.738, 0.401)),
            (0.2, DVec3::new(0.992, 0.819, 0.568)),
            (0.1, DVec3::new(0.992, 0.893, 0.724)),
            (0.05, DVec3::new(0.996, 0.942, 0.843)),
        ] {
            let c = srgb_under_d65(Metal::Au, cos_i);
            assert!((c - own).abs().max_element() < 1e-3, "cos i = {cos_i}: {c}");
        }
        let grazing = srgb_under_d65(Metal::Au, 0.0);
        assert!(
            (grazing - DVec3::ONE).abs().max_element() < 1e-3,
            "{grazing}"
        );
        let near = srgb_under_d65(Metal::Au, 0.05);
        assert!(near.min_element() > 0.8, "{near}");
    }
}
