//! Sonar-aware false-alarm rejection beyond the paper, on Algorithm 2's regions: local contrast
//! (a highlight stands out of the seabed around it; a patch of bright speckle that a global
//! threshold happened to cut out does not) and highlight–shadow pairing (an object standing on
//! the seabed casts an acoustic shadow away from the sonar). Both compare with the seabed
//! around a region, in units of that seabed's speckle spread.

use crate::error::{Error, Result};
use edge_morph::{Connectivity, Mask, Region, region_sums};
use image::GrayImage;
use std::cell::OnceCell;

/// Pixels of seabed around a region's box that it is compared with.
pub const RING: usize = 8;

/// The least seabed a region is compared with, as a share of the region's own pixels: with
/// less seabed within [`RING`] pixels of its box, the region covers nearly everything around
/// it (a threshold below the seabed's level makes a whole bright tile or fan one region), and
/// the few pixels left (shadows, a corner) are no measure of the seabed, so
/// [`local_contrast`] scores it 0. On the visible sets any floor from 0.1 to 0.5 drops the
/// same detections, regions spanning a whole tile or crop with at most 0.03, and nothing
/// else (docs/DETECTION.md, "Regions with no seabed around them").
pub const MIN_SEABED_SHARE: f64 = 0.25;

/// Pixels beyond a region, away from the sonar, where its shadow is looked for.
pub const SHADOW_LENGTH: usize = 12;

/// Where an object's acoustic shadow falls in the image: away from the sonar along the range
/// direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShadowDirection {
    /// Toward larger columns (starboard side-scan, nadir on the left).
    Right,
    /// Toward smaller columns (port side-scan, nadir on the right).
    Left,
    /// Toward smaller rows (a forward-looking fan with its apex at the bottom).
    Up,
}

/// Which rejection steps are on, and their thresholds (all off by default).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rejection {
    /// Regions whose [`local_contrast`] is below this are clutter.
    pub min_contrast: Option<f64>,
    /// Regions whose [`shadow_contrast`] in this direction is below this are clutter.
    pub min_shadow: Option<(ShadowDirection, f64)>,
}

impl Rejection {
    /// Per region of `filled` (Algorithm 2's final mask; `regions` are its 8-connected regions
    /// in raster order, as `Algorithm2Output` holds them), whether a step rejects it. Nothing
    /// is computed when no step is on, and no label image ever: the memory is the mask's runs.
    pub fn clutter(
        &self,
        image: &GrayImage,
        filled: &Mask,
        regions: &[Region],
    ) -> Result<Vec<bool>> {
        Ok(self.judge(&GreySums::new(image, filled, regions))?.clutter)
    }

    /// [`Rejection::clutter`] on the regions and image of `sums`, which it labels only if the
    /// local contrast is on and no other step has labelled them yet, with the local contrast
    /// it measured.
    pub(crate) fn judge(&self, sums: &GreySums<'_>) -> Result<Judged> {
        if *self == Rejection::default() {
            return Ok(Judged::default());
        }
        let (image, filled, regions) = (sums.image, sums.filled, sums.regions);
        let contrast = self
            .min_contrast
            .map(|min| contrast_of(sums, RING).map(|s| (s, min)))
            .transpose()?;
        let shadow = self
            .min_shadow
            .map(|(direction, min)| {
                shadow_contrast(image, filled, regions, direction, SHADOW_LENGTH, RING)
                    .map(|s| (s, min))
            })
            .transpose()?;
        let below = |scores: &Option<(Vec<f64>, f64)>, k: usize| {
            scores.as_ref().is_some_and(|(s, min)| s[k] < *min)
        };
        Ok(Judged {
            clutter: (0..regions.len())
                .map(|k| below(&contrast, k) || below(&shadow, k))
                .collect(),
            contrast: contrast.map(|(s, _)| s).unwrap_or_default(),
        })
    }
}

/// What [`Rejection::judge`] found, per region; empty vectors for steps that are off.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Judged {
    /// Whether a step rejects the region.
    pub(crate) clutter: Vec<bool>,
    /// Its [`local_contrast`], when that step is on.
    pub(crate) contrast: Vec<f64>,
}

/// The sums of one image's grey levels over Algorithm 2's regions, labelled once, on first
/// use, for every step that needs them: the local contrast and the fragment merging both do,
/// on the same image unless it was flattened (a labelling pass: 17–26 ms on the 40 Mpx mosaic).
pub(crate) struct GreySums<'a> {
    pub(crate) image: &'a GrayImage,
    pub(crate) filled: &'a Mask,
    pub(crate) regions: &'a [Region],
    sums: OnceCell<Vec<u64>>,
}

impl<'a> GreySums<'a> {
    pub(crate) fn new(image: &'a GrayImage, filled: &'a Mask, regions: &'a [Region]) -> Self {
        Self {
            image,
            filled,
            regions,
            sums: OnceCell::new(),
        }
    }

    /// The sum over each region, in `regions`' order; an error when the image, mask and
    /// regions do not belong together ([`region_grey_sums`]).
    pub(crate) fn get(&self) -> Result<&[u64]> {
        if let Some(sums) = self.sums.get() {
            return Ok(sums);
        }
        let sums = region_grey_sums(self.image, self.filled, self.regions)?;
        Ok(self.sums.get_or_init(|| sums))
    }
}

/// The sum of `image`'s grey levels over each of `regions`, checked to be `filled`'s regions
/// ([`check_inputs`], and as many as the mask has).
fn region_grey_sums(image: &GrayImage, filled: &Mask, regions: &[Region]) -> Result<Vec<u64>> {
    check_inputs(image, filled, regions)?;
    let sums = region_sums(filled.view(), Connectivity::Eight, image.as_raw())?;
    if sums.len() != regions.len() {
        return Err(Error::Mismatch(format!(
            "{} regions given, the mask has {}",
            regions.len(),
            sums.len()
        )));
    }
    Ok(sums)
}

/// Checks that `image`, `filled` and `regions` belong together: the same size, and every
/// region inside the mask.
fn check_inputs(image: &GrayImage, filled: &Mask, regions: &[Region]) -> Result<()> {
    let (w, h) = image.dimensions();
    if (w as usize, h as usize) != (filled.width(), filled.height()) {
        return Err(Error::Mismatch(format!(
            "the image is {w} x {h}, the mask {} x {}",
            filled.width(),
            filled.height()
        )));
    }
    if let Some(r) = regions
        .iter()
        .find(|r| r.max_x >= filled.width() || r.max_y >= filled.height())
    {
        return Err(Error::Mismatch(format!(
            "a region reaches ({}, {}), outside the {} x {} mask",
            r.max_x,
            r.max_y,
            filled.width(),
            filled.height()
        )));
    }
    Ok(())
}

/// Sums over the seabed pixels of a box: those of no region.
#[derive(Clone, Copy, Default)]
struct Seabed {
    sum: f64,
    sum_sq: f64,
    n: f64,
}

impl Seabed {
    /// The seabed of the box `[x0, x1] × [y0, y1]`: its pixels outside `filled`.
    fn of(
        image: &GrayImage,
        filled: &Mask,
        (x0, x1, y0, y1): (usize, usize, usize, usize),
    ) -> Self {
        let (w, pixels, mask) = (filled.width(), image.as_raw(), filled.as_bytes());
        let mut m = Seabed::default();
        for y in y0..=y1 {
            let row = y * w + x0..=y * w + x1;
            for (&v, _) in pixels[row.clone()]
                .iter()
                .zip(&mask[row])
                .filter(|(_, b)| **b == 0)
            {
                let v = f64::from(v);
                m.sum += v;
                m.sum_sq += v * v;
                m.n += 1.0;
            }
        }
        m
    }

    /// Whether there is enough of it to compare `region` with: [`MIN_SEABED_SHARE`] of the
    /// region's pixels.
    fn surrounds(&self, region: &Region) -> bool {
        self.n >= MIN_SEABED_SHARE * region.area as f64
    }

    /// The seabed's mean and spread (its standard deviation, at least 1), when it has at least
    /// two pixels.
    fn mean_and_spread(&self) -> Option<(f64, f64)> {
        (self.n >= 2.0).then(|| {
            let mean = self.sum / self.n;
            let spread = (self.sum_sq / self.n - mean * mean)
                .max(0.0)
                .sqrt()
                .max(1.0);
            (mean, spread)
        })
    }
}

/// `region`'s box grown by `ring` pixels, within the mask.
fn ring_box(r: &Region, filled: &Mask, ring: usize) -> (usize, usize, usize, usize) {
    (
        r.min_x.saturating_sub(ring),
        (r.max_x + ring).min(filled.width() - 1),
        r.min_y.saturating_sub(ring),
        (r.max_y + ring).min(filled.height() - 1),
    )
}

/// The contrast of each region of `filled` (`regions`: its 8-connected regions in raster
/// order): `(mean inside − mean of the seabed) / spread`, the seabed being the pixels of no
/// region within `ring` pixels of the region's box (the detector uses [`RING`]). A region
/// with fewer seabed pixels around it than [`MIN_SEABED_SHARE`] of its own scores 0.
///
/// ```
/// use edge_morph::{Connectivity, Mask, regions};
/// // A 4 × 4 target at 200 on a seabed alternating 40 and 60 (mean 50, spread 10).
/// let image = image::GrayImage::from_fn(20, 20, |x, y| {
///     let target = (8..12).contains(&x) && (8..12).contains(&y);
///     image::Luma([if target { 200 } else if (x + y) % 2 == 0 { 40 } else { 60 }])
/// });
/// let filled = Mask::from_fn(20, 20, |x, y| (8..12).contains(&x) && (8..12).contains(&y));
/// let found = regions(filled.view(), Connectivity::Eight);
/// let c = sonar_detect::local_contrast(&image, &filled, &found, 8)?;
/// assert!((c[0] - 15.0).abs() < 1e-9);
/// // The whole image but its four corners: four pixels are no seabed to stand out of.
/// let all = Mask::from_fn(20, 20, |x, y| !((x == 0 || x == 19) && (y == 0 || y == 19)));
/// let everything = regions(all.view(), Connectivity::Eight);
/// assert_eq!(sonar_detect::local_contrast(&image, &all, &everything, 8)?, [0.0]);
/// // A mask of another image is refused.
/// let other = Mask::from_fn(10, 40, |_, _| false);
/// assert!(sonar_detect::local_contrast(&image, &other, &found, 8).is_err());
/// # Ok::<(), sonar_detect::Error>(())
/// ```
pub fn local_contrast(
    image: &GrayImage,
    filled: &Mask,
    regions: &[Region],
    ring: usize,
) -> Result<Vec<f64>> {
    contrast_of(&GreySums::new(image, filled, regions), ring)
}

/// [`local_contrast`] of the regions and image of `sums`.
fn contrast_of(sums: &GreySums<'_>, ring: usize) -> Result<Vec<f64>> {
    let (image, filled) = (sums.image, sums.filled);
    Ok(sums
        .regions
        .iter()
        .zip(sums.get()?)
        .map(|(r, &sum)| {
            let seabed = Seabed::of(image, filled, ring_box(r, filled, ring));
            match seabed.mean_and_spread() {
                Some((mean, spread)) if r.area > 0 && seabed.surrounds(r) => {
                    (sum as f64 / r.area as f64 - mean) / spread
                }
                _ => 0.0,
            }
        })
        .collect())
}

/// How dark the strip of `length` pixels beyond each region of `filled` (in `direction`) is
/// against the seabed within `ring` pixels of the region, in units of its spread:
/// `(mean of the seabed − mean of the strip's seabed pixels) / spread`; positive when a
/// shadow follows the highlight. A strip off the image scores 0. The detector uses
/// [`SHADOW_LENGTH`] and [`RING`].
pub fn shadow_contrast(
    image: &GrayImage,
    filled: &Mask,
    regions: &[Region],
    direction: ShadowDirection,
    length: usize,
    ring: usize,
) -> Result<Vec<f64>> {
    check_inputs(image, filled, regions)?;
    let (w, n) = (filled.width(), length);
    Ok(regions
        .iter()
        .map(|r| {
            let strip = match direction {
                ShadowDirection::Right if r.max_x + 1 < w => {
                    Some((r.max_x + 1, (r.max_x + n).min(w - 1), r.min_y, r.max_y))
                }
                ShadowDirection::Left if r.min_x > 0 => {
                    Some((r.min_x.saturating_sub(n), r.min_x - 1, r.min_y, r.max_y))
                }
                ShadowDirection::Up if r.min_y > 0 => {
                    Some((r.min_x, r.max_x, r.min_y.saturating_sub(n), r.min_y - 1))
                }
                _ => None,
            };
            let around = Seabed::of(image, filled, ring_box(r, filled, ring)).mean_and_spread();
            let shadow = strip.map(|b| Seabed::of(image, filled, b));
            match (around, shadow) {
                (Some((mean, spread)), Some(s)) if s.n > 0.0 => (mean - s.sum / s.n) / spread,
                _ => 0.0,
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bright_target_stands_out_and_a_speckle_cut_does_not() {
        // Seabed alternating 40/60 (spread 10); a 6 × 6 target at 200; a 6 × 6 patch at 62.
        let image = GrayImage::from_fn(40, 20, |x, y| {
            let target = (5..11).contains(&x) && (5..11).contains(&y);
            let patch = (25..31).contains(&x) && (5..11).contains(&y);
            image::Luma([if target {
                200
            } else if patch {
                62
            } else if (x + y) % 2 == 0 {
                40
            } else {
                60
            }])
        });
        let filled = Mask::from_fn(40, 20, |x, y| {
            ((5..11).contains(&x) || (25..31).contains(&x)) && (5..11).contains(&y)
        });
        let found = edge_morph::regions(filled.view(), Connectivity::Eight);
        let c = local_contrast(&image, &filled, &found, 4).unwrap();
        assert_eq!(c.len(), 2);
        assert!((c[0] - 15.0).abs() < 1e-9, "{c:?}"); // (200 − 50) / 10
        assert!((c[1] - 1.2).abs() < 1e-9, "{c:?}"); // (62 − 50) / 10
    }

    #[test]
    fn a_shadow_beyond_the_target_scores_and_bright_seabed_does_not() {
        // Seabed 40/60; a target at rows 10..14 with a dark (10) strip above it, and one
        // without: the first is followed by a shadow "up", the second is not.
        let image = GrayImage::from_fn(40, 30, |x, y| {
            let target = ((5..11).contains(&x) || (25..31).contains(&x)) && (20..24).contains(&y);
            let shadow = (5..11).contains(&x) && (8..20).contains(&y);
            image::Luma([if target {
                200
            } else if shadow {
                10
            } else if (x + y) % 2 == 0 {
                40
            } else {
                60
            }])
        });
        let filled = Mask::from_fn(40, 30, |x, y| {
            ((5..11).contains(&x) || (25..31).contains(&x)) && (20..24).contains(&y)
        });
        let found = edge_morph::regions(filled.view(), Connectivity::Eight);
        let s = shadow_contrast(&image, &filled, &found, ShadowDirection::Up, 12, 8).unwrap();
        assert!(s[0] > 1.0 && s[1].abs() < 0.5, "{s:?}");
        // Off the image there is no strip to look at.
        assert_eq!(
            shadow_contrast(&image, &filled, &found, ShadowDirection::Right, 12, 8)
                .unwrap()
                .len(),
            2
        );
    }
}
