//! Baseline thresholds: the paper's local, iterative and maximum-entropy TSMs (spec §5), and
//! the further methods users compare segmenters with, each by the definition of the library
//! they know.
//!
//! | method | type | definition | matches |
//! |---|---|---|---|
//! | [`BradleyRoth`] | local | `I > mean_window · (1 − t)`, window `round(width/8)` odd, clipped, `t = 0.15` | MATLAB `adaptthresh` family; the paper's local TSM |
//! | [`Sauvola`] | local | `T = m (1 + k (s/r − 1))`, reflect borders | scikit-image `threshold_sauvola` |
//! | [`Niblack`] | local | `T = m − k s`, reflect borders | scikit-image `threshold_niblack` |
//! | [`Iterative`] | global | `T ← (mean(≥T) + mean(<T))/2` until `|ΔT| < 0.5`, real-valued | DIPUM; the paper's iterative TSM |
//! | [`MaxEntropy`] | global | max of lower + upper class entropy (Kapur) | ImageJ `MaxEntropy`, Octave `maxentropy`; the paper's max-entropy TSM |
//! | [`Isodata`] | global | first `t` with `0 ≤ (μ_≤t + μ_>t)/2 − t < 1` | scikit-image `threshold_isodata` |
//! | [`Li`] | global | minimum cross entropy, iterated from the mean | scikit-image `threshold_li` |
//! | [`Yen`] | global | maximum correlation criterion | scikit-image `threshold_yen` |
//! | [`Triangle`] | global | farthest level from the peak–tail line | scikit-image `threshold_triangle` |
//! | [`Mean`] | global | the mean grey level | scikit-image `threshold_mean`, Octave `mean` |
//! | [`Moments`] | global | moment-preserving (Tsai) | Octave `moments` |
//! | [`Intermeans`] | global | `T ← ⌊(μ_≤T + μ_>T)/2⌋` from `⌊mean⌋` | Octave `intermeans` |
//! | [`multi_otsu`] | global, 2–4 classes | maximum between-class variance | scikit-image `threshold_multiotsu` |
//!
//! Global methods implement [`seg_otsu::GlobalThreshold`], so they swap with Otsu; local methods
//! implement [`LocalThreshold`] and return the whole [`ThresholdSurface`]. Degenerate input
//! (one occupied grey level) gives a [`seg_otsu::Level`] with `is_degenerate()` set, never NaN;
//! an empty histogram or image is an error.
//!
//! ```
//! use seg_baselines::{BradleyRoth, Iterative, LocalThreshold, MaxEntropy};
//! use seg_otsu::GlobalThreshold;
//! let img = image::GrayImage::from_fn(64, 64, |x, y| image::Luma([((x * 3 + y) % 200) as u8 + 20]));
//! for method in [&MaxEntropy as &dyn GlobalThreshold, &Iterative] {
//!     let level = method.level_of(&img)?;
//!     assert!((0.0..=1.0).contains(&level.value()), "{}", method.name());
//! }
//! let local = BradleyRoth::default().surface(&img).unwrap();
//! assert!(local.mean_level() > 0.0);
//! # Ok::<(), seg_otsu::Error>(())
//! ```

mod global;
mod integral;
mod local;
mod multi_otsu;

pub use global::{Intermeans, Isodata, Iterative, Li, MaxEntropy, Mean, Moments, Triangle, Yen};
pub use local::{Border, BradleyRoth, LocalThreshold, Niblack, Sauvola, ThresholdSurface};
pub use multi_otsu::multi_otsu;
/// One error type for every threshold: global and local methods both return `seg_otsu`'s.
pub use seg_otsu::{Error, Result};
