//! The 256-bin grey-level histogram every global threshold starts from.

use crate::error::{Error, Result};
use edge_morph::MaskView;
use image::GrayImage;

/// Counts of each 8-bit grey level, in `u64` (no overflow below 1.8·10¹⁹ pixels).
#[derive(Clone, PartialEq, Eq, Hash)]
pub struct Histogram {
    counts: [u64; 256],
    total: u64,
}

impl std::fmt::Debug for Histogram {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let bins: Vec<(usize, u64)> = self
            .counts
            .iter()
            .copied()
            .enumerate()
            .filter(|&(_, c)| c > 0)
            .collect();
        f.debug_struct("Histogram")
            .field("total", &self.total)
            .field("non_empty_bins", &bins)
            .finish()
    }
}

/// Interleaved count tables: consecutive pixels land in different tables, so repeated grey
/// levels (the common case in sonar data) do not serialise on one counter's store-to-load
/// dependency. Four tables reach the memory-bandwidth floor on the benchmark machine.
const TABLES: usize = 4;

impl Histogram {
    /// The histogram of raw 8-bit pixels, in one pass.
    pub fn of_pixels(pixels: &[u8]) -> Self {
        let mut tables = [[0u64; 256]; TABLES];
        let mut chunks = pixels.chunks_exact(TABLES);
        for chunk in &mut chunks {
            for (table, &v) in tables.iter_mut().zip(chunk) {
                table[usize::from(v)] += 1;
            }
        }
        for &v in chunks.remainder() {
            tables[0][usize::from(v)] += 1;
        }
        let mut counts = [0u64; 256];
        for table in &tables {
            for (c, t) in counts.iter_mut().zip(table) {
                *c += t;
            }
        }
        Self::from_counts(counts)
    }

    /// The histogram of an 8-bit image.
    ///
    /// ```
    /// let img = image::GrayImage::from_raw(3, 1, vec![0, 7, 7]).unwrap();
    /// let h = seg_otsu::Histogram::of(&img);
    /// assert_eq!((h.count(7), h.total()), (2, 3));
    /// ```
    pub fn of(image: &GrayImage) -> Self {
        Self::of_pixels(image.as_raw())
    }

    /// The histogram of the pixels of `image` where `mask` is set.
    pub fn of_masked(image: &GrayImage, mask: MaskView<'_>) -> Result<Self> {
        let (w, h) = (image.width() as usize, image.height() as usize);
        if (mask.width(), mask.height()) != (w, h) {
            return Err(Error::MaskSize {
                width: w,
                height: h,
                mask_width: mask.width(),
                mask_height: mask.height(),
            });
        }
        let mut counts = [0u64; 256];
        for (&v, &m) in image.as_raw().iter().zip(mask.bytes()) {
            counts[usize::from(v)] += u64::from(m != 0);
        }
        Ok(Self::from_counts(counts))
    }

    /// A histogram from its counts.
    pub fn from_counts(counts: [u64; 256]) -> Self {
        let total = counts.iter().sum();
        Self { counts, total }
    }

    /// All 256 counts.
    pub fn counts(&self) -> &[u64; 256] {
        &self.counts
    }

    /// Pixels at grey level `level`.
    pub fn count(&self, level: u8) -> u64 {
        self.counts[usize::from(level)]
    }

    /// Pixels counted.
    pub fn total(&self) -> u64 {
        self.total
    }

    /// Number of grey levels that occur.
    pub fn occupied_bins(&self) -> usize {
        self.counts.iter().filter(|&&c| c > 0).count()
    }

    /// The two middle grey levels of the pixels in order (the same level for an odd count;
    /// their mean is the median), or `None` when empty.
    ///
    /// ```
    /// let img = image::GrayImage::from_raw(4, 1, vec![9, 1, 4, 7]).unwrap();
    /// assert_eq!(seg_otsu::Histogram::of(&img).middle_levels(), Some((4, 7)));
    /// let img = image::GrayImage::from_raw(3, 1, vec![9, 1, 4]).unwrap();
    /// assert_eq!(seg_otsu::Histogram::of(&img).middle_levels(), Some((4, 4)));
    /// ```
    pub fn middle_levels(&self) -> Option<(u8, u8)> {
        let n = self.total.checked_sub(1)?;
        // The k-th smallest level (0-based).
        let kth = |k: u64| {
            let mut seen = 0;
            self.counts.iter().position(|&c| {
                seen += c;
                seen > k
            })
        };
        Some((kth(n / 2)? as u8, kth(n.div_ceil(2))? as u8))
    }

    /// Lowest and highest occurring grey levels, or `None` when empty.
    pub fn range(&self) -> Option<(u8, u8)> {
        let first = self.counts.iter().position(|&c| c > 0)?;
        let last = self.counts.iter().rposition(|&c| c > 0)?;
        Some((first as u8, last as u8))
    }

    /// Errors on an empty histogram; every threshold needs at least one pixel.
    pub fn non_empty(&self) -> Result<&Self> {
        if self.total == 0 {
            Err(Error::EmptyHistogram)
        } else {
            Ok(self)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn middle_levels_of_counts() {
        let mut counts = [0u64; 256];
        assert_eq!(Histogram::from_counts(counts).middle_levels(), None);
        counts[3] = 1;
        assert_eq!(Histogram::from_counts(counts).middle_levels(), Some((3, 3)));
        counts[10] = 1;
        assert_eq!(
            Histogram::from_counts(counts).middle_levels(),
            Some((3, 10))
        );
        counts[10] = 2;
        assert_eq!(
            Histogram::from_counts(counts).middle_levels(),
            Some((10, 10))
        );
    }
}
