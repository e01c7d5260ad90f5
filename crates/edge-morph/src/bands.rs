//! Row bands: an image's rows split into contiguous ranges, each worked on its own thread (the
//! first on the calling one, the others on scoped threads). Canny, the labelling and the
//! bridge all split this way, so every band splits the same.

use std::ops::Range;

/// `bands` contiguous ranges covering rows `0..h`, as equal as they come (at least one, and at
/// most one per row, so none is empty unless `h` is 0).
pub(crate) fn row_bands(h: usize, bands: usize) -> Vec<Range<usize>> {
    let bands = bands.clamp(1, h.max(1));
    (0..bands)
        .map(|b| b * h / bands..(b + 1) * h / bands)
        .collect()
}

/// Pixels per band below which a pass of a few operations per pixel (a histogram) runs on
/// fewer threads: starting a scoped thread and waking the other core took 70–150 µs on the
/// benchmark VM, what such a pass spends on about a megapixel.
const CHEAP_PASS_PIXELS: usize = 1 << 20;

/// The same for a pass that only streams bytes (a paint of runs, a copy, a relabel of runs),
/// which spends under a millisecond on 8 Mpx: the second thread's start and join cost more.
/// On the 8 Mpx mosaic (three traces of 15 pipelines, 2026-12-20) the two paints of
/// Algorithm 2 took 3.4, 1.8 and 1.7 ms on two threads against 1.5, 1.4 and 1.0 on one, and
/// relabelling the bands' runs on their threads took 2.1, 1.0 and 0.9 ms a pipeline.
const STREAMING_PASS_PIXELS: usize = 1 << 24;

/// [`row_bands`] for a pass of a few operations per pixel over a `w × h` image: at most
/// `bands`, and no more than one per [`CHEAP_PASS_PIXELS`].
pub(crate) fn cheap_pass_bands(w: usize, h: usize, bands: usize) -> Vec<Range<usize>> {
    bands_of_at_least(w, h, bands, CHEAP_PASS_PIXELS)
}

/// [`row_bands`] for a pass that only streams bytes: no more than one band per
/// [`STREAMING_PASS_PIXELS`].
pub(crate) fn streaming_pass_bands(w: usize, h: usize, bands: usize) -> Vec<Range<usize>> {
    bands_of_at_least(w, h, bands, STREAMING_PASS_PIXELS)
}

fn bands_of_at_least(w: usize, h: usize, bands: usize, pixels: usize) -> Vec<Range<usize>> {
    row_bands(h, bands.min((w * h / pixels).max(1)))
}

/// Runs `job` on the row bands of a `width × height` image, each on its own thread when there
/// are several (the first on this one), and returns the results in band order: for a pass of
/// a few operations per pixel, at most `threads` bands (0 counts as 1) and no more than one
/// per megapixel, as the crate's own such passes take them. A panic in a job is resumed here.
///
/// ```
/// // A sum over the pixels of a 2048 × 1024 image in two bands, one per megapixel.
/// let pixels = vec![1u8; 2048 * 1024];
/// let sums = edge_morph::in_row_bands(2048, 1024, 2, |rows| {
///     pixels[rows.start * 2048..rows.end * 2048].iter().map(|&v| u64::from(v)).sum::<u64>()
/// });
/// assert_eq!(sums, vec![1 << 20, 1 << 20]);
/// ```
pub fn in_row_bands<T: Send>(
    width: usize,
    height: usize,
    threads: usize,
    job: impl Fn(Range<usize>) -> T + Sync,
) -> Vec<T> {
    on_threads(cheap_pass_bands(width, height, threads), job)
}

/// The bytes of each band's rows (rows of `w` bytes), as disjoint slices of `bytes`.
pub(crate) fn band_rows_mut<'a>(
    mut bytes: &'a mut [u8],
    w: usize,
    bands: &[Range<usize>],
) -> Vec<&'a mut [u8]> {
    bands
        .iter()
        .map(|band| {
            let (mine, others) = std::mem::take(&mut bytes).split_at_mut(band.len() * w);
            bytes = others;
            mine
        })
        .collect()
}

/// Runs `job` on every item, the first on this thread and each other on its own scoped
/// thread, and returns the results in order (a panic in a job is resumed here). This thread
/// works rather than waits: spawning every item instead left it to sleep until the last band
/// ended, and the pipeline on two threads at 8 Mpx took 6–11 % longer in four rounds of five
/// (paired runs in one process, each after a one-thread run, 2026-12-19).
pub(crate) fn on_threads<I: Send, T: Send>(items: Vec<I>, job: impl Fn(I) -> T + Sync) -> Vec<T> {
    let mut items = items.into_iter();
    let Some(first) = items.next() else {
        return Vec::new();
    };
    if items.len() == 0 {
        return vec![job(first)];
    }
    let job = &job;
    std::thread::scope(|scope| {
        let others: Vec<_> = items.map(|item| scope.spawn(move || job(item))).collect();
        let first = job(first);
        std::iter::once(first)
            .chain(
                others
                    .into_iter()
                    .map(|band| band.join().unwrap_or_else(|e| std::panic::resume_unwind(e))),
            )
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::on_threads;

    #[test]
    fn results_come_in_item_order() {
        for n in [0u64, 1, 2, 5] {
            let squares = on_threads((0..n).collect(), |i| i * i);
            assert_eq!(squares, (0..n).map(|i| i * i).collect::<Vec<_>>());
        }
    }

    #[test]
    fn a_panic_in_any_job_reaches_the_caller() {
        for bad in 0..3 {
            let caught = std::panic::catch_unwind(|| {
                on_threads((0..3).collect(), |i| assert_ne!(i, bad, "band {i}"))
            });
            assert!(caught.is_err(), "band {bad}");
        }
    }
}
