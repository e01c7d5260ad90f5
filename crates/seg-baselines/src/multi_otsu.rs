//! Multi-level Otsu (Liao, Chen & Chung 2001), as scikit-image's `threshold_multiotsu`.

use seg_otsu::{Error, Histogram, Level, Result};

/// The `classes − 1` thresholds (grey levels, increasing) that maximise the between-class
/// variance `Σ_k ω_k μ_k²` over the occupied range `[min, max]` of the histogram; class `k`
/// holds the grey levels in `(t_{k−1}, t_k]`. Exhaustive search, first maximum in
/// lexicographic order (scikit-image's). `classes` is 2 to 4; an image with fewer occupied
/// grey levels than classes has no valid split and returns degenerate levels at its minimum.
///
/// ```
/// use seg_baselines::multi_otsu;
/// let img = image::GrayImage::from_fn(30, 1, |x, _| image::Luma([[20, 120, 220][x as usize / 10]]));
/// let t = multi_otsu(&seg_otsu::Histogram::of(&img), 3)?;
/// assert_eq!((t[0].grey(), t[1].grey()), (20.0, 120.0));
/// # Ok::<(), seg_otsu::Error>(())
/// ```
pub fn multi_otsu(histogram: &Histogram, classes: usize) -> Result<Vec<Level>> {
    let (lo, hi) = histogram.non_empty()?.range().expect("non-empty");
    if !(2..=4).contains(&classes) {
        return Err(Error::InvalidParameter {
            name: "classes",
            value: classes as f64,
            why: "must be 2, 3 or 4",
        });
    }
    let counts = &histogram.counts()[usize::from(lo)..=usize::from(hi)];
    let n = counts.len();
    if histogram.occupied_bins() < classes {
        return Ok(vec![Level::degenerate_at(f64::from(lo)); classes - 1]);
    }
    // Prefix sums: weight P and first moment S of bins 0..i.
    let total = histogram.total() as f64;
    let (mut p, mut s) = (vec![0.0f64; n + 1], vec![0.0f64; n + 1]);
    for (i, &c) in counts.iter().enumerate() {
        let w = c as f64 / total;
        p[i + 1] = p[i] + w;
        s[i + 1] = s[i] + w * i as f64;
    }
    // Contribution ω μ² = S² / P of the class of bins a..b (half-open).
    let class = |a: usize, b: usize| {
        let w = p[b] - p[a];
        if w > 0.0 {
            (s[b] - s[a]).powi(2) / w
        } else {
            0.0
        }
    };
    let mut best = (f64::NEG_INFINITY, vec![0usize; classes - 1]);
    let mut cuts = vec![0usize; classes - 1];
    search(&class, n, 0, 0, 0.0, &mut cuts, &mut best);
    Ok(best
        .1
        .iter()
        .map(|&i| Level::from_grey(f64::from(lo) + i as f64))
        .collect())
}

/// Depth-first over increasing cut indices; `cuts[d]` is the last bin of class `d`.
fn search(
    class: &impl Fn(usize, usize) -> f64,
    n: usize,
    depth: usize,
    start: usize,
    partial: f64,
    cuts: &mut Vec<usize>,
    best: &mut (f64, Vec<usize>),
) {
    let remaining = cuts.len() - depth;
    if remaining == 0 {
        let total = partial + class(start, n);
        if total > best.0 {
            *best = (total, cuts.clone());
        }
        return;
    }
    // Leave at least one bin for each later class.
    for cut in start..n - remaining {
        cuts[depth] = cut;
        search(
            class,
            n,
            depth + 1,
            cut + 1,
            partial + class(start, cut + 1),
            cuts,
            best,
        );
    }
}
