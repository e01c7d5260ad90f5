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
//! own pixels; the others are merged into it. Choosing by that sum kept every true hit on both
//! visible sets, where the largest area lost an SDVDs mannequin and the brightest mean 1–4
//! ARIS targets.
//!
//! Speckle also drops a pixel or two out of an echo, below any group level: the regions'
//! pixels therefore *reach* a few pixels into the seabed around them when groups are formed,
//! so that two fragments with up to `2 · reach` pixels between them join.

use crate::contrast::GreySums;
use crate::error::{Error, Result};
use edge_morph::{Mask, Region};
use image::GrayImage;
use seg_otsu::Histogram;

/// For each of `regions` (Algorithm 2's regions of `filled`, in its order) that `candidate`
/// accepts, the region it is merged into (`Some(j)`, a stronger candidate of its group), or
/// `None` when it is the strongest of its group; `None` for every other region too. `level`
/// is the segmentation's threshold on `image`'s scale, in [0, 1]; `fraction` in [0, 1] places
/// the group level between the seabed (0) and `level` (1); the groups are the 8-connected
/// components of the pixels above the group level or within `reach` pixels (a square's
/// half-side) of a region. Nothing is merged when the image has no non-zero pixel or `level`
/// is not above the seabed's. A `fraction` outside [0, 1], a `reach` above [`MAX_REACH`], an
/// image and mask of different sizes, or regions that are not the mask's are errors.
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
/// let merged = sonar_detect::merge_fragments(&image, &filled, &regions, 150.0 / 255.0, 0.5, 0, |_| true)?;
/// // Regions in raster order of first pixel: the left blob, the far one, the small one. The
/// // small blob is merged into the left one; the far blob stays on its own.
/// assert_eq!(merged, vec![None, None, Some(0)]);
/// // The far blob is 14 pixels from the small one: a reach of 7 joins them, 6 does not.
/// let reaching = |reach| sonar_detect::merge_fragments(&image, &filled, &regions, 150.0 / 255.0, 0.5, reach, |_| true);
/// assert_eq!(reaching(6)?, vec![None, None, Some(0)]);
/// assert_eq!(reaching(7)?, vec![None, Some(0), Some(0)]);
/// # Ok::<(), sonar_detect::Error>(())
/// ```
pub fn merge_fragments(
    image: &GrayImage,
    filled: &Mask,
    regions: &[Region],
    level: f64,
    fraction: f64,
    reach: usize,
    candidate: impl Fn(usize) -> bool,
) -> Result<Vec<Option<usize>>> {
    let sums = GreySums::new(image, filled, regions);
    // The inputs are checked whatever the candidates.
    sums.get()?;
    merge_of(&sums, level, fraction, reach, candidate)
}

/// The largest reach [`merge_fragments`] takes, pixels: a spread of at most 32 bits reaches no
/// further than the neighbouring 64-pixel word of the groups' bit rows. The default method's
/// is [`DEFAULT_MERGE_REACH`](crate::DEFAULT_MERGE_REACH).
pub const MAX_REACH: usize = 32;

/// [`merge_fragments`] of the regions and image of `sums`, which it labels only when there are
/// two candidates or more and no other step has labelled them yet.
pub(crate) fn merge_of(
    sums: &GreySums<'_>,
    level: f64,
    fraction: f64,
    reach: usize,
    candidate: impl Fn(usize) -> bool,
) -> Result<Vec<Option<usize>>> {
    check_fraction(fraction)?;
    check_reach(reach)?;
    let (image, filled, regions) = (sums.image, sums.filled, sums.regions);
    let mut merged = vec![None; regions.len()];
    let candidates: Vec<usize> = (0..regions.len()).filter(|&k| candidate(k)).collect();
    if candidates.len() < 2 {
        return Ok(merged);
    }
    let Some(seabed) = seabed_level(image) else {
        return Ok(merged);
    };
    let level = 255.0 * level;
    if level.is_nan() || level <= seabed {
        return Ok(merged);
    }
    let group_level = (seabed + fraction * (level - seabed))
        .floor()
        .clamp(0.0, 254.0) as u8;
    let sums = sums.get()?;
    let echo = |k: usize| sums[k] as f64 - seabed * regions[k].area as f64;
    let mut groups = Groups::new(image, filled, group_level, reach);
    let mut left = candidates;
    while let Some((&seed, others)) = left.split_first() {
        let (x, y) = regions[seed].first_pixel_column_major;
        groups.flood(x, y);
        // The other candidates whose first pixel the flood reached share the seed's group.
        let (group, rest): (Vec<usize>, Vec<usize>) = others.iter().partition(|&&k| {
            let (x, y) = regions[k].first_pixel_column_major;
            groups.reached(x, y)
        });
        // The strongest of the group; ties go to the first in region order.
        let best = group
            .iter()
            .copied()
            .fold(seed, |best, k| if echo(k) > echo(best) { k } else { best });
        for k in std::iter::once(seed).chain(group).filter(|&k| k != best) {
            merged[k] = Some(best);
        }
        left = rest;
    }
    Ok(merged)
}

/// The groups: 8-connected components of the pixels above `level` or within `reach` pixels of
/// `filled`, found by flooding from the candidates only, so that the work follows the groups'
/// size, not the image's. Membership and "reached" are bit rows (two bits per pixel in all,
/// and two more while a reach dilates the mask), so that the flood finds and marks runs a word
/// at a time. Labelling every component of that mask instead took `detect` on the 40 Mpx ship
/// mosaic from 274 to 369 MiB and from 0.87 to 1.32 s; this way the peak stays at 274 MiB and
/// [`merge_fragments`] takes 56–58 ms there (docs/PERFORMANCE.md; 3.6 % of the pixels are
/// flooded).
struct Groups {
    /// Bit `x % 64` of word `y · words + x / 64`: pixel `(x, y)` is a member. Bits past the
    /// width are 0, so runs stop there.
    member: Vec<u64>,
    /// The same layout: reached by a flood.
    reached: Vec<u64>,
    words: usize,
    height: usize,
    /// Runs found and marked whose neighbours are still to be searched: `(left, right, y)`.
    stack: Vec<(usize, usize, usize)>,
}

impl Groups {
    fn new(image: &GrayImage, filled: &Mask, level: u8, reach: usize) -> Self {
        let (width, height) = (filled.width(), filled.height());
        let words = width.div_ceil(64);
        let mut member = vec![0u64; words * height];
        or_packed(&mut member, filled.as_bytes(), width, |f| f != 0);
        if reach > 0 {
            member = dilate_bits(&member, words, width, reach);
        }
        or_packed(&mut member, image.as_raw(), width, |p| p > level);
        Self {
            reached: vec![0; member.len()],
            member,
            words,
            height,
            stack: Vec::new(),
        }
    }

    /// Word `k` of row `y`: its members not yet reached.
    fn open(&self, y: usize, k: usize) -> u64 {
        let i = y * self.words + k;
        self.member[i] & !self.reached[i]
    }

    fn reached(&self, x: usize, y: usize) -> bool {
        self.reached[y * self.words + x / 64] >> (x % 64) & 1 == 1
    }

    /// Marks the group of `(x, y)` as reached: a scanline flood. Each run of members is found
    /// whole, marked when it is found (so that no run is found twice), and the rows above and
    /// below are searched along it, one pixel wider at each end for the diagonals.
    fn flood(&mut self, x: usize, y: usize) {
        if let Some(run) = self.take_run(x, y) {
            self.stack.push(run);
        }
        while let Some((left, right, y)) = self.stack.pop() {
            let (from, to) = (left.saturating_sub(1), right + 1);
            for ny in [y.checked_sub(1), (y + 1 < self.height).then_some(y + 1)]
                .into_iter()
                .flatten()
            {
                let mut at = from;
                while let Some(x) = self.next_open(ny, at, to) {
                    let run = self.take_run(x, ny).expect("an open pixel starts a run");
                    at = run.1 + 2;
                    self.stack.push(run);
                }
            }
        }
    }

    /// The first open pixel of row `y` in `from..=to`, if any.
    fn next_open(&self, y: usize, from: usize, to: usize) -> Option<usize> {
        let mut k = from / 64;
        if k >= self.words {
            return None;
        }
        let mut open = self.open(y, k) & (u64::MAX << (from % 64));
        loop {
            if open != 0 {
                let x = k * 64 + open.trailing_zeros() as usize;
                return (x <= to).then_some(x);
            }
            k += 1;
            if k >= self.words || k * 64 > to {
                return None;
            }
            open = self.open(y, k);
        }
    }

    /// The run of open pixels through `(x, y)`, marked reached, as `(left, right, y)`; `None`
    /// when `(x, y)` is not open.
    fn take_run(&mut self, x: usize, y: usize) -> Option<(usize, usize, usize)> {
        let (k, bit) = (x / 64, x % 64);
        if self.open(y, k) >> bit & 1 == 0 {
            return None;
        }
        // Leftwards: the highest closed bit below `x`, word by word.
        let (mut lk, mut closed) = (k, !self.open(y, k) & (u64::MAX >> (63 - bit)));
        while closed == 0 && lk > 0 {
            lk -= 1;
            closed = !self.open(y, lk);
        }
        let left = if closed == 0 {
            0
        } else {
            lk * 64 + 64 - closed.leading_zeros() as usize
        };
        // Rightwards: the lowest closed bit above `x` (bits past the width are closed), or the
        // row's end when its width is a multiple of 64.
        let (mut rk, mut closed) = (k, !self.open(y, k) & (u64::MAX << bit));
        while closed == 0 && rk + 1 < self.words {
            rk += 1;
            closed = !self.open(y, rk);
        }
        let right = if closed == 0 {
            self.words * 64 - 1
        } else {
            rk * 64 + closed.trailing_zeros() as usize - 1
        };
        for w in left / 64..=right / 64 {
            let lo = if w == left / 64 { left % 64 } else { 0 };
            let hi = if w == right / 64 { right % 64 } else { 63 };
            self.reached[y * self.words + w] |= (u64::MAX >> (63 - hi)) & (u64::MAX << lo);
        }
        Some((left, right, y))
    }
}

/// ORs into `bits` (rows of `width.div_ceil(64)` words) the pixels of `rows` (`width` bytes
/// each) that `keep` accepts.
fn or_packed(bits: &mut [u64], rows: &[u8], width: usize, keep: impl Fn(u8) -> bool) {
    let words = width.div_ceil(64);
    for (bits, row) in bits
        .chunks_exact_mut(words.max(1))
        .zip(rows.chunks_exact(width.max(1)))
    {
        for (word, row) in bits.iter_mut().zip(row.chunks(64)) {
            // One 0/1 byte per pixel (a loop that vectorises), then eight bytes to a byte of
            // bits at a time.
            let mut bytes = [0u8; 64];
            for (b, &p) in bytes.iter_mut().zip(row) {
                *b = u8::from(keep(p));
            }
            *word |= pack_bits(&bytes);
        }
    }
}

/// `bits` (rows of `words` words, `width` pixels each) dilated by a square of half-side `reach`
/// (at most [`MAX_REACH`]): each row's words spread `reach` bits either way, then each row ORs
/// the rows within `reach` of it. Bits past the width stay 0.
///
/// edge-morph's `dilate_square` does this on the byte mask. Dilating `filled` with it and
/// packing the result instead (a throwaway trial) took `merge_fragments` on the 40 Mpx mosaic
/// from medians of 72–104 to 191–279 ms (reach 2, three runs of each in turn, nine calls
/// each), and needs a byte plane or two beside the image's; hence the bit rows here.
fn dilate_bits(bits: &[u64], words: usize, width: usize, reach: usize) -> Vec<u64> {
    let last_word = match width % 64 {
        0 => u64::MAX,
        used => u64::MAX >> (64 - used),
    };
    let mut wide = vec![0u64; bits.len()];
    for (out, row) in wide
        .chunks_exact_mut(words.max(1))
        .zip(bits.chunks_exact(words.max(1)))
    {
        for k in 0..row.len() {
            let (before, word, after) = (
                k.checked_sub(1).map_or(0, |j| row[j]),
                row[k],
                row.get(k + 1).copied().unwrap_or(0),
            );
            let mut spread = word;
            for s in 1..=reach as u32 {
                // Bit x of a row is bit x % 64 of word x / 64: towards larger x is a left shift.
                spread |= word << s | before >> (64 - s) | word >> s | after << (64 - s);
            }
            out[k] = spread;
        }
        if let Some(end) = out.last_mut() {
            *end &= last_word;
        }
    }
    let height = bits.len() / words.max(1);
    let mut tall = vec![0u64; bits.len()];
    for y in 0..height {
        let out = &mut tall[y * words..(y + 1) * words];
        for from in y.saturating_sub(reach)..=(y + reach).min(height - 1) {
            for (o, &w) in out.iter_mut().zip(&wide[from * words..(from + 1) * words]) {
                *o |= w;
            }
        }
    }
    tall
}

/// Bit `i` of the result is `bytes[i]`, for 64 bytes of 0 or 1. Each 8 bytes become a byte
/// of bits by one multiplication: with `b_k` the byte at bits `8k`, the product's top byte
/// holds `b_k` at bit `k` (its terms lie on distinct bits, so nothing carries).
///
/// edge-morph packs its labelling's rows the same way, but for any non-zero byte and a whole
/// row at a time; calling that instead (exported for it, in a throwaway trial, by the row and
/// by the word) took `merge_fragments` on the 40 Mpx mosaic from 62–78 to 79–89 ms (medians of
/// 7 calls, six rounds with each build in turn), so the 0/1 packing stays here.
fn pack_bits(bytes: &[u8; 64]) -> u64 {
    bytes
        .chunks_exact(8)
        .enumerate()
        .fold(0, |word, (j, eight)| {
            let eight = u64::from_le_bytes(eight.try_into().expect("chunks of 8"));
            word | (eight.wrapping_mul(0x0102_0408_1020_4080) >> 56) << (8 * j)
        })
}

/// The median of `image`'s non-zero pixels (the lower middle level of an even count), or
/// `None` when every pixel is zero.
fn seabed_level(image: &GrayImage) -> Option<f64> {
    let mut counts = *Histogram::of(image).counts();
    counts[0] = 0;
    let (lower, _) = Histogram::from_counts(counts).middle_levels()?;
    Some(f64::from(lower))
}

/// `reach` at most [`MAX_REACH`], else an error naming it.
pub(crate) fn check_reach(reach: usize) -> Result<usize> {
    // The message spells MAX_REACH out: `why` is a static string.
    const _: () = assert!(MAX_REACH == 32, "check_reach's message says 32");
    if reach <= MAX_REACH {
        Ok(reach)
    } else {
        Err(Error::InvalidParameter {
            name: "merge reach",
            value: reach as f64,
            why: "must be at most 32 pixels",
        })
    }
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
    use edge_morph::{Connectivity, regions};
    use proptest::strategy::{Just, Strategy};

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
        let merged = merge_fragments(&image, &filled, &regions, 150.0 / 255.0, 0.5, 0, |_| true);
        assert_eq!(merged.unwrap(), vec![None, None, Some(0)]);
    }

    #[test]
    fn a_bridge_below_the_group_level_merges_nothing() {
        // Group level 40 + 0.5 · (150 − 40) = 95: a bridge of 90 is seabed.
        let (image, filled, regions) = scene(40, 90);
        let merged = merge_fragments(&image, &filled, &regions, 150.0 / 255.0, 0.5, 0, |_| true);
        assert_eq!(merged.unwrap(), vec![None; 3]);
        // At a group level of 40 + 0.4 · 110 = 84 it joins them.
        let merged = merge_fragments(&image, &filled, &regions, 150.0 / 255.0, 0.4, 0, |_| true);
        assert_eq!(merged.unwrap(), vec![None, None, Some(0)]);
    }

    #[test]
    fn fragments_within_twice_the_reach_join_across_the_seabed() {
        // Without the bridge, regions 0 and 2 are 4 pixels apart (columns 10–13).
        let (image, filled, regions) = scene(40, 40);
        let merged = |reach| {
            merge_fragments(&image, &filled, &regions, 150.0 / 255.0, 0.5, reach, |_| {
                true
            })
            .unwrap()
        };
        assert_eq!(merged(1), vec![None; 3]);
        assert_eq!(merged(2), vec![None, None, Some(0)]);
    }

    #[test]
    fn only_candidates_are_grouped() {
        let (image, filled, regions) = scene(40, 120);
        // The big fragment is not a detection: the small one stands alone.
        let merged = merge_fragments(&image, &filled, &regions, 150.0 / 255.0, 0.5, 0, |k| k != 0);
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
        let merged = merge_fragments(&image, &filled, &regions, 150.0 / 255.0, 0.5, 0, |_| true);
        assert_eq!(merged.unwrap(), vec![None, Some(0)]);
    }

    proptest::proptest! {
        /// A flood reaches exactly the pixels of its component among the pixels above the
        /// level or within `reach` of the mask (edge-morph's square dilation), as the crate's
        /// labelling (8-connected) finds them.
        #[test]
        fn a_flood_reaches_its_component_and_nothing_else(
            (w, h, pixels, set) in (
                proptest::prop_oneof![1usize..24, 60usize..70, 126usize..131],
                1usize..24,
            ).prop_flat_map(|(w, h)| (
                Just(w),
                Just(h),
                proptest::collection::vec(0u8..=255, w * h),
                proptest::collection::vec(proptest::bool::weighted(0.2), w * h),
            )),
            level in 100u8..200,
            seed in 0usize..3200,
            reach in proptest::prop_oneof![Just(0usize), 1usize..4, Just(MAX_REACH)],
        ) {
            let image = GrayImage::from_raw(w as u32, h as u32, pixels).unwrap();
            let filled = Mask::from_fn(w, h, |x, y| set[y * w + x]);
            let near = edge_morph::dilate_square(filled.view(), 2 * reach + 1).unwrap();
            let members = Mask::from_fn(w, h, |x, y| {
                image.get_pixel(x as u32, y as u32).0[0] > level || near.get(x, y)
            });
            // The seed: some member pixel.
            let all: Vec<(usize, usize)> = (0..h)
                .flat_map(|y| (0..w).map(move |x| (x, y)))
                .filter(|&(x, y)| members.get(x, y))
                .collect();
            let Some(&(x, y)) = all.get(seed % all.len().max(1)) else {
                return Ok(());
            };
            let labels = edge_morph::label(members.view(), Connectivity::Eight).labels;
            let mut groups = Groups::new(&image, &filled, level, reach);
            groups.flood(x, y);
            for py in 0..h {
                for px in 0..w {
                    proptest::prop_assert_eq!(
                        groups.reached(px, py),
                        labels[py * w + px] == labels[y * w + x],
                        "pixel ({}, {})", px, py
                    );
                }
            }
        }
    }

    #[test]
    fn bytes_pack_to_their_bits() {
        for seed in 0..200u64 {
            let bytes: [u8; 64] = std::array::from_fn(|i| {
                u8::from(
                    (seed.wrapping_mul(0x9e37_79b9) >> (i % 61)) & 1 == 1 || i as u64 == seed % 64,
                )
            });
            let expected = (0..64).fold(0u64, |w, i| w | u64::from(bytes[i]) << i);
            assert_eq!(pack_bits(&bytes), expected, "seed {seed}");
        }
        assert_eq!(pack_bits(&[1; 64]), u64::MAX);
        assert_eq!(pack_bits(&[0; 64]), 0);
    }

    #[test]
    fn blank_constant_and_bad_inputs() {
        let (image, filled, regions) = scene(40, 120);
        let blank = GrayImage::new(60, 20);
        let merged = merge_fragments(&blank, &filled, &regions, 0.5, 0.5, 0, |_| true).unwrap();
        assert_eq!(merged, vec![None; 3], "no data: nothing to group on");
        // A level at or below the seabed's has nothing between them.
        let merged = merge_fragments(&image, &filled, &regions, 30.0 / 255.0, 0.5, 0, |_| true);
        assert_eq!(merged.unwrap(), vec![None; 3]);
        for bad in [-0.1, 1.5, f64::NAN] {
            let e = merge_fragments(&image, &filled, &regions, 0.5, bad, 0, |_| true).unwrap_err();
            assert!(e.to_string().contains("merge fraction"), "{e}");
        }
        let e = merge_fragments(&image, &filled, &regions, 0.5, 0.5, MAX_REACH + 1, |_| true);
        assert!(e.unwrap_err().to_string().contains("merge reach"));
        let small = Mask::new(10, 10);
        let e = merge_fragments(&image, &small, &[], 0.5, 0.5, 0, |_| true).unwrap_err();
        assert!(e.to_string().contains("60 x 20"), "{e}");
        let e = merge_fragments(
            &image,
            &filled,
            &regions[..2],
            150.0 / 255.0,
            0.5,
            0,
            |_| true,
        );
        assert!(e.unwrap_err().to_string().contains("2 regions given"));
        // Regions that are not the mask's (here of an empty one) are an error too.
        let empty = Mask::new(60, 20);
        let e = merge_fragments(&image, &empty, &regions, 150.0 / 255.0, 0.5, 0, |_| true);
        assert!(e.is_err(), "3 regions, none in the mask");
    }
}
