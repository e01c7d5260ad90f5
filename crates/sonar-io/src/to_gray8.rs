//! Mapping wide samples (u16, f32) to 8-bit grey, exactly as the spec (§2) states (the formula
//! is on [`Gray8Mapping`]).

use crate::error::{Error, Result};
use crate::raster::{WideImage, WideSample};
use image::GrayImage;

/// How wide samples become 8-bit grey, exactly as the spec (§2) states.
///
/// Every mapping is a linear window `[lo, hi]`:
///
/// ```text
/// u8 = clamp(floor((v − lo) · 255 / (hi − lo) + 0.5), 0, 255)      (evaluated in f64)
/// ```
///
/// It differs only in how the window is chosen:
///
/// - [`Gray8Mapping::PercentileClip`] (the default, at 99.5): `lo = 0`, `hi = q`, where `q` is
///   the percentile of all samples by numpy's default `numpy.percentile(…, method="linear")`
///   (Hyndman & Fan type 7: sorted samples `x`, virtual index `h = (n − 1)·p/100`,
///   `q = x[⌊h⌋] + (h − ⌊h⌋)·(x[⌊h⌋+1] − x[⌊h⌋])`, with numpy's two-sided lerp). With `lo = 0`
///   the formula is the spec's `min(255, round(v·255/q))`; samples below 0 map to 0.
/// - [`Gray8Mapping::MinMax`]: `lo = min`, `hi = max` of the samples.
/// - [`Gray8Mapping::Window`]: the caller's `lo < hi`.
///
/// The result is deterministic and monotone (a ≤ b ⇒ u8(a) ≤ u8(b)). An image without samples
/// (a waterfall of zero-sample pings) is [`Error::NoSamples`]; non-finite f32 samples
/// are rejected with [`Error::NonFiniteSample`]; a window computed from the data that is empty
/// (constant image; percentile 0) is [`Error::DegenerateWindow`], never a division by zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Gray8Mapping {
    /// `[0, q]` with `q` the given percentile (numpy "linear" definition) of all samples.
    PercentileClip {
        /// Percentile in (0, 100]; 99.5 by default.
        percentile: f64,
    },
    /// `[min, max]` of the samples.
    MinMax,
    /// An explicit window.
    Window {
        /// Value that maps to 0 (and everything below it).
        lo: f64,
        /// Value that maps to 255 (and everything above it).
        hi: f64,
    },
}

impl Default for Gray8Mapping {
    /// The spec's default: linear, clipped at the 99.5th percentile.
    fn default() -> Self {
        Gray8Mapping::PercentileClip { percentile: 99.5 }
    }
}

/// A resolved window `[lo, hi]` with `lo < hi`, both finite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    lo: f64,
    hi: f64,
}

impl Window {
    /// A window; errors unless both ends are finite and `lo < hi`.
    pub fn new(lo: f64, hi: f64) -> Result<Self> {
        if lo.is_finite() && hi.is_finite() && lo < hi {
            Ok(Self { lo, hi })
        } else {
            Err(Error::InvalidWindow { lo, hi })
        }
    }

    /// Lower end (maps to 0).
    pub fn lo(&self) -> f64 {
        self.lo
    }

    /// Upper end (maps to 255).
    pub fn hi(&self) -> f64 {
        self.hi
    }

    /// The 8-bit value of one sample. NaN maps to 0 (callers reject NaN before this).
    #[inline]
    pub fn map(&self, v: f64) -> u8 {
        let scaled = ((v - self.lo) * 255.0 / (self.hi - self.lo) + 0.5).floor();
        // `as` saturates and sends NaN to 0; the clamp makes the intent explicit.
        scaled.clamp(0.0, 255.0) as u8
    }
}

impl<T: WideSample> WideImage<T> {
    /// The window `mapping` resolves to on these samples.
    ///
    /// ```
    /// use sonar_io::{Gray8Mapping, WideImage};
    /// let img = WideImage::from_vec(4, 1, vec![0u16, 100, 200, 400]).unwrap();
    /// let w = img.window(&Gray8Mapping::MinMax).unwrap();
    /// assert_eq!((w.lo(), w.hi()), (0.0, 400.0));
    /// ```
    pub fn window(&self, mapping: &Gray8Mapping) -> Result<Window> {
        if self.samples().is_empty() {
            return Err(Error::NoSamples {
                width: self.width(),
                height: self.height(),
            });
        }
        check_finite(self)?;
        let degenerate = |mapping, lo, hi| move |_| Error::DegenerateWindow { mapping, lo, hi };
        match *mapping {
            Gray8Mapping::Window { lo, hi } => Window::new(lo, hi),
            Gray8Mapping::MinMax => {
                let (lo, hi) = min_max(self.samples());
                Window::new(lo, hi).map_err(degenerate("min-max", lo, hi))
            }
            Gray8Mapping::PercentileClip { percentile } => {
                if !(percentile > 0.0 && percentile <= 100.0) {
                    return Err(Error::InvalidPercentile(percentile));
                }
                let q = percentile_linear(self.samples(), percentile);
                Window::new(0.0, q).map_err(degenerate("percentile-clip", 0.0, q))
            }
        }
    }

    /// Maps to 8-bit grey with `mapping` (the formula is on [`Gray8Mapping`]).
    ///
    /// ```
    /// use sonar_io::{Gray8Mapping, WideImage};
    /// let img = WideImage::from_vec(3, 1, vec![0u16, 500, 1000]).unwrap();
    /// let g = img.to_gray8(&Gray8Mapping::MinMax).unwrap();
    /// assert_eq!(g.as_raw(), &[0, 128, 255]);
    /// ```
    pub fn to_gray8(&self, mapping: &Gray8Mapping) -> Result<GrayImage> {
        let window = self.window(mapping)?;
        Ok(self.to_gray8_in(&window))
    }

    /// Maps to 8-bit grey in an already resolved window (e.g. one shared by several channels).
    pub fn to_gray8_in(&self, window: &Window) -> GrayImage {
        let pixels = T::map_all(self.samples(), window);
        GrayImage::from_raw(self.width(), self.height(), pixels)
            .expect("one output pixel per sample")
    }
}

impl crate::raster::sealed::Sealed for u16 {
    fn map_all(samples: &[u16], window: &Window) -> Vec<u8> {
        // A 64 Ki-entry table costs less than one f64 divide per sample on any real image.
        let lut: Vec<u8> = (0..=u16::MAX).map(|v| window.map(f64::from(v))).collect();
        samples.iter().map(|&v| lut[usize::from(v)]).collect()
    }

    /// By a histogram of the 65 536 values: exact, O(n), 512 KiB whatever the image size.
    fn order_statistics(samples: &[u16], k: usize, k2: usize) -> (f64, f64) {
        let mut counts = vec![0u64; 1 << 16];
        for &v in samples {
            counts[usize::from(v)] += 1;
        }
        let nth = |rank: usize| {
            let mut seen = 0u64;
            let value = counts.iter().position(|&c| {
                seen += c;
                seen > rank as u64
            });
            value.map_or(f64::from(u16::MAX), |v| v as f64)
        };
        (nth(k), nth(k2))
    }
}

impl crate::raster::sealed::Sealed for f32 {
    fn map_all(samples: &[f32], window: &Window) -> Vec<u8> {
        samples.iter().map(|&v| window.map(f64::from(v))).collect()
    }

    /// By selection on an `f32` copy (half the memory of an `f64` one; every `f32` is exact
    /// in `f64`).
    fn order_statistics(samples: &[f32], k: usize, k2: usize) -> (f64, f64) {
        let mut values = samples.to_vec();
        let (_, kth, upper) = values.select_nth_unstable_by(k, f32::total_cmp);
        let a = *kth;
        let b = if k2 == k {
            a
        } else {
            upper.iter().copied().fold(f32::INFINITY, f32::min)
        };
        (f64::from(a), f64::from(b))
    }
}

fn check_finite<T: WideSample>(img: &WideImage<T>) -> Result<()> {
    match img.samples().iter().position(|v| !v.to_f64().is_finite()) {
        None => Ok(()),
        Some(index) => {
            let w = img.width() as usize;
            Err(Error::NonFiniteSample {
                index,
                row: (index / w) as u32,
                column: (index % w) as u32,
                value: img.samples()[index].to_f64() as f32,
            })
        }
    }
}

fn min_max<T: WideSample>(samples: &[T]) -> (f64, f64) {
    samples
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            let v = v.to_f64();
            (lo.min(v), hi.max(v))
        })
}

/// numpy's `percentile(samples, p, method="linear")` over finite samples (not empty).
fn percentile_linear<T: WideSample>(samples: &[T], percentile: f64) -> f64 {
    let n = samples.len();
    // numpy: q = p / 100, virtual index (n - 1) * q, then the two neighbouring order statistics.
    let virtual_index = (n - 1) as f64 * (percentile / 100.0);
    let below = (virtual_index.floor() as usize).min(n - 1);
    let above = (below + 1).min(n - 1);
    let gamma = virtual_index - below as f64;
    let (a, b) = T::order_statistics(samples, below, above);
    // numpy's _lerp: a + (b − a)·γ, but b − (b − a)·(1 − γ) when γ ≥ 0.5.
    let diff = b - a;
    if gamma >= 0.5 {
        b - diff * (1.0 - gamma)
    } else {
        a + diff * gamma
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentile_matches_numpy_linear() {
        // numpy.percentile([1, 2, 3, 4], 99.5) == 3.985 ; ([0, 10], 50) == 5.0
        let v = [1u16, 2, 3, 4];
        assert!((percentile_linear(&v, 99.5) - 3.985).abs() < 1e-12);
        assert_eq!(percentile_linear(&[10u16, 0], 50.0), 5.0);
        assert_eq!(percentile_linear(&[7u16], 99.5), 7.0);
        assert_eq!(percentile_linear(&[3u16, 1, 2], 100.0), 3.0);
    }

    #[test]
    fn u16_histogram_order_statistics_equal_sorting() {
        let v: Vec<u16> = (0..1000u32).map(|i| ((i * 7919) % 65_521) as u16).collect();
        let mut sorted = v.clone();
        sorted.sort_unstable();
        for (k, k2) in [(0, 0), (0, 1), (499, 500), (998, 999), (999, 999)] {
            let want = (f64::from(sorted[k]), f64::from(sorted[k2]));
            assert_eq!(
                <u16 as crate::raster::sealed::Sealed>::order_statistics(&v, k, k2),
                want
            );
        }
    }

    #[test]
    fn an_image_without_samples_is_an_error_not_a_panic() {
        let empty = WideImage::<u16>::from_vec(0, 3, Vec::new()).unwrap();
        let e = empty.to_gray8(&Gray8Mapping::default()).unwrap_err();
        assert!(
            matches!(
                e,
                Error::NoSamples {
                    width: 0,
                    height: 3
                }
            ),
            "{e}"
        );
        assert!(empty.to_gray8(&Gray8Mapping::MinMax).is_err());
    }

    #[test]
    fn window_map_rounds_half_up_and_clips() {
        let w = Window::new(0.0, 510.0).unwrap();
        assert_eq!(w.map(1.0), 1); // 0.5 → 1
        assert_eq!(w.map(0.99), 0); // 0.495 → 0
        assert_eq!(w.map(-5.0), 0);
        assert_eq!(w.map(1e9), 255);
    }
}
