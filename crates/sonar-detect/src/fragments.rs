//! One landmark per echo: detections that a lower threshold joins into one bright blob are the
//! fragments of one object, and only the strongest is reported.
//!
//! A global threshold cuts an object's echo into pieces where its brightness dips (a chain's
//! links, a tyre's rim, a body's limbs), and each piece that survives Algorithm 2 becomes a
//! landmark: on the ARIS water-tank frames 9 of the false alarms of `recommended` were second
//! fragments of an object already hit (docs/DETECTION.md, "One landmark per echo"). Two
//! fragments of one object are joined by pixels brighter than the seabed; two objects lying
//! apart are not. So the detections are grouped by the connected components of the pixels
//! above a *group level* between the seabed's and the segmentation's:
//!
//! `group level = seabed + fraction · (level − seabed)`,
//!
//! with the seabed's level the median of the image's non-zero pixels (zero is no data: outside
//! a forward-looking fan, or a blanked water column). In each group the detection with the most
//! echo above the seabed (`Σ (I − seabed)` over its pixels) is kept, its centroid still on its
//! own pixels; the others are merged into it. Choosing by that sum rather than by area or by
//! mean brightness alone kept every true hit on both visible sets, where either alone lost one.

use crate::contrast::check_inputs;
use crate::error::{Error, Result};
use edge_morph::{Connectivity, Mask, Region, region_sums, regions_at};
use image::GrayImage;
use seg_otsu::Histogram;

/// For each of `regions` (Algorithm 2's regions of `filled`, in its order) that `candidate`
/// accepts, the region it is merged into (`Some(j)`, a stronger candidate of its group), or
/// `None` when it is the strongest of its group; `None` for every other region too. `level`
/// is the segmentation's threshold on `image`'s scale, in [0, 1]; `fraction` in [0, 1] places
/// the group level between the seabed (0) and `level` (1).
///
/// ```
/// use edge_morph::{Connectivity, Mask, regions};
/// // Seabed 50; two blobs of 200 joined by a strip of 120, and a third apart.
/// let image = image::GrayImage::from_fn(40, 12, |x, y| {
///     let v = match (x, y) {
///         (2..=7, 2..=7) | (12..=15, 3..=6) | (30..=35, 2..=7) => 200,
///         (8..=11, 4..=5) => 120,
///         _ => 50,
///     };
///     image::Luma([v])
/// });
/// let filled = Mask::above(&image, 150);
/// let regions = regions(filled.view(), Connectivity::Eight);
/// let merged = sonar_detect::merge_fragments(&image, &filled, &regions, 150.0 / 255.0, 0.5, |_| true)?;
/// // Regions in raster order of first pixel: the left blob, the far one, the small one. The
/// // small blob is merged into the left one; the far blob stays on its own.
/// assert_eq!(merged, vec![None, None, Some(0)]);
/// # Ok::<(), sonar_detect::Error>(())
/// ```
pub fn merge_fragments(
    image: &GrayImage,
    filled: &Mask,
    regions: &[Region],
    level: f64,
    fraction: f64,
    candidate: impl Fn(usize) -> bool,
) -> Result<Vec<Option<usize>>> {
    check_fraction(fraction)?;
    check_inputs(image, filled, regions)?;
    let mut merged = vec![None; regions.len()];
    let candidates: Vec<usize> = (0..regions.len()).filter(|&k| candidate(k)).collect();
    let Some(seabed) = seabed_level(image) else {
        return Ok(merged);
    };
    let level = 255.0 * level;
    if candidates.len() < 2 || level.is_nan() || level <= seabed {
        return Ok(merged);
    }
    let group_level = (seabed + fraction * (level - seabed))
        .floor()
        .clamp(0.0, 254.0) as u8;
    let bright = Mask::above(image, group_level);
    let joined: Vec<u8> = bright
        .as_bytes()
        .iter()
        .zip(filled.as_bytes())
        .map(|(&b, &f)| b | f)
        .collect();
    let joined = Mask::from_bytes(filled.width(), filled.height(), joined)?;
    let firsts: Vec<(usize, usize)> = candidates
        .iter()
        .map(|&k| regions[k].first_pixel_column_major)
        .collect();
    let sums = region_sums(filled.view(), Connectivity::Eight, image.as_raw())?;
    if sums.len() != regions.len() {
        return Err(Error::Mismatch(format!(
            "{} regions given for a mask of {} regions",
            regions.len(),
            sums.len()
        )));
    }
    let echo = |k: usize| sums[k] as f64 - seabed * regions[k].area as f64;
    // Every region's first pixel is in `filled`, so in `joined`: each candidate has a group.
    let grouped: Vec<(usize, usize)> = candidates
        .iter()
        .zip(regions_at(joined.view(), Connectivity::Eight, &firsts))
        .filter_map(|(&k, group)| Some((k, group?)))
        .collect();
    // The strongest candidate of each group; ties go to the first in region order.
    let mut strongest: std::collections::HashMap<usize, usize> = Default::default();
    for &(k, group) in &grouped {
        let best = strongest.entry(group).or_insert(k);
        if echo(k) > echo(*best) {
            *best = k;
        }
    }
    for (k, group) in grouped {
        let best = strongest[&group];
        if best != k {
            merged[k] = Some(best);
        }
    }
    Ok(merged)
}

/// The median of `image`'s non-zero pixels, or `None` when every pixel is zero.
fn seabed_level(image: &GrayImage) -> Option<f64> {
    let counts = Histogram::of(image).counts().to_owned();
    let data: u64 = counts[1..].iter().sum();
    if data == 0 {
        return None;
    }
    let mut seen = 0;
    (1..256)
        .find(|&v| {
            seen += counts[v];
            2 * seen >= data
        })
        .map(|v| v as f64)
}

/// `fraction` in [0, 1], else an error naming it.
pub(crate) fn check_fraction(fraction: f64) -> Result<f64> {
    if (0.0..=1.0).contains(&fraction) {
        Ok(fraction)
    } else {
        Err(Error::InvalidParameter {
            name: "merge fraction",
            value: fraction,
            why: "must be in [0, 1]: 0 groups at the seabed's level, 1 at the threshold",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use edge_morph::regions;

    /// A 60 × 20 seabed of `seabed` with blobs of 200 at columns 2–9, 40–47 and 14–17 (regions
    /// 0, 1 and 2, in raster order of first pixel), and a strip of `bridge` joining 0 and 2.
    fn scene(seabed: u8, bridge: u8) -> (GrayImage, Mask, Vec<Region>) {
        let image = GrayImage::from_fn(60, 20, |x, y| {
            let v = match (x, y) {
                (2..=9, 4..=11) | (14..=17, 6..=9) | (40..=47, 4..=11) => 200,
                (10..=13, 7..=8) => bridge,
                _ => seabed,
            };
            image::Luma([v])
        });
        let filled = Mask::above(&image, 150);
        let regions = regions(filled.view(), Connectivity::Eight);
        assert_eq!(regions.len(), 3);
        (image, filled, regions)
    }

    #[test]
    fn a_bright_bridge_merges_the_weaker_fragment_into_the_stronger() {
        let (image, filled, regions) = scene(40, 120);
        let merged = merge_fragments(&image, &filled, &regions, 150.0 / 255.0, 0.5, |_| true);
        assert_eq!(merged.unwrap(), vec![None, None, Some(0)]);
    }

    #[test]
    fn a_bridge_below_the_group_level_merges_nothing() {
        // Group level 40 + 0.5 · (150 − 40) = 95: a bridge of 90 is seabed.
        let (image, filled, regions) = scene(40, 90);
        let merged = merge_fragments(&image, &filled, &regions, 150.0 / 255.0, 0.5, |_| true);
        assert_eq!(merged.unwrap(), vec![None; 3]);
        // At a group level of 40 + 0.4 · 110 = 84 it joins them.
        let merged = merge_fragments(&image, &filled, &regions, 150.0 / 255.0, 0.4, |_| true);
        assert_eq!(merged.unwrap(), vec![None, None, Some(0)]);
    }

    #[test]
    fn only_candidates_are_grouped() {
        let (image, filled, regions) = scene(40, 120);
        // The big fragment is not a detection: the small one stands alone.
        let merged = merge_fragments(&image, &filled, &regions, 150.0 / 255.0, 0.5, |k| k != 0);
        assert_eq!(merged.unwrap(), vec![None; 3]);
    }

    #[test]
    fn the_strongest_echo_wins_over_the_larger_area() {
        // A large dim fragment (160) and a small bright one (250), joined.
        let image = GrayImage::from_fn(40, 20, |x, y| {
            let v = match (x, y) {
                (2..=13, 2..=13) => 160,
                (18..=23, 5..=10) => 250,
                (14..=17, 7..=8) => 140,
                _ => 40,
            };
            image::Luma([v])
        });
        let filled = Mask::above(&image, 150);
        let regions = regions(filled.view(), Connectivity::Eight);
        // Echo above the seabed: 144 · 120 = 17 280 against 36 · 210 = 7 560, so the large one.
        let merged = merge_fragments(&image, &filled, &regions, 150.0 / 255.0, 0.5, |_| true);
        assert_eq!(merged.unwrap(), vec![None, Some(0)]);
    }

    #[test]
    fn blank_constant_and_bad_inputs() {
        let (image, filled, regions) = scene(40, 120);
        let blank = GrayImage::new(60, 20);
        let merged = merge_fragments(&blank, &filled, &regions, 0.5, 0.5, |_| true).unwrap();
        assert_eq!(merged, vec![None; 3], "no data: nothing to group on");
        // A level at or below the seabed's has nothing between them.
        let merged = merge_fragments(&image, &filled, &regions, 30.0 / 255.0, 0.5, |_| true);
        assert_eq!(merged.unwrap(), vec![None; 3]);
        for bad in [-0.1, 1.5, f64::NAN] {
            let e = merge_fragments(&image, &filled, &regions, 0.5, bad, |_| true).unwrap_err();
            assert!(e.to_string().contains("merge fraction"), "{e}");
        }
        let small = Mask::new(10, 10);
        let e = merge_fragments(&image, &small, &[], 0.5, 0.5, |_| true).unwrap_err();
        assert!(e.to_string().contains("60 x 20"), "{e}");
        let e = merge_fragments(&image, &filled, &regions[..2], 150.0 / 255.0, 0.5, |_| true);
        assert!(e.unwrap_err().to_string().contains("2 regions given"));
    }
}
