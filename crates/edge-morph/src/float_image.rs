//! A plain f64 image for filtering and gradients.

use crate::error::{Error, Result};
use crate::mask::{Mask, check_len};
use image::GrayImage;

/// A single-channel f64 image, row-major and contiguous; every pixel is finite.
#[derive(Clone, Debug, PartialEq)]
pub struct FloatImage {
    width: usize,
    height: usize,
    pixels: Vec<f64>,
}

impl FloatImage {
    /// Wraps row-major pixels; errors on a length mismatch or a non-finite pixel.
    pub fn from_vec(width: usize, height: usize, pixels: Vec<f64>) -> Result<Self> {
        check_len(width, height, pixels.len())?;
        if let Some(index) = pixels.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                index,
                row: index / width,
                column: index % width,
            });
        }
        Ok(Self {
            width,
            height,
            pixels,
        })
    }

    /// An 8-bit image scaled to [0, 1] (`im2double`).
    pub fn from_gray(image: &GrayImage) -> Self {
        let (w, h) = image.dimensions();
        Self::trusted(
            w as usize,
            h as usize,
            image
                .as_raw()
                .iter()
                .map(|&v| f64::from(v) / 255.0)
                .collect(),
        )
    }

    /// A binary mask as 0.0 / 1.0.
    pub fn from_mask(mask: &Mask) -> Self {
        Self::trusted(
            mask.width(),
            mask.height(),
            mask.as_bytes().iter().map(|&b| f64::from(b)).collect(),
        )
    }

    /// For buffers built here from finite values.
    pub(crate) fn trusted(width: usize, height: usize, pixels: Vec<f64>) -> Self {
        debug_assert_eq!(width * height, pixels.len());
        Self {
            width,
            height,
            pixels,
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Pixels, row-major.
    pub fn pixels(&self) -> &[f64] {
        &self.pixels
    }

    /// The pixel at `(x, y)`, or `None` outside.
    pub fn get(&self, x: usize, y: usize) -> Option<f64> {
        (x < self.width && y < self.height).then(|| self.pixels[y * self.width + x])
    }
}
