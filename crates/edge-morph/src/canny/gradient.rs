//! The derivative-of-Gaussian gradient of spec §6, one output row at a time.
//!
//! `dx = (I ∗ g down columns) ∗ g′ along rows` and `dy = (I ∗ g along rows) ∗ g′ down columns`
//! need, for output row `y`, the source rows `y − r ..= y + r` (replicated at the borders). They
//! are kept in two rings of `2r + 1` rows: the source rows, and the same rows smoothed along
//! the row. Memory is `O(taps · width)` whatever the height, the working set stays in cache,
//! and every sum runs over the same terms in the same order as a whole-image convolution
//! (kernel index ascending, from 0.0), so the results are the same bits.

use crate::float_image::FloatImage;
use crate::gaussian::replicate_ends;
use crate::mask::{MaskView, look_up_codes};

/// Rows of an image, produced on demand (top to bottom; a row may be asked for again).
pub(crate) trait RowSource {
    fn width(&self) -> usize;
    fn height(&self) -> usize;
    /// Writes row `y` (`0 ≤ y < height`) into `out` (`width` values).
    fn read_row(&mut self, y: usize, out: &mut [f64]);
}

impl RowSource for &FloatImage {
    fn width(&self) -> usize {
        FloatImage::width(self)
    }

    fn height(&self) -> usize {
        FloatImage::height(self)
    }

    fn read_row(&mut self, y: usize, out: &mut [f64]) {
        let w = FloatImage::width(self);
        out.copy_from_slice(&self.pixels()[y * w..(y + 1) * w]);
    }
}

/// A binary mask as 0.0 / 1.0, correlated with a square kernel with replicated borders: row by
/// row, exactly what `filter_replicate(&FloatImage::from_mask(..), kernel)` computes for the
/// whole image. Each pixel there sums `k[dy][dx] · b` in row-major kernel order from 0.0; with
/// `b` ∈ {0, 1} every term is `k` or 0, and adding 0.0 changes nothing, so a pixel's value
/// depends only on which of its neighbours are set. For a 3×3 kernel those 9 bits index a
/// table of the 512 sums, computed in the same order.
#[derive(Clone)]
pub(crate) struct SmoothedMask<'a> {
    mask: MaskView<'a>,
    kernel: &'a [f64],
    side: usize,
    /// `sums[code]`: the kernel's sum over the set bits of `code` (bit `3·dy + dx`), for 3×3.
    sums: Vec<f64>,
    padded: Vec<f64>,
    /// 3×3 only: one mask row as 0/1 with a replicated pixel at each end, and the codes.
    bits: Vec<u8>,
    codes: Vec<u16>,
}

impl<'a> SmoothedMask<'a> {
    /// `kernel` is row-major with an odd `side` (checked by the caller).
    pub(crate) fn new(mask: MaskView<'a>, kernel: &'a [f64], side: usize) -> Self {
        let sums = if side == 3 {
            (0..512u16)
                .map(|code| {
                    kernel
                        .iter()
                        .enumerate()
                        .fold(0.0, |acc, (i, &k)| acc + k * f64::from(code >> i & 1))
                })
                .collect()
        } else {
            Vec::new()
        };
        Self {
            padded: vec![0.0; mask.width() + side - 1],
            bits: vec![0; mask.width() + 2],
            codes: vec![0; mask.width()],
            mask,
            kernel,
            side,
            sums,
        }
    }

    /// 3×3 kernels: one table lookup per pixel.
    fn read_row_3x3(&mut self, y: usize, out: &mut [f64]) {
        let (w, h) = (self.mask.width(), self.mask.height());
        let rows = [y.saturating_sub(1), y, (y + 1).min(h - 1)].map(|sy| self.mask.row(sy));
        for (dy, row) in rows.iter().enumerate() {
            // The row as 0/1 with one replicated pixel at each end.
            self.bits[0] = u8::from(row[0] != 0);
            for (bit, &b) in self.bits[1..=w].iter_mut().zip(row.iter()) {
                *bit = u8::from(b != 0);
            }
            self.bits[w + 1] = u8::from(row[w - 1] != 0);
            // Bits 3·dy + dx for dx = 0, 1, 2: the left neighbour, the pixel, the right one.
            let shift = 3 * dy;
            let triples = self.bits.windows(3);
            for (code, t) in self.codes.iter_mut().zip(triples) {
                let triple = u16::from(t[0]) | u16::from(t[1]) << 1 | u16::from(t[2]) << 2;
                *code = if dy == 0 {
                    triple
                } else {
                    *code | triple << shift
                };
            }
        }
        // Runs of 16 empty windows skip the table (its entry for 0 is +0.0). Looking every
        // code up took 8.3–12.7 ms per 8 Mpx against 7.3–8.1 (minima of 21, three rounds in
        // turn, 2026-12-20).
        look_up_codes(&self.codes, out, 16, 0.0, |code| {
            self.sums[usize::from(code)]
        });
    }
}

impl RowSource for SmoothedMask<'_> {
    fn width(&self) -> usize {
        self.mask.width()
    }

    fn height(&self) -> usize {
        self.mask.height()
    }

    fn read_row(&mut self, y: usize, out: &mut [f64]) {
        if self.side == 3 {
            return self.read_row_3x3(y, out);
        }
        let (w, h, r) = (self.mask.width(), self.mask.height(), self.side / 2);
        out.fill(0.0);
        for (dy, kernel_row) in self.kernel.chunks_exact(self.side).enumerate() {
            let row = self.mask.row((y + dy).saturating_sub(r).min(h - 1));
            let bit = |b: u8| f64::from(u8::from(b != 0));
            self.padded[..r].fill(bit(row[0]));
            for (p, &b) in self.padded[r..r + w].iter_mut().zip(row) {
                *p = bit(b);
            }
            self.padded[r + w..].fill(bit(row[w - 1]));
            for (dx, &k) in kernel_row.iter().enumerate() {
                for (o, &v) in out.iter_mut().zip(&self.padded[dx..dx + w]) {
                    *o += k * v;
                }
            }
        }
    }
}

/// Produces the gradient rows `dx`, `dy` of a [`RowSource`] in order, for one or more passes.
pub(crate) struct GradientRows<S> {
    source: S,
    smooth: Vec<f64>,
    derivative: Vec<f64>,
    width: usize,
    height: usize,
    /// Ring of source rows, each with its `r` replicated values at either end (so that the
    /// convolution along it reads it in place): source row `sy` lives in slot `sy % taps`.
    source_rows: Vec<f64>,
    /// The same rows convolved with `g` along the row.
    smoothed_rows: Vec<f64>,
    /// Source rows `0..next_source` have been read in this pass.
    next_source: usize,
    /// Ring slot of each kernel tap for the current output row.
    slots: Vec<usize>,
    /// The column-smoothed row, with `r` replicated values at either end.
    padded: Vec<f64>,
    /// Blocks known to be zero ([`ZeroBlocks`]).
    zero: ZeroBlocks,
    largest_input: f64,
    /// Small images only ([`CACHE_BYTES`]): every `(dx, dy)` row of the first pass, so that
    /// later passes read them instead of convolving again.
    cache: Option<Vec<f64>>,
    /// Rows `0..cached_rows` are in the cache.
    cached_rows: usize,
}

/// Images whose two derivative planes fit in this many bytes (2 Mpx) keep them from the first
/// pass when Canny needs several (automatic thresholds): there the planes still sit in the
/// caches, and recomputing cost up to a third of Canny's time; above it each pass recomputes,
/// and memory stays `O(taps · width)`.
pub(crate) const CACHE_BYTES: usize = 32 << 20;

impl<S: RowSource> GradientRows<S> {
    /// `smooth` is `g`, `derivative` is `g′`, both of odd length; the derivative planes are
    /// kept when they fit in `cache_bytes` ([`CACHE_BYTES`] in `canny`).
    pub(crate) fn new(
        source: S,
        smooth: Vec<f64>,
        derivative: Vec<f64>,
        cache_bytes: usize,
    ) -> Self {
        let (width, height, taps) = (source.width(), source.height(), smooth.len());
        Self {
            source,
            derivative,
            width,
            height,
            source_rows: vec![0.0; taps * (width + taps - 1)],
            smoothed_rows: vec![0.0; taps * width],
            next_source: 0,
            slots: vec![0; taps],
            padded: vec![0.0; width + taps - 1],
            zero: ZeroBlocks::new(width, taps),
            largest_input: 0.0,
            cache: (2 * width * height * std::mem::size_of::<f64>() <= cache_bytes)
                .then(|| Vec::with_capacity(2 * width * height)),
            cached_rows: 0,
            smooth,
        }
    }

    pub(crate) fn width(&self) -> usize {
        self.width
    }

    pub(crate) fn height(&self) -> usize {
        self.height
    }

    /// Number of kernel taps, `2r + 1`.
    pub(crate) fn taps(&self) -> usize {
        self.smooth.len()
    }

    /// `max |I|` over the rows read so far (all of them after one full pass).
    pub(crate) fn largest_input(&self) -> f64 {
        self.largest_input
    }

    /// Starts a new pass at row `y` (a row band's first row; 0 for the whole image).
    pub(crate) fn start_at(&mut self, y: usize) {
        self.next_source = y.saturating_sub(self.taps() / 2);
    }

    /// Writes the gradient of row `y` into `dx` and `dy`. Within a pass, rows are asked for in
    /// increasing order from the row it started at.
    pub(crate) fn row(&mut self, y: usize, dx: &mut [f64], dy: &mut [f64]) {
        let w = self.width;
        if let Some(cache) = &mut self.cache {
            if y < self.cached_rows {
                let row = &cache[2 * w * y..2 * w * (y + 1)];
                dx.copy_from_slice(&row[..w]);
                dy.copy_from_slice(&row[w..]);
                return;
            }
            debug_assert_eq!(y, self.cached_rows, "rows are computed in order");
        }
        crate::simd::dispatch(ComputeRow {
            rows: self,
            y,
            dx,
            dy,
        });
        if let Some(cache) = &mut self.cache {
            cache.extend_from_slice(dx);
            cache.extend_from_slice(dy);
            self.cached_rows += 1;
        }
    }

    #[inline(always)]
    fn compute_row(&mut self, y: usize, dx: &mut [f64], dy: &mut [f64]) {
        let (w, h, taps) = (self.width, self.height, self.taps());
        let (r, padded_width) = (taps / 2, w + taps - 1);
        while self.next_source <= (y + r).min(h - 1) {
            let sy = self.next_source;
            let slot = sy % taps;
            let padded_row = &mut self.source_rows[slot * padded_width..][..padded_width];
            self.source.read_row(sy, &mut padded_row[r..r + w]);
            replicate_ends(padded_row, r);
            self.largest_input = padded_row[r..r + w]
                .iter()
                .fold(self.largest_input, |m, v| m.max(v.abs()));
            let smoothed_zero = self.zero.read_row(slot, &padded_row[r..r + w]);
            let smoothed_row = &mut self.smoothed_rows[slot * w..(slot + 1) * w];
            convolve_padded(padded_row, &self.smooth, smoothed_row, smoothed_zero);
            self.next_source += 1;
        }
        for (j, slot) in self.slots.iter_mut().enumerate() {
            *slot = (y + r).saturating_sub(j).min(h - 1) % taps;
        }
        // dx: smooth down the columns, then differentiate along the row.
        let source_rows = RingRows {
            values: &self.source_rows,
            stride: padded_width,
            start: r,
        };
        let (column_zero, dx_zero) = self.zero.smoothed_down_columns(&self.slots);
        combine_rows(
            source_rows,
            &self.slots,
            &self.smooth,
            &mut self.padded[r..r + w],
            column_zero,
        );
        replicate_ends(&mut self.padded, r);
        convolve_padded(&self.padded, &self.derivative, dx, dx_zero);
        // dy: the rows smoothed along the row, differentiated down the columns.
        let smoothed_rows = RingRows {
            values: &self.smoothed_rows,
            stride: w,
            start: 0,
        };
        let dy_zero = self.zero.differentiated_down_columns(&self.slots);
        combine_rows(smoothed_rows, &self.slots, &self.derivative, dy, dy_zero);
    }
}

/// [`GradientRows::compute_row`] with the widest vector instructions the machine has
/// ([`crate::simd::dispatch`]; AVX-512 or AVX2 on x86-64 where present, else the SSE2
/// baseline): the loops below vectorise across pixels, each pixel's sum keeps its order, and
/// no multiply and add are fused, so the bits are the same on every machine. `with_simd` and
/// everything it runs are `#[inline(always)]` so that they compile under the dispatched target
/// features.
struct ComputeRow<'a, S> {
    rows: &'a mut GradientRows<S>,
    y: usize,
    dx: &'a mut [f64],
    dy: &'a mut [f64],
}

impl<S: RowSource> pulp::WithSimd for ComputeRow<'_, S> {
    type Output = ();

    #[inline(always)]
    fn with_simd<V: pulp::Simd>(self, _: V) {
        self.rows.compute_row(self.y, self.dx, self.dy);
    }
}

/// Pixels per register block in the convolutions: each block's sums stay in registers over
/// all taps, and the compiler vectorises across the block. Each pixel's sum is a chain of
/// dependent adds (one per tap), so a block must hold enough independent chains to hide the
/// add's latency: 8 pixels (two AVX2 registers) left the convolutions latency-bound; 32 (eight
/// registers of four) made the exact 8 Mpx Canny of the criterion bench 15–25 % faster.
const BLOCK: usize = 32;

/// Which blocks of [`BLOCK`] columns of the convolutions' inputs and outputs are all zero, so
/// that the convolutions write zeros there instead of summing them: each sum starts at +0.0
/// and adds `k · (±0.0) = ±0.0`, which leaves +0.0 (round to nearest), so the bits are the
/// ones the sums give. A binary segmentation's smoothed mask is zero over wide stretches of
/// background: on the bench-peers mosaic (8 Mpx), 17 % of the blocks of `dx`'s pass down the
/// columns, 13 % of the source rows' smoothing along the row, and 6 % of `dx`'s pass along
/// the row and of `dy`'s down the columns. Measured in one process, the two ways in turn
/// (15–60 runs each, three rounds): the improved Otsu's stage 1–3 % faster on the mosaic and
/// 2–5 % on the Scotsman waterfall; the convolutions are not bound by their arithmetic alone.
///
/// A convolution along a row of radius `r ≤ BLOCK` reads block `b` and its two neighbours
/// (at the ends, the replicated pixel lies in the end block itself); across rows, the same
/// block of every ring row it sums. Kernels wider than that never skip.
struct ZeroBlocks {
    blocks: usize,
    skipping: bool,
    /// Per ring slot: the source row's blocks that are zero, and those of the row smoothed
    /// along it.
    source: Vec<u8>,
    smoothed: Vec<u8>,
    /// Scratch for the current output row: the column-smoothed row's and `dx`'s zero blocks.
    column: Vec<u8>,
    output: Vec<u8>,
}

impl ZeroBlocks {
    fn new(width: usize, taps: usize) -> Self {
        let blocks = width.div_ceil(BLOCK);
        Self {
            blocks,
            skipping: taps / 2 <= BLOCK,
            source: vec![0; taps * blocks],
            smoothed: vec![0; taps * blocks],
            column: vec![0; blocks],
            output: vec![0; blocks],
        }
    }

    /// Records the zero blocks of the source row now in `slot`; returns those of its
    /// smoothing along the row.
    #[inline(always)]
    fn read_row(&mut self, slot: usize, row: &[f64]) -> &[u8] {
        let n = self.blocks;
        let source = &mut self.source[slot * n..][..n];
        for (flag, block) in source.iter_mut().zip(row.chunks(BLOCK)) {
            let nonzero = block.iter().fold(false, |any, &v| any | (v != 0.0));
            *flag = u8::from(self.skipping && !nonzero);
        }
        let smoothed = &mut self.smoothed[slot * n..][..n];
        with_neighbours(source, smoothed);
        smoothed
    }

    /// The zero blocks of the source rows smoothed down the columns (those zero in every row
    /// of `slots`), and of that row differentiated along it (`dx`).
    #[inline(always)]
    fn smoothed_down_columns(&mut self, slots: &[usize]) -> (&[u8], &[u8]) {
        in_every_slot(&self.source, self.blocks, slots, &mut self.column);
        with_neighbours(&self.column, &mut self.output);
        (&self.column, &self.output)
    }

    /// The zero blocks of the smoothed rows differentiated down the columns (`dy`).
    #[inline(always)]
    fn differentiated_down_columns(&mut self, slots: &[usize]) -> &[u8] {
        in_every_slot(&self.smoothed, self.blocks, slots, &mut self.output);
        &self.output
    }
}

/// `out[b] = zero[b − 1] & zero[b] & zero[b + 1]`, an end block standing in for its missing
/// neighbour.
#[inline(always)]
fn with_neighbours(zero: &[u8], out: &mut [u8]) {
    let last = zero.len().saturating_sub(1);
    for (b, o) in out.iter_mut().enumerate() {
        *o = zero[b.saturating_sub(1)] & zero[b] & zero[(b + 1).min(last)];
    }
}

/// `out[b]` = 1 where block `b` is zero in the rows of every one of `slots`.
#[inline(always)]
fn in_every_slot(flags: &[u8], blocks: usize, slots: &[usize], out: &mut [u8]) {
    out.fill(1);
    for &slot in slots {
        for (o, &f) in out.iter_mut().zip(&flags[slot * blocks..][..blocks]) {
            *o &= f;
        }
    }
}

/// Convolution along a row from its replicate-padded copy (`r` extra values at each end):
/// `out[x] = Σ_j k[j] · padded[x + 2r − j]`, summed for j ascending from 0.0; the blocks
/// flagged in `zero` are known to come out +0.0 ([`ZeroBlocks`]).
#[inline(always)]
fn convolve_padded(padded: &[f64], k: &[f64], out: &mut [f64], zero: &[u8]) {
    let (r, w) = (k.len() / 2, out.len());
    let mut blocks = out.chunks_exact_mut(BLOCK);
    for ((b, block), &zero) in (&mut blocks).enumerate().zip(zero) {
        if zero != 0 {
            block.fill(0.0);
            continue;
        }
        let mut acc = [0.0f64; BLOCK];
        for (j, &kj) in k.iter().enumerate() {
            let taps = &padded[b * BLOCK + 2 * r - j..][..BLOCK];
            for (a, &v) in acc.iter_mut().zip(taps) {
                *a += kj * v;
            }
        }
        block.copy_from_slice(&acc);
    }
    let done = w - blocks.into_remainder().len();
    for (x, o) in out.iter_mut().enumerate().skip(done) {
        let mut acc = 0.0;
        for (j, &kj) in k.iter().enumerate() {
            acc += kj * padded[x + 2 * r - j];
        }
        *o = acc;
    }
}

/// The rows of a ring buffer: slot `s`'s row starts at `s · stride + start`.
#[derive(Clone, Copy)]
struct RingRows<'a> {
    values: &'a [f64],
    stride: usize,
    start: usize,
}

/// Convolution across rows: `out[x] = Σ_j k[j] · ring_row(slots[j])[x]`, summed for j
/// ascending from 0.0, where `ring_row(s)` is the `out.len()` values of `ring`'s slot `s`; the
/// blocks flagged in `zero` are known to come out +0.0 ([`ZeroBlocks`]).
#[inline(always)]
fn combine_rows(ring: RingRows<'_>, slots: &[usize], k: &[f64], out: &mut [f64], zero: &[u8]) {
    let w = out.len();
    let RingRows {
        values: ring,
        stride,
        start,
    } = ring;
    let mut blocks = out.chunks_exact_mut(BLOCK);
    for ((b, block), &zero) in (&mut blocks).enumerate().zip(zero) {
        if zero != 0 {
            block.fill(0.0);
            continue;
        }
        let mut acc = [0.0f64; BLOCK];
        for (&kj, &slot) in k.iter().zip(slots) {
            let row = &ring[slot * stride + start + b * BLOCK..][..BLOCK];
            for (a, &v) in acc.iter_mut().zip(row) {
                *a += kj * v;
            }
        }
        block.copy_from_slice(&acc);
    }
    let done = w - blocks.into_remainder().len();
    for (x, o) in out.iter_mut().enumerate().skip(done) {
        let mut acc = 0.0;
        for (&kj, &slot) in k.iter().zip(slots) {
            acc += kj * ring[slot * stride + start + x];
        }
        *o = acc;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mask::Mask;
    use crate::{FloatImage, filter_replicate};
    use proptest::prelude::*;

    /// The gradient of `image` as spec §6 writes it, one whole-image sum per pixel in kernel
    /// order from 0.0: `c = Σ_j g[j] · I[y + r − j]` down the columns, `dx = Σ_j g′[j] ·
    /// c[x + r − j]` along the row; `s` and `dy` transposed; borders replicated.
    fn reference_gradient(image: &FloatImage, g: &[f64], d: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let (w, h, r) = (image.width(), image.height(), g.len() / 2);
        let at = |x: usize, j: usize, n: usize| (x + r).saturating_sub(j).min(n - 1);
        let pixel = |x: usize, y: usize| image.pixels()[y * w + x];
        let sum = |k: &[f64], v: &dyn Fn(usize) -> f64| {
            k.iter()
                .enumerate()
                .fold(0.0, |acc, (j, &kj)| acc + kj * v(j))
        };
        let columns: Vec<f64> = (0..w * h)
            .map(|i| sum(g, &|j| pixel(i % w, at(i / w, j, h))))
            .collect();
        let along: Vec<f64> = (0..w * h)
            .map(|i| sum(g, &|j| pixel(at(i % w, j, w), i / w)))
            .collect();
        let dx = (0..w * h)
            .map(|i| sum(d, &|j| columns[i / w * w + at(i % w, j, w)]))
            .collect();
        let dy = (0..w * h)
            .map(|i| sum(d, &|j| along[at(i / w, j, h) * w + i % w]))
            .collect();
        (dx, dy)
    }

    /// Every row of `rows` against the whole-image `(dx, dy)`, bit for bit.
    fn rows_match<S: RowSource>(
        mut rows: GradientRows<S>,
        (dx_expected, dy_expected): (&[f64], &[f64]),
    ) -> Result<(), TestCaseError> {
        let (w, h) = (rows.width(), rows.height());
        let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(a, b)| a.to_bits() == b.to_bits());
        let (mut dx, mut dy) = (vec![0.0; w], vec![0.0; w]);
        for y in 0..h {
            rows.row(y, &mut dx, &mut dy);
            prop_assert!(same(&dx, &dx_expected[y * w..(y + 1) * w]), "dx, row {}", y);
            prop_assert!(same(&dy, &dy_expected[y * w..(y + 1) * w]), "dy, row {}", y);
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// The streamed gradient rows are the whole-image sums, bit for bit, on masks of sparse
        /// blobs wide enough for whole blocks of zeros ([`ZeroBlocks`]), at widths on and off
        /// the block size, and on grey images with zero stretches, signed zeros and huge values.
        #[test]
        fn gradient_rows_are_the_whole_image_sums(
            (w, h) in (1usize..140, 1usize..24),
            blobs in prop::collection::vec((0usize..140, 0usize..24, 0usize..4), 0..8),
            grey in any::<bool>(),
            value in prop_oneof![Just(-0.0f64), Just(1e300), -2.0f64..2.0],
            sigma in prop_oneof![Just(std::f64::consts::SQRT_2), Just(0.5), Just(9.0)],
        ) {
            let on = |x: usize, y: usize| {
                blobs.iter().any(|&(bx, by, r)| x.abs_diff(bx) <= r && y.abs_diff(by) <= r)
            };
            let mask = Mask::from_fn(w, h, on);
            let image = if grey {
                let pixels = (0..w * h).map(|i| if on(i % w, i / w) { value } else { 0.0 });
                FloatImage::from_vec(w, h, pixels.collect()).unwrap()
            } else {
                let kernel = crate::gaussian_kernel_2d(3, 0.5).unwrap();
                filter_replicate(&FloatImage::from_mask(&mask), &kernel).unwrap()
            };
            let (g, d) = crate::canny::gaussian_and_derivative(sigma);
            let (dx_expected, dy_expected) = reference_gradient(&image, &g, &d);
            let expected = (&dx_expected[..], &dy_expected[..]);
            rows_match(GradientRows::new(&image, g.clone(), d.clone(), 0), expected)?;
            if !grey {
                let kernel = crate::gaussian_kernel_2d(3, 0.5).unwrap();
                let source = SmoothedMask::new(mask.view(), &kernel, 3);
                rows_match(GradientRows::new(source, g, d, 0), expected)?;
            }
        }

        /// The smoothed mask's rows are `filter_replicate`'s, bit for bit, for any mask and any
        /// square kernel: asymmetric ones too, where a table indexed in the wrong bit order
        /// would sum the wrong neighbours (a symmetric kernel hides that up to rounding). Sparse
        /// masks too, whose empty windows come in runs.
        #[test]
        fn smoothed_mask_rows_are_filter_replicates(
            (w, h, bits) in (1usize..48, 1usize..20, prop_oneof![Just(0.02), Just(0.5)])
                .prop_flat_map(|(w, h, p)| {
                    (Just(w), Just(h), prop::collection::vec(prop::bool::weighted(p), w * h))
                }),
            side in prop_oneof![Just(1usize), Just(3), Just(5)],
            seed in prop::collection::vec(-1.0f64..1.0, 25),
        ) {
            let mask = Mask::from_fn(w, h, |x, y| bits[y * w + x]);
            let kernel = &seed[..side * side];
            let whole = filter_replicate(&FloatImage::from_mask(&mask), kernel).unwrap();
            let mut rows = SmoothedMask::new(mask.view(), kernel, side);
            let mut row = vec![0.0; w];
            for y in 0..h {
                rows.read_row(y, &mut row);
                let expected = &whole.pixels()[y * w..(y + 1) * w];
                prop_assert!(
                    row.iter().zip(expected).all(|(a, b)| a.to_bits() == b.to_bits()),
                    "row {}: {:?} against {:?}", y, row, expected
                );
            }
        }
    }
}
