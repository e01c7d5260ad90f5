//! Local contrast: how much brighter a region is than the seabed right around it, in units of
//! that seabed's speckle spread. A highlight stands out of its surroundings; a patch of bright
//! speckle that a global threshold happened to cut out does not.

use edge_morph::{Connectivity, Mask, label};
use image::GrayImage;

/// The contrast of each region of `filled` (Algorithm 2's final mask, regions in its raster
/// order): `(mean inside − mean of the ring) / max(std of the ring, 1)`, the ring being the
/// pixels of no region within `ring` pixels of the region's bounding box. A region without a
/// ring (it fills its surroundings) scores 0.
pub fn local_contrast(image: &GrayImage, filled: &Mask, ring: usize) -> Vec<f64> {
    let labels = label(filled.view(), Connectivity::Eight);
    let (w, h) = (labels.width, labels.height);
    let pixels = image.as_raw();
    labels
        .regions
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let id = k as u32 + 1;
            let (x0, x1) = (r.min_x.saturating_sub(ring), (r.max_x + ring).min(w - 1));
            let (y0, y1) = (r.min_y.saturating_sub(ring), (r.max_y + ring).min(h - 1));
            let (mut inside, mut n_in) = (0.0, 0.0);
            let (mut sum, mut sum_sq, mut n) = (0.0, 0.0, 0.0);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let v = f64::from(pixels[y * w + x]);
                    match labels.labels[y * w + x] {
                        l if l == id => {
                            inside += v;
                            n_in += 1.0;
                        }
                        0 => {
                            sum += v;
                            sum_sq += v * v;
                            n += 1.0;
                        }
                        _ => {}
                    }
                }
            }
            if n < 2.0 || n_in == 0.0 {
                return 0.0;
            }
            let mean = sum / n;
            let spread = (sum_sq / n - mean * mean).max(0.0).sqrt().max(1.0);
            (inside / n_in - mean) / spread
        })
        .collect()
}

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

/// How dark the strip of `length` pixels beyond each region (in `direction`) is against the
/// seabed around it, in units of its spread: `(mean of ring − mean of strip) / spread`;
/// positive when a shadow follows the highlight. Rings as in [`local_contrast`]; a strip off
/// the image scores 0.
pub fn shadow_contrast(
    image: &GrayImage,
    filled: &Mask,
    direction: ShadowDirection,
    length: usize,
) -> Vec<f64> {
    let labels = label(filled.view(), Connectivity::Eight);
    let (w, h) = (labels.width, labels.height);
    let pixels = image.as_raw();
    let stats = |x0: usize, x1: usize, y0: usize, y1: usize| {
        let (mut sum, mut sum_sq, mut n) = (0.0, 0.0, 0.0);
        for y in y0..=y1 {
            for x in x0..=x1 {
                if labels.labels[y * w + x] == 0 {
                    let v = f64::from(pixels[y * w + x]);
                    sum += v;
                    sum_sq += v * v;
                    n += 1.0;
                }
            }
        }
        (sum, sum_sq, n)
    };
    labels
        .regions
        .iter()
        .map(|r| {
            let ring = 8;
            let (rx0, rx1) = (r.min_x.saturating_sub(ring), (r.max_x + ring).min(w - 1));
            let (ry0, ry1) = (r.min_y.saturating_sub(ring), (r.max_y + ring).min(h - 1));
            let (sum, sum_sq, n) = stats(rx0, rx1, ry0, ry1);
            let strip = match direction {
                ShadowDirection::Right if r.max_x + 1 < w => {
                    Some((r.max_x + 1, (r.max_x + length).min(w - 1), r.min_y, r.max_y))
                }
                ShadowDirection::Left if r.min_x > 0 => Some((
                    r.min_x.saturating_sub(length),
                    r.min_x - 1,
                    r.min_y,
                    r.max_y,
                )),
                ShadowDirection::Up if r.min_y > 0 => Some((
                    r.min_x,
                    r.max_x,
                    r.min_y.saturating_sub(length),
                    r.min_y - 1,
                )),
                _ => None,
            };
            let Some((x0, x1, y0, y1)) = strip else {
                return 0.0;
            };
            let (s_sum, _, s_n) = stats(x0, x1, y0, y1);
            if n < 2.0 || s_n == 0.0 {
                return 0.0;
            }
            let mean = sum / n;
            let spread = (sum_sq / n - mean * mean).max(0.0).sqrt().max(1.0);
            (mean - s_sum / s_n) / spread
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
        let c = local_contrast(&image, &filled, 4);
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
        let s = shadow_contrast(&image, &filled, ShadowDirection::Up, 12);
        assert!(s[0] > 1.0 && s[1].abs() < 0.5, "{s:?}");
        // Off the image there is no strip to look at.
        assert_eq!(
            shadow_contrast(&image, &filled, ShadowDirection::Right, 12).len(),
            2
        );
    }
}
