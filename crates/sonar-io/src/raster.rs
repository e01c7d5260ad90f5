//! Pixel containers for data wider than 8 bits.

use crate::error::{Error, Result};
use image::GrayImage;

/// A sample type wider than 8 bits that can be mapped to 8-bit grey.
///
/// Sealed: implemented for `u16` (integer sonar samples, 16-bit PNG/TIFF) and `f32`
/// (backscatter in floating point, 32-bit float TIFF).
pub trait WideSample: Copy + PartialOrd + Send + Sync + sealed::Sealed + 'static {
    /// The sample as `f64`, exactly (both `u16` and `f32` embed losslessly).
    fn to_f64(self) -> f64;
}

/// Keeps [`WideSample`] closed and holds the per-type mapping kernels (see `to_gray8`).
pub(crate) mod sealed {
    pub trait Sealed: Sized {
        /// Maps every sample through `window`, in order.
        fn map_all(samples: &[Self], window: &crate::to_gray8::Window) -> Vec<u8>;

        /// The `k`-th and `k2`-th smallest of `samples` (`k ≤ k2 < len`, 0-based), without a
        /// copy of the samples as `f64`.
        fn order_statistics(samples: &[Self], k: usize, k2: usize) -> (f64, f64);
    }
}

impl WideSample for u16 {
    #[inline]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
}

impl WideSample for f32 {
    #[inline]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
}

/// A single-channel image of wide samples in row-major order, contiguous.
#[derive(Clone, Debug, PartialEq)]
pub struct WideImage<T> {
    width: u32,
    height: u32,
    samples: Vec<T>,
}

impl<T: WideSample> WideImage<T> {
    /// Wraps `samples` (row-major, `width * height` of them).
    ///
    /// ```
    /// let img = sonar_io::WideImage::from_vec(2, 1, vec![10u16, 40_000]).unwrap();
    /// assert_eq!(img.get(1, 0), Some(40_000));
    /// ```
    pub fn from_vec(width: u32, height: u32, samples: Vec<T>) -> Result<Self> {
        let expected = u64::from(width) * u64::from(height);
        if expected != samples.len() as u64 {
            return Err(Error::BufferSize {
                width,
                height,
                expected,
                len: samples.len(),
            });
        }
        Ok(Self {
            width,
            height,
            samples,
        })
    }

    /// Width in pixels (columns).
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels (rows).
    pub fn height(&self) -> u32 {
        self.height
    }

    /// All samples, row-major.
    pub fn samples(&self) -> &[T] {
        &self.samples
    }

    /// One row, or `None` past the last row.
    pub fn row(&self, y: u32) -> Option<&[T]> {
        let w = self.width as usize;
        let start = (y as usize).checked_mul(w)?;
        self.samples
            .get(start..start + w)
            .filter(|_| y < self.height)
    }

    /// The sample at column `x`, row `y`, or `None` outside the image.
    pub fn get(&self, x: u32, y: u32) -> Option<T> {
        if x >= self.width || y >= self.height {
            return None;
        }
        Some(self.samples[y as usize * self.width as usize + x as usize])
    }

    /// Gives the sample buffer back.
    pub fn into_samples(self) -> Vec<T> {
        self.samples
    }
}

/// A decoded single-channel image, at the bit depth the file stored.
#[derive(Clone, Debug, PartialEq)]
pub enum Raster {
    /// 8-bit grey: thresholds apply directly.
    Gray8(GrayImage),
    /// 16-bit unsigned grey.
    Gray16(WideImage<u16>),
    /// 32-bit floating-point grey.
    Float32(WideImage<f32>),
}

impl Raster {
    /// `(width, height)` in pixels.
    pub fn dimensions(&self) -> (u32, u32) {
        match self {
            Raster::Gray8(img) => img.dimensions(),
            Raster::Gray16(img) => (img.width(), img.height()),
            Raster::Float32(img) => (img.width(), img.height()),
        }
    }

    /// A short name of the sample type: `"u8"`, `"u16"` or `"f32"`.
    pub fn sample_type(&self) -> &'static str {
        match self {
            Raster::Gray8(_) => "u8",
            Raster::Gray16(_) => "u16",
            Raster::Float32(_) => "f32",
        }
    }
}
