//! Run-based two-pass connected components (union-find over horizontal runs).
//!
//! A row is split into maximal runs of the wanted value; each run is united with the runs of
//! the row above that touch it (overlap for 4-connectivity, overlap or diagonal contact for
//! 8-connectivity). Roots are always the smaller run index, so the root of a component is its
//! first run in raster order, and numbering roots in run order labels components in raster
//! order of their first pixel. Work is O(pixels) for the scan plus O(runs · α) for the unions;
//! memory is O(runs). Every binary operation of the crate that needs components (labelling,
//! `area_open`, `fill_holes`, `count_small_components`) runs through [`Components`]; Canny's
//! hysteresis floods its candidates instead, and counts the improved Otsu's N_x as it goes.

use crate::bands::{on_threads, row_bands, streaming_pass_bands};
use crate::mask::MaskView;

/// Pixel adjacency used for components.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Connectivity {
    /// Edge neighbours only (N, S, E, W).
    Four,
    /// Edge and corner neighbours: MATLAB's default for `bwlabel`, `bwareaopen`, `regionprops`.
    #[default]
    Eight,
}

/// A maximal horizontal run `[x0, x1)` of equal pixels on row `y`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Run {
    pub y: u32,
    pub x0: u32,
    pub x1: u32,
}

impl Run {
    pub fn len(&self) -> u64 {
        u64::from(self.x1 - self.x0)
    }
}

/// The components of the pixels equal to one value, as runs with a component index each.
///
/// Memory: 8 bytes per run (its span; rows are implied by `row_start`), 4 for its component,
/// and 12 per provisional label during the scan; the run vectors are sized by a counting pass
/// first, so they never grow by copying. Labelled in row bands
/// ([`Components::in_bands`]), the runs stay in their bands' vectors: joining them into one
/// would copy every run on one thread, with both copies alive.
#[derive(Debug)]
pub(crate) struct Components {
    /// Consecutive row bands covering the image's rows in order (one, unless labelled in
    /// bands).
    bands: Vec<BandRuns>,
    pub count: usize,
}

/// The runs of a band of rows.
#[derive(Debug)]
struct BandRuns {
    /// The band's first row in the image.
    first_row: usize,
    /// `[x0, x1)` of every run, row by row.
    spans: Vec<(u32, u32)>,
    /// The band's row `y`'s runs are `spans[row_start[y]..row_start[y + 1]]`.
    row_start: Vec<usize>,
    /// Component index (0-based, raster order of first pixel) of each run.
    component_of_run: Vec<u32>,
}

impl BandRuns {
    /// `(x0, x1, component)` of each run of the band's row `y`, left to right.
    fn row_runs(&self, y: usize) -> impl Iterator<Item = (u32, u32, u32)> + '_ {
        let runs = self.row_start[y]..self.row_start[y + 1];
        self.spans[runs.clone()]
            .iter()
            .zip(&self.component_of_run[runs])
            .map(|(&(x0, x1), &c)| (x0, x1, c))
    }

    fn rows(&self) -> usize {
        self.row_start.len() - 1
    }
}

/// The same runs with the same components, in the same order, however the rows are banded.
impl PartialEq for Components {
    fn eq(&self, other: &Self) -> bool {
        self.count == other.count && self.iter().eq(other.iter())
    }
}

impl Components {
    /// Components of the foreground (`value = true`) or background pixels of `mask`.
    pub fn of(mask: MaskView<'_>, value: bool, connectivity: Connectivity) -> Self {
        let (w, h) = (mask.width(), mask.height());
        // Pass 1: every row packed to bits (1/8 byte per pixel), and the runs counted.
        let words = w.div_ceil(64);
        let mut packed = vec![0u64; words * h];
        let mut total_runs = 0;
        for (y, bits) in packed.chunks_exact_mut(words.max(1)).enumerate().take(h) {
            pack_row(mask.row(y), value, bits);
            total_runs += count_runs(bits);
        }
        let mut spans = Vec::with_capacity(total_runs);
        let mut row_start = Vec::with_capacity(h + 1);
        // Provisional labels during the scan; component indices after it.
        let mut labels: Vec<u32> = Vec::with_capacity(total_runs);
        let mut sets = Equivalences::with_capacity(total_runs);
        // Runs touch when they overlap after widening by `reach` (diagonal contact for 8).
        let reach = u32::from(connectivity == Connectivity::Eight);
        let mut prev_start = 0usize;
        for y in 0..h {
            let row_begin = spans.len();
            row_start.push(row_begin);
            push_runs(&packed[y * words..(y + 1) * words], w as u32, &mut spans);
            let mut i = prev_start;
            for j in row_begin..spans.len() {
                let (b0, b1) = spans[j];
                // Runs above that end (widened) before b starts touch no later run either.
                while i < row_begin && spans[i].1 + reach <= b0 {
                    i += 1;
                }
                let mut label = None;
                let mut k = i;
                while k < row_begin && spans[k].0 < b1 + reach {
                    let above = labels[k];
                    label = Some(match label {
                        None => sets.representative(above),
                        Some(l) => sets.union(l, above),
                    });
                    k += 1;
                }
                labels.push(label.unwrap_or_else(|| sets.new_set()));
            }
            prev_start = row_begin;
        }
        row_start.push(spans.len());
        let count = sets.number_components(&mut labels);
        let band = BandRuns {
            first_row: 0,
            spans,
            row_start,
            component_of_run: labels,
        };
        Self {
            bands: vec![band],
            count,
        }
    }

    /// `(x0, x1, component)` of each run of row `y`, left to right.
    pub fn row_runs(&self, y: usize) -> impl Iterator<Item = (u32, u32, u32)> + '_ {
        let band = &self.bands[self.bands.partition_point(|b| b.first_row <= y) - 1];
        band.row_runs(y - band.first_row)
    }

    /// Pixel count of each component.
    pub fn areas(&self) -> Vec<u64> {
        let mut areas = vec![0u64; self.count];
        for (run, c) in self.iter() {
            areas[c] += run.len();
        }
        areas
    }

    /// Iterates `(run, component)` in raster order.
    pub fn iter(&self) -> impl Iterator<Item = (Run, usize)> + '_ {
        self.bands.iter().flat_map(|band| {
            (0..band.rows()).flat_map(move |y| {
                let row = (band.first_row + y) as u32;
                band.row_runs(y)
                    .map(move |(x0, x1, c)| (Run { y: row, x0, x1 }, c as usize))
            })
        })
    }
}

impl Components {
    /// [`Components::of`] computed in `bands` row bands, each on its own thread (0 or 1: on
    /// this thread), and joined where runs of neighbouring bands touch across their border:
    /// the same runs, components and numbering (raster order of first pixel).
    pub fn in_bands(
        mask: MaskView<'_>,
        value: bool,
        connectivity: Connectivity,
        bands: usize,
    ) -> Self {
        // A few operations per run: on the bands' threads only where a pass streaming the
        // pixels would be, since starting them costs more below.
        let relabel_on_threads = streaming_pass_bands(mask.width(), mask.height(), bands).len() > 1;
        Self::joined_in_bands(mask, value, connectivity, bands, relabel_on_threads)
    }

    /// [`Components::in_bands`], the bands' runs relabelled on their own threads or not.
    fn joined_in_bands(
        mask: MaskView<'_>,
        value: bool,
        connectivity: Connectivity,
        bands: usize,
        relabel_on_threads: bool,
    ) -> Self {
        let h = mask.height();
        let rows = row_bands(h, bands);
        if rows.len() == 1 {
            return Self::of(mask, value, connectivity);
        }
        let parts = on_threads(rows.clone(), |rows| {
            Self::of(mask.rows(rows), value, connectivity)
        });
        // Component `c` of band `b` is the provisional label `first[b] + c` of one set of
        // equivalences over all bands. Labels first appear in the bands' runs in the order
        // of their numbers (each band numbers its components by first pixel, and the bands
        // come in row order), so numbering the sets in label order numbers the components
        // in raster order of first pixel, as `of` does.
        let first: Vec<u32> = parts
            .iter()
            .scan(0, |next, part| {
                Some(std::mem::replace(next, *next + part.count as u32))
            })
            .collect();
        let labels = parts.iter().map(|p| p.count).sum();
        let mut sets = Equivalences::with_capacity(labels);
        for _ in 0..labels {
            sets.new_set();
        }
        let reach = u32::from(connectivity == Connectivity::Eight);
        for b in 1..rows.len() {
            let above: Vec<_> = parts[b - 1].row_runs(rows[b - 1].len() - 1).collect();
            let below: Vec<_> = parts[b].row_runs(0).collect();
            // Both rows' runs are sorted and disjoint: advance whichever ends first.
            let (mut i, mut j) = (0, 0);
            while let (Some(&(a0, a1, ca)), Some(&(b0, b1, cb))) = (above.get(i), below.get(j)) {
                if a0 < b1 + reach && b0 < a1 + reach {
                    let above = sets.representative(first[b - 1] + ca);
                    sets.union(above, first[b] + cb);
                }
                if a1 < b1 {
                    i += 1;
                } else {
                    j += 1;
                }
            }
        }
        let mut number: Vec<u32> = (0..labels as u32).collect();
        let count = sets.number_components(&mut number);
        let bands = parts
            .into_iter()
            .zip(&rows)
            .zip(first)
            .map(|((part, rows), first)| {
                let mut band = part.bands.into_iter().next().expect("one band per part");
                band.first_row = rows.start;
                (band, first)
            });
        let relabel = |(mut band, first): (BandRuns, u32)| {
            for c in &mut band.component_of_run {
                *c = number[(first + *c) as usize];
            }
            band
        };
        let bands: Vec<_> = bands.collect();
        let bands = if relabel_on_threads {
            on_threads(bands, relabel)
        } else {
            bands.into_iter().map(relabel).collect()
        };
        Self { bands, count }
    }
}

/// Label equivalences with an always-current representative table (He, Chao & Suzuki 2008):
/// `representative` is one lookup; `union` relabels the members of the smaller set, so each
/// label moves O(log n) times in total. Each set is a linked list through `next`.
struct Equivalences {
    representative: Vec<u32>,
    next: Vec<u32>,
    size: Vec<u32>,
}

const END: u32 = u32::MAX;

impl Equivalences {
    fn with_capacity(n: usize) -> Self {
        Self {
            representative: Vec::with_capacity(n),
            next: Vec::with_capacity(n),
            size: Vec::with_capacity(n),
        }
    }

    fn new_set(&mut self) -> u32 {
        let l = self.representative.len() as u32;
        self.representative.push(l);
        self.next.push(END);
        self.size.push(1);
        l
    }

    #[inline]
    fn representative(&self, label: u32) -> u32 {
        self.representative[label as usize]
    }

    /// Merges the sets of representative `a` and label `b`; returns the new representative.
    #[inline]
    fn union(&mut self, a: u32, b: u32) -> u32 {
        let b = self.representative(b);
        if a == b {
            return a;
        }
        let (big, small) = if self.size[a as usize] >= self.size[b as usize] {
            (a, b)
        } else {
            (b, a)
        };
        // Relabel the small list, then splice it in after the big list's head.
        let mut member = small;
        let mut last = small;
        while member != END {
            self.representative[member as usize] = big;
            last = member;
            member = self.next[member as usize];
        }
        self.next[last as usize] = self.next[big as usize];
        self.next[big as usize] = small;
        self.size[big as usize] += self.size[small as usize];
        big
    }

    /// Replaces each provisional label by its component's number, counting components in
    /// the order of their first label (raster order of first pixel). Returns the count.
    fn number_components(mut self, labels: &mut [u32]) -> usize {
        // The set sizes are no longer needed: their storage numbers the representatives.
        let number = &mut self.size;
        number.fill(END);
        let mut count = 0u32;
        for l in labels.iter_mut() {
            let r = self.representative[*l as usize] as usize;
            if number[r] == END {
                number[r] = count;
                count += 1;
            }
            *l = number[r];
        }
        count as usize
    }
}

/// The number of maximal runs of set bits in a packed row: bits set whose left neighbour is
/// clear.
fn count_runs(bits: &[u64]) -> usize {
    let mut carry = 0u64;
    bits.iter()
        .map(|&word| {
            let starts = word & !((word << 1) | carry);
            carry = word >> 63;
            starts.count_ones() as usize
        })
        .sum()
}

/// Packs `row` into bits (bit `x % 64` of word `x / 64`), set where the pixel equals `value`;
/// bits past the row's end are 0.
#[inline]
fn pack_row(row: &[u8], value: bool, bits: &mut [u64]) {
    for (word, pixels) in bits.iter_mut().zip(row.chunks(64)) {
        let mut packed = 0u64;
        for (k, bytes) in pixels.chunks(8).enumerate() {
            let byte = match <[u8; 8]>::try_from(bytes) {
                Ok(eight) => nonzero_bits(u64::from_le_bytes(eight)),
                Err(_) => bytes
                    .iter()
                    .enumerate()
                    .fold(0, |acc, (i, &b)| acc | u8::from(b != 0) << i),
            };
            packed |= u64::from(byte) << (8 * k);
        }
        if !value {
            packed = !packed;
        }
        if pixels.len() < 64 {
            packed &= (1u64 << pixels.len()) - 1;
        }
        *word = packed;
    }
}

/// Bit `i` set iff byte `i` of `word` is non-zero (a carry-free multiply gathers the bytes'
/// flags into the top byte).
#[inline]
fn nonzero_bits(word: u64) -> u8 {
    const LOW7: u64 = 0x7F7F_7F7F_7F7F_7F7F;
    let high = (((word & LOW7) + LOW7) | word) & !LOW7;
    ((high >> 7).wrapping_mul(0x0102_0408_1020_4080) >> 56) as u8
}

/// Appends the maximal runs of set bits: transitions are the set bits of `word ^ (word << 1)`,
/// visited with `trailing_zeros`, so the cost follows the number of runs, not of pixels.
#[inline]
fn push_runs(bits: &[u64], width: u32, runs: &mut Vec<(u32, u32)>) {
    let mut carry = 0u64;
    let mut open = false;
    let mut start = 0u32;
    for (i, &word) in bits.iter().enumerate() {
        let mut edges = word ^ ((word << 1) | carry);
        carry = word >> 63;
        while edges != 0 {
            let x = i as u32 * 64 + edges.trailing_zeros();
            edges &= edges - 1;
            if open {
                runs.push((start, x));
            } else {
                start = x;
            }
            open = !open;
        }
    }
    if open {
        runs.push((start, width));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mask::Mask;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// Components in row bands, joined across the borders, are the whole mask's (the same
        /// runs, components and numbering), for either value and connectivity and any number
        /// of bands (more bands than rows too), on sparse to dense masks, with the runs
        /// relabelled on the bands' threads or on this one.
        #[test]
        fn banded_components_are_the_whole_masks(
            (w, h, bits) in (1usize..40, 1usize..40).prop_flat_map(|(w, h)| {
                let density = prop_oneof![Just(0.1), Just(0.5), Just(0.9)];
                (Just(w), Just(h), density.prop_flat_map(move |p| {
                    prop::collection::vec(prop::bool::weighted(p), w * h)
                }))
            }),
            bands in 1usize..9,
            value in any::<bool>(),
            eight in any::<bool>(),
            relabel_on_threads in any::<bool>(),
        ) {
            let mask = Mask::from_fn(w, h, |x, y| bits[y * w + x]);
            let connectivity = if eight { Connectivity::Eight } else { Connectivity::Four };
            let whole = Components::of(mask.view(), value, connectivity);
            let banded =
                Components::joined_in_bands(mask.view(), value, connectivity, bands, relabel_on_threads);
            prop_assert_eq!(banded, whole);
        }
    }

    /// Two megapixels of speckle, relabelled on the bands' threads: tens of thousands of
    /// components over a border, more than the small masks above reach.
    #[test]
    fn bands_of_a_megapixel_relabel_on_threads_as_one_band_would() {
        let (w, h) = (2048, 1024);
        // Speckle binarised near its Otsu level: a third foreground, in grains.
        let speckle = test_fixtures::sonar_like_image(w as u32, h as u32, 1);
        let mask = Mask::above(&speckle, 44);
        for (value, connectivity) in [(true, Connectivity::Eight), (false, Connectivity::Four)] {
            let whole = Components::of(mask.view(), value, connectivity);
            assert!(whole.count > 10_000, "{} components", whole.count);
            let banded = Components::joined_in_bands(mask.view(), value, connectivity, 2, true);
            assert_eq!(banded, whole);
        }
    }

    #[test]
    fn nonzero_bits_flags_each_byte() {
        assert_eq!(nonzero_bits(0), 0);
        assert_eq!(nonzero_bits(0x0100_0000_0000_00FF), 0b1000_0001);
        assert_eq!(nonzero_bits(0x8000_0000_0080_0100), 0b1000_0110);
        assert_eq!(nonzero_bits(u64::MAX), 0xFF);
    }

    #[test]
    fn runs_cover_word_boundaries_and_row_ends() {
        for w in [1usize, 63, 64, 65, 130] {
            for pattern in 0..4 {
                let row: Vec<u8> = (0..w)
                    .map(|x| u8::from((x / (pattern + 1)) % 2 == 0) * 255)
                    .collect();
                let mut bits = vec![0u64; w.div_ceil(64)];
                for value in [true, false] {
                    pack_row(&row, value, &mut bits);
                    let mut runs = Vec::new();
                    push_runs(&bits, w as u32, &mut runs);
                    assert_eq!(runs.len(), count_runs(&bits));
                    let mut expected = Vec::new();
                    let mut x = 0;
                    while x < w {
                        if (row[x] != 0) == value {
                            let s = x;
                            while x < w && (row[x] != 0) == value {
                                x += 1;
                            }
                            expected.push((s as u32, x as u32));
                        } else {
                            x += 1;
                        }
                    }
                    assert_eq!(runs, expected, "w = {w}, pattern {pattern}, value {value}");
                }
            }
        }
    }
}
