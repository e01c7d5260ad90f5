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
}
