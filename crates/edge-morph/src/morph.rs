//! Binary morphology with MATLAB semantics: `bwareaopen`, `bwmorph(…,'bridge')`,
//! `imdilate(…, ones(n))` and `imfill(…,'holes')`.

use crate::bands::{band_rows_mut, on_threads, row_bands, streaming_pass_bands};
use crate::components::{Components, Connectivity};
use crate::error::{Error, Result};
use crate::mask::{Mask, MaskView, look_up_codes};

/// `bwareaopen(BW, min_area, conn)`: keeps the components with at least `min_area` pixels.
/// O(pixels).
///
/// ```
/// use edge_morph::{Connectivity, Mask, area_open};
/// let mask = Mask::from_fn(6, 1, |x, _| x != 2); // runs of 2 and 3 pixels
/// assert_eq!(area_open(mask.view(), 3, Connectivity::Eight).count(), 3);
/// ```
pub fn area_open(mask: MaskView<'_>, min_area: u64, connectivity: Connectivity) -> Mask {
    area_open_in(mask, min_area, connectivity, 1)
}

/// [`area_open`] labelling in `bands` row bands ([`Components::in_bands`]).
pub(crate) fn area_open_in(
    mask: MaskView<'_>,
    min_area: u64,
    connectivity: Connectivity,
    bands: usize,
) -> Mask {
    let components = Components::in_bands(mask, true, connectivity, bands);
    let areas = components.areas();
    let mut out = Mask::new(mask.width(), mask.height());
    let rows = streaming_pass_bands(mask.width(), mask.height(), bands);
    paint(&mut out, None, &components, |c| areas[c] >= min_area, &rows);
    out
}

/// The number of components with fewer than `below` pixels: exactly those that
/// [`area_open`] with `min_area = below` removes (the improved Otsu's N_x).
pub fn count_small_components(mask: MaskView<'_>, below: u64, connectivity: Connectivity) -> usize {
    count_small_components_on(mask, below, connectivity, 1)
}

/// [`count_small_components`] in row bands on `threads` threads (0 counts as 1): the same
/// count, the bands' components joined where they touch across band borders.
///
/// ```
/// use edge_morph::{Connectivity, Mask, count_small_components, count_small_components_on};
/// let specks = Mask::from_fn(40, 40, |x, y| (x * 7 + y * 3) % 11 == 0);
/// let one = count_small_components(specks.view(), 5, Connectivity::Eight);
/// assert_eq!(count_small_components_on(specks.view(), 5, Connectivity::Eight, 3), one);
/// ```
pub fn count_small_components_on(
    mask: MaskView<'_>,
    below: u64,
    connectivity: Connectivity,
    threads: usize,
) -> usize {
    Components::in_bands(mask, true, connectivity, threads)
        .areas()
        .iter()
        .filter(|&&a| a < below)
        .count()
}

/// `imfill(BW, 'holes')`: sets every background pixel that a background path of the given
/// connectivity cannot reach from the image border. MATLAB's default treats the background as
/// [`Connectivity::Four`] (`imfill(BW, 8, 'holes')` is `Eight`). O(pixels).
///
/// ```
/// use edge_morph::{Connectivity, Mask, fill_holes};
/// let ring = Mask::from_fn(5, 5, |x, y| x.abs_diff(2).max(y.abs_diff(2)) == 1);
/// assert_eq!(fill_holes(ring.view(), Connectivity::Four).count(), 9);
/// ```
pub fn fill_holes(mask: MaskView<'_>, background: Connectivity) -> Mask {
    fill_holes_in(mask, background, 1)
}

/// [`fill_holes`] labelling in `bands` row bands ([`Components::in_bands`]).
pub(crate) fn fill_holes_in(mask: MaskView<'_>, background: Connectivity, bands: usize) -> Mask {
    let (w, h) = (mask.width() as u32, mask.height() as u32);
    let components = Components::in_bands(mask, false, background, bands);
    let mut touches_border = vec![false; components.count];
    for (run, c) in components.iter() {
        if run.y == 0 || run.y + 1 == h || run.x0 == 0 || run.x1 == w {
            touches_border[c] = true;
        }
    }
    let mut out = Mask::new(mask.width(), mask.height());
    let rows = streaming_pass_bands(mask.width(), mask.height(), bands);
    let keep = |c: usize| !touches_border[c];
    paint(&mut out, Some(mask), &components, keep, &rows);
    out
}

/// Sets the pixels of the components for which `keep` is true, over a copy of `base` when
/// given, in the row bands `rows`, each on its own thread (a streaming pass: one band per
/// 16 Mpx, since at 8 Mpx the paint takes about a millisecond).
fn paint(
    out: &mut Mask,
    base: Option<MaskView<'_>>,
    components: &Components,
    keep: impl Fn(usize) -> bool + Sync,
    rows: &[std::ops::Range<usize>],
) {
    let w = out.width();
    let band_bytes = band_rows_mut(out.bytes_mut(), w, rows);
    on_threads(
        rows.iter().cloned().zip(band_bytes).collect(),
        |(rows, bytes)| {
            for (y, row) in rows.zip(bytes.chunks_exact_mut(w.max(1))) {
                if let Some(base) = base {
                    row.copy_from_slice(base.row(y));
                }
                for (x0, x1, c) in components.row_runs(y) {
                    if keep(c as usize) {
                        row[x0 as usize..x1 as usize].fill(1);
                    }
                }
            }
        },
    );
}

/// `imdilate(BW, ones(side))` for an odd `side`: pixels outside the image are background.
///
/// A square of side `2r + 1` is `r` successive 3×3 dilations, and each 3×3 dilation is a
/// horizontal then a vertical 3-wide OR over contiguous rows (vectorised by the compiler).
/// O(pixels · r).
///
/// ```
/// use edge_morph::{Mask, dilate_square};
/// let dot = Mask::from_fn(5, 5, |x, y| x == 2 && y == 2);
/// assert_eq!(dilate_square(dot.view(), 3).unwrap().count(), 9);
/// assert_eq!(dilate_square(dot.view(), 5).unwrap().count(), 25);
/// ```
pub fn dilate_square(mask: MaskView<'_>, side: usize) -> Result<Mask> {
    dilate_square_in(mask, side, 1)
}

/// [`dilate_square`] with each 3×3 pass's output rows split into `bands` bands, each on its
/// own thread (an output row reads only the input rows around it).
pub(crate) fn dilate_square_in(mask: MaskView<'_>, side: usize, bands: usize) -> Result<Mask> {
    if side % 2 == 0 {
        return Err(Error::EvenStructuringElement(side));
    }
    if side == 1 {
        return Ok(mask.to_mask());
    }
    let mut out = Mask::new(mask.width(), mask.height());
    dilate3_in(mask, &mut out, bands);
    for _ in 1..side / 2 {
        let previous = out.clone();
        dilate3_in(previous.view(), &mut out, bands);
    }
    Ok(out)
}

/// One 3×3 dilation of `src` into `out` (the same size), in row bands.
fn dilate3_in(src: MaskView<'_>, out: &mut Mask, bands: usize) {
    let (w, h) = (src.width(), src.height());
    if w == 0 || h == 0 {
        return;
    }
    let rows = row_bands(h, bands);
    let band_bytes = band_rows_mut(out.bytes_mut(), w, &rows);
    on_threads(
        rows.into_iter().zip(band_bytes).collect(),
        |(rows, bytes)| {
            dilate3_rows(src, rows, bytes);
        },
    );
}

/// Rows `rows` of one 3×3 dilation of `src` into `out` (those rows' bytes): a horizontal
/// 3-wide OR of each input row, kept for the three output rows that read it in a ring of
/// three rows, then a vertical OR of three of them (both loops vectorised by the compiler).
/// No image-sized scratch plane for the horizontal pass. `rows` is not empty.
fn dilate3_rows(src: MaskView<'_>, rows: std::ops::Range<usize>, out: &mut [u8]) {
    let (w, h) = (src.width(), src.height());
    // Horizontal: s[x] = min(1, src[x − 1] | src[x] | src[x + 1]).
    let horizontal = |y: usize, dst: &mut [u8]| {
        let row = src.row(y);
        dst.copy_from_slice(row);
        if w > 1 {
            or_into(&mut dst[1..], &row[..w - 1]);
            or_into(&mut dst[..w - 1], &row[1..]);
        }
        for d in dst.iter_mut() {
            *d = (*d).min(1);
        }
    };
    // Input row `y`'s horizontal OR in slot `y % 3`.
    let mut ring: [Vec<u8>; 3] = std::array::from_fn(|_| vec![0; w]);
    for y in rows.start.saturating_sub(1)..=rows.start {
        horizontal(y, &mut ring[y % 3]);
    }
    // Vertical: out[y] = s[y − 1] | s[y] | s[y + 1].
    for (y, dst) in rows.zip(out.chunks_exact_mut(w)) {
        if y + 1 < h {
            horizontal(y + 1, &mut ring[(y + 1) % 3]);
        }
        dst.copy_from_slice(&ring[y % 3]);
        if y > 0 {
            or_into(dst, &ring[(y - 1) % 3]);
        }
        if y + 1 < h {
            or_into(dst, &ring[(y + 1) % 3]);
        }
    }
}

/// `dst[x] |= src[x]`, a loop the compiler vectorises.
#[inline]
fn or_into(dst: &mut [u8], src: &[u8]) {
    for (d, s) in dst.iter_mut().zip(src) {
        *d |= *s;
    }
}

/// Neighbour bit positions in a 3×3 index: `bit(dx, dy) = 3·(dx + 1) + (dy + 1)` (column-major
/// groups of three, so moving one column right is a shift by 3).
const fn bit(dx: i32, dy: i32) -> u32 {
    (3 * (dx + 1) + (dy + 1)) as u32
}

/// The eight neighbours in ring order (clockwise from north-west): consecutive entries are
/// 8-adjacent to each other.
const RING: [(i32, i32); 8] = [
    (-1, -1),
    (0, -1),
    (1, -1),
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
];

/// Whether `bwmorph 'bridge'` turns on a background centre with this neighbourhood.
///
/// Rule (checked against Octave's table, see the reference README): the neighbours form at
/// least two 8-connected groups among themselves, except when they are exactly two corners of
/// one side (e.g. `1 0 1 / 0 0 0 / 0 0 0`).
fn bridge_turns_on(index: u32) -> bool {
    let on = |(dx, dy): (i32, i32)| index >> bit(dx, dy) & 1 == 1;
    let ring: Vec<bool> = RING.iter().map(|&p| on(p)).collect();
    let n = ring.iter().filter(|&&b| b).count();
    if n < 2 {
        return false;
    }
    // Groups of neighbours: ring-consecutive pixels touch; two edge neighbours also touch
    // across a corner gap (N and E are diagonal neighbours).
    let mut group = [usize::MAX; 8];
    let mut groups = 0;
    for start in 0..8 {
        if !ring[start] || group[start] != usize::MAX {
            continue;
        }
        let mut stack = vec![start];
        group[start] = groups;
        while let Some(i) = stack.pop() {
            for j in 0..8 {
                if ring[j] && group[j] == usize::MAX && ring_adjacent(i, j) {
                    group[j] = groups;
                    stack.push(j);
                }
            }
        }
        groups += 1;
    }
    let corners_of_one_side = n == 2
        && [(0, 2), (2, 4), (4, 6), (6, 0)]
            .iter()
            .any(|&(a, b)| ring[a] && ring[b]);
    groups >= 2 && !corners_of_one_side
}

/// 8-adjacency of two ring positions (as pixels of the 3×3 block, centre excluded).
fn ring_adjacent(i: usize, j: usize) -> bool {
    let (a, b) = (RING[i], RING[j]);
    i != j && (a.0 - b.0).abs() <= 1 && (a.1 - b.1).abs() <= 1
}

/// The 512-entry `bridge` table: output bit for every 3×3 neighbourhood index.
fn bridge_lut() -> [bool; 512] {
    let mut lut = [false; 512];
    for (index, out) in lut.iter_mut().enumerate() {
        let centre = index as u32 >> bit(0, 0) & 1 == 1;
        *out = centre || bridge_turns_on(index as u32);
    }
    lut
}

/// `bwmorph(BW, 'bridge')`: one pass of the 3×3 bridge table, zero padding outside.
///
/// ```
/// use edge_morph::{Mask, bridge};
/// // MATLAB's documented example: [1 0 0; 1 0 1; 0 0 1] -> [1 1 0; 1 1 1; 0 1 1]
/// let m = Mask::from_bytes(3, 3, vec![1, 0, 0, 1, 0, 1, 0, 0, 1]).unwrap();
/// assert_eq!(bridge(m.view()).as_bytes(), &[1, 1, 0, 1, 1, 1, 0, 1, 1]);
/// ```
pub fn bridge(mask: MaskView<'_>) -> Mask {
    bridge_in(mask, 1)
}

/// [`bridge`] with its output rows split into `bands` bands, each on its own thread (every
/// output row reads only the input rows around it).
pub(crate) fn bridge_in(mask: MaskView<'_>, bands: usize) -> Mask {
    let lut = bridge_lut();
    let (w, h) = (mask.width(), mask.height());
    let mut out = Mask::new(w, h);
    let rows = row_bands(h, bands);
    let band_bytes = band_rows_mut(out.bytes_mut(), w, &rows);
    let zero_row = vec![0u8; w];
    on_threads(
        rows.into_iter().zip(band_bytes).collect(),
        |(rows, bytes)| {
            // Each column's three pixels as 3 bits (up, centre, down), with a zero column on
            // either side; then each pixel's 9-bit index from three shifted slices of them, and
            // the table: three straight loops, the first two vectorised, instead of one that
            // gathers nine pixels per output pixel.
            let (mut columns, mut codes) = (vec![0u8; w + 2], vec![0u16; w]);
            for (y, out_row) in rows.zip(bytes.chunks_exact_mut(w.max(1))) {
                let up = if y > 0 { mask.row(y - 1) } else { &zero_row };
                let mid = mask.row(y);
                let down = if y + 1 < h {
                    mask.row(y + 1)
                } else {
                    &zero_row
                };
                for (((c, &u), &m), &d) in columns[1..=w].iter_mut().zip(up).zip(mid).zip(down) {
                    *c = u8::from(u != 0) | u8::from(m != 0) << 1 | u8::from(d != 0) << 2;
                }
                // The window's three columns occupy bits 0–2, 3–5 and 6–8 of its index.
                let (left, centre, right) = (&columns[..w], &columns[1..=w], &columns[2..w + 2]);
                for (((code, &l), &c), &r) in codes.iter_mut().zip(left).zip(centre).zip(right) {
                    *code = u16::from(l) | u16::from(c) << 3 | u16::from(r) << 6;
                }
                // Runs of 32 empty windows skip the table (the area opening leaves a sparse
                // mask). Looking every code up, the bridge took 6.3–7.6 ms on the 8 Mpx mosaic,
                // against 4.7–5.7 ms (six traces of 10 pipelines, the two in turn, 2026-12-20).
                look_up_codes(&codes, out_row, 32, 0, |code| {
                    u8::from(lut[usize::from(code) & 511])
                });
            }
        },
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::strategy::{Just, Strategy};

    #[test]
    fn bridge_table_has_119_new_pixels_like_octave() {
        let lut = bridge_lut();
        let turned_on = (0..512u32)
            .filter(|&i| i >> bit(0, 0) & 1 == 0 && lut[i as usize])
            .count();
        assert_eq!(turned_on, 119);
        // An empty window stays empty: `bridge_in` skips the table for codes of 0.
        assert!(!lut[0]);
        // Foreground centres always stay.
        assert!(
            (0..512u32)
                .filter(|&i| i >> bit(0, 0) & 1 == 1)
                .all(|i| lut[i as usize])
        );
    }

    proptest::proptest! {
        /// Painting in row bands (any number, more than rows included), over a copy of the
        /// mask or not, sets the same pixels as painting in one.
        #[test]
        fn banded_paint_is_one_band_paint(
            (w, h, bits) in (1usize..30, 1usize..30).prop_flat_map(|(w, h)| {
                (Just(w), Just(h), proptest::collection::vec(proptest::bool::ANY, w * h))
            }),
            bands in 2usize..40,
            over_the_mask in proptest::bool::ANY,
        ) {
            let mask = Mask::from_fn(w, h, |x, y| bits[y * w + x]);
            let components = Components::of(mask.view(), true, Connectivity::Eight);
            let base = over_the_mask.then(|| mask.view());
            let keep = |c: usize| c % 3 != 1;
            let mut one = Mask::new(w, h);
            paint(&mut one, base, &components, keep, &row_bands(h, 1));
            let mut banded = Mask::new(w, h);
            paint(&mut banded, base, &components, keep, &row_bands(h, bands));
            proptest::prop_assert_eq!(banded, one);
        }
    }

    #[test]
    fn two_corners_of_one_side_stay_background() {
        let idx = 1 << bit(-1, -1) | 1 << bit(1, -1);
        assert!(!bridge_turns_on(idx));
        let opposite = 1 << bit(-1, -1) | 1 << bit(1, 1);
        assert!(bridge_turns_on(opposite));
    }
}
