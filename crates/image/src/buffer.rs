//! The linear float RGBA image.

use crate::ImageError;

/// Linear float RGBA image, row-major, row 0 = top row; A = coverage in [0, 1].
///
/// RGB are linear radiometric values (not clamped, may exceed 1); the colour of a partly covered
/// pixel is already resolved against the background (it is *not* premultiplied by A), so A is
/// written as is and never applied to the colour.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    width: u32,
    height: u32,
    pixels: Vec<[f32; 4]>,
}

impl Image {
    /// A `width` x `height` image with every pixel `[0, 0, 0, 0]`.
    #[must_use]
    pub fn new(width: u32, height: u32) -> Self {
        Self::filled(width, height, [0.0; 4])
    }

    /// A `width` x `height` image with every pixel `rgba`.
    #[must_use]
    pub fn filled(width: u32, height: u32, rgba: [f32; 4]) -> Self {
        Self {
            width,
            height,
            pixels: vec![rgba; pixel_count(width, height)],
        }
    }

    /// An image from row-major pixels (row 0 on top); errors unless `pixels.len() == width * height`.
    pub fn from_pixels(width: u32, height: u32, pixels: Vec<[f32; 4]>) -> Result<Self, ImageError> {
        let expected = pixel_count(width, height);
        if pixels.len() != expected {
            return Err(ImageError::PixelCount {
                width,
                height,
                expected,
                actual: pixels.len(),
            });
        }
        Ok(Self {
            width,
            height,
            pixels,
        })
    }

    /// Width in pixels.
    #[inline]
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    #[inline]
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// All pixels, row-major, row 0 on top: pixel `(x, y)` is at `y * width + x`.
    #[inline]
    #[must_use]
    pub fn pixels(&self) -> &[[f32; 4]] {
        &self.pixels
    }

    /// All pixels, mutable, in the order of [`Image::pixels`].
    #[inline]
    #[must_use]
    pub fn pixels_mut(&mut self) -> &mut [[f32; 4]] {
        &mut self.pixels
    }

    /// The pixels as one flat slice of `f32`, `[r, g, b, a, r, g, b, a, ...]`.
    #[inline]
    #[must_use]
    pub fn as_flat(&self) -> &[f32] {
        self.pixels.as_flattened()
    }

    /// Consumes the image and returns its pixels.
    #[inline]
    #[must_use]
    pub fn into_pixels(self) -> Vec<[f32; 4]> {
        self.pixels
    }

    /// The pixel at column `x`, row `y` (row 0 on top).
    ///
    /// # Panics
    /// If `x >= width` or `y >= height`.
    #[inline]
    #[must_use]
    pub fn get(&self, x: u32, y: u32) -> [f32; 4] {
        self.pixels[self.index(x, y)]
    }

    /// Sets the pixel at column `x`, row `y` (row 0 on top).
    ///
    /// # Panics
    /// If `x >= width` or `y >= height`.
    #[inline]
    pub fn set(&mut self, x: u32, y: u32, rgba: [f32; 4]) {
        let i = self.index(x, y);
        self.pixels[i] = rgba;
    }

    #[inline]
    fn index(&self, x: u32, y: u32) -> usize {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) outside a {}x{} image",
            self.width,
            self.height
        );
        y as usize * self.width as usize + x as usize
    }
}

/// `width * height` as `usize` (cannot overflow on 64-bit targets).
#[inline]
pub(crate) fn pixel_count(width: u32, height: u32) -> usize {
    width as usize * height as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn get_set_are_row_major_with_row_zero_on_top() {
        let mut image = Image::new(3, 2);
        image.set(2, 1, [1.0, 2.0, 3.0, 4.0]);
        assert_eq!(image.pixels()[5], [1.0, 2.0, 3.0, 4.0]);
        assert_eq!(image.get(2, 1), [1.0, 2.0, 3.0, 4.0]);
        assert_eq!(image.get(0, 0), [0.0; 4]);
    }

    #[test]
    fn from_pixels_checks_length() {
        let err = Image::from_pixels(2, 2, vec![[0.0; 4]; 3]).unwrap_err();
        assert!(matches!(
            err,
            ImageError::PixelCount {
                expected: 4,
                actual: 3,
                ..
            }
        ));
        assert!(Image::from_pixels(2, 2, vec![[0.5; 4]; 4]).is_ok());
    }

    #[test]
    #[should_panic(expected = "outside a 2x2 image")]
    fn get_out_of_bounds_panics() {
        let _ = Image::new(2, 2).get(2, 0);
    }
}
