//! A threshold level, and binarisation with MATLAB's strict `>`.

use edge_morph::Mask;
use image::GrayImage;

/// A global threshold: `grey` in grey levels (0..=255, fractional for tie means and iterative
/// methods), `value() = grey / 255` in [0, 1] as MATLAB reports it. Foreground is `I > grey`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Level {
    grey: f64,
    degenerate: bool,
}

impl Level {
    /// A level at `grey` grey levels, clamped to [0, 255].
    pub fn from_grey(grey: f64) -> Self {
        Self {
            grey: grey.clamp(0.0, 255.0),
            degenerate: false,
        }
    }

    /// The level a method returns when the histogram cannot be split (constant image, or a
    /// single occupied bin): grey 0 with the flag set, as Octave and OpenCV do for Otsu.
    pub fn degenerate() -> Self {
        Self {
            grey: 0.0,
            degenerate: true,
        }
    }

    /// A degenerate level at `grey`: for methods whose reference returns the constant grey
    /// value of a constant image (scikit-image), so that `I > grey` is empty.
    pub fn degenerate_at(grey: f64) -> Self {
        Self {
            grey: grey.clamp(0.0, 255.0),
            degenerate: true,
        }
    }

    /// The threshold in grey levels.
    pub fn grey(&self) -> f64 {
        self.grey
    }

    /// The threshold on MATLAB's [0, 1] scale, `grey / 255`.
    pub fn value(&self) -> f64 {
        self.grey / 255.0
    }

    /// Whether the histogram gave the method nothing to split.
    pub fn is_degenerate(&self) -> bool {
        self.degenerate
    }

    /// The lowest grey level counted as foreground: `⌊grey⌋ + 1`, 256 when none is.
    pub fn first_foreground(&self) -> u16 {
        self.grey.floor() as u16 + 1
    }

    /// `image > grey` (`im2bw`/`imbinarize` semantics).
    ///
    /// ```
    /// use seg_otsu::Level;
    /// let img = image::GrayImage::from_raw(4, 1, vec![10, 104, 105, 200]).unwrap();
    /// let bw = Level::from_grey(104.5).binarize(&img);
    /// assert_eq!(bw.as_bytes(), &[0, 0, 1, 1]);
    /// ```
    pub fn binarize(&self, image: &GrayImage) -> Mask {
        self.binarize_mapped(image, &std::array::from_fn(|v| v as u8))
    }

    /// `map[image] > grey`, without the mapped image: through a 256-entry table of which grey
    /// levels pass.
    ///
    /// When the passing levels are all those from some grey level up (the identity, and any
    /// non-decreasing map such as the improved Otsu's power law), each pixel is one comparison,
    /// which vectorises; a table lookup per pixel was 2.7 % of the samples of the 8 Mpx mosaic's
    /// pipeline (`perf record` of `bench-peers-worker`).
    ///
    /// ```
    /// use seg_otsu::Level;
    /// let img = image::GrayImage::from_raw(4, 1, vec![10, 104, 105, 200]).unwrap();
    /// let inverted: [u8; 256] = std::array::from_fn(|v| 255 - v as u8);
    /// let bw = Level::from_grey(104.5).binarize_mapped(&img, &inverted);
    /// assert_eq!(bw.as_bytes(), &[1, 1, 1, 0]);
    /// ```
    pub fn binarize_mapped(&self, image: &GrayImage, map: &[u8; 256]) -> Mask {
        let cut = self.first_foreground();
        let passes: [u8; 256] = std::array::from_fn(|v| u8::from(u16::from(map[v]) >= cut));
        let (w, h) = (image.width() as usize, image.height() as usize);
        match step_at(&passes) {
            // `Mask::above` writes the bytes as 0/1 itself: `from_bytes` would pass over them
            // again to make them so.
            Some(from @ 1..=255) => Mask::above(image, (from - 1) as u8),
            Some(0) => Mask::from_fn(w, h, |_, _| true),
            Some(_) => Mask::new(w, h),
            None => {
                let bytes = image.as_raw().iter().map(|&v| passes[usize::from(v)]);
                Mask::from_bytes(w, h, bytes.collect()).expect("one byte per pixel")
            }
        }
    }
}

/// The grey level from which every level of `passes` is 1 and below which every one is 0
/// (256 when none passes), or `None` when the passing levels are not such a step.
fn step_at(passes: &[u8; 256]) -> Option<u16> {
    let from = passes.iter().position(|&p| p == 1).unwrap_or(256);
    passes[from..]
        .iter()
        .all(|&p| p == 1)
        .then_some(from as u16)
}

/// A global threshold method computed from a histogram; `seg-baselines` implements it too, so
/// callers can swap methods.
pub trait GlobalThreshold {
    /// A short stable name (`"otsu"`, `"max-entropy"`, …).
    fn name(&self) -> &'static str;

    /// The level for this histogram. Errors only on an empty histogram.
    fn level(&self, histogram: &crate::Histogram) -> crate::Result<Level>;

    /// The level of an image's histogram.
    fn level_of(&self, image: &GrayImage) -> crate::Result<Level> {
        self.level(&crate::Histogram::of(image))
    }
}
