//! How far a set of scored images vouches for images like them: a bootstrap over whole images
//! (`evaluate --bootstrap N`). Each resample draws as many images as the set holds, with
//! replacement, and scores their summed counts; the spread of those scores gives 95 %
//! intervals for PPV and recall and the share of resamples that meet a target.
//!
//! Images are resampled whole, since detections within one image are not independent (one
//! bad threshold costs an image all its parts). Resampling the same images understates the
//! spread of images from other recordings.

use crate::reproduce::Counts;
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

/// A PPV and a recall to meet together, as issue 19's targets are stated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    /// The least PPV.
    pub ppv: f64,
    /// The least recall.
    pub recall: f64,
}

/// The 2.5 % and 97.5 % quantiles of a score over the resamples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// 2.5 % quantile.
    pub low: f64,
    /// 97.5 % quantile.
    pub high: f64,
}

/// What the resamples of one method's per-image counts give.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    /// PPV's interval; `None` when no resample has a detection.
    pub ppv: Option<Interval>,
    /// Recall's interval; `None` when no resample has a part.
    pub recall: Option<Interval>,
    /// The share of resamples meeting the target (a resample without a defined PPV or recall
    /// does not), when one is given.
    pub met: Option<f64>,
}

/// The summed counts of each of `resamples` resamples of `images`, drawn from `seed`. The draws
/// depend only on the seed and the number of images, so two methods scored on the same images
/// get the same draws: their totals pair up resample by resample ([`share_at_least`]). None
/// when there is no image.
pub fn resample_totals(images: &[Counts], resamples: usize, seed: u64) -> Vec<Counts> {
    if images.is_empty() {
        return Vec::new();
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..resamples)
        .map(|_| {
            (0..images.len())
                .map(|_| &images[index_below(&mut rng, images.len())])
                .sum()
        })
        .collect()
}

/// What the resamples' `totals` give: the intervals, and the share meeting `target`. `None`
/// when there is no resample.
pub fn spread(totals: &[Counts], target: Option<Target>) -> Option<Spread> {
    if totals.is_empty() {
        return None;
    }
    let (mut ppvs, mut recalls, mut met) = (Vec::new(), Vec::new(), 0usize);
    for total in totals {
        let (ppv, recall) = (total.ppv_value(), total.recall());
        ppvs.extend(ppv);
        recalls.extend(recall);
        if let (Some(t), Some(p), Some(r)) = (target, ppv, recall) {
            met += usize::from(p >= t.ppv && r >= t.recall);
        }
    }
    Some(Spread {
        ppv: interval(&mut ppvs),
        recall: interval(&mut recalls),
        met: target.map(|_| met as f64 / totals.len() as f64),
    })
}

/// How often one method does at least as well as another on the same resamples (`totals` and
/// `reference`, paired: [`resample_totals`] with one seed): the share of resamples in which
/// its PPV and its recall are both at least the reference's (issue 19 asks for both against
/// maximum entropy), and, with `target`, the share in which the target is met too. A resample
/// in which either score is undefined for either method does not count. `None` when there is
/// no resample or the two are not paired (different lengths).
pub fn share_at_least(
    totals: &[Counts],
    reference: &[Counts],
    target: Option<Target>,
) -> Option<(f64, Option<f64>)> {
    if totals.is_empty() || totals.len() != reference.len() {
        return None;
    }
    let (mut at_least, mut with_target) = (0usize, 0usize);
    for (ours, theirs) in totals.iter().zip(reference) {
        let scores = |c: &Counts| c.ppv_value().zip(c.recall());
        let Some(((p, r), (p_ref, r_ref))) = scores(ours).zip(scores(theirs)) else {
            continue;
        };
        if p >= p_ref && r >= r_ref {
            at_least += 1;
            with_target += usize::from(target.is_some_and(|t| p >= t.ppv && r >= t.recall));
        }
    }
    let share = |n: usize| n as f64 / totals.len() as f64;
    Some((share(at_least), target.map(|_| share(with_target))))
}

/// A uniform index below `n` (Lemire's multiply-shift; its bias, at most `n / 2⁶⁴`, is
/// negligible for any set of images).
fn index_below(rng: &mut ChaCha8Rng, n: usize) -> usize {
    ((u128::from(rng.next_u64()) * n as u128) >> 64) as usize
}

/// The 2.5 % and 97.5 % quantiles of `values` (linear between order statistics, as numpy's
/// default), or `None` for no value.
fn interval(values: &mut [f64]) -> Option<Interval> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let quantile = |q: f64| {
        let at = q * (values.len() - 1) as f64;
        let (below, above) = (at.floor() as usize, at.ceil() as usize);
        values[below] + (values[above] - values[below]) * (at - below as f64)
    };
    Some(Interval {
        low: quantile(0.025),
        high: quantile(0.975),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The [`spread`] of `resamples` resamples of `images` drawn from `seed`, as `evaluate`
    /// takes it.
    fn bootstrap(
        images: &[Counts],
        resamples: usize,
        seed: u64,
        target: Option<Target>,
    ) -> Option<Spread> {
        spread(&resample_totals(images, resamples, seed), target)
    }

    #[test]
    fn paired_resamples_compare_two_methods_draw_by_draw() {
        // Method A finds every part; B misses one part in half the images and has false alarms
        // in all: A is at least B in every resample, B at least A in none.
        let a: Vec<Counts> = (0..10).map(|_| counts(1, 0, 0)).collect();
        let b: Vec<Counts> = (0..10)
            .map(|i| {
                if i % 2 == 0 {
                    counts(1, 0, 1)
                } else {
                    counts(0, 1, 1)
                }
            })
            .collect();
        let (ta, tb) = (resample_totals(&a, 2000, 3), resample_totals(&b, 2000, 3));
        let target = Some(Target {
            ppv: 0.5,
            recall: 0.75,
        });
        assert_eq!(share_at_least(&ta, &tb, target), Some((1.0, Some(1.0))));
        let (b_over_a, b_with_target) = share_at_least(&tb, &ta, target).unwrap();
        // B's PPV is below A's 1.0 in every resample.
        assert_eq!((b_over_a, b_with_target), (0.0, Some(0.0)));
        // C is A but for one image whose part it misses: C is at least A exactly in the
        // resamples that do not draw that image, (9/10)^10 = 34.9 % of them.
        let mut c = a.clone();
        c[4] = counts(0, 1, 0);
        let (c_over_a, _) = share_at_least(&resample_totals(&c, 2000, 3), &ta, None).unwrap();
        assert!((c_over_a - 0.9f64.powi(10)).abs() < 0.03, "{c_over_a}");
        // Not paired: different numbers of resamples.
        assert_eq!(share_at_least(&ta, &tb[1..], None), None);
        // The same draws whatever the counts: equal images give equal totals.
        assert_eq!(resample_totals(&a, 50, 3), resample_totals(&a, 50, 3));
        assert_eq!(spread(&ta, None), bootstrap(&a, 2000, 3, None));
    }

    fn counts(tp: u32, fn_: u32, fp: u32) -> Counts {
        Counts {
            true_positives: tp,
            false_negatives: fn_,
            false_positives: fp,
            true_negatives: 0,
        }
    }

    #[test]
    fn alike_images_give_one_score_in_every_resample() {
        let images = vec![counts(1, 0, 1); 12];
        let at = |ppv, recall| Some(Target { ppv, recall });
        let s = bootstrap(&images, 500, 1, at(0.5, 0.75)).unwrap();
        let exactly = |v| Some(Interval { low: v, high: v });
        assert_eq!(
            (s.ppv, s.recall, s.met),
            (exactly(0.5), exactly(1.0), Some(1.0))
        );
        assert_eq!(
            bootstrap(&images, 500, 1, at(0.6, 0.0)).unwrap().met,
            Some(0.0)
        );
        assert_eq!(bootstrap(&images, 500, 1, None).unwrap().met, None);
    }

    #[test]
    fn the_intervals_hold_the_whole_sets_score_and_follow_the_seed() {
        // 20 images: 14 with one part found and nothing else, 6 with one part missed and two
        // false alarms: PPV 14 / 26, recall 0.7.
        let mut images = vec![counts(1, 0, 0); 14];
        images.extend(vec![counts(0, 1, 2); 6]);
        let s = bootstrap(
            &images,
            4000,
            7,
            Some(Target {
                ppv: 0.5,
                recall: 0.75,
            }),
        )
        .unwrap();
        let (ppv, recall) = (s.ppv.unwrap(), s.recall.unwrap());
        assert!(ppv.low < 14.0 / 26.0 && 14.0 / 26.0 < ppv.high, "{ppv:?}");
        assert!(recall.low < 0.7 && 0.7 < recall.high, "{recall:?}");
        // Meeting recall 0.75 takes fewer misses than the set has: a minority of resamples.
        let met = s.met.unwrap();
        assert!(0.0 < met && met < 0.5, "{met}");
        let target = Some(Target {
            ppv: 0.5,
            recall: 0.75,
        });
        assert_eq!(bootstrap(&images, 4000, 7, target), Some(s));
        // Another seed draws other resamples (the quantiles of so few distinct scores may
        // still coincide; the share met, out of 4000, does not).
        assert_ne!(bootstrap(&images, 4000, 8, target).unwrap().met, s.met);
    }

    #[test]
    fn undefined_scores_are_left_out() {
        // No detection and no part anywhere: neither score has a value, nothing is met.
        let s = bootstrap(
            &[counts(0, 0, 0); 3],
            100,
            1,
            Some(Target {
                ppv: 0.0,
                recall: 0.0,
            }),
        );
        assert_eq!(
            s,
            Some(Spread {
                ppv: None,
                recall: None,
                met: Some(0.0)
            })
        );
        assert_eq!(bootstrap(&[], 100, 1, None), None);
        assert_eq!(bootstrap(&[counts(1, 0, 0)], 0, 1, None), None);
    }
}
