//! Otsu's threshold with MATLAB semantics (spec §3).
//!
//! With `p_i` the normalised histogram, `ω(k) = Σ_{i≤k} p_i`, `μ(k) = Σ_{i≤k} i·p_i` (running
//! sums in index order) and `μ_T = μ(255)`, the between-class variance is
//! `σ_B²(k) = (μ_T·ω(k) − μ(k))² / (ω(k)·(1 − ω(k)))`, skipping the `k` where it is not finite.
//! MATLAB and Octave take the **mean** of all `k` attaining the maximum (a plateau of empty bins
//! gives its centre); OpenCV, scikit-image and imageproc take the **first** ([`TieRule`]).
//! Accumulation is in `u64`/`f64`, so images above 2^24 pixels are exact (imageproc's
//! `otsu_level` overflows its `u32` sums there).

use crate::error::Result;
use crate::histogram::Histogram;
use crate::level::{GlobalThreshold, Level};

/// Which of several equal maxima of the between-class variance is the threshold.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TieRule {
    /// The mean index of all maxima: MATLAB `graythresh`, Octave.
    #[default]
    Mean,
    /// The first maximum: OpenCV `THRESH_OTSU`, scikit-image `threshold_otsu`.
    First,
}

/// Otsu's method as a [`GlobalThreshold`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Otsu {
    /// Tie rule; MATLAB's mean by default.
    pub ties: TieRule,
}

/// The Otsu level with MATLAB's second output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OtsuResult {
    /// The threshold.
    pub level: Level,
    /// Effectiveness `max σ_B² / σ_T²` in [0, 1]: 0 for a constant image, 1 for two values.
    pub effectiveness: f64,
    /// First and last grey index attaining the maximum (equal unless there is a plateau).
    pub maxima: (u8, u8),
}

/// Otsu's threshold of a histogram (spec §3). A histogram with one occupied bin has no
/// between-class variance: [`Level::degenerate`] with effectiveness 0.
///
/// ```
/// use seg_otsu::{Histogram, TieRule, otsu};
/// // Two values, 10 and 200: every k in 10..=199 ties.
/// let mut counts = [0u64; 256];
/// counts[10] = 30;
/// counts[200] = 10;
/// let h = Histogram::from_counts(counts);
/// assert_eq!(otsu(&h, TieRule::Mean)?.level.grey(), 104.5);
/// assert_eq!(otsu(&h, TieRule::First)?.level.grey(), 10.0);
/// # Ok::<(), seg_otsu::Error>(())
/// ```
pub fn otsu(histogram: &Histogram, ties: TieRule) -> Result<OtsuResult> {
    let total = histogram.non_empty()?.total() as f64;
    let p: Vec<f64> = histogram
        .counts()
        .iter()
        .map(|&c| c as f64 / total)
        .collect();
    let mut omega = [0.0f64; 256];
    let mut mu = [0.0f64; 256];
    let (mut w, mut m) = (0.0, 0.0);
    for k in 0..256 {
        w += p[k];
        m += p[k] * k as f64;
        omega[k] = w;
        mu[k] = m;
    }
    let mu_t = mu[255];
    let between: Vec<f64> = (0..256)
        .map(|k| {
            let d = mu_t * omega[k] - mu[k];
            d * d / (omega[k] * (1.0 - omega[k]))
        })
        .collect();
    let max = between
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY {
        return Ok(OtsuResult {
            level: Level::degenerate(),
            effectiveness: 0.0,
            maxima: (0, 0),
        });
    }
    let at_max: Vec<usize> = (0..256).filter(|&k| between[k] == max).collect();
    let (first, last) = (at_max[0], *at_max.last().expect("max is attained"));
    let grey = match ties {
        TieRule::Mean => at_max.iter().sum::<usize>() as f64 / at_max.len() as f64,
        TieRule::First => first as f64,
    };
    let variance: f64 = p
        .iter()
        .enumerate()
        .map(|(i, &pi)| (i as f64 - mu_t).powi(2) * pi)
        .sum();
    let effectiveness = if variance > 0.0 { max / variance } else { 0.0 };
    Ok(OtsuResult {
        level: Level::from_grey(grey),
        effectiveness,
        maxima: (first as u8, last as u8),
    })
}

impl GlobalThreshold for Otsu {
    fn name(&self) -> &'static str {
        match self.ties {
            TieRule::Mean => "otsu",
            TieRule::First => "otsu-first-max",
        }
    }

    fn level(&self, histogram: &Histogram) -> Result<Level> {
        Ok(otsu(histogram, self.ties)?.level)
    }
}
