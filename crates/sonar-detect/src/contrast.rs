//! Sonar-aware false-alarm rejection beyond the paper, on Algorithm 2's regions: local contrast
//! (a highlight stands out of the seabed around it; a patch of bright speckle that a global
//! threshold happened to cut out does not) and highlight–shadow pairing (an object standing on
//! the seabed casts an acoustic shadow away from the sonar). Both compare with the seabed
//! around a region, in units of that seabed's speckle spread.

use edge_morph::{Connectivity, Labels, Mask, Region, label};
use image::GrayImage;

/// Pixels of seabed around a region's box that it is compared with.
pub const RING: usize = 8;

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
    /// Per region of `filled` (Algorithm 2's final mask, in its raster order), whether a step
    /// rejects it. The mask is labelled once, and only when a step is on.
    pub fn clutter(&self, image: &GrayImage, filled: &Mask) -> Vec<bool> {
        if *self == Rejection::default() {
            return Vec::new();
        }
        let labels = label(filled.view(), Connectivity::Eight);
        let contrast = self
            .min_contrast
            .map(|min| (local_contrast(image, &labels, RING), min));
        let shadow = self.min_shadow.map(|(direction, min)| {
            let scores = shadow_contrast(image, &labels, direction, SHADOW_LENGTH, RING);
            (scores, min)
        });
        let below = |scores: &Option<(Vec<f64>, f64)>, k: usize| {
            scores.as_ref().is_some_and(|(s, min)| s[k] < *min)
        };
        (0..labels.regions.len())
            .map(|k| below(&contrast, k) || below(&shadow, k))
            .collect()
    }
}

/// Sums over the pixels of a box: those of one region, and those of no region (the seabed).
#[derive(Clone, Copy, Default)]
struct BoxMoments {
    inside: f64,
    inside_n: f64,
    seabed: f64,
    seabed_sq: f64,
    seabed_n: f64,
}

impl BoxMoments {
    /// The moments of the box `[x0, x1] × [y0, y1]` for region label `id` (0: none).
    fn of(
        image: &GrayImage,
        labels: &Labels,
        (x0, x1, y0, y1): (usize, usize, usize, usize),
        id: u32,
    ) -> Self {
        let (w, pixels) = (labels.width, image.as_raw());
        let mut m = BoxMoments::default();
        for y in y0..=y1 {
            for x in x0..=x1 {
                let v = f64::from(pixels[y * w + x]);
                match labels.labels[y * w + x] {
                    0 => {
                        m.seabed += v;
                        m.seabed_sq += v * v;
                        m.seabed_n += 1.0;
                    }
                    l if l == id => {
                        m.inside += v;
                        m.inside_n += 1.0;
                    }
                    _ => {}
                }
            }
        }
        m
    }

    /// The seabed's mean and spread (its standard deviation, at least 1), when it has at least
    /// two pixels.
    fn seabed(&self) -> Option<(f64, f64)> {
        (self.seabed_n >= 2.0).then(|| {
            let mean = self.seabed / self.seabed_n;
            let spread = (self.seabed_sq / self.seabed_n - mean * mean)
                .max(0.0)
                .sqrt()
                .max(1.0);
            (mean, spread)
        })
    }
}

/// `region`'s box grown by `ring` pixels, within the image.
fn ring_box(r: &Region, labels: &Labels, ring: usize) -> (usize, usize, usize, usize) {
    (
        r.min_x.saturating_sub(ring),
        (r.max_x + ring).min(labels.width - 1),
        r.min_y.saturating_sub(ring),
        (r.max_y + ring).min(labels.height - 1),
    )
}

/// The contrast of each labelled region: `(mean inside − mean of the seabed) / spread`, the
/// seabed being the pixels of no region within `ring` pixels of the region's box (the
/// detector uses [`RING`]). A region without seabed around it scores 0.
///
/// ```
/// use edge_morph::{Connectivity, Mask, label};
/// // A 4 × 4 target at 200 on a seabed alternating 40 and 60 (mean 50, spread 10).
/// let image = image::GrayImage::from_fn(20, 20, |x, y| {
///     let target = (8..12).contains(&x) && (8..12).contains(&y);
///     image::Luma([if target { 200 } else if (x + y) % 2 == 0 { 40 } else { 60 }])
/// });
/// let filled = Mask::from_fn(20, 20, |x, y| (8..12).contains(&x) && (8..12).contains(&y));
/// let c = sonar_detect::local_contrast(&image, &label(filled.view(), Connectivity::Eight), 8);
/// assert!((c[0] - 15.0).abs() < 1e-9);
/// ```
pub fn local_contrast(image: &GrayImage, labels: &Labels, ring: usize) -> Vec<f64> {
    labels
        .regions
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let m = BoxMoments::of(image, labels, ring_box(r, labels, ring), k as u32 + 1);
            match m.seabed() {
                Some((mean, spread)) if m.inside_n > 0.0 => (m.inside / m.inside_n - mean) / spread,
                _ => 0.0,
            }
        })
        .collect()
}

/// How dark the strip of `length` pixels beyond each labelled region (in `direction`) is
/// against the seabed within `ring` pixels of the region, in units of its spread:
/// `(mean of the seabed − mean of the strip's seabed pixels) / spread`; positive when a
/// shadow follows the highlight. A strip off the image scores 0. The detector uses
/// [`SHADOW_LENGTH`] and [`RING`].
pub fn shadow_contrast(
    image: &GrayImage,
    labels: &Labels,
    direction: ShadowDirection,
    length: usize,
    ring: usize,
) -> Vec<f64> {
    let (w, n) = (labels.width, length);
    labels
        .regions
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
            let around = BoxMoments::of(image, labels, ring_box(r, labels, ring), 0).seabed();
            let shadow = strip.map(|b| BoxMoments::of(image, labels, b, 0));
            match (around, shadow) {
                (Some((mean, spread)), Some(s)) if s.seabed_n > 0.0 => {
                    (mean - s.seabed / s.seabed_n) / spread
                }
                _ => 0.0,
            }
        })
        .collect()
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
        let c = local_contrast(&image, &label(filled.view(), Connectivity::Eight), 4);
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
        let labels = label(filled.view(), Connectivity::Eight);
        let s = shadow_contrast(&image, &labels, ShadowDirection::Up, 12, 8);
        assert!(s[0] > 1.0 && s[1].abs() < 0.5, "{s:?}");
        // Off the image there is no strip to look at.
        assert_eq!(
            shadow_contrast(&image, &labels, ShadowDirection::Right, 12, 8).len(),
            2
        );
    }
}
