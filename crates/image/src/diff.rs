//! Image differences for tests and for comparing renders.

use crate::{Image, ImageError};

/// Two coverages differ when `|A_a - A_b|` exceeds this (a 1/1000 of a pixel).
pub const COVERAGE_TOLERANCE: f32 = 1e-3;

/// Differences of two images of the same size (RGB channels; coverage compared separately).
///
/// With `e_i = |a_i - b_i|` over all `n = 3 * pixels` RGB samples:
/// - `max_abs = max e_i`, `mean_abs = sum e_i / n`;
/// - `p99_abs`: the 99th percentile by nearest rank, the `ceil(0.99 n)`-th smallest `e_i`;
/// - `rmse = sqrt(sum e_i^2 / n)`; `psnr = 10 log10(peak^2 / rmse^2)` dB with peak 1.0
///   (linear white), `+inf` when the images are identical;
/// - `coverage_mismatch`: the number of pixels whose alphas differ by more than
///   [`COVERAGE_TOLERANCE`] (or where one alpha is NaN).
///
/// Equal samples (including equal infinities) count 0; a sample pair involving NaN, or opposite
/// infinities, counts as an infinite error. An empty image gives zeros and `psnr = inf`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageDiff {
    /// Largest absolute error.
    pub max_abs: f32,
    /// Mean absolute error.
    pub mean_abs: f32,
    /// 99th-percentile absolute error (nearest rank).
    pub p99_abs: f32,
    /// Root mean square error.
    pub rmse: f32,
    /// Peak signal-to-noise ratio in dB for peak 1.0; infinite when identical.
    pub psnr: f32,
    /// Pixels whose coverage differs by more than [`COVERAGE_TOLERANCE`].
    pub coverage_mismatch: usize,
    /// Number of pixels compared.
    pub pixels: usize,
}

/// Compares `a` and `b` channel by channel; see [`ImageDiff`] for the definitions. Sizes must match.
pub fn diff(a: &Image, b: &Image) -> Result<ImageDiff, ImageError> {
    if (a.width(), a.height()) != (b.width(), b.height()) {
        return Err(ImageError::SizeMismatch {
            a_width: a.width(),
            a_height: a.height(),
            b_width: b.width(),
            b_height: b.height(),
        });
    }
    let pixels = a.pixels().len();
    let mut errors = Vec::with_capacity(pixels * 3);
    let mut coverage_mismatch = 0;
    let (mut sum, mut sum_sq) = (0.0f64, 0.0f64);
    for (pa, pb) in a.pixels().iter().zip(b.pixels()) {
        for c in 0..3 {
            let e = abs_error(pa[c], pb[c]);
            sum += f64::from(e);
            sum_sq += f64::from(e) * f64::from(e);
            errors.push(e);
        }
        let da = (pa[3] - pb[3]).abs();
        if da.is_nan() || da > COVERAGE_TOLERANCE {
            coverage_mismatch += 1;
        }
    }
    let n = errors.len();
    if n == 0 {
        return Ok(ImageDiff {
            max_abs: 0.0,
            mean_abs: 0.0,
            p99_abs: 0.0,
            rmse: 0.0,
            psnr: f32::INFINITY,
            coverage_mismatch,
            pixels,
        });
    }
    let max_abs = errors.iter().copied().fold(0.0f32, f32::max);
    let rank = (0.99 * n as f64).ceil() as usize; // 1-based, in 1..=n
    let (_, &mut p99_abs, _) = errors.select_nth_unstable_by(rank - 1, f32::total_cmp);
    let mse = sum_sq / n as f64;
    let psnr = if mse == 0.0 {
        f64::INFINITY
    } else {
        -10.0 * mse.log10()
    };
    Ok(ImageDiff {
        max_abs,
        mean_abs: (sum / n as f64) as f32,
        p99_abs,
        rmse: mse.sqrt() as f32,
        psnr: psnr as f32,
        coverage_mismatch,
        pixels,
    })
}

/// `|x - y|`, 0 for equal values (also equal infinities), +inf when the difference is NaN.
#[inline]
fn abs_error(x: f32, y: f32) -> f32 {
    if x == y {
        return 0.0;
    }
    let e = (x - y).abs();
    if e.is_nan() { f32::INFINITY } else { e }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_images() {
        let a = Image::filled(4, 3, [0.2, 0.5, 3.0, 1.0]);
        let d = diff(&a, &a.clone()).unwrap();
        assert_eq!(d.max_abs, 0.0);
        assert_eq!(d.mean_abs, 0.0);
        assert_eq!(d.p99_abs, 0.0);
        assert_eq!(d.rmse, 0.0);
        assert_eq!(d.psnr, f32::INFINITY);
        assert_eq!(d.coverage_mismatch, 0);
        assert_eq!(d.pixels, 12);
    }

    #[test]
    fn hand_computed_two_pixels() {
        // Errors: pixel 0 -> (0.5, 0, 0), pixel 1 -> (0, 0.25, 0.25); n = 6.
        let a = Image::from_pixels(2, 1, vec![[1.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 0.0]]).unwrap();
        let b =
            Image::from_pixels(2, 1, vec![[0.5, 0.0, 0.0, 1.0], [0.0, 0.25, 0.25, 0.5]]).unwrap();
        let d = diff(&a, &b).unwrap();
        assert_eq!(d.max_abs, 0.5);
        // mean = 1 / 6
        assert!((d.mean_abs - 1.0 / 6.0).abs() < 1e-7);
        // nearest rank ceil(0.99 * 6) = 6 -> the largest
        assert_eq!(d.p99_abs, 0.5);
        // mse = (0.25 + 0.0625 + 0.0625) / 6 = 0.0625, rmse = 0.25, psnr = 20 log10(4) = 12.0412
        assert!((d.rmse - 0.25).abs() < 1e-7);
        assert!((d.psnr - 12.041_2).abs() < 1e-3);
        assert_eq!(d.coverage_mismatch, 1);
        assert_eq!(d.pixels, 2);
    }

    #[test]
    fn p99_ignores_the_top_one_percent() {
        // 100 pixels * 3 channels = 300 errors; 3 outliers of 1.0, the rest 0.01 apart.
        let a = Image::new(10, 10);
        let mut b = Image::new(10, 10);
        for (i, p) in b.pixels_mut().iter_mut().enumerate() {
            let v = if i == 0 { 1.0 } else { 0.01 };
            *p = [v, v, v, 0.0005];
        }
        let d = diff(&a, &b).unwrap();
        // rank ceil(297) = 297: the 297th smallest of 297 x 0.01 and 3 x 1.0 is 0.01.
        assert_eq!(d.p99_abs, 0.01);
        assert_eq!(d.max_abs, 1.0);
        // Alpha differs by 5e-4 < 1e-3: no coverage mismatch.
        assert_eq!(d.coverage_mismatch, 0);
        assert!((d.mean_abs - (3.0 + 297.0 * 0.01) / 300.0).abs() < 1e-6);
    }

    #[test]
    fn non_finite_values() {
        let a = Image::from_pixels(
            2,
            1,
            vec![
                [f32::INFINITY, 0.0, 0.0, 1.0],
                [f32::NAN, 0.0, 0.0, f32::NAN],
            ],
        )
        .unwrap();
        let d = diff(&a, &a.clone()).unwrap();
        // Equal infinities match, NaN never equals itself.
        assert_eq!(d.max_abs, f32::INFINITY);
        assert_eq!(d.coverage_mismatch, 1);
        let b = Image::from_pixels(2, 1, vec![[f32::INFINITY, 0.0, 0.0, 1.0], [0.0; 4]]).unwrap();
        let c = Image::from_pixels(2, 1, vec![[f32::INFINITY, 0.0, 0.0, 1.0], [0.0; 4]]).unwrap();
        assert_eq!(diff(&b, &c).unwrap().psnr, f32::INFINITY);
    }

    #[test]
    fn size_mismatch_is_an_error() {
        let err = diff(&Image::new(2, 3), &Image::new(3, 2)).unwrap_err();
        assert!(matches!(
            err,
            ImageError::SizeMismatch {
                a_width: 2,
                a_height: 3,
                b_width: 3,
                b_height: 2
            }
        ));
    }

    #[test]
    fn empty_images() {
        let d = diff(&Image::new(0, 5), &Image::new(0, 5)).unwrap();
        assert_eq!(d.pixels, 0);
        assert_eq!(d.psnr, f32::INFINITY);
    }
}
