//! Global thresholds from a 256-bin histogram, each with the definition of the library its
//! users know. All implement [`seg_otsu::GlobalThreshold`].

use seg_otsu::{GlobalThreshold, Histogram, Level, Result};

/// The grey levels `first..=last` that occur, with their counts: scikit-image's
/// `histogram(image, source_range='image')` for integer images.
struct Occupied<'a> {
    counts: &'a [u64],
    first: usize,
}

impl<'a> Occupied<'a> {
    fn of(histogram: &'a Histogram) -> Result<Self> {
        let (first, last) = histogram
            .non_empty()?
            .range()
            .expect("non-empty histogram has a range");
        let (first, last) = (usize::from(first), usize::from(last));
        Ok(Self {
            counts: &histogram.counts()[first..=last],
            first,
        })
    }

    fn centre(&self, i: usize) -> f64 {
        (self.first + i) as f64
    }

    fn len(&self) -> usize {
        self.counts.len()
    }
}

/// Maximum entropy (Kapur, Sahoo & Wong 1985) exactly as ImageJ's `AutoThresholder.MaxEntropy`:
/// for each candidate `k` between the first and last bins with non-negligible cumulative mass,
/// the sum of the entropies (natural log) of the normalised lower and upper classes; the
/// strict first maximum wins, starting from Java's `Double.MIN_VALUE`. When no candidate beats
/// it (constant and two-valued images; ImageJ reports −1) the level is [`Level::degenerate`].
/// The paper's "maximum entropy TSM" (spec §5).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MaxEntropy;

impl GlobalThreshold for MaxEntropy {
    fn name(&self) -> &'static str {
        "max-entropy"
    }

    fn level(&self, histogram: &Histogram) -> Result<Level> {
        const TINY: f64 = 2.220446049250313e-16;
        let data = histogram.non_empty()?.counts();
        let total = histogram.total() as f64;
        let norm: Vec<f64> = data.iter().map(|&c| c as f64 / total).collect();
        let (mut p1, mut p2) = ([0.0f64; 256], [0.0f64; 256]);
        p1[0] = norm[0];
        p2[0] = 1.0 - p1[0];
        for i in 1..256 {
            p1[i] = p1[i - 1] + norm[i];
            p2[i] = 1.0 - p1[i];
        }
        let first = (0..256).find(|&i| p1[i].abs() >= TINY).unwrap_or(0);
        let last = (first..256)
            .rev()
            .find(|&i| p2[i].abs() >= TINY)
            .unwrap_or(255);
        let occupied: Vec<usize> = (0..256).filter(|&i| data[i] != 0).collect();
        let mut best = f64::from_bits(1); // Java's Double.MIN_VALUE
        let mut threshold = None;
        for it in first..=last {
            let split = occupied.partition_point(|&i| i <= it);
            let entropy = |bins: &[usize], mass: f64| {
                let mut e = 0.0;
                for &i in bins {
                    let q = norm[i] / mass;
                    e -= q * q.ln();
                }
                e
            };
            let total_entropy =
                entropy(&occupied[..split], p1[it]) + entropy(&occupied[split..], p2[it]);
            if best < total_entropy {
                best = total_entropy;
                threshold = Some(it);
            }
        }
        Ok(threshold.map_or_else(Level::degenerate, |t| Level::from_grey(t as f64)))
    }
}

/// The iterative global threshold of Gonzalez, Woods & Eddins (DIPUM): `T = (min + max) / 2`,
/// then `T ← (mean(I ≥ T) + mean(I < T)) / 2` until `|ΔT| < 0.5`; the level is the final,
/// real-valued `T / 255`. Each mean is an exact integer sum divided once. If a class is empty
/// the loop stops with the current `T` (a constant image gives its value, flagged degenerate).
/// The paper's "iterative TSM" (spec §5).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Iterative;

impl GlobalThreshold for Iterative {
    fn name(&self) -> &'static str {
        "iterative"
    }

    fn level(&self, histogram: &Histogram) -> Result<Level> {
        let (lo, hi) = histogram.non_empty()?.range().expect("non-empty");
        let counts = histogram.counts();
        let mut t = (f64::from(lo) + f64::from(hi)) / 2.0;
        // The iteration converges (T is bounded and the update contracts); the cap only guards.
        for _ in 0..1000 {
            let (mut n_hi, mut s_hi, mut n_lo, mut s_lo) = (0u64, 0u64, 0u64, 0u64);
            for (v, &c) in counts.iter().enumerate() {
                if v as f64 >= t {
                    n_hi += c;
                    s_hi += v as u64 * c;
                } else {
                    n_lo += c;
                    s_lo += v as u64 * c;
                }
            }
            if n_hi == 0 || n_lo == 0 {
                return Ok(if lo == hi {
                    Level::degenerate_at(t)
                } else {
                    Level::from_grey(t)
                });
            }
            let next = (s_hi as f64 / n_hi as f64 + s_lo as f64 / n_lo as f64) / 2.0;
            let done = (t - next).abs() < 0.5;
            t = next;
            if done {
                break;
            }
        }
        Ok(Level::from_grey(t))
    }
}

/// scikit-image's `threshold_isodata` (Ridler & Calvard): the first grey level `t` with
/// `0 ≤ (mean(≤ t) + mean(> t)) / 2 − t < 1`. A constant image gives its value (degenerate).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Isodata;

impl GlobalThreshold for Isodata {
    fn name(&self) -> &'static str {
        "isodata"
    }

    fn level(&self, histogram: &Histogram) -> Result<Level> {
        let h = Occupied::of(histogram)?;
        if h.len() == 1 {
            return Ok(Level::degenerate_at(h.centre(0)));
        }
        let (mut csum, mut cint) = (Vec::with_capacity(h.len()), Vec::with_capacity(h.len()));
        let (mut n, mut s) = (0.0f64, 0.0f64);
        for (i, &c) in h.counts.iter().enumerate() {
            n += c as f64;
            s += c as f64 * h.centre(i);
            csum.push(n);
            cint.push(s);
        }
        let (total, total_int) = (n, s);
        for i in 0..h.len() - 1 {
            let lower = cint[i] / csum[i];
            let higher = (total_int - cint[i]) / (total - csum[i]);
            let distance = (lower + higher) / 2.0 - h.centre(i);
            if (0.0..1.0).contains(&distance) {
                return Ok(Level::from_grey(h.centre(i)));
            }
        }
        // Unreachable for integer data (the criterion changes sign between first and last).
        Ok(Level::from_grey(h.centre(h.len() - 2)))
    }
}

/// scikit-image's `threshold_li` (Li & Lee 1993; Li & Tam 1998): minimum cross entropy by
/// iteration from the mean, tolerance 0.5 for integer images, on the histogram shifted to start
/// at 0. Real-valued. A constant image gives its value (degenerate).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Li;

impl GlobalThreshold for Li {
    fn name(&self) -> &'static str {
        "li"
    }

    fn level(&self, histogram: &Histogram) -> Result<Level> {
        let h = Occupied::of(histogram)?;
        if h.len() == 1 {
            return Ok(Level::degenerate_at(h.centre(0)));
        }
        // Bin centres of the shifted image are 0..len.
        let total: u64 = h.counts.iter().sum();
        let sum: u64 = h
            .counts
            .iter()
            .enumerate()
            .map(|(i, &c)| i as u64 * c)
            .sum();
        let tolerance = 0.5;
        let mut t_next = sum as f64 / total as f64;
        let mut t_curr = -2.0 * tolerance;
        while (t_next - t_curr).abs() > tolerance {
            t_curr = t_next;
            let (mut n_f, mut s_f, mut n_b, mut s_b) = (0u64, 0u64, 0u64, 0u64);
            for (i, &c) in h.counts.iter().enumerate() {
                if i as f64 > t_curr {
                    n_f += c;
                    s_f += i as u64 * c;
                } else {
                    n_b += c;
                    s_b += i as u64 * c;
                }
            }
            let mean_fore = s_f as f64 / n_f as f64;
            let mean_back = s_b as f64 / n_b as f64;
            if mean_back == 0.0 {
                break;
            }
            t_next = (mean_back - mean_fore) / (mean_back.ln() - mean_fore.ln());
        }
        Ok(Level::from_grey(t_next + h.first as f64))
    }
}

/// scikit-image's `threshold_yen` (Yen, Chang & Chang 1995): maximum correlation criterion
/// `ln((P1(1 − P1))² / (ΣP²_≤k · ΣP²_>k))`, first maximum. A constant image gives its value.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Yen;

impl GlobalThreshold for Yen {
    fn name(&self) -> &'static str {
        "yen"
    }

    fn level(&self, histogram: &Histogram) -> Result<Level> {
        let h = Occupied::of(histogram)?;
        let n = h.len();
        if n == 1 {
            return Ok(Level::degenerate_at(h.centre(0)));
        }
        let total = histogram.total() as f64;
        let pmf: Vec<f64> = h.counts.iter().map(|&c| c as f64 / total).collect();
        let (mut p1, mut p1_sq) = (vec![0.0; n], vec![0.0; n]);
        let (mut a, mut b) = (0.0, 0.0);
        for i in 0..n {
            a += pmf[i];
            b += pmf[i] * pmf[i];
            p1[i] = a;
            p1_sq[i] = b;
        }
        let mut p2_sq = vec![0.0; n];
        let mut c = 0.0;
        for i in (0..n).rev() {
            c += pmf[i] * pmf[i];
            p2_sq[i] = c;
        }
        let mut best = (f64::NEG_INFINITY, 0);
        for k in 0..n - 1 {
            let spread = p1[k] * (1.0 - p1[k]);
            let crit = ((1.0 / (p1_sq[k] * p2_sq[k + 1])) * (spread * spread)).ln();
            if crit > best.0 {
                best = (crit, k);
            }
        }
        Ok(Level::from_grey(h.centre(best.1)))
    }
}

/// scikit-image's `threshold_triangle` (Zack, Rogers & Latt 1977): the grey level farthest
/// from the line joining the histogram's peak to the end of its longer tail. A constant image
/// gives its value.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Triangle;

impl GlobalThreshold for Triangle {
    fn name(&self) -> &'static str {
        "triangle"
    }

    fn level(&self, histogram: &Histogram) -> Result<Level> {
        let h = Occupied::of(histogram)?;
        let n = h.len();
        if n == 1 {
            return Ok(Level::degenerate_at(h.centre(0)));
        }
        let mut hist: Vec<u64> = h.counts.to_vec();
        // numpy argmax: the first peak.
        let mut peak = (0..n).fold(0, |best, i| if hist[i] > hist[best] { i } else { best });
        let (mut low, high) = (0usize, n - 1); // first and last occupied bins of the range
        let flip = peak - low < high - peak;
        if flip {
            hist.reverse();
            low = n - high - 1;
            peak = n - peak - 1;
        }
        let width = peak - low;
        let peak_height = hist[peak] as f64;
        let norm = (peak_height * peak_height + (width * width) as f64).sqrt();
        let (ph, w) = (peak_height / norm, width as f64 / norm);
        let mut best = (f64::NEG_INFINITY, 0usize);
        for x in 0..width {
            let length = ph * x as f64 - w * hist[x + low] as f64;
            if length > best.0 {
                best = (length, x);
            }
        }
        let mut level = best.1 + low;
        if flip {
            level = n - level - 1;
        }
        Ok(Level::from_grey(h.centre(level)))
    }
}

/// The mean grey level (scikit-image `threshold_mean`; Octave `graythresh(I, 'mean')`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Mean;

impl GlobalThreshold for Mean {
    fn name(&self) -> &'static str {
        "mean"
    }

    fn level(&self, histogram: &Histogram) -> Result<Level> {
        let total = histogram.non_empty()?.total();
        let sum: u64 = histogram
            .counts()
            .iter()
            .enumerate()
            .map(|(v, &c)| v as u64 * c)
            .sum();
        let level = Level::from_grey(sum as f64 / total as f64);
        Ok(if histogram.occupied_bins() == 1 {
            Level::degenerate_at(level.grey())
        } else {
            level
        })
    }
}

/// Octave's `graythresh(I, 'moments')` (Tsai 1985, moment preserving): the grey level whose
/// cumulative fraction is closest to the moment-preserving `x0`. A constant image (no second
/// class) is [`Level::degenerate`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Moments;

impl GlobalThreshold for Moments {
    fn name(&self) -> &'static str {
        "moments"
    }

    fn level(&self, histogram: &Histogram) -> Result<Level> {
        let y = histogram.non_empty()?.counts();
        if histogram.occupied_bins() == 1 {
            return Ok(Level::degenerate());
        }
        let (mut sum_y, mut sum_b, mut sum_c, mut sum_d) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for (i, &c) in y.iter().enumerate() {
            let (i, c) = (i as f64, c as f64);
            sum_y += c;
            sum_b += i * c;
            sum_c += i * i * c;
            sum_d += i * i * i * c;
        }
        let denominator = sum_y * sum_c - sum_b * sum_b;
        let x2 = (sum_b * sum_c - sum_y * sum_d) / denominator;
        let x1 = (sum_b * sum_d - sum_c * sum_c) / denominator;
        let x0 = 0.5 - (sum_b / sum_y + x2 / 2.0) / (x2 * x2 - 4.0 * x1).sqrt();
        let mut cumulative = 0.0;
        let mut best = (f64::INFINITY, 0usize);
        for (i, &c) in y.iter().enumerate() {
            cumulative += c as f64;
            let distance = (cumulative / sum_y - x0).abs();
            if distance < best.0 {
                best = (distance, i);
            }
        }
        Ok(Level::from_grey(best.1 as f64))
    }
}

/// Octave's `graythresh(I, 'intermeans')` (Ridler & Calvard as in the HistThresh toolbox): from
/// `T = ⌊mean⌋`, `T ← ⌊(μ(≤ T) + μ(> T)) / 2⌋` until it repeats. Octave errors on a constant
/// image; here that is [`Level::degenerate`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Intermeans;

impl GlobalThreshold for Intermeans {
    fn name(&self) -> &'static str {
        "intermeans"
    }

    fn level(&self, histogram: &Histogram) -> Result<Level> {
        let y = histogram.non_empty()?.counts();
        if histogram.occupied_bins() == 1 {
            return Ok(Level::degenerate());
        }
        let total = histogram.total();
        let sum: u64 = y.iter().enumerate().map(|(i, &c)| i as u64 * c).sum();
        let mut t = (sum as f64 / total as f64).floor() as usize;
        for _ in 0..1000 {
            let n_lo: u64 = y[..=t].iter().sum();
            let s_lo: u64 = y[..=t].iter().enumerate().map(|(i, &c)| i as u64 * c).sum();
            if n_lo == 0 || n_lo == total {
                break;
            }
            let mu = s_lo as f64 / n_lo as f64;
            let nu = (sum - s_lo) as f64 / (total - n_lo) as f64;
            let next = ((mu + nu) / 2.0).floor() as usize;
            if next == t {
                break;
            }
            t = next;
        }
        Ok(Level::from_grey(t as f64))
    }
}
